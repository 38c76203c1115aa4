#!/usr/bin/env bash
# Bench of the mesh route: each stage's seconds, counts and peak memory on CGAL's bunny00
# at resolutions 64, 128 and 256 (one process per run, so peak RSS is per run).
# Usage: bash bench/run_convert.sh [MESH]   (after scripts/build.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${UOS_BUILD_DIR:-build}/bin/uos_bench_convert
MESH=${1:-}
if [ -z "$MESH" ]; then
  DATA=$(mktemp -d)
  trap 'rm -rf "$DATA"' EXIT
  tar -xzf /usr/share/doc/libcgal-dev/data.tar.gz -C "$DATA" data/meshes/bunny00.off
  MESH=$DATA/data/meshes/bunny00.off
fi
echo "mesh: $(basename "$MESH"), $(nproc) cores"
echo "res  boundary   spheres  stage seconds ... | wall (convert, excl. reading) and peak memory"
for r in 64 128 256; do "$BIN" "$MESH" "$r"; done
