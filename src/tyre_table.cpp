// `blowout tyre`: the points file in, the forces out; the grid of the plotted curves.
#include "blowout/tyre_table.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "blowout/errors.hpp"
#include "blowout/types.hpp"
#include "input_file.hpp"
#include "message_text.hpp"
#include "number_text.hpp"

namespace blowout {

namespace {

namespace fs = std::filesystem;

constexpr std::array<std::string_view, 4> kColumns{"Fz_N", "sx", "sy", "progress"};
constexpr int kFz = 0, kSx = 1, kSy = 2, kProgress = 3;
constexpr std::string_view kAllowed = "Fz_N, sx, sy, progress";
// Beyond these a point is no tyre's (and the formulas overflow): a load of 1 MN, a slip
// of 1e6 (sy = tan(alpha): 89.99994 deg).
constexpr double kMaxLoad_N = 1e6, kMaxSlip = 1e6;
constexpr TyrePointQuantity kQuantity[] = {TyrePointQuantity::Fz, TyrePointQuantity::Sx,
                                           TyrePointQuantity::Sy, TyrePointQuantity::Progress};

using detail::shortest;
using detail::trim;

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> fields;
  for (std::size_t start = 0;;) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

std::string read_points_file(const fs::path& path) {
  return detail::read_input_file(path.string(), "points file");
}

}  // namespace

std::string tyre_point_problem(TyrePointQuantity q, double v) {
  if (!std::isfinite(v)) return "must be a finite number, got " + shortest(v);
  switch (q) {
    case TyrePointQuantity::Fz:
      if (v < 0.0) return "must be >= 0 (N), got " + shortest(v);
      if (v > kMaxLoad_N) return "must be at most 1e6 (N), got " + shortest(v);
      break;
    case TyrePointQuantity::Sx:
    case TyrePointQuantity::Sy:
      if (!(std::abs(v) <= kMaxSlip)) return "must be within -1e6..1e6 (-), got " + shortest(v);
      break;
    case TyrePointQuantity::Progress:
      if (!(v >= 0.0 && v <= 1.0)) return "must be in [0, 1] (-), got " + shortest(v);
      break;
  }
  return {};
}

int parse_wheel(std::string_view name) {
  for (int i = 0; i < kWheels; ++i)
    if (name == kWheelNames[i]) return i;
  throw InputError("--wheel: unknown wheel '" + std::string(name) + "'; allowed: FL, FR, RL, RR");
}

std::string tyre_points_csv(const Model& model, int wheel, const fs::path& points) {
  std::string text = read_points_file(points);
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);  // a UTF-8 byte-order mark
  const std::string file = points.string();
  std::istringstream in(text);
  std::string line;
  int line_no = 0;

  // The header: which input column holds which quantity.
  std::string header;
  while (header.empty() && std::getline(in, line)) {
    ++line_no;
    if (!trim(line).empty()) header = line;
  }
  if (header.empty())
    throw InputError(file +
                     ": empty points file; expected a header with the columns Fz_N, sx, sy "
                     "(progress optional)");
  const int header_line = line_no;
  const std::vector<std::string_view> names = split(header);
  std::array<int, kColumns.size()> where;  // input field index of each quantity, -1: absent
  where.fill(-1);
  for (std::size_t f = 0; f < names.size(); ++f) {
    int k = 0;
    while (k < int(kColumns.size()) && names[f] != kColumns[k]) ++k;
    const std::string loc =
        file + ":" + std::to_string(line_no) + ": column " + std::to_string(f + 1) + ": ";
    if (k == int(kColumns.size()))
      throw InputError(loc + "unknown column '" + detail::shown(names[f]) +
                       "'; allowed: " + std::string(kAllowed));
    if (where[k] >= 0)
      throw InputError(loc + "column '" + detail::shown(names[f]) + "' appears twice");
    where[k] = int(f);
  }
  for (int k : {kFz, kSx, kSy})
    if (where[k] < 0)
      throw InputError(file + ":" + std::to_string(line_no) + ": missing column '" +
                       std::string(kColumns[k]) + "'; needed: Fz_N, sx, sy (progress optional)");

  std::string out;
  for (std::size_t f = 0; f < names.size(); ++f) out += std::string(names[f]) + ",";
  out += "Fx_N,Fy_N\n";

  std::vector<double> values(names.size());
  bool any = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    const std::vector<std::string_view> fields = split(line);
    const std::string at = file + ":" + std::to_string(line_no);
    if (fields.size() != names.size())
      throw InputError(at + ": expected " + std::to_string(names.size()) + " fields (" +
                       detail::shown(trim(header)) + "), got " + std::to_string(fields.size()));
    for (std::size_t f = 0; f < fields.size(); ++f) {
      const std::string col =
          at + ": column " + std::to_string(f + 1) + " (" + std::string(names[f]) + "): ";
      double num = 0.0;
      const detail::NumberText read = detail::parse_number(fields[f], num);
      if (read == detail::NumberText::OutOfRange)
        throw InputError(col + "'" + detail::shown(fields[f]) + "'" + detail::kBeyondDouble);
      if (read == detail::NumberText::NotANumber)
        throw InputError(col + "expected a number, got '" + detail::shown(fields[f]) + "'");
      if (read == detail::NumberText::NotFinite)
        throw InputError(col + "must be a finite number, got " + detail::shown(fields[f]));
      for (int k = 0; k < int(kColumns.size()); ++k)
        if (int(f) == where[k])
          if (const std::string why = tyre_point_problem(kQuantity[k], num); !why.empty())
            throw InputError(col + why);
      values[f] = num;
    }
    const bool burst = where[kProgress] >= 0;
    const double p = burst ? values[where[kProgress]] : 0.0;
    const TyreForce F = wheel_tyre_force(model, wheel, p, burst, values[where[kSx]],
                                         values[where[kSy]], values[where[kFz]]);
    if (!std::isfinite(F.Fx) || !std::isfinite(F.Fy))
      throw InputError(at + ": the tyre's forces are not finite at this point (Fx " +
                       shortest(F.Fx) + " N, Fy " + shortest(F.Fy) +
                       " N): check the tyre's coefficients");
    for (double v : values) out += shortest(v) + ",";
    out += shortest(F.Fx) + "," + shortest(F.Fy) + "\n";
    any = true;
  }
  // A header alone has nothing to compute: a file cut short, or the wrong one.
  if (!any)
    throw InputError(file + ":" + std::to_string(header_line) +
                     ": a header and no points; expected one row a point after it");
  return out;
}

std::string tyre_curves_csv(const Model& model, int wheel, std::optional<double> progress) {
  std::string out = "curve,state,load_factor,alpha_deg,Fz_N,sx,sy,Fx_N,Fy_N\n";
  const double fz0 = model.fz_static[wheel];
  const double deg = std::acos(-1.0) / 180.0;
  const int states = progress ? 2 : 1;
  auto row = [&](int curve, int state, double factor, double alpha_deg, double sx, double sy) {
    const double fz = factor * fz0;
    const TyreForce F = state == 0 ? wheel_tyre_force(model, wheel, 0.0, false, sx, sy, fz)
                                   : wheel_tyre_force(model, wheel, *progress, true, sx, sy, fz);
    out += std::to_string(curve) + "," + std::to_string(state) + "," + shortest(factor) + "," +
           shortest(alpha_deg) + "," + shortest(fz) + "," + shortest(sx) + "," + shortest(sy) +
           "," + shortest(F.Fx) + "," + shortest(F.Fy) + "\n";
  };
  // sx over [-0.3, 1] in steps of 0.005; the slip angle over [-15, 15] deg in 0.1 deg.
  constexpr int kSxSteps = 260, kAlphaSteps = 300;
  auto sx_at = [](int k) { return -0.3 + 1.3 * k / kSxSteps; };
  for (int state = 0; state < states; ++state) {
    for (double factor : {0.5, 1.0, 1.5}) {
      for (int k = 0; k <= kSxSteps; ++k) row(0, state, factor, 0.0, sx_at(k), 0.0);
      for (int k = 0; k <= kAlphaSteps; ++k) {
        const double a = -15.0 + 30.0 * k / kAlphaSteps;
        row(1, state, factor, a, 0.0, std::tan(a * deg));
      }
    }
    for (double a : {1.0, 2.0, 4.0, 8.0})
      for (int k = 0; k <= kSxSteps; ++k) row(2, state, 1.0, a, sx_at(k), std::tan(a * deg));
  }
  return out;
}

}  // namespace blowout
