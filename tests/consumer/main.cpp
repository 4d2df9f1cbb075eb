// Runs the paper's default case through the installed blowout::model and prints one
// metric: the check that the package is usable from another project.
#include <blowout/simulator.hpp>
#include <blowout/version.hpp>
#include <cstdio>

int main() {
  const blowout::Scenario scenario;  // the paper configuration
  const blowout::RunResult r = blowout::simulate(scenario, {.record = false});
  std::printf("blowout %s: max_lateral_deviation_m %.3f\n", blowout::kVersion,
              r.metrics.max_lateral_deviation_m);
  return r.metrics.stopped ? 0 : 1;
}
