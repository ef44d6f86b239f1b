#!/usr/bin/env bash
# Installs missing packages, then configures and builds Lumina in Release into build/
# (CMakePresets.json's "release" presets).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/deps.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake --preset release >/dev/null
cmake --build --preset release -j"$jobs"
