#!/usr/bin/env bash
# Bench of the collision-grade sphere sets (issue 15): the conservative fit (its union holds the
# mesh's solid) on hand at 48 and bunny00 at 64 / 256 / 1024 spheres (dense spheres at 64 and
# 128 voxels on the longest side; two-sided Hausdorff, u->m = how far the union reaches outside
# the mesh, m->u = how far the mesh lies inside the union's surface, in % of the diagonal; IoU
# on a 256 grid), the example robot's table (examples/robot_spheres.py, 300 spheres), and the
# batch throughput in files per minute at 1 and 2 workers (bench/run_batch.py).
# Usage: bash bench/run_collision.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${UOS_BUILD_DIR:-build}
BIN=$BUILD/bin
DATA=$(mktemp -d)
trap 'rm -rf "$DATA"' EXIT
tar -xzf /usr/share/doc/libcgal-dev/data.tar.gz -C "$DATA" data/meshes/bunny00.off data/meshes/hand.off
M=$DATA/data/meshes
echo "machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "== conservative fit"
"$BIN/uos_bench_fit" "$M/hand.off" 64 48 --conservative
"$BIN/uos_bench_fit" "$M/bunny00.off" 128 64 256 1024 --conservative
echo "== robot (examples/robot_spheres.py, --budget 300)"
UOS_BUILD_DIR=$BUILD /usr/bin/python3 examples/robot_spheres.py --budget 300 --out "$DATA/robot" 2>/dev/null
echo "== batch"
/usr/bin/python3 bench/run_batch.py "$BUILD"
