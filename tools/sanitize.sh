#!/bin/sh
# Builds the test suite with sanitizers (clang-14) and runs it; docs/tests.md
# "Sanitizers and fuzzing" says what runs where and why.
#
#   tools/sanitize.sh address   ASan + UBSan + LeakSanitizer, dir build-asan. The same
#                               build has libFuzzer's instrumentation and the fuzz
#                               targets (tests/fuzz), which tools/fuzz.sh runs.
#   tools/sanitize.sh thread    TSan, dir build-tsan: the libraries and the sim, sensors
#                               and estimators suites only (not the CLI), and of those the
#                               tests below that run every parallel loop at small sizes.
#
# Extra arguments go to every test executable (e.g. --gtest_filter='Sgm*'); -D...
# arguments to cmake. DEPTHSIM_ASAN_FILTER / DEPTHSIM_TSAN_FILTER replace the default
# gtest filters below. Set DEPTHSIM_SANITIZE_BUILD_ONLY=1 to build without running.
# Installs missing Debian packages first. Logs: DIR/sanitize-logs/<suite>.log.
set -eu
cd "$(dirname "$0")/.."

mode="${1:-}"
[ $# -gt 0 ] && shift
jobs="${DEPTHSIM_JOBS:-$(nproc)}"

case "$mode" in
address)
    dir=build-asan
    set -- -DDEPTHSIM_SANITIZE=address,undefined -DDEPTHSIM_FUZZ=ON "$@"
    ;;
thread)
    dir=build-tsan
    set -- -DDEPTHSIM_SANITIZE=thread "$@"
    ;;
*)
    echo "usage: tools/sanitize.sh address|thread [ctest arguments]" >&2
    exit 2
    ;;
esac
# Options for cmake (-D...) and for the test executables are told apart by their prefix.
cmake_args=""
gtest_args=""
for a in "$@"; do
    case "$a" in
    -D*) cmake_args="$cmake_args $a" ;;
    *) gtest_args="$gtest_args $a" ;;
    esac
done
jobs=$(( jobs > 2 ? 2 : jobs ))

# The tests left out, as gtest negative filters (docs/tests.md says why). Under ASan: the
# leaderboard runs, the schema tests (Python) and the browser tests (Chromium), which run
# little or none of our code; the Monte Carlo, chi-square and full-resolution tests that
# take over 2 s in Release (minutes under ASan), whose code their smaller siblings run; and
# the CLI tests that render the default scene at full size several times.
slow="Bsdf.GltfMetalAlbedoIsAtMostOne:Bsdf.GltfWhiteDielectricReflectsExactlyOneAtEveryAngle"
slow="$slow:Bsdf.PdfIntegratesToTheAcceptedFraction:Bsdf.SampledDirectionsFitPdfChiSquare"
slow="$slow:Bsdf.SampleWeightIsEvalCosOverPdf"
slow="$slow:CameraRadiometry.CameraEquationAndCosFourthFalloffEmergeFromTheGeometry"
slow="$slow:CameraRadiometry.PhotonTransferThroughTheWholeCameraGivesTheSystemGain"
slow="$slow:PixelModel.DsnuAndPrnuMeasuredAcrossTheImageMatchTheParameters"
slow="$slow:PixelModel.PhotonTransferSlopeEqualsSystemGain:Sampling.UniformConeHasUniformDensity"
slow="$slow:CwTofSensor.SquareWaveModulationShowsTheWigglingErrorHarmonicAnalysisPredicts"
slow="$slow:PlaneSweep.*:Projector.DefocusBlursAnEdgeByTheThinLensCircleOfConfusion"
slow="$slow:ThinLens.DefocusBlurHasTheThinLensDiameter:StereoRendered.*:SlDecoder.NoisyPhaseZOnAPlane"
slow="$slow:SlDecoder.ResultDoesNotDependOnThreadCount:ActiveStereo.*"
slow="$slow:MiddleburyExport.FilesReadBackWithOurReaderAndOpenCv"
slow="$slow:GltfImport.AvocadoTexturesAreDecodedInTheirColourSpaces"
slow="$slow:Cli.DefaultScene*:Cli.OneAndTwoThreadsGiveIdenticalBytes:Cli.FramesRangeIsHalfOpen*"
slow="$slow:StructuredLightEndToEnd.*:EstimateStereoCli.SameBytesOnOneAndTwoThreads"
slow="$slow:EstimateStereoCli.FivePathSinglePass:PlaneSweepCli.*"
# The memory-estimate test compares an estimate with the resident size a child render
# reaches, which ASan's shadow memory, redzones and quarantine change (it holds in Release).
slow="$slow:Sensors/MemoryEstimate.*"
# The signal and replaced-input fault tests render 8 to 12 frames three times each (the full
# disk and uncreatable folder cases, which run the same writing code, stay in).
slow="$slow:Signals/SignalTest.*:FaultTest.InputsReplacedWhileRenderingDoNotChangeTheRun"
asan_filter="-Leaderboard*:SceneSchema.*:ReportBrowser.*:$slow"
# Under TSan, a subset that runs every sim::parallel_for / parallel_invoke / TaskGroup call
# in sim, sensors and estimators (docs/tests.md has the table; a new parallel loop needs a
# test here): the wrappers; the camera model's ray table and the specular albedo table;
# every sensor's tile renderer, ground truth and pixel model; the stereo cost, aggregation,
# selection, checks, refinement and fill, both SGM schedules and the single pass's stripe
# pipeline; plane sweep; structured-light decoding; CW and pulsed ToF estimation. Left out
# within those suites: the full-size and Monte Carlo tests (as under ASan) and the two tests
# that run the whole stereo pipeline at every SIMD level (16 s), whose loops the others run.
tsan_sim="Parallel.*:SpecularAlbedo.*:Distortion.*:ScenePosed.*"
tsan_sensors="CameraRender.*:CameraRadiometry.*:PixelModel.*:ThinLens.*:Aperture.*"
tsan_sensors="$tsan_sensors:GltfRender.BoxFormsRenderIdenticalFrames:StereoRig.*:StereoMasks.*"
tsan_sensors="$tsan_sensors:StructuredLightSensor.*:PatternSignals.*:Projector.*:CwTofSensor.*"
tsan_sensors="$tsan_sensors:TofPulsed*:SpadCounting.*"
tsan_sensors="$tsan_sensors:RollingShutter.*:MotionBlur.*:FlowGroundTruth.*:TofInterference.*"
tsan_estimators="PlaneSweep.TexturelessPixelsAreInvalid:PlaneSweep.SameResultOnOneAndTwoThreads"
tsan_estimators="$tsan_estimators:All/Stereo*:Stereo*:Sgm*:SlDecoder.*:CwTof*:FlyingPixels.*"
tsan_estimators="$tsan_estimators:GatedRatio.*:DirectPeak.*:LucasKanade.*"
tsan_slow="CameraRadiometry.CameraEquationAndCosFourthFalloffEmergeFromTheGeometry"
tsan_slow="$tsan_slow:CameraRadiometry.PhotonTransferThroughTheWholeCameraGivesTheSystemGain"
tsan_slow="$tsan_slow:PixelModel.DsnuAndPrnuMeasuredAcrossTheImageMatchTheParameters"
tsan_slow="$tsan_slow:PixelModel.PhotonTransferSlopeEqualsSystemGain"
tsan_slow="$tsan_slow:ThinLens.DefocusBlurHasTheThinLensDiameter"
tsan_slow="$tsan_slow:Projector.DefocusBlursAnEdgeByTheThinLensCircleOfConfusion"
tsan_slow="$tsan_slow:CwTofSensor.SquareWaveModulationShowsTheWigglingErrorHarmonicAnalysisPredicts"
tsan_slow="$tsan_slow:StereoRendered.*:StereoMatcher.SameBitsOnEverySimdLevel"
tsan_slow="$tsan_slow:StereoRefinement.SameBitsOnEverySimdLevel"
tsan_filter="$tsan_sim:$tsan_sensors:$tsan_estimators-$tsan_slow"

./tools/install_deps.sh
launcher=""
if command -v ccache >/dev/null 2>&1; then launcher="-DCMAKE_CXX_COMPILER_LAUNCHER=ccache"; fi
# shellcheck disable=SC2086
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++-14 \
    -DDEPTHSIM_BUILD_BENCHMARKS=OFF -DDEPTHSIM_BUILD_EXAMPLES=OFF $launcher $cmake_args

# Every report stops the test that made it, with a stack; leaks are reported at exit.
supp="$(pwd)/tests/sanitizers"
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:abort_on_error=1:print_stacktrace=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:report_error_type=1"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$supp/tsan.supp:print_suppressions=0"

if [ "$mode" = address ]; then
    suites="sim scenes sensors estimators tools docs"
    cmake --build "$dir" --parallel "$jobs"
    filter="${DEPTHSIM_ASAN_FILTER:-$asan_filter}"
else
    suites="sim sensors estimators"
    cmake --build "$dir" --parallel "$jobs" --target depthsim_sim_tests depthsim_sensors_tests \
        depthsim_estimators_tests
    filter="${DEPTHSIM_TSAN_FILTER:-$tsan_filter}"
fi
if [ "${DEPTHSIM_SANITIZE_BUILD_ONLY:-0}" = 1 ]; then exit 0; fi

# Each suite runs as one process (not one per test as under ctest: the sanitizer runtimes
# and the libraries' start-up cost seconds per process), two suites at a time.
log="$dir/sanitize-logs"
mkdir -p "$log"
run_suite() {
    start=$(date +%s)
    rc=0
    # shellcheck disable=SC2086
    "$dir/tests/depthsim_$1_tests" --gtest_filter="$filter" $gtest_args >"$log/$1.log" 2>&1 || rc=$?
    echo "sanitize: $mode: depthsim_$1_tests: $(grep -o '[0-9]* tests\? from [0-9]* test suites\? ran' "$log/$1.log" |
        head -1), exit $rc, $(($(date +%s) - start)) s"
    if [ "$rc" != 0 ]; then
        grep -E '^\[  FAILED|ERROR: |SUMMARY: |runtime error' "$log/$1.log" | head -20 >&2
        return 1
    fi
}
failed=0
pids=""
lane=0
for suite in $suites; do
    run_suite "$suite" &
    pids="$pids $!"
    lane=$((lane + 1))
    if [ "$lane" -ge "$jobs" ]; then
        for p in $pids; do wait "$p" || failed=1; done
        pids=""
        lane=0
    fi
done
for p in $pids; do wait "$p" || failed=1; done
if [ "$failed" != 0 ]; then
    echo "sanitize: $mode: FAILED (logs in $log)" >&2
    exit 1
fi
echo "sanitize: $mode: ok"
