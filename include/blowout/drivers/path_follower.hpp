#pragma once
// The path-following driver (docs/model.md, the driver): pure pursuit of a point of the
// road's centre line ahead of the rear axle, on the car's direction of motion, with the
// steady-state steer of the bicycle model; sampled with a zero-order hold; after a
// blow-out it holds its command for its reaction time. Its arm is the steer angle's
// first-order lag with a rate limit: the simulator integrates the angle as a state.
#include "blowout/params.hpp"
#include "blowout/road.hpp"
#include "blowout/vehicle.hpp"

namespace blowout {

class PathFollower {
 public:
  static constexpr DriverModel kModel = DriverModel::PathFollower;

  PathFollower(const DriverParams& p, const Model& model, const Road& road,
               const BlowoutParams& blowout);

  // The pure-pursuit steer command at state x (rad, within the angle limit). Moves the
  // rear axle's projection on the road along.
  double pursuit(const StateVec& x);
  // A driver sample at time t: the new command, or the held one during the reaction.
  void sample(double t, const StateVec& x);
  double command() const { return cmd_; }
  // d(delta)/dt of the lagged, rate-limited arm at the angle delta.
  double rate(double delta) const {
    const double r = (cmd_ - delta) * inv_lag_;
    return r > rate_max_ ? rate_max_ : (r < -rate_max_ ? -rate_max_ : r);
  }
  // The angle as applied to the wheels.
  double applied(double delta) const {
    return delta > max_ ? max_ : (delta < -max_ ? -max_ : delta);
  }

 private:
  const Road* road_;
  double preview_time_, preview_min_, gain_, inv_lag_, rate_max_, max_;
  double lr_, steer_per_curvature_, K_;  // L (1 + K vx^2) is the steady steer per curvature
  bool burst_;
  double hold_from_, hold_until_;  // the reaction: the command is held in (from, until)
  double s_rear_ = 0.0;            // the rear axle's last projection on the road
  double path_at_s_rear_ = 0.0;    // the CG's path (state Path) when it was made
  double cmd_ = 0.0;
};

}  // namespace blowout
