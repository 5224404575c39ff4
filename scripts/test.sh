#!/usr/bin/env bash
# Builds what the tests need and runs the whole suite (unit, end-to-end, real meshes).
# Real-mesh tests read ICUTTER_DATA (default ../shared/data) and say when they skip.
# Usage: scripts/test.sh [build-dir]      (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${1:-build}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD_DIR"
cd "$BUILD_DIR"
ctest --output-on-failure -j2 --timeout 900
