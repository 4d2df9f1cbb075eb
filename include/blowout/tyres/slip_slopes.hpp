#pragma once

namespace blowout {

// The slip derivatives of a tyre's longitudinal force, N per unit slip: what the wheel
// spin rows of the Jacobian need.
struct SlipSlopes {
  double Fx_sx = 0.0, Fx_sy = 0.0;
};

}  // namespace blowout
