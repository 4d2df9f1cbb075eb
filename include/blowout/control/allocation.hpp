#pragma once
// After the law: the allocation of a yaw-moment demand to the wheels' brakes and the
// per-wheel limits (T_max here; the ABS below; the continuous slip limiter acts in the
// derivative). docs/controller.md.
#include <algorithm>
#include <cmath>

#include "blowout/control/measurement.hpp"
#include "blowout/params.hpp"

namespace blowout {

// Shares |dM| between the front and rear wheel of the side it asks for, in proportion to
// their loads: the commanded torques (the metrics' Tcontrol). The brake applies at most
// T_max (driver and control together; Hold::Tapplied). With `opposite_side` only the
// side opposite `burst` is ever braked (no torque when there is no burst wheel).
inline void allocate(Allocation allocation, int burst, double dM, const Measurement& m,
                     const NominalCar& car, PerWheel<double>& Tcontrol) {
  if (dM == 0.0) return;
  // dM < 0 asks for braking on the right wheels, dM > 0 on the left ones.
  const bool left = dM > 0.0;
  if (allocation == Allocation::OppositeSide && (burst == kNoWheel || is_left(burst) == left))
    return;
  const int front = left ? kFL : kFR, rear = left ? kRL : kRR;
  const double fz_f = std::max(m.Fz[front], 0.0), fz_r = std::max(m.Fz[rear], 0.0);
  const double w_f = fz_f + fz_r > 0.0 ? fz_f / (fz_f + fz_r) : 0.5;
  const double w_r = 1.0 - w_f;
  const double dF = std::abs(dM) / (w_f * (car.tf / 2) * std::cos(m.delta) + w_r * (car.tr / 2));
  Tcontrol[front] = w_f * dF * m.R[front];
  Tcontrol[rear] = w_r * dF * m.R[rear];
}

// The ABS: per wheel, a two-threshold (hysteresis) law on the wheel's slip, sampled with
// the controllers. Above `high` the wheel's total brake torque is released to
// `release_factor` of its command; below `low` it is reapplied; between the thresholds
// it is held. With the defaults that is the first-generation law: two levels, the
// release factor and the full command. Refinements: `repeat` releases again, by the same
// factor, at every sample the slip stays above `high` (a wheel whose sliding friction
// cannot turn it against the released torque still recovers); `reapply_step` < 1
// reapplies in steps of that fraction of the command per sample, which keeps the
// reapplied torque near what the tyre can carry, so the next release comes before the
// slip runs far past `high`; and where the wheel's speed along its heading u is below
// `reapply_speed`, the step shrinks in proportion to u: a step of torque changes the
// wheel's speed by about the same amount in a sample at any speed, and the slip is that
// change over u.
struct Abs {
  double high = 0.15, low = 0.05, release_factor = 0.3, reapply_step = 1.0;
  double reapply_speed = 0.0;  // m/s
  bool repeat = false;
  PerWheel<double> factor{1.0, 1.0, 1.0, 1.0};

  void update(const Measurement& m, PerWheel<double>& brake_factor) {
    for (int i = 0; i < kWheels; ++i) {
      if (m.sx[i] > high) {
        factor[i] = repeat ? factor[i] * release_factor : std::min(factor[i], release_factor);
      } else if (m.sx[i] < low) {
        const double u = m.u[i];
        const double step = reapply_speed > 0.0 && u < reapply_speed
                                ? reapply_step * std::max(u, 0.0) / reapply_speed
                                : reapply_step;
        factor[i] = std::min(1.0, factor[i] + step);
      }
      brake_factor[i] = factor[i];
    }
  }
};

}  // namespace blowout
