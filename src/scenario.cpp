#include "blowout/scenario.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <span>
#include <sstream>

#include "blowout/presets.hpp"
#include "blowout/tyre_files.hpp"
#include "blowout/version.hpp"
#include "builtin_scenarios.hpp"
#include "did_you_mean.hpp"
#include "scenario_toml.hpp"

namespace blowout {

namespace {

// A double as a TOML float.
std::string number(double v) {
  std::string s = detail::shortest(v);
  // A TOML float needs a fraction or an exponent.
  if (std::isfinite(v) && s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

// A number as a person writes it (for messages and comments).
std::string plain(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// The schema: every section and key of a scenario file, in file order, with its unit,
// allowed values and meaning (the field lists beside the fields, params.hpp).
template <class S, class V>
void visit_fields(S& s, V& v) {
  Scenario::fields(s, v);
}

// Collects the schema's sections and leaf keys.
struct KeyCollector {
  std::string sec;
  std::vector<std::string> leaves;
  std::set<std::string, std::less<>> tables;
  std::string full(std::string_view k) const {
    return sec.empty() ? std::string(k) : sec + "." + std::string(k);
  }
  void section(std::string_view name, std::string_view) {
    sec = name;
    // "tyre.front" makes both "tyre" and "tyre.front" tables.
    for (std::size_t p = 0; !sec.empty() && p != std::string::npos;) {
      p = sec.find('.', p + 1);
      tables.insert(sec.substr(0, p));
    }
  }
  template <class T>
  void real(std::string_view k, T&, Range, std::string_view, std::string_view) {
    leaves.push_back(full(k));
  }
  template <class T>
  void optional_real(std::string_view k, T&, double, Range, std::string_view, std::string_view) {
    leaves.push_back(full(k));
  }
  template <class T>
  void brush_real(bool, std::string_view k, T&, Range, std::string_view, std::string_view) {
    leaves.push_back(full(k));
  }
  template <class T>
  void text(std::string_view k, T&, std::string_view) {
    leaves.push_back(full(k));
  }
  template <class T>
  void boolean(std::string_view k, T&, std::string_view) {
    leaves.push_back(full(k));
  }
  template <class T, class C>
  void choice(std::string_view k, T&, const C&, std::string_view) {
    leaves.push_back(full(k));
  }
  template <class T>
  void steer(std::string_view ka, std::string_view kp, T&) {
    leaves.push_back(full(ka));
    leaves.push_back(full(kp));
  }
  template <class T>
  void pairs(std::string_view k, T&, std::string_view, std::string_view, std::string_view) {
    leaves.push_back(full(k));
  }
  void applies(bool, std::string_view) {}
};

const KeyCollector& schema() {
  static const KeyCollector keys = [] {
    KeyCollector k;
    Scenario s;
    visit_fields(s, k);
    return k;
  }();
  return keys;
}

// Reads values from a TOML document into a scenario, validating each.
class Loader {
 public:
  explicit Loader(const detail::TomlDoc& doc) : doc_(doc) {}

  void section(std::string_view name, std::string_view) {
    sec_ = name;
    applies(true, "");
  }
  // The keys that follow, up to the next applies() or section, are read only when
  // `yes`; a document that gives one otherwise is refused (the value would be ignored).
  void applies(bool yes, std::string_view why_not) {
    applies_ = yes;
    why_not_ = why_not;
  }

  void real(std::string_view k, double& out, Range range, std::string_view unit, std::string_view) {
    const std::string key = full(k);
    const toml::node* n = find(key);
    if (!n) return;
    const double v = to_number(key, *n, unit);
    if (!range.contains(v))
      fail(key, *n,
           "must be " + range.describe() + " (" + std::string(unit) + "), got " + detail::repr(*n));
    out = v;
  }

  void brush_real(bool applies, std::string_view k, double& out, Range range, std::string_view unit,
                  std::string_view doc) {
    const std::string key = full(k);
    if (!applies)
      if (const toml::node* n = find(key))
        fail(key, *n,
             "read only by a brush tyre, and " + sec_ +
                 ".model is \"magic_formula\" (its .tir file gives its stiffness and friction; "
                 "a wet road: road.friction_factor)");
    real(k, out, range, unit, doc);
  }

  void optional_real(std::string_view k, std::optional<double>& out, double, Range range,
                     std::string_view unit, std::string_view doc) {
    if (!find(full(k))) return;
    double v = 0.0;
    real(k, v, range, unit, doc);
    out = v;
  }

  void text(std::string_view k, std::string& out, std::string_view) {
    const std::string key = full(k);
    const toml::node* n = find(key);
    if (!n) return;
    if (!n->is_string()) fail(key, *n, "expected a string, got " + detail::type_name(*n));
    out = n->as_string()->get();
  }

  void boolean(std::string_view k, bool& out, std::string_view) {
    const std::string key = full(k);
    const toml::node* n = find(key);
    if (!n) return;
    if (!n->is_boolean()) fail(key, *n, "expected true or false, got " + detail::type_name(*n));
    out = n->as_boolean()->get();
  }

  template <class E, std::size_t N>
  void choice(std::string_view k, E& out, const Choice<E> (&choices)[N], std::string_view) {
    const std::string key = full(k);
    const toml::node* n = find(key);
    if (!n) return;
    if (!n->is_string())
      fail(key, *n,
           "expected a string, got " + detail::type_name(*n) + "; allowed: " + allowed(choices));
    const std::string& v = n->as_string()->get();
    for (const auto& c : choices)
      if (c.name == v) {
        out = c.value;
        return;
      }
    fail(key, *n, "unknown value \"" + v + "\"; allowed: " + allowed(choices));
  }

  void steer(std::string_view ka, std::string_view kp, DriverSteerParams& out) {
    const std::string key_a = full(ka), key_p = full(kp);
    const toml::node* na = find(key_a);
    const toml::node* np = find(key_p);
    if (na && np)
      fail(key_p, *np,
           "give either " + key_a + " (a constant) or " + key_p + " (a profile), not both");
    if (na) out.angle_rad = to_number(key_a, *na, "rad");
    if (!np) return;
    const toml::array* arr = np->as_array();
    const std::string shape = "expected an array of [t_s, delta_rad] pairs";
    if (!arr || arr->empty())
      fail(key_p, *np, shape + (arr ? ", got an empty array" : ", got " + detail::type_name(*np)));
    out.points.clear();
    for (const toml::node& item : *arr) {
      const toml::array* pair = item.as_array();
      if (!pair || pair->size() != 2) fail(key_p, item, shape + ", got " + detail::repr(item));
      const double t = to_number(key_p, *pair->get(0), "s");
      const double d = to_number(key_p, *pair->get(1), "rad");
      if (!out.points.empty() && !(t > out.points.back().first))
        fail(key_p, item,
             "times must increase strictly, got " + plain(t) + " s after " +
                 plain(out.points.back().first) + " s");
      out.points.emplace_back(t, d);
    }
  }

  // A piecewise-linear table [[a, b], ...], a increasing strictly.
  void pairs(std::string_view k, std::vector<std::pair<double, double>>& out, std::string_view ua,
             std::string_view ub, std::string_view) {
    const std::string key = full(k);
    const toml::node* n = find(key);
    if (!n) return;
    const toml::array* arr = n->as_array();
    const std::string shape =
        "expected an array of [" + std::string(ua) + ", " + std::string(ub) + "] pairs";
    if (!arr || arr->empty())
      fail(key, *n, shape + (arr ? ", got an empty array" : ", got " + detail::type_name(*n)));
    out.clear();
    for (const toml::node& item : *arr) {
      const toml::array* pair = item.as_array();
      if (!pair || pair->size() != 2) fail(key, item, shape + ", got " + detail::repr(item));
      const double a = to_number(key, *pair->get(0), ua);
      const double b = to_number(key, *pair->get(1), ub);
      if (!out.empty() && !(a > out.back().first))
        fail(key, item,
             std::string(ua) + " must increase strictly, got " + plain(a) + " after " +
                 plain(out.back().first));
      out.emplace_back(a, b);
    }
  }

  std::string full(std::string_view k) const {
    return sec_.empty() ? std::string(k) : sec_ + "." + std::string(k);
  }
  // The document's node of a key (null when it does not give it); refuses a key that
  // does not apply.
  const toml::node* find(const std::string& key) const {
    const toml::node* n = doc_.root.at_path(key).node();
    if (n && !applies_) fail(key, *n, why_not_);
    return n;
  }

  double to_number(const std::string& key, const toml::node& n, std::string_view unit) const {
    double v;
    if (const auto* f = n.as_floating_point())
      v = f->get();
    else if (const auto* i = n.as_integer())
      v = static_cast<double>(i->get());
    else
      fail(key, n, "expected a number (" + std::string(unit) + "), got " + detail::type_name(n));
    if (!std::isfinite(v)) fail(key, n, "must be a finite number, got " + detail::repr(n));
    return v;
  }

  [[noreturn]] void fail(const std::string& key, const toml::node& n,
                         const std::string& what) const {
    throw InputError(detail::location(doc_, key, n) + ": " + key + ": " + what);
  }

 private:
  const detail::TomlDoc& doc_;
  std::string sec_;
  bool applies_ = true;
  std::string why_not_;
};

// A Magic Formula axle: its .tir file read (relative to the folder of the file that
// names it; from --set, to the working directory), its rolling radius and rolling
// resistance taken from the file unless the document sets them. A brush axle that
// names a .tir file in the document is refused (the value would be ignored).
void resolve_tyre(const detail::TomlDoc& doc, const Loader& loader, const std::string& sec,
                  TyreParams& t) {
  const std::string key = sec + ".tir_file";
  const toml::node* file_node = loader.find(key);
  if (t.model == TyreModel::Brush) {
    if (file_node && !t.tir_file.empty())
      loader.fail(key, *file_node,
                  "a .tir file is read only by a magic_formula tyre, and " + sec +
                      ".model is \"brush\" (set " + sec + ".model = \"magic_formula\")");
    t.tir_file.clear();
    t.mf.reset();
    return;
  }
  if (t.tir_file.empty()) {
    const std::string msg = "a magic_formula tyre needs a .tir property file (" + key +
                            " = \"my-tyre.tir\", or builtin:NAME for a file of data/tyres/)";
    if (const toml::node* m = loader.find(sec + ".model")) loader.fail(key, *m, msg);
    throw InputError(key + ": " + msg);
  }
  std::string path = t.tir_file;
  if (file_node && path.rfind("builtin:", 0) != 0 && !std::filesystem::path(path).is_absolute()) {
    const auto origin = doc.origins.find(key);
    const bool from_command_line =
        origin != doc.origins.end() && origin->second.rfind("--set", 0) == 0;
    const auto& src = file_node->source().path;
    if (!from_command_line && src && !src->empty())
      path = (std::filesystem::path(*src).parent_path() / path).lexically_normal().string();
  }
  try {
    t.mf = load_tyre_file(path);
  } catch (const InputError& e) {
    if (file_node) loader.fail(key, *file_node, e.what());
    throw;
  }
  // Written back as read, so that the resolved scenario loads from anywhere.
  if (path.rfind("builtin:", 0) != 0) t.tir_file = std::filesystem::absolute(path).string();
  if (!loader.find(sec + ".rolling_radius_m") && t.mf) t.rolling_radius_m = t.mf->UNLOADED_RADIUS;
  if (!loader.find(sec + ".rolling_resistance") && t.mf) t.rolling_resistance = t.mf->QSY1;
}

// The checks that involve more than one key: the road's shape against the distance the
// run can cover, the lane against the car.
void check_consistency(const Loader& loader, const Scenario& s) {
  // The node of the first key the document gives, for the message's location.
  auto fail = [&](std::initializer_list<const char*> keys, const std::string& what) {
    for (const char* k : keys)
      if (const toml::node* n = loader.find(k)) loader.fail(k, *n, what);
    throw InputError(std::string(*keys.begin()) + ": " + what);
  };
  const RoadParams& r = s.road;
  if (r.type == RoadType::Arc) {
    if (r.radius_m == 0.0)
      fail({"road.radius_m", "road.type"},
           "must not be 0 (a signed radius: positive turns left, negative right; a straight "
           "road: road.type = \"straight\")");
    const double reach = s.initial.speed_mps * s.simulation.t_end_s;
    if (r.start_m + r.transition_m > reach)
      fail({"road.transition_m", "road.start_m", "road.type"},
           "the transition ends at " + plain(r.start_m + r.transition_m) + " m, beyond the " +
               plain(reach) +
               " m the car can cover in this run (initial.speed_mps x simulation.t_end_s); "
               "allowed: start_m + transition_m <= " +
               plain(reach) + " m");
  }
  if (r.type == RoadType::Points && r.points.empty())
    fail({"road.type"},
         "a points road needs road.points = [[s_m, curvature_1pm], ...] (at least one point)");
  if (!(r.lane_width_m > s.vehicle.width_m))
    fail({"road.lane_width_m", "vehicle.width_m"},
         "the lane (" + plain(r.lane_width_m) +
             " m) must be wider than the car (vehicle.width_m = " + plain(s.vehicle.width_m) +
             " m)");
}

// The controller's keys that depend on each other (docs/controller.md).
void check_controller(const Loader& loader, const ControllerParams& c) {
  auto fail = [&](const std::string& key, const std::string& what) {
    if (const toml::node* n = loader.find(key)) loader.fail(key, *n, what);
    throw InputError(key + ": " + what);
  };
  if (c.detect_samples != std::floor(c.detect_samples))
    fail("controller.detect_samples",
         "must be a whole number of samples, got " + plain(c.detect_samples));
  if (!c.abs) return;
  if (c.abs_slip_low >= c.abs_slip_high)
    fail(loader.find("controller.abs_slip_low") ? "controller.abs_slip_low"
                                                : "controller.abs_slip_high",
         "controller.abs_slip_low (" + plain(c.abs_slip_low) +
             ") must be below controller.abs_slip_high (" + plain(c.abs_slip_high) + ")");
  if (c.slip_limit > 0.0)
    fail("controller.abs",
         "the ABS replaces the slip limiter: set controller.slip_limit = 0 or controller.abs = "
         "false, not both");
}

// Writes a scenario as TOML, one commented line a key.
class TomlWriter {
 public:
  std::ostringstream out;

  void section(std::string_view name, std::string_view doc) {
    applies(true, "");
    if (name.empty()) return;
    out << "\n[" << name << "]  # " << doc << "\n";
  }
  // Keys that do not apply are written as comments (the file loads back).
  void applies(bool yes, std::string_view why_not) {
    applies_ = yes;
    why_not_ = why_not;
  }
  void pairs(std::string_view k, const std::vector<std::pair<double, double>>& v,
             std::string_view ua, std::string_view ub, std::string_view doc) {
    std::string pts = "[";
    for (const auto& [a, b] : v)
      pts += (pts.size() > 1 ? ", [" : "[") + number(a) + ", " + number(b) + "]";
    line(k, pts + "]", "[" + std::string(ua) + ", " + std::string(ub) + "]: " + std::string(doc));
  }
  void real(std::string_view k, const double& v, Range range, std::string_view unit,
            std::string_view doc) {
    line(k, number(v), std::string(unit) + ", " + range.describe() + ": " + std::string(doc));
  }
  void brush_real(bool applies, std::string_view k, const double& v, Range range,
                  std::string_view unit, std::string_view doc) {
    if (applies) return real(k, v, range, unit, doc);
    out << "# " << k << " = " << number(v) << "  # not used by a magic_formula tyre\n";
  }
  // An unset value is written as a comment with the value it takes (loading the file
  // back leaves it unset: the run is the same, and it follows the keys it derives from).
  void optional_real(std::string_view k, const std::optional<double>& v, double fallback,
                     Range range, std::string_view unit, std::string_view doc) {
    if (v) return real(k, *v, range, unit, doc);
    if (std::isnan(fallback)) {
      out << "# " << k << " =  # unset; " << unit << ", " << range.describe() << ": " << doc
          << "\n";
      return;
    }
    out << "# " << k << " = " << number(fallback) << "  # " << unit << ", " << range.describe()
        << ": " << doc << "\n";
  }
  void text(std::string_view k, const std::string& v, std::string_view doc) {
    line(k, quoted(v), std::string(doc));
  }
  void boolean(std::string_view k, const bool& v, std::string_view doc) {
    line(k, v ? "true" : "false", "true or false: " + std::string(doc));
  }
  template <class E, std::size_t N>
  void choice(std::string_view k, const E& v, const Choice<E> (&choices)[N], std::string_view doc) {
    line(k, quoted(std::string(name_of(choices, v))), allowed(choices) + ": " + std::string(doc));
  }
  void steer(std::string_view ka, std::string_view kp, const DriverSteerParams& s) {
    if (s.points.empty()) {
      line(ka, number(s.angle_rad),
           "rad: constant steer angle (or give " + std::string(kp) +
               " = [[t_s, delta_rad], ...] instead)");
      return;
    }
    std::string pts = "[";
    for (const auto& [t, d] : s.points)
      pts += (pts.size() > 1 ? ", [" : "[") + number(t) + ", " + number(d) + "]";
    line(kp, pts + "]", "[t_s, delta_rad] pairs, piecewise linear, held outside");
  }

 private:
  static std::string quoted(const std::string& v) {
    std::string q = "\"";
    for (char ch : v) {
      if (ch == '"' || ch == '\\') {
        q += '\\';
        q += ch;
      } else if (static_cast<unsigned char>(ch) < 0x20) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", ch);
        q += buf;
      } else {
        q += ch;
      }
    }
    return q + "\"";
  }
  void line(std::string_view k, const std::string& value, const std::string& doc) {
    if (!applies_) {
      out << "# " << k << " = " << value << "  # " << why_not_ << "\n";
      return;
    }
    out << k << " = " << value << "  # " << doc << "\n";
  }
  bool applies_ = true;
  std::string why_not_;
};

// Every key of the document must be in the schema; unknown ones get a hint.
void check_known_keys(const detail::TomlDoc& doc, const toml::table& tbl, const std::string& path) {
  const KeyCollector& sch = schema();
  for (const auto& [k, node] : tbl) {
    const std::string key = path.empty() ? std::string(k.str()) : path + "." + std::string(k.str());
    if (sch.tables.count(key)) {
      if (!node.is_table())
        throw InputError(detail::location(doc, key, node) + ": " + key + ": expected a table [" +
                         key + "], got " + detail::type_name(node));
      check_known_keys(doc, *node.as_table(), key);
      continue;
    }
    if (std::find(sch.leaves.begin(), sch.leaves.end(), key) != sch.leaves.end()) continue;

    // Unknown: suggest the closest valid key, first among the siblings, then anywhere.
    std::string best;
    std::size_t best_d = std::string::npos;
    auto consider = [&](const std::string& cand, std::string_view a, std::string_view b) {
      const std::size_t d = detail::edit_distance(a, b);
      if (d < best_d) best_d = d, best = cand;
    };
    const std::string prefix = path.empty() ? "" : path + ".";
    for (const auto& cand : sch.leaves)
      if (cand.rfind(prefix, 0) == 0 && cand.find('.', prefix.size()) == std::string::npos)
        consider(cand, cand, key);
    for (const auto& cand : sch.tables)
      if (cand.rfind(prefix, 0) == 0 && cand.find('.', prefix.size()) == std::string::npos)
        consider(cand, cand, key);
    const std::size_t limit = std::max<std::size_t>(2, k.str().size() / 3);
    if (best_d > limit) {
      best_d = std::string::npos;
      const std::string_view last = k.str();
      for (const auto& cand : sch.leaves)
        consider(cand, std::string_view(cand).substr(cand.rfind('.') + 1), last);
    }
    std::string msg = detail::location_of(k.source());
    if (doc.origins.count(key)) msg = doc.origins.find(key)->second;
    msg += ": unknown key '" + key + "'";
    if (best_d <= limit) {
      msg += "; did you mean '" + best + "'?";
    } else {
      msg += "; valid keys" +
             (path.empty() ? std::string(" at the top level") : " in [" + path + "]") + ":";
      for (const auto& cand : sch.leaves)
        if (cand.rfind(prefix, 0) == 0 && cand.find('.', prefix.size()) == std::string::npos)
          msg += " " + cand.substr(prefix.size());
      for (const auto& cand : sch.tables)
        if (cand.rfind(prefix, 0) == 0 && cand.find('.', prefix.size()) == std::string::npos)
          msg += " [" + cand + "]";
    }
    throw InputError(msg);
  }
}

// A word that is read as a string: letters, digits and the characters of file paths
// (builtin:pac2002_commonroad.tir, ../tyres/my-tyre.tir).
bool is_bare_word(std::string_view v) {
  return !v.empty() && std::all_of(v.begin(), v.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) ||
           std::string_view("_-./:+~").find(c) != std::string_view::npos;
  });
}

bool is_key_path(std::string_view k) {
  if (k.empty() || k.front() == '.' || k.back() == '.' || k.find("..") != std::string_view::npos)
    return false;
  return std::all_of(k.begin(), k.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
}

}  // namespace

namespace detail {

std::string shortest(double v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v + 0.0);
  return std::string(buf, end);
}

std::string location_of(const toml::source_region& src) {
  std::string s = src.path ? *src.path : std::string("<input>");
  if (src.begin.line > 0)
    s += ":" + std::to_string(src.begin.line) + ":" + std::to_string(src.begin.column);
  return s;
}

std::string location(const TomlDoc& doc, std::string_view key, const toml::node& node) {
  if (auto it = doc.origins.find(key); it != doc.origins.end()) return it->second;
  return location_of(node.source());
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    default:
      return "a date or time";
  }
}

std::string repr(const toml::node& n) {
  if (const auto* f = n.as_floating_point()) {
    const double v = f->get();
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    return detail::shortest(v);
  }
  if (const auto* i = n.as_integer()) return std::to_string(i->get());
  if (const auto* s = n.as_string()) return "\"" + s->get() + "\"";
  std::ostringstream os;
  os << toml::toml_formatter(n, toml::format_flags::none);
  std::string r = os.str();
  if (r.size() > 60) r = r.substr(0, 57) + "...";
  return r;
}

toml::table read_toml_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw InputError(path + ": cannot read scenario file: no such file");
  if (std::filesystem::is_directory(path, ec))
    throw InputError(path + ": cannot read scenario file: it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read scenario file: permission denied or unreadable");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return toml::parse(text.str(), path);
  } catch (const toml::parse_error& e) {
    throw InputError(location_of(e.source()) + ": malformed TOML: " + std::string(e.description()));
  }
}

void set_value(TomlDoc& doc, std::string_view key, const toml::node& value, std::string origin) {
  toml::table* tbl = &doc.root;
  std::string_view rest = key;
  std::string walked;
  for (std::size_t dot; (dot = rest.find('.')) != std::string_view::npos;) {
    const std::string part(rest.substr(0, dot));
    walked += (walked.empty() ? "" : ".") + part;
    rest.remove_prefix(dot + 1);
    toml::node* next = tbl->get(part);
    if (!next) next = &tbl->insert_or_assign(part, toml::table{}).first->second;
    if (!next->is_table())
      throw InputError(origin + ": " + std::string(key) + ": '" + walked + "' is not a table");
    tbl = next->as_table();
  }
  value.visit([&](const auto& v) { tbl->insert_or_assign(std::string(rest), v); });
  doc.origins[std::string(key)] = std::move(origin);
}

void apply_set(TomlDoc& doc, const std::string& expr) {
  const std::string origin = "--set '" + expr + "'";
  const std::size_t eq = expr.find('=');
  if (eq == std::string::npos)
    throw InputError(origin + ": expected section.key=value, e.g. blowout.wheel=RL");
  std::string key = expr.substr(0, eq), value = expr.substr(eq + 1);
  auto trim = [](std::string& s) {
    s.erase(0, s.find_first_not_of(" \t"));
    s.erase(s.find_last_not_of(" \t") + 1);
  };
  trim(key);
  trim(value);
  if (!is_key_path(key))
    throw InputError(origin + ": '" + key +
                     "' is not a key; expected section.key=value, e.g. blowout.wheel=RL");
  if (value.empty()) throw InputError(origin + ": no value after '='");
  try {
    const toml::table t = toml::parse("v = " + value, origin);
    set_value(doc, key, *t.get("v"), origin);
  } catch (const toml::parse_error&) {
    if (!is_bare_word(value))
      throw InputError(origin + ": '" + value +
                       "' is not a TOML value (a number, \"string\", bare word, boolean or array)");
    set_value(doc, key, toml::value<std::string>(value), origin);
  }
}

Scenario scenario_from(const TomlDoc& doc) {
  check_known_keys(doc, doc.root, "");
  Loader loader(doc);
  // A preset is the starting point; the document's values override it.
  Preset preset = Preset::Paper;
  loader.section("vehicle", "");
  loader.choice("preset", preset, kPresetChoices, "");
  Scenario s = preset_scenario(preset);
  s.name = doc.default_name;
  visit_fields(s, loader);
  resolve_tyre(doc, loader, "tyre.front", s.tyre_front);
  resolve_tyre(doc, loader, "tyre.rear", s.tyre_rear);
  loader.section("", "");
  check_consistency(loader, s);
  check_controller(loader, s.controller);
  return s;
}

}  // namespace detail

Scenario load_scenario(const std::string& path, const std::vector<std::string>& sets) {
  detail::TomlDoc doc;
  if (path.rfind("builtin:", 0) == 0) {
    // A shipped scenario (scenarios/manoeuvres/), compiled in.
    const std::string_view name = std::string_view(path).substr(8);
    std::vector<std::string> names;
    for (const auto& b : detail::kBuiltinScenarios) {
      names.emplace_back(std::string("builtin:") + std::string(b.name));
      if (b.name != name) continue;
      try {
        doc.root = toml::parse(b.text, path);
      } catch (const toml::parse_error& e) {
        throw InputError(detail::location_of(e.source()) +
                         ": malformed TOML: " + std::string(e.description()));
      }
    }
    if (doc.root.empty()) {
      std::string list;
      for (const auto& n : names) list += " " + n;
      throw InputError(path + ": no such built-in scenario" + detail::did_you_mean(path, names) +
                       "; built-in:" + list);
    }
    doc.default_name = std::filesystem::path(std::string(name)).stem().string();
  } else if (!path.empty()) {
    doc.root = detail::read_toml_file(path);
    doc.default_name = std::filesystem::path(path).stem().string();
  }
  for (const auto& e : sets) detail::apply_set(doc, e);
  return detail::scenario_from(doc);
}

std::string resolved_toml(const Scenario& s) {
  TomlWriter w;
  w.out << "# Scenario resolved by blowout " << kVersion
        << ": every parameter as used. SI units; see docs/conventions.md.\n";
  visit_fields(s, w);
  return w.out.str();
}

std::vector<std::string> scenario_keys() {
  return schema().leaves;
}

std::string_view wheel_name(int wheel) {
  return name_of(BlowoutParams::kWheelChoices, wheel);
}
std::string_view controller_name(ControllerType t) {
  return name_of(kControllerChoices, t);
}
std::string_view allocation_name(Allocation a) {
  return name_of(kAllocationChoices, a);
}
std::string_view method_name(Method m) {
  return name_of(kMethodChoices, m);
}

}  // namespace blowout
