# SPDX-License-Identifier: BSD-3-Clause
# A project of its own (not part of phdlab's build): uses an installed phdlab through find_package.
#   cmake -S tests/consumer -B /tmp/consumer -DCMAKE_PREFIX_PATH=<phdlab prefix> [-DWITH_EXPERIMENTS=ON]
#   cmake --build /tmp/consumer && /tmp/consumer/phd_law && /tmp/consumer/wbc_tick
# tests/install/run.sh builds and runs it against a fresh `cmake --install`.
cmake_minimum_required(VERSION 3.25)
project(phdlab_consumer LANGUAGES CXX)
option(WITH_EXPERIMENTS "Also link phdlab::experiments (needs the simulation libraries' -dev packages)" OFF)

if(WITH_EXPERIMENTS)
  find_package(phdlab 0.1 REQUIRED COMPONENTS controllers experiments)
  add_executable(list_experiments list_experiments.cc)
  target_link_libraries(list_experiments PRIVATE phdlab::experiments)
else()
  find_package(phdlab 0.1 REQUIRED)  # phdlab::controllers only: Eigen is all it needs
endif()

add_executable(phd_law phd_law.cc)
target_link_libraries(phd_law PRIVATE phdlab::controllers)
add_executable(wbc_tick wbc_tick.cc)
target_link_libraries(wbc_tick PRIVATE phdlab::controllers)
