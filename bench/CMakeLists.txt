find_package(benchmark REQUIRED)

add_executable(blowout_bench bench_main.cpp bench_driver.cpp)
blowout_target_options(blowout_bench)
target_link_libraries(blowout_bench PRIVATE blowout::io benchmark::benchmark benchmark::benchmark_main)

# `cmake --build build --target bench` runs every benchmark (see docs/performance.md).
add_custom_target(bench
  COMMAND blowout_bench --benchmark_counters_tabular=true
  DEPENDS blowout_bench
  USES_TERMINAL
  COMMENT "Running the blowout benchmarks")

# The Magic Formula tyre: the project's dual numbers, and Eigen's AutoDiffScalar for
# comparison when Eigen is installed (Debian libeigen3-dev; docs/performance.md).
add_executable(blowout_bench_mf bench_magic_formula.cpp)
target_link_libraries(blowout_bench_mf PRIVATE blowout::io benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(blowout_bench_mf PRIVATE BLOWOUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
find_package(Eigen3 3.3 NO_MODULE QUIET)
if(Eigen3_FOUND)
  target_link_libraries(blowout_bench_mf PRIVATE Eigen3::Eigen)
  target_compile_definitions(blowout_bench_mf PRIVATE BLOWOUT_HAVE_EIGEN)
else()
  message(STATUS "Eigen3 not found: blowout_bench_mf without the AutoDiffScalar comparison")
endif()

# SUNDIALS ARKODE side by side with the in-house IMEX stepper (docs/performance.md);
# only where Debian's libsundials-dev is installed.
find_package(SUNDIALS QUIET COMPONENTS arkode nvecserial sunmatrixdense sunlinsoldense)
if(SUNDIALS_FOUND)
  add_executable(blowout_bench_arkode bench_arkode.cpp)
  target_link_libraries(blowout_bench_arkode PRIVATE blowout::model SUNDIALS::arkode
    SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
    benchmark::benchmark benchmark::benchmark_main)
else()
  message(STATUS "SUNDIALS not found: bench/bench_arkode.cpp is not built")
endif()

# The Python module's per-run overhead over the C++ run (bench/bench_python.py,
# docs/performance.md): `cmake --build build --target bench_python`.
if(BLOWOUT_PYTHON)
  add_custom_target(bench_python
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python
      ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bench_python.py
    DEPENDS blowout_python
    USES_TERMINAL
    COMMENT "Running the Python module's overhead benchmark")
endif()
