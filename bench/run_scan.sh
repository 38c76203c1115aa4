#!/usr/bin/env bash
# Bench of issue 6 (after scripts/build.sh): the ray-cast route on CGAL's bunny00 (closed) and
# holes / elephant-with-holes (open), and a simulated range scan of bunny00 from K scanner
# positions (spacing = longest side / 128, convert_scan with sight lines), for K = 6, 10, 14, 26
# views. One Markdown table row per (model, K), each from a fresh process so that the peak
# RSS (VmHWM) is that run's. Columns: rays cast (views x lattice points inside the disc, as
# ray_cast_mesh casts them; for the scan, every ray of the scanners' grids), boundary points
# (hits), the spheres of each stage, seconds per stage (ConvertResult::stage_seconds; for the
# scan "ray cast" is the simulated scanning), the total wall seconds of the conversion, peak
# RSS, and the quality: two-sided Hausdorff and each direction in ray spacings h, and the
# spheres whose surface reaches beyond 3 h from the mesh with the largest of their radii
# (union_mesh_distance; this measuring is not in any timing column). The last column gives
# the sampling used: the mesh at h/2, the union at h/2 unless its spheres would need more
# than BUDGET samples (every sphere is sampled all over, at least 12 points, and the
# Delaunay spheres inside a closed model overlap heavily: at h/2 the bunny at 64 would need
# ~2e8, at 128 over 1e9), then coarser. A coarse union sampling inflates mesh->union (and so
# the Hausdorff) by up to about its spacing; union->mesh and the stray spheres (each
# sampled with at least 12 points) stay meaningful.
# Usage: bash bench/run_scan.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${UOS_BUILD_DIR:-build}/bin/uos_bench_scan
DATA=$(mktemp -d)
trap 'rm -rf "$DATA"' EXIT
tar -xzf /usr/share/doc/libcgal-dev/data.tar.gz -C "$DATA" data/meshes/bunny00.off data/meshes/holes.off \
  data/meshes/elephant-with-holes.off
M=$DATA/data/meshes
VIEWS="6 10 14 26"
echo "machine: $(nproc) cores"
echo
"$BIN" --header
BUDGET=${BUDGET:-8e6}
row() { nice "$BIN" "$@" --budget "$BUDGET" || echo "| $(basename "$2") | $1 $3 | $4 | failed |"; }
# Measuring is slow on the dense sets (each sphere tested at >= 12 points: 20 s for the
# bunny at 128 from 6 views, 44 s from 10, 72 s from 14), so the bunny at 128 and the scan
# (about as dense) are measured at K = 6 and 10 only: "not measured" rows are timings only.
# Open meshes at 128 run in seconds, so both sizes are kept (no run near 60 s: the slowest
# conversion is the bunny at 128 from 26 views, 53 s, 51 of them verification). Whole
# script: 5.5 minutes on 2 cores.
dense() { if [ "$1" -le 10 ]; then echo; else echo --no-quality; fi; }
for k in $VIEWS; do row raycast "$M/bunny00.off" 128 "$k" $(dense "$k"); done
for k in $VIEWS; do row raycast "$M/bunny00.off" 64 "$k"; done
for k in $VIEWS; do row raycast "$M/holes.off" 64 "$k"; done
for k in $VIEWS; do row raycast "$M/holes.off" 128 "$k"; done
for k in $VIEWS; do row raycast "$M/elephant-with-holes.off" 64 "$k"; done
for k in $VIEWS; do row raycast "$M/elephant-with-holes.off" 128 "$k"; done
for k in $VIEWS; do row scan "$M/bunny00.off" 128 "$k" $(dense "$k"); done
