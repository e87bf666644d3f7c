#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# PHD Lab installed as a user installs it (issue 17), from a built tree (bash setup.sh build):
#   1. `cmake --install` into a fresh prefix: phdlab runs from there and finds its experiments in
#      <prefix>/share/phdlab without PHDLAB_DATA_DIR;
#   2. tests/consumer, a project of its own, builds against that prefix through find_package(phdlab)
#      (the controllers alone, then the experiments component) and runs the PHD law and a whole-body
#      controller tick; the same PHD program builds through pkg-config, and is the README's example;
#   3. (as root) `cpack -G DEB`, `apt-get install ./phdlab_<version>_amd64.deb`, /usr/bin/phdlab runs
#      rod_chirp outside the source tree, `apt-get remove phdlab`.
#
#   bash tests/install/run.sh [BUILD_DIR]      (default: build)
set -euo pipefail
src="$(cd "$(dirname "$0")/../.." && pwd)"
build="$(cd "${1:-$src/build}" && pwd)"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/phdlab_install.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
unset PHDLAB_DATA_DIR

say() { echo "install test: $*" >&2; }
fail() { echo "install test: FAILED: $*" >&2; exit 1; }

version="$(sed -n 's/^project(phdlab VERSION \([0-9.]*\).*/\1/p' "$src/CMakeLists.txt")"
[ -n "$version" ] || fail "no project(phdlab VERSION ...) in $src/CMakeLists.txt"

# phdlab --version of $1 must name $version and read its data from $2.
check_version() {
  local out
  out="$(cd "$tmp" && "$1" --version)" || fail "$1 --version: exit status $?"
  [[ "$out" == "phdlab $version (commit "*")"$'\n'"data: $2" ]] || fail "$1 --version printed: $out (expected data: $2)"
  say "$1 --version: ${out//$'\n'/; }"
}

# summary.json of a rod_chirp run in $1 names the experiment, the program and its cases.
check_summary() {
  local s="$1/summary.json"
  [ -f "$s" ] || fail "no $s"
  grep -q '"experiment": "rod_chirp"' "$s" || fail "$s: not rod_chirp's summary"
  grep -q "\"version\": \"$version\"" "$s" || fail "$s: no program version $version"
  grep -q '"cases": \[' "$s" || fail "$s: no cases"
}

# 1. cmake --install
prefix="$tmp/prefix"
cmake --install "$build" --prefix "$prefix" >"$tmp/install.log" || { cat "$tmp/install.log" >&2; fail "cmake --install"; }
for f in bin/phdlab share/phdlab/experiments/rod_chirp.toml share/phdlab/assets/rod/rod.urdf \
         include/phdlab/controllers/whole_body_controller.h lib/libphdlab_controllers.a \
         lib/cmake/phdlab/phdlabConfig.cmake lib/pkgconfig/phdlab-controllers.pc share/doc/phdlab/LICENSE; do
  [ -e "$prefix/$f" ] || fail "cmake --install did not write $f"
done
check_version "$prefix/bin/phdlab" "$prefix/share/phdlab"
(cd "$tmp" && "$prefix/bin/phdlab" list) | grep -q '^rod_chirp ' || fail "installed phdlab list: no rod_chirp"
say "cmake --install --prefix $prefix: phdlab, data, headers, libraries, CMake and pkg-config files"

# 2. the consumer project, the pkg-config build, the README's example
cmake -S "$src/tests/consumer" -B "$tmp/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" \
  >"$tmp/consumer.log" || { cat "$tmp/consumer.log" >&2; fail "consumer: configure (controllers only)"; }
grep -qx "phdlab_DIR:PATH=$prefix/lib/cmake/phdlab" "$tmp/consumer/CMakeCache.txt" || fail "consumer found another phdlab"
cmake --build "$tmp/consumer" >>"$tmp/consumer.log" || { cat "$tmp/consumer.log" >&2; fail "consumer: build"; }
"$tmp/consumer/phd_law" || fail "consumer: phd_law"
"$tmp/consumer/wbc_tick" || fail "consumer: wbc_tick"
cmake -S "$src/tests/consumer" -B "$tmp/consumer_full" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" \
  -DWITH_EXPERIMENTS=ON >"$tmp/consumer_full.log" && cmake --build "$tmp/consumer_full" --target list_experiments \
  >>"$tmp/consumer_full.log" || { cat "$tmp/consumer_full.log" >&2; fail "consumer: find_package(phdlab COMPONENTS experiments)"; }
"$tmp/consumer_full/list_experiments" "$prefix/share/phdlab" || fail "consumer: list_experiments"

# shellcheck disable=SC2046  # pkg-config's words are meant to split
g++ -std=c++20 -O1 -o "$tmp/phd_law_pc" "$src/tests/consumer/phd_law.cc" \
  $(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --cflags --libs phdlab-controllers) || fail "pkg-config build"
"$tmp/phd_law_pc" >/dev/null || fail "pkg-config build: phd_law"
# The README's "Use the controllers in your own code" example is tests/consumer/phd_law.cc, verbatim but
# for the file's SPDX licence line.
awk '/^## Use the controllers in your own code/ {s = 1} s && /^```cpp/ {c = 1; next} c && /^```/ {exit} c' \
  "$src/README.md" | grep -v 'SPDX-License-Identifier:' >"$tmp/readme_example.cc" || true
grep -v 'SPDX-License-Identifier:' "$src/tests/consumer/phd_law.cc" >"$tmp/phd_law_example.cc"
diff -u "$tmp/phd_law_example.cc" "$tmp/readme_example.cc" >&2 || fail "README example differs from tests/consumer/phd_law.cc"
say "consumer: find_package(phdlab) (controllers; experiments component), pkg-config phdlab-controllers, README example"

# 3. the Debian package
if [ "$(id -u)" -ne 0 ]; then
  say "SKIPPED the .deb part (cpack, apt-get install, /usr/bin/phdlab run rod_chirp): needs root"
  exit 0
fi
# apt-get waits for the dpkg lock (another apt-get on the machine) instead of failing at once; once the
# package is in, it is removed again whatever happens next.
apt=(apt-get -y -q -o DPkg::Lock::Timeout=300)
installed=0
remove_package() {
  ((installed)) || return 0
  installed=0
  DEBIAN_FRONTEND=noninteractive "${apt[@]}" remove phdlab >>"$tmp/apt.log" 2>&1
}
trap 'remove_package; rm -rf "$tmp"' EXIT
(cd "$build" && cpack -G DEB >"$tmp/cpack.log") || { cat "$tmp/cpack.log" >&2; fail "cpack -G DEB"; }
deb="$build/phdlab_${version}_amd64.deb"
[ -f "$deb" ] || fail "cpack wrote no $deb"
depends="$(dpkg-deb -f "$deb" Depends)"
for lib in libbullet3.24 libdart6.12 libmujoco2.2.2 libfftw3-double3 libosmesa6 libavcodec59 libavformat59 libavutil57 \
    fonts-dejavu-core; do
  [[ "$depends" == *"$lib"* ]] || fail "$deb: Depends lacks $lib: $depends"
done
say "$deb: Depends: $depends"
installed=1
DEBIAN_FRONTEND=noninteractive "${apt[@]}" install "$deb" >"$tmp/apt.log" 2>&1 || { cat "$tmp/apt.log" >&2; fail "apt-get install $deb"; }
check_version /usr/bin/phdlab /usr/share/phdlab
(cd "$tmp" && /usr/bin/phdlab run rod_chirp --quiet --out "$tmp/rod_chirp" >/dev/null) || fail "/usr/bin/phdlab run rod_chirp"
check_summary "$tmp/rod_chirp"
remove_package || { cat "$tmp/apt.log" >&2; fail "apt-get remove phdlab"; }
[ ! -e /usr/bin/phdlab ] || fail "apt-get remove left /usr/bin/phdlab"
say "$deb: installed, /usr/bin/phdlab run rod_chirp from $tmp, removed"
