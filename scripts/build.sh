#!/usr/bin/env bash
# Configure and build the library, the uos CLI, the Python module, the tests and benches.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${UOS_BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DUOS_BUILD_TESTS=ON -DUOS_BUILD_PYTHON=ON -DUOS_BUILD_BENCH=ON
cmake --build "$BUILD_DIR" -j"$(nproc)"
