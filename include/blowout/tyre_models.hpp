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
// Each model also names itself: kModel (its TyreModel, the scenario's tyre.*.model),
// kLabel (for titles) and kReadsTirFile (whether tyre.*.tir_file is its input).
// TyreModelType below is this list as a concept: AxleTyre's alternatives must satisfy it.
//
// Adding a model (docs/model.md, "Adding a tyre model"): a header under tyres/ with such a
// struct and its alternative in AxleTyre below; its TyreModel and its name in params.hpp's
// kTyreModelChoices; its keys in TyreParams' field list. Nothing else: the vehicle, the
// scenario loader and the CLI dispatch by these names (a choice without its alternative,
// or an alternative without its choice, does not compile).
#include <array>
#include <concepts>
#include <cstddef>
#include <iterator>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <variant>

#include "blowout/params.hpp"
#include "blowout/seam.hpp"
#include "blowout/tyres/brush_tyre.hpp"
#include "blowout/tyres/magic_formula_tyre.hpp"

namespace blowout {

// What the vehicle asks of a tyre model (the list above).
template <class T>
concept TyreModelType = requires(const T t, const typename T::Wheel& w,
                                 const typename T::Slip& slip, typename T::Scratch& scratch,
                                 bool side, double v) {
  { T::kModel } -> std::convertible_to<TyreModel>;
  { T::kLabel } -> std::convertible_to<const char*>;
  { T::kReadsTirFile } -> std::convertible_to<bool>;
  requires std::constructible_from<T, const TyreParams&, const BlowoutParams&, double,
                                   const NumericsParams&>;
  requires std::is_trivially_destructible_v<typename T::Slip>;
  { t.wheel(side, side, v, scratch) } -> std::same_as<const typename T::Wheel&>;
  { w.R } -> std::convertible_to<double>;
  { w.f_r } -> std::convertible_to<double>;
  { T::slip(w, v, v) } -> std::same_as<typename T::Slip>;
  { T::at_load(w, slip, v) } -> std::same_as<TyreForce>;
  { T::load_free(w, slip, v) } -> std::same_as<bool>;
  { T::slopes(w, slip, v, v, v) } -> std::same_as<SlipSlopes>;
  { t.cornering_stiffness(v) } -> std::convertible_to<double>;
  { t.friction() } -> std::convertible_to<double>;
};

// The axle's variant: an alternative that is not a TyreModelType fails here, naming the
// member it lacks.
template <TyreModelType... T>
using AxleTyreVariant = std::variant<T...>;

using AxleTyre = AxleTyreVariant<BrushTyre, MagicFormulaTyre>;

// Each alternative's TyreModel, in AxleTyre's order.
inline constexpr auto kAxleTyreModels =
    alternative_tags<AxleTyre>([]<class T>() { return T::kModel; });
static_assert(choices_match_alternatives(kAxleTyreModels, kTyreModelChoices),
              "kTyreModelChoices and AxleTyre must name the same tyre models, each once");

// The axle's tyre model as the scenario names it. Throws InputError for a Magic Formula
// tyre without coefficients.
inline AxleTyre make_axle_tyre(const TyreParams& tyre, const BlowoutParams& blowout,
                               double road_friction_factor, const NumericsParams& numerics) {
  std::optional<AxleTyre> t = make_alternative<AxleTyre>(
      index_of_tag(kAxleTyreModels, tyre.model), tyre, blowout, road_friction_factor, numerics);
  if (!t) throw std::logic_error("tyre model without its alternative");  // excluded above
  return std::move(*t);
}

// Whether the model m reads a .tir file (tyre.*.tir_file).
inline bool reads_tir_file(TyreModel m) {
  static constexpr auto reads = []<std::size_t... I>(std::index_sequence<I...>) {
    return std::array<bool, sizeof...(I)>{
        std::variant_alternative_t<I, AxleTyre>::kReadsTirFile...};
  }
  (std::make_index_sequence<std::variant_size_v<AxleTyre>>());
  return reads[index_of_tag(kAxleTyreModels, m)];  // every TyreModel has one (above)
}

// The axle tyre's name for titles ("brush", "Magic Formula").
inline const char* tyre_label(const AxleTyre& t) {
  return std::visit([](const auto& m) { return std::decay_t<decltype(m)>::kLabel; }, t);
}

}  // namespace blowout
