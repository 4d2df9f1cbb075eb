#pragma once
// The brush tyre model (MODEL.md section 5): a pure function of the tyre's
// parameters, its slips and its load.

#include <cmath>

namespace blowout {

// Instantaneous parameters of one tyre (they change during a blow-out).
struct TyreState {
  double ktx;  // N/m^2, longitudinal tread stiffness per unit length
  double kty;  // N/m^2, lateral tread stiffness per unit length
  double a;    // m, half contact length
  double mu_x;
  double mu_y;
  double R;  // m, rolling radius
};

// Forces on the vehicle in the wheel frame, N.
struct TyreForce {
  double Fx;
  double Fy;
};

// Brush model, eqs (11)-(12): sx > 0 is braking slip, sy = tan(slip angle); Fz in N.
// A wheel with Fz <= 0 carries no force.
inline TyreForce brush_force(const TyreState& p, double sx, double sy, double Fz) {
  if (!(Fz > 0.0)) return {0.0, 0.0};
  const double cx = 2.0 * p.ktx * p.a * p.a;  // longitudinal slip stiffness C_kappa, N
  const double cy = 2.0 * p.kty * p.a * p.a;  // cornering stiffness C_alpha, N/rad
  const double phi_x = cx * sx / (p.mu_x * Fz);
  const double phi_y = cy * sy / (p.mu_y * Fz);
  const double phi2 = phi_x * phi_x + phi_y * phi_y;
  double G = 1.0;  // whole patch adheres for phi <= 1/2
  if (phi2 > 0.25) {
    const double phi = std::sqrt(phi2);
    G = (1.0 - 0.25 / phi) / phi;
  }
  // Fx = -mu_x Fz phi_x G = -C_kappa sx G (and likewise for Fy).
  return {-cx * sx * G, -cy * sy * G};
}

}  // namespace blowout
