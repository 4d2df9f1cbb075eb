find_package(benchmark REQUIRED)

add_executable(blowout_bench bench_main.cpp)
blowout_target_options(blowout_bench)
target_link_libraries(blowout_bench PRIVATE blowout::model benchmark::benchmark benchmark::benchmark_main)

# `cmake --build build --target bench` runs every benchmark (see docs/performance.md).
add_custom_target(bench
  COMMAND blowout_bench --benchmark_counters_tabular=true
  DEPENDS blowout_bench
  USES_TERMINAL
  COMMENT "Running the blowout benchmarks")
