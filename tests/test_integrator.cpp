// The integrator unit (src/integrator.hpp) on small ODEs that do not involve the car:
// the tableaus (order conditions, L-stability), the observed order of each method with
// fixed steps, accuracy against known solutions at a tolerance, a stiff problem, the
// auto switch, the stop witness, and the failures (NaN, a stage that throws, collapse).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "../src/integrator.hpp"

using namespace blowout;

namespace {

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

using integ::Method;

constexpr Method kAdaptive[] = {Method::Auto, Method::Ark3, Method::Ark4, Method::Dopri5};

const char* name(Method m) {
  switch (m) {
    case Method::Auto:
      return "auto";
    case Method::Ark3:
      return "ark3";
    case Method::Ark4:
      return "ark4";
    case Method::Dopri5:
      return "dopri5";
    case Method::Rk4:
      return "rk4";
  }
  return "?";
}

// Counts the evaluations, plain and with the Jacobian.
struct Counted {
  mutable long plain = 0, with_jacobian = 0;
};

// y' = -k y: the whole derivative is the stiff part.
struct Decay : integ::DenseStiffPart<1>, Counted {
  double k = 1.0;
  void operator()(const State& x, State& f, double) const {
    ++plain;
    f[0] = -k * x[0];
  }
  void operator()(const State& x, State& f, Jacobian& L, double) const {
    ++with_jacobian;
    f[0] = -k * x[0];
    L[0][0] = -k;
  }
};

// x'' = -w^2 x as (x, v); theta of the Jacobian is the stiff part (0: none, 1: all of it).
struct Oscillator : integ::DenseStiffPart<2>, Counted {
  double w = 2.0, theta = 0.0;
  static void f(const State& x, State& dxdt, double w) {
    dxdt[0] = x[1];
    dxdt[1] = -w * w * x[0];
  }
  void operator()(const State& x, State& dxdt, double) const {
    ++plain;
    f(x, dxdt, w);
  }
  void operator()(const State& x, State& dxdt, Jacobian& L, double) const {
    ++with_jacobian;
    f(x, dxdt, w);
    L = {{{0.0, theta}, {-theta * w * w, 0.0}}};
  }
  State exact(double t) const { return {std::cos(w * t), -w * std::sin(w * t)}; }
};

// y' = y^2 - (1 + sin t)^2 + cos t, nonlinear and non-autonomous: y = 1 + sin t from 1.
// The stiff part is theta times the Jacobian 2y at the step's start: the two halves of
// the additive methods couple.
struct Riccati : integ::DenseStiffPart<1>, Counted {
  double theta = 0.5;
  static double f(double y, double t) {
    const double s = 1.0 + std::sin(t);
    return y * y - s * s + std::cos(t);
  }
  void operator()(const State& x, State& dxdt, double t) const {
    ++plain;
    dxdt[0] = f(x[0], t);
  }
  void operator()(const State& x, State& dxdt, Jacobian& L, double t) const {
    ++with_jacobian;
    dxdt[0] = f(x[0], t);
    L[0][0] = theta * 2.0 * x[0];
  }
  static double exact(double t) { return 1.0 + std::sin(t); }
};

// Prothero-Robinson, y1' = lambda (y1 - phi) + phi', with phi the slow component y2,
// y2' = -y2: from (2, 1), y2 = exp(-t) and y1 = exp(-t) + exp(lambda t), a transient of a
// microsecond onto the slow solution. The stiff part is y1's row of the Jacobian
// (against itself and the slow component, as the car's spin rows are against the body
// velocities).
struct ProtheroRobinson : integ::DenseStiffPart<2>, Counted {
  double lambda = -1e6;
  void f(const State& x, State& dxdt) const {
    dxdt[0] = lambda * (x[0] - x[1]) - x[1];
    dxdt[1] = -x[1];
  }
  void operator()(const State& x, State& dxdt, double) const {
    ++plain;
    f(x, dxdt);
  }
  void operator()(const State& x, State& dxdt, Jacobian& L, double) const {
    ++with_jacobian;
    f(x, dxdt);
    L = {{{lambda, -lambda - 1.0}, {0.0, 0.0}}};
  }
  State exact(double t) const { return {std::exp(-t) + std::exp(lambda * t), std::exp(-t)}; }
};

// y' = -y, defined only near its solution exp(-t): further off, a NaN (or, with throws,
// a SimulationError, as from the car's load loop). Long steps have stages that are off.
struct Fragile : integ::DenseStiffPart<1>, Counted {
  bool throws = false;
  double reach = 1e-4;
  void check(const State& x, State& dxdt, double t) const {
    dxdt[0] = -x[0];
    if (std::abs(x[0] - std::exp(-t)) > reach) {
      if (throws) throw SimulationError("off the solution");
      dxdt[0] = std::numeric_limits<double>::quiet_NaN();
    }
  }
  void operator()(const State& x, State& dxdt, double t) const {
    ++plain;
    check(x, dxdt, t);
  }
  void operator()(const State& x, State& dxdt, Jacobian& L, double t) const {
    ++with_jacobian;
    check(x, dxdt, t);
    L[0][0] = -1.0;
  }
};

// Never stops.
constexpr auto kNoStop = [](const auto&) { return 1.0; };

integ::Settings settings(Method m, double tol) {
  integ::Settings s;
  s.method = m;
  s.rel_tol = s.abs_tol = tol;
  return s;
}

// Integrates sys from (x0, 0) to T in one call of advance; returns the final state.
template <class Sys>
typename Sys::State run(const Sys& sys, integ::Integrator<Sys>& integ, typename Sys::State x,
                        double T) {
  typename Sys::State f;
  typename Sys::Jacobian L;
  double t = 0.0;
  sys(x, f, L, t);
  EXPECT_FALSE(integ.advance(sys, x, f, L, t, T, kNoStop));
  EXPECT_EQ(t, T);
  return x;
}

// The error at T of n fixed steps of one method (single steps, no control).
template <class Sys>
double fixed_step_error(const Sys& sys, Method m, typename Sys::State x, double T, int n,
                        double exact) {
  const double h = T / n;
  for (int k = 0; k < n; ++k) {
    const double t = k * h;
    typename Sys::State f, xn, fn;
    typename Sys::Jacobian L;
    sys(x, f, L, t);
    switch (m) {
      case Method::Ark3:
        integ::ark_step(integ::kArk324, sys, x, f, L, t, h, xn, nullptr);
        break;
      case Method::Ark4:
        integ::ark_step(integ::kArk436, sys, x, f, L, t, h, xn, nullptr);
        break;
      case Method::Dopri5:
        integ::dopri5_step(sys, x, f, t, h, xn, fn, nullptr, nullptr);
        break;
      default:
        integ::rk4_step(sys, x, f, t, h, xn);
        break;
    }
    x = xn;
  }
  return std::abs(x[0] - exact);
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

TEST(Integrator, DenseSolverSolvesTheShiftedSystem) {
  using Part = integ::DenseStiffPart<3>;
  const Part::Jacobian L = {{{-4.0, 1.0, 0.5}, {2.0, -30.0, 1.0}, {0.0, 7.0, 0.2}}};
  const Part::State z = {0.3, -1.2, 2.5};
  // b = (I - hg L) z, solved back.
  const double hg = 0.7;
  Part::State b = z;
  Part::add_scaled(b, -hg, Part::multiply(L, z));
  Part::Solver(L, hg)(b);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(b[i], z[i], 1e-14) << i;
  EXPECT_EQ(Part::stiffness(L), 33.0);
}

TEST(Integrator, ObservedOrderWithFixedSteps) {
  // Halving h divides the error by about 2^p: on a nonlinear, non-autonomous problem, with
  // the stiff part none, half or all of its Jacobian (the additive methods' two tableaus
  // coupled).
  struct Case {
    Method method;
    int order;
  };
  for (const Case c : {Case{Method::Ark3, 3}, Case{Method::Ark4, 4}, Case{Method::Dopri5, 5},
                       Case{Method::Rk4, 4}})
    for (double theta : {0.0, 0.5, 1.0}) {
      Riccati sys;
      sys.theta = theta;
      constexpr double T = 1.0;
      const double e1 = fixed_step_error(sys, c.method, {1.0}, T, 10, Riccati::exact(T));
      const double e2 = fixed_step_error(sys, c.method, {1.0}, T, 20, Riccati::exact(T));
      const double e3 = fixed_step_error(sys, c.method, {1.0}, T, 40, Riccati::exact(T));
      for (double ratio : {e1 / e2, e2 / e3}) {
        const double p = std::log2(ratio);
        EXPECT_GT(p, c.order - 0.4) << name(c.method) << " theta " << theta;
        EXPECT_LT(p, c.order + 0.6) << name(c.method) << " theta " << theta;
      }
    }
}

TEST(Integrator, DecayWithinTheTolerance) {
  for (Method m : kAdaptive)
    for (double tol : {1e-5, 1e-8, 1e-11}) {
      const Decay sys;
      integ::Integrator<Decay> integ(settings(m, tol));
      const double y = run(sys, integ, {1.0}, 5.0)[0];
      EXPECT_LT(std::abs(y - std::exp(-5.0)), 10 * tol) << name(m) << " tol " << tol;
      EXPECT_GT(integ.stats().steps, 1) << name(m);
    }
  // rk4: the error of a fixed step.
  const Decay sys;
  integ::Settings s = settings(Method::Rk4, 0.0);
  s.fixed_step = 1e-2;
  integ::Integrator<Decay> integ(s);
  EXPECT_LT(std::abs(run(sys, integ, {1.0}, 5.0)[0] - std::exp(-5.0)), 1e-9);
  EXPECT_EQ(integ.stats().steps, 500);
}

TEST(Integrator, OscillatorWithinTheTolerance) {
  // Ten periods; the global error of an adaptive method grows with the time, about
  // proportional to the tolerance.
  constexpr double T = 10 * std::numbers::pi;
  for (double theta : {0.0, 1.0})
    for (Method m : kAdaptive) {
      double prev = 1.0;
      for (double tol : {1e-6, 1e-8, 1e-10}) {
        Oscillator sys;
        sys.theta = theta;
        integ::Integrator<Oscillator> integ(settings(m, tol));
        const auto x = run(sys, integ, {1.0, 0.0}, T);
        const double err = std::hypot(x[0] - sys.exact(T)[0], x[1] - sys.exact(T)[1]);
        EXPECT_LT(err, 300 * tol) << name(m) << " theta " << theta << " tol " << tol;
        EXPECT_LT(err, prev) << name(m) << " theta " << theta << " tol " << tol;
        prev = err;
      }
    }
}

TEST(Integrator, StiffProblemTakesFewStepsWithTheStiffPartImplicit) {
  // lambda = -1e6: Dormand-Prince is stable only for h < 3.3e-6, the IMEX methods with
  // lambda in L are not bound by it. Over 1 s at 1e-6, ark3 and ark4 take a few hundred
  // steps and stay accurate; dopri5 takes hundreds of thousands; auto switches to ark3.
  // (From (2, 1): the transient is damped, not followed.)
  constexpr double T = 1.0, tol = 1e-6;
  long ark3_steps = 0;
  for (Method m : {Method::Ark3, Method::Ark4, Method::Auto, Method::Dopri5}) {
    const ProtheroRobinson sys;
    integ::Integrator<ProtheroRobinson> integ(settings(m, tol));
    const auto x = run(sys, integ, {2.0, 1.0}, T);
    const auto exact = sys.exact(T);
    EXPECT_LT(std::abs(x[0] - exact[0]), 10 * tol) << name(m);
    EXPECT_LT(std::abs(x[1] - exact[1]), 10 * tol) << name(m);
    const long steps = integ.stats().steps;
    if (m == Method::Ark3) ark3_steps = steps;
    if (m == Method::Dopri5) {
      EXPECT_GT(steps, 200'000);
    } else {
      EXPECT_LT(steps, 500) << name(m);
    }
    if (m == Method::Auto) {  // Dormand-Prince only in the transient, where h is short
      EXPECT_LE(steps, ark3_steps);
    }
  }
}

TEST(Integrator, AutoTakesExplicitStepsOnTheNonStiffProblem) {
  // The oscillator with its Jacobian as the stiff part (|lambda| <= 4): auto's steps are
  // Dormand-Prince steps, as many as dopri5 takes (6 evaluations, 1 with the Jacobian)
  // but for the last, clipped one; ark3 takes more, 4 evaluations each.
  constexpr double T = 10.0, tol = 1e-8;
  Oscillator sys;
  sys.theta = 1.0;
  integ::Integrator<Oscillator> automatic(settings(Method::Auto, tol));
  run(sys, automatic, {1.0, 0.0}, T);
  const long plain = sys.plain, with_jacobian = sys.with_jacobian;
  integ::Integrator<Oscillator> dopri5(settings(Method::Dopri5, tol));
  run(sys, dopri5, {1.0, 0.0}, T);
  integ::Integrator<Oscillator> ark3(settings(Method::Ark3, tol));
  run(sys, ark3, {1.0, 0.0}, T);
  const long steps = automatic.stats().steps;
  EXPECT_GE(steps, dopri5.stats().steps);  // the clipped last step may be retried
  EXPECT_LE(steps, dopri5.stats().steps + 5);
  EXPECT_LT(2 * steps, ark3.stats().steps);
  // Every step but the clipped last is explicit: 5 plain evaluations and one with the
  // Jacobian (the last stage) each; an ark3 step has 3 and 1.
  EXPECT_GE(plain, 5 * (steps - 1));
  EXPECT_GT(plain, 4.5 * with_jacobian);
}

TEST(Integrator, WitnessLocatesTheCrossing) {
  // cos(2t) falls through 0.3 at acos(0.3) / 2: located to 1e-10 by every method, the
  // state there on the witness' zero; the integration stops there, before t_next.
  const double t_cross = std::acos(0.3) / 2;
  for (Method m : {Method::Auto, Method::Ark3, Method::Ark4, Method::Dopri5, Method::Rk4})
    for (double theta : {0.0, 1.0}) {
      Oscillator sys;
      sys.theta = theta;
      integ::Settings s = settings(m, 1e-12);
      s.fixed_step = 1e-3;
      integ::Integrator<Oscillator> integ(s);
      Oscillator::State x{1.0, 0.0}, f;
      Oscillator::Jacobian L;
      double t = 0.0;
      sys(x, f, L, t);
      const auto witness = [](const Oscillator::State& y) { return y[0] - 0.3; };
      // Two intervals: the crossing is in the second.
      ASSERT_FALSE(integ.advance(sys, x, f, L, t, 0.5, witness)) << name(m);
      ASSERT_TRUE(integ.advance(sys, x, f, L, t, 2.0, witness)) << name(m);
      EXPECT_NEAR(t, t_cross, 1e-10) << name(m) << " theta " << theta;
      EXPECT_NEAR(x[0], 0.3, 1e-11) << name(m);
      // f is the derivative there.
      Oscillator::State fx;
      Oscillator::f(x, fx, sys.w);
      EXPECT_EQ(f, fx) << name(m);
    }
}

TEST(Integrator, AWitnessAtOrPastItsZeroAtTheStartStopsThere) {
  // y' = -y from y = 1 at t = 0.25: the witnesses y - 2 (past its zero) and y - 1 (on it)
  // stop the integration where it starts, before any step; the state and its derivative
  // are those of the start. (The zero search would extrapolate y - 2 back to
  // t = 0.25 - ln 2 from a step that has no zero in it.)
  for (Method m : {Method::Auto, Method::Ark3, Method::Ark4, Method::Dopri5, Method::Rk4})
    for (double level : {2.0, 1.0}) {
      const Decay sys;
      integ::Integrator<Decay> integ(settings(m, 1e-8));
      Decay::State x{1.0}, f;
      Decay::Jacobian L;
      double t = 0.25;
      sys(x, f, L, t);
      const auto witness = [level](const Decay::State& y) { return y[0] - level; };
      EXPECT_TRUE(integ.advance(sys, x, f, L, t, 1.0, witness)) << name(m) << " " << level;
      EXPECT_EQ(t, 0.25) << name(m) << " " << level;
      EXPECT_EQ(x[0], 1.0) << name(m) << " " << level;
      EXPECT_EQ(f[0], -1.0) << name(m) << " " << level;
      EXPECT_EQ(integ.stats().steps, 0) << name(m) << " " << level;
    }
}

TEST(Integrator, ErrorNormIsTheLargestWeightedComponentAndNaNWins) {
  const integ::StepController c(1e-3, 1e-6);
  using V = std::array<double, 3>;
  const V x{1.0, -2.0, 0.0}, xn{1.5, -1.0, 0.0};
  EXPECT_DOUBLE_EQ(c.error_norm(V{1e-4, 0.0, 0.0}, x, xn), 1e-4 / (1e-6 + 1.5e-3));
  EXPECT_DOUBLE_EQ(c.error_norm(V{1e-4, 1e-4, 1e-8}, x, xn), 1e-4 / (1e-6 + 1.5e-3));
  EXPECT_DOUBLE_EQ(c.error_norm(V{0.0, 0.0, 1e-5}, x, xn), 10.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(c.error_norm(V{nan, 1.0, 0.0}, x, xn)));
  EXPECT_TRUE(std::isnan(c.error_norm(V{0.0, 1.0, nan}, x, xn)));
  // A rejection after a NaN error shrinks the step by the largest factor.
  integ::StepController d(1e-3, 1e-6);
  EXPECT_EQ(d.rejected(1e-2, nan, 3), 2e-3);
  EXPECT_EQ(d.rejected(1e-2, std::numeric_limits<double>::infinity(), 3), 2e-3);
}

TEST(Integrator, NaNStagesAndThrowingStagesRejectTheStep) {
  // Long steps have stages off the solution, where the system gives NaN or throws: the
  // steps are rejected and retried shorter, and the result is accurate.
  for (bool throws : {false, true})
    for (Method m : kAdaptive) {
      Fragile sys;
      sys.throws = throws;
      integ::Integrator<Fragile> integ(settings(m, 1e-3));
      const double y = run(sys, integ, {1.0}, 3.0)[0];
      EXPECT_GT(integ.stats().rejected, 0) << name(m) << (throws ? " throws" : " NaN");
      EXPECT_NEAR(y, std::exp(-3.0), 1e-4) << name(m);
    }
}

TEST(Integrator, AStageThatAlwaysThrowsFailsAtTheShortestStep) {
  Fragile sys;
  sys.throws = true;
  sys.reach = -1.0;  // nowhere
  integ::Integrator<Fragile> integ(settings(Method::Auto, 1e-6));
  Fragile::State x{1.0}, f{-1.0};
  Fragile::Jacobian L{{{-1.0}}};
  double t = 0.0;
  try {
    integ.advance(sys, x, f, L, t, 1.0, kNoStop);
    FAIL() << "expected a SimulationError";
  } catch (const SimulationError& e) {
    EXPECT_EQ(std::string(e.what()), "off the solution");  // the stage's own error
  }
  EXPECT_EQ(integ.stats().rejected, 13);  // 1e-3 s shrunk by 5 each time below 1e-12 s
}

// The message of the SimulationError that integrating sys from t0 to t1 with s ends in
// ("" when it ends well).
std::string failure_of(const Decay& sys, const integ::Settings& s, double t0, double t1) {
  integ::Integrator<Decay> integ(s);
  Decay::State x{1.0}, f;
  Decay::Jacobian L;
  double t = t0;
  sys(x, f, L, t);
  try {
    integ.advance(sys, x, f, L, t, t1, kNoStop);
  } catch (const SimulationError& e) {
    return e.what();
  }
  return "";
}

TEST(Integrator, TooManyStepsAreReportedWithTheTimeAndTheBound) {
  // Fixed steps of 0.01 s from 0 to 1 are 100: a bound of 40 stops the 41st.
  integ::Settings rk4 = settings(Method::Rk4, 0.0);
  rk4.fixed_step = 0.01;
  rk4.max_steps = 40;
  EXPECT_EQ(failure_of(Decay{}, rk4, 0.0, 1.0),
            "numerical failure at t = 0.4 s: more than 40 steps");
  integ::Settings dopri5 = settings(Method::Dopri5, 1e-14);  // hundreds of steps
  dopri5.max_steps = 40;
  const std::string what = failure_of(Decay{}, dopri5, 0.0, 1.0);
  ASSERT_GT(what.size(), 22u);
  EXPECT_EQ(what.substr(what.size() - 22), " s: more than 40 steps") << what;
  // The hint on what to change ends the message.
  rk4.failure_hint = " (a hint)";
  EXPECT_EQ(failure_of(Decay{}, rk4, 0.0, 1.0),
            "numerical failure at t = 0.4 s: more than 40 steps (a hint)");
}

TEST(Integrator, StepCollapseIsReportedWithTheTime) {
  integ::Settings s = settings(Method::Ark3, 1e-300);  // an accuracy no step can meet
  s.failure_hint = " (a hint)";
  EXPECT_EQ(failure_of(Decay{}, s, 0.25, 1.0),
            "numerical failure at t = 0.25 s: the step size collapsed below 1e-12 s (a hint)");
}

TEST(Integrator, NonFiniteStateIsReportedWithItsName) {
  // y' = -k y with rk4 far beyond its stability: the state overflows.
  Decay sys;
  sys.k = 1e3;
  integ::Settings s = settings(Method::Rk4, 0.0);
  s.fixed_step = 0.1;
  s.failure_hint = " (a hint)";
  const std::string what = failure_of(sys, s, 0.0, 1000.0);
  EXPECT_NE(what.find("s: state x[0] became "), std::string::npos) << what;
  EXPECT_TRUE(what.ends_with(" (a hint)")) << what;
}
