#pragma once
// The Magic Formula tyre (PAC2002 / MF 5.2, steady state, no camber, no turn slip, no
// aligning moment; docs/model.md): a pure function of the coefficients of a .tir file,
// the slips and the load.
//
// Conventions. Our slips are sx (> 0 when braking) and sy (tan of the slip angle); the
// formula works in ISO-W with kappa = -sx and alpha = atan(sy), and its Fx, Fy are our
// forces on the vehicle in the wheel frame (Fx > 0 forward, Fy > 0 to the left; with the
// usual negative PKY1 a positive sy gives a negative Fy).
//
// A .tir describes a tyre on the side named by TYRESIDE; a tyre on the other side of the
// car is its mirror image ("mirrored"): Fx_m(kappa, alpha) = Fx(kappa, -alpha) and
// Fy_m(kappa, alpha) = -Fy(kappa, -alpha).
//
// Like the brush tyre, the evaluation is split in two stages: mf_slip() does the work
// that depends on the slips only, mf_at_load() the rest, once per load the load-transfer
// loop tries. Derivatives are exact: forward-mode automatic differentiation with the
// small dual-number type below (measured against Eigen's AutoDiffScalar in
// docs/performance.md). Nothing here allocates.
//
// Coefficients with shape tables attached (MagicFormulaCoeffs::shapes, mf_shapes.hpp: the
// simulation's tyres) take the shapes sin(C atan(...)), cos(C atan(...)) and atan from
// the tables, within 1.6e-14 of the formula, their derivatives those of the tables'
// polynomials; without, everything is the formula.
//
// Blow-out and road friction act through the scaling factors LKX, LKY, LMUX, LMUY: copy
// the coefficients and multiply those fields.

#include <cmath>
#include <limits>
#include <type_traits>

#include "blowout/mf_shapes.hpp"
#include "blowout/tyre.hpp"

namespace blowout {

// The sections of a .tir file the coefficients come from.
enum class MfSection { Dimension, Vertical, Scaling, Longitudinal, Lateral, Rolling };

constexpr const char* mf_section_name(MfSection s) {
  switch (s) {
    case MfSection::Dimension:
      return "DIMENSION";
    case MfSection::Vertical:
      return "VERTICAL";
    case MfSection::Scaling:
      return "SCALING_COEFFICIENTS";
    case MfSection::Longitudinal:
      return "LONGITUDINAL_COEFFICIENTS";
    case MfSection::Lateral:
      return "LATERAL_COEFFICIENTS";
    case MfSection::Rolling:
      return "ROLLING_COEFFICIENTS";
  }
  return "";
}

// Whether a .tir file must give the coefficient.
enum class MfField { Optional, Required };

// The coefficients of one .tir file that the model uses. Scaling factors default to 1,
// other coefficients to 0; FNOMIN and UNLOADED_RADIUS have no meaningful default.
struct MagicFormulaCoeffs {
  // [MODEL]
  bool tyre_side_left = true;  // TYRESIDE = 'LEFT' (the default) or 'RIGHT'
  // [DIMENSION], [VERTICAL]
  double UNLOADED_RADIUS = 0.0;  // m
  double FNOMIN = 0.0;           // N, nominal load
  // [SCALING_COEFFICIENTS]
  double LFZO = 1, LCX = 1, LMUX = 1, LEX = 1, LKX = 1, LHX = 1, LVX = 1;
  double LCY = 1, LMUY = 1, LEY = 1, LKY = 1, LHY = 1, LVY = 1;
  double LXAL = 1, LYKA = 1, LVYKA = 1;
  // [LONGITUDINAL_COEFFICIENTS]
  double PCX1 = 0, PDX1 = 0, PDX2 = 0, PEX1 = 0, PEX2 = 0, PEX3 = 0, PEX4 = 0;
  double PKX1 = 0, PKX2 = 0, PKX3 = 0, PHX1 = 0, PHX2 = 0, PVX1 = 0, PVX2 = 0;
  double RBX1 = 0, RBX2 = 0, RCX1 = 0, REX1 = 0, REX2 = 0, RHX1 = 0;
  // [LATERAL_COEFFICIENTS]
  double PCY1 = 0, PDY1 = 0, PDY2 = 0, PEY1 = 0, PEY2 = 0, PEY3 = 0;
  double PKY1 = 0, PKY2 = 0, PHY1 = 0, PHY2 = 0, PVY1 = 0, PVY2 = 0;
  double RBY1 = 0, RBY2 = 0, RBY3 = 0, RCY1 = 0, REY1 = 0, REY2 = 0, RHY1 = 0, RHY2 = 0;
  double RVY1 = 0, RVY2 = 0, RVY4 = 0, RVY5 = 0, RVY6 = 0;
  // [ROLLING_COEFFICIENTS]
  double QSY1 = 0;  // rolling resistance coefficient

  // Not from the file: the tables of this set's shape functions and its plan
  // (mf_shapes.hpp), which the simulation's tyre attaches; null: the formula is evaluated.
  // Valid for any copy whose coefficients other than LKX, LKY, LMUX, LMUY are those of
  // the set they were made for (the blow-out and the road change only those four).
  const MfShapes* shapes = nullptr;
  // Not a coefficient: the line of QSY1 in its file (0: not given), for the message
  // when QSY1 is taken as the rolling resistance and is out of that key's range.
  int qsy1_line = 0;

  // The field table: v(section, "NAME", member, required) for every numeric field, the
  // one place that names them. `Self` is MagicFormulaCoeffs or const MagicFormulaCoeffs.
  template <class Self, class V>
  static void visit_fields(Self& c, V&& v) {
    using S = MfSection;
    constexpr MfField O = MfField::Optional, R = MfField::Required;
    v(S::Dimension, "UNLOADED_RADIUS", c.UNLOADED_RADIUS, R);
    v(S::Vertical, "FNOMIN", c.FNOMIN, R);
    v(S::Scaling, "LFZO", c.LFZO, O);
    v(S::Scaling, "LCX", c.LCX, O);
    v(S::Scaling, "LMUX", c.LMUX, O);
    v(S::Scaling, "LEX", c.LEX, O);
    v(S::Scaling, "LKX", c.LKX, O);
    v(S::Scaling, "LHX", c.LHX, O);
    v(S::Scaling, "LVX", c.LVX, O);
    v(S::Scaling, "LCY", c.LCY, O);
    v(S::Scaling, "LMUY", c.LMUY, O);
    v(S::Scaling, "LEY", c.LEY, O);
    v(S::Scaling, "LKY", c.LKY, O);
    v(S::Scaling, "LHY", c.LHY, O);
    v(S::Scaling, "LVY", c.LVY, O);
    v(S::Scaling, "LXAL", c.LXAL, O);
    v(S::Scaling, "LYKA", c.LYKA, O);
    v(S::Scaling, "LVYKA", c.LVYKA, O);
    v(S::Longitudinal, "PCX1", c.PCX1, R);
    v(S::Longitudinal, "PDX1", c.PDX1, R);
    v(S::Longitudinal, "PDX2", c.PDX2, O);
    v(S::Longitudinal, "PEX1", c.PEX1, O);
    v(S::Longitudinal, "PEX2", c.PEX2, O);
    v(S::Longitudinal, "PEX3", c.PEX3, O);
    v(S::Longitudinal, "PEX4", c.PEX4, O);
    v(S::Longitudinal, "PKX1", c.PKX1, R);
    v(S::Longitudinal, "PKX2", c.PKX2, O);
    v(S::Longitudinal, "PKX3", c.PKX3, O);
    v(S::Longitudinal, "PHX1", c.PHX1, O);
    v(S::Longitudinal, "PHX2", c.PHX2, O);
    v(S::Longitudinal, "PVX1", c.PVX1, O);
    v(S::Longitudinal, "PVX2", c.PVX2, O);
    v(S::Longitudinal, "RBX1", c.RBX1, O);
    v(S::Longitudinal, "RBX2", c.RBX2, O);
    v(S::Longitudinal, "RCX1", c.RCX1, O);
    v(S::Longitudinal, "REX1", c.REX1, O);
    v(S::Longitudinal, "REX2", c.REX2, O);
    v(S::Longitudinal, "RHX1", c.RHX1, O);
    v(S::Lateral, "PCY1", c.PCY1, R);
    v(S::Lateral, "PDY1", c.PDY1, R);
    v(S::Lateral, "PDY2", c.PDY2, O);
    v(S::Lateral, "PEY1", c.PEY1, O);
    v(S::Lateral, "PEY2", c.PEY2, O);
    v(S::Lateral, "PEY3", c.PEY3, O);
    v(S::Lateral, "PKY1", c.PKY1, R);
    v(S::Lateral, "PKY2", c.PKY2, R);
    v(S::Lateral, "PHY1", c.PHY1, O);
    v(S::Lateral, "PHY2", c.PHY2, O);
    v(S::Lateral, "PVY1", c.PVY1, O);
    v(S::Lateral, "PVY2", c.PVY2, O);
    v(S::Lateral, "RBY1", c.RBY1, O);
    v(S::Lateral, "RBY2", c.RBY2, O);
    v(S::Lateral, "RBY3", c.RBY3, O);
    v(S::Lateral, "RCY1", c.RCY1, O);
    v(S::Lateral, "REY1", c.REY1, O);
    v(S::Lateral, "REY2", c.REY2, O);
    v(S::Lateral, "RHY1", c.RHY1, O);
    v(S::Lateral, "RHY2", c.RHY2, O);
    v(S::Lateral, "RVY1", c.RVY1, O);
    v(S::Lateral, "RVY2", c.RVY2, O);
    v(S::Lateral, "RVY4", c.RVY4, O);
    v(S::Lateral, "RVY5", c.RVY5, O);
    v(S::Lateral, "RVY6", c.RVY6, O);
    v(S::Rolling, "QSY1", c.QSY1, O);
  }
};

// A forward-mode dual number with N derivative components: v + sum d[i] eps_i.
template <int N>
struct Dual {
  double v = 0.0;
  double d[N] = {};

  Dual() = default;
  Dual(double value) : v(value) {}  // NOLINT: a constant converts implicitly
  static Dual variable(double value, int i) {
    Dual x(value);
    x.d[i] = 1.0;
    return x;
  }
  double value() const { return v; }

  // x -> f(x) with f'(x) = df.
  Dual chain(double f, double df) const {
    Dual r(f);
    for (int i = 0; i < N; ++i) r.d[i] = df * d[i];
    return r;
  }

  friend Dual operator-(const Dual& a) { return a.chain(-a.v, -1.0); }
  friend Dual operator+(const Dual& a, const Dual& b) {
    Dual r(a.v + b.v);
    for (int i = 0; i < N; ++i) r.d[i] = a.d[i] + b.d[i];
    return r;
  }
  friend Dual operator-(const Dual& a, const Dual& b) {
    Dual r(a.v - b.v);
    for (int i = 0; i < N; ++i) r.d[i] = a.d[i] - b.d[i];
    return r;
  }
  friend Dual operator*(const Dual& a, const Dual& b) {
    Dual r(a.v * b.v);
    for (int i = 0; i < N; ++i) r.d[i] = a.d[i] * b.v + a.v * b.d[i];
    return r;
  }
  friend Dual operator/(const Dual& a, const Dual& b) {
    const double inv = 1.0 / b.v, q = a.v * inv;
    Dual r(q);
    for (int i = 0; i < N; ++i) r.d[i] = (a.d[i] - q * b.d[i]) * inv;
    return r;
  }
  friend Dual operator+(const Dual& a, double b) { return a.chain(a.v + b, 1.0); }
  friend Dual operator+(double a, const Dual& b) { return b.chain(a + b.v, 1.0); }
  friend Dual operator-(const Dual& a, double b) { return a.chain(a.v - b, 1.0); }
  friend Dual operator-(double a, const Dual& b) { return b.chain(a - b.v, -1.0); }
  friend Dual operator*(const Dual& a, double b) { return a.chain(a.v * b, b); }
  friend Dual operator*(double a, const Dual& b) { return b.chain(a * b.v, a); }
  friend Dual operator/(const Dual& a, double b) { return a * (1.0 / b); }
  friend Dual operator/(double a, const Dual& b) {
    const double inv = 1.0 / b.v;
    return b.chain(a * inv, -a * inv * inv);
  }

  friend Dual sin(const Dual& a) { return a.chain(std::sin(a.v), std::cos(a.v)); }
  friend Dual cos(const Dual& a) { return a.chain(std::cos(a.v), -std::sin(a.v)); }
  friend Dual atan(const Dual& a) { return a.chain(std::atan(a.v), 1.0 / (1.0 + a.v * a.v)); }
  friend Dual exp(const Dual& a) {
    const double e = std::exp(a.v);
    return a.chain(e, e);
  }
  friend Dual sqrt(const Dual& a) {
    const double s = std::sqrt(a.v);
    return a.chain(s, 0.5 / s);
  }
};

namespace mf_detail {

// Whether a load carries force: Fz at least the smallest normal double (2.2e-308 N), not
// merely > 0. Below it the forces, about proportional to Fz, would be below it too, and
// the dual numbers' reciprocal of Dx = mux Fz overflows, so that Fx is not a number.
inline bool carries_load(double Fz) {
  return Fz >= std::numeric_limits<double>::min();
}

// How the force functions make and read an automatic-differentiation scalar. Another
// scalar type (the benchmark's Eigen::AutoDiffScalar) specialises it.
template <class AD>
struct AdTraits;

template <int N>
struct AdTraits<Dual<N>> {
  static Dual<N> variable(double v, int i) { return Dual<N>::variable(v, i); }
  static double derivative(const Dual<N>& x, int i) { return x.d[i]; }
  // f(x), given f and f' at x's value.
  static Dual<N> chain(const Dual<N>& x, double f, double df) { return x.chain(f, df); }
};

template <class T>
double value_of(const T& x) {
  if constexpr (std::is_arithmetic_v<T>)
    return x;
  else
    return x.value();
}

inline double sgn(double x) {
  return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0);
}

// A load-independent curvature as the formula forms it: E1 (1 - E_sign sgn) L, at most 1
// (Ex from PEX1, PEX4, LEX; Ey from PEY1, PEY3, LEY). The shape tables are made for the
// same numbers (mf_shapes.cpp).
inline double fixed_curvature(double E1, double E_sign, double sign, double L) {
  const double E = E1 * ((1.0 - E_sign * sign) * L);
  return E > 1.0 ? 1.0 : E;
}

// The terms c has (MfPlan): the same tests as the formula's, once per coefficient set
// where the set has tables (MfShapes::plan), else at every call.
inline MfPlan plan_of(const MagicFormulaCoeffs& c) {
  MfPlan p;
  p.formed = true;
  p.any_vyk = (c.RVY1 != 0.0 || c.RVY2 != 0.0) && c.RVY5 != 0.0 && c.RVY6 != 0.0 && c.LVYKA != 0;
  p.gxa_fixed = c.REX2 == 0.0;
  // With no load-dependent longitudinal coefficient and a fixed weight, Bx, Ex and SHx
  // do not depend on the load either.
  p.fx_linear = p.gxa_fixed && c.PDX2 == 0.0 && c.PEX2 == 0.0 && c.PEX3 == 0.0 && c.PKX2 == 0.0 &&
                c.PKX3 == 0.0 && c.PHX2 == 0.0 && c.PVX2 == 0.0;
  p.gyk_fixed = c.REY2 == 0.0 && c.RHY2 == 0.0;
  p.lean_load = p.fx_linear && p.gyk_fixed && c.PDY2 == 0.0 && c.PEY2 == 0.0 && c.PHY2 == 0.0 &&
                c.PVY2 == 0.0 && c.RVY2 == 0.0;
  return p;
}

// Ky's law, Ky = PKY1 Fz0' sin(2 atan(Fz / b)) LKY with b = PKY2 Fz0': since
// sin(2 atan(x)) = 2 x / (1 + x^2), Ky = k Fz / (b^2 + Fz^2) with k = 2 PKY1 Fz0' LKY b,
// this k (Fz0 = FNOMIN LFZO; the formula, the hand-written pass and the cornering
// stiffness form it alike).
inline double ky_numerator(const MagicFormulaCoeffs& c, double Fz0, double b) {
  return 2.0 * c.PKY1 * Fz0 * c.LKY * b;
}

// No tables: every shape from the formula.
inline const MfShapes kNoShapes{};
inline const MfShapes& shapes_of(const MagicFormulaCoeffs& c) {
  return c.shapes ? *c.shapes : kNoShapes;
}

// f(x) from the table tb where it has x (and tb is not null), else exact(x). T: double or
// an automatic-differentiation scalar.
template <class T, class Exact>
[[gnu::always_inline]] inline T tabulated(const MfShapeTable* tb, const T& x, Exact&& exact) {
  if (tb) {
    const double v = value_of(x), a = std::abs(v);
    if (a < MfShapeTable::kMax) {
      if constexpr (std::is_arithmetic_v<T>) {
        const double f = tb->value(a);
        return v < 0.0 && tb->odd ? -f : f;
      } else {
        double f, df;
        tb->value_slope(a, f, df);
        if (v < 0.0) {  // odd: f(x) = -p(|x|), f'(x) = p'(|x|); even: f = p, f' = -p'
          if (tb->odd)
            f = -f;
          else
            df = -df;
        }
        return AdTraits<T>::chain(x, f, df);
      }
    }
  }
  return exact(x);
}

// sin(C atan(x - E (x - atan x))), from tb if it has x.
template <class T, class CT, class ET>
[[gnu::always_inline]] inline T sine_shape(const MfShapeTable* tb, const CT& C, const T& x,
                                           const ET& E) {
  return tabulated(tb, x, [&](const T& bx) {
    using std::atan;
    using std::sin;
    return T(sin(C * atan(bx - E * (bx - atan(bx)))));
  });
}

// atan(x), from tb if it has x.
template <class T>
[[gnu::always_inline]] inline T atan_of(const MfShapeTable* tb, const T& x) {
  return tabulated(tb, x, [](const T& y) {
    using std::atan;
    return T(atan(y));
  });
}

// Below these bounds on their arguments, atan and cos are summed as their Taylor series
// (weight_shape): the first term left out is below 1e-24 of the sum.
inline constexpr double kAtanSeriesBound = 1e-3, kCosSeriesBound = 1e-2;

// atan(x) - x = -x^3/3 + x^5/5 - x^7/7 + ..., for |x| < kAtanSeriesBound.
template <class T>
T atan_minus_x_series(const T& x) {
  const T x2 = x * x;
  return -(x * x2) * (1.0 / 3 - x2 * (1.0 / 5 - x2 * (1.0 / 7)));
}

// cos(C atan(B x - E (B x - atan(B x)))), the weighting function's shape. Where B x is
// small (Gyk's denominator at the small shift RHY1 of most files: a fifth of the shapes
// in the benchmark's Magic Formula run) by the series above: the same value to within an
// ulp, for less than two atan and a cos (tests/test_magic_formula.cpp;
// docs/performance.md).
template <class T>
T weight_shape_formula(const T& C, const T& Bx, const T& E) {
  using std::atan;
  using std::cos;
  if (!(std::abs(value_of(Bx)) < kAtanSeriesBound)) return cos(C * atan(Bx - E * (Bx - atan(Bx))));
  const T y = Bx + E * atan_minus_x_series(Bx);  // B x - E (B x - atan(B x))
  const T phi = std::abs(value_of(y)) < kAtanSeriesBound ? T(y + atan_minus_x_series(y)) : atan(y);
  const T u = C * phi;
  if (!(std::abs(value_of(u)) < kCosSeriesBound)) return cos(u);
  const T u2 = u * u;  // cos(u) = 1 - u^2/2 + u^4/24 - u^6/720 + u^8/40320 - ...
  return 1.0 - u2 * (0.5 - u2 * (1.0 / 24 - u2 * (1.0 / 720 - u2 * (1.0 / 40320))));
}

// The same shape from tb (a cosine-shape table for C and E) where it has Bx.
template <class T>
[[gnu::always_inline]] inline T weight_shape(const MfShapeTable* tb, const T& C, const T& Bx,
                                             const T& E) {
  return tabulated(tb, Bx, [&](const T& y) { return weight_shape_formula<T>(C, y, E); });
}

// The work that depends on the slips only. S: double, or a dual number when the
// derivatives with respect to the slips are wanted.
template <class S>
struct SlipStage {
  S kappa{}, alpha{};  // ISO-W slips of the unmirrored tyre (alpha already mirrored)
  S bxa{};             // RBX1 cos(atan(RBX2 kappa)) LXAL
  S byk{};             // RBY1 cos(atan(RBY2 (alpha - RBY3))) LYKA
  S cos_rvy4{};        // cos(atan(RVY4 alpha))
  S sin_rvy56{};       // sin(RVY5 atan(RVY6 kappa)) LVYKA
  S gxa{}, gyk{};      // the weights, when they do not depend on the load
  bool gxa_fixed = false, gyk_fixed = false;
  // Fx / Fz, when Fx is proportional to the load (no load-dependent longitudinal
  // coefficient and a fixed weight: then Bx, Ex and SHx do not depend on it either).
  S fx_per_load{};
  bool fx_linear = false;
  double fy_sign = 1.0;  // -1 when mirrored
  bool any_vyk = false;  // whether SVyk can be non-zero
  // Whether Fy depends on the load through Dy = muy Fz, Ky and SVy = PVY1 Fz only (no
  // dfz term, a fixed weight) and Fx is proportional to it, and the set has an MfShapes
  // attached (its shapes from tables where it has them): lean_at_load applies.
  bool lean = false;
  // With lean: what lean_at_load needs that does not depend on the load, formed once
  // here rather than at every load the loop tries (the same operations, the same numbers).
  // Only in the simulation's stage (S = double).
  struct Lean {
    double ay = 0, Cy = 0, muy = 0, Ey = 0, sv = 0, bb = 0, by_num = 0, vyk = 0;
    const MfShapeTable* fy = nullptr;
  };
  struct NoLean {};
  [[no_unique_address]] std::conditional_t<std::is_same_v<S, double>, Lean, NoLean> ln;
};

// Lateral = false: the longitudinal part only (the lateral fields stay zero), for the
// derivatives of Fx alone.
template <class S, bool Lateral = true>
SlipStage<S> slip_stage(const MagicFormulaCoeffs& c, const S& kappa, const S& alpha_in,
                        bool mirrored) {
  using std::atan;
  using std::sin;
  using std::sqrt;
  const MfShapes& sh = shapes_of(c);
  // The tables' plan where they have one: it holds for c as long as c differs from the
  // set it was made for in LKX, LKY, LMUX, LMUY only (MagicFormulaCoeffs::shapes).
  const MfPlan plan = c.shapes && c.shapes->plan.formed ? c.shapes->plan : plan_of(c);
  SlipStage<S> s;
  s.kappa = kappa;
  s.alpha = mirrored ? S(-alpha_in) : alpha_in;
  s.fy_sign = mirrored ? -1.0 : 1.0;
  // cos(atan(x)) = 1 / sqrt(1 + x^2)
  const S u = c.RBX2 * kappa;
  s.bxa = (c.RBX1 * c.LXAL) / sqrt(1.0 + u * u);
  if constexpr (Lateral) {
    const S w = c.RBY2 * (s.alpha - c.RBY3);
    s.byk = (c.RBY1 * c.LYKA) / sqrt(1.0 + w * w);
    s.any_vyk = plan.any_vyk;
  }
  if (s.any_vyk) {
    const S r = c.RVY4 * s.alpha;
    s.cos_rvy4 = 1.0 / sqrt(1.0 + r * r);
    s.sin_rvy56 = c.LVYKA * tabulated(sh.vyk, S(c.RVY6 * kappa), [&](const S& z) {
                    return S(sin(c.RVY5 * atan(z)));  // the sine shape with E = 0
                  });
  }
  // Gxa depends on the load through Exa = REX1 + REX2 dfz only; Gyk through Eyk and SHyk.
  const S Cxa(c.RCX1), Cyk(c.RCY1);
  if (plan.gxa_fixed) {
    s.gxa_fixed = true;
    const S Exa(c.REX1);
    s.gxa = weight_shape<S>(sh.gxa, Cxa, s.bxa * (s.alpha + c.RHX1), Exa) /
            weight_shape<S>(sh.gxa, Cxa, s.bxa * c.RHX1, Exa);
  }
  // With no load-dependent longitudinal coefficient, Fx0 = Fz (mux sin(Cx atan(Bx kx -
  // Ex (Bx kx - atan(Bx kx)))) + PVX1 LVX LMUX) with Bx = PKX1 LKX / (Cx mux): computed
  // once here, the load stage only multiplies.
  if (plan.fx_linear) {
    s.fx_linear = true;
    const S kx = kappa + c.PHX1 * c.LHX;
    const double Cx = c.PCX1 * c.LCX, mux = c.PDX1 * c.LMUX;
    const double Ex = fixed_curvature(c.PEX1, c.PEX4, sgn(value_of(kx)), c.LEX);
    S unit = S(c.PVX1 * (c.LVX * c.LMUX));
    if (Cx * mux != 0.0) {
      const double Bx = c.PKX1 * c.LKX / (Cx * mux);
      const S bk = Bx * kx;
      unit = mux * sine_shape<S>(sh.fx[value_of(kx) < 0.0], Cx, bk, Ex) + unit;
    }
    s.fx_per_load = s.gxa * unit;
  }
  if (Lateral && plan.gyk_fixed) {
    s.gyk_fixed = true;
    const S Eyk(c.REY1);
    s.gyk = weight_shape<S>(sh.gyk, Cyk, s.byk * (kappa + c.RHY1), Eyk) /
            weight_shape<S>(sh.gyk, Cyk, s.byk * c.RHY1, Eyk);
  }
  // With an MfShapes attached only: without, the evaluation is the formula's as it was.
  s.lean = std::is_same_v<S, double> && Lateral && c.shapes && plan.lean_load;
  if constexpr (std::is_same_v<S, double>)
    if (s.lean) {
      auto& l = s.ln;
      const double Fz0 = c.FNOMIN * c.LFZO;
      l.ay = s.alpha + c.PHY1 * c.LHY;
      l.Cy = c.PCY1 * c.LCY;
      l.muy = c.PDY1 * c.LMUY;
      l.Ey = fixed_curvature(c.PEY1, c.PEY3, sgn(l.ay), c.LEY);
      l.sv = c.PVY1 * (c.LVY * c.LMUY);  // SVy / Fz
      // By = Ky / (Cy Dy) = by_num / q with q = b^2 + Fz^2 (Ky's law in lateral_stage)
      const double b = c.PKY2 * Fz0;
      l.bb = b * b;
      // (0 where Cy muy is: then Cy Dy is too, and the pass does not use it)
      if (l.Cy * l.muy != 0.0) l.by_num = ky_numerator(c, Fz0, b) / (l.Cy * l.muy);
      if (s.any_vyk) l.vyk = c.RVY1 * (s.cos_rvy4 * s.sin_rvy56);  // SVyk / Dy
      l.fy = sh.fy[l.ay < 0.0];
    }
  return s;
}

// at_load for a lean slip stage (s.lean), by hand: the same function as load_stage with
// its dfz terms zero, without the dual numbers. Fz > 0.
inline TyreForce lean_at_load(const SlipStage<double>& s, double Fz) {
  const auto& l = s.ln;
  const double Dy = l.muy * Fz;
  double Fy0 = l.sv * Fz, dFy0 = l.sv;
  if (l.Cy * Dy != 0.0) {
    // By = by_num / q, so dBy/dFz = -By 2 Fz / q.
    const double q = l.bb + Fz * Fz;
    const double By = l.by_num / q;
    const double x = By * l.ay;
    const Dual<1> shape = sine_shape<Dual<1>>(l.fy, l.Cy, Dual<1>::variable(x, 0), Dual<1>(l.Ey));
    Fy0 += Dy * shape.v;
    dFy0 += l.muy * shape.v - Dy * shape.d[0] * x * (2.0 * Fz / q);
  }
  double Fy = s.gyk * Fy0, dFy = s.gyk * dFy0;
  if (s.any_vyk) {
    Fy += Dy * l.vyk;
    dFy += l.muy * l.vyk;
  }
  return {s.fx_per_load * Fz, s.fy_sign * Fy, s.fx_per_load, s.fy_sign * dFy};
}

// Fy at load Fz > 0, already mirrored: the pure lateral slip, its weight and SVyk.
template <class R, class S, class F>
void lateral_stage(const MagicFormulaCoeffs& c, const SlipStage<S>& s, const F& Fz, const F& dfz,
                   R& Fy) {
  using std::atan;
  using std::sin;
  const double Fz0 = c.FNOMIN * c.LFZO;
  // Pure lateral slip (gamma = 0).
  const F SHy = (c.PHY1 + c.PHY2 * dfz) * c.LHY;
  const R ay = s.alpha + SHy;
  const double Cy = c.PCY1 * c.LCY;
  const F muy = (c.PDY1 + c.PDY2 * dfz) * c.LMUY;
  const F Dy = muy * Fz;
  F Ey = (c.PEY1 + c.PEY2 * dfz) * ((1.0 - c.PEY3 * sgn(value_of(ay))) * c.LEY);
  if (value_of(Ey) > 1.0) Ey = F(1.0);
  // Ky's law (ky_numerator).
  const double b = c.PKY2 * Fz0;
  const F Ky = ky_numerator(c, Fz0, b) * Fz / (b * b + Fz * Fz);
  const F SVy = Fz * (c.PVY1 + c.PVY2 * dfz) * (c.LVY * c.LMUY);
  const F CyDy = Cy * Dy;
  R Fy0 = R(SVy);
  if (value_of(CyDy) != 0.0) {
    const F By = Ky / CyDy;
    const R ba = By * ay;
    Fy0 = Dy * sine_shape<R>(shapes_of(c).fy[value_of(ay) < 0.0], Cy, ba, Ey) + SVy;
  }

  // Combined slip.
  if (s.gyk_fixed) {
    Fy = s.gyk * Fy0;
  } else {
    const R Cyk(c.RCY1);
    const R SHyk = c.RHY1 + c.RHY2 * dfz;
    const R Eyk = c.REY1 + c.REY2 * dfz;
    const R byk(s.byk);
    const MfShapeTable* tb = shapes_of(c).gyk;  // null when Eyk depends on the load
    Fy = weight_shape<R>(tb, Cyk, byk * (s.kappa + SHyk), Eyk) /
         weight_shape<R>(tb, Cyk, byk * SHyk, Eyk) * Fy0;
  }
  if (s.any_vyk) {
    // SVyk = muy Fz (RVY1 + RVY2 dfz) cos(atan(RVY4 alpha)) sin(RVY5 atan(RVY6 kappa)) LVYKA
    Fy = Fy + Dy * (c.RVY1 + c.RVY2 * dfz) * (s.cos_rvy4 * s.sin_rvy56);
  }
  Fy = s.fy_sign * Fy;
}

// The forces at load Fz > 0 (ISO-W Fx, and Fy already mirrored). F: the type of Fz
// (double, or a dual number for the load derivative); R: the type of the results (the
// common type of S and F).
// Lateral = false: Fx only (Fy is left as it is; s from slip_stage<S, false>).
template <class R, class S, class F, bool Lateral = true>
void load_stage(const MagicFormulaCoeffs& c, const SlipStage<S>& s, const F& Fz, R& Fx, R& Fy) {
  using std::atan;
  using std::exp;
  using std::sin;
  const double Fz0 = c.FNOMIN * c.LFZO;
  const F dfz = (Fz - Fz0) / Fz0;

  // Pure longitudinal slip.
  R Fx0{};
  if (s.fx_linear) {
    Fx = s.fx_per_load * Fz;
  } else {
    const F SHx = (c.PHX1 + c.PHX2 * dfz) * c.LHX;
    const R kx = s.kappa + SHx;
    const double Cx = c.PCX1 * c.LCX;
    const F mux = (c.PDX1 + c.PDX2 * dfz) * c.LMUX;
    const F Dx = mux * Fz;
    F Ex =
        (c.PEX1 + c.PEX2 * dfz + c.PEX3 * dfz * dfz) * ((1.0 - c.PEX4 * sgn(value_of(kx))) * c.LEX);
    if (value_of(Ex) > 1.0) Ex = F(1.0);
    F Kx = Fz * (c.PKX1 + c.PKX2 * dfz) * c.LKX;
    if (c.PKX3 != 0.0) Kx = Kx * exp(c.PKX3 * dfz);
    const F SVx = Fz * (c.PVX1 + c.PVX2 * dfz) * (c.LVX * c.LMUX);
    const F CxDx = Cx * Dx;
    Fx0 = R(SVx);
    if (value_of(CxDx) != 0.0) {  // Dx sin(...) -> 0 as Dx -> 0
      const F Bx = Kx / CxDx;
      const R bk = Bx * kx;
      Fx0 = Dx * sine_shape<R>(shapes_of(c).fx[value_of(kx) < 0.0], Cx, bk, Ex) + SVx;
    }
  }

  if constexpr (Lateral) lateral_stage<R>(c, s, Fz, dfz, Fy);
  // Combined slip.
  if (s.fx_linear) {
    // Fx is done: s.fx_per_load includes the weight.
  } else if (s.gxa_fixed) {
    Fx = s.gxa * Fx0;
  } else {
    const R Cxa(c.RCX1);
    const R Exa = c.REX1 + c.REX2 * dfz;
    const R bxa(s.bxa);
    const MfShapeTable* tb = shapes_of(c).gxa;  // null when Exa depends on the load
    Fx = weight_shape<R>(tb, Cxa, bxa * (s.alpha + c.RHX1), Exa) /
         weight_shape<R>(tb, Cxa, bxa * c.RHX1, Exa) * Fx0;
  }
}

// Fx, Fy and their derivatives with respect to Fz, with the scalar type AD (one
// derivative component).
template <class AD, class S>
TyreForce at_load(const MagicFormulaCoeffs& c, const SlipStage<S>& s, double Fz) {
  if (!carries_load(Fz)) return {};
  // The simulation's scalar only: the benchmark's other AD types measure the general stage.
  if constexpr (std::is_same_v<S, double> && std::is_same_v<AD, Dual<1>>)
    if (s.lean) return lean_at_load(s, Fz);
  const AD fz = AdTraits<AD>::variable(Fz, 0);
  AD Fx, Fy;
  load_stage<AD>(c, s, fz, Fx, Fy);
  return {value_of(Fx), value_of(Fy), AdTraits<AD>::derivative(Fx, 0),
          AdTraits<AD>::derivative(Fy, 0)};
}

// The partial derivatives of our Fx, Fy with respect to our sx, sy, with the scalar type
// AD (two derivative components).
template <class AD>
void slip_derivatives(const MagicFormulaCoeffs& c, double sx, double sy, double Fz, bool mirrored,
                      double& Fx_sx, double& Fx_sy, double& Fy_sx, double& Fy_sy) {
  using std::atan;
  Fx_sx = Fx_sy = Fy_sx = Fy_sy = 0.0;
  if (!carries_load(Fz)) return;
  const AD kappa = -AdTraits<AD>::variable(sx, 0);
  const AD alpha = atan_of(shapes_of(c).atan, AdTraits<AD>::variable(sy, 1));
  const SlipStage<AD> s = slip_stage<AD>(c, kappa, alpha, mirrored);
  AD Fx, Fy;
  load_stage<AD>(c, s, Fz, Fx, Fy);
  Fx_sx = AdTraits<AD>::derivative(Fx, 0);
  Fx_sy = AdTraits<AD>::derivative(Fx, 1);
  Fy_sx = AdTraits<AD>::derivative(Fy, 0);
  Fy_sy = AdTraits<AD>::derivative(Fy, 1);
}

// The partial derivatives of our Fx alone with respect to our sx, sy (what the
// Jacobian needs): the lateral force is not computed.
template <class AD>
void fx_slip_derivatives(const MagicFormulaCoeffs& c, double sx, double sy, double Fz,
                         bool mirrored, double& Fx_sx, double& Fx_sy) {
  using std::atan;
  Fx_sx = Fx_sy = 0.0;
  if (!carries_load(Fz)) return;
  const AD kappa = -AdTraits<AD>::variable(sx, 0);
  const AD alpha = atan_of(shapes_of(c).atan, AdTraits<AD>::variable(sy, 1));
  const SlipStage<AD> s = slip_stage<AD, false>(c, kappa, alpha, mirrored);
  AD Fx, Fy;
  load_stage<AD, AD, double, false>(c, s, Fz, Fx, Fy);
  Fx_sx = AdTraits<AD>::derivative(Fx, 0);
  Fx_sy = AdTraits<AD>::derivative(Fx, 1);
}

}  // namespace mf_detail

// One tyre at given slips: the load-independent part of the formula.
using MfSlip = mf_detail::SlipStage<double>;

// sx > 0 is braking slip, sy = tan(slip angle); mirrored: the tyre sits on the side
// opposite the file's TYRESIDE.
inline MfSlip mf_slip(const MagicFormulaCoeffs& c, double sx, double sy, bool mirrored) {
  return mf_detail::slip_stage<double>(c, -sx, mf_detail::atan_of(mf_detail::shapes_of(c).atan, sy),
                                       mirrored);
}

// Forces on the vehicle in the wheel frame (N) at load Fz (N) and their exact
// derivatives with respect to Fz. Fz <= 0 gives all zeros (and so does a load below the
// smallest normal double, mf_detail::carries_load).
inline TyreForce mf_at_load(const MagicFormulaCoeffs& c, const MfSlip& s, double Fz) {
  return mf_detail::at_load<Dual<1>>(c, s, Fz);
}

inline TyreForce mf_force(const MagicFormulaCoeffs& c, double sx, double sy, double Fz,
                          bool mirrored = false) {
  return mf_at_load(c, mf_slip(c, sx, sy, mirrored), Fz);
}

// Partial derivatives of our Fx, Fy with respect to our sx, sy (N per unit slip).
struct MfSlipDerivatives {
  double Fx_sx, Fx_sy, Fy_sx, Fy_sy;
};

inline MfSlipDerivatives mf_slip_derivatives(const MagicFormulaCoeffs& c, double sx, double sy,
                                             double Fz, bool mirrored) {
  MfSlipDerivatives d;
  mf_detail::slip_derivatives<Dual<2>>(c, sx, sy, Fz, mirrored, d.Fx_sx, d.Fx_sy, d.Fy_sx, d.Fy_sy);
  return d;
}

// dFx/dsx and dFx/dsy alone (the same values as mf_slip_derivatives' Fx_sx, Fx_sy).
inline void mf_fx_slip_derivatives(const MagicFormulaCoeffs& c, double sx, double sy, double Fz,
                                   bool mirrored, double& Fx_sx, double& Fx_sy) {
  mf_detail::fx_slip_derivatives<Dual<2>>(c, sx, sy, Fz, mirrored, Fx_sx, Fx_sy);
}

// |Ky| at load Fz (N/rad): the cornering stiffness of the linear range. 0 for Fz <= 0.
inline double mf_cornering_stiffness(const MagicFormulaCoeffs& c, double Fz) {
  if (!mf_detail::carries_load(Fz)) return 0.0;
  const double Fz0 = c.FNOMIN * c.LFZO;
  const double b = c.PKY2 * Fz0;
  return std::abs(mf_detail::ky_numerator(c, Fz0, b) * Fz / (b * b + Fz * Fz));
}

// |PDY1| LMUY: the lateral friction coefficient at the nominal load (dfz = 0).
inline double mf_friction(const MagicFormulaCoeffs& c) {
  return std::abs(c.PDY1) * c.LMUY;
}

}  // namespace blowout
