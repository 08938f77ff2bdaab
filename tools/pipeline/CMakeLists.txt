# depthsim_pipeline: the work that joins the layers and is not a command (rendering a scene
# file into frames, running an estimator on files, the leaderboard), unit-tested as a
# library; the commands in tools/ sit on top of it.
file(GLOB_RECURSE pipeline_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(depthsim_pipeline STATIC ${pipeline_sources})
target_include_directories(depthsim_pipeline PUBLIC ${DEPTHSIM_SOURCE_ROOT})
target_link_libraries(depthsim_pipeline PUBLIC depthsim_scenes depthsim_sensors
    depthsim_estimators depthsim_sim CLI11::CLI11 TBB::tbb fmt::fmt PRIVATE depthsim_warnings)
