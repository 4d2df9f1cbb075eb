#include "blowout/controller.hpp"

#include <algorithm>
#include <cmath>

namespace blowout {

NominalCar::NominalCar(const Model& md)
    : m(md.m),
      Iz(md.Iz),
      g(md.g),
      lf(md.lf),
      lr(md.lr),
      L(md.L),
      tf(md.tf),
      tr(md.tr),
      Tmax(md.Tmax),
      v_eps(md.v_eps),
      yw(md.yw),
      Cf(md.Cf),
      Cr(md.Cr),
      K(md.K_understeer),
      mu0(md.mu_ref) {
  // The nominal radii: the rolling radius of each wheel before any blow-out.
  for (int i = 0; i < kWheels; ++i) R0[i] = md.rolling_radius(i, 0.0);
}

namespace {

Detector make_detector(const ControllerParams& p, const BlowoutParams& blowout) {
  if (p.detection == DetectionMethod::WheelSpeed)
    return WheelSpeedDetector{p.detect_threshold, static_cast<int>(p.detect_samples)};
  return KnownOnsetDetector{blowout.wheel, blowout.onset_s};
}

}  // namespace

Controller::Controller(const Model& model, const ControllerParams& params,
                       const BlowoutParams& blowout)
    : car_(model),
      p_(params),
      detector_(make_detector(params, blowout)),
      law_(make_law(params)),
      abs_{params.abs_slip_high,    params.abs_slip_low,          params.abs_release_factor,
           params.abs_reapply_step, params.abs_reapply_speed_mps, params.abs_release_repeat} {
  sampled_ =
      p_.type != ControllerType::None || p_.abs || p_.detection == DetectionMethod::WheelSpeed;
  // Both-sides allocation without a blow-out acts from detect_delay_s on (a general yaw
  // controller); otherwise control starts when the detector fires, plus the delay.
  always_active_ = p_.detection == DetectionMethod::Known && blowout.wheel == kNoWheel &&
                   p_.allocation == Allocation::BothSides;
}

double Controller::reference_yaw_rate(double vx, double delta) const {
  const double v = std::max(vx, car_.v_eps);
  const double bound = 0.85 * car_.mu0 * car_.g / v;
  return std::clamp(v * delta / (car_.L * (1.0 + car_.K * v * v)), -bound, bound);
}

Measurement Controller::measure(double t, const StateVec& x, const Diagnostics& d,
                                const Hold& hold) const {
  Measurement m;
  m.t = t;
  PerWheel<double> u;
  double lo = INFINITY, hi = -INFINITY;
  for (int i = 0; i < kWheels; ++i) {
    m.omega[i] = x[st::Omega + i];
    u[i] = m.omega[i] * car_.R0[i];
    lo = std::min(lo, u[i]);
    hi = std::max(hi, u[i]);
  }
  // The mean of the two middle values. Summed left and right of each axle first, so that
  // a mirrored case (FR burst for FL) has the same bits: the LQR recomputes its gains
  // from this speed, and a sum in wheel order could move that recomputation by a sample.
  const double sum = (u[kFL] + u[kFR]) + (u[kRL] + u[kRR]);
  m.speed = 0.5 * (sum - lo - hi);
  m.r = x[st::R];
  m.ay = d.ay;
  m.delta = d.delta;
  m.Tcommand = hold.Tcontrol;
  m.vx = x[st::Vx];
  m.vy = x[st::Vy];
  m.Fz = d.Fz;
  m.R = d.R;
  m.sx = d.sx;
  m.u = d.u;
  return m;
}

ControlSignals Controller::update(double t, const StateVec& x, const Diagnostics& d, Hold& hold) {
  ControlSignals out;
  const Measurement m = measure(t, x, d, hold);
  hold.Tcontrol = {};
  hold.Tapplied = {};
  detection_ = std::visit([&](auto& det) { return det.update(m, car_); }, detector_);
  out.q_max = detection_.q_max;
  out.detected = detection_.fired();

  const bool law = p_.type != ControllerType::None;
  const double active_from =
      always_active_ ? p_.detect_delay_s : detection_.since + p_.detect_delay_s;
  if (law && t >= active_from - 1e-9) {
    // The shared reference step.
    const double Ts = p_.sample_time_s;
    YawError y;
    y.rd = reference_yaw_rate(m.vx, m.delta);
    y.e = m.r - y.rd;
    E_ += y.e * Ts;
    y.E = E_;
    y.rd_dot = started_ ? (y.rd - prev_rd_) / Ts : 0.0;
    y.e_dot = started_ ? (y.e - prev_e_) / Ts : 0.0;
    started_ = true;
    prev_rd_ = y.rd;
    prev_e_ = y.e;

    out.active = true;
    out.r_ref = y.rd;
    out.dM = std::visit([&](auto& l) { return l.demand(m, y, car_, out.s); }, law_);
    allocate(p_.allocation, detection_.wheel, out.dM, m, car_, hold.Tcontrol);
    for (int i = 0; i < kWheels; ++i) hold.Tapplied[i] = std::min(hold.Tcontrol[i], car_.Tmax);
  }
  if (p_.abs) {
    hold.abs = true;
    abs_.update(m, hold.brake_factor);
  }
  return out;
}

double SmcLaw::demand(const Measurement& m, const YawError& y, const NominalCar& car, double& s) {
  // Sliding surface and the yaw-moment demand: equivalent control of the nominal linear
  // model plus a switching term smoothed by the boundary layer.
  const double v = std::max(m.vx, car.v_eps);
  s = y.e + lambda * y.E;
  const double alpha_f = m.delta - (m.vy + car.lf * m.r) / v;
  const double alpha_r = -(m.vy - car.lr * m.r) / v;
  const double Mhat = car.lf * car.Cf * alpha_f - car.lr * car.Cr * alpha_r;
  const double sat = std::clamp(s / boundary_layer, -1.0, 1.0);
  return car.Iz * y.rd_dot - Mhat - car.Iz * gain_k * sat;
}

double PidLaw::demand(const Measurement&, const YawError& y, const NominalCar&, double& s) {
  s = y.e;
  return -(kp * y.e + ki * y.E + kd * y.e_dot);
}

double LqrLaw::demand(const Measurement& m, const YawError& y, const NominalCar& car, double& s) {
  const double v = std::max(m.speed, car.v_eps);
  if (v_gains < 0.0 || std::abs(v - v_gains) > 1.0) {
    K = lqr_gains(car, v, Ts, q_vy, q_e, q_E, r_M);
    v_gains = v;
    ++recomputed;
  }
  // The lateral velocity of the steady turn at r_d (rear axle: Fyr = Cr alpha_r carries
  // its share m v r lf / L of the centripetal force).
  const double vy_ss = y.rd * (car.lr - car.m * car.lf * v * v / (car.L * car.Cr));
  s = y.e;
  return -(K[0] * (m.vy - vy_ss) + K[1] * y.e + K[2] * y.E);
}

}  // namespace blowout
