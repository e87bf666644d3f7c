# SPDX-License-Identifier: BSD-3-Clause
# Sourced by tests/sanitize.sh and tests/fuzz/run.sh: sanitizer options for the build-asan binaries.
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# Any report fails the test (halt_on_error; UBSan is also built with -fno-sanitize-recover).
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1:abort_on_error=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"  # no UBSan report needed a suppression
export LSAN_OPTIONS="suppressions=$here/lsan.supp:print_suppressions=0"
export ASAN_SYMBOLIZER_PATH="${ASAN_SYMBOLIZER_PATH:-$(command -v llvm-symbolizer-14 || command -v llvm-symbolizer || true)}"
