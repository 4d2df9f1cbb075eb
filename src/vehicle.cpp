#include "blowout/vehicle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <new>
#include <string>
#include <type_traits>

#include "blowout/errors.hpp"

namespace blowout {

namespace {

constexpr int kNewtonIterations = 40;  // then the bracketing fallback
constexpr int kBracketIterations = 200;

// Sums left and right of each axle first: swapping the sides gives the same bits, so a
// mirrored case (FR burst for FL) is the exact mirror image in floating point too.
double pair_sum(const PerWheel<double>& v) {
  return (v[kFL] + v[kFR]) + (v[kRL] + v[kRR]);
}

// The brake torque law (docs/model.md, brake torque), the one definition that the
// derivative and its Jacobian use: the command clamp(Td + Tc, 0, Tmax), times the slip
// limiter's factor when one is set (it backs the torque off over the last 20% of the
// limit).
BLOWOUT_INLINE double brake_command(const Model& md, double sum) {
  return std::clamp(sum, 0.0, md.Tmax);
}
BLOWOUT_INLINE double slip_limiter_band(const Model& md) {
  return 0.2 * md.slip_limit;
}
BLOWOUT_INLINE double slip_limiter(const Model& md, double sx) {
  return std::clamp((md.slip_limit - sx) / slip_limiter_band(md), 0.0, 1.0);
}

// The stiff part of the Jacobian (see SpinJacobian) from the tyre solution: the tyres'
// slip derivatives at the converged loads, and the chain rule through the slips and the
// brake and rolling-resistance torques.
void spin_jacobian(const Model& md, const Inputs& in, const StateVec& x, const TyreSolution& ts,
                   SpinJacobian& jac) {
  for (int i = 0; i < kWheels; ++i) {
    const double fx_sx = ts.Fx_sx[i], fx_sy = ts.Fx_sy[i], sx = ts.sx[i];
    const double tctl = md.act_tau > 0.0 ? x[st::Act + i] : in.Tcontrol[i];
    // The brake law and its derivatives: d cmd / d Tc, d lim / d sx.
    const double sum = in.Tdriver[i] + tctl;
    const double cmd = brake_command(md, sum);
    const double cmd_d = sum > 0.0 && sum < md.Tmax ? 1.0 : 0.0;
    // The factor on the limited command: the ABS's (held) or the slip limiter's.
    double lim = 1.0, lim_d = 0.0;
    if (md.brake_factor) {
      if (md.abs) {
        lim = in.brake_factor[i];
      } else {
        lim = slip_limiter(md, sx);
        const double v = (md.slip_limit - sx) / slip_limiter_band(md);
        lim_d = v > 0.0 && v < 1.0 ? -1.0 / slip_limiter_band(md) : 0.0;
      }
    }
    const double omega = x[st::Omega + i];
    const double lock = std::clamp(omega * md.inv_omega_eps, -1.0, 1.0);
    const double lock_d = std::abs(omega) < md.omega_eps ? md.inv_omega_eps : 0.0;
    const double R = ts.R[i], inv_den = ts.inv_den[i], u = ts.u[i];
    // The torques that fade in with lock(omega): the brake and the rolling resistance.
    double t_lock = cmd * lim;
    if (md.rolling_resistance) t_lock += ts.f_r[i] * std::max(ts.Fz[i], 0.0) * R;
    // d(omega_dot)/d(sx), d(omega_dot)/d(sy).
    const double d_sx = (-R * fx_sx - cmd * lim_d * lock) * md.inv_Iw;
    const double d_sy = -R * fx_sy * md.inv_Iw;
    // The slips' derivatives with respect to u (forward) and w (lateral wheel speed).
    const bool floor = std::abs(u) < md.v_eps;  // the slip denominator is v_eps
    const double sgn = u < 0.0 ? -1.0 : 1.0;
    const double sx_u = floor ? inv_den : (1.0 - sx * sgn) * inv_den;
    const double sy_u = floor ? 0.0 : -ts.sy[i] * sgn * inv_den;
    const double om_u = d_sx * sx_u + d_sy * sy_u, om_w = d_sy * inv_den;
    // u = vxi c + vyi s, w = -vxi s + vyi c, vxi = vx - r yw, vyi = vy + r xw.
    const double c = ts.c[i], s = ts.s[i];
    jac.omega[i] = -d_sx * R * inv_den - t_lock * lock_d * md.inv_Iw;
    jac.vx[i] = om_u * c - om_w * s;
    jac.vy[i] = om_u * s + om_w * c;
    jac.r[i] = om_u * (-md.yw[i] * c + md.xw[i] * s) + om_w * (md.yw[i] * s + md.xw[i] * c);
    jac.act[i] = md.act_tau > 0.0 ? -cmd_d * lim * lock * md.inv_Iw : 0.0;
  }
  jac.act_self = md.act_tau > 0.0 ? -1.0 / md.act_tau : 0.0;
}

}  // namespace

Model::Model(const Scenario& s)
    : front(make_axle_tyre(s.tyre_front, s.blowout, s.road.friction_factor, s.numerics)),
      rear(make_axle_tyre(s.tyre_rear, s.blowout, s.road.friction_factor, s.numerics)) {
  const auto& v = s.vehicle;
  m = v.mass_kg;
  Iz = v.yaw_inertia_kgm2;
  Iw = v.wheel_inertia_kgm2;
  g = v.gravity_mps2;
  lf = v.cg_to_front_axle_m;
  lr = v.cg_to_rear_axle_m;
  L = lf + lr;
  tf = v.track_front_m;
  tr = v.track_rear_m;
  Tmax = v.brake_torque_max_Nm;
  const double h = v.cg_height_m;

  // Wheel positions.
  xw = {lf, lf, -lr, -lr};
  yw = {tf / 2, -tf / 2, tr / 2, -tr / 2};

  // Load-transfer coefficients, eqs (15)-(18); the lateral transfer shared between the
  // axles by the front share eps_f (Lr / L unless the scenario sets it).
  fz_static = {m * g * lr / (2 * L), m * g * lr / (2 * L), m * g * lf / (2 * L),
               m * g * lf / (2 * L)};
  fz_ax = {-m * h / (2 * L), -m * h / (2 * L), m * h / (2 * L), m * h / (2 * L)};
  const double eps = roll_front_share(v);
  if (eps == lr / L) {  // the paper's share, written as eqs (15)-(18) write it
    fz_ay = {-m * h * lr / (tf * L), m * h * lr / (tf * L), -m * h * lf / (tr * L),
             m * h * lf / (tr * L)};
  } else {
    const double f = eps * m * h / tf, r = (1.0 - eps) * m * h / tr;
    fz_ay = {-f, f, -r, r};
  }

  burst_wheel = s.blowout.wheel;
  burst_friction_ratio = s.blowout.ratio_friction;
  rolling_resistance =
      s.tyre_front.rolling_resistance > 0.0 || s.tyre_rear.rolling_resistance > 0.0;
  drag = 0.5 * v.air_density_kgpm3 * v.drag_area_m2;
  inv_m = 1.0 / m;
  inv_Iz = 1.0 / Iz;
  inv_Iw = 1.0 / Iw;
  v_eps = s.numerics.slip_speed_floor_mps;
  omega_eps = s.numerics.lock_speed_omega_radps;
  inv_omega_eps = 1.0 / omega_eps;
  load_tol = s.numerics.load_transfer_tol;
  act_tau = s.controller.type == ControllerType::None ? 0.0 : s.controller.actuator_time_constant_s;
  inv_act_tau = act_tau > 0.0 ? 1.0 / act_tau : 0.0;
  slip_limit = s.controller.slip_limit;
  abs = s.controller.abs;
  brake_factor = abs || slip_limit > 0.0;  // never both (the scenario refuses it)

  // The nominal linear model: two tyres an axle at their static loads.
  const auto [cf, mu_f] = std::visit(
      [&](const auto& t) {
        return std::pair{t.cornering_stiffness(fz_static[kFL]), t.friction()};
      },
      front);
  const double cr =
      std::visit([&](const auto& t) { return t.cornering_stiffness(fz_static[kRL]); }, rear);
  Cf = 2.0 * cf;
  Cr = 2.0 * cr;
  K_understeer = m / (L * L) * (lr / Cf - lf / Cr);
  mu_ref = mu_f;  // the front tyre's own friction (an MF file's |PDY1| LMUY at FNOMIN)
}

double Model::rolling_radius(int wheel, double p) const {
  return std::visit(
      [&](const auto& t) {
        typename std::decay_t<decltype(t)>::Scratch scratch;
        return t.wheel(is_left(wheel), wheel == burst_wheel, p, scratch).R;
      },
      is_front(wheel) ? front : rear);
}

StateVec initial_state(const Model& md, double v0) {
  StateVec x{};
  x[st::Vx] = v0;
  for (int i = 0; i < kWheels; ++i) x[st::Omega + i] = v0 / md.rolling_radius(i, 0.0);
  return x;
}

TyreForce wheel_tyre_force(const Model& md, int wheel, double p, bool as_burst, double sx,
                           double sy, double Fz) {
  return std::visit(
      [&](const auto& t) {
        using T = std::decay_t<decltype(t)>;
        typename T::Scratch scratch;
        const auto w = t.wheel(is_left(wheel), as_burst, p, scratch);
        return T::at_load(w, T::slip(w, sx, sy), Fz);
      },
      is_front(wheel) ? md.front : md.rear);
}

namespace {

// Room for N slip stages that an evaluation fills before it reads them: not initialised
// when made, each built in place from the tyre model's slip() (no copy).
template <class T, int N>
struct SlipSlots {
  static_assert(std::is_trivially_destructible_v<T>);
  SlipSlots() {}
  union {
    T v[N];
  };
  template <class Make>
  BLOWOUT_INLINE void emplace(int i, Make&& make) {
    ::new (static_cast<void*>(&v[i])) T(make());
  }
  BLOWOUT_INLINE const T& operator[](int i) const { return v[i]; }
};

// The tyres of one evaluation, typed by the axles' models: each wheel's coefficients and
// its slip stage, and the tyre functions by wheel index (i < 2: the front model).
// Its wheel pointers may point into its own scratch: it is never copied.
template <class Front, class Rear>
struct Wheels {
  Wheels() = default;
  Wheels(const Wheels&) = delete;
  Wheels& operator=(const Wheels&) = delete;
  typename Front::Scratch front_scratch;
  typename Rear::Scratch rear_scratch;
  const typename Front::Wheel* fwp[2];
  const typename Rear::Wheel* rwp[2];
  SlipSlots<typename Front::Slip, 2> fs;
  SlipSlots<typename Rear::Slip, 2> rs;

  template <class W>
  BLOWOUT_INLINE void set_wheel(int i, const W& w) {
    if constexpr (std::is_same_v<W, typename Front::Wheel>)
      fwp[i] = &w;
    else
      rwp[i - 2] = &w;
  }
  BLOWOUT_INLINE const typename Front::Wheel& fw(int i) const { return *fwp[i]; }
  BLOWOUT_INLINE const typename Rear::Wheel& rw(int i) const { return *rwp[i]; }
  BLOWOUT_INLINE double radius(int i) const { return i < 2 ? fw(i).R : rw(i - 2).R; }
  BLOWOUT_INLINE double rolling_resistance(int i) const {
    return i < 2 ? fw(i).f_r : rw(i - 2).f_r;
  }
  BLOWOUT_INLINE void set_slip(int i, double sx, double sy) {
    if (i < 2)
      fs.emplace(i, [&] { return Front::slip(fw(i), sx, sy); });
    else
      rs.emplace(i - 2, [&] { return Rear::slip(rw(i - 2), sx, sy); });
  }
  BLOWOUT_INLINE TyreForce at_load(int i, double fz) const {
    return i < 2 ? Front::at_load(fw(i), fs[i], fz) : Rear::at_load(rw(i - 2), rs[i - 2], fz);
  }
  BLOWOUT_INLINE bool load_free(int i, double fz) const {
    return i < 2 ? Front::load_free(fw(i), fs[i], fz) : Rear::load_free(rw(i - 2), rs[i - 2], fz);
  }
  SlipSlopes slopes(int i, double sx, double sy, double fz) const {
    return i < 2 ? Front::slopes(fw(i), fs[i], sx, sy, fz)
                 : Rear::slopes(rw(i - 2), rs[i - 2], sx, sy, fz);
  }
};

// Both axles with the same model (the common case): one array, indexed uniformly.
template <class T>
struct Wheels<T, T> {
  Wheels() = default;
  Wheels(const Wheels&) = delete;
  Wheels& operator=(const Wheels&) = delete;
  typename T::Scratch front_scratch, rear_scratch;
  const typename T::Wheel* wh[4];
  SlipSlots<typename T::Slip, 4> sl;

  BLOWOUT_INLINE void set_wheel(int i, const typename T::Wheel& w) { wh[i] = &w; }
  BLOWOUT_INLINE double radius(int i) const { return wh[i]->R; }
  BLOWOUT_INLINE double rolling_resistance(int i) const { return wh[i]->f_r; }
  BLOWOUT_INLINE void set_slip(int i, double sx, double sy) {
    sl.emplace(i, [&] { return T::slip(*wh[i], sx, sy); });
  }
  BLOWOUT_INLINE TyreForce at_load(int i, double fz) const { return T::at_load(*wh[i], sl[i], fz); }
  BLOWOUT_INLINE bool load_free(int i, double fz) const { return T::load_free(*wh[i], sl[i], fz); }
  SlipSlopes slopes(int i, double sx, double sy, double fz) const {
    return T::slopes(*wh[i], sl[i], sx, sy, fz);
  }
};

// The forces at the loads of (ax, ay) and the accelerations they give: one pass of the
// load-transfer loop.
struct LoopPass {
  PerWheel<double> fz, Fx, Fy, fbx, fby, dfbx, dfby;
  double ax_f, ay_f;  // the accelerations the forces give
  bool load_free;     // the forces do not depend on the loads at fz
};

// The load loop's fallback where Newton has not converged: nested bracketing. For a
// given ay, ax*(ay) solves A_x(ax, ay) = ax; then ay solves A_y(ax*(ay), ay) = ay. Each
// by the Illinois method on a bracket widened until the residual changes sign (the tyre
// forces are bounded, so A(a) - a falls through zero as a grows). Returns whether the
// loop converged; lp is then the converged pass. Out of line: it is seldom needed.
template <class Pass, class Converged>
[[gnu::noinline, gnu::cold]] bool bracket_loads(const Model& md, const LoadGuess& guess, Pass& pass,
                                                Converged& converged, LoopPass& lp, int& iter) {
  auto solve_1d = [&](auto&& residual, double guess0) {
    double lo = guess0 - md.g, hi = guess0 + md.g;
    double flo = residual(lo), fhi = residual(hi);
    for (int k = 0; k < 60 && !(flo >= 0.0 && fhi <= 0.0); ++k) {
      if (flo < 0.0) lo -= (hi - lo), flo = residual(lo);
      if (fhi > 0.0) hi += (hi - lo), fhi = residual(hi);
    }
    if (!(flo >= 0.0 && fhi <= 0.0)) return std::numeric_limits<double>::quiet_NaN();
    int side = 0;
    double a = 0.5 * (lo + hi);
    for (int k = 0; k < kBracketIterations && hi - lo > 1e-13 * md.g; ++k) {
      a = (lo * fhi - hi * flo) / (fhi - flo);
      if (!(a > lo && a < hi)) a = 0.5 * (lo + hi);
      const double fa = residual(a);
      if (fa == 0.0) return a;
      if (fa > 0.0) {
        lo = a, flo = fa;
        if (side == 1) fhi *= 0.5;
        side = 1;
      } else {
        hi = a, fhi = fa;
        if (side == -1) flo *= 0.5;
        side = -1;
      }
    }
    return a;
  };
  double ax_star = guess.ax;
  auto ax_of = [&](double ay_v) {
    const double a = solve_1d(
        [&](double ax_v) {
          ++iter;
          pass(ax_v, ay_v, lp);
          return lp.ax_f - ax_v;
        },
        ax_star);
    if (std::isfinite(a)) ax_star = a;  // the next inner solve starts from the last good one
    return a;
  };
  const double ay = solve_1d(
      [&](double ay_v) {
        const double ax_v = ax_of(ay_v);
        pass(ax_v, ay_v, lp);
        return lp.ay_f - ay_v;
      },
      guess.ay);
  const double ax = ax_of(ay);
  if (!(std::isfinite(ax) && std::isfinite(ay))) return false;
  pass(ax, ay, lp);
  return converged(lp);
}

// A tyre force that grows faster with the load than this (N per N: a friction of 2, above
// any real tyre on any road) can leave the load-transfer loop without a solution.
constexpr double kTippingLoadSlope = 2.0;

// The time as the integrator's failures print it (six digits), and what to try. `wheel`
// is the wheel whose force grows the most with its load at the last good accelerations,
// `slope` by how much (N per N); where that is beyond any real friction, the loop has
// likely no solution at all (the quasi-static loads cannot balance a tyre that pulls the
// car over its own axle), and a tolerance does not help.
[[noreturn, gnu::noinline, gnu::cold]] void throw_load_loop(double t, int wheel, double slope,
                                                            const std::string& raised_by,
                                                            const std::string& lower) {
  char text[720];
  if (wheel >= 0 && slope > kTippingLoadSlope) {
    const std::string name(kWheelNames[static_cast<std::size_t>(wheel)]);
    std::snprintf(text, sizeof text,
                  "numerical failure at t = %g s: the load-transfer loop did not converge to "
                  "numerics.load_transfer_tol of m g: the %s tyre's force grows by %.3g N per N "
                  "of its load (its friction%s), and with a friction that high the loads can "
                  "have no solution (the tyre would tip the car over it), whatever the tolerance "
                  "(try a lower %s)",
                  t, name.c_str(), slope, raised_by.c_str(), lower.c_str());
  } else {
    std::snprintf(text, sizeof text,
                  "numerical failure at t = %g s: the load-transfer loop did not converge to "
                  "numerics.load_transfer_tol of m g (try a looser numerics.load_transfer_tol; "
                  "the default is %g)",
                  t, NumericsParams{}.load_transfer_tol);
  }
  throw SimulationError(text);
}

// What raised the friction of wheel i, and the keys that lower it, for the message above:
// the blow-out's friction ratio where wheel i is the burst one after the onset and the
// ratio is above 1; else the road's factor and the axle's tyre friction (a brush tyre's
// key; a Magic Formula tyre's file).
[[gnu::cold]] void friction_keys(const Model& md, const Inputs& in, int i, std::string& raised_by,
                                 std::string& lower) {
  if (i == md.burst_wheel && in.blowout_progress > 0.0 && md.burst_friction_ratio > 1.0) {
    raised_by = ", raised by blowout.ratio_friction";
    lower = "blowout.ratio_friction";
    return;
  }
  const bool front = is_front(i);
  const bool brush = std::holds_alternative<BrushTyre>(front ? md.front : md.rear);
  raised_by = "";
  lower = std::string("road.friction_factor or ") +
          (brush ? std::string(front ? "tyre.front.friction" : "tyre.rear.friction")
                 : std::string("the friction of the ") + (front ? "front" : "rear") +
                       " axle's .tir file (PDX1, PDY1, LMUX, LMUY)");
}

// solve_tyres() with the front wheels steered (Steered) or straight (delta = 0: the
// rotations into the wheel frames drop out), for the axles' tyre models.
template <bool Steered, class Front, class Rear>
void solve_impl(const Model& md, const Front& front, const Rear& rear, const Inputs& in,
                const StateVec& x, LoadGuess& guess, TyreSolution& ts, bool want_slopes) {
  const double psi = x[st::Psi], vx = x[st::Vx], vy = x[st::Vy], r = x[st::R];
  const double delta = in.delta;

  // Each wheel's tyre at the blow-out's progress.
  Wheels<Front, Rear> w;
  const double p = in.blowout_progress;
  for (int i = 0; i < 2; ++i) {
    w.set_wheel(i, front.wheel(i == 0, i == md.burst_wheel, p, w.front_scratch));
    w.set_wheel(i + 2, rear.wheel(i == 0, i + 2 == md.burst_wheel, p, w.rear_scratch));
  }
  ts.delta = delta;

  // Wheel-frame velocities and slips, eqs (13)-(14).
  const double cd = Steered ? std::cos(delta) : 1.0, sd = Steered ? std::sin(delta) : 0.0;
  PerWheel<double> c, s;
  for (int i = 0; i < kWheels; ++i) {
    c[i] = Steered && is_front(i) ? cd : 1.0;
    s[i] = Steered && is_front(i) ? sd : 0.0;
    const double vxi = vx - r * md.yw[i], vyi = vy + r * md.xw[i];
    const double u = Steered ? vxi * c[i] + vyi * s[i] : vxi;
    const double wl = Steered ? -vxi * s[i] + vyi * c[i] : vyi;
    const double inv_den = 1.0 / std::max(std::abs(u), md.v_eps);
    ts.R[i] = w.radius(i);
    ts.f_r[i] = w.rolling_resistance(i);
    ts.u[i] = u;
    ts.inv_den[i] = inv_den;
    ts.sx[i] = (u - x[st::Omega + i] * ts.R[i]) * inv_den;
    ts.sy[i] = wl * inv_den;
    w.set_slip(i, ts.sx[i], ts.sy[i]);
  }
  ts.c = c;
  ts.s = s;

  // Aerodynamic drag: part of the external force, fixed during the loop.
  double aero_x = 0.0, aero_y = 0.0;
  if (md.drag > 0.0) {
    const double v = std::sqrt(vx * vx + vy * vy);
    aero_x = -md.drag * v * vx * md.inv_m;
    aero_y = -md.drag * v * vy * md.inv_m;
  }

  // One pass: loads at (ax, ay), forces, the accelerations they give.
  auto pass = [&](double ax, double ay, LoopPass& lp) __attribute__((always_inline)) {
    lp.fz = md.loads(ax, ay);
    lp.load_free = true;
    for (int i = 0; i < kWheels; ++i) {
      const TyreForce f = w.at_load(i, lp.fz[i]);
      lp.Fx[i] = f.Fx;
      lp.Fy[i] = f.Fy;
      lp.fbx[i] = Steered ? f.Fx * c[i] - f.Fy * s[i] : f.Fx;
      lp.fby[i] = Steered ? f.Fx * s[i] + f.Fy * c[i] : f.Fy;
      lp.dfbx[i] = Steered ? f.dFx_dFz * c[i] - f.dFy_dFz * s[i] : f.dFx_dFz;
      lp.dfby[i] = Steered ? f.dFx_dFz * s[i] + f.dFy_dFz * c[i] : f.dFy_dFz;
      lp.load_free = lp.load_free && lp.fz[i] > 0.0 && f.dFx_dFz == 0.0 && f.dFy_dFz == 0.0;
    }
    lp.ax_f = pair_sum(lp.fbx) * md.inv_m;
    lp.ay_f = pair_sum(lp.fby) * md.inv_m;
    if (md.drag > 0.0) {
      lp.ax_f += aero_x;
      lp.ay_f += aero_y;
    }
  };
  // Whether the loads the forces of a pass give agree with the loads it used.
  const double tol = md.load_tol * md.m * md.g;
  auto converged = [&](LoopPass & lp) __attribute__((always_inline)) {
    const PerWheel<double> fz_f = md.loads(lp.ax_f, lp.ay_f);
    double change = 0.0;
    for (int i = 0; i < kWheels; ++i) {
      change = std::max(change, std::abs(fz_f[i] - lp.fz[i]));
      lp.load_free = lp.load_free && w.load_free(i, fz_f[i]);
    }
    if (lp.load_free) lp.fz = fz_f;  // the forces at the new loads are those just computed
    return change <= tol || lp.load_free;
  };

  // Loads and forces, eqs (11)-(12) and (15)-(18). The loads depend on the CG
  // accelerations, which depend on the forces, which depend on the loads: the loop is
  // solved by Newton's method on (ax, ay) from the guess, with a line search (a step
  // that does not reduce the residual |A(a) - a| is halved back), and by nested
  // bracketing if Newton has not converged after kNewtonIterations passes.
  LoopPass lp;
  double ax = guess.ax, ay = guess.ay;
  double ax_from = ax, ay_from = ay, res_from = std::numeric_limits<double>::infinity();
  bool done = false;
  int iter = 0;
  for (; iter < kNewtonIterations; ++iter) {
    pass(ax, ay, lp);
    if (converged(lp)) {
      done = true;
      break;
    }
    const double rx = lp.ax_f - ax, ry = lp.ay_f - ay;
    const double res = rx * rx + ry * ry;
    if (!(res < res_from)) {
      ax = 0.5 * (ax + ax_from);
      ay = 0.5 * (ay + ay_from);
      continue;
    }
    ax_from = ax;
    ay_from = ay;
    res_from = res;
    // Newton step on r(a) = A(a) - a, with A(a) the accelerations the forces give.
    PerWheel<double> gx_ax, gx_ay, gy_ax, gy_ay;
    for (int i = 0; i < kWheels; ++i) {
      gx_ax[i] = lp.dfbx[i] * md.fz_ax[i];
      gx_ay[i] = lp.dfbx[i] * md.fz_ay[i];
      gy_ax[i] = lp.dfby[i] * md.fz_ax[i];
      gy_ay[i] = lp.dfby[i] * md.fz_ay[i];
    }
    const double j11 = pair_sum(gx_ax) * md.inv_m - 1.0, j12 = pair_sum(gx_ay) * md.inv_m;
    const double j21 = pair_sum(gy_ax) * md.inv_m, j22 = pair_sum(gy_ay) * md.inv_m - 1.0;
    const double det = j11 * j22 - j12 * j21;
    if (std::abs(det) > 1e-6) {
      ax -= (j22 * rx - j12 * ry) / det;
      ay -= (j11 * ry - j21 * rx) / det;
    } else {  // fall back to a fixed-point step
      ax = lp.ax_f;
      ay = lp.ay_f;
    }
  }
  if (!done) done = bracket_loads(md, guess, pass, converged, lp, iter);
  if (!done) {
    // Which tyre's force grows the most with its load, at the accelerations of the last
    // evaluation that converged (the state the run was in), for the message.
    LoopPass at;
    pass(guess.ax, guess.ay, at);
    int steepest = -1;
    double slope = 0.0;
    for (int i = 0; i < kWheels; ++i) {
      const double d = std::hypot(at.dfbx[i], at.dfby[i]);
      if (d > slope) steepest = i, slope = d;
    }
    std::string raised_by, lower;
    if (steepest >= 0) friction_keys(md, in, steepest, raised_by, lower);
    throw_load_loop(in.t, steepest, slope, raised_by, lower);
  }
  ax = lp.ax_f;
  ay = lp.ay_f;
  guess = {ax, ay};
  ts.ax = ax;
  ts.ay = ay;
  ts.Fz = lp.fz;
  ts.Fx = lp.Fx;
  ts.Fy = lp.Fy;
  ts.load_iterations = iter + 1;
  if (want_slopes)
    for (int i = 0; i < kWheels; ++i) {
      const SlipSlopes d = w.slopes(i, ts.sx[i], ts.sy[i], ts.Fz[i]);
      ts.Fx_sx[i] = d.Fx_sx;
      ts.Fx_sy[i] = d.Fx_sy;
    }

  // Equations of motion (1)-(6) and the path: the rows that do not involve the brakes.
  PerWheel<double> mzw;
  for (int i = 0; i < kWheels; ++i) mzw[i] = md.xw[i] * lp.fby[i] - md.yw[i] * lp.fbx[i];
  const double mz = pair_sum(mzw);
  const double cp = std::cos(psi), sp = std::sin(psi);
  ts.body = {vx * cp - vy * sp, vx * sp + vy * cp,           r, ax + r * vy, ay - r * vx,
             mz * md.inv_Iz,    std::sqrt(vx * vx + vy * vy)};
}

}  // namespace

void solve_tyres(const Model& md, const Inputs& in, const StateVec& x, LoadGuess& guess,
                 TyreSolution& ts, bool slopes) {
  const auto solve = [&](const auto& f, const auto& r) {
    if (in.delta == 0.0)
      solve_impl<false>(md, f, r, in, x, guess, ts, slopes);
    else
      solve_impl<true>(md, f, r, in, x, guess, ts, slopes);
  };
  // One single-variant visit per axle: each a switch (libstdc++), where std::visit over
  // both variants at once goes through a table of function pointers (an indirect call at
  // every evaluation). No tyre model is named here.
  std::visit([&](const auto& f) { std::visit([&](const auto& r) { solve(f, r); }, md.rear); },
             md.front);
}

void finish_derivative(const Model& md, const Inputs& in, const StateVec& x, const TyreSolution& ts,
                       StateVec& dxdt, Diagnostics* diag, SpinJacobian* jac) {
  for (int k = 0; k < st::Omega; ++k) dxdt[k] = ts.body[k];
  dxdt[st::Path] = ts.body[6];
  dxdt[st::Delta] = 0.0;  // the driver's, when it steers (the simulator sets it)

  // Brake torques: driver + control, limited, times the ABS's factor or the slip
  // limiter's when one is set.
  PerWheel<double> tb, tctl;
  for (int i = 0; i < kWheels; ++i) {
    tctl[i] = md.act_tau > 0.0 ? x[st::Act + i] : in.Tcontrol[i];
    tb[i] = brake_command(md, in.Tdriver[i] + tctl[i]);
    if (md.brake_factor) tb[i] *= md.abs ? in.brake_factor[i] : slip_limiter(md, ts.sx[i]);
  }

  // Wheel spins, eq (7) with the rolling resistance: the torques opposing the spin fade
  // in below omega_eps (a locked wheel stays well posed). And the actuator lag.
  for (int i = 0; i < kWheels; ++i) {
    const double lock = std::clamp(x[st::Omega + i] * md.inv_omega_eps, -1.0, 1.0);
    double t_opp = tb[i];
    if (md.rolling_resistance) t_opp += ts.f_r[i] * std::max(ts.Fz[i], 0.0) * ts.R[i];
    dxdt[st::Omega + i] = (-ts.R[i] * ts.Fx[i] - t_opp * lock) * md.inv_Iw;
  }
  for (int i = 0; i < kWheels; ++i)
    dxdt[st::Act + i] = (in.Tcontrol[i] - x[st::Act + i]) * md.inv_act_tau;

  if (jac) spin_jacobian(md, in, x, ts, *jac);

  if (diag) {
    tyre_diagnostics(ts, *diag);
    diag->Tb = tb;
    diag->Tdriver = in.Tdriver;
    diag->Tcontrol = tctl;
  }
}

void tyre_diagnostics(const TyreSolution& ts, Diagnostics& diag) {
  diag.delta = ts.delta;
  diag.ax = ts.ax;
  diag.ay = ts.ay;
  diag.Fz = ts.Fz;
  diag.Fx = ts.Fx;
  diag.Fy = ts.Fy;
  diag.sx = ts.sx;
  diag.sy = ts.sy;
  diag.u = ts.u;
  diag.R = ts.R;
  diag.load_iterations = ts.load_iterations;
}

void derivative(const Model& md, const Inputs& in, const StateVec& x, Data& data, StateVec& dxdt,
                Diagnostics* diag, SpinJacobian* jac) {
  solve_tyres(md, in, x, data.guess, data.tyres, jac != nullptr);
  finish_derivative(md, in, x, data.tyres, dxdt, diag, jac);
}

}  // namespace blowout
