cmake_minimum_required(VERSION 3.22)
project(vantage VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
option(VANTAGE_WERROR "Treat warnings as errors" OFF)
# GoogleTest and Google Benchmark are needed only with the tests (a user building the libraries
# for their own code, or a package, can leave them out).
option(VANTAGE_BUILD_TESTS "Build the tests and benchmarks (needs GoogleTest and Google Benchmark)" ON)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(Dependencies)
include(VantageHelpers)

if(VANTAGE_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(simulator)
add_subdirectory(coordinator)
add_subdirectory(agent)
add_subdirectory(deploy)
if(VANTAGE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
include(VantageInstall)
