#!/usr/bin/env bash
# Bench of the winding-number route (issue 12): per-stage seconds, counts and peak memory of
# bunny00 at 128 and 256, the bunny with 10% of its faces punched out at 128 (winding against
# today's ray casting), CGAL's open meshes (holes, a 20k-triangle dragon, a 26k-triangle character
# with 64 border edges), 200,000 oriented samples of the bunny (the points' winding number and
# the scan route), and Blender's Suzanne through the add-on.
# One process per row, so peak memory is that run's.  Usage: bash bench/run_winding.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${UOS_BUILD_DIR:-build}
BIN=$BUILD/bin/uos_bench_winding
DATA=$(mktemp -d)
trap 'rm -rf "$DATA"' EXIT
tar -xzf /usr/share/doc/libcgal-dev/data.tar.gz -C "$DATA" data/meshes/bunny00.off data/meshes/mech-holes-shark.off \
  data/meshes/elephant-with-holes.off data/meshes/ChineseDragon-10kv.off data/meshes/mannequin-devil.off
M=$DATA/data/meshes
echo "$(nproc) cores; stage seconds, then the wall time of the library call and peak memory"
"$BIN" "$M/bunny00.off" 128 volume
"$BIN" "$M/bunny00.off" 128 winding
"$BIN" "$M/bunny00.off" 256 winding
"$BIN" "$M/bunny00.off" 128 winding 0.1
"$BIN" "$M/bunny00.off" 128 raycast 0.1
"$BIN" "$M/mech-holes-shark.off" 128 winding
"$BIN" "$M/mech-holes-shark.off" 128 raycast
"$BIN" "$M/elephant-with-holes.off" 128 winding
"$BIN" "$M/elephant-with-holes.off" 128 raycast
"$BIN" "$M/ChineseDragon-10kv.off" 128 winding
"$BIN" "$M/ChineseDragon-10kv.off" 128 raycast
"$BIN" "$M/mannequin-devil.off" 128 winding
"$BIN" "$M/mannequin-devil.off" 128 raycast
"$BIN" "$M/bunny00.off" 128 points-winding:200000
"$BIN" "$M/bunny00.off" 128 points-scan:200000
UOS_BUILD_DIR=$(realpath "$BUILD") blender -b --factory-startup --python bench/bench_suzanne.py -- 64 128 2>/dev/null |
  grep '^suzanne'
