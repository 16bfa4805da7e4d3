#!/usr/bin/env bash
# Configures and builds signmap into ./build (Ninja, RelWithDebInfo, -j2).
# Uses ccache when it is installed (scripts/setup.sh installs it): paths are
# made relative to the checkout, so rebuilds in any clone share the cache.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${SIGNMAP_BUILD_DIR:-build}
JOBS=${SIGNMAP_JOBS:-2}
LAUNCHER=()
if command -v ccache >/dev/null 2>&1; then
  export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=true
  LAUNCHER=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
if [ ! -f "$BUILD_DIR/build.ninja" ]; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "${LAUNCHER[@]}"
fi
cmake --build "$BUILD_DIR" -j "$JOBS"
