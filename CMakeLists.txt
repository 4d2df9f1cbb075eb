cmake_minimum_required(VERSION 3.25)
project(blowout VERSION 0.1.0 DESCRIPTION "Tyre blow-out and stability-control simulator" LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Only a top-level build picks the build type; a parent project keeps its own.
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BLOWOUT_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(BLOWOUT_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(BLOWOUT_WARNINGS "Compile blowout's own sources with -Wall -Wextra -Wpedantic" ${PROJECT_IS_TOP_LEVEL})
# Off: portable binaries. On: about 8% faster on the development machine (AVX, FMA); the
# last bits of the results differ (docs/performance.md).
option(BLOWOUT_NATIVE "Optimise for this machine's CPU (-march=native)" OFF)
option(BLOWOUT_INSTALL "Generate the install rules" ${PROJECT_IS_TOP_LEVEL})

find_package(Boost 1.74 REQUIRED)            # Boost.Odeint is header-only
find_package(tomlplusplus 3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(Threads REQUIRED)

# Per-target options for blowout's own code (nothing global, nothing a consumer inherits).
function(blowout_target_options target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  if(BLOWOUT_WARNINGS)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  endif()
  if(BLOWOUT_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
endfunction()

set(BLOWOUT_GENERATED_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
configure_file(include/blowout/version.hpp.in ${BLOWOUT_GENERATED_DIR}/blowout/version.hpp @ONLY)

# blowout::model: the physics (vehicle, tyres, controllers, integrators). No file formats:
# its public interface needs nothing but a C++20 compiler.
add_library(blowout_model
  src/vehicle.cpp
  src/controller.cpp
  src/simulator.cpp
)
target_include_directories(blowout_model PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${BLOWOUT_GENERATED_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Boost.Odeint is header-only and used only inside simulator.cpp: its include directory
# alone, so that not even the exported link interface names Boost.
target_include_directories(blowout_model SYSTEM PRIVATE
  $<TARGET_PROPERTY:Boost::headers,INTERFACE_INCLUDE_DIRECTORIES>)

# blowout::io: scenario files (TOML) and run outputs (CSV, JSON).
add_library(blowout_io
  src/scenario.cpp
  src/output.cpp
  src/did_you_mean.cpp
)
target_link_libraries(blowout_io
  PUBLIC blowout_model nlohmann_json::nlohmann_json   # output.hpp returns JSON
  PRIVATE tomlplusplus::tomlplusplus)

# blowout::study: many runs: the paper's reproduction and parameter sweeps.
add_library(blowout_study
  src/reproduce.cpp
  src/sweep.cpp
)
target_link_libraries(blowout_study
  PUBLIC blowout_io
  PRIVATE tomlplusplus::tomlplusplus Threads::Threads)

foreach(layer model io study)
  add_library(blowout::${layer} ALIAS blowout_${layer})
  set_target_properties(blowout_${layer} PROPERTIES EXPORT_NAME ${layer})
  blowout_target_options(blowout_${layer})
endforeach()

# The command line.
add_executable(blowout apps/blowout/main.cpp)
target_link_libraries(blowout PRIVATE blowout::study blowout::io CLI11::CLI11)
blowout_target_options(blowout)
# Where `blowout reproduce` finds its plotting script: first the installed copy, relative
# to the executable, then the source tree it was built from.
set(BLOWOUT_INSTALL_DATA_SUBDIR ${CMAKE_INSTALL_DATADIR}/blowout)
if(IS_ABSOLUTE "${CMAKE_INSTALL_BINDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_DATADIR}")
  set(_tools_rel "${CMAKE_INSTALL_FULL_DATADIR}/blowout/tools")
else()
  file(RELATIVE_PATH _tools_rel /prefix/${CMAKE_INSTALL_BINDIR} /prefix/${BLOWOUT_INSTALL_DATA_SUBDIR}/tools)
endif()
target_compile_definitions(blowout PRIVATE
  BLOWOUT_INSTALLED_TOOLS_DIR="${_tools_rel}"
  BLOWOUT_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")

# Transitional: everything in one target, for build files not yet moved to the layers.
add_library(blowout_core INTERFACE)
target_link_libraries(blowout_core INTERFACE blowout_study blowout_io blowout_model)

if(BLOWOUT_INSTALL)
  include(cmake/install.cmake)
endif()

if(BLOWOUT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BLOWOUT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
