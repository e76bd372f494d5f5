#!/usr/bin/env bash
# Refreshes tests/ctest_costs/ (each test's time, set as its CTest COST so that CTest starts the
# costliest first: tests/CMakeLists.txt) from the builds of a clean-clone run of scripts/test.sh:
#   scripts/update_test_costs.sh /path/to/clean/clone
set -euo pipefail
cd "$(dirname "$0")/.."
from=${1:?usage: scripts/update_test_costs.sh CLONE (a checkout that ran scripts/test.sh)}
for preset in release fuzz tsan; do
  # CTest's lines are "name runs seconds"; those after '---' name the tests that failed in that run.
  sed -e '/^---$/,$d' "$from/build/$preset/Testing/Temporary/CTestCostData.txt" |
    sed -E 's/^(.*) [0-9]+ ([0-9.eE+-]+)$/\2\t\1/' > "tests/ctest_costs/$preset.txt"
done
