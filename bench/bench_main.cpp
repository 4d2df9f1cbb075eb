// Benchmarks: the derivative, one brush-tyre evaluation, whole paper runs (single and
// multi-threaded). Numbers and the machine they came from: docs/performance.md.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <limits>

#include "blowout/inputs.hpp"
#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"
#include "blowout/tyre.hpp"
#include "blowout/vehicle.hpp"

using namespace blowout;

namespace {

Scenario paper_smc() {
  Scenario s;
  s.controller.type = ControllerType::Smc;
  return s;
}

// The state of the paper SMC case at time t (while braking: three tyres sliding).
StateVec state_at(const Scenario& s, double t, Hold& hold) {
  const RunResult r = simulate(s);
  for (const Sample& smp : r.samples)
    if (smp.t >= t - 1e-9) {
      hold = smp.hold;
      return smp.x;
    }
  return r.samples.back().x;
}

void BM_BrushTyre(benchmark::State& state) {
  const BrushCoeffs c = brush_coeffs(TyreState{4.0e6, 2.5e6, 0.10, 0.9, 0.9, 0.30});
  double sx = 0.05, sy = 0.01, fz = 4000.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sx);
    benchmark::DoNotOptimize(fz);
    const TyreForce f = brush_force(c, sx, sy, fz);
    benchmark::DoNotOptimize(f);
  }
}
BENCHMARK(BM_BrushTyre);

// range(0): time of the state, s (0.5: straight run, every patch adhering; 3.0:
// braking after the blow-out, three tyres sliding and the load loop iterating).
void BM_Derivative(benchmark::State& state) {
  const Scenario s = paper_smc();
  const Model md(s);
  Hold hold;
  const double t = state.range(0) / 10.0;
  StateVec x = state_at(s, t, hold), dxdt;
  const Inputs in = OpenLoopInputs(s).at(t, hold.Tcontrol);
  Data data;
  for (auto _ : state) {
    benchmark::DoNotOptimize(x);
    data.guess = {};  // from rest, as the benchmark did before the workspace
    derivative(md, in, x, data, dxdt);
    benchmark::DoNotOptimize(dxdt);
  }
}
BENCHMARK(BM_Derivative)->Arg(5)->Arg(30);

// A whole paper run from the initial state to the stop; reports the real-time factor
// (simulated seconds per wall-clock second) and the integrator's steps.
void run_case(benchmark::State& state, const Scenario& s) {
  double simulated = 0.0;
  long steps = 0, rejected = 0;
  for (auto _ : state) {
    const RunResult r = simulate(s, {.record = false});
    simulated += r.metrics.stop_time_s;
    steps = r.steps;
    rejected = r.rejected;
    benchmark::DoNotOptimize(r.metrics);
  }
  state.counters["realtime_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["runs_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["rejected"] = static_cast<double>(rejected);
}

void BM_PaperRunSmc(benchmark::State& state) {
  run_case(state, paper_smc());
}
BENCHMARK(BM_PaperRunSmc)->Unit(benchmark::kMillisecond)->UseRealTime()->ThreadRange(1, 2);

// The paper SMC run with what a realistic controller adds (docs/controller.md): the
// wheel-speed detector, the ABS, both; and the LQR, its gains recomputed as the speed falls.
void BM_PaperRunSmcSensors(benchmark::State& state) {
  Scenario s = paper_smc();
  const bool detect = state.range(0) & 1, abs = state.range(0) & 2;
  if (detect) s.controller.detection = DetectionMethod::WheelSpeed;
  s.controller.abs = abs;
  state.SetLabel(detect && abs ? "detector + ABS"
                 : detect      ? "detector"
                 : abs         ? "ABS"
                               : "known onset");
  run_case(state, s);
}
BENCHMARK(BM_PaperRunSmcSensors)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

void BM_PaperRunLqr(benchmark::State& state) {
  Scenario s = paper_smc();
  s.controller.type = ControllerType::Lqr;
  run_case(state, s);
}
BENCHMARK(BM_PaperRunLqr)->Unit(benchmark::kMillisecond);

void BM_PaperRunNoControl(benchmark::State& state) {
  run_case(state, Scenario{});
}
BENCHMARK(BM_PaperRunNoControl)->Unit(benchmark::kMillisecond);

// The paper SMC run with Magic Formula tyres (the shipped PAC2002 file) on the paper's
// car, and the BMW 320i preset with them: what the tyre model costs.
Scenario paper_smc_magic_formula() {
  return load_scenario(
      "", {"controller.type=smc", "tyre.front.model=magic_formula",
           "tyre.front.tir_file=builtin:pac2002_commonroad.tir", "tyre.rear.model=magic_formula",
           "tyre.rear.tir_file=builtin:pac2002_commonroad.tir"});
}

void BM_PaperRunSmcMagicFormula(benchmark::State& state) {
  run_case(state, paper_smc_magic_formula());
}
BENCHMARK(BM_PaperRunSmcMagicFormula)->Unit(benchmark::kMillisecond);

// The two runs above compared in one run of the program: each iteration times one Magic
// Formula run and ten brush runs, one after the other, so that the machine's slow
// periods touch both; the counters are the fastest of each and their ratio.
void BM_MagicFormulaOverBrush(benchmark::State& state) {
  using Clock = std::chrono::steady_clock;
  const Scenario mf = paper_smc_magic_formula(), brush = paper_smc();
  double best_mf = std::numeric_limits<double>::infinity(), best_brush = best_mf;
  const auto timed = [](const Scenario& s) {
    const auto t0 = Clock::now();
    const RunResult r = simulate(s, {.record = false});
    benchmark::DoNotOptimize(r.metrics);
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  for (auto _ : state) {
    best_mf = std::min(best_mf, timed(mf));
    for (int k = 0; k < 10; ++k) best_brush = std::min(best_brush, timed(brush));
  }
  state.counters["mf_ms"] = best_mf * 1e3;
  state.counters["brush_ms"] = best_brush * 1e3;
  state.counters["ratio"] = best_mf / best_brush;
}
BENCHMARK(BM_MagicFormulaOverBrush)->Unit(benchmark::kMillisecond);

void BM_PresetRunSmc(benchmark::State& state) {
  run_case(state, load_scenario("", {"controller.type=smc", "vehicle.preset=bmw_320i"}));
}
BENCHMARK(BM_PresetRunSmc)->Unit(benchmark::kMillisecond);

// The paper SMC run with each adaptive method, at the default tolerances and at the
// tolerances each needs for the same accuracy (range(0) indexes kMethodCases).
struct MethodCase {
  const char* label;
  Method method;
  double rel_tol, abs_tol;
};
constexpr MethodCase kMethodCases[] = {{"auto (default)", Method::Auto, 2e-5, 1e-6},
                                       {"ark3", Method::Ark3, 2e-5, 1e-6},
                                       {"ark4", Method::Ark4, 2e-5, 1e-6},
                                       {"dopri5 at the default", Method::Dopri5, 2e-5, 1e-6},
                                       {"dopri5 at 1e-6", Method::Dopri5, 1e-6, 1e-6}};

void BM_PaperRunSmcMethod(benchmark::State& state) {
  const MethodCase& c = kMethodCases[state.range(0)];
  Scenario s = paper_smc();
  s.numerics.method = c.method;
  s.numerics.rel_tol = c.rel_tol;
  s.numerics.abs_tol = c.abs_tol;
  state.SetLabel(c.label);
  run_case(state, s);
}
BENCHMARK(BM_PaperRunSmcMethod)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);

// The default method at other tolerances (range(0) = -log10 of rel_tol; abs_tol is
// rel_tol / 20, as in the defaults).
void BM_PaperRunSmcTolerance(benchmark::State& state) {
  Scenario s = paper_smc();
  s.numerics.rel_tol = std::pow(10.0, -static_cast<double>(state.range(0)));
  s.numerics.abs_tol = s.numerics.rel_tol / 20;
  run_case(state, s);
}
BENCHMARK(BM_PaperRunSmcTolerance)
    ->Arg(5)
    ->Arg(6)
    ->Arg(7)
    ->Arg(8)
    ->Arg(10)
    ->Unit(benchmark::kMillisecond);

}  // namespace
