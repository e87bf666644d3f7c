# SPDX-License-Identifier: BSD-3-Clause
# phd_experiments: experiment files (TOML), runners, analysis (FRF, fits, loop energy), outputs.
file(GLOB PHD_EXPERIMENTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(phd_experiments STATIC ${PHD_EXPERIMENTS_SOURCES})
target_include_directories(phd_experiments PUBLIC ${PHDLAB_PUBLIC_INCLUDES})
target_compile_definitions(phd_experiments PRIVATE PHDLAB_SOURCE_DATA_DIR="${PHDLAB_SOURCE_DATA_DIR}"
  PHDLAB_DATA_DIR_FROM_BIN="${PHDLAB_DATA_DIR_FROM_BIN}")

# build_info.cc: the version and the git commit, in a header written at every build (rewritten only when
# the commit changes, so that only build_info.cc recompiles).
set(PHDLAB_BUILD_INFO_HEADER ${PROJECT_BINARY_DIR}/generated/phdlab_build_info.h)
add_custom_target(phdlab_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
    -DINPUT=${PROJECT_SOURCE_DIR}/cmake/phdlab_build_info.h.in -DOUTPUT=${PHDLAB_BUILD_INFO_HEADER}
    -P ${PROJECT_SOURCE_DIR}/cmake/write_build_info.cmake
  BYPRODUCTS ${PHDLAB_BUILD_INFO_HEADER} VERBATIM)
add_dependencies(phd_experiments phdlab_build_info)
target_include_directories(phd_experiments PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(phd_experiments
  PUBLIC phd_controllers phd_physics phd_render tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::FFTW3 fmt::fmt phd_warnings)
