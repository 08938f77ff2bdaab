# GoogleTest suites mirroring the source folders, plus benchmarks (tests/bench),
# which report and never fail on time.
find_package(GTest CONFIG REQUIRED)
# OpenCV is a reference implementation for tests only (never linked by the product).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d structured_light)
include(GoogleTest)

set(DEPTHSIM_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

# One test executable per top-level folder: tests/<folder>/**/*_test.cpp, laid out as the
# sources are (tests/estimators/stereo/ for estimators/stereo/).
function(depthsim_test_suite folder)
    file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
    if(NOT sources)
        return()
    endif()
    set(target depthsim_${folder}_tests)
    add_executable(${target} ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp
        ${CMAKE_CURRENT_SOURCE_DIR}/support/child_process.cpp
        ${CMAKE_CURRENT_SOURCE_DIR}/support/leaderboard_digest.cpp)
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
    target_link_libraries(${target} PRIVATE ${ARGN} GTest::gtest_main GTest::gmock
        ${OpenCV_LIBS} depthsim_warnings)
    target_compile_definitions(${target} PRIVATE
        DEPTHSIM_TEST_DATA_DIR="${DEPTHSIM_TEST_DATA_DIR}"
        DEPTHSIM_SOURCE_DIR="${DEPTHSIM_SOURCE_ROOT}"
        DEPTHSIM_BINARY="$<TARGET_FILE:depthsim>")
    # These suites have tests that run the CLI. The TSan build (tools/sanitize.sh thread)
    # builds the sensors suite without it: its CLI tests (MemoryEstimate, MiddleburyExport)
    # are filtered out there, and the CLI would add the pipeline to the build.
    if(folder STREQUAL "tools" OR (folder STREQUAL "sensors" AND
                                   NOT DEPTHSIM_SANITIZE STREQUAL "thread"))
        add_dependencies(${target} depthsim)
    endif()
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

depthsim_test_suite(sim depthsim_sim)
depthsim_test_suite(scenes depthsim_scenes depthsim_sensors depthsim_sim)
depthsim_test_suite(sensors depthsim_sensors depthsim_scenes depthsim_sim)
depthsim_test_suite(estimators depthsim_estimators depthsim_sensors depthsim_scenes depthsim_sim)
depthsim_test_suite(tools depthsim_pipeline depthsim_scenes depthsim_sensors depthsim_sim)
# The reference in docs/ against its sources: the scene schema, the estimator registry.
depthsim_test_suite(docs depthsim_pipeline depthsim_estimators depthsim_sim)

# Prints the digest of a leaderboard's outputs, to record the run that
# tests/tools/leaderboard_golden_test.cpp compares with (tests/data/leaderboard_smoke/).
add_executable(depthsim_leaderboard_digest support/leaderboard_digest_main.cpp
    support/leaderboard_digest.cpp support/test_support.cpp)
target_include_directories(depthsim_leaderboard_digest PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(depthsim_leaderboard_digest PRIVATE nlohmann_json::nlohmann_json fmt::fmt
    GTest::gtest GTest::gmock
    depthsim_warnings)
target_compile_definitions(depthsim_leaderboard_digest PRIVATE
    DEPTHSIM_TEST_DATA_DIR="${DEPTHSIM_TEST_DATA_DIR}"
    DEPTHSIM_SOURCE_DIR="${DEPTHSIM_SOURCE_ROOT}"
    DEPTHSIM_BINARY="$<TARGET_FILE:depthsim>")

if(DEPTHSIM_BUILD_BENCHMARKS)
    add_subdirectory(bench)
endif()
