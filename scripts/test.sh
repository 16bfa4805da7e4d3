#!/usr/bin/env bash
# The whole test suite: set-up, build, then every CTest test (unit, service,
# integration, buf lint). Exits non-zero when anything fails.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
export OMP_THREAD_LIMIT=1
ctest --test-dir "${SIGNMAP_BUILD_DIR:-build}" --output-on-failure -j "${SIGNMAP_JOBS:-2}"
