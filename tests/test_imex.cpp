// The car with the IMEX integrators (ark3, ark4, auto): convergence, agreement with a
// reference solution, and the point of them: stable steps where the wheel spins are
// stiff. (The tableaus themselves: tests/test_integrator.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "blowout/simulator.hpp"
#include "test_cases.hpp"

using namespace blowout;
using test::paper;

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

Metrics reference(Scenario s) {
  s.numerics.method = Method::Dopri5;
  s.numerics.rel_tol = s.numerics.abs_tol = 1e-12;
  return simulate(s, {.record = false}).metrics;
}

}  // namespace

TEST(Imex, DefaultAgreesWithAConvergedSolutionToThePrintedPrecision) {
  // The default method and tolerance against dopri5 at 1e-12: every metric the summary
  // prints agrees to a tenth of its last printed digit.
  for (int wheel : {kFL, kRL})
    for (ControllerType type : {ControllerType::None, ControllerType::Smc}) {
      const Scenario s = paper(wheel, type, Scenario{}.numerics.method);
      const Metrics m = simulate(s, {.record = false}).metrics, ref = reference(s);
      EXPECT_NEAR(m.max_lateral_deviation_m, ref.max_lateral_deviation_m, 1e-4);
      EXPECT_NEAR(m.psi_end_rad * kDeg, ref.psi_end_rad * kDeg, 1e-3);
      EXPECT_NEAR(m.peak_yaw_rate_radps * kDeg, ref.peak_yaw_rate_radps * kDeg, 1e-3);
      EXPECT_NEAR(m.peak_sideslip_rad * kDeg, ref.peak_sideslip_rad * kDeg, 1e-3);
      EXPECT_NEAR(m.path_after_blowout_m, ref.path_after_blowout_m, 1e-3);
      EXPECT_NEAR(m.stop_time_s, ref.stop_time_s, 1e-4);
      EXPECT_NEAR(m.peak_brake_torque_control_Nm, ref.peak_brake_torque_control_Nm, 0.1);
    }
}

TEST(Imex, ErrorFallsTenfoldPerHundredfoldToleranceAndStaysBelowTenTimesIt) {
  // The FL paper SMC case: the error of the final lateral position against the
  // converged solution falls at least tenfold for each hundredfold tighter tolerance,
  // and stays below ten times it (an adaptive control of the local error, not of the
  // global one, promises no more; the orders are checked on small ODEs in
  // tests/test_integrator.cpp).
  for (Method method : {Method::Auto, Method::Ark3, Method::Ark4}) {
    const Scenario s = paper(kFL, ControllerType::Smc, method);
    const double ref = reference(s).y_end_m;
    double prev = 1.0;
    for (double tol : {1e-4, 1e-6, 1e-8}) {
      Scenario r = s;
      r.numerics.rel_tol = r.numerics.abs_tol = tol;
      const double err = std::abs(simulate(r, {.record = false}).metrics.y_end_m - ref);
      EXPECT_LT(err, 10 * tol) << "tol " << tol;
      EXPECT_LT(err, prev / 10) << "tol " << tol;
      prev = err;
    }
  }
}

TEST(Imex, StepsAreNotBoundByTheWheelSpinStiffness) {
  // Near the stop the wheel spins have time constants below a millisecond: an explicit
  // method's steps shrink with them, the IMEX methods' do not. (Outputs once a second,
  // so that the output interval does not bound the steps either.)
  Scenario s = paper(kFL, ControllerType::None, Method::Dopri5);
  s.simulation.output_interval_s = 1.0;
  const RunResult explicit_run = simulate(s, {.record = false});
  for (Method m : {Method::Auto, Method::Ark3, Method::Ark4}) {
    s.numerics.method = m;
    const RunResult imex_run = simulate(s, {.record = false});
    EXPECT_LT(3 * imex_run.steps, explicit_run.steps);
    EXPECT_NEAR(imex_run.metrics.y_end_m, explicit_run.metrics.y_end_m, 1e-4);
  }
}

TEST(Imex, ActuatorLagIsTreatedImplicitly) {
  // A 0.1 ms brake actuator is as stiff as the wheel spins near the stop: an explicit
  // method needs steps below a third of a millisecond throughout, the IMEX method only
  // while the applied torque follows a new command.
  Scenario s = paper(kFL, ControllerType::Smc, Method::Dopri5);
  s.controller.actuator_time_constant_s = 1e-4;
  const RunResult explicit_run = simulate(s, {.record = false});
  s.numerics.method = Method::Ark3;
  const RunResult imex_run = simulate(s, {.record = false});
  EXPECT_LT(3 * imex_run.steps, explicit_run.steps);
  EXPECT_NEAR(imex_run.metrics.max_lateral_deviation_m,
              explicit_run.metrics.max_lateral_deviation_m, 1e-4);
}

TEST(Imex, ATooLongStepThatDefeatsTheLoadLoopIsRejected) {
  // Outputs once a second let the step grow until a trial stage reaches a state where
  // the load-transfer loop cannot converge: the step is rejected and retried shorter.
  for (Method m : {Method::Dopri5, Method::Auto, Method::Ark3}) {
    Scenario s = paper(kFL, ControllerType::None, m);
    s.simulation.output_interval_s = 1.0;
    const RunResult r = simulate(s, {.record = false});
    EXPECT_TRUE(r.metrics.stopped);
    EXPECT_NEAR(r.metrics.y_end_m, reference(s).y_end_m, 1e-4);
  }
}

TEST(Imex, AutoTakesExplicitStepsOnlyWhereTheyAreStable) {
  // At high speed the spins are mildly stiff and auto's accuracy-bound steps are
  // Dormand-Prince steps: it needs fewer evaluations than ark3 alone; near the stop it
  // switches to ark3 and is not bound by the stiffness (compare dopri5).
  for (ControllerType type : {ControllerType::None, ControllerType::Smc}) {
    Scenario s = paper(kFL, type, Method::Auto);
    const RunResult automatic = simulate(s, {.record = false});
    s.numerics.method = Method::Ark3;
    const RunResult ark3 = simulate(s, {.record = false});
    s.numerics.method = Method::Dopri5;
    const RunResult dopri5 = simulate(s, {.record = false});
    EXPECT_LT(automatic.steps, ark3.steps);
    EXPECT_LT(2 * automatic.steps, dopri5.steps);
    EXPECT_NEAR(automatic.metrics.y_end_m, ark3.metrics.y_end_m, 1e-4);
  }
}
