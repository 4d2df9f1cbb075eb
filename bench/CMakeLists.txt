find_package(benchmark REQUIRED)

add_executable(blowout_bench bench_main.cpp)
target_link_libraries(blowout_bench PRIVATE blowout_core benchmark::benchmark benchmark::benchmark_main)

# `cmake --build build --target bench` runs every benchmark (see docs/performance.md).
add_custom_target(bench
  COMMAND blowout_bench --benchmark_counters_tabular=true
  DEPENDS blowout_bench
  USES_TERMINAL
  COMMENT "Running the blowout benchmarks")

# SUNDIALS ARKODE side by side with the in-house IMEX stepper (docs/performance.md);
# only where Debian's libsundials-dev is installed.
find_package(SUNDIALS QUIET COMPONENTS arkode nvecserial sunmatrixdense sunlinsoldense)
if(SUNDIALS_FOUND)
  add_executable(blowout_bench_arkode bench_arkode.cpp)
  target_link_libraries(blowout_bench_arkode PRIVATE blowout_core SUNDIALS::arkode
    SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
    benchmark::benchmark benchmark::benchmark_main)
else()
  message(STATUS "SUNDIALS not found: bench/bench_arkode.cpp is not built")
endif()
