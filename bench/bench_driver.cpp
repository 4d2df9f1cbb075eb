// What the road and the path-following driver cost (docs/performance.md): the paper SMC
// run (FL burst, driver braking) with the open-loop driver on the straight road, the same
// with the path follower, and the curve manoeuvre. Built into blowout_bench.
#include <benchmark/benchmark.h>

#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"

using namespace blowout;

namespace {

void run(benchmark::State& state, const Scenario& s) {
  long steps = 0;
  for (auto _ : state) {
    const RunResult r = simulate(s, {.record = false});
    steps = r.steps;
    benchmark::DoNotOptimize(r.metrics);
  }
  state.counters["steps"] = static_cast<double>(steps);
}

void BM_DriverPaperSmcOpenLoop(benchmark::State& state) {
  run(state, load_scenario("", {"controller.type=smc"}));
}
BENCHMARK(BM_DriverPaperSmcOpenLoop)->Unit(benchmark::kMillisecond);

void BM_DriverPaperSmcPathFollower(benchmark::State& state) {
  run(state, load_scenario("", {"controller.type=smc", "driver.model=path_follower"}));
}
BENCHMARK(BM_DriverPaperSmcPathFollower)->Unit(benchmark::kMillisecond);

// The same on the 400 m curve: the projection on a curved road (a table and Newton steps).
void BM_DriverCurveSmcPathFollower(benchmark::State& state) {
  run(state, load_scenario("builtin:manoeuvres/curve-400m.toml", {"controller.type=smc"}));
}
BENCHMARK(BM_DriverCurveSmcPathFollower)->Unit(benchmark::kMillisecond);

}  // namespace
