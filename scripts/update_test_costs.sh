#!/usr/bin/env bash
# Refreshes tests/ctest_costs/ (the test times scripts/test.sh seeds a clean build with, so that
# CTest starts the costliest first) from the builds of a clean-clone run of scripts/test.sh:
#   scripts/update_test_costs.sh /path/to/clean/clone
set -euo pipefail
cd "$(dirname "$0")/.."
from=${1:?usage: scripts/update_test_costs.sh CLONE (a checkout that ran scripts/test.sh)}
for preset in release fuzz tsan; do
  # The lines after '---' name the tests that failed in that run: not a cost.
  sed '/^---$/,$d' "$from/build/$preset/Testing/Temporary/CTestCostData.txt" > "tests/ctest_costs/$preset.txt"
done
