# SPDX-License-Identifier: BSD-3-Clause
cmake_minimum_required(VERSION 3.25)
project(phdlab VERSION 0.1.0 LANGUAGES C CXX)

# PHD Lab: Proportional-and-Hysteretic-Damping impedance control explorer.
# One library per top-level folder; dependencies are explicit below and in each folder.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(PHDLAB_BUILD_TESTS "Build GoogleTest tests and benchmarks" ON)
# Sanitizer build (tests/sanitize.sh): AddressSanitizer + UndefinedBehaviorSanitizer on everything we
# compile. PHDLAB_FUZZ adds the libFuzzer targets of tests/fuzz (clang only) and coverage instrumentation
# for them, so that one build directory serves both the sanitizer test run and the fuzzers.
option(PHDLAB_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(PHDLAB_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; implies PHDLAB_SANITIZE)" OFF)
if(PHDLAB_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "PHDLAB_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14")
endif()
if(PHDLAB_SANITIZE OR PHDLAB_FUZZ)
  # _GLIBCXX_ASSERTIONS: libstdc++ checks vector/string indices and reads of empty optionals too.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
    -D_GLIBCXX_ASSERTIONS)
  add_link_options(-fsanitize=address,undefined)
endif()
if(PHDLAB_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Warnings apply to our targets only (not to third-party headers, which are SYSTEM). Build tree only: the
# installed static libraries still name phd_warnings among their link items (cmake/install.cmake exports
# it, empty), but a program linking them gets no options from it.
add_library(phd_warnings INTERFACE)
target_compile_options(phd_warnings INTERFACE "$<BUILD_INTERFACE:-Wall;-Wextra>")

include(GNUInstallDirs)
# Include directory of every library: the source tree when building, <prefix>/include/phdlab installed
# (headers are included as "controllers/impedance.h" etc.).
set(PHDLAB_PUBLIC_INCLUDES $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/phdlab>)

# Data root: shipped experiments/ and assets/ are found here unless PHDLAB_DATA_DIR is set at run time,
# or the program runs installed, from <prefix>/bin beside <prefix>/share/phdlab (PHDLAB_INSTALL_DATA_DIR).
set(PHDLAB_SOURCE_DATA_DIR ${CMAKE_SOURCE_DIR})
set(PHDLAB_INSTALL_DATA_DIR ${CMAKE_INSTALL_DATADIR}/phdlab)
file(RELATIVE_PATH PHDLAB_DATA_DIR_FROM_BIN /prefix/${CMAKE_INSTALL_BINDIR} /prefix/${PHDLAB_INSTALL_DATA_DIR})

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
find_package(assimp REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_package(fmt 9 REQUIRED)  # Dragonbox digits for fast time-series CSV (experiments/csv_stream.cc)
find_package(DART REQUIRED COMPONENTS utils-urdf CONFIG)
find_package(mujoco REQUIRED CONFIG)
# Debian's mujoco target lists /usr/include/libqhull_r/ (libqhull-dev, not needed by mujoco.h) among its
# include directories; drop the directories that do not exist so that CMake accepts the target.
get_target_property(_mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(_mujoco_existing)
foreach(dir IN LISTS _mujoco_includes)
  if(EXISTS "${dir}")
    list(APPEND _mujoco_existing "${dir}")
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mujoco_existing}")
find_package(ALGLIB REQUIRED CONFIG)
add_library(phd_alglib INTERFACE)
target_include_directories(phd_alglib SYSTEM INTERFACE ${ALGLIB_INCLUDE_DIRS})
target_link_libraries(phd_alglib INTERFACE ${ALGLIB_LIB})

add_subdirectory(controllers)
add_subdirectory(physics)
add_subdirectory(render)
add_subdirectory(experiments)
add_subdirectory(app)
# The Python module (python/): not in sanitizer builds, whose libraries an interpreter cannot load.
option(PHDLAB_PYTHON "Build the Python module phdlab (python/)" ON)
if(PHDLAB_PYTHON AND NOT PHDLAB_SANITIZE AND NOT PHDLAB_FUZZ)
  add_subdirectory(python)
endif()
include(cmake/install.cmake)
include(cmake/packaging.cmake)

if(PHDLAB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests)
  # Every tracked source file starts with its SPDX licence line. Fails, listing them, for files that
  # lack it; passes once tools/spdx_headers.sh (idempotent) has been run and its changes committed.
  add_test(NAME licence_headers COMMAND ${CMAKE_SOURCE_DIR}/tools/spdx_headers.sh --check)
  set_tests_properties(licence_headers PROPERTIES LABELS "licence;fixed_by_tools_spdx_headers_sh")
  add_test(NAME build_info_outside_git COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_BINARY_DIR} -P ${CMAKE_SOURCE_DIR}/tests/install/build_info_outside_git.cmake)
endif()
if(PHDLAB_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
