#pragma once
// Scenario parameters. Every default below is the paper configuration of MODEL.md
// (sections 7, 8, 11, 12); this is the only place in C++ where those numbers live.
// All values are SI. The scenario-file key of each field is its name; the field list
// that drives loading, validation and the resolved echo is in src/scenario.cpp.
#include <string>
#include <utility>
#include <vector>

#include "blowout/types.hpp"

namespace blowout {

struct SimulationParams {
  double t_end_s = 15.0;            // s, > 0: end of the run if the car has not stopped
  double v_stop_mps = 0.5;          // m/s, >= 0: the run ends when vx first falls to this
  double output_interval_s = 0.01;  // s, > 0: time between rows of timeseries.csv
};

struct InitialParams {
  double speed_mps = 100.0 / 3.6;  // m/s, > 0: initial forward speed, wheels free rolling
};

struct VehicleParams {
  double mass_kg = 1500.0;              // m
  double yaw_inertia_kgm2 = 2500.0;     // Iz
  double cg_to_front_axle_m = 1.20;     // Lf
  double cg_to_rear_axle_m = 1.40;      // Lr
  double track_front_m = 1.55;          // Tf
  double track_rear_m = 1.55;           // Tr
  double cg_height_m = 0.55;            // h
  double wheel_inertia_kgm2 = 1.0;      // Iw, spin inertia of each wheel
  double brake_torque_max_Nm = 3000.0;  // T_max, per wheel
  double gravity_mps2 = 9.81;           // g
};

// One axle's tyres (both tyres of an axle share these values).
struct TyreParams {
  double rolling_radius_m = 0.30;         // R0
  double half_contact_length_m = 0.10;    // a0
  double tread_stiffness_x_Npm2 = 4.0e6;  // ktx0, longitudinal, per unit length
  double tread_stiffness_y_Npm2 = 2.5e6;  // kty0, lateral, per unit length
  double friction = 0.9;                  // mu0 (mu_x = mu_y)
};

// MODEL.md section 7: the burst tyre's parameters ramp linearly to ratio * nominal.
struct BlowoutParams {
  int wheel = kFL;                    // kFL..kRR, or kNoWheel
  double onset_s = 1.0;               // t0
  double duration_s = 0.5;            // length of the ramp
  double ratio_stiffness_x = 0.08;    // ktx burst / nominal
  double ratio_stiffness_y = 0.10;    // kty burst / nominal
  double ratio_radius = 2.0 / 3.0;    // R burst / nominal
  double ratio_contact_length = 2.0;  // a burst / nominal
  double ratio_friction = 20.0;       // mu burst / nominal (the paper's x20)
};

// MODEL.md section 8: driver brake torque per wheel, a ramp from start_s.
struct DriverBrakeParams {
  double start_s = 1.5;     // t_brake
  double ramp_s = 0.2;      // t_ramp, >= 0 (0: a step)
  double front_Nm = 700.0;  // on each front wheel
  double rear_Nm = 350.0;   // on each rear wheel
};

// Steering angle of both front wheels: a constant, or a piecewise-linear profile
// (held at its first and last values outside the given times).
struct DriverSteerParams {
  double angle_rad = 0.0;
  std::vector<std::pair<double, double>> points;  // (t_s, delta_rad), t increasing
};

enum class ControllerType { None, Smc, Pid };
enum class Allocation { OppositeSide, BothSides };

// MODEL.md section 9 (SMC) and the PID baseline.
struct ControllerParams {
  ControllerType type = ControllerType::None;
  double sample_time_s = 0.01;   // Ts, zero-order hold
  double gain_k = 2.0;           // k, rad/s^2, switching gain
  double boundary_layer = 0.02;  // Phi, rad/s
  double lambda = 0.0;           // 1/s, integral weight of the surface
  double detect_delay_s = 0.0;   // control starts at onset + this
  Allocation allocation = Allocation::OppositeSide;
  double actuator_time_constant_s = 0.0;  // first-order lag of the control torque; 0: none
  double slip_limit = 0.0;                // ABS-like limit on braking slip; 0: off
  // PID baseline on the yaw-rate error e = r - r_d (yaw-moment demand, N m).
  double pid_kp_Nms = 250000.0;  // N m per rad/s
  double pid_ki_Nm = 500000.0;   // N m per rad
  double pid_kd_Nms2 = 0.0;      // N m per rad/s^2
};

enum class Method { Auto, Ark3, Ark4, Dopri5, Rk4 };

struct NumericsParams {
  double slip_speed_floor_mps = 1.0;    // v_eps, MODEL.md section 4
  double lock_speed_omega_radps = 1.0;  // omega_eps, MODEL.md section 3
  Method method = Method::Auto;         // auto, ark3, ark4, dopri5: adaptive; rk4: fixed
  double rel_tol = 2e-5;                // relative tolerance of the adaptive methods
  double abs_tol = 1e-6;                // absolute tolerance of the adaptive methods
  double fixed_step_s = 1e-4;           // rk4 step
  double load_transfer_tol = 1e-10;     // relative tolerance of the load loop (section 6)
};

struct Scenario {
  std::string name = "paper-default";
  std::string description;
  SimulationParams simulation;
  InitialParams initial;
  VehicleParams vehicle;
  TyreParams tyre_front;
  TyreParams tyre_rear{.tread_stiffness_y_Npm2 = 3.25e6};
  BlowoutParams blowout;
  DriverBrakeParams brake;
  DriverSteerParams steer;
  ControllerParams controller;
  NumericsParams numerics;
};

}  // namespace blowout
