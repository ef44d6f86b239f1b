#!/usr/bin/env bash
# Quick start, step 1: set up, build, and render the showcase to out/showcase.exr + .png.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
mkdir -p out
./build/lumina render scenes/showcase.json -o out/showcase.exr --preview out/showcase.png "$@"
