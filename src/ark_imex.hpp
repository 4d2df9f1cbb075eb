#pragma once
// The additive Runge-Kutta IMEX methods ARK3(2)4L[2]SA and ARK4(3)6L[2]SA of Kennedy
// and Carpenter (Appl. Numer. Math. 44, 2003, 139-181): four and six stages, order 3 and
// 4 with embedded estimates of order 2 and 3; the implicit parts are L-stable, stiffly
// accurate ESDIRKs with an explicit first stage. And the explicit Dormand-Prince 5(4)
// pair, for the non-stiff steps of numerics.method = "auto" (src/simulator.cpp).
//
// The split used here is f(x) = [f(x) - L (x - x_n)] + L (x - x_n), where L is the
// stiff part of the Jacobian at the step's start (SpinJacobian: the wheel spins against
// themselves, the body velocities and the actuator states). The first term is treated
// explicitly, the second (linear) implicitly, so every stage needs one evaluation of f
// and one solve with (I - h gamma L), which is triangular: no Newton iteration, no
// matrix factorisation. The split is exact for any L, so L only decides stability, not
// accuracy. Both tableaus share the weights b (the last row of the implicit one), so the
// step is x_n + h sum b_j f(X_j).
#include "blowout/vehicle.hpp"

namespace blowout::imex {

// A method: explicit and implicit tableaus sharing the stage times c and the weights b
// (the last row of the implicit one), the embedded weights bhat, and gamma.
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

// The stiff rows: the wheel spins and the actuator states. L z is zero elsewhere.
struct StiffRows {
  PerWheel<double> omega{}, act{};
};

// v = L z, the stiff linear part applied to an increment z.
inline StiffRows multiply(const SpinJacobian& L, const StateVec& z) {
  StiffRows v;
  for (int i = 0; i < kWheels; ++i) {
    v.act[i] = L.act_self * z[st::Act + i];
    v.omega[i] = L.omega[i] * z[st::Omega + i] + L.vx[i] * z[st::Vx] + L.vy[i] * z[st::Vy] +
                 L.r[i] * z[st::R] + L.act[i] * z[st::Act + i];
  }
  return v;
}

// Solves (I - hg L) z = b in place: the body rows are the identity, the actuator rows
// diagonal, the spin rows depend on the body and their own actuator. The divisions are
// done once per step.
class Solver {
 public:
  Solver(const SpinJacobian& L, double hg) : L_(L), hg_(hg) {
    inv_act_ = 1.0 / (1.0 - hg * L.act_self);
    for (int i = 0; i < kWheels; ++i) inv_omega_[i] = 1.0 / (1.0 - hg * L.omega[i]);
  }
  void operator()(StateVec& b) const {
    for (int i = 0; i < kWheels; ++i) {
      b[st::Act + i] *= inv_act_;
      b[st::Omega + i] =
          (b[st::Omega + i] + hg_ * (L_.vx[i] * b[st::Vx] + L_.vy[i] * b[st::Vy] +
                                     L_.r[i] * b[st::R] + L_.act[i] * b[st::Act + i])) *
          inv_omega_[i];
    }
  }

 private:
  const SpinJacobian& L_;
  double hg_, inv_act_;
  PerWheel<double> inv_omega_;
};

// One step of size h from (x, t) with the method m, where f0 = f(x, t) and L is the
// stiff part of the Jacobian there. Writes the solution to xn and, when err is not
// null, its difference to the embedded solution.
template <int S, class Rhs>
void step(const Tableau<S>& m, const Rhs& rhs, const StateVec& x, const StateVec& f0,
          const SpinJacobian& L, double t, double h, StateVec& xn, StateVec* err) {
  StateVec F[S];    // f at each stage
  StiffRows LZ[S];  // L times each stage's increment (LZ[0] = 0 is not used)
  F[0] = f0;
  const Solver solve(L, h * m.gamma);
  for (int s = 1; s < S; ++s) {
    // (I - h gamma L) Z_s = h sum_j (aE_sj f_j + (aI_sj - aE_sj) L Z_j), X_s = x + Z_s.
    StateVec z;
    const double a0 = h * m.AE[s][0];
    for (int n = 0; n < st::Size; ++n) z[n] = a0 * F[0][n];
    for (int j = 1; j < s; ++j) {
      const double a = h * m.AE[s][j];
      for (int n = 0; n < st::Size; ++n) z[n] += a * F[j][n];
    }
    for (int j = 1; j < s; ++j) {
      const double d = h * (m.AI[s][j] - m.AE[s][j]);
      for (int i = 0; i < kWheels; ++i) {
        z[st::Omega + i] += d * LZ[j].omega[i];
        z[st::Act + i] += d * LZ[j].act[i];
      }
    }
    solve(z);
    LZ[s] = multiply(L, z);
    for (int n = 0; n < st::Size; ++n) z[n] += x[n];
    rhs(z, F[s], t + m.c[s] * h);
  }
  xn = x;
  for (int j = 0; j < S; ++j) {
    const double b = h * m.b[j];
    for (int n = 0; n < st::Size; ++n) xn[n] += b * F[j][n];
  }
  if (err) {
    err->fill(0.0);
    for (int j = 0; j < S; ++j) {
      const double e = h * (m.b[j] - m.bhat[j]);
      for (int n = 0; n < st::Size; ++n) (*err)[n] += e * F[j][n];
    }
  }
}

// The Dormand-Prince 5(4) pair (J. Comput. Appl. Math. 6, 1980, 19-26), explicit, for
// the steps where the wheel spins are not stiff: seven stages, the last at the new
// state (first same as last), order 5 with an embedded order-4 estimate.
struct ExplicitTableau {
  static constexpr int kStages = 7;
  double A[7][7];
  double c[7];
  double b[7];
  double bhat[7];
  int order;
};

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

// One Dormand-Prince step of size h from (x, t), f0 = f(x, t). The last stage is the
// derivative at the new state xn: it is returned in fn, with the stiff part of the
// Jacobian there in Ln (rhs is called with the Jacobian for it), ready for the next step.
template <class Rhs>
void explicit_step(const Rhs& rhs, const StateVec& x, const StateVec& f0, double t, double h,
                   StateVec& xn, StateVec& fn, SpinJacobian& Ln, StateVec& err) {
  const ExplicitTableau& m = kDopri5;
  StateVec F[7];
  F[0] = f0;
  for (int s = 1; s < 6; ++s) {
    StateVec z = x;
    for (int j = 0; j < s; ++j) {
      const double a = h * m.A[s][j];
      for (int n = 0; n < st::Size; ++n) z[n] += a * F[j][n];
    }
    rhs(z, F[s], t + m.c[s] * h);
  }
  xn = x;
  for (int j = 0; j < 6; ++j) {
    const double b = h * m.b[j];
    for (int n = 0; n < st::Size; ++n) xn[n] += b * F[j][n];
  }
  rhs(xn, fn, Ln, t + h);
  F[6] = fn;
  err.fill(0.0);
  for (int j = 0; j < 7; ++j) {
    const double e = h * (m.b[j] - m.bhat[j]);
    for (int n = 0; n < st::Size; ++n) err[n] += e * F[j][n];
  }
}

}  // namespace blowout::imex
