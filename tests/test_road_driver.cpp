// Roads, path coordinates, the path-following driver and the end of a run (docs/model.md:
// road and lane, the driver, the end of a run and the metrics).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "blowout/drivers/driver.hpp"
#include "blowout/drivers/path_follower.hpp"
#include "blowout/output.hpp"
#include "blowout/road.hpp"
#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"
#include "cli_helpers.hpp"
#include "test_cases.hpp"

using namespace blowout;
namespace fs = std::filesystem;
using blowout::testing::BadInput;
using blowout::testing::CliBadInput;

namespace {

constexpr double kPi = std::numbers::pi;

RoadParams arc(double radius, double start, double transition) {
  RoadParams r;
  r.type = RoadType::Arc;
  r.radius_m = radius;
  r.start_m = start;
  r.transition_m = transition;
  return r;
}

Scenario manoeuvre(const std::string& name, const std::vector<std::string>& sets = {}) {
  return load_scenario("builtin:manoeuvres/" + name + ".toml", sets);
}

double max_abs_offset(const RunResult& r, double from_t = 0.0) {
  double m = 0.0;
  for (const Sample& s : r.samples)
    if (s.t >= from_t) m = std::max(m, std::abs(s.road.e_y));
  return m;
}

}  // namespace

TEST(Road, ArcHeadingIsTheIntegralOfItsCurvature) {
  const double R = 400.0, s0 = 50.0, L = 50.0;
  const Road road(arc(R, s0, L), 600.0);
  EXPECT_EQ(road.heading(30.0), 0.0);
  // In the clothoid the heading grows with the square of the distance into it.
  EXPECT_NEAR(road.heading(s0 + 20.0), 20.0 * 20.0 / (2.0 * R * L), 1e-15);
  // On the arc: the clothoid's half plus the arc's share.
  EXPECT_NEAR(road.heading(300.0), (300.0 - s0 - L / 2) / R, 1e-14);
  EXPECT_NEAR(road.curvature(s0 + L / 2), 0.5 / R, 1e-18);
  EXPECT_EQ(road.curvature(500.0), 1.0 / R);
}

TEST(DriverSeam, EveryModelChoiceBuildsTheDriverItNames) {
  // open_loop is no driver; every other choice builds the driver whose kModel it is, and
  // a run with it steers (the angle state moves on the 400 m curve).
  for (const auto& c : kDriverModelChoices) {
    SCOPED_TRACE(std::string(c.name));
    Scenario s = load_scenario("", {"driver.model=" + std::string(c.name), "road.type=arc",
                                    "road.radius_m=400", "road.start_m=0", "road.transition_m=0",
                                    "blowout.wheel=none", "simulation.t_end_s=2"});
    const Model md(s);
    const Road road = road_of(s);
    const std::optional<Driver> d = make_driver(s.driver, md, road, s.blowout);
    ASSERT_EQ(d.has_value(), c.value != DriverModel::OpenLoop);
    const RunResult r = simulate(s);
    const double delta_end = r.samples.back().x[st::Delta];
    if (!d) {
      EXPECT_EQ(delta_end, 0.0);
      continue;
    }
    EXPECT_EQ(std::visit([](const auto& m) { return std::decay_t<decltype(m)>::kModel; }, *d),
              c.value);
    EXPECT_GT(delta_end, 0.0);  // a left curve: steered left
  }
}

TEST(Road, ANonFinitePositionHasNoPose) {
  // A state gone non-finite (the run then fails numerically) must not send the walk from
  // the nearest knot on forever, nor the projection.
  const Road road(arc(400.0, 50.0, 50.0), 600.0);
  for (const double s :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    const RoadPose p = road.at(s);
    EXPECT_TRUE(std::isnan(p.x) && std::isnan(p.y) && std::isnan(p.theta)) << s;
  }
  const PathCoords c = road.project(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0, 100.0);
  EXPECT_TRUE(std::isnan(c.e_y));
  // Finite positions as before: on the arc, the clothoid's half plus the arc's share.
  const RoadPose on_arc = road.at(300.0);
  EXPECT_NEAR(on_arc.theta, (300.0 - 50.0 - 50.0 / 2) / 400.0, 1e-13);
  EXPECT_TRUE(std::isfinite(on_arc.x) && std::isfinite(on_arc.y));
}

TEST(Road, ArcPointsLieOnTheirCircle) {
  // Without a transition the arc is a circle of radius R tangent to the X axis at start.
  const double R = 150.0, s0 = 20.0;
  const Road road(arc(R, s0, 0.0), 600.0);
  const RoadPose before = road.at(10.0);
  EXPECT_NEAR(before.x, 10.0, 1e-12);
  EXPECT_NEAR(before.y, 0.0, 1e-12);
  for (double s : {25.0, 60.5, 200.0, 420.0, 590.0}) {
    const RoadPose p = road.at(s);
    const double phi = (s - s0) / R;
    EXPECT_NEAR(p.x, s0 + R * std::sin(phi), 1e-9) << s;
    EXPECT_NEAR(p.y, R * (1.0 - std::cos(phi)), 1e-9) << s;
    EXPECT_NEAR(p.theta, phi, 1e-13) << s;
  }
}

TEST(Road, BeyondItsTableTheRoadGoesOnAsItsEndsCircleAndLine) {
  // A table for 600 m; the circle goes on in closed form far beyond it (a long run), and
  // the straight before the arc behind the table's start.
  const double R = 150.0, s0 = 20.0;
  const Road road(arc(R, s0, 0.0), 600.0);
  for (double s : {700.5, 5'000.0, 250'000.0, 1e7}) {
    const RoadPose p = road.at(s);
    const double phi = (s - s0) / R;
    EXPECT_NEAR(p.x, s0 + R * std::sin(phi), 1e-9 * (1.0 + s / 1e4)) << s;
    EXPECT_NEAR(p.y, R * (1.0 - std::cos(phi)), 1e-9 * (1.0 + s / 1e4)) << s;
  }
  for (double s : {-150.0, -1e6}) {
    EXPECT_NEAR(road.at(s).x, s, 1e-9 * std::abs(s)) << s;
    EXPECT_EQ(road.at(s).y, 0.0) << s;
  }
  // Continuous across the table's end (its last knot at 500 + 100 m), a clothoid's end
  // inside the table.
  const Road clothoid(arc(-300.0, 100.0, 80.0), 500.0);
  for (double s = 590.0; s <= 610.0; s += 0.25) {
    const RoadPose a = clothoid.at(s), b = clothoid.at(s + 0.25);
    // The chord of 0.25 m of a circle of radius 300 m.
    EXPECT_NEAR(std::hypot(b.x - a.x, b.y - a.y), 600.0 * std::sin(0.25 / 600.0), 1e-12) << s;
  }
}

TEST(Road, FarApartOutputSamplesStillFollowTheCar) {
  // The projection's search stays within 25 m of its start; started from the last
  // sample's projection plus the path travelled since, it follows a car that covers
  // 55 m between samples (2 s at 100 km/h on the 400 m curve, no blow-out): the
  // metrics of the same trajectory, sampled 200 times less often, are no larger.
  const std::vector<std::string> calm = {"blowout.wheel=none", "driver.brake.front_Nm=0",
                                         "driver.brake.rear_Nm=0"};
  std::vector<std::string> sparse = calm;
  sparse.push_back("simulation.output_interval_s=2.0");
  const RunResult dense = simulate(manoeuvre("curve-400m", calm));
  const RunResult rare = simulate(manoeuvre("curve-400m", sparse));
  ASSERT_GT(dense.metrics.max_lateral_deviation_m, 0.01);
  EXPECT_LE(rare.metrics.max_lateral_deviation_m, dense.metrics.max_lateral_deviation_m + 1e-9);
  EXPECT_FALSE(rare.metrics.lane_exit_time_s.has_value());
  EXPECT_NEAR(rare.metrics.lateral_offset_end_m, dense.metrics.lateral_offset_end_m, 1e-6);
  // A car that leaves the road: it runs straight on while a 50 m arc turns away, so its
  // path grows faster than its arc length along the road, and the guess (the last
  // projection plus the path since) overshoots by more than the search's 25 m window
  // when the samples are 2 or 4 s apart. The search goes on from the window's edge.
  const auto off_road = [](double output_interval) {
    Scenario s;
    s.road = arc(50.0, 0.0, 0.0);
    s.blowout.wheel = kNoWheel;
    s.brake.front_Nm = s.brake.rear_Nm = 0.0;
    s.simulation.t_end_s = 4.0;
    s.simulation.output_interval_s = output_interval;
    return simulate(s).metrics;
  };
  const Metrics every = off_road(0.01);
  ASSERT_GT(every.max_lateral_deviation_m, 50.0);
  for (const double dt : {2.0, 4.0}) {
    const Metrics m = off_road(dt);
    EXPECT_NEAR(m.lateral_offset_end_m, every.lateral_offset_end_m, 1e-9) << dt;
    EXPECT_NEAR(m.heading_error_end_rad, every.heading_error_end_rad, 1e-12) << dt;
  }
}

TEST(Road, RoadFileIsEveryMetreUpToAHundredThousandRows) {
  const Scenario sc = manoeuvre("curve-400m");
  const auto rows = [](const std::string& csv) {
    return static_cast<long>(std::count(csv.begin(), csv.end(), '\n')) - 1;  // the header
  };
  const std::string short_run = road_csv(sc, 500.0);
  EXPECT_EQ(rows(short_run), 531);  // s = -10, -9, ..., 520
  EXPECT_NE(short_run.find("\n-9,"), std::string::npos);
  // 294 km: every 3 m; a speed of 1e20 m/s: still 100,000 rows, written in finite time.
  const std::string long_run = road_csv(sc, 294'000.0);
  EXPECT_EQ(rows(long_run), 98'011);  // -10 to 294,020 every 3 m
  EXPECT_NE(long_run.find("\n-7,"), std::string::npos);
  EXPECT_LE(rows(road_csv(sc, 1e21)), 100'001);
}

TEST(Road, ProjectionRecoversPathCoordinates) {
  const Road road(arc(-120.0, 30.0, 40.0), 500.0);  // a right-hand curve
  double guess = 0.0;
  for (double s = 0.0; s < 400.0; s += 7.3) {
    const RoadPose p = road.at(s);
    const double nx = -std::sin(p.theta), ny = std::cos(p.theta);
    for (double ey : {-1.5, 0.0, 0.8}) {
      const PathCoords c = road.project(p.x + ey * nx, p.y + ey * ny, p.theta + 0.1, guess);
      EXPECT_NEAR(c.s, s, 1e-9) << s << " " << ey;
      EXPECT_NEAR(c.e_y, ey, 1e-9) << s << " " << ey;
      EXPECT_NEAR(c.e_psi, 0.1, 1e-12);
    }
    guess = s;
  }
}

TEST(Road, ProjectionNeverJumpsToAnotherBranch) {
  // A hairpin: half a circle of radius 10 m. Its two straights are 20 m apart; a point
  // between them, tracked from the first straight, stays on the first.
  RoadParams r;
  r.type = RoadType::Points;
  r.points = {
      {50.0, 0.0}, {50.0 + 1e-9, 0.1}, {50.0 + 10.0 * kPi, 0.1}, {50.0 + 10.0 * kPi + 1e-9, 0.0}};
  const Road road(r, 300.0);
  const RoadPose back = road.at(50.0 + 10.0 * kPi + 20.0);  // 20 m along the way back
  EXPECT_NEAR(back.x, 30.0, 1e-6);
  EXPECT_NEAR(back.y, 20.0, 1e-6);
  // The point (30, 9), inside the hairpin: 9 m left of the first straight, 11 m left of the
  // way back (which runs towards -X).
  PathCoords c{};
  for (double x = 0.0; x <= 30.0; x += 0.5) c = road.project(x, 9.0 * x / 30.0, 0.0, c.s);
  EXPECT_NEAR(c.s, 30.0, 1e-6);
  EXPECT_NEAR(c.e_y, 9.0, 1e-6);
  // Started on the way back, the same point belongs to it.
  const PathCoords d = road.project(30.0, 9.0, kPi, 50.0 + 10.0 * kPi + 18.0);
  EXPECT_NEAR(d.s, 50.0 + 10.0 * kPi + 20.0, 1e-6);
  EXPECT_NEAR(d.e_y, 11.0, 1e-6);
}

TEST(Road, StraightRoadCoordinatesAreTheWorldCoordinates) {
  const Road road(RoadParams{}, 500.0);
  const PathCoords c = road.project(12.5, -0.7, 3.5, 0.0);
  EXPECT_EQ(c.s, 12.5);
  EXPECT_EQ(c.e_y, -0.7);
  EXPECT_NEAR(c.e_psi, 3.5 - 2 * kPi, 1e-15);
  EXPECT_EQ(wrap_angle(kPi), kPi);
  EXPECT_NEAR(wrap_angle(-kPi), kPi, 1e-15);
}

TEST(PathFollower, HoldsTheCentreOfAStraightRoadExactly) {
  Scenario s = test::paper(kNoWheel, ControllerType::None);
  s.driver.model = DriverModel::PathFollower;
  const RunResult r = simulate(s);
  ASSERT_TRUE(r.metrics.stopped);
  for (const Sample& smp : r.samples) {
    ASSERT_EQ(smp.road.e_y, 0.0) << smp.t;
    ASSERT_EQ(smp.d.delta, 0.0) << smp.t;
  }
}

TEST(PathFollower, FollowsTheCurveWithASmallSteadyOffset) {
  // The 400 m curve at 100 km/h, no blow-out, no braking: it stays in its lane, and once
  // on the arc its offset settles far below 0.15 m.
  Scenario s = manoeuvre("curve-400m", {"blowout.wheel=none", "driver.brake.front_Nm=0",
                                        "driver.brake.rear_Nm=0", "simulation.t_end_s=12"});
  const RunResult r = simulate(s);
  EXPECT_FALSE(r.metrics.lane_exit_time_s);
  EXPECT_LT(r.metrics.max_lateral_deviation_m, 0.15);
  EXPECT_LT(max_abs_offset(r, 8.0), 0.03);  // steady on the arc (entered at 3.6 s)
  EXPECT_LT(std::abs(r.metrics.lateral_offset_end_m), 0.03);
  EXPECT_LT(std::abs(r.metrics.heading_error_end_rad), 0.01);
  // It turns: 12 s at 27.8 m/s, 233 m of the arc past its transition.
  EXPECT_GT(r.metrics.psi_end_rad, 0.5);
}

TEST(PathFollower, StaysInItsLaneThroughTheDoubleLaneChange) {
  Scenario s = manoeuvre("double-lane-change", {"blowout.wheel=none"});
  const RunResult r = simulate(s);
  EXPECT_FALSE(r.metrics.lane_exit_time_s) << *r.metrics.lane_exit_time_s;
  EXPECT_LT(r.metrics.max_lateral_deviation_m, 0.975);
  // The road moves the car 3.5 m to the left and back.
  double ymax = 0.0;
  for (const Sample& smp : r.samples) ymax = std::max(ymax, smp.x[st::Y]);
  EXPECT_GT(ymax, 3.0);
  EXPECT_LT(std::abs(r.metrics.y_end_m), 0.3);
}

TEST(PathFollower, HoldsItsCommandDuringTheReaction) {
  // With a reaction longer than the run after the onset, the steer angle stops changing
  // once it has reached the held command; with none it keeps correcting.
  Scenario s = manoeuvre("straight-path-follower", {"driver.reaction_time_s=20"});
  const RunResult held = simulate(s);
  for (const Sample& smp : held.samples)
    if (smp.t > 1.0) {
      ASSERT_EQ(smp.d.delta, 0.0) << smp.t;
    }
  s.driver.reaction_time_s = 0.0;
  const RunResult at_once = simulate(s);
  double moved = 0.0;
  for (const Sample& smp : at_once.samples) moved = std::max(moved, std::abs(smp.d.delta));
  EXPECT_GT(moved, 1e-3);
  EXPECT_LT(at_once.metrics.max_lateral_deviation_m, held.metrics.max_lateral_deviation_m);
}

TEST(PathFollower, ALaterReactionNeverGivesASmallerPeakDeviation) {
  double prev = 0.0;
  for (double reaction : {0.5, 1.0, 1.5}) {
    Scenario s = manoeuvre("curve-400m");
    s.driver.reaction_time_s = reaction;
    const double d = simulate(s, {.record = false}).metrics.max_lateral_deviation_m;
    EXPECT_GE(d, prev) << reaction;
    prev = d;
  }
}

TEST(PathFollower, TheSmcReducesThePeakDeviationInTheCurve) {
  Scenario s = manoeuvre("curve-400m");
  const double none = simulate(s, {.record = false}).metrics.max_lateral_deviation_m;
  s.controller.type = ControllerType::Smc;
  const RunResult smc = simulate(s, {.record = false});
  EXPECT_LT(smc.metrics.max_lateral_deviation_m, 0.7 * none);
  EXPECT_GT(smc.metrics.peak_brake_torque_control_Nm, 0.0);
}

TEST(PathFollower, MirrorCurvesAndBurstsAreMirrorImagesBitForBit) {
  for (ControllerType c : {ControllerType::None, ControllerType::Smc, ControllerType::Pid}) {
    Scenario left = manoeuvre("curve-400m", {"blowout.wheel=FL"});
    left.controller.type = c;
    Scenario right = left;
    right.road.radius_m = -left.road.radius_m;
    right.blowout.wheel = kFR;
    const RunResult a = simulate(left), b = simulate(right);
    ASSERT_EQ(a.samples.size(), b.samples.size());
    for (std::size_t k = 0; k < a.samples.size(); ++k) {
      const Sample &p = a.samples[k], &q = b.samples[k];
      ASSERT_EQ(p.t, q.t);
      ASSERT_EQ(p.x[st::X], q.x[st::X]) << p.t;
      ASSERT_EQ(p.x[st::Y], -q.x[st::Y]) << p.t;
      ASSERT_EQ(p.x[st::Psi], -q.x[st::Psi]) << p.t;
      ASSERT_EQ(p.x[st::R], -q.x[st::R]) << p.t;
      ASSERT_EQ(p.x[st::Delta], -q.x[st::Delta]) << p.t;
      ASSERT_EQ(p.road.e_y, -q.road.e_y) << p.t;
      ASSERT_EQ(p.hold.Tcontrol[kFL], q.hold.Tcontrol[kFR]) << p.t;
      ASSERT_EQ(p.hold.Tcontrol[kRR], q.hold.Tcontrol[kRL]) << p.t;
    }
    EXPECT_EQ(a.metrics.max_lateral_deviation_m, b.metrics.max_lateral_deviation_m);
  }
}

TEST(EndOfRun, ASpinningCarRunsUntilItsSpeedIsSmall) {
  // The wet FR case: the car spins; its run goes on until sqrt(vx^2 + vy^2) = v_stop.
  Scenario s = test::paper(kFR, ControllerType::None);
  s.tyre_front.friction = s.tyre_rear.friction = 0.5;
  const RunResult r = simulate(s);
  EXPECT_TRUE(r.metrics.spun);
  const StateVec& x = r.samples.back().x;
  if (r.metrics.stopped) {
    EXPECT_NEAR(std::hypot(x[st::Vx], x[st::Vy]), 0.5, 1e-9);
    EXPECT_NEAR(r.metrics.speed_end_mps, 0.5, 1e-9);
  } else {
    EXPECT_EQ(r.metrics.stop_time_s, s.simulation.t_end_s);
  }
  // It was not stopped when vx alone first fell to v_stop.
  bool vx_small_while_moving = false;
  for (const Sample& smp : r.samples)
    if (smp.x[st::Vx] <= 0.5 && std::hypot(smp.x[st::Vx], smp.x[st::Vy]) > 2.0)
      vx_small_while_moving = true;
  EXPECT_TRUE(vx_small_while_moving);
}

TEST(EndOfRun, SpunMeansTurnedMoreThanAQuarterTurnFromTheRoad) {
  // Two wet FL cases without control at low speed that stop part way through their
  // turn: the first turns to about 108 degrees from the road and is spun, the second to
  // about 82 degrees and is not. Each turns one way and stops there, so its largest
  // heading error is its last one, between the thresholds a spin could be drawn at.
  struct Case {
    double friction, speed_mps;
    bool spun;
  };
  for (const Case c : {Case{0.52, 17.0, true}, Case{0.50, 15.0, false}}) {
    Scenario s = test::paper(kFL, ControllerType::None);
    s.road.friction_factor = c.friction;
    s.initial.speed_mps = c.speed_mps;
    const RunResult r = simulate(s);
    ASSERT_TRUE(r.metrics.stopped) << c.friction;
    double peak = 0.0;
    for (const Sample& smp : r.samples) peak = std::max(peak, std::abs(smp.road.e_psi));
    const double deg = peak * 180.0 / std::numbers::pi;
    if (c.spun) {
      EXPECT_GT(deg, 100.0) << c.friction;
      EXPECT_LT(deg, 120.0) << c.friction;
    } else {
      EXPECT_GT(deg, 75.0) << c.friction;
      EXPECT_LT(deg, 88.0) << c.friction;
    }
    EXPECT_NEAR(std::abs(r.metrics.heading_error_end_rad), peak, 1e-12) << c.friction;
    EXPECT_EQ(r.metrics.spun, c.spun) << c.friction;
  }
}

TEST(EndOfRun, NoDryPaperCaseSpins) {
  for (int w : {kFL, kFR, kRL, kRR})
    for (ControllerType c : {ControllerType::None, ControllerType::Smc, ControllerType::Pid})
      for (bool braking : {true, false}) {
        const Metrics m = simulate(test::paper(w, c, braking), {.record = false}).metrics;
        EXPECT_FALSE(m.spun) << w << " " << static_cast<int>(c) << " " << braking;
        EXPECT_EQ(m.heading_error_end_rad, m.psi_end_rad);
        EXPECT_EQ(m.lateral_offset_end_m, m.y_end_m);
      }
}

TEST(EndOfRun, PeakSideslipIgnoresSamplesBelowFiveMetresPerSecond) {
  const RunResult r = simulate(test::paper(kFL, ControllerType::None));
  double fast = 0.0;
  int slow = 0;
  for (const Sample& smp : r.samples) {
    const double b = std::abs(std::atan2(smp.x[st::Vy], smp.x[st::Vx]));
    if (std::hypot(smp.x[st::Vx], smp.x[st::Vy]) >= 5.0)
      fast = std::max(fast, b);
    else
      ++slow;
  }
  EXPECT_GT(slow, 10);  // the car stops: there are samples below 5 m/s, not counted
  EXPECT_EQ(r.metrics.peak_sideslip_rad, fast);
}

TEST(Driver, BrakeStartFollowsTheOnset) {
  Scenario s = test::paper(kFL, ControllerType::None);
  s.blowout.onset_s = 2.0;
  s.brake.start_after_onset_s = 0.5;
  const RunResult r = simulate(s);
  for (const Sample& smp : r.samples) {
    if (smp.t < 2.5 - 1e-9) {
      ASSERT_EQ(smp.d.Tdriver[kFL], 0.0) << smp.t;
    }
    if (smp.t > 2.7 + 1e-9) {
      ASSERT_EQ(smp.d.Tdriver[kFL], 700.0) << smp.t;
    }
  }
}

// ---------------------------------------------------------------------------------------
// Bad input: one line, exit 2, nothing written.

INSTANTIATE_TEST_SUITE_P(
    RoadDriver, CliBadInput,
    ::testing::Values(
        BadInput{"points_order",
                 "[road]\ntype = \"points\"\npoints = [[0.0, 0.0], [50.0, 0.01], [40.0, 0.0]]\n",
                 "run FILE", "FILE:3:37: road.points: s_m must increase strictly, got 40 after 50"},
        BadInput{"radius_tiny", "[road]\ntype = \"arc\"\nradius_m = -1e-308\n", "run FILE",
                 "FILE:3:12: road.radius_m: |radius| must be at least 1 m, got -1e-308 m"},
        BadInput{"curvature_huge",
                 "[road]\ntype = \"points\"\npoints = [[0.0, 0.0], [10.0, 1.7e308]]\n", "run FILE",
                 "FILE:3:10: road.points: curvature 1.7e+308 1/m at s = 10 m; allowed: "
                 "|curvature_1pm| <= 1 (a radius of at least 1 m)"},
        BadInput{"radius_zero", "[road]\ntype = \"arc\"\nradius_m = 0.0\n", "run FILE",
                 "FILE:3:12: road.radius_m: must not be 0 (a signed radius: positive turns "
                 "left, negative right; a straight road: road.type = \"straight\")"},
        BadInput{"transition_too_long",
                 "[road]\ntype = \"arc\"\nstart_m = 50.0\ntransition_m = 1000.0\n", "run FILE",
                 "FILE:4:16: road.transition_m: the transition ends at 1050 m, beyond the "
                 "416.667 m the car can cover in this run (initial.speed_mps x "
                 "simulation.t_end_s); allowed: start_m + transition_m <= 416.667 m"},
        BadInput{"points_without_points", "[road]\ntype = \"points\"\n", "run FILE",
                 "FILE:2:8: road.type: a points road needs road.points = [[s_m, "
                 "curvature_1pm], ...] (at least one point)"},
        BadInput{"radius_on_straight", "[road]\nradius_m = 300.0\n", "run FILE",
                 "FILE:2:12: road.radius_m: read only by an arc road (road.type = \"arc\")"},
        BadInput{"lane_narrower", "[road]\nlane_width_m = 1.5\n", "run FILE",
                 "FILE:2:16: road.lane_width_m: the lane (1.5 m) must be wider than the car "
                 "(vehicle.width_m = 1.8 m)"},
        BadInput{"preview_zero", "[driver]\nmodel = \"path_follower\"\npreview_min_m = 0.0\n",
                 "run FILE", "FILE:3:17: driver.preview_min_m: must be > 0 (m), got 0"},
        BadInput{"reaction_negative",
                 "[driver]\nmodel = \"path_follower\"\nreaction_time_s = -0.5\n", "run FILE",
                 "FILE:3:19: driver.reaction_time_s: must be >= 0 (s), got -0.5"},
        BadInput{"two_drivers",
                 "[driver]\nmodel = \"path_follower\"\n[driver.steer]\nangle_rad = 0.01\n",
                 "run FILE",
                 "FILE:4:13: driver.steer.angle_rad: an open-loop steer input, read only with "
                 "driver.model = \"open_loop\" (any other driver steers itself; one driver "
                 "steers)"},
        BadInput{"two_drivers_profile",
                 "[driver]\nmodel = \"path_follower\"\n[driver.steer]\npoints = [[0.0, "
                 "0.0], [1.0, 0.1]]\n",
                 "run FILE",
                 "FILE:4:10: driver.steer.points: an open-loop steer input, read only with "
                 "driver.model = \"open_loop\" (any other driver steers itself; one driver "
                 "steers)"},
        BadInput{"sample_time_for_open_loop", "[driver]\nsample_time_s = 0.02\n", "run FILE",
                 "FILE:2:17: driver.sample_time_s: read only by a driver that steers "
                 "(driver.model other than \"open_loop\")"},
        BadInput{"gain_for_open_loop", "[driver]\ngain = 2.0\n", "run FILE",
                 "FILE:2:8: driver.gain: read only by the path follower (driver.model = "
                 "\"path_follower\")"},
        BadInput{"driver_model", "[driver]\nmodel = \"robot\"\n", "run FILE",
                 "FILE:2:9: driver.model: unknown value \"robot\"; allowed: \"open_loop\", "
                 "\"path_follower\""}),
    [](const auto& info) { return info.param.name; });
