#pragma once
// The integrator unit: explicit, IMEX and fixed-step Runge-Kutta methods for a small
// system x' = f(x, t) with a stiff part L (part of the Jacobian) known analytically, one
// step-size controller and one error norm for every adaptive method, and a stop event
// given as a witness function. It knows nothing of the car: src/car_system.hpp makes the
// vehicle one System, tests/test_integrator.cpp small ODEs others.
//
// Methods (docs/model.md, "Time stepping"):
// - ark3, ark4: the additive Runge-Kutta IMEX methods ARK3(2)4L[2]SA and ARK4(3)6L[2]SA of
//   Kennedy and Carpenter (Appl. Numer. Math. 44, 2003, 139-181): four and six stages,
//   order 3 and 4 with embedded estimates of order 2 and 3; the implicit parts are
//   L-stable, stiffly accurate ESDIRKs with an explicit first stage. The split is
//   f(x) = [f(x) - L (x - x_n)] + L (x - x_n), L the stiff part of the Jacobian at the
//   step's start: the first term explicit, the second (linear) implicit, so every stage
//   needs one evaluation of f and one solve with (I - h gamma L); no Newton iteration.
//   The split is exact for any L and the order does not depend on it, but the error
//   does: what L leaves out of the stiff rows (their change within a step, with time)
//   is integrated explicitly, with an error that grows with the stiffness. Both
//   tableaus share the weights b (the last row of the implicit one).
// - dopri5: the explicit Dormand-Prince 5(4) pair (J. Comput. Appl. Math. 6, 1980, 19-26).
// - auto: per step, Dormand-Prince where the step is shorter than what is left of the
//   interval (accuracy-bound) and |h lambda| <= 2 for the largest stiff rate lambda, ARK3
//   otherwise.
// - rk4: the classical fourth-order method with a fixed step.
#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>

#include "blowout/errors.hpp"

namespace blowout::integ {

// ---------------------------------------------------------------------------------------
// The system

template <class T>
struct IsDoubleArray : std::false_type {};
template <std::size_t N>
struct IsDoubleArray<std::array<double, N>> : std::true_type {};

// What an integrator needs of a system:
// - State: std::array<double, N>;
// - Jacobian: the stiff part L of the Jacobian, in whatever form the system keeps it, and
//   Product, L z in whatever form it keeps that (the car: only its stiff rows);
// - sys(x, dxdt, t): the derivative; sys(x, dxdt, L, t): the derivative and L at (x, t);
// - multiply(L, z) -> Product; add_scaled(z, d, p): z += d p;
// - Solver(L, hg), solve(b): solves (I - hg L) z = b in place;
// - stiffness(L): the largest stiff rate |lambda| (a bound will do), 1 / time unit.
// Optional: checkpoint() and restore(c), the system's own memory across evaluations (the
// car: the warm start of its load loop), restored when a step is rejected after one of
// its stages threw SimulationError; component_name(i), for the error messages;
// decay_rate(L), the largest decay rate -lambda of L's real eigenvalues (0 when none is
// negative; without it, stiffness(L)), for rk4's stability check.
template <class S>
concept System = IsDoubleArray<typename S::State>::value &&
    requires(const S& sys, const typename S::State& x, typename S::State& z,
             typename S::Jacobian& L, const typename S::Jacobian& cL, const typename S::Product& p,
             const typename S::Solver& solve, double t) {
  sys(x, z, t);
  sys(x, z, L, t);
  { S::multiply(cL, x) } -> std::same_as<typename S::Product>;
  S::add_scaled(z, t, p);
  { S::stiffness(cL) } -> std::convertible_to<double>;
  requires std::constructible_from<typename S::Solver, const typename S::Jacobian&, double>;
  solve(z);
};

// A dense N x N stiff part, for small systems (the tests): a system derives from it and
// adds its f. The solver factorises (I - hg L) once (partial pivoting), per step.
template <std::size_t N>
struct DenseStiffPart {
  using State = std::array<double, N>;
  using Jacobian = std::array<std::array<double, N>, N>;
  using Product = State;

  static Product multiply(const Jacobian& L, const State& z) {
    Product v{};
    for (std::size_t i = 0; i < N; ++i)
      for (std::size_t j = 0; j < N; ++j) v[i] += L[i][j] * z[j];
    return v;
  }
  static void add_scaled(State& z, double d, const Product& p) {
    for (std::size_t i = 0; i < N; ++i) z[i] += d * p[i];
  }
  // The largest row sum of |L|, a bound of its spectral radius.
  static double stiffness(const Jacobian& L) {
    double s = 0.0;
    for (const auto& row : L) {
      double r = 0.0;
      for (double v : row) r += std::abs(v);
      s = std::max(s, r);
    }
    return s;
  }
  class Solver {
   public:
    Solver(const Jacobian& L, double hg) {
      for (std::size_t i = 0; i < N; ++i)
        for (std::size_t j = 0; j < N; ++j) lu_[i][j] = (i == j ? 1.0 : 0.0) - hg * L[i][j];
      for (std::size_t k = 0; k < N; ++k) {
        std::size_t p = k;
        for (std::size_t i = k + 1; i < N; ++i)
          if (std::abs(lu_[i][k]) > std::abs(lu_[p][k])) p = i;
        perm_[k] = p;
        std::swap(lu_[k], lu_[p]);
        for (std::size_t i = k + 1; i < N; ++i) {
          lu_[i][k] /= lu_[k][k];
          for (std::size_t j = k + 1; j < N; ++j) lu_[i][j] -= lu_[i][k] * lu_[k][j];
        }
      }
    }
    void operator()(State& b) const {
      for (std::size_t k = 0; k < N; ++k) {
        std::swap(b[k], b[perm_[k]]);
        for (std::size_t i = k + 1; i < N; ++i) b[i] -= lu_[i][k] * b[k];
      }
      for (std::size_t k = N; k-- > 0;) {
        for (std::size_t j = k + 1; j < N; ++j) b[k] -= lu_[k][j] * b[j];
        b[k] /= lu_[k][k];
      }
    }

   private:
    Jacobian lu_;
    std::array<std::size_t, N> perm_;
  };
};

// ---------------------------------------------------------------------------------------
// The tableaus

// An IMEX method: explicit and implicit tableaus sharing the stage times c and the
// weights b (the last row of the implicit one), the embedded weights bhat, and gamma.
template <int S>
struct Tableau {
  static constexpr int kStages = S;
  double AE[S][S];
  double AI[S][S];
  double c[S];
  double b[S];
  double bhat[S];
  double gamma;
  int order;  // of the solution; the estimate is of order - 1
};

// ARK4(3)6L[2]SA.
inline constexpr Tableau<6> kArk436{
    .AE = {{0, 0, 0, 0, 0, 0},
           {1. / 2, 0, 0, 0, 0, 0},
           {13861. / 62500., 6889. / 62500., 0, 0, 0, 0},
           {-116923316275. / 2393684061468., -2731218467317. / 15368042101831.,
            9408046702089. / 11113171139209., 0, 0, 0},
           {-451086348788. / 2902428689909., -2682348792572. / 7519795681897.,
            12662868775082. / 11960479115383., 3355817975965. / 11060851509271., 0, 0},
           {647845179188. / 3216320057751., 73281519250. / 8382639484533.,
            552539513391. / 3454668386233., 3354512671639. / 8306763924573., 4040. / 17871., 0}},
    .AI = {{0, 0, 0, 0, 0, 0},
           {1. / 4, 1. / 4, 0, 0, 0, 0},
           {8611. / 62500., -1743. / 31250., 1. / 4, 0, 0, 0},
           {5012029. / 34652500., -654441. / 2922500., 174375. / 388108., 1. / 4, 0, 0},
           {15267082809. / 155376265600., -71443401. / 120774400., 730878875. / 902184768.,
            2285395. / 8070912., 1. / 4, 0},
           {82889. / 524892., 0, 15625. / 83664., 69875. / 102672., -2260. / 8211., 1. / 4}},
    .c = {0, 1. / 2, 83. / 250., 31. / 50., 17. / 20., 1},
    .b = {82889. / 524892., 0, 15625. / 83664., 69875. / 102672., -2260. / 8211., 1. / 4},
    .bhat = {4586570599. / 29645900160., 0, 178811875. / 945068544., 814220225. / 1159782912.,
             -3700637. / 11593932., 61727. / 225920.},
    .gamma = 1. / 4,
    .order = 4};

// ARK3(2)4L[2]SA.
inline constexpr double kG3 = 1767732205903. / 4055673282236.;
inline constexpr Tableau<4> kArk324{
    .AE = {{0, 0, 0, 0},
           {1767732205903. / 2027836641118., 0, 0, 0},
           {5535828885825. / 10492691773637., 788022342437. / 10882634858940., 0, 0},
           {6485989280629. / 16251701735622., -4246266847089. / 9704473918619.,
            10755448449292. / 10357097424841., 0}},
    .AI = {{0, 0, 0, 0},
           {kG3, kG3, 0, 0},
           {2746238789719. / 10658868560708., -640167445237. / 6845629431997., kG3, 0},
           {1471266399579. / 7840856788654., -4482444167858. / 7529755066697.,
            11266239266428. / 11593286722821., kG3}},
    .c = {0, 2 * kG3, 3. / 5., 1},
    .b = {1471266399579. / 7840856788654., -4482444167858. / 7529755066697.,
          11266239266428. / 11593286722821., kG3},
    .bhat = {2756255671327. / 12835298489170., -10771552573575. / 22201958757719.,
             9247589265047. / 10645013368117., 2193209047091. / 5459859503100.},
    .gamma = kG3,
    .order = 3};

// An explicit pair.
struct ExplicitTableau {
  static constexpr int kStages = 7;
  double A[7][7];
  double c[7];
  double b[7];
  double bhat[7];
  int order;
};

// Dormand-Prince 5(4): seven stages, the last at the new state (first same as last),
// order 5 with an embedded order-4 estimate.
inline constexpr ExplicitTableau kDopri5{
    .A = {{0, 0, 0, 0, 0, 0, 0},
          {1. / 5, 0, 0, 0, 0, 0, 0},
          {3. / 40, 9. / 40, 0, 0, 0, 0, 0},
          {44. / 45, -56. / 15, 32. / 9, 0, 0, 0, 0},
          {19372. / 6561, -25360. / 2187, 64448. / 6561, -212. / 729, 0, 0, 0},
          {9017. / 3168, -355. / 33, 46732. / 5247, 49. / 176, -5103. / 18656, 0, 0},
          {35. / 384, 0, 500. / 1113, 125. / 192, -2187. / 6784, 11. / 84, 0}},
    .c = {0, 1. / 5, 3. / 10, 4. / 5, 8. / 9, 1, 1},
    .b = {35. / 384, 0, 500. / 1113, 125. / 192, -2187. / 6784, 11. / 84, 0},
    .bhat = {5179. / 57600, 0, 7571. / 16695, 393. / 640, -92097. / 339200, 187. / 2100, 1. / 40},
    .order = 5};

// ---------------------------------------------------------------------------------------
// Single steps

// One IMEX step of size h from (x, t) with the method m, where f0 = f(x, t) and L is the
// stiff part of the Jacobian there. Writes the solution to xn and, when err is not null,
// its difference to the embedded solution.
template <int S, System Sys>
void ark_step(const Tableau<S>& m, const Sys& sys, const typename Sys::State& x,
              const typename Sys::State& f0, const typename Sys::Jacobian& L, double t, double h,
              typename Sys::State& xn, typename Sys::State* err) {
  using State = typename Sys::State;
  constexpr std::size_t N = std::tuple_size_v<State>;
  State F[S];                   // f at each stage
  typename Sys::Product LZ[S];  // L times each stage's increment (LZ[0] is not used)
  F[0] = f0;
  const typename Sys::Solver solve(L, h * m.gamma);
  for (int s = 1; s < S; ++s) {
    // (I - h gamma L) Z_s = h sum_j (aE_sj f_j + (aI_sj - aE_sj) L Z_j), X_s = x + Z_s.
    State z;
    const double a0 = h * m.AE[s][0];
    for (std::size_t n = 0; n < N; ++n) z[n] = a0 * F[0][n];
    for (int j = 1; j < s; ++j) {
      const double a = h * m.AE[s][j];
      for (std::size_t n = 0; n < N; ++n) z[n] += a * F[j][n];
    }
    for (int j = 1; j < s; ++j) Sys::add_scaled(z, h * (m.AI[s][j] - m.AE[s][j]), LZ[j]);
    solve(z);
    LZ[s] = Sys::multiply(L, z);
    for (std::size_t n = 0; n < N; ++n) z[n] += x[n];
    sys(z, F[s], t + m.c[s] * h);
  }
  xn = x;
  for (int j = 0; j < S; ++j) {
    const double b = h * m.b[j];
    for (std::size_t n = 0; n < N; ++n) xn[n] += b * F[j][n];
  }
  if (err) {
    err->fill(0.0);
    for (int j = 0; j < S; ++j) {
      const double e = h * (m.b[j] - m.bhat[j]);
      for (std::size_t n = 0; n < N; ++n) (*err)[n] += e * F[j][n];
    }
  }
}

// One Dormand-Prince step of size h from (x, t), f0 = f(x, t). The last stage is the
// derivative at the new state xn, returned in fn; with Ln not null, the stiff part of
// the Jacobian there too (ready for an IMEX step next). err (when not null): the
// difference to the embedded solution.
template <System Sys>
void dopri5_step(const Sys& sys, const typename Sys::State& x, const typename Sys::State& f0,
                 double t, double h, typename Sys::State& xn, typename Sys::State& fn,
                 typename Sys::Jacobian* Ln, typename Sys::State* err) {
  using State = typename Sys::State;
  constexpr std::size_t N = std::tuple_size_v<State>;
  const ExplicitTableau& m = kDopri5;
  State F[7];
  F[0] = f0;
  for (int s = 1; s < 6; ++s) {
    State z = x;
    for (int j = 0; j < s; ++j) {
      const double a = h * m.A[s][j];
      for (std::size_t n = 0; n < N; ++n) z[n] += a * F[j][n];
    }
    sys(z, F[s], t + m.c[s] * h);
  }
  xn = x;
  for (int j = 0; j < 6; ++j) {
    const double b = h * m.b[j];
    for (std::size_t n = 0; n < N; ++n) xn[n] += b * F[j][n];
  }
  if (Ln)
    sys(xn, fn, *Ln, t + h);
  else
    sys(xn, fn, t + h);
  if (err) {
    F[6] = fn;
    err->fill(0.0);
    for (int j = 0; j < 7; ++j) {
      const double e = h * (m.b[j] - m.bhat[j]);
      for (std::size_t n = 0; n < N; ++n) (*err)[n] += e * F[j][n];
    }
  }
}

// One classical Runge-Kutta step of size h from (x, t), f0 = f(x, t).
template <System Sys>
void rk4_step(const Sys& sys, const typename Sys::State& x, const typename Sys::State& f0, double t,
              double h, typename Sys::State& xn) {
  using State = typename Sys::State;
  constexpr std::size_t N = std::tuple_size_v<State>;
  State k2, k3, k4, z;
  for (std::size_t n = 0; n < N; ++n) z[n] = x[n] + 0.5 * h * f0[n];
  sys(z, k2, t + 0.5 * h);
  for (std::size_t n = 0; n < N; ++n) z[n] = x[n] + 0.5 * h * k2[n];
  sys(z, k3, t + 0.5 * h);
  for (std::size_t n = 0; n < N; ++n) z[n] = x[n] + h * k3[n];
  sys(z, k4, t + h);
  const double h6 = h / 6, h3 = h / 3;
  for (std::size_t n = 0; n < N; ++n)
    xn[n] = x[n] + h6 * f0[n] + h3 * k2[n] + h3 * k3[n] + h6 * k4[n];
}

// ---------------------------------------------------------------------------------------
// Step-size control

inline constexpr double kMinStep = 1e-12;  // a step below this is a collapse

// The one error norm and step-size controller of every adaptive method.
class StepController {
 public:
  StepController(double rel_tol, double abs_tol) : rel_tol_(rel_tol), abs_tol_(abs_tol) {}

  // The weighted error of a step: the largest component of err over
  // abs_tol + rel_tol * max(|x|, |xn|). NaN when a component is NaN (the step is rejected).
  template <std::size_t N>
  double error_norm(const std::array<double, N>& err, const std::array<double, N>& x,
                    const std::array<double, N>& xn) const {
    std::array<double, N> q;  // the ratios first (the divisions are independent), then the max
    for (std::size_t n = 0; n < N; ++n)
      q[n] = std::abs(err[n]) / (abs_tol_ + rel_tol_ * std::max(std::abs(x[n]), std::abs(xn[n])));
    double e = 0.0;
    for (double v : q) {
      if (v > e) e = v;
      if (std::isnan(v)) return v;
    }
    return e;
  }

  // The step h with the error e (of order h^order) was rejected: the next try.
  double rejected(double h, double e, int order) {
    rejected_ = true;
    if (std::isnan(e)) return 0.2 * h;
    return h * std::clamp(0.9 * std::pow(e, -1.0 / order), 0.2, 0.9);
  }

  // The step h with the error e <= 1 was accepted: the next step (Gustafsson's PI
  // control, exponents 0.7 / order and 0.4 / order; no growth right after a rejection).
  double accepted(double h, double e, int order) {
    const double log_e = std::log(std::max(e, 1e-4));
    double fac = std::clamp(0.9 * std::exp((-0.7 * log_e + 0.4 * log_prev_err_) / order), 0.2, 5.0);
    if (rejected_) fac = std::min(fac, 1.0);
    rejected_ = false;
    log_prev_err_ = log_e;
    return h * fac;
  }

 private:
  double rel_tol_, abs_tol_;
  double log_prev_err_ = std::log(1e-4);  // log of the last accepted step's error
  bool rejected_ = false;                 // the last attempt was rejected
};

// ---------------------------------------------------------------------------------------
// The integrator

enum class Method { Auto, Ark3, Ark4, Dopri5, Rk4 };

struct Settings {
  Method method = Method::Auto;
  double rel_tol = 2e-5;         // adaptive methods
  double abs_tol = 1e-6;         // adaptive methods
  double fixed_step = 1e-4;      // rk4
  double first_step = 1e-3;      // the first try of an adaptive method
  long max_steps = 100'000'000;  // accepted steps of one integrator (the car's: limits.hpp)
  std::string failure_hint;      // appended to every failure's message: what to change
};

struct Stats {
  long steps = 0;     // accepted steps
  long rejected = 0;  // rejected steps (adaptive methods)
  // rk4: the largest decay rate of L at a step's start (1 / time unit), and the largest
  // h times that rate at a step (stable while <= kRk4Stability).
  double rk4_rate = 0.0;
  double rk4_h_rate = 0.0;
};

// Classical RK4 is stable for h lambda on the negative real axis down to -2.785 (the real
// root of 1 + z + z^2/2 + z^3/6 + z^4/24 = -1 is -2.7853).
inline constexpr double kRk4Stability = 2.785;

// Two times closer than this are the same instant.
inline bool same_time(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b));
}

inline std::string format_number(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

// Advances the state of a System with one method from one time to another, in as many
// steps as the method needs, and stops at the first zero of a witness function on the way.
template <System Sys>
class Integrator {
 public:
  using State = typename Sys::State;
  using Jacobian = typename Sys::Jacobian;
  static constexpr std::size_t N = std::tuple_size_v<State>;

  explicit Integrator(Settings s)
      : settings_(std::move(s)), control_(settings_.rel_tol, settings_.abs_tol) {}

  // Integrates from t to t_next (t is set to t_next). f and L hold the derivative and the
  // stiff part of the Jacobian at (x, t) on entry, and on return the derivative (auto,
  // ark3, ark4 and rk4 also L; dopri5 does not read it; rk4 reads it only for its
  // stability check, Stats::rk4_h_rate). stop(x) -> double is the
  // witness: when it is <= 0 at the end of a step, its zero in the step is located
  // (Illinois method on the length of one step) and advance returns true with x and t
  // there, f and L evaluated there. When it is <= 0 already at the start, the stop is
  // there: advance returns true at once, x, t, f and L unchanged.
  template <class Witness>
  bool advance(const Sys& sys, State& x, State& f, Jacobian& L, double& t, double t_next,
               const Witness& stop) {
    // (The zero search needs a bracket: from a start at or past the zero, it extrapolated
    // the zero to a time before the start.)
    if (stop(x) <= 0.0) return true;
    switch (settings_.method) {
      case Method::Rk4:
        return advance_fixed(sys, x, f, L, t, t_next, stop);
      case Method::Ark3:
        return advance_adaptive<Mode::Implicit>(kArk324, sys, x, f, L, t, t_next, stop);
      case Method::Ark4:
        return advance_adaptive<Mode::Implicit>(kArk436, sys, x, f, L, t, t_next, stop);
      case Method::Dopri5:
        return advance_adaptive<Mode::Explicit>(kArk324, sys, x, f, L, t, t_next, stop);
      case Method::Auto:
        break;
    }
    return advance_adaptive<Mode::Switching>(kArk324, sys, x, f, L, t, t_next, stop);
  }

  const Stats& stats() const { return stats_; }
  const StepController& controller() const { return control_; }
  double next_step() const { return dt_; }  // the adaptive methods' next try; 0 before the first

 private:
  // Dormand-Prince where it is stable: |h lambda| up to about 3.3 on the real axis.
  static constexpr double kExplicitStability = 2.0;

  enum class Mode { Implicit, Explicit, Switching };
  // What a single step is, for locating the stop.
  enum class Kind { Ark, Dopri5, Dopri5WithJacobian, Rk4 };

  template <Mode M, int S, class Witness>
  bool advance_adaptive(const Tableau<S>& ark, const Sys& sys, State& x, State& f, Jacobian& L,
                        double& t, double t_next, const Witness& stop) {
    if (dt_ <= 0.0) dt_ = std::min(settings_.first_step, t_next - t);
    while (!same_time(t, t_next)) {
      const double left = t_next - t;
      const bool clipped = dt_ >= left;
      const double h = clipped ? left : dt_;
      bool explicit_step = M == Mode::Explicit;
      if constexpr (M == Mode::Switching)
        explicit_step = !clipped && h * Sys::stiffness(L) <= kExplicitStability;
      const int order = explicit_step ? kDopri5.order : ark.order;
      State xn, err, fn;
      Jacobian Ln;
      const auto memo = checkpoint(sys);
      double e;
      try {
        if (explicit_step)
          dopri5_step(sys, x, f, t, h, xn, fn, M == Mode::Switching ? &Ln : nullptr, &err);
        else
          ark_step(ark, sys, x, f, L, t, h, xn, &err);
        e = control_.error_norm(err, x, xn);
      } catch (const SimulationError&) {
        // A stage of a too long step can reach a state the system cannot evaluate (the
        // car: its load loop does not converge): a rejected step, unless the step is
        // already as short as it gets.
        if (h < kMinStep) throw;
        restore(sys, memo);
        e = std::numeric_limits<double>::infinity();
      }
      if (!(e <= 1.0)) {  // also when e is NaN
        ++stats_.rejected;
        if (h < kMinStep) throw_step_collapse(t);
        dt_ = control_.rejected(h, e, order);
        continue;
      }
      if (++stats_.steps > settings_.max_steps) throw_too_many_steps(t);
      check_finite(xn, t + h);
      const double next = control_.accepted(h, e, order);
      // A clipped step says little about the step the dynamics allow: keep the old one.
      dt_ = clipped ? std::max(dt_, next) : next;
      if (stop(xn) <= 0.0) {
        const Kind kind = !explicit_step         ? Kind::Ark
                          : M == Mode::Switching ? Kind::Dopri5WithJacobian
                                                 : Kind::Dopri5;
        double t_stop;
        locate_stop(ark, kind, sys, x, f, L, t, h, xn, t_stop, stop);
        x = xn;
        t = t_stop;
        sys(x, f, L, t);
        return true;
      }
      x = xn;
      t += h;
      if (explicit_step) {  // its last stage is the derivative at the new state
        f = fn;
        if constexpr (M == Mode::Switching) L = Ln;
      } else {
        sys(x, f, L, t);
      }
    }
    t = t_next;
    return false;
  }

  // rk4: the interval in equal steps no longer than the fixed step. The decay rate of L at
  // each step's start is kept in the stats (the step is too long for it where h times the
  // rate exceeds kRk4Stability): L is evaluated with the derivative at every step's end.
  template <class Witness>
  bool advance_fixed(const Sys& sys, State& x, State& f, Jacobian& L, double& t, double t_next,
                     const Witness& stop) {
    const double t0 = t;
    const long n =
        std::max(1L, static_cast<long>(std::ceil((t_next - t0) / settings_.fixed_step - 1e-9)));
    const double h = (t_next - t0) / n;
    for (long k = 0; k < n; ++k) {
      const double t_prev = t0 + k * h;
      const double rate = decay_rate(L);
      stats_.rk4_rate = std::max(stats_.rk4_rate, rate);
      stats_.rk4_h_rate = std::max(stats_.rk4_h_rate, h * rate);
      State xn;
      rk4_step(sys, x, f, t_prev, h, xn);
      if (++stats_.steps > settings_.max_steps) throw_too_many_steps(t_prev);
      check_finite(xn, t_prev + h);
      if (stop(xn) <= 0.0) {
        locate_stop(kArk324, Kind::Rk4, sys, x, f, L, t_prev, h, xn, t, stop);
        x = xn;
        sys(x, f, L, t);
        return true;
      }
      x = xn;
      t = t0 + (k + 1) * h;
      sys(x, f, L, t);
    }
    t = t_next;
    return false;
  }

  // One step of the given kind from (x0, t0) with the size h, no error control.
  template <int S>
  static void single_step(const Tableau<S>& ark, Kind kind, const Sys& sys, const State& x0,
                          const State& f0, const Jacobian& L0, double t0, double h, State& out) {
    State fn;
    Jacobian Ln;
    switch (kind) {
      case Kind::Ark:
        ark_step(ark, sys, x0, f0, L0, t0, h, out, nullptr);
        return;
      case Kind::Dopri5WithJacobian:
        dopri5_step(sys, x0, f0, t0, h, out, fn, &Ln, nullptr);
        return;
      case Kind::Dopri5:
        dopri5_step(sys, x0, f0, t0, h, out, fn, nullptr, nullptr);
        return;
      case Kind::Rk4:
        rk4_step(sys, x0, f0, t0, h, out);
        return;
    }
  }

  // The witness fell to <= 0 within (t0, t0 + H]: find its zero by the Illinois method on
  // the length of a single step from the saved state. x: the end of the step on entry,
  // the state at the zero on return, at the time t.
  template <int S, class Witness>
  static void locate_stop(const Tableau<S>& ark, Kind kind, const Sys& sys, const State& x0,
                          const State& f0, const Jacobian& L0, double t0, double H, State& x,
                          double& t, const Witness& stop) {
    State trial;
    double a = 0.0, fa = stop(x0);
    double b = H, fb = stop(x);
    State xb = x;
    int side = 0;
    for (int it = 0; it < 100 && b - a > 1e-13 && fb != 0.0; ++it) {
      const double c = (a * fb - b * fa) / (fb - fa);
      single_step(ark, kind, sys, x0, f0, L0, t0, c, trial);
      const double fc = stop(trial);
      if (std::abs(fc) < 1e-12) {  // converged, on either side
        b = c;
        xb = trial;
        break;
      }
      if (fc < 0.0) {
        b = c;
        fb = fc;
        xb = trial;
        if (side == -1) fa /= 2;
        side = -1;
      } else {
        a = c;
        fa = fc;
        if (side == 1) fb /= 2;
        side = 1;
      }
    }
    x = xb;
    t = t0 + b;
  }

  static auto checkpoint(const Sys& sys) {
    if constexpr (requires { sys.checkpoint(); })
      return sys.checkpoint();
    else
      return 0;
  }
  template <class Memo>
  static void restore(const Sys& sys, const Memo& memo) {
    if constexpr (requires { sys.restore(memo); }) sys.restore(memo);
  }

  static double decay_rate(const Jacobian& L) {
    if constexpr (requires { Sys::decay_rate(L); })
      return Sys::decay_rate(L);
    else
      return Sys::stiffness(L);
  }

  static std::string component_name(std::size_t i) {
    if constexpr (requires { Sys::component_name(i); })
      return std::string(Sys::component_name(i));
    else
      return "x[" + std::to_string(i) + "]";
  }

  [[noreturn]] void throw_step_collapse(double t) const {
    throw SimulationError("numerical failure at t = " + format_number(t) +
                          " s: the step size collapsed below " + format_number(kMinStep) + " s" +
                          settings_.failure_hint);
  }

  [[noreturn]] void throw_too_many_steps(double t) const {
    throw SimulationError("numerical failure at t = " + format_number(t) + " s: more than " +
                          std::to_string(settings_.max_steps) + " steps" + settings_.failure_hint);
  }

  void check_finite(const State& x, double t) const {
    for (std::size_t i = 0; i < N; ++i)
      if (!std::isfinite(x[i]))
        throw SimulationError("numerical failure at t = " + format_number(t) + " s: state " +
                              component_name(i) + " became " + format_number(x[i]) +
                              settings_.failure_hint);
  }

  Settings settings_;
  StepController control_;
  Stats stats_;
  double dt_ = 0.0;  // the adaptive methods' next step
};

}  // namespace blowout::integ
