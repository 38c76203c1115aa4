#!/usr/bin/env bash
# The add-on's headless suite (tests/blender) on every Blender the add-on supports, one after
# the other: Debian's Blender 3.4.1, and the bpy wheels 4.5 LTS and 5.0 (scripts/install-bpy.sh).
# Each run checks it got the version it names (UOS_EXPECT_BLENDER), so none can be skipped
# silently; a version that cannot be installed or started fails the run.
# Usage: bash scripts/test-blender.sh [PYTEST_ARGS...]
set -uo pipefail
cd "$(dirname "$0")/.."
source scripts/blender-versions.sh
failed=()
bash scripts/install-bpy.sh "${BPY_VERSIONS[@]}" || failed+=("bpy install")
for v in "${BLENDER_VERSIONS[@]}"; do
  echo "== Blender $v"
  UOS_EXPECT_BLENDER=$v run_in_blender "$v" tests/blender/run_tests.py "$@" || failed+=("$v")
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "FAILED Blender versions: ${failed[*]}"
  exit 1
fi
