# Sanitizer and fuzzing flags for every target of the project (not the prebuilt Debian
# libraries, which stay uninstrumented). DEPTHSIM_SANITIZE is a -fsanitize= list:
# "address,undefined" (ASan + UBSan, LeakSanitizer included) or "thread" (TSan).
# DEPTHSIM_FUZZ adds libFuzzer's coverage instrumentation to every library
# (fuzzer-no-link) and builds tests/fuzz, whose executables link -fsanitize=fuzzer.
if(DEPTHSIM_SANITIZE STREQUAL "")
    if(DEPTHSIM_FUZZ)
        message(FATAL_ERROR "DEPTHSIM_FUZZ needs DEPTHSIM_SANITIZE=address,undefined")
    endif()
    return()
endif()
if(NOT DEPTHSIM_SANITIZE MATCHES "^(address,undefined|address|undefined|thread)$")
    message(FATAL_ERROR "DEPTHSIM_SANITIZE: expected address,undefined or thread, "
        "got '${DEPTHSIM_SANITIZE}'")
endif()
if(DEPTHSIM_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DEPTHSIM_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
endif()

set(sanitize ${DEPTHSIM_SANITIZE})
if(DEPTHSIM_FUZZ)
    set(sanitize "fuzzer-no-link,${sanitize}")
endif()
# Every report is fatal (no recovering past a UBSan report); frame pointers give
# usable stacks. -O1 keeps the build and the suite fast enough for CI; line tables
# are all the reports need.
add_compile_options(-fsanitize=${sanitize} -fno-sanitize-recover=all -fno-omit-frame-pointer
    -O1 -gline-tables-only)
add_link_options(-fsanitize=${DEPTHSIM_SANITIZE})
