# phd_app: command-line front end (phdlab) over the experiments library.
file(GLOB PHD_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER PHD_APP_SOURCES EXCLUDE REGEX ".*/main\\.cc$")
add_library(phd_app STATIC ${PHD_APP_SOURCES})
target_include_directories(phd_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phd_app PUBLIC phd_experiments CLI11::CLI11 PRIVATE phd_warnings)
add_executable(phdlab main.cc)
target_link_libraries(phdlab PRIVATE phd_app phd_warnings)
