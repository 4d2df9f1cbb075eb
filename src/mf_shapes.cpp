// The Magic Formula's shape tables (mf_shapes.hpp): each segment's polynomial
// interpolates the function at the Chebyshev points of the segment; a table whose values
// at 9 points a segment differ from the function by more than kTolerance is not used.
#include "blowout/mf_shapes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <mutex>
#include <numbers>
#include <tuple>

#include "blowout/magic_formula.hpp"

namespace blowout {

namespace {

using Kind = MfShapeTable::Kind;
constexpr int kN = MfShapeTable::kDegree + 1;
// The largest difference from the formula a table may have at its check points (its
// values are at most pi / 2 in size). The formula's own rounding reaches 1e-14 where E is near 1 (x
// - E (x - atan x) cancels), and the fit at the shapes of the usual files (C 1 to 2, E -2 to 1) is
// within 2e-15 to 6e-15 of the function.
constexpr double kTolerance = 1.2e-14;
// Points a segment where the check compares (both ends included). Between them a table
// may differ a little more: the check's bound is 1.2e-14, the tables' claim 1.6e-14 (a
// scan of 200 points a segment over C 0.5 to 3, E -10 to 1 found at most 1.65e-14 where
// 9 points with a bound of 1.6e-14 had passed).
constexpr int kChecks = 17;

template <class T>
T shape(Kind kind, T C, T E, T x) {
  using std::atan;
  using std::cos;
  using std::sin;
  if (kind == Kind::Atan) return atan(x);
  const T y = C * atan(x - E * (x - atan(x)));
  return kind == Kind::Sine ? sin(y) : cos(y);
}

// Interpolation at the Chebyshev points u_i = cos(pi (i + 1/2) / kN) of -1 <= u <= 1, in
// double (no long double: the same tables on every machine and under valgrind): the
// Chebyshev coefficients by the discrete cosine transform, turned into monomial
// coefficients with the matrix of T_0 ... T_kDegree's monomial coefficients.
struct Interpolation {
  double nodes[kN];
  double cosines[kN][kN];  // T_j(u_i) = cos(j pi (i + 1/2) / kN)
  double mono[kN][kN];     // T_j = sum_k mono[j][k] u^k
  Interpolation() {
    for (int i = 0; i < kN; ++i) {
      nodes[i] = std::cos(std::numbers::pi * (i + 0.5) / kN);
      for (int j = 0; j < kN; ++j) cosines[j][i] = std::cos(std::numbers::pi * j * (i + 0.5) / kN);
    }
    for (auto& row : mono)
      for (double& v : row) v = 0.0;
    mono[0][0] = 1.0;
    mono[1][1] = 1.0;
    for (int j = 2; j < kN; ++j)  // T_j = 2 u T_{j-1} - T_{j-2}
      for (int k = 0; k < kN; ++k)
        mono[j][k] = (k > 0 ? 2.0 * mono[j - 1][k - 1] : 0.0) - mono[j - 2][k];
  }
  // The monomial coefficients in u of the polynomial through (nodes[i], f[i]).
  std::array<double, kN> fit(const std::array<double, kN>& f) const {
    std::array<double, kN> out{};
    for (int j = 0; j < kN; ++j) {
      double cj = 0.0;
      for (int i = 0; i < kN; ++i) cj += cosines[j][i] * f[i];
      cj *= (j == 0 ? 1.0 : 2.0) / kN;
      for (int k = 0; k <= j; ++k) out[k] += cj * mono[j][k];
    }
    return out;
  }
};

// The table, or null if it fails the check.
std::shared_ptr<const MfShapeTable> build(Kind kind, double C, double E) {
  auto t = std::make_shared<MfShapeTable>();
  t->kind = kind;
  t->C = C;
  t->E = E;
  t->odd = kind != Kind::Cosine;
  static const Interpolation interp;
  std::array<double, kN> f{};
  for (int k = 0; k < MfShapeTable::kSegments; ++k) {
    // The bounds, width and mid are short binary fractions: exact in double.
    const double width = MfShapeTable::segment_width(k), lo = MfShapeTable::segment_start(k);
    const double half = 0.5 * width, mid = lo + half;
    for (int i = 0; i < kN; ++i) f[i] = shape<double>(kind, C, E, mid + half * interp.nodes[i]);
    const std::array<double, kN> a = interp.fit(f);
    MfShapeTable::Segment& s = t->seg[k];
    s.mid = mid;
    double scale = 1.0;  // in x - mid: c_k = a_k / half^k
    for (int i = 0; i < kN; ++i, scale /= half) s.c[i] = a[i] * scale;
    if (k == 0) {
      // About 0 instead of mid (a Taylor shift by -mid), and c[0] = f(0): f(0) exactly, 0
      // for the odd functions (so f(-x) = -f(x) holds at +-0 too), 1 for the cosine shapes.
      for (int i = 0; i < kN; ++i)
        for (int m = kN - 2; m >= i; --m) s.c[m] -= mid * s.c[m + 1];
      s.mid = 0.0;
      s.c[0] = shape<double>(kind, C, E, 0.0);
    }
  }
  // The check, once every segment is in (a point on a segment's end is read from the
  // next one).
  for (int k = 0; k < MfShapeTable::kSegments; ++k) {
    const double width = MfShapeTable::segment_width(k), lo = MfShapeTable::segment_start(k);
    for (int i = 0; i < kChecks; ++i) {
      const double x = lo + width * i / (kChecks - 1);
      if (!(x < MfShapeTable::kMax)) break;
      if (!(std::fabs(t->value(x) - shape<double>(kind, C, E, x)) <= kTolerance)) return nullptr;
    }
  }
  return t;
}

struct Cache {
  std::mutex mutex;
  std::map<std::tuple<int, double, double>, std::shared_ptr<const MfShapeTable>> tables;
};
// Tables kept for the process; beyond this many, new ones are built for their set only.
constexpr std::size_t kCachedTables = 256;

std::shared_ptr<const MfShapeTable> table(Kind kind, double C, double E) {
  if (!std::isfinite(C) || !std::isfinite(E)) return nullptr;  // (and no NaN in a map key)
  static Cache cache;
  const auto key = std::make_tuple(static_cast<int>(kind), C, E);
  std::lock_guard<std::mutex> lock(cache.mutex);
  if (auto it = cache.tables.find(key); it != cache.tables.end()) return it->second;
  auto t = build(kind, C, E);
  if (cache.tables.size() < kCachedTables) cache.tables.emplace(key, t);
  return t;
}

}  // namespace

double MfShapeTable::exact(Kind kind, double C, double E, double x) {
  return shape<double>(kind, C, E, x);
}

std::shared_ptr<const MfShapes> mf_shapes_for(const MagicFormulaCoeffs& c) {
  auto sh = std::make_shared<MfShapes>();
  const auto add = [&](Kind kind, double C, double E) -> const MfShapeTable* {
    auto t = table(kind, C, E);
    if (!t) return nullptr;
    sh->owned.push_back(t);
    return t.get();
  };
  sh->atan = add(Kind::Atan, 1.0, 0.0);
  // E as the formula computes it (magic_formula.hpp), for sgn = +1 and -1, at most 1.
  if (c.PEX2 == 0.0 && c.PEX3 == 0.0) {
    const double Cx = c.PCX1 * c.LCX;
    for (int i = 0; i < 2; ++i) {
      const double sgn = i == 0 ? 1.0 : -1.0;
      sh->fx[i] = add(Kind::Sine, Cx, mf_detail::fixed_curvature(c.PEX1, c.PEX4, sgn, c.LEX));
    }
  }
  if (c.PEY2 == 0.0) {
    const double Cy = c.PCY1 * c.LCY;
    for (int i = 0; i < 2; ++i) {
      const double sgn = i == 0 ? 1.0 : -1.0;
      sh->fy[i] = add(Kind::Sine, Cy, mf_detail::fixed_curvature(c.PEY1, c.PEY3, sgn, c.LEY));
    }
  }
  if (c.REX2 == 0.0) sh->gxa = add(Kind::Cosine, c.RCX1, c.REX1);
  if (c.REY2 == 0.0) sh->gyk = add(Kind::Cosine, c.RCY1, c.REY1);
  sh->vyk = add(Kind::Sine, c.RVY5, 0.0);
  sh->plan = mf_detail::plan_of(c);
  return sh;
}

}  // namespace blowout
