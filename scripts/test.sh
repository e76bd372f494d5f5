#!/usr/bin/env bash
# Sets up, builds and tests rdea: Debian packages (scripts/setup.sh), a release build with
# -Wall -Wextra -Wpedantic -Werror, the unit, verification, validation and MPI tests, then the unit
# and verification tests again under AddressSanitizer + UndefinedBehaviorSanitizer. Exit status 0
# only if all of it passes.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)

./scripts/setup.sh

echo "== release build (warnings are errors)"
cmake --preset release -DRDEA_WERROR=ON >/dev/null
cmake --build --preset release -j "$jobs"

echo "== unit, verification, validation and MPI tests"
ctest --preset release -j "$jobs" -L 'unit|verification|validation|mpi'

echo "== unit and verification tests under ASan + UBSan"
cmake --preset asan >/dev/null
cmake --build --preset asan -j "$jobs" --target rdea rdea_unit_tests rdea_verification_tests
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --preset asan -j "$jobs" -L 'unit|verification'

echo "== all tests passed"
