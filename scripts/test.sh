#!/usr/bin/env bash
# Quick start, step 2: set up, build, and run the whole test suite (the "release" test preset).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
jobs=$(nproc 2>/dev/null || echo 2)
ctest --preset release -j"$jobs" "$@"
