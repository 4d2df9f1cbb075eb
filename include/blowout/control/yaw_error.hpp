#pragma once
// What every control law is given besides the measurement (docs/controller.md).

namespace blowout {

// The reference step every law shares: the bicycle model's yaw rate r_d and the error.
struct YawError {
  double rd = 0.0;      // rad/s, reference yaw rate
  double e = 0.0;       // rad/s, r - r_d
  double E = 0.0;       // rad, sum of e Ts over the active samples
  double rd_dot = 0.0;  // rad/s^2, backward difference of r_d (0 at the first sample)
  double e_dot = 0.0;   // rad/s^2, backward difference of e (0 at the first sample)
};

}  // namespace blowout
