#pragma once
// The brush tyre behind the tyre seam (tyre_models.hpp): the model of tyre.hpp, its
// parameters ramped linearly by the blow-out.
#include "blowout/params.hpp"
#include "blowout/tyre.hpp"
#include "blowout/tyres/slip_slopes.hpp"

namespace blowout {

struct BrushTyre {
  // The scenario's name for it (tyre.*.model), its name in titles, and whether it reads
  // a .tir file (tyre.*.tir_file).
  static constexpr TyreModel kModel = TyreModel::Brush;
  static constexpr const char* kLabel = "brush";
  static constexpr bool kReadsTirFile = false;

  struct Wheel {
    BrushCoeffs c;
    double R, f_r;
  };
  using Slip = BrushSlip;
  using Scratch = Wheel;

  BrushTyre(const TyreParams& p, const BlowoutParams& b, double road_friction_factor,
            const NumericsParams& = {}) {
    const double mu = p.friction * road_friction_factor;
    nominal = {p.tread_stiffness_x_Npm2, p.tread_stiffness_y_Npm2, p.half_contact_length_m, mu, mu,
               p.rolling_radius_m};
    own_friction = p.friction;
    f_r = p.rolling_resistance;
    // q(p) = q0 + (ratio - 1) q0 p.
    slope = {nominal.ktx * (b.ratio_stiffness_x - 1),  nominal.kty * (b.ratio_stiffness_y - 1),
             nominal.a * (b.ratio_contact_length - 1), nominal.mu_x * (b.ratio_friction - 1),
             nominal.mu_y * (b.ratio_friction - 1),    nominal.R * (b.ratio_radius - 1)};
    f_r_slope = f_r * (b.ratio_rolling_resistance - 1);
    nominal_wheel = {brush_coeffs(nominal), nominal.R, f_r};
    const TyreState q1 = state_at(1.0);
    burst_wheel = {brush_coeffs(q1), q1.R, f_r + f_r_slope};
  }

  // The tyre's parameters at blow-out progress p, as the burst tyre.
  TyreState state_at(double p) const {
    TyreState q = nominal;
    q.ktx += slope.ktx * p;
    q.kty += slope.kty * p;
    q.a += slope.a * p;
    q.mu_x += slope.mu_x * p;
    q.mu_y += slope.mu_y * p;
    q.R += slope.R * p;
    return q;
  }

  BLOWOUT_INLINE const Wheel& wheel(bool /*left*/, bool burst, double p, Scratch& scratch) const {
    if (!burst || p == 0.0) return nominal_wheel;
    if (p == 1.0) return burst_wheel;
    const TyreState q = state_at(p);
    scratch = {brush_coeffs(q), q.R, f_r + f_r_slope * p};
    return scratch;
  }
  BLOWOUT_INLINE static Slip slip(const Wheel& w, double sx, double sy) {
    return brush_slip(w.c, sx, sy);
  }
  BLOWOUT_INLINE static TyreForce at_load(const Wheel&, const Slip& s, double Fz) {
    return brush_at_load(s, Fz);
  }
  BLOWOUT_INLINE static bool load_free(const Wheel&, const Slip& s, double Fz) {
    return brush_adheres(s, Fz);
  }
  static SlipSlopes slopes(const Wheel& w, const Slip& slip, double sx, double sy, double fz) {
    // dFx/dsx and dFx/dsy of eqs (11)-(12) at the load fz.
    const BrushCoeffs& bc = w.c;
    SlipSlopes d;
    if (fz > 0.0) {
      if (2.0 * slip.q <= fz) {
        d.Fx_sx = -bc.cx;
      } else {
        const double z = fz * slip.inv_q;
        const double G = z * (1.0 - 0.25 * z);
        const double K = (1.0 - 0.5 * z) * z * slip.inv_q * slip.inv_q;  // -(dG/dq) / q
        const double px = bc.cx * sx * bc.inv_mu_x, py = bc.cy * sy * bc.inv_mu_y;
        d.Fx_sx = -bc.cx * (G - sx * K * bc.cx * bc.inv_mu_x * px);
        d.Fx_sy = bc.cx * sx * K * bc.cy * bc.inv_mu_y * py;
      }
    }
    return d;
  }
  double cornering_stiffness(double /*Fz*/) const {
    return 2.0 * nominal.kty * nominal.a * nominal.a;
  }
  double friction() const { return own_friction; }

  TyreState nominal;    // with the road's friction
  TyreState slope{};    // burst - nominal
  double own_friction;  // the tyre's mu, without the road's factor
  double f_r, f_r_slope;
  Wheel nominal_wheel, burst_wheel;
};

}  // namespace blowout
