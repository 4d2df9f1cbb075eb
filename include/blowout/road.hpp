#pragma once
// The road's centre line and the path coordinates of a point (docs/model.md, road and
// lane). The centre line starts at the origin heading along +X; its curvature is a
// piecewise-linear function of the arc length s (held at its first and last values
// outside its points), its heading the exact integral of the curvature, its position
// the integral of the heading's direction, tabulated once and refined by Gauss-Legendre
// quadrature between the table's knots.
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "blowout/params.hpp"

namespace blowout {

// A point of the centre line.
struct RoadPose {
  double x = 0.0, y = 0.0;  // m
  double theta = 0.0;       // rad, heading of the centre line
  double kappa = 0.0;       // 1/m, curvature (positive: turning left)
};

// Path coordinates of a point: the arc length of the nearest point of the centre line,
// the signed offset from it (positive to the left) and, for a heading, the heading error.
struct PathCoords {
  double s = 0.0;      // m
  double e_y = 0.0;    // m
  double e_psi = 0.0;  // rad, in (-pi, pi]
};

// An angle wrapped to (-pi, pi].
inline double wrap_angle(double a) {
  constexpr double pi = std::numbers::pi, two_pi = 2.0 * std::numbers::pi;
  if (a > -pi && a <= pi) return a;
  a = std::fmod(a, two_pi);
  if (a > pi) a -= two_pi;
  if (a <= -pi) a += two_pi;
  return a;
}

class Road {
 public:
  // The road of the scenario, tabulated from s = -margin to length_m + margin (m); outside
  // that the centre line goes on with the curvature of its ends.
  Road(const RoadParams& p, double length_m);

  bool straight() const { return straight_; }
  double lane_width() const { return lane_width_; }

  double curvature(double s) const;
  double heading(double s) const;
  RoadPose at(double s) const;

  // The path coordinates of the point (px, py) with heading psi: the projection is
  // searched from s_guess (the previous projection of the same point) and never leaves
  // its neighbourhood, so that it cannot jump to another part of a winding road.
  PathCoords project(double px, double py, double psi, double s_guess) const;

 private:
  // The curvature's breakpoints (s_i, kappa_i) and the heading there.
  std::vector<double> ks_, kk_, kth_;
  // The position table: knots every h_ metres from s0_.
  double s0_ = 0.0, h_ = 1.0;
  std::vector<double> tx_, ty_;
  bool straight_ = true;
  double lane_width_ = 3.75;

  // Integral of (cos theta, sin theta) from a to b (a short span).
  std::pair<double, double> chord(double a, double b) const;
};

// The road of a scenario: tabulated over the distance the run can cover at its initial
// speed (the car gains no speed) plus the driver's preview.
Road road_of(const Scenario& s);

}  // namespace blowout
