#!/usr/bin/env bash
# Sets up, builds and tests rdea: Debian packages (scripts/setup.sh), a release build with
# -Wall -Wextra -Wpedantic -Werror and the unit, verification, validation, MPI and Python tests
# (the module for Debian's python3, docs/python.md); then a
# clang build with AddressSanitizer + UndefinedBehaviorSanitizer (and libFuzzer coverage) running
# the unit and verification tests and a short fuzz of each fuzz target; then the threaded tests
# under ThreadSanitizer. Exit status 0 only if all of it passes. docs/reliability.md.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)

./scripts/setup.sh

echo "== release build (warnings are errors) [at ${SECONDS} s]"
cmake --preset release -DRDEA_WERROR=ON >/dev/null
cmake --build --preset release -j "$jobs"

echo "== unit, verification, validation, MPI and Python tests [at ${SECONDS} s]"
ctest --preset release -j "$jobs" -L 'unit|verification|validation|mpi|python'

echo "== unit and verification tests under ASan + UBSan (clang, preset fuzz) [at ${SECONDS} s]"
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$jobs" --target rdea rdea_unit_tests rdea_verification_tests \
  rdea_fuzz_study rdea_fuzz_geo rdea_fuzz_results_h5
# Left out here: the tests in tests/sanitizer_skip.txt (each with its time and its lighter twin
# that runs here); the release run above has them all.
skip=$(grep -v -e '^#' -e '^[[:space:]]*$' tests/sanitizer_skip.txt | sed -e 's/[][\\.*^$()+?{}|]/\\&/g' -e 's/^/^/' | paste -sd'|')
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 LSAN_OPTIONS=suppressions=$PWD/tests/lsan.supp \
UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --preset fuzz -j "$jobs" -L 'unit|verification' -E "$skip"

echo "== fuzzing: study validator, .geo reader, results.h5 reader (10 s each) [at ${SECONDS} s]"
./scripts/fuzz.sh 10

echo "== threaded tests under ThreadSanitizer (clang + libomp with Archer) [at ${SECONDS} s]"
cmake --preset tsan >/dev/null
cmake --build --preset tsan -j "$jobs" --target rdea rdea_thread_tests
TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/tests/tsan.supp" \
OMP_TOOL_LIBRARIES=/usr/lib/llvm-14/lib/libarcher.so \
  ctest --preset tsan -j "$jobs" -L threads

echo "== all tests passed [at ${SECONDS} s]"
