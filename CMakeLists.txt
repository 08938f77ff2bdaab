cmake_minimum_required(VERSION 3.25)
project(depthsim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DEPTHSIM_BUILD_TESTS "Build the GoogleTest suite and benchmarks" ON)
option(DEPTHSIM_BUILD_BENCHMARKS "Build the benchmarks (tests/bench) with the tests" ON)
option(DEPTHSIM_BUILD_EXAMPLES "Build the example programs (examples/)" ON)
# Sanitizer builds (tools/sanitize.sh; docs/tests.md "Sanitizers and fuzzing").
set(DEPTHSIM_SANITIZE "" CACHE STRING
    "Sanitizers for every target: empty, address,undefined or thread")
option(DEPTHSIM_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)

# Every dependency is a Debian package; see tools/install_deps.sh.
find_package(embree 3 CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(Eigen3 CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(OpenImageIO CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(fmt CONFIG REQUIRED)

add_library(depthsim_warnings INTERFACE)
target_compile_options(depthsim_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
# Math functions need not set errno (nothing reads it): lets the compiler vectorise
# loops with sqrt. Unlike -ffast-math it changes no result.
add_compile_options(-fno-math-errno)
include(cmake/sanitizers.cmake)

# Headers are included from the repository root: #include "sim/scene.h".
set(DEPTHSIM_SOURCE_ROOT ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(sim)
add_subdirectory(scenes)
add_subdirectory(sensors)
add_subdirectory(estimators)
add_subdirectory(tools/pipeline)
add_subdirectory(tools)
if(DEPTHSIM_BUILD_EXAMPLES)
    add_subdirectory(examples)
endif()

if(DEPTHSIM_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(DEPTHSIM_FUZZ)
    add_subdirectory(tests/fuzz)
endif()
