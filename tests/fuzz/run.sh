#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Runs each libFuzzer target of tests/fuzz for a while (default 60 s each; .ci/run uses the default):
#   bash tests/fuzz/run.sh [SECONDS] [TARGET...]      TARGET: experiment_reader, urdf_loader
# Builds build-asan first (tests/sanitize.sh build). Seeds are made from the shipped files at each run;
# inputs the fuzzer finds interesting are kept in build-asan/fuzz/corpus/<target>, and a crashing input
# is written to build-asan/fuzz/findings/ (reproduce: build-asan/bin/<target>_fuzz FILE). Exit status 1
# when a target finds anything (crash, sanitizer report, exception other than phd::InputError, leak,
# timeout, out of memory).
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds="${1:-60}"
shift || true
targets=("$@")
((${#targets[@]})) || targets=(experiment_reader urdf_loader)
build="${PHDLAB_ASAN_BUILD:-build-asan}"

mkdir -p "$build"
bash tests/sanitize.sh build > "$build/fuzz-build.log" 2>&1 || { cat "$build/fuzz-build.log" >&2; exit 1; }
source tests/sanitizers/env.sh
bash tests/fuzz/make_seeds.sh "$build/fuzz/seeds"
mkdir -p "$build/fuzz/findings"
# The targets run side by side (one process each, as many as the machine has cores for).
pids=()
for t in "${targets[@]}"; do
  mkdir -p "$build/fuzz/corpus/$t"
  echo "fuzz: $t for $seconds s" >&2
  # -O1 instrumented; per-input limits: 30 s and 2 GB.
  nice -n 10 "$build/bin/${t}_fuzz" -max_total_time="$seconds" -timeout=30 -rss_limit_mb=2048 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$build/fuzz/findings/$t-" \
    "$build/fuzz/corpus/$t" "$build/fuzz/seeds/$t" > "$build/fuzz/$t.log" 2>&1 &
  pids+=($!)
done
status=0
for i in "${!targets[@]}"; do
  t="${targets[$i]}"
  if ! wait "${pids[$i]}"; then
    echo "fuzz: $t FOUND A PROBLEM; log $build/fuzz/$t.log, input in $build/fuzz/findings/" >&2
    tail -n 40 "$build/fuzz/$t.log" >&2
    status=1
  else
    echo "fuzz: $t: $(grep -E "^Done [0-9]+ runs" "$build/fuzz/$t.log" | tail -n 1)" >&2
  fi
done
exit "$status"
