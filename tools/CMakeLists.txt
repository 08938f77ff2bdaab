# The `depthsim` command-line program: one file per subcommand.
file(GLOB tools_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# `depthsim leaderboard` keeps its parts in tools/leaderboard/.
file(GLOB leaderboard_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/leaderboard/*.cpp)
add_executable(depthsim ${tools_sources} ${leaderboard_sources})
target_link_libraries(depthsim PRIVATE depthsim_scenes depthsim_sensors depthsim_estimators
    depthsim_sim CLI11::CLI11 depthsim_warnings)
