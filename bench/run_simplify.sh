#!/usr/bin/env bash
# Bench of issue 3 on CGAL's bunny00, knot1 and hand (after scripts/build.sh):
#  1. sphericity clustering + redundant removal at sigma 0.97 / 0.95 / 0.93 beside thesis table 4.6
#     (dense models at resolutions whose sphere counts are near the thesis's);
#  2. budget fit at 48 / 64 / 256 / 1024 spheres: two-sided Hausdorff and mean distance (% of the
#     bounding-box diagonal) and volume IoU, plus the conservative fit.
# Usage: bash bench/run_simplify.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${UOS_BUILD_DIR:-build}/bin
DATA=$(mktemp -d)
trap 'rm -rf "$DATA"' EXIT
tar -xzf /usr/share/doc/libcgal-dev/data.tar.gz -C "$DATA" data/meshes/bunny00.off data/meshes/knot1.off data/meshes/hand.off
M=$DATA/data/meshes
echo "machine: $(nproc) cores"
echo "== clustering: model res dense | sigma 0.97 | 0.95 | 0.93 (spheres after redundant removal, clusters, seconds)"
echo "   thesis 4.6: rabbit 57,931 -> 7,766 / 5,048 / 3,283; knot 38,993 -> 2,838 / 1,061 / 763; hand 31,883 -> 3,391 / 2,319 / 1,491"
"$BIN/uos_bench_cluster" "$M/bunny00.off" 64
"$BIN/uos_bench_cluster" "$M/knot1.off" 64
"$BIN/uos_bench_cluster" "$M/hand.off" 48
echo "   larger inputs:"
"$BIN/uos_bench_cluster" "$M/bunny00.off" 128
"$BIN/uos_bench_cluster" "$M/bunny00.off" 200
echo "== budget fit"
"$BIN/uos_bench_fit" "$M/hand.off" 64 48 64 256 1024
"$BIN/uos_bench_fit" "$M/bunny00.off" 128 48 64 256 1024
"$BIN/uos_bench_fit" "$M/knot1.off" 128 48 64 256
echo "== conservative fit"
"$BIN/uos_bench_fit" "$M/hand.off" 64 48 256 --conservative
"$BIN/uos_bench_fit" "$M/bunny00.off" 128 64 256 1024 --conservative
