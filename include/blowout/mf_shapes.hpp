#pragma once
// The Magic Formula's shape functions as piecewise polynomials: the same values as the
// composition of atan, sin and cos to within 1.6e-14 (checked when each table is built;
// within 2.1e-15 for the shipped file's shapes), for a fraction of the time (docs/model.md, "How
// the simulation evaluates it"; docs/performance.md, "Shape tables").
//
// Every force of the formula is a scale times one of a few functions of one argument,
// whose shape factor C and curvature E do not change with the load (when the file has no
// load-dependent E), the blow-out or the road (those act on the scaling factors LKX, LKY,
// LMUX, LMUY: on B and D, not on C and E):
//
//   sine shape    f(x) = sin(C atan(x - E (x - atan x)))    (Fx0, Fy0, SVyk's sin(RVY5 atan))
//   cosine shape  f(x) = cos(C atan(x - E (x - atan x)))    (the weights Gxa, Gyk)
//   atan          f(x) = atan(x)                           (the slip angle)
//
// A table holds f on 0 <= x < kMax as polynomials of degree kDegree, one per segment:
// kSegmentBits bits of the mantissa of 1 + x pick the segment, so segments are 2^-5 wide
// below x = 1 and double in width with each octave of 1 + x (the functions get smoother
// away from 0). Negative x by symmetry (sine shapes and atan are odd, cosine shapes
// even); |x| >= kMax (or NaN) is left to the formula.
#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

namespace blowout {

struct MagicFormulaCoeffs;

struct MfShapeTable {
  enum class Kind { Sine, Cosine, Atan };
  static constexpr int kSegmentBits = 5, kOctaves = 8, kDegree = 7;
  static constexpr int kSegments = kOctaves << kSegmentBits;
  static constexpr double kMax = double((1 << kOctaves) - 1);
  // f(x) = sum_k c[k] (x - mid)^k on the segment.
  struct Segment {
    double mid;
    double c[kDegree + 1];
  };

  Kind kind;
  double C, E;
  bool odd;  // f(-x) = -f(x); else f(-x) = f(x)
  Segment seg[kSegments];

  // The exact function (the formula), for the fits, the checks and |x| >= kMax.
  static double exact(Kind kind, double C, double E, double x);

  // Segment k's lower end and width (short binary fractions: exact in double).
  static double segment_width(int k) { return std::ldexp(1.0, (k >> kSegmentBits) - kSegmentBits); }
  static double segment_start(int k) {
    return std::ldexp(1.0, k >> kSegmentBits) + (k & ((1 << kSegmentBits) - 1)) * segment_width(k) -
           1.0;
  }
  static int index(double a) {  // 0 <= a < kMax
    const std::uint64_t bits = std::bit_cast<std::uint64_t>(1.0 + a);
    return static_cast<int>(bits >> (52 - kSegmentBits)) - (1023 << kSegmentBits);
  }
  // f(a), 0 <= a < kMax. Estrin's scheme: half the latency of Horner's (the load loop
  // waits for it).
  [[gnu::always_inline]] double value(double a) const {
    static_assert(kDegree == 7, "the schemes below are written for degree 7");
    const Segment& s = seg[index(a)];
    const double t = a - s.mid, t2 = t * t, t4 = t2 * t2;
    const double* c = s.c;
    return ((c[0] + c[1] * t) + (c[2] + c[3] * t) * t2) +
           ((c[4] + c[5] * t) + (c[6] + c[7] * t) * t2) * t4;
  }
  // f(a) and f'(a), 0 <= a < kMax.
  [[gnu::always_inline]] void value_slope(double a, double& f, double& df) const {
    const Segment& s = seg[index(a)];
    const double t = a - s.mid, t2 = t * t, t4 = t2 * t2;
    const double* c = s.c;
    f = ((c[0] + c[1] * t) + (c[2] + c[3] * t) * t2) +
        ((c[4] + c[5] * t) + (c[6] + c[7] * t) * t2) * t4;
    df = ((c[1] + 2.0 * c[2] * t) + (3.0 * c[3] + 4.0 * c[4] * t) * t2) +
         ((5.0 * c[5] + 6.0 * c[6] * t) + 7.0 * c[7] * t2) * t4;
  }
};

// Which terms of the formula a set of coefficients has: what the evaluation would
// otherwise work out from the coefficients at every call (magic_formula.hpp, plan_of).
// It reads 19 coefficients (RVY1, RVY2, RVY5, RVY6, LVYKA and the load dependences
// PDX2, PEX2, PEX3, PKX2, PKX3, PHX2, PVX2, REX2, REY2, RHY2, PDY2, PEY2, PHY2, PVY2),
// none of the four scaling factors the blow-out and the road change.
struct MfPlan {
  bool formed = false;     // made by plan_of (a default MfPlan is not used)
  bool any_vyk = false;    // SVyk can be non-zero
  bool gxa_fixed = false;  // Gxa does not depend on the load (REX2 = 0)
  bool fx_linear = false;  // with gxa_fixed, Fx0 is proportional to the load
  bool gyk_fixed = false;  // Gyk does not depend on the load (REY2 = RHY2 = 0)
  // With fx_linear and gyk_fixed, Fy depends on the load through Dy, Ky and SVy only:
  // with tables, the hand-written load pass applies (SlipStage::lean).
  bool lean_load = false;
  bool operator==(const MfPlan&) const = default;
};

// The tables for one set of coefficients; null where the formula is evaluated instead (a
// load-dependent E, or a table that failed its accuracy check).
struct MfShapes {
  const MfShapeTable* atan = nullptr;  // the slip angle, atan(sy)
  const MfShapeTable* fx[2] = {};      // Fx0's sine shape for kx >= 0 and kx < 0 (PEX4)
  const MfShapeTable* fy[2] = {};      // Fy0's for alpha + SHy >= 0 and < 0 (PEY3)
  const MfShapeTable* gxa = nullptr;   // Gxa's cosine shape (RCX1, REX1)
  const MfShapeTable* gyk = nullptr;   // Gyk's (RCY1, REY1)
  const MfShapeTable* vyk = nullptr;   // SVyk's sin(RVY5 atan(.))
  MfPlan plan;                         // the set's plan, formed with the tables
  std::vector<std::shared_ptr<const MfShapeTable>> owned;
};

// The tables of c's shapes, and c's plan. Each table is built once per process for its
// (kind, C, E) and shared (a sweep's runs reuse them); building one takes about 0.3-0.5
// ms. Thread-safe. A non-finite C or E gets no table. The result serves c and its copies
// that differ from c in LKX, LKY, LMUX, LMUY only (MagicFormulaCoeffs::shapes).
std::shared_ptr<const MfShapes> mf_shapes_for(const MagicFormulaCoeffs& c);

}  // namespace blowout
