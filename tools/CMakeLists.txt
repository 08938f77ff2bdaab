# The `depthsim` command-line program: one thin file per subcommand over the pipeline
# library (tools/pipeline/) and the registries.
file(GLOB tools_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(depthsim ${tools_sources})
target_link_libraries(depthsim PRIVATE depthsim_pipeline depthsim_scenes depthsim_sensors
    depthsim_estimators depthsim_sim CLI11::CLI11 depthsim_warnings)
