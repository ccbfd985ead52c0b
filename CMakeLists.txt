cmake_minimum_required(VERSION 3.22)
project(tendril VERSION 0.1.0 LANGUAGES CXX)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(TendrilOptions)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl 0.7 REQUIRED)
find_package(assimp REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Qhull REQUIRED)

option(TENDRIL_BUILD_TESTS "Build unit tests" ON)
option(TENDRIL_BUILD_BENCHMARKS "Build benchmarks" ON)
if(TENDRIL_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  enable_testing()
endif()
if(TENDRIL_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

add_subdirectory(planner)
