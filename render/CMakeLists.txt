# SPDX-License-Identifier: BSD-3-Clause
# phd_render: scene description, OpenGL drawing (OSMesa or window), figures, PNG and video output.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(FREETYPE REQUIRED IMPORTED_TARGET freetype2)
pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil)
file(GLOB PHD_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER PHD_RENDER_SOURCES EXCLUDE REGEX ".*/glfw_context\\.cc$")
add_library(phd_render STATIC ${PHD_RENDER_SOURCES})
target_include_directories(phd_render PUBLIC ${PHDLAB_PUBLIC_INCLUDES})
target_link_libraries(phd_render PUBLIC phd_physics Eigen3::Eigen
  PRIVATE Threads::Threads PkgConfig::OSMESA PkgConfig::FREETYPE PkgConfig::LIBPNG PkgConfig::FFMPEG phd_warnings)

# phd_render_glfw: the GlContext of a GLFW window (the desktop app); kept apart so that headless users of
# phd_render never link GLFW or need a display.
pkg_check_modules(GLFW3 REQUIRED IMPORTED_TARGET glfw3)
add_library(phd_render_glfw STATIC ${CMAKE_CURRENT_SOURCE_DIR}/glfw_context.cc)
target_link_libraries(phd_render_glfw PUBLIC phd_render PkgConfig::GLFW3 PRIVATE phd_warnings)
