#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The Python module's tests (pytest, Debian's /usr/bin/python3) against a build tree: imports
# build/python/phdlab, compares with build/bin/phdlab, runs the examples headless. ~1 min on 2 cores.
#
#   bash tests/python/run.sh [BUILD_DIR]      (default: build)
set -euo pipefail
cd "$(dirname "$0")/../.."
build="$(realpath "${1:-build}")"
python="${PHDLAB_PYTHON:-/usr/bin/python3}"
for f in "$build/bin/phdlab" "$build/python/phdlab/__init__.py"; do
  [ -e "$f" ] || { echo "tests/python/run.sh: $f is missing: build the phdlab and phdlab_python targets first" >&2; exit 2; }
done
scratch="$(mktemp -d "${TMPDIR:-/tmp}/phdlab-pytest.XXXXXX")"
trap 'rm -rf "$scratch"' EXIT
export MPLBACKEND=Agg PHDLAB_BUILD="$build" PYTHONDONTWRITEBYTECODE=1  # no __pycache__ in the source tree
# -p no:cacheprovider: nothing written into the source tree.
"$python" -m pytest -q -p no:cacheprovider --basetemp="$scratch" tests/python "${@:2}"
