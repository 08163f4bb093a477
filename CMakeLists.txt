cmake_minimum_required(VERSION 3.25)
project(dempnm VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Position-independent code everywhere: the static libraries also link into the Python module (a
# shared object, python/). On x86-64 the addressing is RIP-relative, so this costs next to nothing,
# once -fno-semantic-interposition lets GCC inline and call directly the global functions of a
# translation unit again (-fPIC alone assumes that another shared object may replace them).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options(-fno-semantic-interposition)
if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
endif()

option(DEMPNM_BUILD_TESTS "Build the test suite" ON)
option(DEMPNM_BUILD_BENCH "Build the benchmarks" ON)
option(DEMPNM_NATIVE "Optimise for the build machine (-march=native)" ON)
option(DEMPNM_BUILD_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; not part of CI)" OFF)

include(cmake/dempnm_warnings.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(CGAL REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)

if(DEMPNM_NATIVE)
    add_compile_options($<$<CONFIG:Release>:-march=native>)
endif()
# Bit-for-bit results do not allow the compiler to reassociate floating point: no -ffast-math.
add_compile_options($<$<CONFIG:Release>:-O3>)
if(DEMPNM_BUILD_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
        message(FATAL_ERROR "DEMPNM_BUILD_FUZZ needs clang's libFuzzer: -DCMAKE_CXX_COMPILER=clang++")
    endif()
    # Every library instrumented for coverage and checked by AddressSanitizer and UBSan.
    add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-omit-frame-pointer -g)
    add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(src/dempnm)
add_subdirectory(apps/dempnm)
add_subdirectory(python)

if(DEMPNM_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(DEMPNM_BUILD_BENCH)
    add_subdirectory(bench)
endif()
if(DEMPNM_BUILD_FUZZ)
    add_subdirectory(fuzz)
endif()
