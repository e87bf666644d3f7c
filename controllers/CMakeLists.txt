# SPDX-License-Identifier: BSD-3-Clause
# phd_controllers: control laws as pure functions of (parameters, state, reference). No Bullet.
file(GLOB PHD_CONTROLLERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(phd_controllers STATIC ${PHD_CONTROLLERS_SOURCES})
target_include_directories(phd_controllers PUBLIC ${PHDLAB_PUBLIC_INCLUDES})
target_link_libraries(phd_controllers PUBLIC Eigen3::Eigen PRIVATE phd_warnings)
