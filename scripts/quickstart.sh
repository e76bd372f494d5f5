#!/usr/bin/env bash
# Sets up, builds and runs the default study: installs the Debian packages (scripts/setup.sh),
# builds the release preset and the Python module (installed for Debian's /usr/bin/python3:
# `import rdea`, docs/python.md), runs the study and writes its summary and figures.
# Usage: scripts/quickstart.sh [STUDY.json]   (default: studies/quick.json, the random discrete
# element analysis of a 2,000-particle rock sample, a few minutes on 2 cores). Running it again
# continues (--resume) the same study instead of starting over.
set -euo pipefail
cd "$(dirname "$0")/.."
study=${1:-studies/quick.json}
jobs=$(nproc 2>/dev/null || echo 2)

./scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs" --target rdea rdea_python
cmake --install build/release --component python >/dev/null
./build/release/apps/rdea run "$study" --resume
