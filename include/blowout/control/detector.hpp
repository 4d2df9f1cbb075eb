#pragma once
// Detectors: measurements in, "which tyre burst, since when" out (docs/controller.md).
// One alternative of a std::variant each; the simulator calls the chosen one at every
// controller sample.
#include <algorithm>
#include <limits>
#include <variant>

#include "blowout/control/measurement.hpp"

namespace blowout {

struct Detection {
  int wheel = kNoWheel;  // the burst wheel, kNoWheel until it fires
  double since = std::numeric_limits<double>::infinity();  // s, when it fired
  double q_max = 0.0;  // the largest wheel-speed ratio q_i of this sample (0 if not computed)
  bool fired() const { return wheel != kNoWheel; }
};

// The wheel-speed ratio of each wheel: its speed over the fastest of the other three,
// moved to its track position by the yaw rate. Also those denominators, when asked.
inline PerWheel<double> wheel_speed_ratios(const Measurement& m, const NominalCar& car,
                                           PerWheel<double>* fastest_other = nullptr) {
  PerWheel<double> q{};
  for (int i = 0; i < kWheels; ++i) {
    double den = -std::numeric_limits<double>::infinity();
    for (int j = 0; j < kWheels; ++j)
      if (j != i) den = std::max(den, m.omega[j] * car.R0[j] + m.r * (car.yw[j] - car.yw[i]));
    if (fastest_other) (*fastest_other)[i] = den;
    q[i] = den > 1e-9 ? m.omega[i] * car.R0[i] / den : 0.0;
  }
  return q;
}

// The paper's detector: told the burst wheel and the onset by the scenario (the only
// place that knowledge enters a controller). It fires at the onset; it computes no ratio.
struct KnownOnsetDetector {
  int wheel = kNoWheel;
  double onset_s = 0.0;
  Detection d{};

  const Detection& update(const Measurement& m, const NominalCar&) {
    if (!d.fired() && wheel != kNoWheel && m.t >= onset_s - 1e-9) {
      d.wheel = wheel;
      d.since = onset_s;
    }
    return d;
  }
};

// From the wheel speeds: a wheel whose ratio q_i exceeds 1 + threshold for `samples`
// consecutive samples while the car moves faster than 5 m/s is declared burst. The
// car's speed there is the ratio's denominator, the fastest other wheel (moved to the
// wheel's track): a braked wheel turns no faster than the ground beneath it, so with
// one burst wheel that is a lower bound of the car's speed however many others lock.
// Locking wheels never look fast; the yaw-rate term removes the speed difference
// across the track in a curve.
struct WheelSpeedDetector {
  double threshold = 0.05;
  int samples = 3;
  PerWheel<int> count{};
  Detection d{};

  static constexpr double kMinSpeed_mps = 5.0;

  const Detection& update(const Measurement& m, const NominalCar& car) {
    PerWheel<double> fastest{};
    const PerWheel<double> q = wheel_speed_ratios(m, car, &fastest);
    d.q_max = *std::max_element(q.begin(), q.end());
    if (d.fired()) return d;
    int best = kNoWheel;
    for (int i = 0; i < kWheels; ++i) {
      const bool counts = fastest[i] > kMinSpeed_mps;
      count[i] = counts && q[i] > 1.0 + threshold ? count[i] + 1 : 0;
      if (count[i] >= samples && (best == kNoWheel || q[i] > q[best])) best = i;
    }
    if (best != kNoWheel) {
      d.wheel = best;
      d.since = m.t;
    }
    return d;
  }
};

using Detector = std::variant<KnownOnsetDetector, WheelSpeedDetector>;

}  // namespace blowout
