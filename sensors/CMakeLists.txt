# depthsim_sensors: camera models and sensor families, built by a registry.
file(GLOB_RECURSE sensors_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(depthsim_sensors STATIC ${sensors_sources})
target_link_libraries(depthsim_sensors PUBLIC depthsim_sim PRIVATE depthsim_warnings)
# The ground-truth render's loops select between a hit's values and a miss's fill; GCC
# turns such selects into vector code only if it may assume floating-point operations do
# not trap. Nothing in depthsim enables traps or reads the exception flags, and unlike
# -ffast-math this changes no result.
set_source_files_properties(camera/ground_truth_render.cpp PROPERTIES COMPILE_OPTIONS
    -fno-trapping-math)
