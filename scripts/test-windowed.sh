#!/usr/bin/env bash
# The tests that need a window (tests/windowed/run_windowed.py: undo of Convert, Simplify and
# Morph; Convert in the background, stopped by a simulated Esc; a screenshot of the sidebar, kept
# as build/windowed/sidebar.png), in Debian's Blender 3.4.1 under Xvfb. A factory-settings .blend is opened so that no splash screen covers it.
set -uo pipefail
cd "$(dirname "$0")/.."
export UOS_BUILD_DIR=$(realpath "${UOS_BUILD_DIR:-build}")
mkdir -p "$UOS_BUILD_DIR/windowed"
START=$UOS_BUILD_DIR/windowed/start.blend
blender -b --factory-startup --python-expr "import bpy; bpy.ops.wm.save_as_mainfile(filepath='$START')" >/dev/null ||
  exit 1
timeout 600 xvfb-run -a -s "-screen 0 1280x800x24" blender --factory-startup --enable-event-simulate "$START" \
  --python tests/windowed/run_windowed.py
