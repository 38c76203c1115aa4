#!/usr/bin/env bash
# The main job: install, build, then headless Blender converts the Stanford bunny (CGAL's
# bunny00.off; Blender's monkey when that is missing) with the add-on and writes
# out/bunny_uos.blend and a Cycles render out/bunny_uos.png.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
export UOS_BUILD_DIR=$(realpath "${UOS_BUILD_DIR:-build}")
blender -b --factory-startup --python-exit-code 1 --python examples/convert_bunny.py -- --out "${1:-out}"
