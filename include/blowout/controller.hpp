#pragma once
// Stability controllers (docs/model.md): discrete, sampled by the simulator at
// t_k = k Ts, their output held until the next sample. One class, the law chosen by
// value (ControllerType); see docs/controller.md for how to add one.
#include "blowout/params.hpp"
#include "blowout/vehicle.hpp"

namespace blowout {

// The controller's output, held between samples (zero-order hold).
struct Hold {
  PerWheel<double> Tcontrol{};  // N m, commanded control brake torque per wheel
};

// What a controller reports at a sample, besides the torques it sets.
struct ControlSignals {
  bool active = false;
  double r_ref = 0.0;  // rad/s, reference yaw rate r_d
  double s = 0.0;      // rad/s, sliding variable s = e + lambda E (PID: the error e)
  double dM = 0.0;     // N m, yaw-moment demand
};

class Controller {
 public:
  // The known-onset controller of the paper: it is told which tyre bursts and when.
  Controller(const Model& model, const ControllerParams& params, const BlowoutParams& blowout);

  // The reference yaw rate of the linear bicycle model, with the friction bound.
  double reference_yaw_rate(double vx, double delta) const;
  // Understeer factor K of the nominal bicycle model, s^2/m^2.
  double understeer_factor() const { return K_; }

  // Called at each sample time t with the measured state and the diagnostics of the
  // derivative at (t, x); writes the control torques to hold until the next sample.
  ControlSignals update(double t, const StateVec& x, const Diagnostics& d, Hold& hold);

 private:
  // Turns a yaw-moment demand into brake torques on one side (section 9, allocation).
  void allocate(double dM, const Diagnostics& d, Hold& hold) const;

  const Model* md_;
  ControllerParams p_;
  double Cf_, Cr_, K_, mu0_;
  double active_from_;
  bool started_ = false;
  double E_ = 0.0;        // integral of the yaw-rate error, rad
  double prev_rd_ = 0.0;  // r_d at the previous sample
  double prev_e_ = 0.0;   // e at the previous sample (PID derivative)
};

}  // namespace blowout
