#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# PHD Lab set-up for a fresh Debian 12 machine (run as root, or with sudo available).
#
#   bash setup.sh run    install what is missing, build, run the default experiment (rod_chirp)
#   bash setup.sh test   install what is missing, build, run the whole test suite (CTest)
#   bash setup.sh build  install what is missing and build only
#
# Everything comes from Debian packages; nothing is downloaded from anywhere else. clang-14, its sanitizer
# and libFuzzer runtimes (libclang-rt-14-dev) and llvm-14 (llvm-symbolizer) are for the sanitizer build and
# the fuzz targets that .ci/run also runs (tests/sanitize.sh, tests/fuzz/run.sh); dpkg-dev (dpkg-shlibdeps)
# and file are what `cpack -G DEB` needs to fill in the package's Depends (tests/install/run.sh).
set -euo pipefail
cd "$(dirname "$0")"

mode="${1:-run}"
case "$mode" in run|test|build) ;; *) echo "usage: bash setup.sh [run|test|build]" >&2; exit 2 ;; esac

packages=(
  build-essential cmake ninja-build pkg-config ccache
  libeigen3-dev libbullet-dev liburdfdom-dev libassimp-dev
  libtomlplusplus-dev nlohmann-json3-dev libcli11-dev libfftw3-dev libfmt-dev
  libdart-dev libdart-utils-urdf-dev libdart-external-ikfast-dev libalglib-dev libmujoco-dev
  libosmesa6-dev libfreetype-dev fonts-dejavu-core libpng-dev
  libavcodec-dev libavformat-dev libavutil-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-14 libclang-rt-14-dev llvm-14
  libglfw3-dev libimgui-dev
  xvfb xauth libgl1-mesa-dri xdotool imagemagick
  pybind11-dev python3-dev python3-numpy python3-pytest python3-pandas python3-matplotlib
  slurmctld slurmd slurm-client munge
  dpkg-dev file
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}" >&2
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -q
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

jobs="$(nproc)"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$jobs"

case "$mode" in
  run) build/bin/phdlab run rod_chirp ;;
  test)
    # The windowed tests (Window.*: phdlab gui under its own Xvfb, driven by xdotool) one at a time, each
    # with its own display; no retries: a windowed test that fails here fails the suite (README "Tests").
    ctest --test-dir build --output-on-failure -j "$jobs" -E '^Window\.'
    ctest --test-dir build --output-on-failure -j 1 -R '^Window\.'
    bash tests/python/run.sh build                # pytest of import phdlab (build/python)
    bash tests/slurm/run.sh build/bin/phdlab      # a single-node Slurm cluster: phdlab sweep submit (skipped unless root)
    bash tests/install/run.sh build               # cmake --install, the consumer project, the .deb (as root)
    ;;
  build) ;;
esac
