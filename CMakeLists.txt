cmake_minimum_required(VERSION 3.25)
project(dempnm VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
endif()

option(DEMPNM_BUILD_TESTS "Build the test suite" ON)
option(DEMPNM_BUILD_BENCH "Build the benchmarks" ON)
option(DEMPNM_NATIVE "Optimise for the build machine (-march=native)" ON)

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

add_subdirectory(src/dempnm)
add_subdirectory(apps/dempnm)

if(DEMPNM_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(DEMPNM_BUILD_BENCH)
    add_subdirectory(bench)
endif()
