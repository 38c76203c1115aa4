#!/usr/bin/env bash
# Bench of issue 4 on CGAL's bunny00 and hand (after scripts/build.sh): matching two models
# with features at 1,024 x 1,024 and 4,096 x 4,096 spheres (targets: under 1 s and 15 s;
# the thesis took 1.5 minutes for 2,000 spheres). Similar shapes (bunny00 against bunny00
# converted on another grid) and different ones (bunny00 against hand).
# Usage: bash bench/run_match.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${UOS_BUILD_DIR:-build}/bin
DATA=$(mktemp -d)
trap 'rm -rf "$DATA"' EXIT
tar -xzf /usr/share/doc/libcgal-dev/data.tar.gz -C "$DATA" data/meshes/bunny00.off data/meshes/hand.off
M=$DATA/data/meshes
echo "machine: $(nproc) cores"
echo "== model A x model B, spheres | prepare (features, moments, enclosing sphere) | certified optimal matching"
"$BIN/uos_bench_match" "$M/bunny00.off" "$M/hand.off" 96 1024 4096
"$BIN/uos_bench_match" "$M/bunny00.off" "$M/bunny00.off" 96 1024 4096 --second-resolution 80
