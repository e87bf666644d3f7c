# SPDX-License-Identifier: BSD-3-Clause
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
  # No bench file defines main(): benchmark_main provides it. MuJoCo (physics and renderer) and OSMesa are
  # the peers measured beside our own figures.
  pkg_check_modules(BENCH_OSMESA REQUIRED IMPORTED_TARGET osmesa)
  add_executable(phdlab_bench ${bench_sources})
  target_link_libraries(phdlab_bench PRIVATE phd_app phd_alglib benchmark::benchmark benchmark::benchmark_main
    mujoco::mujoco PkgConfig::BENCH_OSMESA phd_warnings)
  target_compile_definitions(phdlab_bench PRIVATE PHDLAB_SOURCE_DATA_DIR="${PHDLAB_SOURCE_DATA_DIR}" PHDLAB_HAVE_MUJOCO=1)
endif()

# The desktop app: unit tests of its parts (gui_tests) and the real window under Xvfb (tests/gui/*.sh),
# driven first through phdlab_gui_fake (the window over a fake session of these tests).
file(GLOB gui_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gui/*_test.cc)
add_executable(gui_tests ${gui_tests})
target_link_libraries(gui_tests PRIVATE phd_gui GTest::gtest GTest::gtest_main phd_warnings)
add_executable(phdlab_gui_fake ${CMAKE_CURRENT_SOURCE_DIR}/gui/fake_gui_main.cc)
target_link_libraries(phdlab_gui_fake PRIVATE phd_gui phd_warnings)
add_dependencies(gui_tests phdlab_gui_fake phdlab)
target_compile_definitions(gui_tests PRIVATE PHDLAB_GUI_FAKE_BIN="$<TARGET_FILE:phdlab_gui_fake>"
  PHDLAB_BIN="${CMAKE_BINARY_DIR}/bin/phdlab")
gtest_discover_tests(gui_tests WORKING_DIRECTORY ${CMAKE_BINARY_DIR} DISCOVERY_TIMEOUT 60)
