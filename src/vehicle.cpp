#include "blowout/vehicle.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "blowout/errors.hpp"

namespace blowout {

namespace {

TyreState tyre_from(const TyreParams& p) {
  return {p.tread_stiffness_x_Npm2,
          p.tread_stiffness_y_Npm2,
          p.half_contact_length_m,
          p.friction,
          p.friction,
          p.rolling_radius_m};
}

// Linear brake ramp of section 8: 0 before start, full after start + ramp.
double ramp(double t, double start, double duration) {
  if (t < start) return 0.0;
  if (duration <= 0.0 || t >= start + duration) return 1.0;
  return (t - start) / duration;
}

constexpr int kMaxLoadIterations = 100;

// Sums left and right of each axle first: swapping the sides gives the same bits, so a
// mirrored case (FR burst for FL) is the exact mirror image in floating point too.
double pair_sum(const PerWheel<double>& v) {
  return (v[kFL] + v[kFR]) + (v[kRL] + v[kRR]);
}

// The stiff part of the Jacobian (see SpinJacobian) from the tyre solution: the brush
// model's slip derivatives at the converged loads, and the chain rule through the slips
// (eqs 13-14) and the brake torque (section 3).
void spin_jacobian(const Model& md, const StateVec& x, const TyreSolution& ts,
                   const PerWheel<double>& tdrv, const PerWheel<double>& tctl, SpinJacobian& jac) {
  for (int i = 0; i < kWheels; ++i) {
    const BrushCoeffs& bc = ts.bc[i];
    const BrushSlip& slip = ts.slip[i];
    const double sx = ts.sx[i], sy = ts.sy[i], fz = ts.Fz[i];
    // dFx/dsx and dFx/dsy of the brush model at the load fz (eqs 11-12).
    double fx_sx = 0.0, fx_sy = 0.0;
    if (fz > 0.0) {
      if (2.0 * slip.q <= fz) {
        fx_sx = -bc.cx;
      } else {
        const double z = fz * slip.inv_q;
        const double G = z * (1.0 - 0.25 * z);
        const double K = (1.0 - 0.5 * z) * z * slip.inv_q * slip.inv_q;  // -(dG/dq) / q
        const double px = bc.cx * sx * bc.inv_mu_x, py = bc.cy * sy * bc.inv_mu_y;
        fx_sx = -bc.cx * (G - sx * K * bc.cx * bc.inv_mu_x * px);
        fx_sy = bc.cx * sx * K * bc.cy * bc.inv_mu_y * py;
      }
    }
    // The brake torque T = clamp(Td + Tc, 0, Tmax) * limiter(sx) * lock(omega).
    const double omega = x[st::Omega + i];
    const double lock = std::clamp(omega * md.inv_omega_eps, -1.0, 1.0);
    const double lock_d = std::abs(omega) < md.omega_eps ? md.inv_omega_eps : 0.0;
    const double sum = tdrv[i] + tctl[i];
    const double cmd = std::clamp(sum, 0.0, md.Tmax);
    const double cmd_d = sum > 0.0 && sum < md.Tmax ? 1.0 : 0.0;  // d cmd / d Tc
    double lim = 1.0, lim_d = 0.0;
    if (md.slip_limit > 0.0) {
      const double band = 0.2 * md.slip_limit;
      const double v = (md.slip_limit - sx) / band;
      lim = std::clamp(v, 0.0, 1.0);
      lim_d = v > 0.0 && v < 1.0 ? -1.0 / band : 0.0;
    }
    const double R = ts.R[i], inv_den = ts.inv_den[i], u = ts.u[i];
    // d(omega_dot)/d(sx), d(omega_dot)/d(sy).
    const double d_sx = (-R * fx_sx - cmd * lim_d * lock) * md.inv_Iw;
    const double d_sy = -R * fx_sy * md.inv_Iw;
    // The slips' derivatives with respect to u (forward) and w (lateral wheel speed).
    const bool floor = std::abs(u) < md.v_eps;  // the slip denominator is v_eps
    const double sgn = u < 0.0 ? -1.0 : 1.0;
    const double sx_u = floor ? inv_den : (1.0 - sx * sgn) * inv_den;
    const double sy_u = floor ? 0.0 : -sy * sgn * inv_den;
    const double om_u = d_sx * sx_u + d_sy * sy_u, om_w = d_sy * inv_den;
    // u = vxi c + vyi s, w = -vxi s + vyi c, vxi = vx - r yw, vyi = vy + r xw.
    const double c = ts.c[i], s = ts.s[i];
    jac.omega[i] = -d_sx * R * inv_den - cmd * lim * lock_d * md.inv_Iw;
    jac.vx[i] = om_u * c - om_w * s;
    jac.vy[i] = om_u * s + om_w * c;
    jac.r[i] = om_u * (-md.yw[i] * c + md.xw[i] * s) + om_w * (md.yw[i] * s + md.xw[i] * c);
    jac.act[i] = md.act_tau > 0.0 ? -cmd_d * lim * lock * md.inv_Iw : 0.0;
  }
  jac.act_self = md.act_tau > 0.0 ? -1.0 / md.act_tau : 0.0;
}

}  // namespace

Model::Model(const Scenario& s) : sc_(&s) {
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

  // Wheel positions, section 1.
  xw = {lf, lf, -lr, -lr};
  yw = {tf / 2, -tf / 2, tr / 2, -tr / 2};

  // Load-transfer coefficients, eqs (15)-(18).
  fz_static = {m * g * lr / (2 * L), m * g * lr / (2 * L), m * g * lf / (2 * L),
               m * g * lf / (2 * L)};
  fz_ax = {-m * h / (2 * L), -m * h / (2 * L), m * h / (2 * L), m * h / (2 * L)};
  fz_ay = {-m * h * lr / (tf * L), m * h * lr / (tf * L), -m * h * lf / (tr * L),
           m * h * lf / (tr * L)};

  const TyreState front = tyre_from(s.tyre_front), rear = tyre_from(s.tyre_rear);
  nominal = {front, front, rear, rear};
  for (int i = 0; i < kWheels; ++i) nominal_coeffs[i] = brush_coeffs(nominal[i]);
  brake_full = {s.brake.front_Nm, s.brake.front_Nm, s.brake.rear_Nm, s.brake.rear_Nm};

  // Blow-out ramp, section 7: q(t) = q0 + (ratio - 1) q0 p(t).
  const auto& b = s.blowout;
  burst_wheel = b.wheel;
  if (burst_wheel != kNoWheel) {
    const TyreState& q0 = nominal[burst_wheel];
    burst_slope_ = {q0.ktx * (b.ratio_stiffness_x - 1),  q0.kty * (b.ratio_stiffness_y - 1),
                    q0.a * (b.ratio_contact_length - 1), q0.mu_x * (b.ratio_friction - 1),
                    q0.mu_y * (b.ratio_friction - 1),    q0.R * (b.ratio_radius - 1)};
    inv_duration_ = 1.0 / b.duration_s;
    burst_final = tyre_at(burst_wheel, 1.0);
    burst_final_coeffs = brush_coeffs(burst_final);
  }
  steer_profile_ = !s.steer.points.empty();
  steer_angle_ = s.steer.angle_rad;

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
  path_start_s = burst_wheel == kNoWheel ? 0.0 : b.onset_s;
}

double Model::blowout_progress(double t) const {
  if (burst_wheel == kNoWheel) return 0.0;
  return std::clamp((t - sc_->blowout.onset_s) * inv_duration_, 0.0, 1.0);
}

TyreState Model::tyre_at(int wheel, double p) const {
  TyreState q = nominal[wheel];
  if (wheel != burst_wheel) return q;
  q.ktx += burst_slope_.ktx * p;
  q.kty += burst_slope_.kty * p;
  q.a += burst_slope_.a * p;
  q.mu_x += burst_slope_.mu_x * p;
  q.mu_y += burst_slope_.mu_y * p;
  q.R += burst_slope_.R * p;
  return q;
}

double Model::steer_profile(double t) const {
  const auto& pts = sc_->steer.points;
  if (t <= pts.front().first) return pts.front().second;
  if (t >= pts.back().first) return pts.back().second;
  // First point with time > t; the segment is [it - 1, it].
  const auto it = std::upper_bound(pts.begin(), pts.end(), t,
                                   [](double tt, const auto& p) { return tt < p.first; });
  const auto& [t1, d1] = *(it - 1);
  const auto& [t2, d2] = *it;
  return d1 + (d2 - d1) * (t - t1) / (t2 - t1);
}

double Model::brake_fraction(double t) const {
  return ramp(t, sc_->brake.start_s, sc_->brake.ramp_s);
}

PerWheel<double> Model::loads(double ax, double ay) const {
  PerWheel<double> fz;
  for (int i = 0; i < kWheels; ++i) fz[i] = fz_static[i] + fz_ax[i] * ax + fz_ay[i] * ay;
  return fz;
}

std::vector<double> Model::breakpoints() const {
  std::vector<double> bp;
  if (burst_wheel != kNoWheel) {
    bp.push_back(sc_->blowout.onset_s);
    bp.push_back(sc_->blowout.onset_s + sc_->blowout.duration_s);
  }
  const auto& b = sc_->brake;
  if (b.front_Nm > 0 || b.rear_Nm > 0) {
    bp.push_back(b.start_s);
    bp.push_back(b.start_s + b.ramp_s);
  }
  for (const auto& p : sc_->steer.points) bp.push_back(p.first);
  std::sort(bp.begin(), bp.end());
  bp.erase(std::unique(bp.begin(), bp.end()), bp.end());
  return bp;
}

StateVec Model::initial_state() const {
  StateVec x{};
  const double v0 = sc_->initial.speed_mps;
  x[st::Vx] = v0;
  for (int i = 0; i < kWheels; ++i) x[st::Omega + i] = v0 / nominal[i].R;
  return x;
}

namespace {

// solve_tyres() with the front wheels steered (Steered) or straight (delta = 0: the
// rotations into the wheel frames drop out).
template <bool Steered>
void solve_tyres_impl(const Model& md, const StateVec& x, double t, double delta, LoadGuess* guess,
                      TyreSolution& ts) {
  const double psi = x[st::Psi], vx = x[st::Vx], vy = x[st::Vy], r = x[st::R];

  // Inputs at time t: tyre parameters (blow-out ramp), brake ramp.
  const double cd = Steered ? std::cos(delta) : 1.0, sd = Steered ? std::sin(delta) : 0.0;
  const double progress = md.blowout_progress(t);
  for (int i = 0; i < kWheels; ++i) {
    if (i != md.burst_wheel || progress == 0.0) {
      ts.bc[i] = md.nominal_coeffs[i];
      ts.R[i] = md.nominal[i].R;
    } else if (progress == 1.0) {
      ts.bc[i] = md.burst_final_coeffs;
      ts.R[i] = md.burst_final.R;
    } else {
      const TyreState q = md.tyre_at(i, progress);
      ts.bc[i] = brush_coeffs(q);
      ts.R[i] = q.R;
    }
  }
  ts.delta = delta;
  ts.brake = md.brake_fraction(t);

  // Wheel-frame velocities and slips, eqs (13)-(14).
  PerWheel<double> c, s;
  for (int i = 0; i < kWheels; ++i) {
    c[i] = Steered && is_front(i) ? cd : 1.0;
    s[i] = Steered && is_front(i) ? sd : 0.0;
    const double vxi = vx - r * md.yw[i], vyi = vy + r * md.xw[i];
    const double u = Steered ? vxi * c[i] + vyi * s[i] : vxi;
    const double w = Steered ? -vxi * s[i] + vyi * c[i] : vyi;
    const double inv_den = 1.0 / std::max(std::abs(u), md.v_eps);
    ts.u[i] = u;
    ts.inv_den[i] = inv_den;
    ts.sx[i] = (u - x[st::Omega + i] * ts.R[i]) * inv_den;
    ts.sy[i] = w * inv_den;
    ts.slip[i] = brush_slip(ts.bc[i], ts.sx[i], ts.sy[i]);
  }
  ts.c = c;
  ts.s = s;

  // Loads and forces, eqs (11)-(12) and (15)-(18). The loads depend on the CG
  // accelerations, which depend on the forces, which depend on the loads: the loop is
  // solved by Newton's method on (ax, ay), from the guess (else from rest), until the
  // loads the forces give agree with the loads they were computed at.
  PerWheel<double> fz, Fx{}, Fy{}, fbx{}, fby{}, dfbx{}, dfby{};
  double ax = guess ? guess->ax : 0.0;  // the accelerations the loads are computed from
  double ay = guess ? guess->ay : 0.0;
  double ax_f = 0.0, ay_f = 0.0;  // the accelerations the forces give
  const double tol = md.load_tol * md.m * md.g;
  // Where the last Newton step was taken from, and its residual |A(a) - a|^2: a step that
  // does not reduce the residual is halved back towards it (in a spin, from rest, the
  // full steps can circle without converging).
  double ax_from = ax, ay_from = ay, res_from = std::numeric_limits<double>::infinity();
  int iter = 0;
  for (; iter < kMaxLoadIterations; ++iter) {
    fz = md.loads(ax, ay);
    bool load_free = true;  // every patch adheres: the forces do not depend on the loads
    for (int i = 0; i < kWheels; ++i) {
      const TyreForce f = brush_at_load(ts.slip[i], fz[i]);
      Fx[i] = f.Fx;
      Fy[i] = f.Fy;
      fbx[i] = Steered ? f.Fx * c[i] - f.Fy * s[i] : f.Fx;
      fby[i] = Steered ? f.Fx * s[i] + f.Fy * c[i] : f.Fy;
      dfbx[i] = Steered ? f.dFx_dFz * c[i] - f.dFy_dFz * s[i] : f.dFx_dFz;
      dfby[i] = Steered ? f.dFx_dFz * s[i] + f.dFy_dFz * c[i] : f.dFy_dFz;
      load_free = load_free && fz[i] > 0.0 && f.dFx_dFz == 0.0 && f.dFy_dFz == 0.0;
    }
    ax_f = pair_sum(fbx) * md.inv_m;
    ay_f = pair_sum(fby) * md.inv_m;
    const PerWheel<double> fz_f = md.loads(ax_f, ay_f);
    double change = 0.0;
    for (int i = 0; i < kWheels; ++i) {
      change = std::max(change, std::abs(fz_f[i] - fz[i]));
      load_free = load_free && brush_adheres(ts.slip[i], fz_f[i]);
    }
    if (change <= tol || load_free) {
      // Converged; or the forces at the new loads are those just computed.
      if (load_free) fz = fz_f;
      break;
    }
    const double rx = ax_f - ax, ry = ay_f - ay;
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
      gx_ax[i] = dfbx[i] * md.fz_ax[i];
      gx_ay[i] = dfbx[i] * md.fz_ay[i];
      gy_ax[i] = dfby[i] * md.fz_ax[i];
      gy_ay[i] = dfby[i] * md.fz_ay[i];
    }
    const double j11 = pair_sum(gx_ax) * md.inv_m - 1.0, j12 = pair_sum(gx_ay) * md.inv_m;
    const double j21 = pair_sum(gy_ax) * md.inv_m, j22 = pair_sum(gy_ay) * md.inv_m - 1.0;
    const double det = j11 * j22 - j12 * j21;
    if (std::abs(det) > 1e-6) {
      ax -= (j22 * rx - j12 * ry) / det;
      ay -= (j11 * ry - j21 * rx) / det;
    } else {  // fall back to a fixed-point step
      ax = ax_f;
      ay = ay_f;
    }
  }
  // Seen only at the trial states of too long steps, which the integrators then reject.
  if (iter == kMaxLoadIterations)
    throw SimulationError("numerical failure at t = " + std::to_string(t) +
                          " s: the load-transfer loop did not converge");
  ax = ax_f;
  ay = ay_f;
  if (guess) *guess = {ax, ay};
  ts.ax = ax;
  ts.ay = ay;
  ts.Fz = fz;
  ts.Fx = Fx;
  ts.Fy = Fy;
  ts.load_iterations = iter + 1;

  // Equations of motion (1)-(6) and the path: the rows that do not involve the brakes.
  PerWheel<double> mzw;
  for (int i = 0; i < kWheels; ++i) mzw[i] = md.xw[i] * fby[i] - md.yw[i] * fbx[i];
  const double mz = pair_sum(mzw);
  const double cp = std::cos(psi), sp = std::sin(psi);
  ts.body = {vx * cp - vy * sp, vx * sp + vy * cp,           r, ax + r * vy, ay - r * vx,
             mz * md.inv_Iz,    std::sqrt(vx * vx + vy * vy)};
}

}  // namespace

void solve_tyres(const Model& md, const StateVec& x, double t, LoadGuess* guess, TyreSolution& ts) {
  const double delta = md.steer(t);
  if (delta == 0.0)
    solve_tyres_impl<false>(md, x, t, delta, guess, ts);
  else
    solve_tyres_impl<true>(md, x, t, delta, guess, ts);
}

void finish_derivative(const Model& md, const StateVec& x, const Hold& hold, const TyreSolution& ts,
                       StateVec& dxdt, Diagnostics* diag, SpinJacobian* jac) {
  for (int k = 0; k < st::Omega; ++k) dxdt[k] = ts.body[k];
  dxdt[st::Path] = ts.body[6];

  // Brake torques, section 3: driver + control, limited, regularised near lock; the
  // optional slip limiter backs the torque off as the braking slip nears its limit.
  PerWheel<double> tb, tdrv, tctl;
  for (int i = 0; i < kWheels; ++i) {
    tdrv[i] = md.brake_full[i] * ts.brake;
    tctl[i] = md.act_tau > 0.0 ? x[st::Act + i] : hold.Tcontrol[i];
    double cmd = std::clamp(tdrv[i] + tctl[i], 0.0, md.Tmax);
    if (md.slip_limit > 0.0) {
      const double band = 0.2 * md.slip_limit;
      cmd *= std::clamp((md.slip_limit - ts.sx[i]) / band, 0.0, 1.0);
    }
    tb[i] = cmd;
  }

  // Wheel spins, eq (7), and the actuator lag.
  for (int i = 0; i < kWheels; ++i) {
    const double omega = x[st::Omega + i];
    const double tb_eff = tb[i] * std::clamp(omega * md.inv_omega_eps, -1.0, 1.0);
    dxdt[st::Omega + i] = (-ts.R[i] * ts.Fx[i] - tb_eff) * md.inv_Iw;
  }
  for (int i = 0; i < kWheels; ++i)
    dxdt[st::Act + i] = (hold.Tcontrol[i] - x[st::Act + i]) * md.inv_act_tau;

  if (jac) spin_jacobian(md, x, ts, tdrv, tctl, *jac);

  if (diag) {
    diag->delta = ts.delta;
    diag->ax = ts.ax;
    diag->ay = ts.ay;
    diag->Fz = ts.Fz;
    diag->Fx = ts.Fx;
    diag->Fy = ts.Fy;
    diag->sx = ts.sx;
    diag->sy = ts.sy;
    diag->Tb = tb;
    diag->Tdriver = tdrv;
    diag->Tcontrol = tctl;
    diag->R = ts.R;
    diag->load_iterations = ts.load_iterations;
  }
}

void derivative(const Model& md, const StateVec& x, double t, const Hold& hold, StateVec& dxdt,
                Diagnostics* diag, LoadGuess* guess, SpinJacobian* jac) {
  TyreSolution ts;
  solve_tyres(md, x, t, guess, ts);
  finish_derivative(md, x, hold, ts, dxdt, diag, jac);
}

}  // namespace blowout
