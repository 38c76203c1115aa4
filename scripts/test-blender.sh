#!/usr/bin/env bash
# The add-on's headless suite (tests/blender) on every Blender the add-on supports, one after
# the other: Debian's Blender 3.4.1, and the bpy wheels 4.5 LTS and 5.0 (scripts/install-bpy.sh).
# Each run checks it got the version it names (UOS_EXPECT_BLENDER), so none can be skipped
# silently; a version that cannot be installed or started fails the run.
# Usage: bash scripts/test-blender.sh [PYTEST_ARGS...]
set -uo pipefail
cd "$(dirname "$0")/.."
source scripts/cache-dir.sh
export UOS_BUILD_DIR=$(realpath "${UOS_BUILD_DIR:-build}")
failed=()
bash scripts/install-bpy.sh 4.5 5.0 || failed+=("bpy install")

echo "== Blender 3.4 (Debian)"
UOS_EXPECT_BLENDER=3.4 blender -b --factory-startup --python-exit-code 1 --python tests/blender/run_tests.py -- "$@" ||
  failed+=("3.4")
for v in 4.5 5.0; do
  echo "== Blender $v (bpy wheel)"
  UOS_EXPECT_BLENDER=$v "$UOS_CACHE/bpy-$v/bin/python" tests/blender/run_tests.py -- "$@" || failed+=("$v")
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "FAILED Blender versions: ${failed[*]}"
  exit 1
fi
