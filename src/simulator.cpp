#include "blowout/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>

#include "blowout/drivers/driver.hpp"
#include "blowout/inputs.hpp"
#include "blowout/limits.hpp"
#include "car_system.hpp"
#include "integrator.hpp"

namespace blowout {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Two event times closer than this are the same instant.
bool same_time(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b));
}

// The system as the integrators see it: the derivative under the current hold, its
// load loop started where the previous evaluation ended.
struct Rhs {
  const Model* model;
  const OpenLoopInputs* inputs;
  const Driver* driver;  // null: the open-loop steer input
  const Hold* hold;
  const double* brake_start;  // the driver's brake start (a step's: switched at its event)
  LoadGuess* guess;
  // The tyre solution of the last evaluation with the Jacobian (the IMEX steps' ends), and
  // where it was computed.
  struct Kept {
    TyreSolution tyres;
    StateVec x{};
    double t = -1.0;
  };
  Kept* last;
  // The inputs at (x, t): the steer angle is the driver's state when it steers.
  Inputs at(const StateVec& x, double t) const {
    Inputs in = inputs->at(t, *hold, *brake_start);
    if (driver)
      in.delta = std::visit([&](const auto& d) { return d.applied(x[st::Delta]); }, *driver);
    return in;
  }
  void steer_rate(const StateVec& x, StateVec& dxdt) const {
    if (driver)
      dxdt[st::Delta] = std::visit([&](const auto& d) { return d.rate(x[st::Delta]); }, *driver);
  }
  void operator()(const StateVec& x, StateVec& dxdt, double t) const {
    const Inputs in = at(x, t);
    TyreSolution ts;
    solve_tyres(*model, in, x, *guess, ts, false);
    finish_derivative(*model, in, x, ts, dxdt);
    steer_rate(x, dxdt);
  }
  // The same, with the stiff part of the Jacobian; keeps the tyre solution in *last.
  void operator()(const StateVec& x, StateVec& dxdt, SpinJacobian& jac, double t) const {
    const Inputs in = at(x, t);
    solve_tyres(*model, in, x, *guess, last->tyres, true);
    last->x = x;
    last->t = t;
    finish_derivative(*model, in, x, last->tyres, dxdt, nullptr, &jac);
    steer_rate(x, dxdt);
  }
};

// The speed of the CG, m/s.
double speed(const StateVec& x) {
  return std::sqrt(x[st::Vx] * x[st::Vx] + x[st::Vy] * x[st::Vy]);
}

// Advances the state with the chosen method from one event time to the next and
// locates the stop (vx = v_stop) inside a step when it happens: the car's use of the
// integrator unit (src/integrator.hpp).
class Integrator {
 public:
  explicit Integrator(const NumericsParams& n, double v_stop)
      : integ_(settings(n)), v_stop_(v_stop) {}

  // Integrates from t to t_next (t is set to t_next). dxdt and jac hold the derivative
  // and the stiff part of the Jacobian at (x, t) on entry and on return (auto, ark3 and
  // ark4 read jac). Returns true, with x and t at the stop instant, when the speed falls
  // to v_stop on the way.
  bool advance(const Rhs& rhs, StateVec& x, StateVec& dxdt, SpinJacobian& jac, double& t,
               double t_next, RunResult& res) {
    // The witness of the stop: it falls through zero where the speed falls to v_stop (a
    // spinning car slides sideways with a small vx: it has not stopped).
    const auto stop = [v = v_stop_](const StateVec& s) { return speed(s) - v; };
    const bool stopped = integ_.advance(imex::CarSystem<Rhs>{rhs}, x, dxdt, jac, t, t_next, stop);
    res.steps = integ_.stats().steps;
    res.rejected = integ_.stats().rejected;
    return stopped;
  }

  // rk4 at a step too long for the stiffest wheel spin or actuator it met: the warning,
  // naming the step, the rate and the longest stable step; empty otherwise.
  std::string instability(const NumericsParams& n) const {
    const integ::Stats& st = integ_.stats();
    if (n.method != Method::Rk4 || !(st.rk4_h_rate > integ::kRk4Stability)) return {};
    auto g = [](const char* f, double v) {
      char buf[32];
      std::snprintf(buf, sizeof buf, f, v);
      return std::string(buf);
    };
    const std::string limit = bound_text(integ::kRk4Stability / st.rk4_rate);
    return "numerics.fixed_step_s = " + g("%g", n.fixed_step_s) +
           " s is beyond rk4's stability limit: the stiffest wheel spin or actuator reached a "
           "decay rate of " +
           g("%.4g", st.rk4_rate) + " 1/s, for which rk4 is stable only with steps up to " +
           g("%g", integ::kRk4Stability) + " / rate = " + limit +
           " s; the results may be inaccurate (use numerics.fixed_step_s <= " + limit +
           " or an adaptive numerics.method)";
  }

 private:
  static integ::Settings settings(const NumericsParams& n) {
    integ::Settings s;
    switch (n.method) {
      case Method::Auto:
        s.method = integ::Method::Auto;
        break;
      case Method::Ark3:
        s.method = integ::Method::Ark3;
        break;
      case Method::Ark4:
        s.method = integ::Method::Ark4;
        break;
      case Method::Dopri5:
        s.method = integ::Method::Dopri5;
        break;
      case Method::Rk4:
        s.method = integ::Method::Rk4;
        break;
    }
    s.rel_tol = n.rel_tol;
    s.abs_tol = n.abs_tol;
    s.fixed_step = n.fixed_step_s;
    s.max_steps = static_cast<long>(kMaxSteps);  // the bound a run is checked against
    // What to change when the integration fails: rk4 has no tolerance, its step is
    // fixed (and unstable where it is too long for the stiffest wheel spin or actuator).
    s.failure_hint = n.method == Method::Rk4
                         ? " (try a shorter numerics.fixed_step_s or an adaptive numerics.method)"
                         : " (try a looser numerics.rel_tol or numerics.method)";
    return s;
  }

  integ::Integrator<imex::CarSystem<Rhs>> integ_;
  double v_stop_;
};

// Running maxima and the final values of docs/model.md at an output sample (t, x) with
// its road coordinates, sideslip and held torques; lane: the lane-exit offset.
void accumulate(Metrics& m, double t, const StateVec& x, const PathCoords& road, double beta,
                const Hold& hold, double lane) {
  const double y = std::abs(road.e_y);
  m.max_lateral_deviation_m = std::max(m.max_lateral_deviation_m, y);
  if (!m.lane_exit_time_s && y > lane) m.lane_exit_time_s = t;
  m.peak_yaw_rate_radps = std::max(m.peak_yaw_rate_radps, std::abs(x[st::R]));
  if (speed(x) >= kSideslipMinSpeed_mps)
    m.peak_sideslip_rad = std::max(m.peak_sideslip_rad, std::abs(beta));
  if (std::abs(road.e_psi) > kSpinHeading_rad) m.spun = true;
  for (double tc : hold.Tcontrol)
    m.peak_brake_torque_control_Nm = std::max(m.peak_brake_torque_control_Nm, tc);
}

}  // namespace

RunResult simulate(const Scenario& sc, const RunOptions& opt) {
  check_run_bounds(sc);  // bounded work, before anything runs
  const Model md(sc);
  const OpenLoopInputs inputs(sc);
  const Road road = road_of(sc);
  std::optional<Driver> driver = make_driver(sc.driver, md, road, sc.blowout);
  Controller controller(md, sc.controller, sc.blowout);
  Hold hold;
  ControlSignals signals;
  Integrator integ(sc.numerics, sc.simulation.v_stop_mps);
  LoadGuess guess;
  Rhs::Kept kept;
  // A brake step is switched on at its instant, an event (the breakpoints include it):
  // until then its start is +infinity, from then -infinity; a ramp starts at its start.
  // (A ramp shorter than the event tolerance is one instant, and so a step too.)
  const bool brake_step =
      inputs.brakes() &&
      (inputs.brake_ramp() <= 0.0 ||
       same_time(inputs.brake_start(), inputs.brake_start() + inputs.brake_ramp()));
  const double brake_step_at = inputs.brake_start();
  bool brake_step_pending = brake_step && !(brake_step_at <= 0.0 || same_time(0.0, brake_step_at));
  double brake_start = !brake_step ? brake_step_at : brake_step_pending ? kInf : -kInf;
  const Rhs rhs{&md, &inputs, driver ? &*driver : nullptr, &hold, &brake_start, &guess, &kept};
  RunResult res;
  if (opt.storage) res.samples = std::move(*opt.storage), res.samples.clear();
  const double lane = lane_exit_offset(sc);
  // The samples, allocated once for up to t_end (at most 65536 rows: a long run grows
  // past that). Grown by doubling instead, a run's few hundred kilobytes go back to the
  // kernel and are fetched again at every run (glibc's mmap and trim thresholds), which
  // made a recorded paper run take 2.7 ms instead of 0.7 (docs/performance.md).
  if (opt.record)
    res.samples.reserve(std::min<std::size_t>(
        65536,
        static_cast<std::size_t>(sc.simulation.t_end_s / sc.simulation.output_interval_s) + 2));

  const double t_end = sc.simulation.t_end_s;
  const double dt_out = sc.simulation.output_interval_s;
  const bool controlled = controller.sampled();  // a law, the ABS or a detector
  ControlTally tally;
  const double Ts = sc.controller.sample_time_s;
  const std::vector<double> bps = inputs.breakpoints();
  std::size_t ib = 0;
  long k = 0, j = 0, kd = 0;  // next controller, output and driver sample
  const double Td = driver ? sc.driver.sample_time_s : kInf;  // every driver's period
  double last_recorded = -kInf;

  StateVec x = initial_state(md, sc.initial.speed_mps);
  double t = 0.0;
  // The driver steers from the start: its angle starts at its command there.
  if (driver) {
    std::visit([&](auto& d) { d.sample(0.0, x); }, *driver);
    x[st::Delta] = std::visit([](const auto& d) { return d.command(); }, *driver);
    kd = 1;
  }
  // The CG's last projection on the road, and the path travelled when it was made: the
  // next projection starts from s_cg plus the path since, so that it finds the car however
  // far apart the output samples are (the search stays within 25 m of its start).
  double s_cg = 0.0, path_at_s_cg = 0.0;
  PathCoords last_road;
  StateVec dxdt;       // derivative at (x, t) under the current hold
  SpinJacobian jac;    // the stiff part of the Jacobian there (for auto, ark3, ark4)
  bool fresh = false;  // diag below was computed at (x, t) with the current hold
  Diagnostics diag;

  // The tyre solution at (x, t): the one the integrator's last evaluation left when it
  // is there (the hold does not change it), else solved now, its load loop started from
  // the last evaluation (from rest, Newton may not converge in a spin).
  // in: the inputs at (x, t).
  auto tyres_here = [&](const Inputs& in) -> const TyreSolution& {
    if (!(kept.t == t && kept.x == x)) {
      solve_tyres(md, in, x, guess, kept.tyres, true);
      kept.x = x;
      kept.t = t;
    }
    return kept.tyres;
  };
  // Evaluates dxdt at (x, t) under the current hold; with diagnostics when asked.
  auto evaluate = [&](bool with_diag) {
    const Inputs in = rhs.at(x, t);
    const TyreSolution& ts = tyres_here(in);
    finish_derivative(md, in, x, ts, dxdt, with_diag ? &diag : nullptr, &jac);
    rhs.steer_rate(x, dxdt);
    fresh = with_diag;
  };
  // The state integrates the whole path (a smooth integrand, whatever the step); the
  // path since the blow-out is its increase from the onset, where a step always ends.
  std::optional<double> path_at_onset;
  const double path_start_s = sc.blowout.wheel == kNoWheel ? 0.0 : sc.blowout.onset_s;
  auto mark_onset = [&]() {
    if (!path_at_onset && (t >= path_start_s || same_time(t, path_start_s)))
      path_at_onset = x[st::Path];
  };
  auto path_since_onset = [&]() { return path_at_onset ? x[st::Path] - *path_at_onset : 0.0; };
  // An output sample: the metrics need only the state; a Sample is built when recording.
  auto record = [&]() {
    const double beta = std::atan2(x[st::Vy], x[st::Vx]);
    const PathCoords pc =
        road.project(x[st::X], x[st::Y], x[st::Psi], s_cg + (x[st::Path] - path_at_s_cg));
    s_cg = pc.s;
    path_at_s_cg = x[st::Path];
    last_road = pc;
    accumulate(res.metrics, t, x, pc, beta, hold, lane);
    last_recorded = t;
    if (!opt.record) return;
    // Outputs need the derivative's diagnostics.
    if (!fresh) {
      StateVec scratch;
      const Inputs in = rhs.at(x, t);
      finish_derivative(md, in, x, tyres_here(in), scratch, &diag);
    }
    Sample& s = res.samples.emplace_back();
    s.t = t;
    s.x = x;
    s.path_m = path_since_onset();
    s.beta_rad = beta;
    s.road = pc;
    s.d = diag;
    s.hold = hold;
    s.ctrl = signals;
  };

  evaluate(opt.record);
  bool stopped = speed(x) <= sc.simulation.v_stop_mps;
  while (!stopped) {
    mark_onset();
    // The driver's brake step: on from here, the derivative with it.
    if (brake_step_pending) [[unlikely]] {
      if (t >= brake_step_at || same_time(t, brake_step_at)) {
        brake_step_pending = false;
        brake_start = -kInf;
        evaluate(opt.record);
      }
    }
    // Driver sample: a new steer command (only the steer angle's rate changes).
    if (driver && same_time(t, kd * Td)) {
      std::visit([&](auto& d) { d.sample(t, x); }, *driver);
      rhs.steer_rate(x, dxdt);
      ++kd;
    }
    // Controller sample: measure, update, hold; the derivative changes with the hold.
    if (controlled && same_time(t, k * Ts)) {
      // The measurement reads only the tyre part of the diagnostics (Controller::measure):
      // the derivative is completed once, under the new hold, below.
      if (!fresh) tyre_diagnostics(tyres_here(rhs.at(x, t)), diag);
      signals = controller.update(t, x, diag, hold);
      tally.sample(t, hold.Tcontrol, signals.active);
      evaluate(opt.record);
      ++k;
    }
    if (same_time(t, j * dt_out)) {
      record();
      ++j;
    }
    if (t >= t_end || same_time(t, t_end)) break;

    // Events at t or before (closer than the time tolerance: an interval below it) are
    // passed, so that the next event is strictly later and the state moves on.
    while (j * dt_out <= t || same_time(t, j * dt_out)) ++j;
    while (controlled && (k * Ts <= t || same_time(t, k * Ts))) ++k;
    while (driver && (kd * Td <= t || same_time(t, kd * Td))) ++kd;
    // Next event: an output or controller sample, an input kink, or the end.
    double t_next = std::min(t_end, j * dt_out);
    if (controlled) t_next = std::min(t_next, k * Ts);
    if (driver) t_next = std::min(t_next, kd * Td);
    while (ib < bps.size() && (bps[ib] <= t || same_time(bps[ib], t))) ++ib;
    if (ib < bps.size()) t_next = std::min(t_next, bps[ib]);

    stopped = integ.advance(rhs, x, dxdt, jac, t, t_next, res);
    fresh = false;
  }

  // The final instant, unless it was just recorded.
  mark_onset();
  if (!same_time(t, last_recorded)) record();
  Metrics& m = res.metrics;
  m.stop_time_s = t;
  m.stopped = stopped;
  m.x_end_m = x[st::X];
  m.y_end_m = x[st::Y];
  m.psi_end_rad = x[st::Psi];
  m.speed_end_mps = speed(x);
  m.lateral_offset_end_m = last_road.e_y;  // the final instant is always recorded
  m.heading_error_end_rad = last_road.e_psi;
  m.path_after_blowout_m = path_since_onset();
  tally.finish(t, m.control_effort_Nms, m.control_chatter_Nmps);
  if (std::string w = integ.instability(sc.numerics); !w.empty()) res.warnings.push_back(w);
  const Detection& det = controller.detection();
  if (det.fired()) {
    m.detection_time_s = det.since;
    m.detected_wheel = kWheelNames[det.wheel];
  } else if (sc.controller.detection == DetectionMethod::Known && sc.blowout.wheel != kNoWheel &&
             sc.blowout.onset_s <= t) {
    m.detection_time_s = sc.blowout.onset_s;  // told, even when nothing samples
    m.detected_wheel = kWheelNames[sc.blowout.wheel];
  }
  return res;
}

}  // namespace blowout
