# SPDX-License-Identifier: BSD-3-Clause
# phd_render: scene description, OpenGL drawing (OSMesa or window), figures, PNG and video output.
pkg_check_modules(OSMESA REQUIRED osmesa)
pkg_check_modules(FREETYPE REQUIRED IMPORTED_TARGET freetype2)
pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(FFMPEG REQUIRED libavcodec libavformat libavutil)
file(GLOB PHD_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER PHD_RENDER_SOURCES EXCLUDE REGEX ".*/glfw_context\\.cc$")
add_library(phd_render STATIC ${PHD_RENDER_SOURCES})
target_include_directories(phd_render PUBLIC ${PHDLAB_PUBLIC_INCLUDES})
target_link_libraries(phd_render PUBLIC phd_physics Eigen3::Eigen
  PRIVATE Threads::Threads PkgConfig::FREETYPE PkgConfig::LIBPNG ${CMAKE_DL_LIBS} phd_warnings)

# OSMesa (with LLVM) and FFmpeg are not linked but loaded on first use (render/dynamic_library.h): linked,
# they were most of every phdlab process's start-up, and most runs never draw or encode. Compiled against
# their headers only; loaded by the SONAME of the libraries pkg-config found, whose Debian packages the
# .deb then depends on by name (PHDLAB_RUNTIME_DEPENDS, cmake/packaging.cmake).
target_include_directories(phd_render SYSTEM PRIVATE ${OSMESA_INCLUDE_DIRS} ${FFMPEG_INCLUDE_DIRS})
target_compile_options(phd_render PRIVATE ${OSMESA_CFLAGS_OTHER} ${FFMPEG_CFLAGS_OTHER})
include(${PROJECT_SOURCE_DIR}/cmake/runtime_library.cmake)
set(_phd_runtime_depends)
foreach(lib IN ITEMS OSMesa avutil avcodec avformat)
  set(_phd_found "")
  foreach(file IN LISTS OSMESA_LINK_LIBRARIES FFMPEG_LINK_LIBRARIES)
    if(file MATCHES "/lib${lib}\\.so$")
      set(_phd_found ${file})
    endif()
  endforeach()
  if(NOT _phd_found)
    message(FATAL_ERROR "pkg-config gave no lib${lib}.so (OSMESA_LINK_LIBRARIES, FFMPEG_LINK_LIBRARIES)")
  endif()
  string(TOUPPER ${lib} LIB)
  phd_runtime_library(PHD_${LIB} ${_phd_found})
  target_compile_definitions(phd_render PRIVATE PHD_${LIB}_SONAME="${PHD_${LIB}_SONAME}"
    PHD_${LIB}_PACKAGE="${PHD_${LIB}_PACKAGE}")
  list(APPEND _phd_runtime_depends "${PHD_${LIB}_DEPENDS}")
  message(STATUS "phd_render loads ${PHD_${LIB}_SONAME} at run time (Debian package: ${PHD_${LIB}_DEPENDS})")
endforeach()
list(REMOVE_ITEM _phd_runtime_depends "")
list(JOIN _phd_runtime_depends ", " _phd_runtime_depends)
set(PHDLAB_RUNTIME_DEPENDS "${_phd_runtime_depends}" PARENT_SCOPE)

# phd_render_glfw: the GlContext of a GLFW window (the desktop app); kept apart so that headless users of
# phd_render never link GLFW or need a display.
pkg_check_modules(GLFW3 REQUIRED IMPORTED_TARGET glfw3)
add_library(phd_render_glfw STATIC ${CMAKE_CURRENT_SOURCE_DIR}/glfw_context.cc)
target_link_libraries(phd_render_glfw PUBLIC phd_render PkgConfig::GLFW3 PRIVATE phd_warnings)
