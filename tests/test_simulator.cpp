// The simulator: sanity figures of docs/model.md section 14, convergence, the stop event,
// agreement between integrators, numerical failures.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"
#include "test_cases.hpp"

using namespace blowout;
using test::expect_within;

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// The metrics agree to the precision the summary prints (half a unit of the last digit).
void expect_same_printed(const Metrics& a, const Metrics& b) {
  EXPECT_NEAR(a.stop_time_s, b.stop_time_s, 0.5e-3);
  EXPECT_NEAR(a.x_end_m, b.x_end_m, 0.5e-2);
  EXPECT_NEAR(a.y_end_m, b.y_end_m, 0.5e-3);
  EXPECT_NEAR(a.psi_end_rad * kDeg, b.psi_end_rad * kDeg, 0.5e-2);
  EXPECT_NEAR(a.max_lateral_deviation_m, b.max_lateral_deviation_m, 0.5e-3);
  EXPECT_NEAR(a.peak_yaw_rate_radps * kDeg, b.peak_yaw_rate_radps * kDeg, 0.5e-2);
  EXPECT_NEAR(a.peak_sideslip_rad * kDeg, b.peak_sideslip_rad * kDeg, 0.5e-2);
  EXPECT_NEAR(a.path_after_blowout_m, b.path_after_blowout_m, 0.5e-2);
  EXPECT_NEAR(a.peak_brake_torque_control_Nm, b.peak_brake_torque_control_Nm, 0.5);
  EXPECT_EQ(a.lane_exit_time_s.has_value(), b.lane_exit_time_s.has_value());
  if (a.lane_exit_time_s && b.lane_exit_time_s) {
    EXPECT_NEAR(*a.lane_exit_time_s, *b.lane_exit_time_s, 0.011);
  }
}

}  // namespace

TEST(Sanity, FrontLeftBurstDriverBrakingNoControl) {
  const Scenario s;  // the paper configuration is the default
  const Metrics m = simulate(s, {.record = false}).metrics;
  expect_within(m.y_end_m, 3.514, 0.005, "y_end_m");
  expect_within(m.psi_end_rad, 0.1181, 0.005, "psi_end_rad");
  expect_within(m.path_after_blowout_m, 89.72, 0.005, "path_after_blowout_m");
  expect_within(m.stop_time_s, 6.781, 0.005, "stop_time_s");
  EXPECT_TRUE(m.stopped);
  ASSERT_TRUE(m.lane_exit_time_s.has_value());
  EXPECT_GT(*m.lane_exit_time_s, s.blowout.onset_s);
  // The car pulls towards the burst (left) side.
  EXPECT_GT(m.y_end_m, 0.0);
  EXPECT_DOUBLE_EQ(m.max_lateral_deviation_m, m.y_end_m);
}

TEST(Convergence, HalvingTheToleranceKeepsThePrintedMetrics) {
  for (int wheel : {kFL, kRL}) {
    Scenario s;
    s.blowout.wheel = wheel;
    const Metrics base = simulate(s, {.record = false}).metrics;
    Scenario half = s;
    half.numerics.rel_tol /= 2;
    half.numerics.abs_tol /= 2;
    expect_same_printed(simulate(half, {.record = false}).metrics, base);
    Scenario tight = s;
    tight.numerics.rel_tol = tight.numerics.abs_tol = 1e-12;
    expect_same_printed(simulate(tight, {.record = false}).metrics, base);
  }
}

TEST(Convergence, FixedStepRk4AgreesWithTheAdaptiveSolution) {
  Scenario s;
  s.numerics.rel_tol = s.numerics.abs_tol = 1e-12;
  const Metrics ref = simulate(s, {.record = false}).metrics;
  // Steps small enough for the wheel spin near the stop (4e-4 s is not).
  for (double h : {2e-4, 1e-4, 5e-5}) {
    Scenario r = s;
    r.numerics.method = Method::Rk4;
    r.numerics.fixed_step_s = h;
    const Metrics m = simulate(r, {.record = false}).metrics;
    expect_same_printed(m, ref);
    EXPECT_NEAR(m.y_end_m, ref.y_end_m, 1e-8) << "h = " << h;
  }
}

TEST(Convergence, Rk4WarnsWhenItsStepIsBeyondItsStabilityLimit) {
  // Below the slip-speed floor, near the stop, a rolling paper tyre's wheel spin decays at
  // R^2 C_kappa / (Iw v_eps), C_kappa = 2 ktx a^2: 7200 1/s. rk4 is stable for h up to
  // 2.785 / 7200 = 3.87e-4 s; the warning names that rate and step.
  Scenario s;
  const TyreParams& t = s.tyre_front;
  const double rate = t.rolling_radius_m * t.rolling_radius_m * 2.0 * t.tread_stiffness_x_Npm2 *
                      t.half_contact_length_m * t.half_contact_length_m /
                      (s.vehicle.wheel_inertia_kgm2 * s.numerics.slip_speed_floor_mps);
  ASSERT_DOUBLE_EQ(rate, 7200.0);
  s.numerics.rel_tol = s.numerics.abs_tol = 1e-12;
  const RunResult ref = simulate(s, {.record = false});
  EXPECT_TRUE(ref.warnings.empty());  // an adaptive method: no fixed step to warn of
  s.numerics.method = Method::Rk4;
  for (double h : {1e-4, 3.8e-4}) {
    s.numerics.fixed_step_s = h;
    EXPECT_TRUE(simulate(s, {.record = false}).warnings.empty()) << "h = " << h;
  }
  s.numerics.fixed_step_s = 4e-4;
  const RunResult r = simulate(s, {.record = false});
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("decay rate of 7200 1/s"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[0].find("steps up to 2.785 / rate = 0.000387 s"), std::string::npos)
      << r.warnings[0];
  // At 1e-3 s the wheel spins oscillate near the stop: the yaw rate's peak comes out more
  // than 10% too large; the warning says so.
  s.numerics.fixed_step_s = 1e-3;
  const RunResult w = simulate(s, {.record = false});
  EXPECT_EQ(w.warnings.size(), 1u);
  s.controller.type = ControllerType::Smc;
  const RunResult smc = simulate(s, {.record = false});
  EXPECT_EQ(smc.warnings.size(), 1u);
  s.numerics.method = Method::Auto;
  const RunResult smc_ref = simulate(s, {.record = false});
  EXPECT_GT(smc.metrics.peak_yaw_rate_radps, 1.1 * smc_ref.metrics.peak_yaw_rate_radps);
  // Without braking the car stays fast and its wheel spins slow (about 267 1/s): even
  // 1e-2 s is stable, and nothing is said.
  Scenario fast;
  fast.brake.front_Nm = fast.brake.rear_Nm = 0.0;
  fast.simulation.t_end_s = 4.0;
  fast.numerics.method = Method::Rk4;
  fast.numerics.fixed_step_s = 1e-2;
  EXPECT_TRUE(simulate(fast, {.record = false}).warnings.empty());
}

TEST(Convergence, FixedStepRk4IsFourthOrder) {
  // Without braking the speed stays high and the wheel spin is not stiff: the error of
  // the fixed-step method shows its order, about 16 times smaller per halving of h.
  Scenario s;
  s.brake.front_Nm = s.brake.rear_Nm = 0.0;
  s.simulation.t_end_s = 4.0;
  s.numerics.rel_tol = s.numerics.abs_tol = 1e-13;
  const Metrics ref = simulate(s, {.record = false}).metrics;
  std::vector<double> err;
  for (double h : {5e-3, 2.5e-3, 1.25e-3}) {
    Scenario r = s;
    r.numerics.method = Method::Rk4;
    r.numerics.fixed_step_s = h;
    err.push_back(std::abs(simulate(r, {.record = false}).metrics.y_end_m - ref.y_end_m));
  }
  for (std::size_t k = 1; k < err.size(); ++k) {
    EXPECT_GT(err[k - 1] / err[k], 8.0) << k;
    EXPECT_LT(err[k - 1] / err[k], 32.0) << k;
  }
}

TEST(Simulator, StopIsLocatedWithinTheStep) {
  const RunResult r = simulate(Scenario{});
  ASSERT_TRUE(r.metrics.stopped);
  const Sample& last = r.samples.back();
  EXPECT_NEAR(std::hypot(last.x[st::Vx], last.x[st::Vy]), 0.5, 1e-9);
  EXPECT_DOUBLE_EQ(last.t, r.metrics.stop_time_s);
  // The final instant lies between output samples, not on the 0.01 s grid.
  const Sample& before = r.samples[r.samples.size() - 2];
  EXPECT_GT(std::hypot(before.x[st::Vx], before.x[st::Vy]), 0.5);
  EXPECT_LT(last.t - before.t, 0.01 + 1e-12);
}

TEST(Simulator, StopIsLocatedPreciselyWhateverTheToleranceOrCase) {
  // The crossing may fall on either side of the root-finder's bracket: in every case the
  // final state is at v_stop (the speed, sqrt(vx^2 + vy^2)).
  for (double tol : {1e-6, 1e-8, 1e-10, 1e-12})
    for (double ratio : {1.0, 20.0})
      for (int wheel : {kFL, kRL}) {
        Scenario s;
        s.blowout.wheel = wheel;
        s.blowout.ratio_friction = ratio;
        s.numerics.rel_tol = s.numerics.abs_tol = tol;
        const RunResult r = simulate(s);
        ASSERT_TRUE(r.metrics.stopped);
        const StateVec& x = r.samples.back().x;
        EXPECT_NEAR(std::hypot(x[st::Vx], x[st::Vy]), 0.5, 1e-9)
            << "tol " << tol << " ratio " << ratio;
      }
}

TEST(Simulator, ABrakeStepIsOffUntilTheStepThatEndsAtIt) {
  // A brake step (ramp_s = 0) at the defaults agrees with Dormand-Prince at 1e-12 as
  // closely as a ramp of 1 microsecond does. The step that ends at the brake's instant
  // must see the torque off: when its last stage saw it on, the stop came 1.3e-5 s early.
  const auto run = [](double ramp, bool reference) {
    Scenario s;
    s.brake.ramp_s = ramp;
    if (reference) {
      s.numerics.method = Method::Dopri5;
      s.numerics.rel_tol = s.numerics.abs_tol = 1e-12;
    }
    return simulate(s).metrics;
  };
  // A ramp shorter than the event tolerance (1e-9 s) is a step too: its end is merged into
  // its start, and a step across it stopped the car 9.6e-5 s late.
  for (const double ramp : {0.0, 1e-9, 1e-6}) {
    const Metrics m = run(ramp, false), ref = run(ramp, true);
    EXPECT_NEAR(m.stop_time_s, ref.stop_time_s, 2e-7) << ramp;
    EXPECT_NEAR(m.path_after_blowout_m, ref.path_after_blowout_m, 5e-6) << ramp;
  }
  // The step and the 1 microsecond ramp differ by about the half microsecond of torque.
  EXPECT_NEAR(run(0.0, true).stop_time_s, run(1e-6, true).stop_time_s, 1e-6);
}

TEST(Simulator, OutputSamplesEveryIntervalPlusTheFinalInstant) {
  Scenario s;
  s.simulation.output_interval_s = 0.05;
  const RunResult r = simulate(s);
  for (std::size_t k = 0; k + 1 < r.samples.size(); ++k)
    EXPECT_NEAR(r.samples[k].t, 0.05 * k, 1e-12);
  EXPECT_EQ(r.samples.size(),
            static_cast<std::size_t>(std::floor(r.metrics.stop_time_s / 0.05)) + 2);
}

// A run given the memory of an earlier run's samples is the fresh run, whatever that
// memory held (a longer recorded run, a controlled one); it takes the memory.
TEST(Simulator, ARunGivenStorageIsTheFreshRun) {
  Scenario longer;
  longer.controller.type = ControllerType::Smc;
  longer.blowout.wheel = kRL;
  Scenario shorter;
  shorter.simulation.t_end_s = 2.0;
  std::vector<Sample> storage = simulate(longer).samples;
  for (const bool record : {true, false}) {
    const Sample* memory = storage.data();
    const RunResult reused = simulate(shorter, {.record = record, .storage = &storage});
    const RunResult fresh = simulate(shorter, {.record = record});
    EXPECT_EQ(reused.samples.data(), memory);  // taken, recording or not
    EXPECT_EQ(reused.samples.size(), fresh.samples.size());
    for (std::size_t k = 0; k < fresh.samples.size(); ++k)
      ASSERT_EQ(reused.samples[k].x, fresh.samples[k].x) << k;
    EXPECT_EQ(reused.steps, fresh.steps);
    EXPECT_EQ(reused.metrics.stop_time_s, fresh.metrics.stop_time_s);
    EXPECT_EQ(reused.metrics.max_lateral_deviation_m, fresh.metrics.max_lateral_deviation_m);
    storage = reused.samples;
  }
}

TEST(Simulator, StepSizeCollapseIsReportedWithTime) {
  Scenario s;
  s.numerics.rel_tol = s.numerics.abs_tol = 1e-300;  // an accuracy no step can meet
  try {
    simulate(s);
    FAIL() << "expected a SimulationError";
  } catch (const SimulationError& e) {
    EXPECT_EQ(std::string(e.what()),
              "numerical failure at t = 0 s: the step size collapsed below 1e-12 s (try a looser "
              "numerics.rel_tol or numerics.method)");
  }
}

// The message of the SimulationError the run of s must end with; it names the time.
static std::string failure_of(const Scenario& s) {
  try {
    simulate(s);
  } catch (const SimulationError& e) {
    const std::string what = e.what();
    EXPECT_TRUE(what.starts_with("numerical failure at t = ")) << what;
    return what;
  }
  ADD_FAILURE() << "expected a SimulationError";
  return {};
}

TEST(Simulator, AnUnstableFixedStepIsReportedWithWhatToChange) {
  // A 1 us brake actuator is far too fast for rk4's 0.1 ms step: the actuator state
  // overflows once the controller commands a torque. The message names the state and
  // what to change (rk4 has no tolerance to loosen).
  Scenario s = test::paper(kFL, ControllerType::Smc, Method::Rk4);
  s.controller.actuator_time_constant_s = 1e-6;
  const std::string what = failure_of(s);
  EXPECT_NE(what.find(" s: state Tact_"), std::string::npos) << what;
  EXPECT_TRUE(
      what.ends_with(" (try a shorter numerics.fixed_step_s or an adaptive numerics.method)"))
      << what;
}

TEST(Simulator, AnUnreachableLoadToleranceIsReportedWithTheKeyToChange) {
  // 1e-300 of m g is below what the loads' rounding can reach: the load loop fails at
  // every step size, and the message names its tolerance key (it named none, and printed
  // the time to six decimals where the integrator's failures print six digits).
  Scenario s = test::paper(kFL, ControllerType::Smc);
  s.numerics.load_transfer_tol = 1e-300;
  const std::string what = failure_of(s);
  EXPECT_TRUE(
      what.ends_with(" s: the load-transfer loop did not converge to "
                     "numerics.load_transfer_tol of m g (try a looser "
                     "numerics.load_transfer_tol; the default is 1e-10)"))
      << what;
}

TEST(Simulator, ALoadLoopWithoutSolutionNamesTheTyreWhoseFrictionCausesIt) {
  // From a random sweep: the Ford's RR tyre bursts at 63 m/s with the paper's x20
  // friction; the car spins, and once the burst tyre slides its force grows by several N
  // per N of its load, more than the load transfer can balance: the loads have no
  // solution at any step size or tolerance. The message names the tyre and the key that
  // raised its friction, not a tolerance (a looser one fails the same way).
  for (double tol : {1e-10, 1e-6}) {
    Scenario s = load_scenario(
        "", {"initial.speed_mps=63.11", "blowout.wheel=RR", "vehicle.preset=ford_escort",
             "vehicle.roll_stiffness_front_share=0.461", "driver.brake.rear_Nm=0.0"});
    s.numerics.load_transfer_tol = tol;
    const std::string what = failure_of(s);
    EXPECT_NE(what.find(" s: the load-transfer loop did not converge to numerics.load_transfer_tol "
                        "of m g: the RR tyre's force grows by "),
              std::string::npos)
        << what;
    EXPECT_TRUE(what.ends_with("whatever the tolerance (try a lower blowout.ratio_friction)"))
        << what;
  }
  // With a x5 burst friction the same car and burst run to the end.
  Scenario five =
      load_scenario("", {"initial.speed_mps=63.11", "blowout.wheel=RR",
                         "vehicle.preset=ford_escort", "vehicle.roll_stiffness_front_share=0.461",
                         "driver.brake.rear_Nm=0.0", "blowout.ratio_friction=5"});
  EXPECT_NO_THROW(simulate(five, {.record = false}));
  // Without a blow-out, on a road twenty times as grippy, a hard steer slides a brush
  // front tyre into the same state: the message names the keys of that friction, and
  // blowout.ratio_friction only where it raised it.
  const std::string what =
      failure_of(load_scenario("", {"blowout.wheel=none", "road.friction_factor=20",
                                    "driver.steer.angle_rad=0.3", "initial.speed_mps=40"}));
  EXPECT_NE(what.find("the FL tyre's force grows by "), std::string::npos) << what;
  EXPECT_TRUE(
      what.ends_with("(its friction), and with a friction that high the loads can have "
                     "no solution (the tyre would tip the car over it), whatever the "
                     "tolerance (try a lower road.friction_factor or tyre.front.friction)"))
      << what;
  // The burst tyre, after its onset (1 s), at its own friction (ratio 1), the road's
  // factor raising it: the message names the road and the tyre, not the ratio.
  const std::string burst = failure_of(
      load_scenario("", {"blowout.wheel=FL", "blowout.ratio_friction=1", "road.friction_factor=20",
                         "driver.steer.angle_rad=0.2", "initial.speed_mps=40"}));
  EXPECT_NE(burst.find("the FL tyre's force grows by "), std::string::npos) << burst;
  EXPECT_GT(std::stod(burst.substr(std::string("numerical failure at t = ").size())), 1.0) << burst;
  EXPECT_EQ(burst.find("blowout.ratio_friction"), std::string::npos) << burst;
  EXPECT_NE(burst.find("road.friction_factor"), std::string::npos) << burst;
}

TEST(Simulator, PathWithoutBlowoutCountsFromTheStart) {
  Scenario s;
  s.blowout.wheel = kNoWheel;
  s.brake.front_Nm = s.brake.rear_Nm = 0;
  s.simulation.t_end_s = 2.0;
  EXPECT_NEAR(simulate(s, {.record = false}).metrics.path_after_blowout_m,
              2.0 * s.initial.speed_mps, 1e-8);
}

TEST(Simulator, ControllerSamplesWarmStartTheLoadLoop) {
  // Dopri5's last stage leaves no tyre solution behind, so at each controller sample the
  // load-transfer loop is solved afresh: from the last evaluation's accelerations. From
  // rest it does not converge at 4.17 s of this case (4.4 g sideways); the run finishes,
  // and agrees with auto.
  Scenario s = test::sliding_off_case();
  const Metrics m = simulate(s, {.record = false}).metrics;
  EXPECT_GT(m.max_lateral_deviation_m, 5.0);  // off the road
  s.numerics.method = Method::Auto;
  EXPECT_NEAR(simulate(s, {.record = false}).metrics.max_lateral_deviation_m,
              m.max_lateral_deviation_m, 1e-6 * m.max_lateral_deviation_m);
}
