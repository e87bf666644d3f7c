# SPDX-License-Identifier: BSD-3-Clause
# `cpack -G DEB` in the build tree: build/phdlab_<version>_amd64.deb, installing under /usr what
# cmake/install.cmake installs. Depends: the shared libraries phdlab links, as dpkg-shlibdeps (dpkg-dev)
# finds them, plus what it reads or loads at run time without linking (the default font, OSMesa, FFmpeg).
set(CPACK_PACKAGE_NAME phdlab)
set(CPACK_PACKAGE_VENDOR "The PHD Lab authors")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "PHD Lab: PD vs Proportional-and-Hysteretic-Damping impedance control experiments")
set(CPACK_PACKAGE_DESCRIPTION "Simulates a 1-DoF rod with a tip mass and a DRACO-like biped in Bullet
(the biped's control model from MuJoCo or DART) under PD and PHD impedance control, writes CSV, figures
and videos (offscreen OSMesa), and opens experiments in a window. Also installs the controllers (PHD
law, mass-dependent damping, QP, whole-body controller) as a C++20 static library with a CMake package
and a pkg-config file.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_STRIP_FILES ON)  # executables only; static libraries keep their symbols
set(CPACK_GENERATOR DEB)

set(PHDLAB_PACKAGE_MAINTAINER "The PHD Lab authors" CACHE STRING "Maintainer field of the Debian package")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${PHDLAB_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # phdlab_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# Besides what dpkg-shlibdeps finds: render/font.h's default font, opened at run time, and the libraries
# phd_render dlopens instead of linking (OSMesa, FFmpeg: PHDLAB_RUNTIME_DEPENDS, render/CMakeLists.txt),
# with the versions their shlibs files ask for (at least what dpkg-shlibdeps, reading FFmpeg's .symbols
# files, would ask for: 7:5.1.9 where it would write 7:5.0).
set(CPACK_DEBIAN_PACKAGE_DEPENDS "fonts-dejavu-core")
if(PHDLAB_RUNTIME_DEPENDS)
  string(APPEND CPACK_DEBIAN_PACKAGE_DEPENDS ", ${PHDLAB_RUNTIME_DEPENDS}")
endif()
# `phdlab gui` needs an OpenGL driver (GLX loads it at run time); the headless commands do not.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "libgl1-mesa-dri")
# The installed headers and CMake package: the controllers need Eigen's headers.
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "libeigen3-dev")
include(CPack)
