# libFuzzer targets: one executable per input format, fuzz_<what it reads>
# (tests/fuzz/README.md; run them with tools/fuzz.sh).
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
list(REMOVE_ITEM fuzz_sources ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_support.cpp)
foreach(source ${fuzz_sources})
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_support.cpp)
    target_include_directories(${name} PRIVATE ${DEPTHSIM_SOURCE_ROOT})
    target_link_libraries(${name} PRIVATE depthsim_estimators
        depthsim_scenes depthsim_sensors depthsim_sim depthsim_warnings)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
