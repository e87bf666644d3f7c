# Tests: one GoogleTest binary per library folder (tests/<folder>/*_test.cc) linked to that library
# only, plus one Google Benchmark binary (tests/bench/*.cc) over the whole application.
include(GoogleTest)
set(PHD_TEST_LIBS_controllers phd_controllers phd_alglib)
set(PHD_TEST_LIBS_physics phd_physics phd_controllers)
set(PHD_TEST_LIBS_render phd_render)
set(PHD_TEST_LIBS_experiments phd_experiments)
set(PHD_TEST_LIBS_app phd_app)
foreach(part controllers physics render experiments app)
  file(GLOB part_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/*_test.cc)
  if(part_tests)
    add_executable(${part}_tests ${part_tests})
    target_link_libraries(${part}_tests PRIVATE ${PHD_TEST_LIBS_${part}} GTest::gtest GTest::gtest_main phd_warnings)
    target_compile_definitions(${part}_tests PRIVATE
      PHDLAB_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}" PHDLAB_SOURCE_DATA_DIR="${PHDLAB_SOURCE_DATA_DIR}"
      PHDLAB_BIN="${CMAKE_BINARY_DIR}/bin/phdlab")
    if(part STREQUAL "app")
      add_dependencies(${part}_tests phdlab)
    endif()
    gtest_discover_tests(${part}_tests WORKING_DIRECTORY ${CMAKE_BINARY_DIR} DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cc)
if(bench_sources)
  add_executable(phdlab_bench ${bench_sources})
  target_link_libraries(phdlab_bench PRIVATE phd_app phd_alglib benchmark::benchmark benchmark::benchmark_main phd_warnings)
  target_compile_definitions(phdlab_bench PRIVATE PHDLAB_SOURCE_DATA_DIR="${PHDLAB_SOURCE_DATA_DIR}")
endif()
