#pragma once
// Stability control (docs/controller.md): discrete, sampled by the simulator at
// t_k = k Ts, its output held until the next sample. A sample is a pipeline:
//   measurement -> detector -> law (yaw-moment demand) -> allocation -> limits, ABS
// each step a separate piece (include/blowout/control/): the detector and the law are
// chosen by value (std::variant), so a sample makes no virtual call.
#include <cmath>
#include <optional>

#include "blowout/control/allocation.hpp"
#include "blowout/control/detector.hpp"
#include "blowout/control/hold.hpp"
#include "blowout/control/laws.hpp"
#include "blowout/control/measurement.hpp"
#include "blowout/params.hpp"
#include "blowout/vehicle.hpp"

namespace blowout {

// What a controller reports at a sample, besides the torques it sets.
struct ControlSignals {
  bool active = false;
  double r_ref = 0.0;  // rad/s, reference yaw rate r_d
  double s = 0.0;      // rad/s, sliding variable s = e + lambda E (PID, LQR: the error e)
  double dM = 0.0;     // N m, yaw-moment demand
  double q_max = 0.0;  // the detector's largest wheel-speed ratio
  bool detected = false;
};

class Controller {
 public:
  // The detector is told the burst tyre and its onset only when params.detection is
  // "known" (the paper).
  Controller(const Model& model, const ControllerParams& params, const BlowoutParams& blowout);

  // Whether the simulator must sample at all: a law, the ABS or a detector to run.
  bool sampled() const { return sampled_; }

  // The reference yaw rate of the linear bicycle model, with the friction bound.
  double reference_yaw_rate(double vx, double delta) const;
  // Understeer factor K of the nominal bicycle model, s^2/m^2.
  double understeer_factor() const { return car_.K; }

  // Called at each sample time t with the state and the diagnostics of the derivative at
  // (t, x); writes the control torques (and the ABS's factors) to hold until the next one.
  // Only the tyre part of d is read (tyre_diagnostics() in vehicle.hpp fills it).
  ControlSignals update(double t, const StateVec& x, const Diagnostics& d, Hold& hold);

  // What a controller sees at (t, x): the measurement built from the state and diagnostics.
  Measurement measure(double t, const StateVec& x, const Diagnostics& d, const Hold& hold) const;

  // The detector's state (the burst wheel and since when, once it has fired).
  const Detection& detection() const { return detection_; }
  // The law (to read, e.g., the LQR's gains).
  const Law& law() const { return law_; }

 private:
  NominalCar car_;
  ControllerParams p_;
  Detector detector_;
  Law law_;
  Abs abs_;
  Detection detection_;
  bool sampled_;
  bool always_active_;  // both_sides allocation with no blow-out (a known detector)
  bool started_ = false;
  double E_ = 0.0;        // integral of the yaw-rate error, rad
  double prev_rd_ = 0.0;  // r_d at the previous sample
  double prev_e_ = 0.0;   // e at the previous sample (PID derivative)
};

// The control metrics (docs/model.md): the effort, the integral of the summed commanded
// torques held over each sample (the last interval ending at the stop), and the chatter,
// their total variation from the first active sample on over the controlled time.
class ControlTally {
 public:
  void sample(double t, const PerWheel<double>& Tc, bool active) {
    if (has_last_) {
      double sum = 0.0;
      for (double v : last_) sum += v;
      effort_ += sum * (t - last_t_);
    }
    if (!first_active_ && active) first_active_ = t;
    if (first_active_)
      for (int i = 0; i < kWheels; ++i) variation_ += std::abs(Tc[i] - last_[i]);
    last_ = Tc;
    last_t_ = t;
    has_last_ = true;
  }
  // At the end of the run (t: the stop or t_end): effort (N m s), chatter (N m/s).
  void finish(double t, double& effort, double& chatter) const {
    effort = effort_;
    if (has_last_) {
      double sum = 0.0;
      for (double v : last_) sum += v;
      effort += sum * (t - last_t_);
    }
    chatter = first_active_ && t > *first_active_ ? variation_ / (t - *first_active_) : 0.0;
  }

 private:
  bool has_last_ = false;
  double last_t_ = 0.0, effort_ = 0.0, variation_ = 0.0;
  PerWheel<double> last_{};
  std::optional<double> first_active_;
};

}  // namespace blowout
