# SPDX-License-Identifier: BSD-3-Clause
# libFuzzer targets (configure with -DPHDLAB_FUZZ=ON and clang; run with tests/fuzz/run.sh):
#   experiment_reader_fuzz  TOML text + --set strings through Config and the rod / DRACO spec readers
#   urdf_loader_fuzz        URDF text + mesh files through physics::load_urdf (meshes via assimp)
# The libraries are built with -fsanitize=fuzzer-no-link (top-level CMakeLists.txt); only these
# executables link libFuzzer's main.
foreach(target experiment_reader_fuzz urdf_loader_fuzz)
  add_executable(${target} ${target}.cc)
  target_link_libraries(${target} PRIVATE phd_experiments phd_warnings)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
