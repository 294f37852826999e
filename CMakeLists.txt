cmake_minimum_required(VERSION 3.25)
project(slithers VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Lie-theory unified state planning for mobile manipulators")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(SLITHERS_BUILD_TESTS "Build the tests" ON)
option(SLITHERS_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(SLITHERS_BUILD_SERVICE "Build proto, server and client (needs gRPC)" ON)
option(SLITHERS_SANITIZE "Build with ASan + UBSan" OFF)
option(SLITHERS_TSAN "Build with ThreadSanitizer (preset tsan)" OFF)
option(SLITHERS_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz (clang only; preset fuzz)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SlithersWarnings)
include(SlithersSanitizers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt_cxx)
find_package(spdlog REQUIRED)

add_subdirectory(core)
add_subdirectory(tools)
if(SLITHERS_BUILD_SERVICE)
  add_subdirectory(proto)
  add_subdirectory(server)
  add_subdirectory(client)
endif()

if(SLITHERS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
elseif(SLITHERS_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

# Last, once every target exists: SLITHERS_SANITIZE / SLITHERS_TSAN instrument the project's targets.
slithers_apply_sanitizers()
