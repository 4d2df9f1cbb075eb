// The .tir reader (include/blowout/tir.hpp).
#include "blowout/tir.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <span>
#include <sstream>

#include "blowout/errors.hpp"
#include "did_you_mean.hpp"
#include "input_file.hpp"
#include "message_text.hpp"
#include "number_text.hpp"

namespace blowout {
namespace {

// What the reader does with a section.
enum class Kind {
  Units,         // checked: SI only
  Model,         // TYRESIDE read, the rest ignored
  StrictCoeffs,  // MagicFormulaCoeffs fields; an unknown key is an error
  Ignored,       // a known section the model does not use
  Unknown,       // not an MF-Tyre/ADAMS section: a warning, contents ignored
};

struct SectionInfo {
  std::string_view name;
  Kind kind;
  MfSection fields;  // for StrictCoeffs
};

constexpr SectionInfo kSections[] = {
    {"UNITS", Kind::Units, MfSection::Dimension},
    {"MODEL", Kind::Model, MfSection::Dimension},
    {"DIMENSION", Kind::StrictCoeffs, MfSection::Dimension},
    {"VERTICAL", Kind::StrictCoeffs, MfSection::Vertical},
    {"ROLLING_COEFFICIENTS", Kind::StrictCoeffs, MfSection::Rolling},
    {"SCALING_COEFFICIENTS", Kind::StrictCoeffs, MfSection::Scaling},
    {"LONGITUDINAL_COEFFICIENTS", Kind::StrictCoeffs, MfSection::Longitudinal},
    {"LATERAL_COEFFICIENTS", Kind::StrictCoeffs, MfSection::Lateral},
    {"MDI_HEADER", Kind::Ignored, MfSection::Dimension},
    {"SHAPE", Kind::Ignored, MfSection::Dimension},
    {"ALIGNING_COEFFICIENTS", Kind::Ignored, MfSection::Dimension},
    {"OVERTURNING_COEFFICIENTS", Kind::Ignored, MfSection::Dimension},
    {"TURNSLIP_COEFFICIENTS", Kind::Ignored, MfSection::Dimension},
    {"OPERATING_CONDITIONS", Kind::Ignored, MfSection::Dimension},
    {"INERTIA", Kind::Ignored, MfSection::Dimension},
    {"STRUCTURAL", Kind::Ignored, MfSection::Dimension},
    {"CONTACT_PATCH", Kind::Ignored, MfSection::Dimension},
    {"TIRE_DATA", Kind::Ignored, MfSection::Dimension},
    {"TIRE_CONDITIONS", Kind::Ignored, MfSection::Dimension},
    {"LOADED_RADIUS_COEFFICIENTS", Kind::Ignored, MfSection::Dimension},
    {"DEFLECTION_LOAD_CURVE", Kind::Ignored, MfSection::Dimension},
    {"BOTTOMING_CURVE", Kind::Ignored, MfSection::Dimension},
};

// The keys of a coefficient section that the model does not read, besides the
// MagicFormulaCoeffs fields; any other key there is an error with a did-you-mean (a
// misspelt coefficient must not pass silently).
// - ignored: real PAC2002 / MF 5.2 / MF 6.x keys, accepted silently: the tyre's size and
//   rim; the vertical model (stiffness, damping, the effective rolling radius, bottoming:
//   the model has no vertical dynamics); the rolling-resistance terms beyond QSY1 (its
//   Fx, speed, camber and load dependence: f_r = QSY1); camber and relaxation terms, and
//   the scaling factors of the aligning and overturning moments (LKG, camber stiffness,
//   and LCZ, vertical stiffness, that some PAC2002 files carry).
// - mf6: MF 6.x keys of effects the model does not have (inflation pressure, the MF 6
//   camber and cornering-stiffness extensions; LIP, the inflation-pressure scaling factor
//   some files carry): accepted and listed in one warning.
constexpr std::string_view kIgnoredDimension[] = {"WIDTH", "ASPECT_RATIO", "RIM_RADIUS",
                                                  "RIM_WIDTH", "BOTTOMING_RADIUS"};
constexpr std::string_view kIgnoredVertical[] = {"VERTICAL_STIFFNESS",
                                                 "VERTICAL_DAMPING",
                                                 "DYNAMIC_STIFFNESS",
                                                 "DYNAMIC_DAMPING",
                                                 "MC_CONTOUR_A",
                                                 "MC_CONTOUR_B",
                                                 "BREFF",
                                                 "DREFF",
                                                 "FREFF",
                                                 "Q_RE0",
                                                 "Q_V1",
                                                 "Q_V2",
                                                 "QV2",
                                                 "Q_FZ1",
                                                 "Q_FZ2",
                                                 "Q_FZ3",
                                                 "QFZ1",
                                                 "QFZ2",
                                                 "QFZ3",
                                                 "Q_FCX",
                                                 "Q_FCY",
                                                 "Q_FCY2",
                                                 "Q_CAM",
                                                 "Q_CAM1",
                                                 "Q_CAM2",
                                                 "Q_CAM3",
                                                 "Q_FYS1",
                                                 "Q_FYS2",
                                                 "Q_FYS3",
                                                 "PFZ1",
                                                 "BOTTOM_OFFST",
                                                 "BOTTOM_STIFF",
                                                 "TIRE_MASS"};
constexpr std::string_view kIgnoredRolling[] = {"QSY2", "QSY3", "QSY4", "QSY5",
                                                "QSY6", "QSY7", "QSY8"};
constexpr std::string_view kIgnoredScaling[] = {"LGAX", "LGAY",  "LTR",   "LRES", "LGAZ",
                                                "LS",   "LSGKP", "LSGAL", "LGYR", "LMX",
                                                "LVMX", "LMY",   "LKG",   "LCZ"};
constexpr std::string_view kIgnoredLongitudinal[] = {"PDX3", "PTX1", "PTX2", "PTX3", "PTX4"};
constexpr std::string_view kIgnoredLateral[] = {"PDY3", "PEY4", "PKY3", "PHY3", "PVY3",
                                                "PVY4", "RVY3", "PTY1", "PTY2", "PTY3"};
constexpr std::string_view kMf6Vertical[] = {"QPFZ1"};
constexpr std::string_view kMf6Scaling[] = {"LKYC", "LKZC", "LMUV", "LMP", "LIP"};
constexpr std::string_view kMf6Longitudinal[] = {"PPX1", "PPX2", "PPX3", "PPX4", "RBX3"};
constexpr std::string_view kMf6Lateral[] = {"PPY1", "PPY2", "PPY3", "PPY4", "PPY5", "PEY5",
                                            "PKY4", "PKY5", "PKY6", "PKY7", "RBY4"};

struct SectionKeys {
  std::span<const std::string_view> ignored, mf6;
};

SectionKeys section_keys(MfSection s) {
  switch (s) {
    case MfSection::Dimension:
      return {kIgnoredDimension, {}};
    case MfSection::Vertical:
      return {kIgnoredVertical, kMf6Vertical};
    case MfSection::Scaling:
      return {kIgnoredScaling, kMf6Scaling};
    case MfSection::Longitudinal:
      return {kIgnoredLongitudinal, kMf6Longitudinal};
    case MfSection::Lateral:
      return {kIgnoredLateral, kMf6Lateral};
    case MfSection::Rolling:
      return {kIgnoredRolling, {}};
  }
  return {};
}

bool contains(std::span<const std::string_view> list, std::string_view key) {
  return std::find(list.begin(), list.end(), key) != list.end();
}

// The SI spellings accepted in [UNITS], the first the usual one.
struct UnitInfo {
  std::string_view key;
  std::string_view allowed[4];
};
constexpr UnitInfo kUnits[] = {
    {"LENGTH", {"meter", "meters", "metre", "m"}}, {"FORCE", {"newton", "n", "", ""}},
    {"ANGLE", {"radian", "radians", "rad", ""}},   {"MASS", {"kg", "kilogram", "", ""}},
    {"TIME", {"second", "seconds", "sec", "s"}},   {"PRESSURE", {"pascal", "pa", "", ""}},
};

// A .tir line's blanks: spaces, tabs, a CR, a form feed.
std::string_view trim(std::string_view s) {
  return detail::trim(s, " \t\r\f");
}

std::string upper(std::string_view s) {
  std::string r(s);
  for (char& ch : r) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return r;
}

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& ch : r) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return r;
}

// The text of the line up to its comment ('$' outside quotes; a line starting with '!').
std::string_view strip_comment(std::string_view line) {
  const std::string_view t = trim(line);
  if (!t.empty() && t.front() == '!') return {};
  char quote = 0;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quote) {
      if (ch == quote) quote = 0;
    } else if (ch == '\'' || ch == '"') {
      quote = ch;
    } else if (ch == '$') {
      return line.substr(0, i);
    }
  }
  return line;
}

class Parser {
 public:
  Parser(std::string_view text, const std::string& origin, std::vector<std::string>* warnings)
      : text_(text), origin_(origin), warnings_(warnings) {}

  MagicFormulaCoeffs run() {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") text_.remove_prefix(3);  // UTF-8 byte-order mark
    std::size_t pos = 0;
    while (pos <= text_.size()) {  // lines end in LF, CR LF or (old Mac files) CR alone
      const std::size_t nl = text_.find_first_of("\r\n", pos);
      const std::size_t end = nl == std::string_view::npos ? text_.size() : nl;
      ++line_;
      handle_line(text_.substr(pos, end - pos));
      if (nl == std::string_view::npos) break;
      pos = nl + (text_.compare(nl, 2, "\r\n") == 0 ? 2 : 1);
    }
    finish();
    return c_;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(origin_ + ":" + std::to_string(line_) + ": " + what);
  }
  std::string where() const { return origin_ + ":" + std::to_string(line_); }
  std::string section_tag() const {
    std::string t = "[";  // appended piecewise: GCC 12 warns (-Wrestrict) on "[" + string
    t += detail::shown(section_);
    t += ']';
    return t;
  }

  void handle_line(std::string_view raw) {
    const std::string_view s = trim(strip_comment(raw));
    if (s.empty()) return;
    if (s.front() == '[') {
      open_section(s);
      return;
    }
    if (!in_section_) {
      fail("'" + detail::shown(s) +
           "' before the first section header; a .tir file starts with a [SECTION] header");
    }
    if (kind_ == Kind::Ignored || kind_ == Kind::Unknown) return;  // not read
    const std::size_t eq = s.find('=');
    if (eq == std::string_view::npos) {
      fail("'" + detail::shown(s) + "' in " + section_tag() +
           " is not an assignment; expected KEY = value");
    }
    const std::string key = upper(trim(s.substr(0, eq)));
    if (key.empty() || !std::all_of(key.begin(), key.end(), [](char ch) {
          return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_';
        })) {
      fail("'" + detail::shown(trim(s.substr(0, eq))) + "' in " + section_tag() +
           " is not a key; expected KEY = value with KEY made of letters, digits and _");
    }
    const std::string_view value = trim(s.substr(eq + 1));
    switch (kind_) {
      case Kind::Units:
        units(key, value);
        break;
      case Kind::Model:
        model(key, value);
        break;
      case Kind::StrictCoeffs:
        coefficient(key, value);
        break;
      default:
        break;
    }
  }

  void open_section(std::string_view s) {
    const std::size_t close = s.find(']');
    if (close == std::string_view::npos)
      fail("malformed section header '" + detail::shown(s) + "'; expected [NAME]");
    if (!trim(s.substr(close + 1)).empty()) {
      fail("text after the section header '" + detail::shown(s.substr(0, close + 1)) +
           "'; a header stands alone on its line");
    }
    section_ = upper(trim(s.substr(1, close - 1)));
    if (section_.empty()) fail("empty section header '[]'; expected [NAME]");
    in_section_ = true;
    kind_ = Kind::Unknown;
    for (const SectionInfo& info : kSections)
      if (info.name == section_) {
        kind_ = info.kind;
        fields_ = info.fields;
      }
    if (kind_ == Kind::Unknown && section_.size() > 6 &&
        section_.compare(section_.size() - 6, 6, "_RANGE") == 0)
      kind_ = Kind::Ignored;  // LONG_SLIP_RANGE, VERTICAL_FORCE_RANGE, ...
    if (kind_ == Kind::Units) saw_units_ = true;
    if (kind_ == Kind::Unknown) {
      const std::string hint = detail::did_you_mean(section_, known_sections());
      if (!hint.empty()) unknown_.push_back({section_, line_, hint});
      warn(where() + ": unknown section " + section_tag() +
           ", not an MF-Tyre/ADAMS section; its contents are ignored" + hint);
    }
  }

  static std::span<const std::string> known_sections() {
    static const std::vector<std::string> names = [] {
      std::vector<std::string> v;
      for (const SectionInfo& info : kSections) v.emplace_back(info.name);
      return v;
    }();
    return names;
  }

  void warn(std::string w) {
    if (warnings_) warnings_->push_back(std::move(w));
  }

  // Records KEY in the current section; a second occurrence is an error.
  void first_occurrence(const std::string& key) {
    const auto [it, inserted] = seen_.try_emplace(section_ + "/" + key, line_);
    if (!inserted) {
      fail("duplicate key " + key + " in " + section_tag() + " (first given on line " +
           std::to_string(it->second) + "); each key may be given once");
    }
  }

  // A string value: quoted ('LEFT', "LEFT") or bare (LEFT).
  std::string string_value(const std::string& key, std::string_view v) const {
    if (!v.empty() && (v.front() == '\'' || v.front() == '"')) {
      const std::size_t close = v.find(v.front(), 1);
      if (close == std::string_view::npos)
        fail(key + " = " + detail::shown(v) + ": unterminated string; expected a quoted 'value'");
      if (!trim(v.substr(close + 1)).empty()) {
        fail(key + " = " + detail::shown(v) +
             ": text after the quoted string; expected KEY = 'value'");
      }
      return std::string(v.substr(1, close - 1));
    }
    return std::string(v);
  }

  double number_value(const std::string& key, std::string_view v) const {
    double x = 0.0;
    switch (detail::parse_number(v, x)) {
      case detail::NumberText::Ok:
        return x;
      case detail::NumberText::OutOfRange:
        fail(key + " = " + detail::shown(v) + detail::kBeyondDouble);
      case detail::NumberText::NotANumber:
      case detail::NumberText::NotFinite:
        break;
    }
    fail(key + " = " + (v.empty() ? std::string("(nothing)") : detail::shown(v)) +
         " is not a number; a number is expected (e.g. 1.1739, -8.8098e-06)");
  }

  void units(const std::string& key, std::string_view value) {
    for (const UnitInfo& u : kUnits) {
      if (u.key != key) continue;
      first_occurrence(key);
      const std::string given = string_value(key, value);
      const std::string l = lower(given);
      std::string allowed;
      for (std::string_view a : u.allowed) {
        if (a.empty()) continue;
        if (l == a) return;
        if (!allowed.empty()) allowed += ", ";
        allowed += '\'';  // appended piecewise: GCC 12 warns (-Wrestrict) on "'" + string
        allowed.append(a);
        allowed += '\'';
      }
      fail(key + " = '" + detail::shown(given) + "' is not the SI unit; allowed: " + allowed +
           " (the model reads SI files only)");
    }
    fail("unknown key " + detail::shown(key) +
         " in [UNITS]; allowed: LENGTH, FORCE, ANGLE, MASS, TIME, PRESSURE (SI units)");
  }

  void model(const std::string& key, std::string_view value) {
    if (key != "TYRESIDE") return;  // PROPERTY_FILE_FORMAT, USE_MODE, ...: not used
    first_occurrence(key);
    const std::string side = string_value(key, value);
    const std::string u = upper(trim(side));
    if (u == "LEFT") {
      c_.tyre_side_left = true;
    } else if (u == "RIGHT") {
      c_.tyre_side_left = false;
    } else {
      fail("TYRESIDE = '" + detail::shown(side) + "' is not a tyre side; allowed: 'LEFT', 'RIGHT'");
    }
  }

  void coefficient(const std::string& key, std::string_view value) {
    double* field = nullptr;
    MfField req = MfField::Optional;
    MagicFormulaCoeffs::visit_fields(c_, [&](MfSection s, const char* name, double& f, MfField r) {
      if (s == fields_ && key == name) field = &f, req = r;
    });
    if (!field) {
      const SectionKeys keys = section_keys(fields_);
      const bool mf6 = contains(keys.mf6, key);
      if (!mf6 && !contains(keys.ignored, key)) fail(unknown_key(key));
      first_occurrence(key);
      number_value(key, value);  // not used, but a number all the same
      if (mf6) mf6_ += (mf6_.empty() ? "" : ", ") + key + " (line " + std::to_string(line_) + ")";
      return;
    }
    first_occurrence(key);
    const double x = number_value(key, value);
    if ((key == "FNOMIN" || key == "UNLOADED_RADIUS" || key == "LFZO") && !(x > 0.0)) {
      const char* what = key == "FNOMIN"            ? "the nominal load (N)"
                         : key == "UNLOADED_RADIUS" ? "the unloaded radius (m)"
                                                    : "the nominal-load scaling factor";
      fail(key + " = " + detail::shown(value) + " is not positive; " + what + " must be > 0");
    }
    // Beyond these no tyre is described, and the load terms (Fz / Fz0') overflow.
    struct Range {
      const char* key;
      double lo, hi;
      const char* text;
    };
    static constexpr Range kRanges[] = {
        {"FNOMIN", 1.0, 1e6, "the nominal load (N): 1 to 1e6"},
        {"UNLOADED_RADIUS", 1e-3, 10.0, "the unloaded radius (m): 0.001 to 10"},
        {"LFZO", 1e-3, 1e3, "the nominal-load scaling factor: 0.001 to 1000"}};
    for (const Range& r : kRanges)
      if (key == r.key && !(x >= r.lo && x <= r.hi))
        fail(key + " = " + detail::shown(value) + " is out of range; " + r.text);
    // The other required coefficients are the shape factors, frictions and slip
    // stiffnesses: at zero the tyre has no force in that direction.
    if (req == MfField::Required && x == 0.0) {
      fail(key + " = " + detail::shown(value) + " is zero; the tyre would have no " +
           (fields_ == MfSection::Longitudinal ? "longitudinal" : "lateral") +
           " force (a required coefficient must be non-zero)");
    }
    if (fields_ == MfSection::Scaling && x < 0.0) {
      fail(key + " = " + detail::shown(value) +
           " is negative; a scaling factor must be >= 0 (1: as fitted, 0: the term off)");
    }
    *field = x;
    if (field == &c_.QSY1) c_.qsy1_line = line_;
  }

  // The message for a key that section does not take: the section it belongs in, when it
  // is another's; else the likely typo; else the keys the section takes.
  std::string unknown_key(const std::string& key) const {
    std::string msg = "unknown key " + detail::shown(key) + " in " + section_tag();
    std::string home;
    MagicFormulaCoeffs::visit_fields(c_,
                                     [&](MfSection s, const char* name, const double&, MfField) {
                                       if (key == name) home = mf_section_name(s);
                                     });
    for (const SectionInfo& info : kSections)
      if (home.empty() && info.kind == Kind::StrictCoeffs &&
          (contains(section_keys(info.fields).ignored, key) ||
           contains(section_keys(info.fields).mf6, key)))
        home = info.name;
    if (!home.empty()) return msg + "; " + key + " belongs in [" + home + "]";
    std::vector<std::string> allowed;
    MagicFormulaCoeffs::visit_fields(c_,
                                     [&](MfSection s, const char* name, const double&, MfField) {
                                       if (s == fields_) allowed.emplace_back(name);
                                     });
    const SectionKeys keys = section_keys(fields_);
    for (std::string_view k : keys.ignored) allowed.emplace_back(k);
    for (std::string_view k : keys.mf6) allowed.emplace_back(k);
    const std::string hint = detail::did_you_mean(key, allowed);
    if (!hint.empty()) return msg + hint;
    msg += "; allowed: ";
    for (std::size_t i = 0; i < allowed.size(); ++i) msg += (i ? ", " : "") + allowed[i];
    return msg;
  }

  void finish() {
    std::string missing;
    MfSection missing_section = MfSection::Dimension;
    MagicFormulaCoeffs::visit_fields(
        c_, [&](MfSection s, const char* name, const double&, MfField r) {
          if (r != MfField::Required || !missing.empty()) return;
          if (seen_.count(std::string(mf_section_name(s)) + "/" + name) == 0) {
            missing = name;
            missing_section = s;
          }
        });
    if (!missing.empty()) {
      // A misspelt header is the likely cause when an unknown section resembles this one.
      const std::string wanted = mf_section_name(missing_section);
      for (const Unknown& u : unknown_)
        if (!detail::did_you_mean(u.name, std::span(&wanted, 1)).empty())
          throw InputError(origin_ + ":" + std::to_string(u.line) + ": unknown section [" +
                           detail::shown(u.name) + "], not an MF-Tyre/ADAMS section" + u.hint +
                           " (the file has no [" + wanted + "], and its required coefficient " +
                           missing + " is missing)");
      throw InputError(origin_ + ": missing required coefficient " + missing + " in [" + wanted +
                       "]");
    }
    // The shapes' stiffness factors at the nominal load, B = K / (C D) (Fz cancels): finite, or the
    // forces are not (with a shape factor of 1e-310, say). C D = 0 is a tyre without force
    // in that direction, which the model allows for the scaling factors.
    check_stiffness(
        "Bx = PKX1 LKX / (PCX1 LCX PDX1 LMUX)",
        {{"PKX1", c_.PKX1, MfSection::Longitudinal}, {"LKX", c_.LKX, MfSection::Scaling}},
        {{"PCX1", c_.PCX1, MfSection::Longitudinal},
         {"LCX", c_.LCX, MfSection::Scaling},
         {"PDX1", c_.PDX1, MfSection::Longitudinal},
         {"LMUX", c_.LMUX, MfSection::Scaling}},
        "longitudinal");
    // sin(2 atan(1 / PKY2)) is at most 1 and, with PKY2 not zero, not zero: not a factor
    // that can overflow B, and the one the file cannot make zero.
    check_stiffness("By = PKY1 sin(2 atan(1 / PKY2)) LKY / (PCY1 LCY PDY1 LMUY)",
                    {{"PKY1", c_.PKY1, MfSection::Lateral},
                     {"PKY2", std::sin(2.0 * std::atan(1.0 / c_.PKY2)), MfSection::Lateral},
                     {"LKY", c_.LKY, MfSection::Scaling}},
                    {{"PCY1", c_.PCY1, MfSection::Lateral},
                     {"LCY", c_.LCY, MfSection::Scaling},
                     {"PDY1", c_.PDY1, MfSection::Lateral},
                     {"LMUY", c_.LMUY, MfSection::Scaling}},
                    "lateral");
    if (!mf6_.empty())
      warn(origin_ + ": MF 6.x coefficients that the model does not use, ignored: " + mf6_);
    if (!saw_units_) warn(origin_ + ": no [UNITS] section; SI units assumed");
  }

  struct Factor {
    const char* key;
    double value;
    MfSection section;
  };
  // B = (product of num) / (product of den) must be within a double, whatever the order
  // of the products (a partial product may underflow to 0, and the model's then divides
  // by it), unless a factor is zero (B = 0: no stiffness; or C D = 0: the model's "no
  // force"). Else the error names the factor that contributes most: too large in num, too
  // small in den; at its line.
  void check_stiffness(const char* formula, std::initializer_list<Factor> num,
                       std::initializer_list<Factor> den, const char* direction) const {
    double log_b = 0.0;
    const Factor* worst = nullptr;
    double worst_log = -1.0;  // the largest log of a factor's share in B
    bool large = false;       // the worst is in num (too large), else in den (too small)
    for (const auto* list : {&num, &den}) {
      const double sign = list == &num ? 1.0 : -1.0;
      for (const Factor& f : *list) {
        if (f.value == 0.0) return;
        const double l = sign * std::log(std::abs(f.value));
        log_b += l;
        if (l > worst_log) worst_log = l, worst = &f, large = list == &num;
      }
    }
    if (log_b < std::log(std::numeric_limits<double>::max())) return;
    const auto at = seen_.find(std::string(mf_section_name(worst->section)) + "/" + worst->key);
    throw InputError(origin_ + (at == seen_.end() ? "" : ":" + std::to_string(at->second)) + ": " +
                     worst->key + " = " + detail::shortest(worst->value) + " is too " +
                     (large ? "large" : "small") + ": the stiffness factor " + formula +
                     " at the nominal load is beyond the range of a double, and the " + direction +
                     " force would not be finite");
  }

  std::string_view text_;
  const std::string& origin_;
  std::vector<std::string>* warnings_;
  MagicFormulaCoeffs c_;
  int line_ = 0;
  bool in_section_ = false, saw_units_ = false;
  std::string section_;
  Kind kind_ = Kind::Unknown;
  MfSection fields_ = MfSection::Dimension;
  std::map<std::string, int> seen_;  // "SECTION/KEY" -> line
  std::string mf6_;                  // the MF 6.x keys met, for the warning
  struct Unknown {
    std::string name;
    int line;
    std::string hint;  // the did-you-mean of a known section
  };
  std::vector<Unknown> unknown_;  // unknown sections that resemble a known one
};

}  // namespace

MagicFormulaCoeffs parse_tir(std::string_view text, const std::string& origin,
                             std::vector<std::string>* warnings) {
  return Parser(text, origin, warnings).run();
}

MagicFormulaCoeffs read_tir_file(const std::string& path, std::vector<std::string>* warnings) {
  return parse_tir(detail::read_input_file(path, "tyre property file"), path, warnings);
}

}  // namespace blowout
