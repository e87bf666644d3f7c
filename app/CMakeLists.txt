# SPDX-License-Identifier: BSD-3-Clause
# phd_app: command-line front end (phdlab) over the experiments library.
file(GLOB PHD_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER PHD_APP_SOURCES EXCLUDE REGEX ".*/main\\.cc$")
add_library(phd_app STATIC ${PHD_APP_SOURCES})
target_include_directories(phd_app PUBLIC ${PHDLAB_PUBLIC_INCLUDES})
target_link_libraries(phd_app PUBLIC phd_experiments phd_gui CLI11::CLI11 PRIVATE phd_warnings)
add_executable(phdlab main.cc)
target_link_libraries(phdlab PRIVATE phd_app phd_warnings)

# phd_gui: the desktop app (`phdlab gui`): Dear ImGui 1.86 over GLFW 3.3 (libimgui-dev's libimgui.a holds
# the GLFW and OpenGL3 back ends), the 3D view through phd_render_glfw.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
file(GLOB PHD_GUI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gui/*.cc)
add_library(phd_gui STATIC ${PHD_GUI_SOURCES})
target_include_directories(phd_gui PUBLIC ${PHDLAB_PUBLIC_INCLUDES})
target_link_libraries(phd_gui PUBLIC phd_experiments CLI11::CLI11
  PRIVATE phd_render_glfw PkgConfig::IMGUI ${CMAKE_DL_LIBS} phd_warnings)
