#!/usr/bin/env bash
# Builds the whole test suite with g++ + AddressSanitizer/UndefinedBehaviorSanitizer into build-asan/ and runs
# ctest there. Any sanitizer report fails the test that triggered it (UBSan is made fatal).
# Usage: scripts/sanitize.sh [ctest args...]
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${SANITIZE_BUILD_JOBS:-$(nproc)}"
flags="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
cmake --build build-asan -j "$jobs"
# detect_leaks stays on; third-party suppressions (if any) live in tests/fuzz/lsan.supp.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
[ -f tests/fuzz/lsan.supp ] && export LSAN_OPTIONS="suppressions=$PWD/tests/fuzz/lsan.supp"
ctest --test-dir build-asan --output-on-failure -j "$(nproc)" --timeout 1800 "$@"
