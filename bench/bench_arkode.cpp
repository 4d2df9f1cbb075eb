// The in-house IMEX stepper (src/integrator.hpp) side by side with SUNDIALS ARKODE's
// ARKStep on the same problem: the paper SMC case's dynamics with its control torques
// replayed (held over each 10 ms sample, as the simulator holds them), from the start to
// 6.2 s (just before the stop, where the wheel spins are stiffest), split at the same
// event times. Both use the ARK3(2)4L[2]SA tableaus with the wheel-spin part implicit:
// f = [f - L (x - xs)] + L (x - xs), L the analytic SpinJacobian. The in-house stepper
// refreshes L and xs every step and solves with (I - h gamma L) by its triangular
// structure; ARKODE keeps them over each segment (its split functions cannot follow its
// steps) and solves with a dense 15 x 15 LU and the constant Jacobian L (fi is linear:
// one Newton iteration). The error is the largest weighted difference of the final
// state to dopri5 at 1e-12, weighted as the step control weighs it (1e-6 + 2e-5 |x|).
// Numbers: docs/performance.md.
#include <arkode/arkode_arkstep.h>
#include <benchmark/benchmark.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "../src/car_system.hpp"
#include "../src/integrator.hpp"
#include "blowout/inputs.hpp"
#include "blowout/simulator.hpp"

using namespace blowout;

namespace {

constexpr double kEnd_s = 6.2;

struct Segment {
  double t0, t1;
  Hold hold;
};

// dx/dt of the car under the open-loop inputs and a hold, the load loop warm-started.
void eval(const Model& md, const OpenLoopInputs& in, const Hold& hold, const StateVec& x, double t,
          StateVec& dxdt, LoadGuess& guess, SpinJacobian* jac = nullptr) {
  const Inputs u = in.at(t, hold.Tcontrol);
  TyreSolution ts;
  solve_tyres(md, u, x, guess, ts, jac != nullptr);
  finish_derivative(md, u, x, ts, dxdt, nullptr, jac);
}

// The right-hand side under a hold, the load loop warm-started.
struct BenchRhs {
  const Model* model;
  const OpenLoopInputs* inputs;
  const Hold* hold;
  LoadGuess* guess;
  void operator()(const StateVec& x, StateVec& dxdt, double t) const {
    eval(*model, *inputs, *hold, x, t, dxdt, *guess);
  }
  void operator()(const StateVec& x, StateVec& dxdt, SpinJacobian& jac, double t) const {
    eval(*model, *inputs, *hold, x, t, dxdt, *guess, &jac);
  }
};
using Car = imex::CarSystem<BenchRhs>;

struct Problem {
  Scenario scenario;
  Model model;
  OpenLoopInputs inputs;
  std::vector<Segment> segments;
  explicit Problem(const Scenario& s) : scenario(s), model(scenario), inputs(scenario) {
    const RunResult r = simulate(scenario);  // the holds, one per controller sample
    std::vector<double> cuts = inputs.breakpoints();
    for (const Sample& smp : r.samples) cuts.push_back(smp.t);
    std::sort(cuts.begin(), cuts.end());
    std::size_t k = 0;
    for (std::size_t i = 0; i + 1 < cuts.size() && cuts[i] < kEnd_s; ++i) {
      const double t0 = cuts[i], t1 = std::min(cuts[i + 1], kEnd_s);
      if (t1 - t0 < 1e-9) continue;
      while (k + 1 < r.samples.size() && r.samples[k + 1].t <= t0 + 1e-9) ++k;
      segments.push_back({t0, t1, r.samples[k].hold});
    }
  }
};

const Problem& paper_smc() {
  static const Problem p([] {
    Scenario s;
    s.controller.type = ControllerType::Smc;
    return s;
  }());
  return p;
}

struct Outcome {
  StateVec x;
  long steps = 0, rejected = 0;
};

// The in-house integrator over the segments.
Outcome in_house(const Problem& p, integ::Method method, double rel_tol, double abs_tol) {
  integ::Settings set;
  set.method = method;
  set.rel_tol = rel_tol;
  set.abs_tol = abs_tol;
  integ::Integrator<Car> integ(set);
  Hold hold;
  LoadGuess guess;
  const BenchRhs rhs{&p.model, &p.inputs, &hold, &guess};
  const Car car{rhs};
  StateVec x = initial_state(p.model, p.scenario.initial.speed_mps), f;
  SpinJacobian L;
  double t = 0.0;
  const auto never = [](const StateVec&) { return 1.0; };
  for (const Segment& s : p.segments) {
    hold = s.hold;
    car(x, f, L, t);
    integ.advance(car, x, f, L, t, s.t1, never);
  }
  return {x, integ.stats().steps, integ.stats().rejected};
}

// ARKODE's view: the split around the segment's start state xs with its L.
struct ArkData {
  const Problem* p;
  Hold hold;
  LoadGuess guess;
  SpinJacobian L;
  StateVec xs;
};

void to_state(N_Vector v, StateVec& x) {
  const double* d = N_VGetArrayPointer(v);
  std::copy(d, d + st::Size, x.begin());
}

// fi = L (y - xs)
void implicit_part(const ArkData& a, const StateVec& y, double* out) {
  StateVec z;
  for (int n = 0; n < st::Size; ++n) {
    z[n] = y[n] - a.xs[n];
    out[n] = 0.0;
  }
  const imex::StiffRows v = imex::multiply(a.L, z);
  for (int i = 0; i < kWheels; ++i) {
    out[st::Omega + i] = v.omega[i];
    out[st::Act + i] = v.act[i];
  }
}

int fe(double t, N_Vector y, N_Vector ydot, void* data) {
  auto& a = *static_cast<ArkData*>(data);
  StateVec x, f;
  to_state(y, x);
  try {
    eval(a.p->model, a.p->inputs, a.hold, x, t, f, a.guess);
  } catch (const SimulationError&) {
    return 1;  // recoverable: ARKODE retries with a shorter step
  }
  double li[st::Size];
  implicit_part(a, x, li);
  double* out = N_VGetArrayPointer(ydot);
  for (int n = 0; n < st::Size; ++n) out[n] = f[n] - li[n];
  return 0;
}

int fi(double, N_Vector y, N_Vector ydot, void* data) {
  const auto& a = *static_cast<ArkData*>(data);
  StateVec x;
  to_state(y, x);
  implicit_part(a, x, N_VGetArrayPointer(ydot));
  return 0;
}

int jac(double, N_Vector, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector, N_Vector) {
  const SpinJacobian& L = static_cast<ArkData*>(data)->L;
  SUNMatZero(J);
  for (int i = 0; i < kWheels; ++i) {
    const int w = st::Omega + i, act = st::Act + i;
    SM_ELEMENT_D(J, w, w) = L.omega[i];
    SM_ELEMENT_D(J, w, st::Vx) = L.vx[i];
    SM_ELEMENT_D(J, w, st::Vy) = L.vy[i];
    SM_ELEMENT_D(J, w, st::R) = L.r[i];
    SM_ELEMENT_D(J, w, act) += L.act[i];
    SM_ELEMENT_D(J, act, act) = L.act_self;
  }
  return 0;
}

void check(int flag, const char* what) {
  if (flag < 0) throw std::runtime_error(std::string("ARKODE: ") + what);
}

// ARKStep with ARK3(2)4L[2]SA over the segments: one integrator, reset at each segment
// (new hold, new split) with the step it had reached.
Outcome arkode(const Problem& p, double rel_tol, double abs_tol) {
  SUNContext ctx;
  check(SUNContext_Create(nullptr, &ctx), "context");
  ArkData a{&p, {}, {}, {}, initial_state(p.model, p.scenario.initial.speed_mps)};
  N_Vector y = N_VNew_Serial(st::Size, ctx);
  std::copy(a.xs.begin(), a.xs.end(), N_VGetArrayPointer(y));
  void* mem = ARKStepCreate(fe, fi, 0.0, y, ctx);
  check(ARKStepSetUserData(mem, &a), "user data");
  check(ARKStepSStolerances(mem, rel_tol, abs_tol), "tolerances");
  ARKodeButcherTable Bi = ARKodeButcherTable_LoadDIRK(ARKODE_ARK324L2SA_DIRK_4_2_3);
  ARKodeButcherTable Be = ARKodeButcherTable_LoadERK(ARKODE_ARK324L2SA_ERK_4_2_3);
  check(ARKStepSetTables(mem, 3, 2, Bi, Be), "tables");
  SUNMatrix A = SUNDenseMatrix(st::Size, st::Size, ctx);
  SUNLinearSolver LS = SUNLinSol_Dense(y, A, ctx);
  check(ARKStepSetLinearSolver(mem, LS, A), "linear solver");
  check(ARKStepSetJacFn(mem, jac), "Jacobian");
  check(ARKStepSetLinear(mem, 0), "linear");
  check(ARKStepSetMaxNumSteps(mem, 1'000'000), "max steps");
  double t = 0.0;
  bool first = true;
  for (const Segment& s : p.segments) {
    a.hold = s.hold;
    to_state(y, a.xs);
    StateVec f;
    eval(p.model, p.inputs, a.hold, a.xs, t, f, a.guess, &a.L);
    if (!first) {
      double h = 0.0;
      check(ARKStepGetCurrentStep(mem, &h), "current step");
      check(ARKStepReset(mem, t, y), "reset");
      check(ARKStepSetInitStep(mem, h), "initial step");
    }
    first = false;
    check(ARKStepSetStopTime(mem, s.t1), "stop time");
    check(ARKStepEvolve(mem, s.t1, y, &t, ARK_NORMAL), "evolve");
  }
  Outcome out;
  to_state(y, out.x);
  long steps = 0, fails = 0;
  ARKStepGetNumSteps(mem, &steps);
  ARKStepGetNumErrTestFails(mem, &fails);
  out.steps = steps;
  out.rejected = fails;
  ARKodeButcherTable_Free(Bi);
  ARKodeButcherTable_Free(Be);
  SUNLinSolFree(LS);
  SUNMatDestroy(A);
  N_VDestroy(y);
  ARKStepFree(&mem);
  SUNContext_Free(&ctx);
  return out;
}

const StateVec& reference() {
  static const StateVec x = in_house(paper_smc(), integ::Method::Dopri5, 1e-12, 1e-12).x;
  return x;
}

double weighted_error(const StateVec& x) {
  const StateVec& r = reference();
  double e = 0.0;
  for (int n = 0; n < st::Size; ++n)
    e = std::max(e, std::abs(x[n] - r[n]) / (1e-6 + 2e-5 * std::abs(r[n])));
  return e;
}

// range(0): rel_tol = 2e-5 / 10^(range/2) (0: the default); abs_tol = rel_tol / 20.
double tol(const benchmark::State& state) {
  return 2e-5 * std::pow(10.0, -0.5 * static_cast<double>(state.range(0)));
}

void report(benchmark::State& state, const Outcome& o) {
  state.counters["rel_tol"] = tol(state);
  state.counters["steps"] = static_cast<double>(o.steps);
  state.counters["rejected"] = static_cast<double>(o.rejected);
  state.counters["error"] = weighted_error(o.x);
}

void BM_SegmentsInHouseArk3(benchmark::State& state) {
  const Problem& p = paper_smc();
  reference();
  Outcome o;
  for (auto _ : state) {
    o = in_house(p, integ::Method::Ark3, tol(state), tol(state) / 20);
    benchmark::DoNotOptimize(o.x);
  }
  report(state, o);
}
BENCHMARK(BM_SegmentsInHouseArk3)->DenseRange(0, 6)->Unit(benchmark::kMillisecond);

void BM_SegmentsInHouseAuto(benchmark::State& state) {
  const Problem& p = paper_smc();
  reference();
  Outcome o;
  for (auto _ : state) {
    o = in_house(p, integ::Method::Auto, tol(state), tol(state) / 20);
    benchmark::DoNotOptimize(o.x);
  }
  report(state, o);
}
BENCHMARK(BM_SegmentsInHouseAuto)->DenseRange(0, 6)->Unit(benchmark::kMillisecond);

void BM_SegmentsArkode(benchmark::State& state) {
  const Problem& p = paper_smc();
  reference();
  Outcome o;
  for (auto _ : state) {
    o = arkode(p, tol(state), tol(state) / 20);
    benchmark::DoNotOptimize(o.x);
  }
  report(state, o);
}
BENCHMARK(BM_SegmentsArkode)->DenseRange(0, 6)->Unit(benchmark::kMillisecond);

}  // namespace
