#!/usr/bin/env bash
# Configure and build the library, the uos CLI, the Python module, the tests and benches.
# Compiles go through ccache (kept in the cache folder, scripts/cache-dir.sh) when it is
# installed, so a rebuild of an unchanged tree (a CI run on a fresh clone) takes a minute or two.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/cache-dir.sh
BUILD_DIR=${UOS_BUILD_DIR:-build}
LAUNCHER=()
if command -v ccache >/dev/null; then
  export CCACHE_DIR=${CCACHE_DIR:-$UOS_CACHE/ccache}
  # a clone in another folder hits the same cache entries
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD} CCACHE_MAXSIZE=${CCACHE_MAXSIZE:-8G}
  LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DUOS_BUILD_TESTS=ON -DUOS_BUILD_PYTHON=ON \
  -DUOS_BUILD_BENCH=ON "${LAUNCHER[@]}"
cmake --build "$BUILD_DIR" -j"$(nproc)"
