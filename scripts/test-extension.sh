#!/usr/bin/env bash
# The packages as users install them (tests/extension/run_extension.py): the extension zip in
# the bpy wheels 4.5 and 5.0 through Blender's extension installer, the 3.x zip in Debian's
# Blender 3.4.1, each with fresh user settings; every check fails the run, none is skipped.
set -uo pipefail
cd "$(dirname "$0")/.."
source scripts/cache-dir.sh
export UOS_BUILD_DIR=$(realpath "${UOS_BUILD_DIR:-build}")
failed=()
bash scripts/install-bpy.sh 4.5 5.0 || failed+=("bpy install")
run() {  # NAME COMMAND...: with user resources in a temporary folder
  local user
  user=$(mktemp -d)
  echo "== extension: $1"
  BLENDER_USER_RESOURCES=$user "${@:2}" || failed+=("$1")
  rm -rf "$user"
}
run 3.4 blender -b --factory-startup --python-exit-code 1 --python tests/extension/run_extension.py
for v in 4.5 5.0; do
  run "$v" "$UOS_CACHE/bpy-$v/bin/python" tests/extension/run_extension.py
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "FAILED extension installs: ${failed[*]}"
  exit 1
fi
