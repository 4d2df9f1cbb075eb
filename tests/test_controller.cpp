// The stability controllers (docs/model.md section 9) and the paper's claims about them.
#include <gtest/gtest.h>

#include <cmath>

#include "blowout/control/allocation.hpp"
#include "blowout/controller.hpp"
#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"
#include "test_cases.hpp"

using namespace blowout;
using test::expect_within;
using test::paper;

TEST(Sanity, FrontLeftBurstDriverBrakingPaperSmc) {
  const Metrics m = simulate(paper(kFL, ControllerType::Smc), {.record = false}).metrics;
  expect_within(m.y_end_m, 0.351, 0.005, "y_end_m");
  expect_within(m.psi_end_rad, 0.0165, 0.005, "psi_end_rad");
  expect_within(m.path_after_blowout_m, 81.82, 0.005, "path_after_blowout_m");
  expect_within(m.stop_time_s, 6.277, 0.005, "stop_time_s");
}

TEST(Smc, CutsLateralDeviationFiveTimesAndShortensThePathInEveryBrakingCase) {
  for (int w : {kFL, kFR, kRL, kRR}) {
    const Metrics off = simulate(paper(w, ControllerType::None), {.record = false}).metrics;
    const Metrics on = simulate(paper(w, ControllerType::Smc), {.record = false}).metrics;
    EXPECT_LE(5.0 * on.max_lateral_deviation_m, off.max_lateral_deviation_m) << w;
    EXPECT_LT(on.path_after_blowout_m, off.path_after_blowout_m) << w;
    EXPECT_FALSE(on.lane_exit_time_s.has_value()) << w;
    EXPECT_TRUE(off.lane_exit_time_s.has_value()) << w;
  }
}

TEST(Smc, TorqueOnlyOppositeTheBurstAppliedWithinTheLimitZeroBeforeDetectionHeldBetweenSamples) {
  for (int w : {kFL, kRR}) {
    Scenario s = paper(w, ControllerType::Smc);
    s.controller.detect_delay_s = 0.2;
    s.simulation.output_interval_s = 0.0025;  // four rows per controller sample
    s.vehicle.brake_torque_max_Nm = 150.0;    // low enough to bind
    const RunResult r = simulate(s);
    const double Ts = s.controller.sample_time_s;
    const double t_on = s.blowout.onset_s + s.controller.detect_delay_s;
    double peak = 0.0;
    int saturated = 0;
    for (std::size_t k = 0; k < r.samples.size(); ++k) {
      const Sample& smp = r.samples[k];
      for (int i = 0; i < kWheels; ++i) {
        const double tc = smp.hold.Tcontrol[i];
        EXPECT_GE(tc, 0.0);
        // The command may exceed the limit; the brake applies at most T_max.
        EXPECT_LE(smp.d.Tb[i], s.vehicle.brake_torque_max_Nm + 1e-9);
        if (tc >= s.vehicle.brake_torque_max_Nm) {
          EXPECT_EQ(smp.d.Tb[i], s.vehicle.brake_torque_max_Nm) << smp.t;
          ++saturated;
        }
        if (is_left(i) == is_left(w)) {
          EXPECT_EQ(tc, 0.0) << "burst side braked at t = " << smp.t;
        }
        if (smp.t < t_on - 1e-9) {
          EXPECT_EQ(tc, 0.0) << "control before detection at t = " << smp.t;
        }
        peak = std::max(peak, tc);
      }
      // Between two samples the torque does not change.
      if (k > 0) {
        const double t_prev = r.samples[k - 1].t;
        const bool new_sample = std::floor(smp.t / Ts + 1e-9) != std::floor(t_prev / Ts + 1e-9);
        if (!new_sample) {
          EXPECT_EQ(smp.hold.Tcontrol, r.samples[k - 1].hold.Tcontrol) << smp.t;
        }
      }
    }
    EXPECT_GT(peak, s.vehicle.brake_torque_max_Nm);  // the limit binds
    EXPECT_GT(saturated, 0);
    EXPECT_EQ(r.metrics.peak_brake_torque_control_Nm, peak);  // the metric: the command's
  }
}

TEST(Smc, BothSidesAllocationBrakesWhicheverSideTheDemandAsks) {
  Scenario s = paper(kFL, ControllerType::Smc);
  s.controller.allocation = Allocation::BothSides;
  s.controller.lambda = 2.0;
  const RunResult r = simulate(s);
  double left = 0.0, right = 0.0;
  for (const Sample& smp : r.samples) {
    left = std::max(left, smp.hold.Tcontrol[kFL] + smp.hold.Tcontrol[kRL]);
    right = std::max(right, smp.hold.Tcontrol[kFR] + smp.hold.Tcontrol[kRR]);
    // Never both sides at once.
    EXPECT_TRUE(smp.hold.Tcontrol[kFL] + smp.hold.Tcontrol[kRL] == 0.0 ||
                smp.hold.Tcontrol[kFR] + smp.hold.Tcontrol[kRR] == 0.0);
  }
  EXPECT_GT(right, 0.0);
  EXPECT_GT(left, 0.0);  // the integral surface overshoots and asks for the burst side too
}

TEST(Smc, DemandFollowsTheLawOfSectionNine) {
  // One sample by hand: a state with yaw rate and sideslip, straight wheels.
  Scenario s = paper(kFL, ControllerType::Smc);
  const Model md(s);
  Controller c(md, s.controller, s.blowout);
  StateVec x = initial_state(md, s.initial.speed_mps);
  x[st::R] = 0.01;
  x[st::Vy] = -0.05;
  StateVec dx;
  Diagnostics d;
  test::derivative_at(md, s, x, 1.2, Hold{}, dx, &d);
  Hold hold;
  const ControlSignals sig = c.update(1.2, x, d, hold);
  const double Cf = 4 * 2.5e6 * 0.01, Cr = 4 * 3.25e6 * 0.01, v = x[st::Vx];
  const double Mhat =
      1.2 * Cf * (-(x[st::Vy] + 1.2 * 0.01) / v) - 1.4 * Cr * (-(x[st::Vy] - 1.4 * 0.01) / v);
  const double dM = -Mhat - 2500 * 2.0 * std::clamp(0.01 / 0.02, -1.0, 1.0);
  EXPECT_TRUE(sig.active);
  EXPECT_DOUBLE_EQ(sig.r_ref, 0.0);
  EXPECT_DOUBLE_EQ(sig.s, 0.01);
  EXPECT_NEAR(sig.dM, dM, 1e-9 * std::abs(dM));
  ASSERT_LT(dM, 0.0);  // brake the right side
  const double wf = d.Fz[kFR] / (d.Fz[kFR] + d.Fz[kRR]);
  const double dF = -dM / (wf * 0.775 + (1 - wf) * 0.775);
  EXPECT_NEAR(hold.Tcontrol[kFR], wf * dF * 0.3, 1e-9);
  EXPECT_NEAR(hold.Tcontrol[kRR], (1 - wf) * dF * 0.3, 1e-9);
  EXPECT_EQ(hold.Tcontrol[kFL], 0.0);
  EXPECT_EQ(hold.Tcontrol[kRL], 0.0);
}

TEST(Smc, TwoSamplesWithSteerFollowTheLawsIntegralAndFeedForward) {
  // Two samples 10 ms apart with a steer angle that grows: r_d, its backward difference,
  // the integral E and the surface s = e + lambda E all non-zero, by hand. The PID on the
  // same samples: -(kp e + ki E + kd e_dot).
  for (const ControllerType type : {ControllerType::Smc, ControllerType::Pid}) {
    Scenario s = paper(kFL, type);
    s.controller.lambda = 2.0;
    s.controller.pid_kd_Nms2 = 3000.0;
    const Model md(s);
    Controller c(md, s.controller, s.blowout);
    StateVec x = initial_state(md, s.initial.speed_mps);
    x[st::R] = 0.01;
    x[st::Vy] = -0.05;
    const double v = x[st::Vx], Ts = s.controller.sample_time_s;
    const std::array<double, 2> delta = {0.001, 0.0015}, t = {1.2, 1.2 + Ts};
    double E = 0.0, rd_prev = 0.0, e_prev = 0.0;
    for (int k = 0; k < 2; ++k) {
      Diagnostics d;
      d.delta = delta[k];
      d.Fz = {4000.0, 4000.0, 3500.0, 3500.0};
      d.R = {0.3, 0.3, 0.3, 0.3};
      Hold hold;
      const ControlSignals sig = c.update(t[k], x, d, hold);
      const double rd = c.reference_yaw_rate(v, delta[k]), e = x[st::R] - rd;
      E += e * Ts;
      const double rd_dot = k ? (rd - rd_prev) / Ts : 0.0, e_dot = k ? (e - e_prev) / Ts : 0.0;
      rd_prev = rd;
      e_prev = e;
      double dM;
      if (type == ControllerType::Smc) {
        const double surface = e + 2.0 * E;
        ASSERT_LT(std::abs(surface), 0.02) << "inside the boundary layer";
        const double Cf = 4 * 2.5e6 * 0.01, Cr = 4 * 3.25e6 * 0.01;
        const double Mhat = 1.2 * Cf * (delta[k] - (x[st::Vy] + 1.2 * 0.01) / v) -
                            1.4 * Cr * (-(x[st::Vy] - 1.4 * 0.01) / v);
        dM = 2500 * rd_dot - Mhat - 2500 * 2.0 * surface / 0.02;
        EXPECT_NEAR(sig.s, surface, 1e-15) << k;
      } else {
        dM = -(250000.0 * e + 500000.0 * E + 3000.0 * e_dot);
        EXPECT_NEAR(sig.s, e, 1e-15) << k;
      }
      EXPECT_NEAR(sig.r_ref, rd, 1e-15) << k;
      EXPECT_NEAR(sig.dM, dM, 1e-9 * std::abs(dM)) << static_cast<int>(type) << " " << k;
      if (k == 1) {
        EXPECT_GT(std::abs(rd_dot * 2500), 0.1 * std::abs(dM));  // it matters
      }
    }
  }
}

TEST(Allocation, TheBrakeForcesMakeTheDemandedYawMomentOnEitherTrack) {
  // The BMW 320i's tracks differ (1.387 m front, 1.364 m rear), the wheels are steered by
  // 0.1 rad: the braking forces T / R of the side asked for, shared by load, make exactly
  // the yaw moment |dM| about the CG, the front one through its lever (Tf / 2) cos(delta).
  const Scenario s = load_scenario("", {"vehicle.preset=bmw_320i"});
  ASSERT_NE(s.vehicle.track_front_m, s.vehicle.track_rear_m);
  const Model md(s);
  const NominalCar car(md);
  Measurement m;
  m.delta = 0.1;
  m.Fz = {3900.0, 4100.0, 2900.0, 3300.0};
  m.R = {0.31, 0.32, 0.33, 0.34};
  for (const double dM : {-3000.0, 2000.0}) {
    PerWheel<double> T{};
    allocate(Allocation::BothSides, kNoWheel, dM, m, car, T);
    const bool left = dM > 0.0;
    const int f = left ? kFL : kFR, r = left ? kRL : kRR;
    EXPECT_EQ(T[left ? kFR : kFL] + T[left ? kRR : kRL], 0.0);
    const double Ff = T[f] / m.R[f], Fr = T[r] / m.R[r];
    EXPECT_NEAR(Ff / Fr, m.Fz[f] / m.Fz[r], 1e-12);
    const double moment =
        Ff * s.vehicle.track_front_m / 2 * std::cos(0.1) + Fr * s.vehicle.track_rear_m / 2;
    EXPECT_NEAR(moment, std::abs(dM), 1e-9 * std::abs(dM)) << dM;
  }
}

TEST(Controller, ReferenceYawRateIsTheBicycleModelWithTheFrictionBound) {
  const Scenario s;
  const Model md(s);
  const Controller c(md, s.controller, s.blowout);
  const double K = c.understeer_factor();
  EXPECT_NEAR(K, 1500 / (2.6 * 2.6) * (1.4 / 1e5 - 1.2 / 1.3e5), 1e-15);
  EXPECT_NEAR(c.reference_yaw_rate(20.0, 0.01), 20 * 0.01 / (2.6 * (1 + K * 400)), 1e-15);
  EXPECT_NEAR(c.reference_yaw_rate(20.0, 0.5), 0.85 * 0.9 * 9.81 / 20, 1e-15);
  EXPECT_NEAR(c.reference_yaw_rate(20.0, -0.5), -0.85 * 0.9 * 9.81 / 20, 1e-15);
  EXPECT_EQ(c.reference_yaw_rate(0.0, 0.0), 0.0);
}

TEST(Symmetry, ControlledFrontRightMirrorsFrontLeft) {
  // Bit for bit, for every law: the LQR's too, whose gains follow the wheel speeds (their
  // mean is summed in mirror-symmetric pairs, so the mirrored case recomputes its gains at
  // the same samples with the same bits).
  for (ControllerType type : {ControllerType::Smc, ControllerType::Pid, ControllerType::Lqr})
    for (int w : {kFL, kRL}) {
      Scenario a = paper(w, type);
      a.controller.lambda = 2.0;
      Scenario b = a;
      b.blowout.wheel = mirror_wheel(w);
      const RunResult ra = simulate(a), rb = simulate(b);
      ASSERT_EQ(ra.samples.size(), rb.samples.size());
      for (std::size_t k = 0; k < ra.samples.size(); ++k) {
        const auto &xa = ra.samples[k].x, &xb = rb.samples[k].x;
        EXPECT_EQ(xa[st::Y], -xb[st::Y]);
        EXPECT_EQ(xa[st::R], -xb[st::R]);
        EXPECT_EQ(xa[st::Vx], xb[st::Vx]);
        for (int i = 0; i < kWheels; ++i)
          EXPECT_EQ(ra.samples[k].hold.Tcontrol[i], rb.samples[k].hold.Tcontrol[mirror_wheel(i)]);
      }
      EXPECT_GT(ra.metrics.peak_brake_torque_control_Nm, 0.0);
    }
}

TEST(Smc, NoChatteringInTheFrontLeftBrakingCase) {
  const Scenario s = paper(kFL, ControllerType::Smc);
  const RunResult r = simulate(s);
  const double from = s.blowout.onset_s + 1.0;
  for (int w : {kFR, kRR}) {
    int changes = 0, last_sign = 0;
    double prev = NAN, t_first = NAN, t_last = NAN;
    for (const Sample& smp : r.samples) {
      if (smp.t < from) continue;
      const double tc = smp.hold.Tcontrol[w];
      if (std::isnan(t_first)) t_first = smp.t;
      t_last = smp.t;
      if (!std::isnan(prev) && std::abs(tc - prev) > 1e-6) {
        const int sign = tc > prev ? 1 : -1;
        if (last_sign != 0 && sign != last_sign) ++changes;
        last_sign = sign;
      }
      prev = tc;
    }
    EXPECT_LT(changes / (t_last - t_first), 3.0)
        << "increment sign changes per second, wheel " << w;
  }
  // With a boundary layer a thousand times thinner the same law does chatter.
  Scenario thin = s;
  thin.controller.boundary_layer = 2e-5;
  const RunResult rt = simulate(thin);
  int changes = 0, last_sign = 0;
  double prev = NAN;
  for (const Sample& smp : rt.samples) {
    if (smp.t < from) continue;
    const double tc = smp.hold.Tcontrol[kFR];
    if (!std::isnan(prev) && std::abs(tc - prev) > 1e-6) {
      const int sign = tc > prev ? 1 : -1;
      if (last_sign != 0 && sign != last_sign) ++changes;
      last_sign = sign;
    }
    prev = tc;
  }
  EXPECT_GT(changes, 50);
}

TEST(SlipLimiter, KeepsEveryBrakedWheelBelowTheLimitOnAWetRoad) {
  Scenario s = paper(kFL, ControllerType::Smc);
  s.tyre_front.friction = s.tyre_rear.friction = 0.5;
  // Without the limiter the driver's braking locks wheels.
  double max_off = 0.0;
  for (const Sample& smp : simulate(s).samples)
    for (int i = 0; i < kWheels; ++i) max_off = std::max(max_off, smp.d.sx[i]);
  EXPECT_GT(max_off, 0.5);
  s.controller.slip_limit = 0.1;
  const RunResult r = simulate(s);
  int within_band = 0;
  for (const Sample& smp : r.samples)
    for (int i = 0; i < kWheels; ++i) {
      if (smp.d.Tb[i] > 0.0 || smp.d.Tdriver[i] > 0.0) {
        EXPECT_LE(smp.d.sx[i], 0.1 * 1.02) << smp.t << " wheel " << i;
      }
      // The law: the limited command, in full up to 0.8 of the limit, none at the limit,
      // linear between.
      const double command =
          std::clamp(smp.d.Tdriver[i] + smp.d.Tcontrol[i], 0.0, s.vehicle.brake_torque_max_Nm);
      const double f = std::clamp((0.1 - smp.d.sx[i]) / 0.02, 0.0, 1.0);
      EXPECT_NEAR(smp.d.Tb[i], command * f, 1e-9 * command) << smp.t << " wheel " << i;
      within_band += f > 0.0 && f < 1.0 && command > 0.0;
    }
  EXPECT_GT(within_band, 50);
}

TEST(Abs, ReleasesOnceOrAtEverySampleAboveTheThreshold) {
  // Slip above `high` for three samples, then below `low`: the first-generation law holds
  // the release factor; with `repeat` the factor falls by it at each sample. Reapplied in
  // full (reapply_step 1) below `low`.
  for (const bool repeat : {false, true}) {
    Abs abs;
    abs.repeat = repeat;
    Measurement m;
    m.R = {0.3, 0.3, 0.3, 0.3};
    m.omega = {80.0, 80.0, 80.0, 80.0};
    m.sx = {0.3, 0.1, 0.0, 0.3};
    PerWheel<double> f{};
    const std::array<double, 3> want =
        repeat ? std::array{0.3, 0.09, 0.027} : std::array{0.3, 0.3, 0.3};
    for (double w : want) {
      abs.update(m, f);
      EXPECT_NEAR(f[kFL], w, 1e-15) << repeat;
      EXPECT_NEAR(f[kRR], w, 1e-15) << repeat;
      EXPECT_EQ(f[kFR], 1.0);  // between the thresholds from full: held
      EXPECT_EQ(f[kRL], 1.0);
    }
    m.sx[kFL] = 0.1;   // between the thresholds: held
    m.sx[kRR] = 0.01;  // below low: reapplied
    abs.update(m, f);
    EXPECT_NEAR(f[kFL], want.back(), 1e-15);
    EXPECT_EQ(f[kRR], 1.0);
  }
}

TEST(Abs, ReapplyStepShrinksWithEachWheelsSpeedAlongItsHeading) {
  // abs_reapply_speed_mps: the step is reapply_step u / reapply_speed, u the wheel
  // centre's speed along the wheel's heading, from the body velocities, the yaw rate and
  // the steer. Here a slow, yawing, steered car, measured as the controller measures it
  // (the derivative's diagnostics): the four u differ, one is below the slip speed floor
  // v_eps = 1 m/s (where u is not omega R / (1 - sx)), one is negative (no step). The
  // slips are set below the low threshold, so every wheel reapplies.
  const Model md{Scenario{}};
  StateVec x = initial_state(md, 1.2);
  x[st::Vy] = -0.5;
  x[st::R] = 1.8;
  Inputs in;
  in.delta = 0.4;
  Data data;
  StateVec dxdt;
  Diagnostics d;
  derivative(md, in, x, data, dxdt, &d);
  ControllerParams p;
  p.abs = true;
  const Controller ctl(md, p, BlowoutParams{});
  Measurement m = ctl.measure(0.0, x, d, Hold{});
  m.sx = {0.01, 0.01, 0.01, 0.01};  // below low: reapplied
  Abs abs;
  abs.reapply_step = 0.2;
  abs.reapply_speed = 10.0;
  abs.factor = {0.3, 0.3, 0.3, 0.3};
  PerWheel<double> f{};
  abs.update(m, f);
  int below_floor = 0, negative = 0;
  for (int i = 0; i < kWheels; ++i) {
    const double xi = md.xw[i], yi = md.yw[i], di = is_front(i) ? in.delta : 0.0;
    const double u =
        (x[st::Vx] - x[st::R] * yi) * std::cos(di) + (x[st::Vy] + x[st::R] * xi) * std::sin(di);
    EXPECT_NEAR(f[i], 0.3 + 0.2 * std::max(u, 0.0) / 10.0, 1e-15) << kWheelNames[i];
    below_floor += u > 0.0 && u < md.v_eps;
    negative += u < 0.0;
  }
  EXPECT_EQ(below_floor, 1);
  EXPECT_EQ(negative, 1);
}

TEST(Actuator, AppliedTorqueFollowsTheCommandWithAFirstOrderLag) {
  Scenario s = paper(kFL, ControllerType::Smc);
  const double tau = 0.05, dt = 0.0025;
  s.controller.actuator_time_constant_s = tau;
  s.simulation.output_interval_s = dt;
  s.numerics.rel_tol = s.numerics.abs_tol = 1e-8;  // for the exponential to 1e-6 N m
  const RunResult r = simulate(s);
  int checked = 0;
  for (std::size_t k = 1; k < r.samples.size(); ++k) {
    const Sample &a = r.samples[k - 1], &b = r.samples[k];
    // The applied torque is the lag state; across a row the command is held.
    EXPECT_EQ(b.d.Tcontrol[kFR], b.x[st::Act + kFR]);
    if (a.hold.Tcontrol != b.hold.Tcontrol || b.t - a.t < dt * 0.999) continue;
    const double cmd = a.hold.Tcontrol[kFR];
    const double expected = cmd + (a.x[st::Act + kFR] - cmd) * std::exp(-dt / tau);
    EXPECT_NEAR(b.x[st::Act + kFR], expected, 1e-6 * std::max(1.0, cmd)) << b.t;
    checked += std::abs(a.x[st::Act + kFR] - cmd) > 1.0;
  }
  EXPECT_GT(checked, 10);
  EXPECT_FALSE(r.metrics.lane_exit_time_s.has_value());
}

TEST(Pid, ReducesDeviationLikeTheSmc) {
  const Metrics off = simulate(paper(kRL, ControllerType::None), {.record = false}).metrics;
  const Metrics pid = simulate(paper(kRL, ControllerType::Pid), {.record = false}).metrics;
  EXPECT_LE(5.0 * pid.max_lateral_deviation_m, off.max_lateral_deviation_m);
}
