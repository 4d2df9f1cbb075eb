#pragma once
// The Magic Formula tyre (PAC2002, steady state; magic_formula.hpp) behind the tyre seam
// (tyre_models.hpp). The blow-out and the road act on its scaling factors: the stiffness
// ratios on LKX and LKY, the friction ratio and the road's factor on LMUX and LMUY; the
// radius and rolling resistance ramp like the brush tyre's. The contact-length ratio
// has no counterpart (the Magic Formula has no contact length).
#include <memory>
#include <optional>

#include "blowout/errors.hpp"
#include "blowout/magic_formula.hpp"
#include "blowout/params.hpp"
#include "blowout/tyres/slip_slopes.hpp"

namespace blowout {

struct MagicFormulaTyre {
  // The scenario's name for it (tyre.*.model), its name in titles, and whether it reads
  // a .tir file (tyre.*.tir_file).
  static constexpr TyreModel kModel = TyreModel::MagicFormula;
  static constexpr const char* kLabel = "Magic Formula";
  static constexpr bool kReadsTirFile = true;

  struct Wheel {
    const MagicFormulaCoeffs* c;
    bool mirrored;  // the tyre sits on the side opposite the file's TYRESIDE
    double R, f_r;
  };
  using Slip = MfSlip;
  // Room for the burst tyre's coefficients in the middle of its ramp, made only there
  // (an evaluation outside the ramp does not initialise a coefficient set).
  struct Scratch {
    std::optional<MagicFormulaCoeffs> coeffs;
    Wheel wheel;
  };

  MagicFormulaTyre(const TyreParams& p, const BlowoutParams& b, double road_friction_factor,
                   const NumericsParams& numerics = {})
      : ratio_kx(b.ratio_stiffness_x), ratio_ky(b.ratio_stiffness_y), ratio_mu(b.ratio_friction) {
    if (!p.mf)
      throw InputError(
          "a magic_formula tyre needs its coefficients (tir_file, or TyreParams::mf in C++)");
    nominal = std::make_shared<MagicFormulaCoeffs>(*p.mf);
    nominal->LMUX *= road_friction_factor;
    nominal->LMUY *= road_friction_factor;
    nominal->shapes = nullptr;  // never a copied set's tables
    if (numerics.mf_shape_tables) {
      shapes = mf_shapes_for(*nominal);
      nominal->shapes = shapes.get();
    }
    own_friction = mf_friction(*p.mf);
    R = p.rolling_radius_m;
    R_slope = R * (b.ratio_radius - 1);
    f_r = p.rolling_resistance;
    f_r_slope = f_r * (b.ratio_rolling_resistance - 1);
    burst = std::make_shared<MagicFormulaCoeffs>(*nominal);
    scale(1.0, *burst);
    const bool side_left = nominal->tyre_side_left;
    left_ = {nominal.get(), !side_left, R, f_r};
    right_ = {nominal.get(), side_left, R, f_r};
    burst_left_ = {burst.get(), !side_left, R + R_slope, f_r + f_r_slope};
    burst_right_ = {burst.get(), side_left, R + R_slope, f_r + f_r_slope};
  }

  // The burst tyre's coefficients at progress p: its factors applied to a copy of the
  // nominal set.
  void scale(double p, MagicFormulaCoeffs& out) const {
    out.LKX *= 1.0 + (ratio_kx - 1.0) * p;
    out.LKY *= 1.0 + (ratio_ky - 1.0) * p;
    out.LMUX *= 1.0 + (ratio_mu - 1.0) * p;
    out.LMUY *= 1.0 + (ratio_mu - 1.0) * p;
  }

  const Wheel& wheel(bool left, bool is_burst, double p, Scratch& scratch) const {
    const Wheel& w = left ? left_ : right_;
    if (!is_burst || p == 0.0) return w;
    if (p == 1.0) return left ? burst_left_ : burst_right_;
    scale(p, scratch.coeffs.emplace(*nominal));
    scratch.wheel = {&*scratch.coeffs, w.mirrored, R + R_slope * p, f_r + f_r_slope * p};
    return scratch.wheel;
  }
  static Slip slip(const Wheel& w, double sx, double sy) {
    return mf_slip(*w.c, sx, sy, w.mirrored);
  }
  static TyreForce at_load(const Wheel& w, const Slip& s, double Fz) {
    return mf_at_load(*w.c, s, Fz);
  }
  static bool load_free(const Wheel&, const Slip&, double) { return false; }
  static SlipSlopes slopes(const Wheel& w, const Slip&, double sx, double sy, double Fz) {
    SlipSlopes d;
    mf_fx_slip_derivatives(*w.c, sx, sy, Fz, w.mirrored, d.Fx_sx, d.Fx_sy);
    return d;
  }
  double cornering_stiffness(double Fz) const { return mf_cornering_stiffness(*nominal, Fz); }
  double friction() const { return own_friction; }

  // Shared, so that copies of a model stay cheap; never modified after construction.
  std::shared_ptr<MagicFormulaCoeffs> nominal, burst;
  std::shared_ptr<const MfShapes> shapes;  // the tables nominal and burst point to
  double ratio_kx, ratio_ky, ratio_mu;
  double own_friction;
  double R, R_slope, f_r, f_r_slope;
  // The wheels on each side, nominal and burst (the mirrored flag: left != TYRESIDE).
  Wheel left_, right_, burst_left_, burst_right_;
};

}  // namespace blowout
