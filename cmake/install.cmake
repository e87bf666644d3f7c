# SPDX-License-Identifier: BSD-3-Clause
# `cmake --install build --prefix P`:
#   P/bin/phdlab
#   P/share/phdlab/{experiments,assets}      the shipped data, found by phdlab relative to its own path
#   P/share/doc/phdlab/                      LICENSE, THIRD_PARTY_NOTICES, README.md
#   P/include/phdlab/<folder>/*.h            public headers, included as "controllers/impedance.h"
#   P/lib/libphdlab_<folder>.a               the libraries
#   P/lib/cmake/phdlab/                      find_package(phdlab): phdlab::controllers by default,
#                                            phdlab::physics, ::render, ::experiments, ... as COMPONENTS
#   P/lib/pkgconfig/phdlab-controllers.pc    the controllers for non-CMake builds
include(CMakePackageConfigHelpers)

set(PHDLAB_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/phdlab)

# The controllers stand alone (Eigen only): their own export set, so that find_package(phdlab) needs
# nothing else. Position-independent, so that they can go into a user's shared library or plugin.
set_target_properties(phd_controllers PROPERTIES EXPORT_NAME controllers OUTPUT_NAME phdlab_controllers
  POSITION_INDEPENDENT_CODE ON)
target_compile_features(phd_controllers PUBLIC cxx_std_20)
set_target_properties(phd_warnings PROPERTIES EXPORT_NAME build_warnings)
install(TARGETS phd_controllers phd_warnings EXPORT phdlabControllersTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT phdlabControllersTargets NAMESPACE phdlab:: DESTINATION ${PHDLAB_CMAKE_DIR})

# Everything else (Bullet, DART, MuJoCo, rendering, experiment files, the app as a library): components.
set(PHDLAB_SIM_LIBRARIES phd_physics phd_render phd_render_glfw phd_experiments phd_app phd_gui)
foreach(lib IN LISTS PHDLAB_SIM_LIBRARIES)
  string(REGEX REPLACE "^phd_" "" part ${lib})
  set_target_properties(${lib} PROPERTIES EXPORT_NAME ${part} OUTPUT_NAME phdlab_${part})
endforeach()
install(TARGETS ${PHDLAB_SIM_LIBRARIES} EXPORT phdlabTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT phdlabTargets NAMESPACE phdlab:: DESTINATION ${PHDLAB_CMAKE_DIR})

install(TARGETS phdlab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

foreach(folder controllers physics render experiments app)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${folder}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/phdlab/${folder}
    FILES_MATCHING PATTERN "*.h")
endforeach()

install(DIRECTORY ${PROJECT_SOURCE_DIR}/experiments/ DESTINATION ${PHDLAB_INSTALL_DATA_DIR}/experiments
  FILES_MATCHING PATTERN "*.toml")
# The robots' URDF and meshes; the scripts that generated them stay in the source tree.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets/ DESTINATION ${PHDLAB_INSTALL_DATA_DIR}/assets
  PATTERN "*.py" EXCLUDE)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE ${PROJECT_SOURCE_DIR}/THIRD_PARTY_NOTICES ${PROJECT_SOURCE_DIR}/README.md
  DESTINATION ${CMAKE_INSTALL_DOCDIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/phdlabConfig.cmake.in
  ${PROJECT_BINARY_DIR}/phdlabConfig.cmake INSTALL_DESTINATION ${PHDLAB_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/phdlabConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/phdlabConfig.cmake ${PROJECT_BINARY_DIR}/phdlabConfigVersion.cmake
  DESTINATION ${PHDLAB_CMAKE_DIR})

# pkg-config: prefix found from the .pc file's own place, so that the same file serves any --prefix and
# the Debian package (CPack installs to /usr whatever CMAKE_INSTALL_PREFIX was at configure time).
file(RELATIVE_PATH PHDLAB_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(${PROJECT_SOURCE_DIR}/cmake/phdlab-controllers.pc.in ${PROJECT_BINARY_DIR}/phdlab-controllers.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/phdlab-controllers.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
