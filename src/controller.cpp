#include "blowout/controller.hpp"

#include <algorithm>
#include <cmath>

namespace blowout {

Controller::Controller(const Model& model, const ControllerParams& params,
                       const BlowoutParams& blowout)
    : md_(&model), p_(params) {
  // The nominal linear model's axle cornering stiffnesses and friction.
  Cf_ = model.Cf;
  Cr_ = model.Cr;
  K_ = model.K_understeer;
  mu0_ = model.mu_ref;
  // Opposite-side allocation needs to know the burst tyre: without one it never acts.
  if (blowout.wheel != kNoWheel)
    active_from_ = blowout.onset_s + p_.detect_delay_s;
  else
    active_from_ = p_.allocation == Allocation::BothSides ? p_.detect_delay_s : INFINITY;
}

double Controller::reference_yaw_rate(double vx, double delta) const {
  const double v = std::max(vx, md_->v_eps);
  const double bound = 0.85 * mu0_ * md_->g / v;
  return std::clamp(v * delta / (md_->L * (1.0 + K_ * v * v)), -bound, bound);
}

ControlSignals Controller::update(double t, const StateVec& x, const Diagnostics& d, Hold& hold) {
  ControlSignals out;
  hold.Tcontrol = {};
  if (p_.type == ControllerType::None || t < active_from_ - 1e-9) return out;

  const double Ts = p_.sample_time_s;
  const double vx = x[st::Vx], vy = x[st::Vy], r = x[st::R];
  const double v = std::max(vx, md_->v_eps);
  const double rd = reference_yaw_rate(vx, d.delta);
  const double e = r - rd;
  E_ += e * Ts;
  const double rd_dot = started_ ? (rd - prev_rd_) / Ts : 0.0;
  const double e_dot = started_ ? (e - prev_e_) / Ts : 0.0;
  started_ = true;
  prev_rd_ = rd;
  prev_e_ = e;

  out.active = true;
  out.r_ref = rd;
  if (p_.type == ControllerType::Smc) {
    // Sliding surface and the yaw-moment demand: equivalent control of the nominal
    // linear model plus a switching term smoothed by the boundary layer.
    const double s = e + p_.lambda * E_;
    const double alpha_f = d.delta - (vy + md_->lf * r) / v;
    const double alpha_r = -(vy - md_->lr * r) / v;
    const double Mhat = md_->lf * Cf_ * alpha_f - md_->lr * Cr_ * alpha_r;
    const double sat = std::clamp(s / p_.boundary_layer, -1.0, 1.0);
    out.s = s;
    out.dM = md_->Iz * rd_dot - Mhat - md_->Iz * p_.gain_k * sat;
  } else {
    // PID on the yaw-rate error: a restoring yaw moment.
    out.s = e;
    out.dM = -(p_.pid_kp_Nms * e + p_.pid_ki_Nm * E_ + p_.pid_kd_Nms2 * e_dot);
  }
  allocate(out.dM, d, hold);
  return out;
}

void Controller::allocate(double dM, const Diagnostics& d, Hold& hold) const {
  if (dM == 0.0) return;
  // dM < 0 asks for braking on the right wheels, dM > 0 on the left ones.
  const bool left = dM > 0.0;
  if (p_.allocation == Allocation::OppositeSide) {
    const int burst = md_->burst_wheel;
    if (burst == kNoWheel || is_left(burst) == left) return;
  }
  const int front = left ? kFL : kFR, rear = left ? kRL : kRR;
  const double fz_f = std::max(d.Fz[front], 0.0), fz_r = std::max(d.Fz[rear], 0.0);
  const double w_f = fz_f + fz_r > 0.0 ? fz_f / (fz_f + fz_r) : 0.5;
  const double w_r = 1.0 - w_f;
  const double dF = std::abs(dM) / (w_f * (md_->tf / 2) * std::cos(d.delta) + w_r * (md_->tr / 2));
  hold.Tcontrol[front] = std::clamp(w_f * dF * d.R[front], 0.0, md_->Tmax);
  hold.Tcontrol[rear] = std::clamp(w_r * dF * d.R[rear], 0.0, md_->Tmax);
}

}  // namespace blowout
