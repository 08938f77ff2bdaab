# depthsim_sensors: camera models and sensor families, built by a registry.
file(GLOB_RECURSE sensors_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(depthsim_sensors STATIC ${sensors_sources})
target_link_libraries(depthsim_sensors PUBLIC depthsim_sim PRIVATE depthsim_warnings)
# The SIMD lane kernels (sim/simd_lanes.h): every level must round as the baseline does, so
# no fused multiply-add (a level with FMA might fuse what the baseline rounds twice); off for
# the whole library, as in estimators/, since the baseline has no FMA the other files do not
# change. The kernel files also take square roots as instructions (-fno-math-errno) and
# pass wide vectors only between functions of one level (-Wno-psabi, sim/simd_lanes_levels.h).
target_compile_options(depthsim_sensors PRIVATE -ffp-contract=off)
set_source_files_properties(pixel/pixel_kernel.cpp PROPERTIES COMPILE_OPTIONS
    "-fno-math-errno;-Wno-psabi")
# The ground-truth render's loops select between a hit's values and a miss's fill; GCC
# turns such selects into vector code only if it may assume floating-point operations do
# not trap. Nothing in depthsim enables traps or reads the exception flags, and unlike
# -ffast-math this changes no result.
set_source_files_properties(camera/ground_truth_render.cpp PROPERTIES COMPILE_OPTIONS
    -fno-trapping-math)
