# Benchmarks: report, never fail on time.

# depthsim's render_camera against raw Embree packets on the same rays (the
# foundation issue's benchmark). The smoke test runs it once, untimed in effect: it
# fails only if the benchmark cannot run or depthsim's ground truth disagrees with
# the raw Embree hits, never on speed.
add_executable(depthsim_bench_render
    render_benchmark.cpp bench_scene.cpp bench_timing.cpp raw_embree_trace.cpp)
target_include_directories(depthsim_bench_render PRIVATE ${DEPTHSIM_SOURCE_ROOT})
target_link_libraries(depthsim_bench_render PRIVATE
    depthsim_sensors depthsim_scenes depthsim_sim embree TBB::tbb depthsim_warnings)
target_compile_definitions(depthsim_bench_render PRIVATE
    DEPTHSIM_TEST_DATA_DIR="${DEPTHSIM_TEST_DATA_DIR}")
add_test(NAME bench_render_smoke COMMAND depthsim_bench_render --quick)

# The light-transport issue's benchmark: render_image path tracing a 640x480 frame
# (1 and 3 bounces) against raw Embree loops tracing the same number of incoherent
# rays on the same scene. The smoke test runs it once at 160x120; it fails only if the
# benchmark cannot run or render_image's ray counts change between runs, never on speed.
add_executable(depthsim_bench_path
    path_benchmark.cpp path_rays.cpp bench_scene.cpp bench_timing.cpp raw_embree_trace.cpp)
target_include_directories(depthsim_bench_path PRIVATE ${DEPTHSIM_SOURCE_ROOT})
target_link_libraries(depthsim_bench_path PRIVATE
    depthsim_sensors depthsim_scenes depthsim_sim embree TBB::tbb depthsim_warnings)
target_compile_definitions(depthsim_bench_path PRIVATE
    DEPTHSIM_TEST_DATA_DIR="${DEPTHSIM_TEST_DATA_DIR}")
add_test(NAME bench_path_smoke COMMAND depthsim_bench_path --quick)

# The ToF issue's benchmark: the tof_cw sensor's whole capture (3 frequencies x 4
# taps, noise on) in frames per second, 640x480 direct only and 320x240 with 2
# bounces x 16 spp, the latter against raw Embree loops tracing the same number of
# incoherent rays. The smoke test runs it once at a quarter of the resolution; it
# fails only if the benchmark cannot run or repeated captures differ.
add_executable(depthsim_bench_tof
    tof_benchmark.cpp path_rays.cpp bench_scene.cpp bench_timing.cpp raw_embree_trace.cpp)
target_include_directories(depthsim_bench_tof PRIVATE ${DEPTHSIM_SOURCE_ROOT})
target_link_libraries(depthsim_bench_tof PRIVATE
    depthsim_sensors depthsim_scenes depthsim_sim embree TBB::tbb depthsim_warnings)
target_compile_definitions(depthsim_bench_tof PRIVATE
    DEPTHSIM_TEST_DATA_DIR="${DEPTHSIM_TEST_DATA_DIR}")
add_test(NAME bench_tof_smoke COMMAND depthsim_bench_tof --quick)

# The stereo issue's benchmark: our SGM against OpenCV's StereoSGBM (MODE_SGBM_3WAY and
# MODE_HH) at 640x480 with 64 and 128 disparities, time and bad-1.0 on the same synthetic
# pair. The smoke test runs it once at 160x120; it fails only if repeated runs differ or
# our bad-1.0 is above 10% (a wrong result), never on speed.
add_executable(depthsim_bench_stereo stereo_benchmark.cpp bench_timing.cpp)
target_include_directories(depthsim_bench_stereo PRIVATE ${DEPTHSIM_SOURCE_ROOT})
target_link_libraries(depthsim_bench_stereo PRIVATE
    depthsim_estimators depthsim_sim ${OpenCV_LIBS} TBB::tbb depthsim_warnings)
add_test(NAME bench_stereo_smoke COMMAND depthsim_bench_stereo --quick)

# The structured-light benchmark: a 42-pattern stack from one path-tracing pass
# against one render per pattern (640x480 direct, 320x240 with 3 bounces), and the
# structured_light sensor's whole capture. The smoke test runs it once at a quarter
# of the resolution; it fails only if the one-pass stack and the per-pattern renders
# differ by more than rounding, never on speed.
add_executable(depthsim_bench_sl
    sl_benchmark.cpp bench_scene.cpp bench_timing.cpp)
target_include_directories(depthsim_bench_sl PRIVATE ${DEPTHSIM_SOURCE_ROOT})
target_link_libraries(depthsim_bench_sl PRIVATE
    depthsim_sensors depthsim_scenes depthsim_sim TBB::tbb depthsim_warnings)
target_compile_definitions(depthsim_bench_sl PRIVATE
    DEPTHSIM_TEST_DATA_DIR="${DEPTHSIM_TEST_DATA_DIR}")
add_test(NAME bench_sl_smoke COMMAND depthsim_bench_sl --quick)
# The structured-light issue's benchmark: Gray-code decoding at 640x480 and 1280x720
# against OpenCV's structured_light::GrayCodePattern (test/benchmark-only dependency) on
# the same images in the same run. The smoke test runs it once at 160x120; it fails only
# if the two decoders disagree, never on speed.
add_executable(depthsim_bench_structured_light structured_light_benchmark.cpp bench_timing.cpp)
target_include_directories(depthsim_bench_structured_light PRIVATE ${DEPTHSIM_SOURCE_ROOT})
target_link_libraries(depthsim_bench_structured_light PRIVATE
    depthsim_estimators depthsim_sensors depthsim_sim opencv_core opencv_structured_light
    TBB::tbb depthsim_warnings)
add_test(NAME bench_structured_light_smoke COMMAND depthsim_bench_structured_light --quick)

# The moving-scenes issue's benchmark: a motion-blurred frame against a still one at the same
# samples per pixel, ground truth with flow against without, and posing the scene. The smoke
# test runs it once at a quarter of the resolution; it fails only if a still scene renders
# other bytes over an exposure than directly, never on speed.
add_executable(depthsim_bench_motion motion_benchmark.cpp bench_scene.cpp bench_timing.cpp)
target_include_directories(depthsim_bench_motion PRIVATE ${DEPTHSIM_SOURCE_ROOT})
target_link_libraries(depthsim_bench_motion PRIVATE
    depthsim_sensors depthsim_scenes depthsim_sim TBB::tbb depthsim_warnings)
target_compile_definitions(depthsim_bench_motion PRIVATE
    DEPTHSIM_TEST_DATA_DIR="${DEPTHSIM_TEST_DATA_DIR}")
add_test(NAME bench_motion_smoke COMMAND depthsim_bench_motion --quick)
