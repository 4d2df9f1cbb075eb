#pragma once
// The tyre seam: the tyre models an axle can have, chosen by value. The vehicle asks a
// tyre model only what this concept lists, through one std::visit per evaluation into
// a template (no virtual call, no allocation):
//
//   struct T {
//     struct Wheel;    // one wheel's coefficients at an instant; has R (rolling radius,
//                      // m) and f_r (rolling resistance coefficient)
//     struct Slip;     // the load-independent work at a slip (trivially destructible:
//                      // the vehicle builds it in place, in uninitialised storage)
//     struct Scratch;  // room for the burst wheel's coefficients in the middle of its ramp
//     T(const TyreParams&, const BlowoutParams&, double road_friction_factor,
//       const NumericsParams&);
//     // The left or right wheel of the axle at blow-out progress p (0..1; only the
//     // burst wheel follows the ramp): the tyre's own, or one made in the scratch.
//     const Wheel& wheel(bool left, bool burst, double p, Scratch&) const;
//     static Slip slip(const Wheel&, double sx, double sy);
//     // Fx, Fy on the vehicle (wheel frame, N) and their load derivatives at load Fz.
//     static TyreForce at_load(const Wheel&, const Slip&, double Fz);
//     // Whether the forces do not depend on the load at Fz (the load loop is then done).
//     static bool load_free(const Wheel&, const Slip&, double Fz);
//     // dFx/dsx and dFx/dsy at (sx, sy, Fz), N (the stiff part of the Jacobian).
//     static SlipSlopes slopes(const Wheel&, const Slip&, double sx, double sy, double Fz);
//     double cornering_stiffness(double Fz) const;  // N/rad, one nominal tyre at Fz
//     double friction() const;  // the tyre's own friction (no road factor), for controllers
//   };
//
// Adding a model: a header under tyres/ with such a struct, its alternative and its case
// below, its name in params.hpp's TyreModel and kTyreModelChoices (the scenario's
// tyre.*.model) with its keys in TyreParams' field list, and, if it reads a file of its
// own, its reading in scenario.cpp's resolve_tyre (today: the .tir file of every model
// that is not the brush). The vehicle is not edited.
#include <variant>

#include "blowout/params.hpp"
#include "blowout/tyres/brush_tyre.hpp"
#include "blowout/tyres/magic_formula_tyre.hpp"

namespace blowout {

using AxleTyre = std::variant<BrushTyre, MagicFormulaTyre>;

// The axle's tyre model as the scenario names it. Throws InputError for a Magic Formula
// tyre without coefficients.
inline AxleTyre make_axle_tyre(const TyreParams& tyre, const BlowoutParams& blowout,
                               double road_friction_factor, const NumericsParams& numerics) {
  switch (tyre.model) {
    case TyreModel::MagicFormula:
      return MagicFormulaTyre(tyre, blowout, road_friction_factor, numerics);
    case TyreModel::Brush:
      break;
  }
  return BrushTyre(tyre, blowout, road_friction_factor, numerics);
}

}  // namespace blowout
