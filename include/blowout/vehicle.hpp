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
  double steer(double t) const;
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
  PerWheel<double> brake_full;  // driver torque per wheel once the ramp is complete, N m
  int burst_wheel;
  double inv_m, inv_Iz, inv_Iw;  // reciprocals: the derivative multiplies
  double v_eps, omega_eps, inv_omega_eps, load_tol, act_tau, slip_limit;
  double path_start_s;  // path_m integrates from here (onset, or 0 without blow-out)

 private:
  const Scenario* sc_;
  TyreState burst_slope_{};  // q_burst - q_nominal for the burst wheel
};

// A starting point for the load-transfer loop: the accelerations of the previous
// evaluation. The integrator keeps one per run; the answer is the same to the loop's
// tolerance with or without it, it only saves iterations.
struct LoadGuess {
  double ax = 0.0, ay = 0.0;
};

// dx/dt at (x, t) under the held inputs; fills diag when it is not null; starts the
// load loop from *guess and updates it when guess is not null (else from rest).
void derivative(const Model& model, const StateVec& x, double t, const Hold& hold, StateVec& dxdt,
                Diagnostics* diag = nullptr, LoadGuess* guess = nullptr);

}  // namespace blowout
