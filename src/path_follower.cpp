#include "blowout/drivers/path_follower.hpp"

#include <algorithm>
#include <cmath>

namespace blowout {

PathFollower::PathFollower(const DriverParams& p, const Model& md, const Road& road,
                           const BlowoutParams& b)
    : road_(&road),
      preview_time_(p.preview_time_s),
      preview_min_(p.preview_min_m),
      gain_(p.gain),
      inv_lag_(1.0 / p.lag_s),
      rate_max_(p.rate_limit_radps),
      max_(p.max_angle_rad),
      lr_(md.lr),
      steer_per_curvature_(md.L),
      K_(md.K_understeer),
      burst_(b.wheel != kNoWheel),
      hold_from_(b.onset_s),
      hold_until_(b.onset_s + p.reaction_time_s),
      s_rear_(-md.lr) {}

double PathFollower::pursuit(const StateVec& x) {
  const double psi = x[st::Psi], vx = x[st::Vx];
  const double c = std::cos(psi), s = std::sin(psi);
  const double xr = x[st::X] - lr_ * c, yr = x[st::Y] - lr_ * s;
  // From the last projection plus the CG's path since (the rear axle's, near enough): the
  // search stays within 25 m of its start, and a driver may sample rarely.
  s_rear_ = road_->project(xr, yr, psi, s_rear_ + (x[st::Path] - path_at_s_rear_)).s;
  path_at_s_rear_ = x[st::Path];
  const double d = std::max(preview_min_, preview_time_ * vx);
  const RoadPose target = road_->at(s_rear_ + d);
  const double dx = target.x - xr, dy = target.y - yr;
  const double l = std::hypot(dx, dy);
  // The rear axle's direction of motion: where the car goes, not only where it points.
  const double course = psi + std::atan2(x[st::Vy] - lr_ * x[st::R], vx);
  const double a = wrap_angle(std::atan2(dy, dx) - course);
  const double kappa = 2.0 * std::sin(a) / l;
  const double delta = gain_ * steer_per_curvature_ * (1.0 + K_ * vx * vx) * kappa;
  return std::clamp(delta, -max_, max_);
}

void PathFollower::sample(double t, const StateVec& x) {
  const double now = pursuit(x);
  // Two instants closer than the simulator's event tolerance are the same.
  auto after = [](double a, double b) { return a - b > 1e-9 * std::max(1.0, std::abs(b)); };
  const bool holding = burst_ && after(t, hold_from_) && after(hold_until_, t);
  if (!holding) cmd_ = now;
}

}  // namespace blowout
