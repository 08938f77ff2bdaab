# depthsim_estimators: depth from sensor data, and scoring against ground truth.
file(GLOB_RECURSE estimators_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(depthsim_estimators STATIC ${estimators_sources})
target_link_libraries(depthsim_estimators PUBLIC depthsim_sensors depthsim_sim
    PRIVATE depthsim_warnings)
# The sub-pixel refinement is compiled for several instruction sets (target_clones and
# target attributes) that must give the same bits: no fused multiply-add in some of them and
# not in others.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/stereo/subpixel_refinement.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/stereo/refinement_fixed_point.cpp
    PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
