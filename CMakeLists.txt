cmake_minimum_required(VERSION 3.25)
project(blowout VERSION 0.1.0 DESCRIPTION "Tyre blow-out and stability-control simulator" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BLOWOUT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(BLOWOUT_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# Off: portable binaries. On: about 8% faster on the development machine (AVX, FMA); the
# last bits of the results differ (docs/performance.md).
option(BLOWOUT_NATIVE "Optimise for this machine's CPU (-march=native)" OFF)

find_package(tomlplusplus 3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(Threads REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic)
if(BLOWOUT_NATIVE)
  add_compile_options(-march=native)
endif()

configure_file(include/blowout/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/blowout/version.hpp @ONLY)

add_library(blowout_core
  src/vehicle.cpp
  src/controller.cpp
  src/simulator.cpp
  src/scenario.cpp
  src/output.cpp
  src/reproduce.cpp
  src/sweep.cpp
)
target_include_directories(blowout_core PUBLIC include ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(blowout_core
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus Threads::Threads)

add_executable(blowout apps/blowout/main.cpp)
target_link_libraries(blowout PRIVATE blowout_core CLI11::CLI11 nlohmann_json::nlohmann_json)
# Where `blowout reproduce` finds its plotting script by default.
target_compile_definitions(blowout PRIVATE BLOWOUT_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")

if(BLOWOUT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BLOWOUT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
