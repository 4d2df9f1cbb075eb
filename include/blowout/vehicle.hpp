#pragma once
// The 7-DOF vehicle: state layout, the precomputed model of a scenario, and the
// derivative (MODEL.md sections 2-8). The derivative allocates nothing, makes no
// virtual call and touches no string.
#include <array>
#include <string_view>
#include <utility>
#include <vector>

#include "blowout/params.hpp"
#include "blowout/types.hpp"
#include "blowout/tyre.hpp"

namespace blowout {

// Integrated state. Entries 0-9 are MODEL.md section 2; entry 10 is a quadrature
// (the path length since blow-out, for the metrics); 11-14 are the applied control
// torques when a brake actuator lag is set (constant otherwise).
namespace st {
inline constexpr int X = 0, Y = 1, Psi = 2, Vx = 3, Vy = 4, R = 5, Omega = 6, Path = 10, Act = 11,
                     Size = 15;
}
using StateVec = std::array<double, st::Size>;
inline constexpr std::array<std::string_view, st::Size> kStateNames{"x_m",
                                                                    "y_m",
                                                                    "psi_rad",
                                                                    "vx_mps",
                                                                    "vy_mps",
                                                                    "r_radps",
                                                                    "omega_fl_radps",
                                                                    "omega_fr_radps",
                                                                    "omega_rl_radps",
                                                                    "omega_rr_radps",
                                                                    "path_m",
                                                                    "Tact_fl_Nm",
                                                                    "Tact_fr_Nm",
                                                                    "Tact_rl_Nm",
                                                                    "Tact_rr_Nm"};

// Inputs held constant between controller samples (zero-order hold).
struct Hold {
  PerWheel<double> Tcontrol{};  // N m, commanded control brake torque per wheel
};

// Everything the derivative computes along the way, for outputs and controllers.
struct Diagnostics {
  double delta = 0.0;  // rad, front steer angle
  double ax = 0.0;     // m/s^2, eq (8)
  double ay = 0.0;
  PerWheel<double> Fz{}, Fx{}, Fy{}, sx{}, sy{};  // N, N, N, -, -
  PerWheel<double> Tb{};        // N m, applied brake torque (limited, lagged, slip-limited)
  PerWheel<double> R{};         // m, rolling radius
  PerWheel<double> Tdriver{};   // N m, the driver's torque
  PerWheel<double> Tcontrol{};  // N m, the control torque applied (after the actuator lag)
  int load_iterations = 0;
};

// A scenario turned into the numbers the derivative needs. Built once per run.
class Model {
 public:
  explicit Model(const Scenario& s);

  const Scenario& scenario() const { return *sc_; }
  // Parameters of wheel i's tyre at time t (the blow-out ramp, section 7).
  TyreState tyre(int wheel, double t) const { return tyre_at(wheel, blowout_progress(t)); }
  // The same at blow-out progress p.
  TyreState tyre_at(int wheel, double p) const;
  // Blow-out progress p(t) in [0, 1] (0 when no tyre bursts).
  double blowout_progress(double t) const;
  // Front steer angle at time t (section 8).
  double steer(double t) const { return steer_profile_ ? steer_profile(t) : steer_angle_; }
  // The driver's brake ramp at time t, 0 to 1 (section 8); wheel i gets brake_full[i] times it.
  double brake_fraction(double t) const;
  // Vertical loads for given CG accelerations, eqs (15)-(18).
  PerWheel<double> loads(double ax, double ay) const;
  // Times where an input has a kink (the integrator must not step across them).
  std::vector<double> breakpoints() const;
  // The free-rolling initial state of section 2.
  StateVec initial_state() const;

  // Geometry and inertia, read by the derivative and the controllers.
  double m, Iz, Iw, g, lf, lr, L, tf, tr, Tmax;
  PerWheel<double> xw, yw;                   // wheel positions from the CG, m
  PerWheel<double> fz_static, fz_ax, fz_ay;  // Fz = static + fz_ax ax + fz_ay ay
  PerWheel<TyreState> nominal;
  PerWheel<BrushCoeffs> nominal_coeffs;
  TyreState burst_final{};  // the burst tyre once the ramp is complete
  BrushCoeffs burst_final_coeffs{};
  PerWheel<double> brake_full;  // driver torque per wheel once the ramp is complete, N m
  int burst_wheel;
  double inv_m, inv_Iz, inv_Iw;  // reciprocals: the derivative multiplies
  double v_eps, omega_eps, inv_omega_eps, load_tol, act_tau, inv_act_tau, slip_limit;
  double path_start_s;  // path_m counts from here (the onset, or 0 without a blow-out)

 private:
  double steer_profile(double t) const;

  const Scenario* sc_;
  TyreState burst_slope_{};    // q_burst - q_nominal for the burst wheel
  double inv_duration_ = 0.0;  // 1 / the blow-out's duration
  bool steer_profile_ = false;
  double steer_angle_ = 0.0;
};

// A starting point for the load-transfer loop: the accelerations of the previous
// evaluation. The integrator keeps one per run; the answer is the same to the loop's
// tolerance with or without it, it only saves iterations.
struct LoadGuess {
  double ax = 0.0, ay = 0.0;
};

// The stiff part of the Jacobian: the partial derivatives of each wheel's spin
// acceleration d(omega_i)/dt (1/s^2 per unit of the variable) with respect to the
// variables it depends on strongly: its own spin, the body velocities, its applied
// control torque (the actuator-lag state). The loads are held fixed (the weak coupling
// through the load transfer is left out). The IMEX integrator treats this part
// implicitly; it need not be exact, only close enough to take the stiffness away.
struct SpinJacobian {
  PerWheel<double> omega{}, vx{}, vy{}, r{}, act{};
  double act_self = 0.0;  // d(dTact/dt)/dTact = -1/tau (0 without a lag)
};

// The part of one evaluation of the derivative that does not depend on the held
// control inputs: the slips, loads and forces of the tyres at (x, t) and the rows of
// dx/dt of the pose, the body velocities and the path. A controller sample changes the
// hold, not this: finish_derivative() then gives the new dx/dt without solving the
// load-transfer loop again.
struct TyreSolution {
  // No default values: solve_tyres() writes every field, and the derivative builds one
  // per evaluation.
  double delta;   // rad, front steer angle
  double brake;   // the driver's brake ramp, 0 to 1
  double ax, ay;  // m/s^2, eq (8)
  PerWheel<double> Fz, Fx, Fy, sx, sy, R;
  PerWheel<double> c, s;        // cos and sin of each wheel's steer angle
  PerWheel<double> u, inv_den;  // m/s, forward wheel speed; 1 / the slip denominator
  PerWheel<BrushCoeffs> bc;
  PerWheel<BrushSlip> slip;
  std::array<double, 7> body;  // d/dt of X, Y, psi, vx, vy, r, path
  int load_iterations;
};

// Solves the tyres and the load transfer at (x, t) (the guess as in derivative()).
void solve_tyres(const Model& model, const StateVec& x, double t, LoadGuess* guess,
                 TyreSolution& out);
// Completes dx/dt at (x, t) (and diag, jac when not null) from the tyre solution there,
// under the hold.
void finish_derivative(const Model& model, const StateVec& x, const Hold& hold,
                       const TyreSolution& ts, StateVec& dxdt, Diagnostics* diag = nullptr,
                       SpinJacobian* jac = nullptr);

// dx/dt at (x, t) under the held inputs; fills diag when it is not null; starts the
// load loop from *guess and updates it when guess is not null (else from rest); fills
// jac, the stiff part of the Jacobian at (x, t), when it is not null.
void derivative(const Model& model, const StateVec& x, double t, const Hold& hold, StateVec& dxdt,
                Diagnostics* diag = nullptr, LoadGuess* guess = nullptr,
                SpinJacobian* jac = nullptr);

}  // namespace blowout
