#pragma once
// The brush tyre model (docs/model.md): a pure function of the tyre's
// parameters, its slips and its load.
//
// At given slips the model is a simple function of the load Fz. With
// q = |(C_kappa sx / mu_x, C_alpha sy / mu_y)| (N), the dimensionless slip is phi = q / Fz:
//   Fz >= 2 q (phi <= 1/2): the whole patch adheres, F = -C s, whatever the load;
//   0 < Fz < 2 q:           F = -C s G, G = (1 - 1/(4 phi)) / phi = Fz/q - Fz^2/(4 q^2).
// The load-transfer loop evaluates it at several loads, so the slip part is computed
// once (BrushSlip) and the load part is a polynomial with no division or root.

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

// The brush model's constants for one tyre state.
struct BrushCoeffs {
  double cx;        // N, longitudinal slip stiffness C_kappa = 2 ktx a^2
  double cy;        // N/rad, cornering stiffness C_alpha = 2 kty a^2
  double inv_mu_x;  // 1 / mu_x
  double inv_mu_y;  // 1 / mu_y
};

inline BrushCoeffs brush_coeffs(const TyreState& p) {
  return {2.0 * p.ktx * p.a * p.a, 2.0 * p.kty * p.a * p.a, 1.0 / p.mu_x, 1.0 / p.mu_y};
}

// One tyre at given slips: the linear forces and the load below which it slides.
struct BrushSlip {
  double Fx_lin, Fy_lin;  // N, -C s: the forces while the patch adheres
  double q;               // N, phi Fz
  double inv_q;           // 1/N
};

inline BrushSlip brush_slip(const BrushCoeffs& c, double sx, double sy) {
  const double px = c.cx * sx, py = c.cy * sy;
  const double q = std::sqrt(px * c.inv_mu_x * px * c.inv_mu_x + py * c.inv_mu_y * py * c.inv_mu_y);
  return {-px, -py, q, q > 0.0 ? 1.0 / q : 0.0};
}

// Forces on the vehicle in the wheel frame (N) and their derivatives with respect to
// the load (zero while the patch adheres).
struct TyreForce {
  double Fx = 0.0, Fy = 0.0;
  double dFx_dFz = 0.0, dFy_dFz = 0.0;
};

// Whether the whole contact patch adheres at load Fz (the forces do not depend on it).
inline bool brush_adheres(const BrushSlip& b, double Fz) {
  return Fz > 0.0 && 2.0 * b.q <= Fz;
}

// Brush model, eqs (11)-(12), at load Fz. A wheel with Fz <= 0 carries no force.
inline TyreForce brush_at_load(const BrushSlip& b, double Fz) {
  if (!(Fz > 0.0)) return {};
  if (2.0 * b.q <= Fz) return {b.Fx_lin, b.Fy_lin, 0.0, 0.0};
  const double z = Fz * b.inv_q;                // 1 / phi
  const double G = z * (1.0 - 0.25 * z);        // (1 - 1/(4 phi)) / phi
  const double dG = b.inv_q * (1.0 - 0.5 * z);  // dG/dFz
  return {b.Fx_lin * G, b.Fy_lin * G, b.Fx_lin * dG, b.Fy_lin * dG};
}

// sx > 0 is braking slip, sy = tan(slip angle); Fz in N.
inline TyreForce brush_force(const BrushCoeffs& c, double sx, double sy, double Fz) {
  return brush_at_load(brush_slip(c, sx, sy), Fz);
}

inline TyreForce brush_force(const TyreState& p, double sx, double sy, double Fz) {
  return brush_force(brush_coeffs(p), sx, sy, Fz);
}

}  // namespace blowout
