#!/usr/bin/env bash
# Configures and builds signmap into ./build (Ninja, RelWithDebInfo, -j2).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${SIGNMAP_BUILD_DIR:-build}
JOBS=${SIGNMAP_JOBS:-2}
if [ ! -f "$BUILD_DIR/build.ninja" ]; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
fi
cmake --build "$BUILD_DIR" -j "$JOBS"
