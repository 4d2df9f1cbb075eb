#include "blowout/vehicle.hpp"

#include <algorithm>
#include <cmath>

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

  // Blow-out ramp, section 7: q(t) = q0 + (ratio - 1) q0 p(t).
  const auto& b = s.blowout;
  burst_wheel = b.wheel;
  if (burst_wheel != kNoWheel) {
    const TyreState& q0 = nominal[burst_wheel];
    burst_slope_ = {q0.ktx * (b.ratio_stiffness_x - 1),  q0.kty * (b.ratio_stiffness_y - 1),
                    q0.a * (b.ratio_contact_length - 1), q0.mu_x * (b.ratio_friction - 1),
                    q0.mu_y * (b.ratio_friction - 1),    q0.R * (b.ratio_radius - 1)};
  }

  v_eps = s.numerics.slip_speed_floor_mps;
  omega_eps = s.numerics.lock_speed_omega_radps;
  load_tol = s.numerics.load_transfer_tol;
  act_tau = s.controller.type == ControllerType::None ? 0.0 : s.controller.actuator_time_constant_s;
  slip_limit = s.controller.slip_limit;
  path_start_s = burst_wheel == kNoWheel ? 0.0 : b.onset_s;
}

double Model::blowout_progress(double t) const {
  if (burst_wheel == kNoWheel) return 0.0;
  return std::clamp((t - sc_->blowout.onset_s) / sc_->blowout.duration_s, 0.0, 1.0);
}

TyreState Model::tyre(int wheel, double t) const {
  TyreState q = nominal[wheel];
  if (wheel != burst_wheel) return q;
  const double p = blowout_progress(t);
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

double Model::driver_brake(int wheel, double t) const {
  const auto& b = sc_->brake;
  return (is_front(wheel) ? b.front_Nm : b.rear_Nm) * ramp(t, b.start_s, b.ramp_s);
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
                Diagnostics* diag) {
  const double psi = x[st::Psi], vx = x[st::Vx], vy = x[st::Vy], r = x[st::R];

  // Inputs at time t: steering, tyre parameters (blow-out ramp), brake torques.
  const double delta = md.steer(t);
  const double cd = std::cos(delta), sd = std::sin(delta);
  PerWheel<TyreState> tyre;
  for (int i = 0; i < kWheels; ++i) tyre[i] = md.tyre(i, t);

  // Wheel-frame velocities and slips, eqs (13)-(14).
  PerWheel<double> sx, sy, c, s;
  for (int i = 0; i < kWheels; ++i) {
    c[i] = is_front(i) ? cd : 1.0;
    s[i] = is_front(i) ? sd : 0.0;
    const double vxi = vx - r * md.yw[i], vyi = vy + r * md.xw[i];
    const double u = vxi * c[i] + vyi * s[i];
    const double w = -vxi * s[i] + vyi * c[i];
    const double den = std::max(std::abs(u), md.v_eps);
    sx[i] = (u - x[st::Omega + i] * tyre[i].R) / den;
    sy[i] = w / den;
  }

  // Loads and forces, eqs (11)-(12) and (15)-(18): the algebraic loop between the
  // accelerations and the loads is iterated to a fixed point.
  PerWheel<double> fz = md.loads(0.0, 0.0), Fx{}, Fy{}, fbx{}, fby{};
  double ax = 0.0, ay = 0.0;
  const double tol = md.load_tol * md.m * md.g;
  int iter = 0;
  for (; iter < 100; ++iter) {
    for (int i = 0; i < kWheels; ++i) {
      const TyreForce f = brush_force(tyre[i], sx[i], sy[i], fz[i]);
      Fx[i] = f.Fx;
      Fy[i] = f.Fy;
      fbx[i] = f.Fx * c[i] - f.Fy * s[i];
      fby[i] = f.Fx * s[i] + f.Fy * c[i];
    }
    ax = pair_sum(fbx) / md.m;
    ay = pair_sum(fby) / md.m;
    const PerWheel<double> fz_new = md.loads(ax, ay);
    double change = 0.0;
    for (int i = 0; i < kWheels; ++i) change = std::max(change, std::abs(fz_new[i] - fz[i]));
    if (change <= tol) break;
    fz = fz_new;
  }

  // Brake torques, section 3: driver + control, limited, regularised near lock; the
  // optional slip limiter backs the torque off as the braking slip nears its limit.
  PerWheel<double> tb, tdrv, tctl;
  for (int i = 0; i < kWheels; ++i) {
    tdrv[i] = md.driver_brake(i, t);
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
  dxdt[st::R] = mz / md.Iz;
  for (int i = 0; i < kWheels; ++i) {
    const double omega = x[st::Omega + i];
    const double tb_eff = tb[i] * std::clamp(omega / md.omega_eps, -1.0, 1.0);
    dxdt[st::Omega + i] = (-tyre[i].R * Fx[i] - tb_eff) / md.Iw;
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
