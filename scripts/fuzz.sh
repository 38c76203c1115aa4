#!/usr/bin/env bash
# Fuzz the library's file readers: scripts/fuzz.sh [SECONDS_PER_TARGET] (default 60).
#
# Configures and builds build-sanitize/ (clang, -O1, ASan + UBSan, libFuzzer targets of
# native/fuzz: UOS_SANITIZE=ON UOS_FUZZ=ON), writes the seed corpus (scripts/fuzz_seeds.py,
# build-sanitize/fuzz-corpus/<target>/, rewritten every run), then runs each target for the
# given time. Each target keeps its working corpus in the cache folder
# ($UOS_CACHE/fuzz-corpus/<target>, scripts/cache-dir.sh), so a run builds on the previous
# ones; crashes, leaks, timeouts and out-of-memory inputs are saved in
# build-sanitize/fuzz-findings/<target>/ with the log. Prints a table and exits nonzero when
# any target found something.
#   scripts/fuzz.sh --build-only   configure and build build-sanitize/ only (scripts/test-sanitize.sh)
# Environment: UOS_SANITIZE_BUILD_DIR (default build-sanitize), UOS_FUZZ_TARGETS (a subset,
# space separated), UOS_FUZZ_ARGS (more libFuzzer flags, e.g. "-fork=2 -ignore_crashes=1"),
# UOS_FUZZ_SKIP_BUILD=1 (run what is built: e.g. two runs side by side on disjoint targets).
set -uo pipefail
cd "$(dirname "$0")/.."
source scripts/cache-dir.sh
BUILD_DIR=${UOS_SANITIZE_BUILD_DIR:-build-sanitize}

build() {
  local launcher=()
  if command -v ccache >/dev/null; then
    export CCACHE_DIR=${CCACHE_DIR:-$UOS_CACHE/ccache}
    export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD} CCACHE_MAXSIZE=${CCACHE_MAXSIZE:-8G}
    # line tables are debug info, for which ccache hashes the build folder by default: a
    # clone elsewhere should hit the same entries (only the recorded compile folder differs)
    export CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-true}
    launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  fi
  # -O1 keeps ASan's overhead low and compiles fast; line tables are all the sanitizers'
  # stack traces need (full -g triples the object size of the CGAL-heavy sources).
  cmake -S . -B "$BUILD_DIR" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG" \
    -DUOS_SANITIZE=ON -DUOS_FUZZ=ON -DUOS_BUILD_TESTS=ON -DUOS_BUILD_PYTHON=OFF -DUOS_BUILD_BENCH=OFF \
    "${launcher[@]}" >"$BUILD_DIR/configure.log" 2>&1 \
    || { cat "$BUILD_DIR/configure.log"; echo "fuzz.sh: cmake configure failed"; return 1; }
  cmake --build "$BUILD_DIR" -j"$(nproc)" || { echo "fuzz.sh: build failed"; return 1; }
}

if [ "${1:-}" = "--build-only" ]; then
  mkdir -p "$BUILD_DIR"
  build
  exit $?
fi

SECONDS_PER_TARGET=${1:-60}
TARGETS=(${UOS_FUZZ_TARGETS:-fuzz_sphere_ply fuzz_mesh_off fuzz_mesh_obj fuzz_mesh_ply fuzz_mesh_stl fuzz_point_cloud_ply fuzz_vdb})
mkdir -p "$BUILD_DIR"
[ "${UOS_FUZZ_SKIP_BUILD:-0}" = 1 ] || build || exit 1
BUILD_DIR=$(realpath "$BUILD_DIR")
/usr/bin/python3 scripts/fuzz_seeds.py "$BUILD_DIR" || { echo "fuzz.sh: writing the seeds failed"; exit 1; }

# Leak checking stays on (OpenVDB's and TBB's one-time allocations are reachable from
# globals, so LeakSanitizer does not report them). Symbolized stacks need llvm-symbolizer.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/native/fuzz/lsan-suppressions.txt:print_suppressions=0}
command -v llvm-symbolizer >/dev/null || export ASAN_SYMBOLIZER_PATH=/usr/bin/llvm-symbolizer-14
failed=0
rows=()
for t in "${TARGETS[@]}"; do
  exe=$BUILD_DIR/bin/fuzz/$t
  corpus=$UOS_CACHE/fuzz-corpus/$t
  seeds=$BUILD_DIR/fuzz-corpus/$t
  findings=$BUILD_DIR/fuzz-findings/$t
  mkdir -p "$corpus" "$findings"
  log=$findings/last-run.log
  echo "== $t: ${SECONDS_PER_TARGET}s (corpus $corpus, seeds $seeds)"
  # New inputs go into the first folder (the working corpus); the seeds are read too.
  # shellcheck disable=SC2086
  "$exe" -max_total_time="$SECONDS_PER_TARGET" -rss_limit_mb=2048 -max_len=65536 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="$findings/" ${UOS_FUZZ_ARGS:-} "$corpus" "$seeds" >"$log" 2>&1
  rc=$?
  # the targets' temporary files (/dev/shm/uos-fuzz-<name>-<pid>.<ext>) of processes that are gone
  for f in /dev/shm/uos-fuzz-*; do
    [ -e "$f" ] || continue
    pid=${f##*-}; pid=${pid%%.*}
    kill -0 "$pid" 2>/dev/null || rm -f "$f"
  done
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | awk '{s+=$2} END {print s+0}')
  size=$(find "$corpus" -type f | wc -l)
  result=ok
  if [ $rc -ne 0 ] || grep -qE '^==[0-9]+==ERROR|ERROR: libFuzzer|SUMMARY: (Address|Leak|UndefinedBehavior)Sanitizer|runtime error:|==uos-fuzz== FINDING' "$log"; then
    failed=1
    if grep -q 'ERROR: libFuzzer: timeout' "$log"; then result=timeout
    elif grep -qE 'ERROR: libFuzzer: (out-of-memory|malloc limit)|allocation-size-too-big|out-of-memory' "$log"; then result=out-of-memory
    elif grep -q 'LeakSanitizer' "$log"; then result=leak
    elif grep -q 'runtime error:' "$log"; then result=undefined-behaviour
    elif grep -q '==uos-fuzz== FINDING' "$log"; then result=finding
    elif grep -q 'AddressSanitizer' "$log"; then result=asan-$(grep -om1 'AddressSanitizer: [a-z-]*' "$log" | awk '{print $2}')
    elif grep -q 'uncaught exception\|terminate called' "$log"; then result=uncaught-exception
    else result="crash(rc=$rc)"; fi
    artifact=$(grep -oE 'Test unit written to [^ ]+' "$log" | tail -1 | awk '{print $5}')
    [ -n "$artifact" ] && result="$result: $artifact"
    echo "   $result (log: $log)"
    grep -m1 -A12 -E '^==[0-9]+==ERROR|runtime error:|==uos-fuzz== FINDING|uncaught exception|ERROR: libFuzzer' "$log" | sed 's/^/   | /'
  fi
  rows+=("$(printf '%-22s %12s %8s  %s' "$t" "$execs" "$size" "$result")")
done
echo
printf '%-22s %12s %8s  %s\n' target executions corpus result
for r in "${rows[@]}"; do echo "$r"; done
if [ $failed -ne 0 ]; then
  echo "fuzz.sh: findings above (inputs and logs in $BUILD_DIR/fuzz-findings/)"
  exit 1
fi
echo "fuzz.sh: no findings in ${#TARGETS[@]} targets x ${SECONDS_PER_TARGET}s"
