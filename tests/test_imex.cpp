// The IMEX integrators (ark3, ark4): their tableaus, their convergence, agreement with
// a reference solution, and the point of them: stable steps where the wheel spins are
// stiff.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "../src/integrator.hpp"
#include "blowout/simulator.hpp"

using namespace blowout;

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

template <int S>
using Mat = double[S][S];

// sum_i w_i v_i
template <int S>
double dot(const double (&w)[S], const std::vector<double>& v) {
  double s = 0.0;
  for (int i = 0; i < S; ++i) s += w[i] * v[i];
  return s;
}

template <int S>
std::vector<double> times(const Mat<S>& A, const std::vector<double>& v) {
  std::vector<double> out(S, 0.0);
  for (int i = 0; i < S; ++i)
    for (int j = 0; j < S; ++j) out[i] += A[i][j] * v[j];
  return out;
}

std::vector<double> power(const std::vector<double>& c, int k) {
  std::vector<double> out(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) out[i] = std::pow(c[i], k);
  return out;
}

std::vector<double> product(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> out(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) out[i] = a[i] * b[i];
  return out;
}

// The classical order conditions, up to order p, of the additive method with weights w:
// every tree with its nodes coloured explicit or implicit (the tableaus share c).
template <int S>
void expect_order(const integ::Tableau<S>& m, const double (&w)[S], int p, const char* what) {
  constexpr double kTol = 1e-10;  // the coefficients are rationals to about 13 digits
  const std::vector<double> c(m.c, m.c + S), one(S, 1.0);
  EXPECT_NEAR(dot(w, one), 1.0, kTol) << what;
  if (p >= 2) {
    EXPECT_NEAR(dot(w, c), 1.0 / 2, kTol) << what;
  }
  if (p >= 3) {
    EXPECT_NEAR(dot(w, power(c, 2)), 1.0 / 3, kTol) << what;
    for (const Mat<S>* A : {&m.AE, &m.AI}) EXPECT_NEAR(dot(w, times(*A, c)), 1.0 / 6, kTol) << what;
  }
  if (p >= 4) {
    EXPECT_NEAR(dot(w, power(c, 3)), 1.0 / 4, kTol) << what;
    for (const Mat<S>* A : {&m.AE, &m.AI}) {
      EXPECT_NEAR(dot(w, product(c, times(*A, c))), 1.0 / 8, kTol) << what;
      EXPECT_NEAR(dot(w, times(*A, power(c, 2))), 1.0 / 12, kTol) << what;
      for (const Mat<S>* B : {&m.AE, &m.AI})
        EXPECT_NEAR(dot(w, times(*A, times(*B, c))), 1.0 / 24, kTol) << what;
    }
  }
}

// The stability function of the implicit tableau, R(z) = 1 + z b^T (I - z A)^-1 1.
template <int S>
std::complex<double> stability(const integ::Tableau<S>& m, std::complex<double> z) {
  std::complex<double> k[S];  // (I - z A) k = 1, A lower triangular
  for (int i = 0; i < S; ++i) {
    std::complex<double> rhs = 1.0;
    for (int j = 0; j < i; ++j) rhs += z * m.AI[i][j] * k[j];
    k[i] = rhs / (1.0 - z * m.AI[i][i]);
  }
  std::complex<double> r = 1.0;
  for (int i = 0; i < S; ++i) r += z * m.b[i] * k[i];
  return r;
}

template <int S>
void expect_tableau(const integ::Tableau<S>& m) {
  for (int i = 0; i < S; ++i) {
    double se = 0.0, si = 0.0;
    for (int j = 0; j < S; ++j) {
      se += m.AE[i][j];
      si += m.AI[i][j];
      if (j >= i) {
        EXPECT_EQ(m.AE[i][j], 0.0) << "explicit tableau is strictly lower";
      }
      if (j > i) {
        EXPECT_EQ(m.AI[i][j], 0.0) << "implicit tableau is lower";
      }
    }
    EXPECT_NEAR(se, m.c[i], 1e-12) << i;
    EXPECT_NEAR(si, m.c[i], 1e-12) << i;
    if (i > 0) {
      EXPECT_EQ(m.AI[i][i], m.gamma) << i;
    }
    EXPECT_EQ(m.b[i], m.AI[S - 1][i]) << "stiffly accurate";
  }
  expect_order(m, m.b, m.order, "solution");
  expect_order(m, m.bhat, m.order - 1, "embedded");
  // L-stable: A-stable on the imaginary axis, and R(z) -> 0 as z -> -infinity.
  for (double y = 0.01; y < 1e4; y *= 1.5)
    EXPECT_LE(std::abs(stability(m, {0.0, y})), 1.0 + 1e-12) << y;
  EXPECT_LT(std::abs(stability(m, -1e8)), 1e-6);
}

Scenario paper(int wheel, ControllerType type, Method method) {
  Scenario s;
  s.blowout.wheel = wheel;
  s.controller.type = type;
  s.numerics.method = method;
  return s;
}

Metrics reference(Scenario s) {
  s.numerics.method = Method::Dopri5;
  s.numerics.rel_tol = s.numerics.abs_tol = 1e-12;
  return simulate(s, {.record = false}).metrics;
}

}  // namespace

TEST(ImexTableau, Dopri5SatisfiesTheOrderConditionsToFive) {
  const integ::ExplicitTableau& m = integ::kDopri5;
  constexpr int S = integ::ExplicitTableau::kStages;
  const std::vector<double> c(m.c, m.c + S), one(S, 1.0);
  const auto A = [&](const std::vector<double>& v) { return times<S>(m.A, v); };
  const auto check = [&](const double(&w)[S], int p, const char* what) {
    constexpr double kTol = 1e-14;
    for (int i = 0; i < S; ++i) {
      double sum = 0.0;
      for (int j = 0; j < S; ++j) sum += m.A[i][j];
      EXPECT_NEAR(sum, m.c[i], kTol) << i;
    }
    std::vector<std::pair<std::vector<double>, double>> trees = {{one, 1.0},
                                                                 {c, 1.0 / 2},
                                                                 {power(c, 2), 1.0 / 3},
                                                                 {A(c), 1.0 / 6},
                                                                 {power(c, 3), 1.0 / 4},
                                                                 {product(c, A(c)), 1.0 / 8},
                                                                 {A(power(c, 2)), 1.0 / 12},
                                                                 {A(A(c)), 1.0 / 24}};
    std::vector<std::pair<std::vector<double>, double>> five = {
        {power(c, 4), 1.0 / 5},
        {product(power(c, 2), A(c)), 1.0 / 10},
        {product(c, A(power(c, 2))), 1.0 / 15},
        {product(c, A(A(c))), 1.0 / 30},
        {product(A(c), A(c)), 1.0 / 20},
        {A(power(c, 3)), 1.0 / 20},
        {A(product(c, A(c))), 1.0 / 40},
        {A(A(power(c, 2))), 1.0 / 60},
        {A(A(A(c))), 1.0 / 120}};
    if (p >= 5) trees.insert(trees.end(), five.begin(), five.end());
    for (const auto& [v, value] : trees) EXPECT_NEAR(dot(w, v), value, kTol) << what;
  };
  check(m.b, 5, "solution");
  check(m.bhat, 4, "embedded");
  for (int j = 0; j < S; ++j) EXPECT_EQ(m.A[S - 1][j], m.b[j]) << "first same as last";
}

TEST(ImexTableau, Ark3SatisfiesItsOrderConditionsAndIsLStable) {
  expect_tableau(integ::kArk324);
}

TEST(ImexTableau, Ark4SatisfiesItsOrderConditionsAndIsLStable) {
  expect_tableau(integ::kArk436);
}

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

TEST(Imex, ErrorFallsWithTheToleranceAtTheMethodsOrder) {
  // The FL paper SMC case: the error of the final lateral position against the
  // converged solution falls with the tolerance, and is below it.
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
