# depthsim_sim: the rendering core. Knows no scene-file format.
file(GLOB_RECURSE sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(depthsim_sim STATIC ${sim_sources})
target_include_directories(depthsim_sim PUBLIC ${DEPTHSIM_SOURCE_ROOT})
target_compile_definitions(depthsim_sim PUBLIC DEPTHSIM_VERSION="${PROJECT_VERSION}")
target_link_libraries(depthsim_sim
    PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt TBB::tbb
    PRIVATE embree OpenEXR::OpenEXR OpenImageIO::OpenImageIO depthsim_warnings)
# The SIMD lane kernels (simd_lanes.h): no fused multiply-add on the levels that have one, so
# that every level rounds as the baseline does, and square roots as instructions. Wide
# vectors pass only between functions of one level (simd_lanes_levels.h), so GCC's note that
# their calling convention differs between levels (-Wpsabi) does not apply.
set_source_files_properties(rng_lanes.cpp undistort_lanes.cpp distortion.cpp PROPERTIES COMPILE_OPTIONS
    "-ffp-contract=off;-fno-math-errno;-Wno-psabi")
# The ground-truth kernel, compiled for each SIMD level (sim/simd.h), must give the same
# bits on each: no fused multiply-add, which the baseline build cannot form; -Wno-psabi as
# above.
set_source_files_properties(ground_truth_hits.cpp PROPERTIES COMPILE_OPTIONS
    "-ffp-contract=off;-Wno-psabi")
