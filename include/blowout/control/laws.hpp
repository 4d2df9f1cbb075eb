#pragma once
// Control laws: the yaw-rate error in, a yaw-moment demand out (docs/controller.md).
// Each law is one alternative of the std::variant `Law`, called with std::visit (no
// virtual call); the allocation and the per-wheel limits come after it (allocation.hpp).
// Adding a law: a struct here (or in its own header) with
//   double demand(const Measurement&, const YawError&, const NominalCar&, double& s)
// an alternative of `Law`, a ControllerType and its parameters (params.hpp), and one line
// in make_law() (src/controller.cpp).
#include <array>
#include <variant>

#include "blowout/control/measurement.hpp"
#include "blowout/params.hpp"

namespace blowout {

// The reference step every law shares: the bicycle model's yaw rate r_d and the error.
struct YawError {
  double rd = 0.0;      // rad/s, reference yaw rate
  double e = 0.0;       // rad/s, r - r_d
  double E = 0.0;       // rad, sum of e Ts over the active samples
  double rd_dot = 0.0;  // rad/s^2, backward difference of r_d (0 at the first sample)
  double e_dot = 0.0;   // rad/s^2, backward difference of e (0 at the first sample)
};

// No law: the controller only detects (and the ABS, if on, acts).
struct NoLaw {
  double demand(const Measurement&, const YawError&, const NominalCar&, double& s) {
    s = 0.0;
    return 0.0;
  }
};

// The paper's sliding-mode law: equivalent control of the nominal linear model plus a
// switching term smoothed by a boundary layer.
struct SmcLaw {
  double gain_k, boundary_layer, lambda;
  double demand(const Measurement& m, const YawError& y, const NominalCar& car, double& s);
};

// PID on the yaw-rate error: a restoring yaw moment.
struct PidLaw {
  double kp, ki, kd;
  double demand(const Measurement& m, const YawError& y, const NominalCar& car, double& s);
};

// Discrete LQR on the linear bicycle model, states (vy - vy_ss, e, E), input the yaw
// moment; gains from the discrete algebraic Riccati equation at the sample time,
// recomputed when the speed estimate has moved by more than 1 m/s since the last ones.
struct LqrLaw {
  double q_vy, q_e, q_E, r_M, Ts;
  double v_gains = -1.0;      // m/s, the speed of the current gains (< 0: none yet)
  std::array<double, 3> K{};  // N m per (m/s, rad/s, rad)
  long recomputed = 0;        // how many times the gains were computed
  double demand(const Measurement& m, const YawError& y, const NominalCar& car, double& s);
};

using Law = std::variant<NoLaw, SmcLaw, PidLaw, LqrLaw>;

// The LQR gains at speed v (m/s) for the nominal car: K of u = -K x, x = (vy - vy_ss, e, E).
std::array<double, 3> lqr_gains(const NominalCar& car, double v, double Ts, double q_vy, double q_e,
                                double q_E, double r_M);

}  // namespace blowout
