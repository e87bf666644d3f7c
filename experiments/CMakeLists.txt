# phd_experiments: experiment files (TOML), runners, analysis (FRF, fits, loop energy), outputs.
file(GLOB PHD_EXPERIMENTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(phd_experiments STATIC ${PHD_EXPERIMENTS_SOURCES})
target_include_directories(phd_experiments PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(phd_experiments PRIVATE PHDLAB_SOURCE_DATA_DIR="${PHDLAB_SOURCE_DATA_DIR}")
target_link_libraries(phd_experiments
  PUBLIC phd_controllers phd_physics phd_render tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::FFTW3 fmt::fmt phd_warnings)
