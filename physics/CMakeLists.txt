# SPDX-License-Identifier: BSD-3-Clause
# phd_physics: robot model (URDF via urdfdom, meshes via assimp), Bullet multibody world, reference integrator.
file(GLOB PHD_PHYSICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)  # urdfdom's XML parser, for urdf_check.cc
add_library(phd_physics STATIC ${PHD_PHYSICS_SOURCES})
target_include_directories(phd_physics PUBLIC ${PHDLAB_PUBLIC_INCLUDES})
target_link_libraries(phd_physics
  PUBLIC Eigen3::Eigen PkgConfig::BULLET
  PRIVATE PkgConfig::URDFDOM PkgConfig::TINYXML2 assimp::assimp dart dart-utils-urdf mujoco::mujoco phd_warnings)
