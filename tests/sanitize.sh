#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Sanitizer run of the test suite (called by .ci/run after the Release `bash setup.sh test`):
# one clang build directory, build-asan, with AddressSanitizer + UndefinedBehaviorSanitizer on all our
# code (and libFuzzer coverage, so that tests/fuzz/run.sh uses the same build), then CTest in it.
#
#   bash tests/sanitize.sh          configure + build build-asan, run the suite under the sanitizers
#   bash tests/sanitize.sh build    configure + build only (the fuzz targets included)
#
# -O1 keeps the build and the suite inside the CI budget (README, "Fuzzing and sanitizers"). One family is
# left out: GoldenOutputs.* compares the shipped experiments' output bytes with the Release build's hashes;
# it runs in the Release suite, and under the sanitizers it only re-ran the same simulations that the
# rod/DRACO experiment and session tests run here (its DRACO rows took 100-260 s each, a third of the run).
# Two paper-claim tests that run the whole 8-case draco_hip_impulse (overshoot matching included) are left
# out for the same reason: ~125 s each here, and the code they drive (overshoot search, matched cases, the
# session's opening) runs under the sanitizers in the shorter DRACO experiment and session tests. Reports from uninstrumented third-party libraries that are not ours are suppressed in
# tests/sanitizers/lsan.supp, each with its reason; any other report fails the test.
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-test}"
build="${PHDLAB_ASAN_BUILD:-build-asan}"
jobs="$(nproc)"

cmake -S . -B "$build" -G Ninja -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" -DPHDLAB_FUZZ=ON
# The test binaries, the CLI they run, and the fuzz targets; not the benchmarks.
cmake --build "$build" -j "$jobs" --target phdlab controllers_tests physics_tests render_tests \
  experiments_tests app_tests gui_tests phdlab_gui_fake experiment_reader_fuzz urdf_loader_fuzz
[ "$mode" = build ] && exit 0

source tests/sanitizers/env.sh
# The longest tests (30 s DRACO simulations) take ~150 s each here, 10x Release: CTest's default 1500 s
# timeout is ample, 900 s says so.
# The windowed tests (Window.*: phdlab gui under Xvfb) run without leak checking: Mesa's GLX driver is
# dlopen'ed and unloaded before exit, so its few leaked blocks (112 bytes) come from an "<unknown module>"
# that no suppression can name. Every other ASan and UBSan check stays on for them. Here, and only here,
# up to 3 tries: instrumented frames are ~10x slower, and a scripted xdotool gesture that spans frames can
# then lose its race; a sanitizer report is no race and fails on every try.
ctest --test-dir "$build" --output-on-failure -j "$jobs" --timeout 900 -E '^Window\.|GoldenOutputs\.|^DracoExperiment\.HipImpulseFig7|^DracoSession\.OvershootMatched'
ASAN_OPTIONS="${ASAN_OPTIONS/detect_leaks=1/detect_leaks=0}" \
  ctest --test-dir "$build" --output-on-failure -j 1 --timeout 900 -R '^Window\.' --repeat until-pass:3
