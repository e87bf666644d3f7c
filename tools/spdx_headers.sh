#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Licence lines: every source file of the repository starts with its SPDX identifier,
#   // SPDX-License-Identifier: BSD-3-Clause        C++ (*.cc, *.h, *.h.in)
#   # SPDX-License-Identifier: BSD-3-Clause         CMake, shell, Python, TOML, pkg-config, scripts with #!
# on the first line, or on the second after a #! line.
#
#   tools/spdx_headers.sh            add the line where it is missing (idempotent: files with an SPDX
#                                    line, any licence, in their first three lines are left untouched)
#   tools/spdx_headers.sh --check    list the files without it; exit status 1 if any (CTest licence_headers)
#
# The files: those git tracks (or, outside git, every file under the source tree but build*/ and .git/).
set -euo pipefail
cd "$(dirname "$0")/.."

check=0
case "${1:-}" in
  --check) check=1 ;;
  "") ;;
  *) echo "usage: tools/spdx_headers.sh [--check]" >&2; exit 2 ;;
esac

readonly spdx="SPDX-License-Identifier: BSD-3-Clause"

# leader: the comment leader of file $1 whose first line is $2, or empty when it is not a source file.
set_leader() {
  leader=""
  case "$1" in
    *.cc | *.h | *.cpp | *.hpp | *.c | *.h.in) leader="//" ;;
    CMakeLists.txt | */CMakeLists.txt | *.cmake | *.cmake.in | *.sh | *.py | *.toml | *.pc.in) leader="#" ;;
    *) [[ "${1##*/}" != *.* && "$2" == "#!"* ]] && leader="#" ;;  # extensionless scripts (.ci/run)
  esac
  return 0
}

if git rev-parse --is-inside-work-tree >/dev/null 2>&1 && [ "$(git rev-parse --show-toplevel)" = "$(pwd -P)" ]; then
  mapfile -t files < <(git ls-files)
else
  mapfile -t files < <(find . -path ./.git -prune -o -path './build*' -prune -o -type f -print | sed 's|^\./||' | sort)
fi

missing=()
for f in "${files[@]}"; do
  [ -f "$f" ] || continue  # deleted in the work tree, not yet in the index
  l1="" l2="" l3=""
  { IFS= read -r l1 || true; IFS= read -r l2 || true; IFS= read -r l3 || true; } <"$f"
  set_leader "$f" "$l1"
  [ -n "$leader" ] || continue
  # Any SPDX line of the file's own comment syntax counts (a file under another licence keeps its own).
  has=0
  for l in "$l1" "$l2" "$l3"; do [[ "$l" == "$leader SPDX-License-Identifier:"* ]] && has=1; done
  ((has)) && continue
  if ((check)); then
    missing+=("$f")
    continue
  fi
  line="$leader $spdx"
  tmp="$(mktemp "$f.spdx.XXXXXX")"
  if [[ "$l1" == "#!"* ]]; then
    { printf '%s\n%s\n' "$l1" "$line"; tail -n +2 "$f"; } >"$tmp"
  else
    { printf '%s\n' "$line"; cat "$f"; } >"$tmp"
  fi
  chmod --reference="$f" "$tmp"
  mv "$tmp" "$f"
  echo "spdx: $f"
done

if ((check)) && ((${#missing[@]})); then
  printf '%s\n' "${missing[@]}"
  echo "spdx: ${#missing[@]} source files lack the line '$spdx': run tools/spdx_headers.sh (idempotent) and commit" >&2
  exit 1
fi
