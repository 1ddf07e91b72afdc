cmake_minimum_required(VERSION 3.25)
project(d3p VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: the studio pipeline and the realtime runtime are slow in Debug.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(D3P_BUILD_TESTS "Build the unit and end-to-end tests" ON)
option(D3P_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(D3P_WERROR "Treat warnings as errors (on in the test build)" OFF)
option(D3P_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
set(D3P_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Shared public data used by tests and benchmarks (tests skip where absent)")

include(cmake/D3pTargets.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d imgproc imgcodecs)
find_package(yaml-cpp REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(TOMLPLUSPLUS REQUIRED IMPORTED_TARGET tomlplusplus)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)

configure_file(core/version.h.in ${CMAKE_BINARY_DIR}/generated/core/version.h @ONLY)

add_subdirectory(core)
add_subdirectory(body)
add_subdirectory(solver)
add_subdirectory(iuv_render)
add_subdirectory(segmentation)
add_subdirectory(groundtruth)
add_subdirectory(simulation)
add_subdirectory(shape_from_measurements)
add_subdirectory(model_build)
add_subdirectory(apps)

if(D3P_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(D3P_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
