# phd_render: scene description, OpenGL drawing (OSMesa or window), figures, PNG and video output.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(FREETYPE REQUIRED IMPORTED_TARGET freetype2)
pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil)
file(GLOB PHD_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(phd_render STATIC ${PHD_RENDER_SOURCES})
target_include_directories(phd_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phd_render PUBLIC phd_physics Eigen3::Eigen
  PRIVATE Threads::Threads PkgConfig::OSMESA PkgConfig::FREETYPE PkgConfig::LIBPNG PkgConfig::FFMPEG phd_warnings)
