#!/usr/bin/env bash
# The C++ tests under AddressSanitizer + UBSan, then the readers' fuzzers (20 s each).
#
# Builds build-sanitize/ (clang -O1, UOS_SANITIZE=ON UOS_FUZZ=ON: scripts/fuzz.sh --build-only),
# runs a subset of the GoogleTest suite there with ctest, then scripts/fuzz.sh 20.
# The whole suite takes ~5.5 min at -O3 and 10-30 times longer per test under ASan + UBSan at
# -O1 (CGAL's and Eigen's templates), so a subset runs (below, about 3-4 min on 2 cores):
#   UOS_SANITIZE_TESTS=all  runs the full suite instead; UOS_SANITIZE_TESTS=REGEX a ctest -R regex.
set -uo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${UOS_SANITIZE_BUILD_DIR:-build-sanitize}
export UOS_SANITIZE_BUILD_DIR=$BUILD_DIR

# The subset (ctest regexes on Suite.Test names from gtest_discover_tests): whole suites of the
# readers and writers, the sphere-set operations, simplification, Delaunay and the conversion
# routes, every suite's bad-input test, minus the tests that take over ~30 s under ASan
# (measured on 2 busy cores: MeshVertexRoute 240 s, the Delaunay lattice 116 s, fits, matching,
# morphs, the bunny-sized conversions and simplifications 70-600+ s each; the whole suite would
# take well over an hour). New tests in these suites join automatically.
SUBSET='^((MeshIo|AssimpReader|PointCloudIo|VdbRead|SurfaceMeshes|UnionMeasures|UnionIndex|UnionIou|UnionSurface|UnionMesh|BlobbyMesh|SphereFeatures|FeatureDistance|SphereParts|TransformFit|RedundantSpheres|SphericityClustering|SimplifySpheres|DelaunaySpheres|ConversionRoute|VolumeRoute[A-Za-z]*|AnalyticSolids/VolumeRoute|MeshRoute|RayCast|ScanVerification|Assignment|BoundaryPoints|MorphPath|ViewDirections|SurfaceDistance|OffReader|ObjReader|StlReader|PlyMeshReader|SphereIo|MeshPolygon|VdbLayout|RangeScan|TriangleMesh|MeshTopology|Progress|ClassifyByGrid|ClassifyByNormals|MeshOrientation|PowerNeighbours|VdbInterrupter|TextWords|PlyHeader|PlyValues)\.|[A-Za-z]+\.(BadInputIsAnError|BadInputThrows|RejectsBadInput|RejectsBadOptions|BadPointsAreClearErrors|BadMeshesAreClearErrors)$)'
SUBSET_EXCLUDE='^(UnionMeasures\.DegenerateLatticeSetAgreesWithAGrid|UnionMesh\.VolumeMatchesTheExactMeasureWithinOnePercent|BlobbyMesh\.CloseSpheresBlendAndFarOnesDoNot|SphereParts\.(FistFingersThumbAndPalmGetPartsOfTheirOwn|SimplifiedFistKeepsTheThumbApart)|RedundantSpheres\.(MatchesEnumeratedPowerCellsOnSmallSets|MatchesExactQpOnLargerSets|ClusteredBunnyKeepsItsUnion|TwoHundredThousandSpheres|MatchesBruteForceWithCoplanarAndCollinearCentres)|SphericityClustering\.CountNeverIncreasesWithSigma|SimplifySpheres\.(CountModeHitsTheTarget|CountModeRejectsUnreachableCounts|SigmaModeCountNeverIncreasesAsSigmaDecreases|ToleranceModeStaysWithinTheTolerance|SigmaModeContainsTheInputAndReachesAtMostTheBound)|DelaunaySpheres\.ALatticeGivesTheSameCellsInAnyOrder|MeshRoute\.(BunnyTheorem3AndCounts|DeterministicOnARealMesh)|RayCast\.(ClosedSolidsKeepTheirPoints|SheetsSeenFromBothSidesBecomeShells)|AnalyticSolids/VolumeRoute\..*/sphere)$'

echo "== sanitizer build ($BUILD_DIR)"
t0=$(date +%s)
bash scripts/fuzz.sh --build-only || exit 1
echo "sanitizer build: $(( $(date +%s) - t0 )) s"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/native/fuzz/lsan-suppressions.txt:print_suppressions=0}
command -v llvm-symbolizer >/dev/null || export ASAN_SYMBOLIZER_PATH=/usr/bin/llvm-symbolizer-14
failed=()

echo "== C++ tests under ASan + UBSan (ctest)"
t0=$(date +%s)
case "${UOS_SANITIZE_TESTS:-subset}" in
  all) select=() ;;
  subset) select=(-R "$SUBSET" -E "$SUBSET_EXCLUDE") ;;
  *) select=(-R "$UOS_SANITIZE_TESTS") ;;
esac
(cd "$BUILD_DIR" && ctest --output-on-failure -j"$(nproc)" --timeout 900 "${select[@]}") || failed+=("ctest")
echo "sanitized ctest: $(( $(date +%s) - t0 )) s"

echo "== fuzzing the readers (scripts/fuzz.sh 20)"
bash scripts/fuzz.sh 20 || failed+=("fuzz")

if [ ${#failed[@]} -gt 0 ]; then
  echo "test-sanitize: FAILED: ${failed[*]}"
  exit 1
fi
echo "test-sanitize: passed"
