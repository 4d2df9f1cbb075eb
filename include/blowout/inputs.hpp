#pragma once
// The open-loop inputs of a run as functions of time: the driver's steer angle and brake
// ramp and the blow-out's progress (docs/model.md, driver inputs and blow-out). The
// simulator turns them, with the held control torques, into the Inputs of each
// evaluation.
#include <algorithm>
#include <vector>

#include "blowout/control/hold.hpp"
#include "blowout/params.hpp"
#include "blowout/vehicle.hpp"

namespace blowout {

class OpenLoopInputs {
 public:
  explicit OpenLoopInputs(const Scenario& s);

  // Front steer angle at time t (a constant, or the profile, held outside it).
  double steer(double t) const { return points_.empty() ? angle_ : steer_profile(t); }
  // The driver's brake ramp at time t, 0 to 1, from its start.
  double brake_fraction(double t) const { return brake_fraction(t, brake_start_); }
  // The same from the start `start`. The simulator passes, for a step (ramp_s = 0),
  // +infinity until the step's instant and -infinity from there: it switches the step at
  // that event, so that the integration step that ends there sees the torque off and the
  // next one sees it on (no step straddles the jump).
  double brake_fraction(double t, double start) const {
    if (t < start) return 0.0;
    if (brake_ramp_ <= 0.0 || t >= start + brake_ramp_) return 1.0;
    return (t - start) / brake_ramp_;
  }
  // Whether the brake applies some torque; its start and ramp time.
  bool brakes() const { return brake_full_[kFL] > 0.0 || brake_full_[kRL] > 0.0; }
  double brake_ramp() const { return brake_ramp_; }
  double brake_start() const { return brake_start_; }
  // Blow-out progress p(t) = clamp((t - t0) / duration, 0, 1) (0 when no tyre bursts).
  double blowout_progress(double t) const {
    if (!burst_) return 0.0;
    return std::clamp((t - onset_) * inv_duration_, 0.0, 1.0);
  }
  // The Inputs of an evaluation at t under the held control torques; brake_start as in
  // brake_fraction.
  Inputs at(double t, const PerWheel<double>& Tcontrol) const {
    return at(t, Tcontrol, brake_start_);
  }
  Inputs at(double t, const PerWheel<double>& Tcontrol, double brake_start) const {
    Inputs in;
    in.t = t;
    in.delta = steer(t);
    in.blowout_progress = blowout_progress(t);
    const double b = brake_fraction(t, brake_start);
    for (int i = 0; i < kWheels; ++i) in.Tdriver[i] = brake_full_[i] * b;
    in.Tcontrol = Tcontrol;
    return in;
  }
  // The same under the controllers' hold: each wheel's control torque as its brake
  // applies it (at most T_max, Hold::Tapplied), and with the ABS on, each wheel's factor
  // on its limited brake torque (docs/controller.md).
  Inputs at(double t, const Hold& hold, double brake_start) const {
    Inputs in = at(t, hold.Tapplied, brake_start);
    if (hold.abs) in.brake_factor = hold.brake_factor;
    return in;
  }
  // Times where an input has a kink (the integrator must not step across them).
  std::vector<double> breakpoints() const;

 private:
  double steer_profile(double t) const;

  double angle_;
  std::vector<std::pair<double, double>> points_;
  double brake_start_, brake_ramp_;
  PerWheel<double> brake_full_;  // N m, the driver's torque per wheel once the ramp is done
  bool burst_;
  double onset_, duration_, inv_duration_;
};

}  // namespace blowout
