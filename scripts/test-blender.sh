#!/usr/bin/env bash
# The add-on's headless suite (tests/blender) on every Blender the add-on supports: Debian's
# Blender 3.4.1, and the bpy wheels 4.5 LTS and 5.0 (scripts/install-bpy.sh). The versions run
# at the same time (each uses about 1.5 cores, and none touches another's files: each has its
# own pytest folder); their logs are printed one after the other when all are done.
# Each run checks it got the version it names (UOS_EXPECT_BLENDER), so none can be skipped
# silently; a version that cannot be installed or started fails the run.
# Usage: bash scripts/test-blender.sh [PYTEST_ARGS...]
set -uo pipefail
cd "$(dirname "$0")/.."
source scripts/blender-versions.sh
failed=()
bash scripts/install-bpy.sh "${BPY_VERSIONS[@]}" || failed+=("bpy install")
logs=$(mktemp -d)
trap 'rm -rf "$logs"' EXIT
declare -A pid
for v in "${BLENDER_VERSIONS[@]}"; do
  UOS_EXPECT_BLENDER=$v run_in_blender "$v" tests/blender/run_tests.py --basetemp="$logs/tmp-$v" "$@" \
    > "$logs/$v.log" 2>&1 &
  pid[$v]=$!
done
for v in "${BLENDER_VERSIONS[@]}"; do
  wait "${pid[$v]}" || failed+=("$v")
  echo "== Blender $v"
  cat "$logs/$v.log"
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "FAILED Blender versions: ${failed[*]}"
  exit 1
fi
