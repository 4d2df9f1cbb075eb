// The controller seam (docs/controller.md): blow-out detection from wheel speeds, the
// ABS, the control metrics, the LQR and its Riccati solver.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <vector>

#include "blowout/control/dare.hpp"
#include "blowout/controller.hpp"
#include "blowout/reproduce.hpp"
#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"
#include "cli_helpers.hpp"
#include "test_cases.hpp"

using namespace blowout;
using test::paper;

namespace {

// ---------------------------------------------------------------- detection

Scenario detecting(int wheel, bool wet, bool braking) {
  Scenario s = paper(wheel, ControllerType::Smc, braking);
  s.controller.detection = DetectionMethod::WheelSpeed;
  if (wet) s.road.friction_factor = 0.55;
  return s;
}

TEST(Detection, FindsEveryBurstWheelWithinAThirdOfASecondDryWetBrakingOrNot) {
  for (int w : {kFL, kFR, kRL, kRR})
    for (bool wet : {false, true})
      for (bool braking : {true, false}) {
        const Scenario s = detecting(w, wet, braking);
        const Metrics m = simulate(s, {.record = false}).metrics;
        ASSERT_TRUE(m.detection_time_s.has_value())
            << kWheelNames[w] << " wet " << wet << " braking " << braking;
        EXPECT_EQ(m.detected_wheel, kWheelNames[w]) << "wet " << wet << " braking " << braking;
        EXPECT_GE(*m.detection_time_s, s.blowout.onset_s);
        EXPECT_LE(*m.detection_time_s, s.blowout.onset_s + 0.3)
            << kWheelNames[w] << " wet " << wet << " braking " << braking;
        std::printf("  %s %s %s: detected after %.2f s\n", kWheelNames[w].data(),
                    wet ? "wet" : "dry", braking ? "braking" : "coasting",
                    *m.detection_time_s - s.blowout.onset_s);
      }
}

TEST(Detection, ControlStartsWhenTheDetectorFiresAndBrakesOppositeTheDetectedWheel) {
  Scenario s = detecting(kRL, false, true);
  const RunResult r = simulate(s);
  const double t_det = *r.metrics.detection_time_s;
  for (const Sample& smp : r.samples) {
    for (int i = 0; i < kWheels; ++i) {
      if (smp.t < t_det - 1e-9) {
        EXPECT_EQ(smp.hold.Tcontrol[i], 0.0) << smp.t;
      }
      if (is_left(i)) {
        EXPECT_EQ(smp.hold.Tcontrol[i], 0.0) << "burst side braked at " << smp.t;
      }
    }
    EXPECT_EQ(smp.ctrl.detected, smp.t >= t_det - 1e-9) << smp.t;
  }
  // It keeps the car in its lane, like the paper's controller that is told the onset.
  EXPECT_FALSE(r.metrics.lane_exit_time_s.has_value());
  const Metrics known = simulate(paper(kRL, ControllerType::Smc), {.record = false}).metrics;
  EXPECT_LT(r.metrics.max_lateral_deviation_m, 1.5 * known.max_lateral_deviation_m);
}

TEST(Detection, KnownOnsetReportsTheToldWheelAtTheOnsetEvenWithoutControl) {
  const Metrics m = simulate(paper(kRR, ControllerType::None), {.record = false}).metrics;
  ASSERT_TRUE(m.detection_time_s.has_value());
  EXPECT_EQ(*m.detection_time_s, 1.0);
  EXPECT_EQ(m.detected_wheel, "RR");
  const Metrics none = simulate(paper(kNoWheel, ControllerType::Smc), {.record = false}).metrics;
  EXPECT_FALSE(none.detection_time_s.has_value());
  EXPECT_EQ(none.detected_wheel, "none");
}

// A healthy manoeuvre, no blow-out: the detector never fires. Returns the largest q seen
// while the car moved.
double expect_no_detection(Scenario s, const char* what) {
  s.blowout.wheel = kNoWheel;
  s.controller.type = ControllerType::Smc;
  s.controller.allocation = Allocation::OppositeSide;  // it never brakes without a detection
  s.controller.detection = DetectionMethod::WheelSpeed;
  const RunResult r = simulate(s);
  EXPECT_FALSE(r.metrics.detection_time_s.has_value())
      << what << ": fired at " << r.metrics.detection_time_s.value_or(-1) << " on "
      << r.metrics.detected_wheel;
  double q = 0.0;
  for (const Sample& smp : r.samples)
    if (smp.x[st::Vx] > 5.0) q = std::max(q, smp.ctrl.q_max);
  std::printf("  %-45s largest q %.4f\n", what, q);
  return q;
}

TEST(Detection, NeverFiresInHealthyManoeuvres) {
  Scenario brake;  // the paper's straight braking, 700/350 N m
  expect_no_detection(brake, "straight braking 700/350 N m");

  Scenario lock;  // hard braking that locks the wheels on a wet road
  lock.road.friction_factor = 0.5;
  lock.brake.front_Nm = 1500.0;
  lock.brake.rear_Nm = 800.0;
  const RunResult locked = simulate(lock);
  double sx_max = 0.0;
  for (const Sample& smp : locked.samples)
    for (double sx : smp.d.sx) sx_max = std::max(sx_max, sx);
  EXPECT_GT(sx_max, 0.9) << "the wheels should lock";
  expect_no_detection(lock, "wet locking braking 1500/800 N m");

  // A 100 m radius curve at 60 km/h: the steady steer of the bicycle model.
  Scenario curve;
  curve.initial.speed_mps = 60.0 / 3.6;
  curve.brake.front_Nm = curve.brake.rear_Nm = 0.0;
  curve.simulation.t_end_s = 8.0;
  const Model md(curve);
  const double v = curve.initial.speed_mps;
  curve.steer.angle_rad = md.L * (1.0 + md.K_understeer * v * v) / 100.0;
  // The car does turn on that radius: its yaw rate is v / R.
  const Metrics mc = simulate(curve, {.record = false}).metrics;
  EXPECT_NEAR(mc.peak_yaw_rate_radps, v / 100.0, 0.1 * v / 100.0);
  expect_no_detection(curve, "100 m curve at 60 km/h");

  Scenario sine;  // 0.05 rad at 0.5 Hz
  sine.brake.front_Nm = sine.brake.rear_Nm = 0.0;
  sine.simulation.t_end_s = 8.0;
  for (int k = 0; k <= 400; ++k) {
    const double t = 0.02 * k;
    sine.steer.points.emplace_back(t, 0.05 * std::sin(2.0 * std::numbers::pi * 0.5 * t));
  }
  expect_no_detection(sine, "sine steer 0.05 rad at 0.5 Hz");

  Scenario step;  // 0.2 rad step at 80 km/h
  step.initial.speed_mps = 80.0 / 3.6;
  step.brake.front_Nm = step.brake.rear_Nm = 0.0;
  step.simulation.t_end_s = 6.0;
  step.steer.points = {{1.0, 0.0}, {1.01, 0.2}};
  expect_no_detection(step, "0.2 rad steer step at 80 km/h");
}

TEST(Detection, FindsTheBurstWheelWhileTwoOthersAreLocked) {
  // 9 m/s, the rear wheels locked by 3000 N m from 0.3 s, FL bursts at 0.8 s. The car
  // still moves at about 7 m/s (FR turns freely): the detector counts while the fastest
  // other wheel is above 5 m/s, however many wheels lock, and fires three samples after
  // FL's ratio first exceeds 1.05.
  const Scenario s = load_scenario(
      "", {"initial.speed_mps=9", "blowout.onset_s=0.8", "driver.brake.start_s=0.3",
           "driver.brake.ramp_s=0", "driver.brake.front_Nm=0", "driver.brake.rear_Nm=3000",
           "controller.type=smc", "controller.detection=wheel_speed", "simulation.t_end_s=3"});
  const RunResult r = simulate(s);
  ASSERT_TRUE(r.metrics.detection_time_s.has_value());
  EXPECT_EQ(std::string(r.metrics.detected_wheel), "FL");
  double first_above = -1.0;
  for (const Sample& smp : r.samples) {
    if (smp.t > 0.8 && smp.t < 1.4) {
      EXPECT_LT(std::max(smp.x[st::Omega + kRL], smp.x[st::Omega + kRR]), 1.0)
          << "the rear wheels are locked at " << smp.t;
      EXPECT_GT(std::hypot(smp.x[st::Vx], smp.x[st::Vy]), 5.0) << smp.t;
    }
    if (first_above < 0.0 && smp.ctrl.q_max > 1.05) first_above = smp.t;
  }
  ASSERT_GT(first_above, 0.8);
  EXPECT_NEAR(*r.metrics.detection_time_s, first_above + 2 * s.controller.sample_time_s, 1e-9);
}

TEST(Detection, FrontRightMirrorsFrontLeftExactly) {
  const RunResult fl = simulate(detecting(kFL, false, true));
  const RunResult fr = simulate(detecting(kFR, false, true));
  ASSERT_EQ(fl.samples.size(), fr.samples.size());
  EXPECT_EQ(*fl.metrics.detection_time_s, *fr.metrics.detection_time_s);
  for (std::size_t k = 0; k < fl.samples.size(); ++k) {
    EXPECT_EQ(fl.samples[k].x[st::Y], -fr.samples[k].x[st::Y]);
    EXPECT_EQ(fl.samples[k].ctrl.q_max, fr.samples[k].ctrl.q_max);
    EXPECT_EQ(fl.samples[k].hold.Tcontrol[kFR], fr.samples[k].hold.Tcontrol[kFL]);
  }
}

TEST(Measurement, SpeedEstimateIgnoresOneFastAndOneLockedWheel) {
  const Scenario s = paper(kFL, ControllerType::Smc);
  const Model md(s);
  const Controller ctl(md, s.controller, s.blowout);
  StateVec x = initial_state(md, 20.0);
  // R0 = 0.3 m: a burst wheel at 30 m/s, a locked one, two at 20 and 21 m/s.
  x[st::Omega + kFL] = 30.0 / 0.3;
  x[st::Omega + kFR] = 20.0 / 0.3;
  x[st::Omega + kRL] = 21.0 / 0.3;
  x[st::Omega + kRR] = 0.0;
  const Measurement m = ctl.measure(1.0, x, Diagnostics{}, Hold{});
  EXPECT_NEAR(m.speed, 20.5, 1e-12);
  // The burst wheel's ratio against the fastest other (21 m/s), the locked one's zero.
  const NominalCar car(md);
  const PerWheel<double> q = wheel_speed_ratios(m, car);
  EXPECT_NEAR(q[kFL], 30.0 / 21.0, 1e-12);
  EXPECT_EQ(q[kRR], 0.0);
}

TEST(ControlMetrics, TallyOfAKnownCommandSequence) {
  ControlTally tally;
  tally.sample(0.0, {0, 0, 0, 0}, false);
  tally.sample(1.0, {100, 0, 0, 0}, true);  // the first active sample: its command counts
  tally.sample(2.0, {50, 0, 0, 20}, true);
  double effort = 0.0, chatter = 0.0;
  tally.finish(2.5, effort, chatter);  // the stop, half a sample later
  EXPECT_DOUBLE_EQ(effort, 100.0 * 1.0 + 70.0 * 0.5);
  EXPECT_DOUBLE_EQ(chatter, (100.0 + 50.0 + 20.0) / (2.5 - 1.0));
  ControlTally idle;
  idle.sample(0.0, {0, 0, 0, 0}, false);
  idle.finish(1.0, effort, chatter);
  EXPECT_EQ(effort, 0.0);
  EXPECT_EQ(chatter, 0.0);
}

// ---------------------------------------------------------------- ABS

// Straight braking at 1500/800 N m on a wet road (friction factor 0.5), no blow-out:
// the torques lock the wheels without ABS. Optionally a small steer from the braking on.
Scenario wet_lock(bool magic_formula, bool abs, bool steer) {
  Scenario s = load_scenario(
      "", {magic_formula ? "vehicle.preset=bmw_320i" : "vehicle.preset=paper", "blowout.wheel=none",
           "road.friction_factor=0.5", "driver.brake.front_Nm=1500", "driver.brake.rear_Nm=800"});
  s.controller.abs = abs;
  if (steer) s.steer.points = {{1.5, 0.0}, {1.6, 0.02}};
  return s;
}

TEST(Abs, ShortensTheWetStopWithMagicFormulaTyresAndKeepsTheCarOnItsLine) {
  const RunResult locked = simulate(wet_lock(true, false, false));
  const RunResult abs = simulate(wet_lock(true, true, false));
  ASSERT_TRUE(locked.metrics.stopped && abs.metrics.stopped);
  double sx_locked = 0.0;
  for (const Sample& smp : locked.samples)
    for (double sx : smp.d.sx) sx_locked = std::max(sx_locked, sx);
  EXPECT_GT(sx_locked, 0.95) << "without ABS the wheels lock";
  std::printf("  Magic Formula, wet: stop %.2f m locked, %.2f m with ABS\n",
              locked.metrics.path_after_blowout_m, abs.metrics.path_after_blowout_m);
  EXPECT_LT(abs.metrics.path_after_blowout_m, 0.9 * locked.metrics.path_after_blowout_m);
  EXPECT_LT(abs.metrics.max_lateral_deviation_m, 0.1);
}

TEST(Abs, BrushTyresStopALittleLongerWithABSOnTheirLine) {
  // The brush tyre's force never falls past a peak: a locked wheel brakes hardest.
  const Metrics locked = simulate(wet_lock(false, false, false), {.record = false}).metrics;
  const Metrics abs = simulate(wet_lock(false, true, false), {.record = false}).metrics;
  std::printf("  brush, wet: stop %.2f m locked, %.2f m with ABS\n", locked.path_after_blowout_m,
              abs.path_after_blowout_m);
  EXPECT_GT(abs.path_after_blowout_m, locked.path_after_blowout_m);
  EXPECT_LT(abs.path_after_blowout_m, 1.1 * locked.path_after_blowout_m);
  EXPECT_LT(abs.max_lateral_deviation_m, 0.1);
}

TEST(Abs, KeepsTheCarSteerableWithEitherTyreModel) {
  for (bool mf : {false, true}) {
    const Metrics locked = simulate(wet_lock(mf, false, true), {.record = false}).metrics;
    const Metrics abs = simulate(wet_lock(mf, true, true), {.record = false}).metrics;
    std::printf("  %s, 0.02 rad steer: lateral displacement %.2f m locked, %.2f m with ABS\n",
                mf ? "Magic Formula" : "brush", locked.y_end_m, abs.y_end_m);
    EXPECT_GT(abs.y_end_m, 5.0 * std::abs(locked.y_end_m)) << mf;
    EXPECT_GT(abs.y_end_m, 5.0) << mf;
  }
}

TEST(Abs, ReleasesItsShareOfTheTorqueTheBrakeCanApply) {
  // Driver torque 3000 N m against a brake limited to 1000 N m: the command is 1000 N m,
  // and a released wheel gets 0.3 of it, 300 N m (not min(0.3 x 3000, 1000) = 900).
  Scenario s = wet_lock(false, true, false);
  s.vehicle.brake_torque_max_Nm = 1000.0;
  s.brake.front_Nm = s.brake.rear_Nm = 3000.0;
  const RunResult r = simulate(s);
  int released = 0, applied = 0;
  for (const Sample& smp : r.samples)
    for (int i = 0; i < kWheels; ++i) {
      if (smp.t < s.brake.start_s + s.brake.ramp_s) continue;
      const double f = smp.hold.brake_factor[i];
      EXPECT_NEAR(smp.d.Tb[i], f * 1000.0, 1e-9) << smp.t << " " << kWheelNames[i];
      (f < 1.0 ? released : applied) += 1;
    }
  EXPECT_GT(released, 10);
  EXPECT_GT(applied, 10);
}

// The refinements of the law (controller.abs_release_repeat, abs_reapply_step,
// abs_reapply_speed_mps), as docs/controller.md measures them.
Scenario refined(Scenario s) {
  s.controller.abs_release_repeat = true;
  s.controller.abs_reapply_step = 0.2;
  s.controller.abs_reapply_speed_mps = 10.0;
  return s;
}

TEST(Abs, TheDefaultLawHasTwoLevelsAndCyclesAboutTheThresholds) {
  // Released to 0.3 of the command above a slip of 0.15, reapplied at once below 0.05:
  // the factor is 0.3 or 1, and each wheel crosses both thresholds again and again.
  for (bool mf : {false, true}) {
    const RunResult r = simulate(wet_lock(mf, true, false));
    for (int i = 0; i < kWheels; ++i) {
      int releases = 0;
      double last = 1.0;
      for (const Sample& smp : r.samples) {
        const double f = smp.hold.brake_factor[i];
        EXPECT_TRUE(f == 1.0 || f == 0.3) << f;
        releases += f < last;
        last = f;
      }
      EXPECT_GT(releases, 5) << (mf ? "Magic Formula" : "brush") << " wheel " << kWheelNames[i];
    }
  }
}

TEST(Abs, TheRefinedLawHoldsEveryWheelsSlipBelowPointThreeAfterItsFirstCycle) {
  for (bool mf : {false, true}) {
    const RunResult r = simulate(refined(wet_lock(mf, true, false)));
    for (int i = 0; i < kWheels; ++i) {
      bool released = false, cycled = false;
      double peak = 0.0;
      int releases = 0;
      for (const Sample& smp : r.samples) {
        if (smp.hold.brake_factor[i] < 1.0 && !released) ++releases;
        released = released || smp.hold.brake_factor[i] < 1.0;
        if (released && smp.d.sx[i] < 0.05) cycled = true;
        // Down to the stop: below controller.abs_reapply_speed_mps the reapply steps
        // shrink with the speed; without that, the Magic Formula fronts reach 0.36 between
        // 2 and 3 m/s and 0.42 below (docs/controller.md).
        if (cycled) peak = std::max(peak, std::abs(smp.d.sx[i]));
      }
      EXPECT_TRUE(cycled) << mf << " wheel " << i;
      EXPECT_LT(peak, 0.3) << (mf ? "Magic Formula" : "brush") << " wheel " << kWheelNames[i];
      EXPECT_GT(peak, 0.15) << "it cycles about the thresholds";
    }
  }
}

TEST(Abs, NeverActsOnADryRoadWithThePapersTorquesAndChangesNothing) {
  for (int w : {kFL, kRL}) {
    Scenario s = paper(w, ControllerType::Smc);
    const RunResult off = simulate(s);
    s.controller.abs = true;
    const RunResult on = simulate(s);
    ASSERT_EQ(off.samples.size(), on.samples.size());
    for (std::size_t k = 0; k < on.samples.size(); ++k) {
      EXPECT_EQ(on.samples[k].hold.brake_factor, (PerWheel<double>{1.0, 1.0, 1.0, 1.0}));
      EXPECT_EQ(on.samples[k].x, off.samples[k].x) << on.samples[k].t;
    }
    EXPECT_EQ(on.metrics.stop_time_s, off.metrics.stop_time_s);
  }
  // Without a control law the ABS samples on its own; it never acts here either.
  Scenario none = paper(kFL, ControllerType::None);
  none.controller.abs = true;
  const RunResult r = simulate(none);
  for (const Sample& smp : r.samples)
    EXPECT_EQ(smp.hold.brake_factor, (PerWheel<double>{1.0, 1.0, 1.0, 1.0}));
  const Metrics off = simulate(paper(kFL, ControllerType::None), {.record = false}).metrics;
  EXPECT_NEAR(r.metrics.max_lateral_deviation_m, off.max_lateral_deviation_m, 1e-4);
}

TEST(Abs, ActsWithoutAStabilityController) {
  const Scenario s = wet_lock(false, true, false);
  ASSERT_EQ(s.controller.type, ControllerType::None);
  const RunResult r = simulate(s);
  bool released = false;
  for (const Sample& smp : r.samples)
    for (double f : smp.hold.brake_factor) released = released || f < 1.0;
  EXPECT_TRUE(released);
  EXPECT_EQ(r.metrics.control_effort_Nms, 0.0);
}

// ---------------------------------------------------------------- control metrics

TEST(ControlMetrics, EffortIsTheHeldTorquesIntegralAndChatterTheirVariationRate) {
  Scenario s = paper(kFL, ControllerType::Smc);
  s.simulation.output_interval_s = s.controller.sample_time_s;  // one row a sample
  const RunResult r = simulate(s);
  // The held torques, rectangle by rectangle, the last one ending at the stop.
  double effort = 0.0, tv = 0.0;
  PerWheel<double> prev{};
  std::optional<double> first;
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    const Sample& smp = r.samples[k];
    const double t_next = k + 1 < r.samples.size() ? r.samples[k + 1].t : r.metrics.stop_time_s;
    for (int i = 0; i < kWheels; ++i) effort += smp.hold.Tcontrol[i] * (t_next - smp.t);
    if (!first && smp.ctrl.active) first = smp.t;
    if (first)
      for (int i = 0; i < kWheels; ++i) tv += std::abs(smp.hold.Tcontrol[i] - prev[i]);
    prev = smp.hold.Tcontrol;
  }
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(*first, s.blowout.onset_s);
  EXPECT_GT(effort, 100.0);
  EXPECT_NEAR(r.metrics.control_effort_Nms, effort, 1e-9 * effort);
  EXPECT_NEAR(r.metrics.control_chatter_Nmps, tv / (r.metrics.stop_time_s - *first),
              1e-9 * r.metrics.control_chatter_Nmps);
}

TEST(ControlMetrics, ZeroWithoutControlAndChatterRisesWithAThinBoundaryLayer) {
  const Metrics none = simulate(paper(kFL, ControllerType::None), {.record = false}).metrics;
  EXPECT_EQ(none.control_effort_Nms, 0.0);
  EXPECT_EQ(none.control_chatter_Nmps, 0.0);
  Scenario s = paper(kFL, ControllerType::Smc);
  const Metrics smooth = simulate(s, {.record = false}).metrics;
  s.controller.boundary_layer = 2e-5;
  const Metrics thin = simulate(s, {.record = false}).metrics;
  std::printf("  chatter %.0f N m/s (Phi 0.02), %.0f N m/s (Phi 2e-5)\n",
              smooth.control_chatter_Nmps, thin.control_chatter_Nmps);
  EXPECT_GT(thin.control_chatter_Nmps, 10.0 * smooth.control_chatter_Nmps);
}

// ---------------------------------------------------------------- LQR and the DARE

TEST(Dare, ScalarCaseMatchesItsClosedForm) {
  // x+ = a x + b u: P solves b^2 P^2 + (r (1 - a^2) - q b^2) P - q r = 0.
  for (double a : {0.5, 1.0, 1.3})
    for (double b : {0.1, 2.0}) {
      const double q = 3.0, r = 0.7;
      const DareSolution s = solve_dare(1, 1, {a}, {b}, {q}, {r});
      ASSERT_TRUE(s.converged);
      const double c = r * (1 - a * a) - q * b * b;
      const double P = (-c + std::sqrt(c * c + 4 * b * b * q * r)) / (2 * b * b);
      EXPECT_NEAR(s.P[0], P, 1e-10 * P) << a << " " << b;
      EXPECT_NEAR(s.K[0], b * P * a / (r + b * b * P), 1e-10) << a << " " << b;
    }
}

TEST(Dare, TwoByTwoSolutionSatisfiesTheEquationAndStabilises) {
  // A double integrator sampled at 0.1 s, an unstable pole too.
  const std::vector<double> A = {1.2, 0.1, 0.0, 1.0}, B = {0.005, 0.1}, Q = {2.0, 0.3, 0.3, 1.0},
                            R = {0.5};
  const DareSolution s = solve_dare(2, 1, A, B, Q, R);
  ASSERT_TRUE(s.converged);
  auto at = [](const std::vector<double>& M, int i, int j) { return M[i * 2 + j]; };
  // Residual of P = A'PA - A'PB (R + B'PB)^-1 B'PA + Q.
  double PA[2][2] = {}, BtPB = R[0], BtPA[2] = {};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) PA[i][j] += at(s.P, i, k) * at(A, k, j);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) BtPB += B[i] * at(s.P, i, j) * B[j];
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) BtPA[j] += B[i] * PA[i][j];
  double worst = 0.0;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      double AtPA = 0.0;
      for (int k = 0; k < 2; ++k) AtPA += at(A, k, i) * PA[k][j];
      const double rhs = AtPA - BtPA[i] * BtPA[j] / BtPB + at(Q, i, j);
      worst = std::max(worst, std::abs(rhs - at(s.P, i, j)) / std::abs(at(s.P, i, j)));
    }
  EXPECT_LT(worst, 1e-10);
  EXPECT_NEAR(at(s.P, 0, 1), at(s.P, 1, 0), 1e-12 * std::abs(at(s.P, 0, 1)));
  // The closed loop A - B K is stable: both eigenvalues inside the unit circle.
  const double c00 = A[0] - B[0] * s.K[0], c01 = A[1] - B[0] * s.K[1], c10 = A[2] - B[1] * s.K[0],
               c11 = A[3] - B[1] * s.K[1];
  const double tr = c00 + c11, det = c00 * c11 - c01 * c10;
  // Jury: |det| < 1 and |tr| < 1 + det.
  EXPECT_LT(std::abs(det), 1.0);
  EXPECT_LT(std::abs(tr), 1.0 + det);
}

TEST(Dare, ZeroOrderHoldOfAScalarSystem) {
  std::vector<double> A, B;
  zoh_discretise(1, 1, {-2.0}, {3.0}, 0.1, A, B);
  EXPECT_NEAR(A[0], std::exp(-0.2), 1e-14);
  EXPECT_NEAR(B[0], 3.0 * (std::exp(-0.2) - 1.0) / -2.0, 1e-14);
}

TEST(Lqr, KeepsTheCarInItsLaneInThePapersBrakingCases) {
  for (int w : {kFL, kRL}) {
    const Metrics none = simulate(paper(w, ControllerType::None), {.record = false}).metrics;
    const Metrics lqr = simulate(paper(w, ControllerType::Lqr), {.record = false}).metrics;
    std::printf("  %s: max deviation %.3f m without control, %.3f m with the LQR\n",
                kWheelNames[w].data(), none.max_lateral_deviation_m, lqr.max_lateral_deviation_m);
    EXPECT_TRUE(none.lane_exit_time_s.has_value());
    EXPECT_FALSE(lqr.lane_exit_time_s.has_value()) << kWheelNames[w];
    EXPECT_LT(lqr.max_lateral_deviation_m, 0.2 * none.max_lateral_deviation_m);
  }
}

// The law seam: every choice of controller.type builds, through the controller, the law
// whose kType it is, with its gains from the scenario's keys (each set to its own value
// here, so that a gain taken from another key shows).
TEST(LawSeam, EveryTypeChoiceBuildsTheLawItNamesWithItsGains) {
  for (const auto& c : kControllerChoices) {
    SCOPED_TRACE(std::string(c.name));
    Scenario s = paper(kRL, c.value);
    ControllerParams& p = s.controller;
    p.gain_k = 2.5, p.boundary_layer = 0.03, p.lambda = 7.0;
    p.pid_kp_Nms = 11.0, p.pid_ki_Nm = 13.0, p.pid_kd_Nms2 = 17.0;
    p.lqr_q_lateral_velocity = 19.0, p.lqr_q_yaw_rate = 23.0, p.lqr_q_integral = 29.0;
    p.lqr_r_moment = 31.0, p.sample_time_s = 0.02;
    const Model md(s);
    const Controller ctl(md, p, s.blowout);
    std::visit(
        [&](const auto& law) {
          using L = std::decay_t<decltype(law)>;
          EXPECT_EQ(L::kType, c.value);
          if constexpr (std::is_same_v<L, SmcLaw>) {
            EXPECT_EQ(law.gain_k, 2.5);
            EXPECT_EQ(law.boundary_layer, 0.03);
            EXPECT_EQ(law.lambda, 7.0);
          } else if constexpr (std::is_same_v<L, PidLaw>) {
            EXPECT_EQ(law.kp, 11.0);
            EXPECT_EQ(law.ki, 13.0);
            EXPECT_EQ(law.kd, 17.0);
          } else if constexpr (std::is_same_v<L, LqrLaw>) {
            EXPECT_EQ(law.q_vy, 19.0);
            EXPECT_EQ(law.q_e, 23.0);
            EXPECT_EQ(law.q_E, 29.0);
            EXPECT_EQ(law.r_M, 31.0);
            EXPECT_EQ(law.Ts, 0.02);
          }
        },
        ctl.law());
  }
}

TEST(Lqr, GainsAtTheInitialSpeedAndTheirRecomputation) {
  const Scenario s = paper(kFL, ControllerType::Lqr);
  const Model md(s);
  const NominalCar car(md);
  const ControllerParams& c = s.controller;
  const auto K = lqr_gains(car, 27.8, c.sample_time_s, c.lqr_q_lateral_velocity, c.lqr_q_yaw_rate,
                           c.lqr_q_integral, c.lqr_r_moment);
  std::printf(
      "  LQR gains at 27.8 m/s (q_vy %g, q_r %g, q_E %g, r_M %g, Ts %g s):\n"
      "    K_vy = %.6g N m s/m, K_e = %.6g N m s/rad, K_E = %.6g N m/rad\n",
      c.lqr_q_lateral_velocity, c.lqr_q_yaw_rate, c.lqr_q_integral, c.lqr_r_moment, c.sample_time_s,
      K[0], K[1], K[2]);
  // A restoring moment: a positive yaw-rate error or its integral asks for a negative one.
  EXPECT_GT(K[1], 0.0);
  EXPECT_GT(K[2], 0.0);
  // The same from the public routines: the bicycle model discretised, the DARE solved.
  const double v = 27.8, a = car.lf, b = car.lr, Cf = car.Cf, Cr = car.Cr;
  const std::vector<double> Ac = {-(Cf + Cr) / (car.m * v),
                                  -(a * Cf - b * Cr) / (car.m * v) - v,
                                  0.0,
                                  -(a * Cf - b * Cr) / (car.Iz * v),
                                  -(a * a * Cf + b * b * Cr) / (car.Iz * v),
                                  0.0,
                                  0.0,
                                  1.0,
                                  0.0};
  std::vector<double> Ad, Bd;
  zoh_discretise(3, 1, Ac, {0.0, 1.0 / car.Iz, 0.0}, c.sample_time_s, Ad, Bd);
  const DareSolution sol =
      solve_dare(3, 1, Ad, Bd,
                 {c.lqr_q_lateral_velocity, 0, 0, 0, c.lqr_q_yaw_rate, 0, 0, 0, c.lqr_q_integral},
                 {c.lqr_r_moment});
  ASSERT_TRUE(sol.converged);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(sol.K[i], K[i], 1e-8 * std::abs(K[i])) << i;
  // A heavier moment weight gives smaller gains.
  const auto K10 = lqr_gains(car, 27.8, c.sample_time_s, c.lqr_q_lateral_velocity, c.lqr_q_yaw_rate,
                             c.lqr_q_integral, 10 * c.lqr_r_moment);
  EXPECT_LT(K10[1], K[1]);
}

TEST(Lqr, RecomputesItsGainsEachTimeTheSpeedEstimateMovedByOneMeterPerSecond) {
  const Scenario s = paper(kFL, ControllerType::Lqr);
  const Model md(s);
  Controller ctl(md, s.controller, s.blowout);
  Hold hold;
  Diagnostics d;
  d.Fz = {4000, 4000, 3500, 3500};
  d.R = {0.3, 0.3, 0.3, 0.3};
  StateVec x = initial_state(md, 27.8);
  // Speeds from 27.8 m/s down in steps of 0.25 m/s, one sample each, after the onset.
  long expected = 0;
  double v_gains = -1.0;
  for (int k = 0; k < 40; ++k) {
    const double v = 27.8 - 0.25 * k;
    for (int i = 0; i < kWheels; ++i) x[st::Omega + i] = v / 0.3;
    x[st::Vx] = v;
    ctl.update(1.0 + 0.01 * k, x, d, hold);
    if (v_gains < 0.0 || std::abs(v - v_gains) > 1.0) ++expected, v_gains = v;
    const LqrLaw& law = std::get<LqrLaw>(ctl.law());
    EXPECT_EQ(law.recomputed, expected) << v;
    EXPECT_NEAR(law.v_gains, v_gains, 1e-9);
  }
  EXPECT_EQ(expected, 8);
}

// The shipped gains sweep: inside the boundary layer only k/Phi matters, and the sampled
// loop (Ts = 0.01 s) chatters once Ts k/Phi passes 2 (docs/controller.md); its figure.
TEST(SmcGainsSweep, ChatterJumpsPastTheDiscreteStabilityEdgeAndTheFigureIsDrawn) {
  namespace fs = std::filesystem;
  using blowout::testing::kSource;
  const fs::path out = blowout::testing::scratch() / "smc-gains";
  const auto r = blowout::testing::run_cli(
      "sweep " + (kSource / "scenarios/sweeps/smc-gains.toml").string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(out / "results.csv");
  std::string line;
  std::getline(in, line);
  std::map<std::string, std::size_t> col;
  {
    std::stringstream h(line);
    std::string c;
    for (std::size_t i = 0; std::getline(h, c, ','); ++i) col[c] = i;
  }
  int rows = 0;
  double calm_max = 0.0, wild_min = INFINITY;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
    const double k = std::stod(f[col.at("controller.gain_k")]),
                 phi = std::stod(f[col.at("controller.boundary_layer")]),
                 chatter = std::stod(f[col.at("control_chatter_Nmps")]);
    ++rows;
    if (k / phi <= 200.0) calm_max = std::max(calm_max, chatter);
    if (k / phi >= 320.0 && k >= 0.5) wild_min = std::min(wild_min, chatter);
  }
  EXPECT_EQ(rows, 49);
  EXPECT_GT(wild_min, 50.0 * calm_max) << calm_max << " " << wild_min;
  const std::string cmd = "/usr/bin/python3 " + (kSource / "tools/plot_smc_gains.py").string() +
                          " " + out.string() + " >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_GT(fs::file_size(out / "smc-gains.png"), 10000u);
}

// The reproduction's section: every case of it runs, the detection time is in its table,
// its sentences repeat the table's numbers.
TEST(ReproduceKnow, SectionRunsWithDetectionEffortAndChatterInItsTable) {
  ReproOptions o;
  o.out = blowout::testing::scratch() / "know";
  o.plots = false;
  o.jobs = 2;
  for (const auto& c : reproduction_cases())
    if (c.section == "know") o.only.push_back(c.id);
  ASSERT_EQ(o.only.size(), 28u);
  std::ostringstream progress;
  ASSERT_EQ(reproduce(o, progress), 0) << progress.str();
  const std::string md = blowout::testing::slurp(o.out / "summary.md");
  const std::size_t sec = md.find("\n## Beyond the paper: what a controller must know");
  ASSERT_NE(sec, std::string::npos);
  const std::string part = md.substr(sec);
  for (const char* w : {"FL", "FR", "RL", "RR"}) {
    const std::string lw = std::string(1, char(std::tolower(w[0]))) + char(std::tolower(w[1]));
    // The detector's row: the detected wheel 0.1 s after the onset.
    const std::size_t row = part.find("| know-" + lw + "-dry-wheel |");
    ASSERT_NE(row, std::string::npos) << w;
    const std::string line = part.substr(row, part.find('\n', row) - row);
    EXPECT_NE(line.find(std::string("| ") + w + " at 1.10 |"), std::string::npos) << line;
    EXPECT_NE(part.find("- " + std::string(w) +
                        " burst: the wheel-speed detector fires 0.10 s after "
                        "the onset (" +
                        w + ") dry, 0.10 s after the onset (" + w + ") wet"),
              std::string::npos)
        << w;
  }
  EXPECT_NE(
      part.find("| detected (wheel at s) | control effort (N m s) | control chatter (N m/s) |"),
      std::string::npos);
  // The LQR's sentence repeats its rows' and the SMC's: deviation, effort, chatter.
  const auto cells = [&](const std::string& id) {
    const std::size_t row = part.find("| " + id + " |");
    std::vector<std::string> c;
    if (row == std::string::npos) return c;
    std::istringstream line(part.substr(row + 1, part.find('\n', row) - row - 1));
    for (std::string cell; std::getline(line, cell, '|');)
      c.push_back(cell.substr(1, cell.size() - 2));
    return c;
  };
  for (const char* w : {"FL", "RL"}) {
    const std::string lw = std::string(1, char(std::tolower(w[0]))) + char(std::tolower(w[1]));
    const auto smc = cells("know-" + lw + "-dry-known"), lqr = cells("know-" + lw + "-dry-lqr"),
               lqr_wheel = cells("know-" + lw + "-dry-lqr-wheel");
    ASSERT_EQ(lqr.size(), 15u) << w;
    ASSERT_EQ(smc.size(), 15u) << w;
    ASSERT_EQ(lqr_wheel.size(), 15u) << w;
    const std::string sentence =
        std::string("- ") + w + " burst, dry: the LQR's max lateral " + "deviation is " + lqr[2] +
        " m against the paper SMC's " + smc[2] + " m (both told the onset), " + lqr_wheel[2] +
        " m with the wheel-speed detector; control effort " + lqr[13] + " N m s against " +
        smc[13] + " N m s, chatter " + lqr[14] + " N m/s against " + smc[14] + " N m/s.";
    EXPECT_NE(part.find(sentence), std::string::npos) << sentence;
  }
  std::filesystem::remove_all(o.out);
}

}  // namespace
