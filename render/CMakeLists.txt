# phd_render: scene description, OpenGL drawing (OSMesa or window), figures, PNG and video output.
file(GLOB PHD_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(phd_render STATIC ${PHD_RENDER_SOURCES})
target_include_directories(phd_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phd_render PUBLIC phd_physics Eigen3::Eigen PRIVATE phd_warnings)
