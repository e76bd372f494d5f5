#!/usr/bin/env bash
# Functions longer than MAX lines (default 80) in the given folders (default apps uq), by
# clang-tidy's readability-function-size on a compile database without precompiled headers.
# Usage: scripts/function_sizes.sh [MAX] [FOLDER...]; exit 1 if any function is longer.
set -euo pipefail
cd "$(dirname "$0")/.."
max=${1:-80}
shift || true
folders=("${@:-apps uq}")
cmake -S . -B build/tidy -G Ninja -DCMAKE_BUILD_TYPE=Release -DRDEA_PCH=OFF -DCMAKE_EXPORT_COMPILE_COMMANDS=ON >/dev/null
mapfile -t files < <(find ${folders[@]} -name '*.cpp' | sort)
found=0
for f in "${files[@]}"; do
  out=$(clang-tidy -p build/tidy --quiet --extra-arg=-Wno-unknown-warning-option --checks='-*,readability-function-size' \
        --config="{CheckOptions: [{key: readability-function-size.LineThreshold, value: $max}]}" "$f" 2>/dev/null |
        grep -E "warning: function .* exceeds" || true)
  if [[ -n $out ]]; then
    echo "$out"
    found=1
  fi
done
((found == 0)) && echo "no function over $max lines in ${folders[*]}"
exit $found
