#include "blowout/simulator.hpp"

#include <algorithm>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "ark_imex.hpp"
#include "blowout/inputs.hpp"

namespace blowout {

namespace odeint = boost::numeric::odeint;

namespace {

using Dopri5 = odeint::runge_kutta_dopri5<StateVec>;

// PI step-size control (Gustafsson's, with the constants of Hairer's DOPRI5) through
// Odeint's StepAdjuster customisation point. Where the wheel-spin stiffness bounds the
// step, it halves the rejections of the default controller, which looks at the last
// error only.
class PiStepAdjuster {
 public:
  using time_type = double;
  using value_type = double;
  double decrease_step(double dt, double err, int /*error_order*/) const {
    rejected_ = true;
    return dt * std::max(0.2, 0.9 * std::pow(err, -0.2));
  }
  double increase_step(double dt, double err, int /*stepper_order*/) const {
    err = std::max(err, 1e-4);
    double fac = std::clamp(0.9 * std::pow(err, -0.17) * std::pow(prev_err_, 0.04), 0.2, 10.0);
    if (rejected_) fac = std::min(fac, 1.0);  // no growth right after a rejection
    rejected_ = false;
    prev_err_ = err;
    return dt * fac;
  }
  bool check_step_size_limit(double) { return true; }
  double get_max_dt() { return 0.0; }

 private:
  // Odeint calls the adjuster through const member functions.
  mutable double prev_err_ = 1e-4;
  mutable bool rejected_ = false;
};

using ErrorChecker =
    odeint::default_error_checker<double, odeint::array_algebra, odeint::default_operations>;
using ControlledDopri5 = odeint::controlled_runge_kutta<Dopri5, ErrorChecker, PiStepAdjuster>;
using Rk4 = odeint::runge_kutta4<StateVec>;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMinStep_s = 1e-12;
constexpr long kMaxSteps = 50'000'000;

// Two event times closer than this are the same instant.
bool same_time(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b));
}

// The system as the integrators see it: the derivative under the current hold, its
// load loop started where the previous evaluation ended.
struct Rhs {
  const Model* model;
  const OpenLoopInputs* inputs;
  const Hold* hold;
  LoadGuess* guess;
  // The tyre solution of the last evaluation with the Jacobian (the IMEX steps' ends), and
  // where it was computed.
  struct Kept {
    TyreSolution tyres;
    StateVec x{};
    double t = -1.0;
  };
  Kept* last;
  void operator()(const StateVec& x, StateVec& dxdt, double t) const {
    const Inputs in = inputs->at(t, hold->Tcontrol);
    TyreSolution ts;
    solve_tyres(*model, in, x, *guess, ts, false);
    finish_derivative(*model, in, x, ts, dxdt);
  }
  // The same, with the stiff part of the Jacobian; keeps the tyre solution in *last.
  void operator()(const StateVec& x, StateVec& dxdt, SpinJacobian& jac, double t) const {
    const Inputs in = inputs->at(t, hold->Tcontrol);
    solve_tyres(*model, in, x, *guess, last->tyres, true);
    last->x = x;
    last->t = t;
    finish_derivative(*model, in, x, last->tyres, dxdt, nullptr, &jac);
  }
};

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

[[noreturn]] void throw_step_collapse(double t) {
  throw SimulationError("numerical failure at t = " + fmt(t) +
                        " s: the step size collapsed below " + fmt(kMinStep_s) +
                        " s (try a looser numerics.rel_tol or numerics.method)");
}

[[noreturn]] void throw_too_many_steps(double t) {
  throw SimulationError("numerical failure at t = " + fmt(t) + " s: more than " +
                        std::to_string(kMaxSteps) + " steps");
}

void check_finite(const StateVec& x, double t) {
  for (int i = 0; i < st::Size; ++i)
    if (!std::isfinite(x[i]))
      throw SimulationError("numerical failure at t = " + fmt(t) + " s: state " +
                            std::string(kStateNames[i]) + " became " + fmt(x[i]));
}

// Advances the state with the chosen method from one event time to the next and
// locates the stop (vx = v_stop) inside a step when it happens.
class Integrator {
 public:
  explicit Integrator(const NumericsParams& n, double v_stop)
      : method_(n.method),
        controlled_(ControlledDopri5::error_checker_type(n.abs_tol, n.rel_tol)),
        h_fixed_(n.fixed_step_s),
        v_stop_(v_stop),
        abs_tol_(n.abs_tol),
        rel_tol_(n.rel_tol) {}

  // Integrates from t to t_next (t is set to t_next). dxdt and jac hold the derivative
  // and the stiff part of the Jacobian at (x, t) on entry and on return (dopri5 reuses
  // its last stage; auto, ark3 and ark4 read jac). Returns true, with x and t at the
  // stop instant, when vx falls to v_stop on the way.
  bool advance(const Rhs& rhs, StateVec& x, StateVec& dxdt, SpinJacobian& jac, double& t,
               double t_next, RunResult& res) {
    switch (method_) {
      case Method::Rk4:
        return advance_rk4(rhs, x, dxdt, jac, t, t_next, res);
      case Method::Ark3:
        return advance_ark(imex::kArk324, false, rhs, x, dxdt, jac, t, t_next, res);
      case Method::Auto:
        return advance_ark(imex::kArk324, true, rhs, x, dxdt, jac, t, t_next, res);
      case Method::Ark4:
        return advance_ark(imex::kArk436, false, rhs, x, dxdt, jac, t, t_next, res);
      case Method::Dopri5:
        break;
    }
    return advance_dopri5(rhs, x, dxdt, jac, t, t_next, res);
  }

 private:
  // The largest rate of the stiff part, 1/s: |lambda| of the fastest wheel spin or actuator.
  static double stiffness(const SpinJacobian& L) {
    double s = std::abs(L.act_self);
    for (double v : L.omega) s = std::max(s, std::abs(v));
    return s;
  }

  // The weighted error of a step: the largest component of err over
  // abs_tol + rel_tol * max(|x|, |xn|).
  double error_norm(const StateVec& err, const StateVec& x, const StateVec& xn) const {
    StateVec q;  // the ratios first (the divisions are independent), then their maximum
    for (int n = 0; n < st::Size; ++n)
      q[n] = std::abs(err[n]) / (abs_tol_ + rel_tol_ * std::max(std::abs(x[n]), std::abs(xn[n])));
    double e = 0.0;
    for (double v : q)
      if (!(v <= e)) e = v;  // a NaN wins: the step is rejected
    return e;
  }

  // The IMEX method ark; with switching (method auto), Dormand-Prince instead for the
  // steps that are shorter than what is left of the interval (accuracy-bound, where an
  // order-5 method takes fewer evaluations) and short enough for the wheel spins'
  // stiffness (|h lambda| <= kExplicitStability on the real axis).
  template <int S>
  bool advance_ark(const imex::Tableau<S>& ark, bool switching, const Rhs& rhs, StateVec& x,
                   StateVec& dxdt, SpinJacobian& jac, double& t, double t_next, RunResult& res) {
    constexpr double kExplicitStability = 2.0;  // Dormand-Prince is stable to about 3.3
    if (dt_ <= 0.0) dt_ = std::min(1e-3, t_next - t);
    while (!same_time(t, t_next)) {
      const double left = t_next - t;
      const bool clipped = dt_ >= left;
      const double h = clipped ? left : dt_;
      const bool explicit_step = switching && !clipped && h * stiffness(jac) <= kExplicitStability;
      const int order = explicit_step ? imex::kDopri5.order : ark.order;
      StateVec xn, err, fn;
      SpinJacobian jac_n;
      const LoadGuess guess = *rhs.guess;
      double e;
      try {
        if (explicit_step)
          imex::explicit_step(rhs, x, dxdt, t, h, xn, fn, jac_n, err);
        else
          imex::step(ark, rhs, x, dxdt, jac, t, h, xn, &err);
        e = error_norm(err, x, xn);
      } catch (const SimulationError&) {
        // A stage of a too long step can reach a state the load-transfer loop cannot
        // solve: a rejected step, unless the step is already as short as it gets.
        if (h < kMinStep_s) throw;
        *rhs.guess = guess;
        e = std::numeric_limits<double>::infinity();
      }
      if (!(e <= 1.0)) {  // also when e is NaN
        ++res.rejected;
        if (h < kMinStep_s) throw_step_collapse(t);
        dt_ = h * std::clamp(0.9 * std::pow(e, -1.0 / order), 0.2, 0.9);
        rejected_ = true;
        continue;
      }
      if (++res.steps > kMaxSteps) throw_too_many_steps(t);
      check_finite(xn, t + h);
      // PI step-size control (Gustafsson) for an error of order h^(order).
      const double log_e = std::log(std::max(e, 1e-4));
      double fac =
          std::clamp(0.9 * std::exp((-0.7 * log_e + 0.4 * log_prev_err_) / order), 0.2, 5.0);
      if (rejected_) fac = std::min(fac, 1.0);
      rejected_ = false;
      log_prev_err_ = log_e;
      // A clipped step says little about the step the dynamics allow: keep the old one.
      dt_ = clipped ? std::max(dt_, h * fac) : h * fac;
      if (xn[st::Vx] <= v_stop_) {
        double t_stop;
        locate_stop(rhs, x, dxdt, jac, t, h, xn, t_stop, explicit_step);
        x = xn;
        t = t_stop;
        rhs(x, dxdt, jac, t);
        return true;
      }
      x = xn;
      t += h;
      if (explicit_step) {  // its last stage is the derivative at the new state
        dxdt = fn;
        jac = jac_n;
      } else {
        rhs(x, dxdt, jac, t);
      }
    }
    t = t_next;
    return false;
  }

  bool advance_dopri5(const Rhs& rhs, StateVec& x, StateVec& dxdt, const SpinJacobian& jac,
                      double& t, double t_next, RunResult& res) {
    if (dt_ <= 0.0) dt_ = std::min(1e-3, t_next - t);
    while (!same_time(t, t_next)) {
      const double left = t_next - t;
      const bool clipped = dt_ >= left;
      double h = clipped ? left : dt_;
      const StateVec x_prev = x, dxdt_prev = dxdt;
      const double t_prev = t;
      const LoadGuess guess = *rhs.guess;
      bool failed;
      try {
        failed = controlled_.try_step(rhs, x, dxdt, t, h) == odeint::fail;
      } catch (const SimulationError&) {  // as in advance_ark
        if (h < kMinStep_s) throw;
        x = x_prev;
        dxdt = dxdt_prev;
        t = t_prev;
        *rhs.guess = guess;
        dt_ = 0.2 * h;
        failed = true;
      }
      if (failed) {
        ++res.rejected;
        if (h < kMinStep_s) throw_step_collapse(t);
        dt_ = std::min(dt_, h);
        continue;
      }
      if (++res.steps > kMaxSteps) throw_too_many_steps(t);
      // A clipped step says little about the step the dynamics allow: keep the old one.
      dt_ = clipped ? std::max(dt_, h) : h;
      check_finite(x, t);
      if (x[st::Vx] <= v_stop_) {
        locate_stop(rhs, x_prev, dxdt_prev, jac, t_prev, t - t_prev, x, t);
        return true;
      }
    }
    t = t_next;
    return false;
  }

  bool advance_rk4(const Rhs& rhs, StateVec& x, StateVec& dxdt, const SpinJacobian& jac, double& t,
                   double t_next, RunResult& res) {
    const double t0 = t;
    const long n = std::max(1L, static_cast<long>(std::ceil((t_next - t0) / h_fixed_ - 1e-9)));
    const double h = (t_next - t0) / n;
    for (long k = 0; k < n; ++k) {
      const StateVec x_prev = x, dxdt_prev = dxdt;
      const double t_prev = t0 + k * h;
      rk4_.do_step(rhs, x, dxdt, t_prev, h);
      t = t0 + (k + 1) * h;
      rhs(x, dxdt, t);
      ++res.steps;
      check_finite(x, t);
      if (x[st::Vx] <= v_stop_) {
        locate_stop(rhs, x_prev, dxdt_prev, jac, t_prev, h, x, t);
        return true;
      }
    }
    t = t_next;
    return false;
  }

  // One step of the method from (x0, t0) with the size h, no error control.
  void single_step(const Rhs& rhs, const StateVec& x0, const StateVec& dxdt0,
                   const SpinJacobian& jac0, double t0, double h, StateVec& out,
                   bool explicit_step) {
    if (explicit_step) {
      StateVec fn, err;
      SpinJacobian jac_n;
      imex::explicit_step(rhs, x0, dxdt0, t0, h, out, fn, jac_n, err);
    } else if (method_ == Method::Rk4) {
      rk4_.do_step(rhs, x0, t0, out, h);
    } else if (method_ == Method::Ark3 || method_ == Method::Auto) {
      imex::step(imex::kArk324, rhs, x0, dxdt0, jac0, t0, h, out, nullptr);
    } else if (method_ == Method::Ark4) {
      imex::step(imex::kArk436, rhs, x0, dxdt0, jac0, t0, h, out, nullptr);
    } else {
      StateVec dxdt_out;
      locate_.do_step(rhs, x0, dxdt0, t0, out, dxdt_out, h);
    }
  }

  // vx crossed v_stop within (t0, t0 + H]: find the crossing by the Illinois method on
  // the length of a single step from the saved state.
  void locate_stop(const Rhs& rhs, const StateVec& x0, const StateVec& dxdt0,
                   const SpinJacobian& jac0, double t0, double H, StateVec& x, double& t,
                   bool explicit_step = false) {
    StateVec trial;
    double a = 0.0, fa = x0[st::Vx] - v_stop_;
    double b = H, fb = x[st::Vx] - v_stop_;
    StateVec xb = x;
    int side = 0;
    for (int it = 0; it < 100 && b - a > 1e-13 && fb != 0.0; ++it) {
      const double c = (a * fb - b * fa) / (fb - fa);
      single_step(rhs, x0, dxdt0, jac0, t0, c, trial, explicit_step);
      const double fc = trial[st::Vx] - v_stop_;
      if (std::abs(fc) < 1e-12) {  // converged, on either side
        b = c;
        xb = trial;
        break;
      }
      if (fc < 0.0) {
        b = c;
        fb = fc;
        xb = trial;
        if (side == -1) fa /= 2;
        side = -1;
      } else {
        a = c;
        fa = fc;
        if (side == 1) fb /= 2;
        side = 1;
      }
    }
    x = xb;
    t = t0 + b;
  }

  Method method_;
  ControlledDopri5 controlled_;
  Dopri5 locate_;
  Rk4 rk4_;
  double dt_ = 0.0;
  double h_fixed_;
  double v_stop_;
  double abs_tol_, rel_tol_;
  double log_prev_err_ = std::log(1e-4);  // auto, ark: log of the last accepted step's error
  bool rejected_ = false;                 // auto, ark: the last attempt was rejected
};

// Running maxima and the final values of MODEL.md section 13.
void accumulate(Metrics& m, const Sample& s) {
  const double y = std::abs(s.x[st::Y]);
  m.max_lateral_deviation_m = std::max(m.max_lateral_deviation_m, y);
  if (!m.lane_exit_time_s && y > kLaneExitDeviation_m) m.lane_exit_time_s = s.t;
  m.peak_yaw_rate_radps = std::max(m.peak_yaw_rate_radps, std::abs(s.x[st::R]));
  m.peak_sideslip_rad =
      std::max(m.peak_sideslip_rad, std::abs(std::atan2(s.x[st::Vy], s.x[st::Vx])));
  for (double tc : s.hold.Tcontrol)
    m.peak_brake_torque_control_Nm = std::max(m.peak_brake_torque_control_Nm, tc);
}

}  // namespace

RunResult simulate(const Scenario& sc, const RunOptions& opt) {
  const Model md(sc);
  const OpenLoopInputs inputs(sc);
  Controller controller(md, sc.controller, sc.blowout);
  Hold hold;
  ControlSignals signals;
  Integrator integ(sc.numerics, sc.simulation.v_stop_mps);
  LoadGuess guess;
  Rhs::Kept kept;
  const Rhs rhs{&md, &inputs, &hold, &guess, &kept};
  RunResult res;

  const double t_end = sc.simulation.t_end_s;
  const double dt_out = sc.simulation.output_interval_s;
  const bool controlled = sc.controller.type != ControllerType::None;
  const double Ts = sc.controller.sample_time_s;
  const std::vector<double> bps = inputs.breakpoints();
  std::size_t ib = 0;
  long k = 0, j = 0;  // next controller sample, next output sample
  double last_recorded = -kInf;

  StateVec x = initial_state(md, sc.initial.speed_mps);
  double t = 0.0;
  StateVec dxdt;       // derivative at (x, t) under the current hold
  SpinJacobian jac;    // the stiff part of the Jacobian there (for auto, ark3, ark4)
  bool fresh = false;  // diag below was computed at (x, t) with the current hold
  Diagnostics diag;

  // The tyre solution at (x, t): the one the integrator's last evaluation left when it
  // is there (the hold does not change it), else solved now, its load loop started from
  // the last evaluation (from rest, Newton may not converge in a spin).
  auto tyres_here = [&]() -> const TyreSolution& {
    if (!(kept.t == t && kept.x == x)) {
      solve_tyres(md, inputs.at(t, hold.Tcontrol), x, guess, kept.tyres, true);
      kept.x = x;
      kept.t = t;
    }
    return kept.tyres;
  };
  // Evaluates dxdt at (x, t) under the current hold; with diagnostics when asked.
  auto evaluate = [&](bool with_diag) {
    const TyreSolution& ts = tyres_here();
    finish_derivative(md, inputs.at(t, hold.Tcontrol), x, ts, dxdt, with_diag ? &diag : nullptr,
                      &jac);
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
  auto record = [&]() {
    Sample s;
    s.t = t;
    s.x = x;
    s.path_m = path_since_onset();
    if (opt.record) {
      // Outputs need the derivative's diagnostics; the metrics need only the state.
      if (!fresh) {
        StateVec scratch;
        const TyreSolution& ts = tyres_here();
        finish_derivative(md, inputs.at(t, hold.Tcontrol), x, ts, scratch, &diag);
      }
      s.d = diag;
    }
    s.hold = hold;
    s.ctrl = signals;
    accumulate(res.metrics, s);
    if (opt.record) res.samples.push_back(s);
    last_recorded = t;
  };

  evaluate(opt.record);
  bool stopped = x[st::Vx] <= sc.simulation.v_stop_mps;
  while (!stopped) {
    mark_onset();
    // Controller sample: measure, update, hold; the derivative changes with the hold.
    if (controlled && same_time(t, k * Ts)) {
      if (!fresh) evaluate(true);
      signals = controller.update(t, x, diag, hold);
      evaluate(opt.record);
      ++k;
    }
    if (same_time(t, j * dt_out)) {
      record();
      ++j;
    }
    if (t >= t_end || same_time(t, t_end)) break;

    // Next event: an output or controller sample, an input kink, or the end.
    double t_next = std::min(t_end, j * dt_out);
    if (controlled) t_next = std::min(t_next, k * Ts);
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
  m.path_after_blowout_m = path_since_onset();
  return res;
}

}  // namespace blowout
