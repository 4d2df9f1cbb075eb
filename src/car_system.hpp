#pragma once
// The car as a System of the integrator unit (src/integrator.hpp): the operations on the
// stiff part of its Jacobian, SpinJacobian (the wheel spins against themselves, the body
// velocities and the actuator states), and the adapter around the simulator's right-hand
// side.
#include <string_view>

#include "blowout/vehicle.hpp"
#include "integrator.hpp"

namespace blowout::imex {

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

// z += d v, on the stiff rows.
inline void add_scaled(StateVec& z, double d, const StiffRows& v) {
  for (int i = 0; i < kWheels; ++i) {
    z[st::Omega + i] += d * v.omega[i];
    z[st::Act + i] += d * v.act[i];
  }
}

// The largest rate of the stiff part, 1/s: |lambda| of the fastest wheel spin or actuator
// (L is triangular: its eigenvalues are its diagonal).
inline double stiffness(const SpinJacobian& L) {
  double s = std::abs(L.act_self);
  for (double v : L.omega) s = std::max(s, std::abs(v));
  return s;
}

// The largest decay rate of the stiff part, 1/s: -lambda of its most negative eigenvalue
// (its diagonal), 0 when none is negative. (A wheel spin's rate is positive only where its
// tyre's force falls with the slip: a growth, which no step size makes stable or not.)
inline double decay_rate(const SpinJacobian& L) {
  double s = std::max(0.0, -L.act_self);
  for (double v : L.omega) s = std::max(s, -v);
  return s;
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

// The integrator's view of the car: Rhs is the simulator's right-hand side, callable as
// rhs(x, dxdt, t) and rhs(x, dxdt, jac, t), with the warm start of the load loop in
// *rhs.guess (restored when a step is rejected after a stage's load loop failed).
template <class Rhs>
struct CarSystem {
  using State = StateVec;
  using Jacobian = SpinJacobian;
  using Product = StiffRows;
  using Solver = imex::Solver;

  const Rhs& rhs;

  void operator()(const State& x, State& dxdt, double t) const { rhs(x, dxdt, t); }
  void operator()(const State& x, State& dxdt, Jacobian& L, double t) const { rhs(x, dxdt, L, t); }
  static Product multiply(const Jacobian& L, const State& z) { return imex::multiply(L, z); }
  static void add_scaled(State& z, double d, const Product& v) { imex::add_scaled(z, d, v); }
  static double stiffness(const Jacobian& L) { return imex::stiffness(L); }
  static double decay_rate(const Jacobian& L) { return imex::decay_rate(L); }
  auto checkpoint() const { return *rhs.guess; }
  template <class Guess>
  void restore(const Guess& g) const {
    *rhs.guess = g;
  }
  static std::string_view component_name(std::size_t i) { return kStateNames[i]; }
};

}  // namespace blowout::imex
