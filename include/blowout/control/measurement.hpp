#pragma once
// What a controller sees (docs/controller.md, "the seam"): the sensors of a car with
// stability control, and the few estimates it is given; and the nominal car it may know.
// Nothing here names the burst tyre or its onset: only the known-onset detector is told
// them (detector.hpp).
#include "blowout/types.hpp"

namespace blowout {

class Model;

// The nominal parameters a controller may know: the car's geometry and inertia, its
// brakes' limit, its tyres' nominal radii and cornering stiffnesses. Not the road's
// friction, not the burst tyre.
struct NominalCar {
  double m, Iz, g, lf, lr, L, tf, tr, Tmax, v_eps;
  PerWheel<double> R0;  // m, nominal rolling radii
  PerWheel<double> yw;  // m, lateral wheel positions from the CG (left positive)
  double Cf, Cr;        // N/rad, nominal axle cornering stiffnesses
  double K;             // s^2/m^2, understeer factor of the nominal bicycle model
  double mu0;           // the tyres' own friction (not the road's)
  explicit NominalCar(const Model& md);
};

// One sample's measurement.
struct Measurement {
  double t = 0.0;
  // Sensors.
  PerWheel<double> omega{};     // rad/s, wheel speeds
  double r = 0.0;               // rad/s, yaw rate
  double ay = 0.0;              // m/s^2, lateral acceleration
  double delta = 0.0;           // rad, steer angle
  PerWheel<double> Tcommand{};  // N m, the control torques commanded at the last sample
  // The speed estimate from the wheel speeds: the mean of omega_i R0_i of the second and
  // third fastest wheels (robust to one burst, over-spinning wheel and one locking one).
  double speed = 0.0;
  // Estimates this simulator gives exactly (an ideal observer; a real car estimates
  // them from the sensors above): the body velocities (the paper's SMC reads vx, vy),
  // the wheels' vertical loads and rolling radii (the allocation), the wheels'
  // longitudinal slips and their centres' speeds along their headings (the ABS).
  double vx = 0.0, vy = 0.0;
  PerWheel<double> Fz{}, R{}, sx{}, u{};
};

}  // namespace blowout
