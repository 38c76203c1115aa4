#!/usr/bin/env bash
# Blender as a Python module (the bpy wheels of the Python package index) for the add-on's
# tests on Blender 4.5 LTS and 5.0 beside Debian's 3.4: one venv per version on
# /usr/bin/python3 (3.11, the interpreter the uos module is built for), pinned by
# scripts/requirements/bpy-VERSION.txt, cached in $UOS_CACHE (default /var/cache/uos, or
# ~/.cache/uos when that is not writable). A rerun reuses a venv whose pins are unchanged.
# Usage: bash scripts/install-bpy.sh [VERSION...]   (default: 4.5 5.0); prints nothing on reuse.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/cache-dir.sh
CACHE=$UOS_CACHE
mkdir -p "$CACHE/pip"
versions=("$@")
[ ${#versions[@]} -gt 0 ] || versions=(4.5 5.0)
for v in "${versions[@]}"; do
  req=scripts/requirements/bpy-$v.txt
  [ -f "$req" ] || { echo "install-bpy: no pins for bpy $v ($req)" >&2; exit 1; }
  venv=$CACHE/bpy-$v
  if [ -x "$venv/bin/python" ] && cmp -s "$req" "$venv/.uos-requirements" 2>/dev/null; then
    continue
  fi
  echo "install-bpy: bpy $v into $venv"
  rm -rf "$venv"
  /usr/bin/python3 -m venv "$venv"
  "$venv/bin/pip" install -q --disable-pip-version-check --cache-dir "$CACHE/pip" -r "$req"
  "$venv/bin/python" -c "import bpy; assert bpy.app.version_string.startswith('$v'), bpy.app.version_string"
  cp "$req" "$venv/.uos-requirements"
done
