#include "blowout/vehicle.hpp"

#include <algorithm>
#include <cmath>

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
  }

  inv_m = 1.0 / m;
  inv_Iz = 1.0 / Iz;
  inv_Iw = 1.0 / Iw;
  v_eps = s.numerics.slip_speed_floor_mps;
  omega_eps = s.numerics.lock_speed_omega_radps;
  inv_omega_eps = 1.0 / omega_eps;
  load_tol = s.numerics.load_transfer_tol;
  act_tau = s.controller.type == ControllerType::None ? 0.0 : s.controller.actuator_time_constant_s;
  slip_limit = s.controller.slip_limit;
  path_start_s = burst_wheel == kNoWheel ? 0.0 : b.onset_s;
}

double Model::blowout_progress(double t) const {
  if (burst_wheel == kNoWheel) return 0.0;
  return std::clamp((t - sc_->blowout.onset_s) / sc_->blowout.duration_s, 0.0, 1.0);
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

double Model::steer(double t) const {
  const auto& pts = sc_->steer.points;
  if (pts.empty()) return sc_->steer.angle_rad;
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

void derivative(const Model& md, const StateVec& x, double t, const Hold& hold, StateVec& dxdt,
                Diagnostics* diag, LoadGuess* guess) {
  const double psi = x[st::Psi], vx = x[st::Vx], vy = x[st::Vy], r = x[st::R];

  // Inputs at time t: steering, tyre parameters (blow-out ramp), brake ramp.
  const double delta = md.steer(t);
  const double cd = delta == 0.0 ? 1.0 : std::cos(delta), sd = delta == 0.0 ? 0.0 : std::sin(delta);
  const double progress = md.blowout_progress(t);
  PerWheel<TyreState> tyre;
  PerWheel<BrushCoeffs> bc;
  for (int i = 0; i < kWheels; ++i) {
    tyre[i] = md.tyre_at(i, progress);
    bc[i] = i == md.burst_wheel && progress > 0.0 ? brush_coeffs(tyre[i]) : md.nominal_coeffs[i];
  }
  const double brake = md.brake_fraction(t);

  // Wheel-frame velocities and slips, eqs (13)-(14).
  PerWheel<double> sx, sy, c, s;
  PerWheel<BrushSlip> slip;
  for (int i = 0; i < kWheels; ++i) {
    c[i] = is_front(i) ? cd : 1.0;
    s[i] = is_front(i) ? sd : 0.0;
    const double vxi = vx - r * md.yw[i], vyi = vy + r * md.xw[i];
    const double u = vxi * c[i] + vyi * s[i];
    const double w = -vxi * s[i] + vyi * c[i];
    const double inv_den = 1.0 / std::max(std::abs(u), md.v_eps);
    sx[i] = (u - x[st::Omega + i] * tyre[i].R) * inv_den;
    sy[i] = w * inv_den;
    slip[i] = brush_slip(bc[i], sx[i], sy[i]);
  }

  // Loads and forces, eqs (11)-(12) and (15)-(18). The loads depend on the CG
  // accelerations, which depend on the forces, which depend on the loads: the loop is
  // solved by Newton's method on (ax, ay), from the guess (else from rest), until the
  // loads the forces give agree with the loads they were computed at.
  PerWheel<double> fz, Fx{}, Fy{}, fbx{}, fby{}, dfbx{}, dfby{};
  double ax = guess ? guess->ax : 0.0;  // the accelerations the loads are computed from
  double ay = guess ? guess->ay : 0.0;
  double ax_f = 0.0, ay_f = 0.0;  // the accelerations the forces give
  const double tol = md.load_tol * md.m * md.g;
  int iter = 0;
  for (; iter < kMaxLoadIterations; ++iter) {
    fz = md.loads(ax, ay);
    bool load_free = true;  // every patch adheres: the forces do not depend on the loads
    for (int i = 0; i < kWheels; ++i) {
      const TyreForce f = brush_at_load(slip[i], fz[i]);
      Fx[i] = f.Fx;
      Fy[i] = f.Fy;
      fbx[i] = f.Fx * c[i] - f.Fy * s[i];
      fby[i] = f.Fx * s[i] + f.Fy * c[i];
      dfbx[i] = f.dFx_dFz * c[i] - f.dFy_dFz * s[i];
      dfby[i] = f.dFx_dFz * s[i] + f.dFy_dFz * c[i];
      load_free = load_free && fz[i] > 0.0 && f.dFx_dFz == 0.0 && f.dFy_dFz == 0.0;
    }
    ax_f = pair_sum(fbx) * md.inv_m;
    ay_f = pair_sum(fby) * md.inv_m;
    const PerWheel<double> fz_f = md.loads(ax_f, ay_f);
    double change = 0.0;
    for (int i = 0; i < kWheels; ++i) {
      change = std::max(change, std::abs(fz_f[i] - fz[i]));
      load_free = load_free && brush_adheres(slip[i], fz_f[i]);
    }
    if (change <= tol || load_free) {
      // Converged; or the forces at the new loads are those just computed.
      if (load_free) fz = fz_f;
      break;
    }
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
    const double rx = ax_f - ax, ry = ay_f - ay;
    const double det = j11 * j22 - j12 * j21;
    if (std::abs(det) > 1e-6) {
      ax -= (j22 * rx - j12 * ry) / det;
      ay -= (j11 * ry - j21 * rx) / det;
    } else {  // fall back to a fixed-point step
      ax = ax_f;
      ay = ay_f;
    }
  }
  if (iter == kMaxLoadIterations)  // a cold path: never seen, but never silent
    throw SimulationError("numerical failure at t = " + std::to_string(t) +
                          " s: the load-transfer loop did not converge");
  ax = ax_f;
  ay = ay_f;
  if (guess) *guess = {ax, ay};

  // Brake torques, section 3: driver + control, limited, regularised near lock; the
  // optional slip limiter backs the torque off as the braking slip nears its limit.
  PerWheel<double> tb, tdrv, tctl;
  for (int i = 0; i < kWheels; ++i) {
    tdrv[i] = md.brake_full[i] * brake;
    tctl[i] = md.act_tau > 0.0 ? x[st::Act + i] : hold.Tcontrol[i];
    double cmd = std::clamp(tdrv[i] + tctl[i], 0.0, md.Tmax);
    if (md.slip_limit > 0.0) {
      const double band = 0.2 * md.slip_limit;
      cmd *= std::clamp((md.slip_limit - sx[i]) / band, 0.0, 1.0);
    }
    tb[i] = cmd;
  }

  // Equations of motion (1)-(7) and the pose.
  PerWheel<double> mzw;
  for (int i = 0; i < kWheels; ++i) mzw[i] = md.xw[i] * fby[i] - md.yw[i] * fbx[i];
  const double mz = pair_sum(mzw);
  dxdt[st::X] = vx * std::cos(psi) - vy * std::sin(psi);
  dxdt[st::Y] = vx * std::sin(psi) + vy * std::cos(psi);
  dxdt[st::Psi] = r;
  dxdt[st::Vx] = ax + r * vy;
  dxdt[st::Vy] = ay - r * vx;
  dxdt[st::R] = mz * md.inv_Iz;
  for (int i = 0; i < kWheels; ++i) {
    const double omega = x[st::Omega + i];
    const double tb_eff = tb[i] * std::clamp(omega * md.inv_omega_eps, -1.0, 1.0);
    dxdt[st::Omega + i] = (-tyre[i].R * Fx[i] - tb_eff) * md.inv_Iw;
  }
  dxdt[st::Path] = t >= md.path_start_s ? std::sqrt(vx * vx + vy * vy) : 0.0;
  for (int i = 0; i < kWheels; ++i)
    dxdt[st::Act + i] = md.act_tau > 0.0 ? (hold.Tcontrol[i] - x[st::Act + i]) / md.act_tau : 0.0;

  if (diag) {
    diag->delta = delta;
    diag->ax = ax;
    diag->ay = ay;
    diag->Fz = fz;
    diag->Fx = Fx;
    diag->Fy = Fy;
    diag->sx = sx;
    diag->sy = sy;
    diag->Tb = tb;
    diag->Tdriver = tdrv;
    diag->Tcontrol = tctl;
    for (int i = 0; i < kWheels; ++i) diag->R[i] = tyre[i].R;
    diag->load_iterations = iter + 1;
  }
}

}  // namespace blowout
