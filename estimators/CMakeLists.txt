# depthsim_estimators: depth from sensor data, and scoring against ground truth.
file(GLOB_RECURSE estimators_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(depthsim_estimators STATIC ${estimators_sources})
target_link_libraries(depthsim_estimators PUBLIC depthsim_sensors depthsim_sim
    PRIVATE depthsim_warnings)
# Every SIMD level of a kernel (sim/simd.h) must give the same bits, and a function compiled
# for an FMA-capable level may otherwise fuse a multiply and an add (intrinsics included)
# that the scalar build rounds twice. Off for the whole library, so that no file that
# includes a SIMD helper can be left out; the baseline x86-64 build has no FMA, so the other
# files do not change.
target_compile_options(depthsim_estimators PRIVATE -ffp-contract=off)
