#pragma once
// The 7-DOF vehicle (docs/model.md): the state layout, the constant Model of a car, the
// Inputs of one evaluation, and the derivative, a function of (model, inputs, state)
// that writes into a workspace. The derivative allocates nothing, makes no virtual call
// and touches no string; the tyre model of each axle is chosen by value (tyre_models.hpp)
// with one std::visit per evaluation.
#include <array>
#include <string_view>
#include <variant>
#include <vector>

#include "blowout/params.hpp"
#include "blowout/types.hpp"
#include "blowout/tyre_models.hpp"

namespace blowout {

// Integrated state. Entries 0-9 are X, Y, psi, vx, vy, r and the four wheel spins; entry
// 10 is a quadrature (the path length from t = 0, for the metrics); 11-14 are the
// applied control torques when a brake actuator lag is set (constant otherwise); 15 is
// the steer angle when a path-following driver steers (its arm's lag; constant and unread
// otherwise: the vehicle reads the steer angle from its Inputs, and its derivative leaves
// this entry at 0 for the driver to set).
namespace st {
inline constexpr int X = 0, Y = 1, Psi = 2, Vx = 3, Vy = 4, R = 5, Omega = 6, Path = 10, Act = 11,
                     Delta = 15, Size = 16;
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
                                                                    "Tact_rr_Nm",
                                                                    "delta_rad"};

// What the simulator hands the derivative at each evaluation: the driver's and the
// controller's inputs and the blow-out's progress at that instant.
struct Inputs {
  double t = 0.0;                 // s, the instant (named in error messages only)
  double delta = 0.0;             // rad, front steer angle (both front wheels)
  double blowout_progress = 0.0;  // 0..1, the burst tyre's parameter ramp
  PerWheel<double> Tdriver{};     // N m, the driver's brake torque per wheel
  PerWheel<double> Tcontrol{};    // N m, commanded control torque (held between samples)
  // The ABS's factor on each wheel's brake torque once driver + control is limited to
  // T_max: 1, or the release factor while the wheel is released.
  PerWheel<double> brake_factor{1.0, 1.0, 1.0, 1.0};
};

// Everything the derivative computes along the way, for outputs and controllers.
struct Diagnostics {
  double delta = 0.0;  // rad, front steer angle
  double ax = 0.0;     // m/s^2, CG acceleration (all external forces / m)
  double ay = 0.0;
  PerWheel<double> Fz{}, Fx{}, Fy{}, sx{}, sy{};  // N, N, N, -, -
  PerWheel<double> u{};         // m/s, each wheel centre's speed along the wheel's heading
  PerWheel<double> Tb{};        // N m, applied brake torque (limited, lagged, slip-limited)
  PerWheel<double> R{};         // m, rolling radius
  PerWheel<double> Tdriver{};   // N m, the driver's torque
  PerWheel<double> Tcontrol{};  // N m, the control torque applied (after the actuator lag)
  int load_iterations = 0;
};

// A car: geometry, inertia, the tyres of each axle, the regularisations. Built once
// from a scenario; self-contained (it keeps no reference to the scenario) and constant.
class Model {
 public:
  explicit Model(const Scenario& s);

  // Vertical loads for given CG accelerations (docs/model.md, loads).
  PerWheel<double> loads(double ax, double ay) const {
    PerWheel<double> fz;
    for (int i = 0; i < kWheels; ++i) fz[i] = fz_static[i] + fz_ax[i] * ax + fz_ay[i] * ay;
    return fz;
  }

  // Geometry and inertia, read by the derivative and the controllers.
  double m, Iz, Iw, g, lf, lr, L, tf, tr, Tmax;
  PerWheel<double> xw, yw;                   // wheel positions from the CG, m
  PerWheel<double> fz_static, fz_ax, fz_ay;  // Fz = static + fz_ax ax + fz_ay ay
  AxleTyre front, rear;                      // the tyre model of each axle
  int burst_wheel;                           // the wheel whose tyre follows the blow-out ramp
  double burst_friction_ratio;               // its friction ratio (for the load loop's message)
  bool rolling_resistance;                   // some tyre has a rolling resistance
  bool abs;                                  // the ABS: Inputs::brake_factor is read
  bool brake_factor;                         // the ABS or the slip limiter scales the brakes
  double drag;                               // N/(m/s)^2, 0.5 rho CdA
  double inv_m, inv_Iz, inv_Iw;              // reciprocals: the derivative multiplies
  double v_eps, omega_eps, inv_omega_eps, load_tol, act_tau, inv_act_tau, slip_limit;
  // The nominal linear model the controllers use: axle cornering stiffnesses (N/rad,
  // two tyres at their static loads), the understeer factor (s^2/m^2) and the tyres'
  // own friction (not the road's: a controller does not know it).
  double Cf, Cr, K_understeer, mu_ref;

  // Rolling radius of wheel i at blow-out progress p (m).
  double rolling_radius(int wheel, double p) const;
};

// The free-rolling initial state: straight ahead at the speed, wheels rolling.
StateVec initial_state(const Model& model, double speed_mps);

// The steady-state force of wheel i's tyre at blow-out progress p (as if it burst when
// `as_burst`), at slips (sx, sy) and load Fz: the function `blowout tyre` tabulates.
TyreForce wheel_tyre_force(const Model& model, int wheel, double p, bool as_burst, double sx,
                           double sy, double Fz);

// A starting point for the load-transfer loop: the accelerations of an earlier
// evaluation. The loop converges from rest too; a good guess saves iterations.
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

// The stage of an evaluation that does not depend on the brake torques: the slips,
// loads and forces of the tyres at (x, inputs) and the rows of dx/dt of the pose, the
// body velocities and the path. A controller sample changes the brake torques, not
// this: finish_derivative() then gives the new dx/dt without solving the load loop again.
struct TyreSolution {
  // No default values: solve_tyres() writes every field.
  double delta;   // rad, front steer angle
  double ax, ay;  // m/s^2
  PerWheel<double> Fz, Fx, Fy, sx, sy, R, f_r;
  PerWheel<double> c, s;          // cos and sin of each wheel's steer angle
  PerWheel<double> u, inv_den;    // m/s, forward wheel speed; 1 / the slip denominator
  PerWheel<double> Fx_sx, Fx_sy;  // N: dFx/dsx, dFx/dsy at the loads (when asked for)
  std::array<double, 7> body;     // d/dt of X, Y, psi, vx, vy, r, path
  int load_iterations;
};

// The workspace of derivative(): the tyre stage and the load loop's warm start. Its
// contents never change the answer beyond the load loop's tolerance.
struct Data {
  TyreSolution tyres;
  LoadGuess guess;
};

// Solves the tyres and the load transfer at (x, inputs) into out, the load loop started
// from guess (which it updates). With slopes, also the tyres' slip derivatives that the
// Jacobian needs.
void solve_tyres(const Model& model, const Inputs& in, const StateVec& x, LoadGuess& guess,
                 TyreSolution& out, bool slopes);
// Completes dx/dt at (x, inputs) from the tyre solution there (and diag, jac when not
// null; jac needs a solution solved with slopes).
void finish_derivative(const Model& model, const Inputs& in, const StateVec& x,
                       const TyreSolution& ts, StateVec& dxdt, Diagnostics* diag = nullptr,
                       SpinJacobian* jac = nullptr);

// The tyre part of the diagnostics (steer, accelerations, loads, forces, slips, radii,
// load iterations) from a tyre solution; the torques are left as they are. All a
// controller's measurement reads, without completing the derivative.
void tyre_diagnostics(const TyreSolution& ts, Diagnostics& diag);

// dx/dt at (x, inputs), through data; fills diag and jac (the stiff part of the
// Jacobian) when they are not null.
void derivative(const Model& model, const Inputs& in, const StateVec& x, Data& data, StateVec& dxdt,
                Diagnostics* diag = nullptr, SpinJacobian* jac = nullptr);

}  // namespace blowout
