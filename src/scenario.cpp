#include "blowout/scenario.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <set>
#include <span>
#include <sstream>

#include "blowout/limits.hpp"
#include "blowout/presets.hpp"
#include "blowout/tyre_files.hpp"
#include "blowout/tyre_models.hpp"
#include "blowout/version.hpp"
#include "builtin_scenarios.hpp"
#include "did_you_mean.hpp"
#include "input_file.hpp"
#include "message_text.hpp"
#include "number_text.hpp"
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
  std::vector<std::string> leaves;           // in file order, for messages
  std::set<std::string, std::less<>> known;  // the same, for look-ups
  std::set<std::string, std::less<>> tables;
  std::set<std::string, std::less<>> strings;  // the leaves whose values are strings
  // The name without its unit (mass_kg: mass), for the leaves with a unit.
  std::map<std::string, std::string, std::less<>> stems;
  // The ranges of the leaves that take whole numbers (counts).
  std::map<std::string, Range, std::less<>> whole;
  // The names in each table (the top level: ""), sorted as a document's table sorts its
  // keys, each a table or a leaf (a table where a name is both): a document's table is
  // checked against them in one pass over both.
  enum class Kind : char { Table, Leaf };
  std::map<std::string, std::vector<std::pair<std::string, Kind>>, std::less<>> children;
  std::string full(std::string_view k) const {
    return sec.empty() ? std::string(k) : sec + "." + std::string(k);
  }
  void leaf(std::string_view k, std::string_view unit, Range range) {
    leaves.push_back(full(k));
    if (range.whole) whole.emplace(full(k), range);
    const std::size_t u = k.rfind('_');
    if (!unit.empty() && unit != "-" && u != std::string_view::npos && u > 0)
      stems[full(k)] = std::string(k.substr(0, u));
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
  void real(std::string_view k, T&, Range range, std::string_view unit, std::string_view) {
    leaf(k, unit, range);
  }
  template <class T>
  void optional_real(std::string_view k, T&, double, Range range, std::string_view unit,
                     std::string_view) {
    leaf(k, unit, range);
  }
  template <class T>
  void text(std::string_view k, T&, std::string_view) {
    leaves.push_back(full(k));
    strings.insert(full(k));
  }
  template <class T>
  void boolean(std::string_view k, T&, std::string_view) {
    leaves.push_back(full(k));
  }
  template <class T, class C>
  void choice(std::string_view k, T&, const C&, std::string_view) {
    leaves.push_back(full(k));
    strings.insert(full(k));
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
  void in_use(bool, std::string_view) {}
};

const KeyCollector& schema() {
  static const KeyCollector keys = [] {
    KeyCollector k;
    Scenario s;
    visit_fields(s, k);
    k.known.insert(k.leaves.begin(), k.leaves.end());
    std::map<std::string, KeyCollector::Kind> kinds;
    for (const auto& leaf : k.leaves) kinds.emplace(leaf, KeyCollector::Kind::Leaf);
    for (const auto& table : k.tables) kinds.insert_or_assign(table, KeyCollector::Kind::Table);
    k.children[""];
    for (const auto& table : k.tables) k.children[table];
    for (const auto& [key, kind] : kinds) {  // in key order, so each table's names are sorted
      const std::size_t dot = key.rfind('.');
      const std::string parent = dot == std::string::npos ? "" : key.substr(0, dot);
      k.children[parent].emplace_back(key.substr(dot + 1), kind);
    }
    for (auto& [table, names] : k.children) std::sort(names.begin(), names.end());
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
    // The section's table, found once for its keys (null when the document has none).
    const toml::node* t = sec_.empty() ? nullptr : detail::node_at(doc_.root, sec_);
    table_ = sec_.empty() ? &doc_.root : t ? t->as_table() : nullptr;
    applies(true, "");
  }
  // The keys that follow, up to the next applies() or section, are read only when
  // `yes`; a document that gives one otherwise is refused (the value would be ignored).
  void applies(bool yes, std::string_view why_not) {
    applies_ = yes;
    why_not_ = why_not;
  }
  // Keys that may be unused but are read either way (only the resolved scenario says so).
  void in_use(bool, std::string_view) {}

  void real(std::string_view k, double& out, Range range, std::string_view unit, std::string_view) {
    const toml::node* n = find_here(k);
    if (!n) return;
    const double v = to_number(k, *n, unit);
    if (!range.contains(v))
      fail(full(k), *n,
           "must be " + range.describe() + " (" + std::string(unit) + "), got " + detail::repr(*n));
    out = v;
  }

  void optional_real(std::string_view k, std::optional<double>& out, double, Range range,
                     std::string_view unit, std::string_view doc) {
    if (!find_here(k)) return;
    double v = 0.0;
    real(k, v, range, unit, doc);
    out = v;
  }

  void text(std::string_view k, std::string& out, std::string_view) {
    const toml::node* n = find_here(k);
    if (!n) return;
    if (!n->is_string()) fail(full(k), *n, "expected a string, got " + detail::type_name(*n));
    out = n->as_string()->get();
  }

  void boolean(std::string_view k, bool& out, std::string_view) {
    const toml::node* n = find_here(k);
    if (!n) return;
    if (!n->is_boolean()) fail(full(k), *n, "expected true or false, got " + detail::type_name(*n));
    out = n->as_boolean()->get();
  }

  template <class E, std::size_t N>
  void choice(std::string_view k, E& out, const Choice<E> (&choices)[N], std::string_view) {
    const toml::node* n = find_here(k);
    if (!n) return;
    if (!n->is_string())
      fail(full(k), *n,
           "expected a string, got " + detail::type_name(*n) + "; allowed: " + allowed(choices));
    const std::string& v = n->as_string()->get();
    for (const auto& c : choices)
      if (c.name == v) {
        out = c.value;
        return;
      }
    fail(full(k), *n, "unknown value \"" + detail::shown(v) + "\"; allowed: " + allowed(choices));
  }

  void steer(std::string_view ka, std::string_view kp, DriverSteerParams& out) {
    const toml::node* na = find_here(ka);
    const toml::node* np = find_here(kp);
    const std::string key_a = full(ka), key_p = full(kp);
    if (na && np)
      fail(key_p, *np,
           "give either " + key_a + " (a constant) or " + key_p + " (a profile), not both");
    if (na) out.angle_rad = to_number(ka, *na, "rad");
    if (!np) return;
    const toml::array* arr = np->as_array();
    const std::string shape = "expected an array of [t_s, delta_rad] pairs";
    if (!arr || arr->empty())
      fail(key_p, *np, shape + (arr ? ", got an empty array" : ", got " + detail::type_name(*np)));
    out.points.clear();
    for (const toml::node& item : *arr) {
      const toml::array* pair = item.as_array();
      if (!pair || pair->size() != 2) fail(key_p, item, shape + ", got " + detail::repr(item));
      const double t = to_number(kp, *pair->get(0), "s");
      const double d = to_number(kp, *pair->get(1), "rad");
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
    const toml::node* n = find_here(k);
    if (!n) return;
    const std::string key = full(k);
    const toml::array* arr = n->as_array();
    const std::string shape =
        "expected an array of [" + std::string(ua) + ", " + std::string(ub) + "] pairs";
    if (!arr || arr->empty())
      fail(key, *n, shape + (arr ? ", got an empty array" : ", got " + detail::type_name(*n)));
    out.clear();
    for (const toml::node& item : *arr) {
      const toml::array* pair = item.as_array();
      if (!pair || pair->size() != 2) fail(key, item, shape + ", got " + detail::repr(item));
      const double a = to_number(k, *pair->get(0), ua);
      const double b = to_number(k, *pair->get(1), ub);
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
    const toml::node* n = detail::node_at(doc_.root, key);
    if (n && !applies_) fail(key, *n, why_not_);
    return n;
  }
  // The same for a key k of the current section (find(full(k)), its table found once).
  const toml::node* find_here(std::string_view k) const {
    const toml::node* n = table_ ? detail::node_at(*table_, k) : nullptr;
    if (n && !applies_) fail(full(k), *n, why_not_);
    return n;
  }

  // The number of the current section's key k (its full name only for a message).
  double to_number(std::string_view k, const toml::node& n, std::string_view unit) const {
    double v;
    if (const auto* f = n.as_floating_point())
      v = f->get();
    else if (const auto* i = n.as_integer())
      v = static_cast<double>(i->get());
    else
      fail(full(k), n,
           "expected a number (" + std::string(unit) + "), got " + detail::type_name(n));
    if (!std::isfinite(v)) fail(full(k), n, "must be a finite number, got " + detail::repr(n));
    return v;
  }

  [[noreturn]] void fail(const std::string& key, const toml::node& n,
                         const std::string& what) const {
    fail_at(key, key, n, what);
  }
  // An error of `key` located at another key's node (where `node_key` was given: its
  // line in a file, or its --set).
  [[noreturn]] void fail_at(const std::string& key, const std::string& node_key,
                            const toml::node& n, const std::string& what) const {
    throw InputError(detail::location(doc_, node_key, n) + ": " + key + ": " + what);
  }

 private:
  const detail::TomlDoc& doc_;
  std::string sec_;
  const toml::table* table_ = &doc_.root;  // the section's (null: the document has none)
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
  if (!reads_tir_file(t.model)) {
    if (file_node && !t.tir_file.empty()) {
      // The models that read one, by their names: "magic_formula".
      std::string readers, first;
      for (const auto& c : kTyreModelChoices)
        if (reads_tir_file(c.value)) {
          readers += (readers.empty() ? "" : " or ") + std::string(c.name);
          if (first.empty()) first = c.name;
        }
      loader.fail(key, *file_node,
                  "a .tir file is read only by a " + readers + " tyre, and " + sec +
                      ".model is \"" + std::string(name_of(kTyreModelChoices, t.model)) +
                      "\" (set " + sec + ".model = \"" + first + "\")");
    }
    t.tir_file.clear();
    t.mf.reset();
    return;
  }
  if (t.tir_file.empty()) {
    const std::string msg = "a " + std::string(name_of(kTyreModelChoices, t.model)) +
                            " tyre needs a .tir property file (" + key +
                            " = \"my-tyre.tir\", or builtin:NAME for a file of data/tyres/)";
    // Where the empty path was given, else where the model was chosen.
    if (file_node) loader.fail(key, *file_node, "an empty path; " + msg);
    if (const toml::node* m = loader.find(sec + ".model"))
      loader.fail_at(key, sec + ".model", *m, msg);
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
  if (!loader.find(sec + ".rolling_resistance") && t.mf) {
    // QSY1 becomes the rolling resistance, after the key's own range check: check it here.
    if (!(t.mf->QSY1 >= 0.0)) {
      const std::string at = t.mf->qsy1_line > 0 ? ":" + std::to_string(t.mf->qsy1_line) : "";
      const std::string msg = path + at + ": QSY1 = " + plain(t.mf->QSY1) +
                              " is negative; it is taken as " + sec +
                              ".rolling_resistance, which must be >= 0 (set " + sec +
                              ".rolling_resistance to use this file)";
      if (file_node) loader.fail(key, *file_node, msg);
      throw InputError(key + ": " + msg);
    }
    t.rolling_resistance = t.mf->QSY1;
  }
}

constexpr double kMinRoadRadius_m = 1.0;  // the tightest bend a road may have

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
  // A road bends no tighter than a 1 m radius (a hairpin has about 10 m): beyond, the
  // heading's arithmetic overflows long before any physics is left.
  if (r.type == RoadType::Arc && std::abs(r.radius_m) < kMinRoadRadius_m)
    fail({"road.radius_m", "road.type"}, "|radius| must be at least " + plain(kMinRoadRadius_m) +
                                             " m, got " + plain(r.radius_m) + " m");
  if (r.type == RoadType::Points)
    for (const auto& [s_m, k] : r.points)
      if (std::abs(k) > 1.0 / kMinRoadRadius_m)
        fail({"road.points"},
             "curvature " + plain(k) + " 1/m at s = " + plain(s_m) +
                 " m; allowed: |curvature_1pm| <= " + plain(1.0 / kMinRoadRadius_m) +
                 " (a radius of at least " + plain(kMinRoadRadius_m) + " m)");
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
  // Checked with the ABS off too: thresholds in this order or none (a sweep that turns the
  // ABS on must not meet them reversed only then).
  if (c.abs_slip_low >= c.abs_slip_high)
    fail(loader.find("controller.abs_slip_low") ? "controller.abs_slip_low"
                                                : "controller.abs_slip_high",
         "controller.abs_slip_low (" + plain(c.abs_slip_low) +
             ") must be below controller.abs_slip_high (" + plain(c.abs_slip_high) + ")");
  if (!c.abs) return;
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
    in_use(true, "");
    if (name.empty()) return;
    out << "\n[" << name << "]  # " << doc << "\n";
  }
  // Keys that do not apply are written as comments (the file loads back).
  void applies(bool yes, std::string_view why_not) {
    applies_ = yes;
    why_not_ = why_not;
  }
  // Keys that are read but not used are written as they are, their comment saying so.
  void in_use(bool yes, std::string_view why_not) {
    in_use_ = yes;
    unused_why_ = why_not;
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
    const bool count = range.whole && v == std::floor(v) && std::abs(v) < 1e15;
    line(k, count ? plain(v) : number(v),
         std::string(unit) + ", " + range.describe() + ": " + std::string(doc));
  }
  // An unset value is written as a comment with the value it takes (loading the file
  // back leaves it unset: the run is the same, and it follows the keys it derives from).
  void optional_real(std::string_view k, const std::optional<double>& v, double fallback,
                     Range range, std::string_view unit, std::string_view doc) {
    if (v) return real(k, *v, range, unit, doc);
    if (std::isnan(fallback)) {  // no value to show: not a key = value line
      out << "# " << k << ": unset; " << unit << ", " << range.describe() << ": " << doc << "\n";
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
      out << "# " << kp
          << " = []  # [t_s, delta_rad] pairs, piecewise linear, held outside; instead of " << ka
          << "\n";
      return;
    }
    std::string pts = "[";
    for (const auto& [t, d] : s.points)
      pts += (pts.size() > 1 ? ", [" : "[") + number(t) + ", " + number(d) + "]";
    line(kp, pts + "]", "[t_s, delta_rad] pairs, piecewise linear, held outside");
  }

 private:
  // A TOML basic string that reads back as v: control characters and DEL as \uXXXX
  // (a byte that is not UTF-8, which no TOML file holds, as U+FFFD).
  static std::string quoted(const std::string& v) {
    std::string q = "\"";
    for (std::size_t i = 0; i < v.size();) {
      const unsigned char ch = static_cast<unsigned char>(v[i]);
      if (ch == '"' || ch == '\\') {
        q += '\\';
        q += static_cast<char>(ch);
        ++i;
      } else if (ch < 0x20 || ch == 0x7f) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(ch));
        q += buf;
        ++i;
      } else if (const std::size_t n = detail::utf8_length(v, i); n > 0) {
        q.append(v, i, n);
        i += n;
      } else {
        q += "\\ufffd";
        ++i;
      }
    }
    return q + "\"";
  }
  void line(std::string_view k, const std::string& value, const std::string& doc) {
    if (!applies_) {  // what it is too: the unit, range and meaning
      out << "# " << k << " = " << value << "  # " << why_not_ << "; " << doc << "\n";
      return;
    }
    out << k << " = " << value << "  # " << (in_use_ ? "" : unused_why_ + "; ") << doc << "\n";
  }
  bool applies_ = true;
  std::string why_not_;
  bool in_use_ = true;
  std::string unused_why_;
};

// Every key of the document must be in the schema; unknown ones get a hint.
void check_known_keys(const detail::TomlDoc& doc, const toml::table& tbl, const std::string& path) {
  const KeyCollector& sch = schema();
  // The schema's names in this table, walked beside the document's (both sorted).
  const auto& names = sch.children.find(path)->second;
  auto name = names.begin();
  std::string key;  // an entry's dotted key, built in the one buffer when it is needed
  for (const auto& [k, node] : tbl) {
    // A leaf of the schema needs no more than its name (which has no dot).
    while (name != names.end() && std::string_view(name->first) < k.str()) ++name;
    const bool known = name != names.end() && name->first == k.str();
    if (known && name->second == KeyCollector::Kind::Leaf) continue;
    key.assign(path);
    if (!path.empty()) key += '.';
    key.append(k.str());
    // Where the key was given: built only for a message.
    // (The source is captured by name: clang 14 does not capture structured bindings.)
    const auto where_of = [&doc, &key, &src = k.source()] {
      const std::string* origin = detail::origin_of(doc, key);
      return origin ? *origin : detail::location_of(src);
    };
    // "vehicle.mass_kg" = 1 is the key 'vehicle.mass_kg' of the top-level table in TOML,
    // not mass_kg in [vehicle]: refused rather than ignored.
    if (k.str().find('.') != std::string_view::npos) {
      const std::string dotted = detail::shown(key);
      const std::string table = node.is_table() ? dotted : dotted.substr(0, dotted.rfind('.'));
      throw InputError(where_of() + ": \"" + detail::shown(k.str()) +
                       "\": a quoted key with a dot names no scenario key; write it unquoted (" +
                       dotted + " = ...) or as a table ([" + table + "])");
    }
    if (known) {  // a table
      if (!node.is_table())
        throw InputError(where_of() + ": " + key + ": expected a table [" + key + "], got " +
                         detail::type_name(node));
      check_known_keys(doc, *node.as_table(), key);
      continue;
    }

    // Unknown: suggest the closest valid key, first among the siblings (a name with a
    // unit also without it: mass is 0 from mass_kg), then anywhere (by the name, or a
    // stem that is the word exactly), where a key with the very name wins over a merely
    // close sibling (vehicle.abs: controller.abs).
    std::string best;
    std::size_t best_d = std::string::npos;
    const std::string_view word = k.str();
    auto consider = [&](const std::string& cand, bool sibling) {
      const std::string_view name = std::string_view(cand).substr(cand.rfind('.') + 1);
      std::size_t d = detail::edit_distance(name, word);
      if (auto st = sch.stems.find(cand); st != sch.stems.end())
        d = std::min(
            d, sibling ? detail::edit_distance(st->second, word) : (st->second == word ? 0 : d));
      if (d < best_d) best_d = d, best = cand;
    };
    const std::string prefix = path.empty() ? "" : path + ".";
    for (const auto& cand : sch.leaves)
      if (cand.rfind(prefix, 0) == 0 && cand.find('.', prefix.size()) == std::string::npos)
        consider(cand, true);
    for (const auto& cand : sch.tables)
      if (cand.rfind(prefix, 0) == 0 && cand.find('.', prefix.size()) == std::string::npos)
        consider(cand, true);
    const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
    if (best_d > 0) {
      const std::string sibling = best;
      const std::size_t sibling_d = best_d;
      best_d = std::string::npos;
      for (const auto& cand : sch.leaves) consider(cand, false);
      if (best_d > 0 && sibling_d <= limit) best = sibling, best_d = sibling_d;
    }
    std::string msg = where_of() + ": unknown key '" + detail::shown(key) + "'";
    if (path.empty() && (word == "base" || word == "grid" || word == "random")) {
      // A sweep file given where a scenario is expected.
      msg += "; '" + std::string(word) +
             "' is a sweep file's key, and a scenario has none (a sweep file runs with "
             "`blowout sweep`; a sweep's base is a scenario)";
    } else if (best_d <= limit) {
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

// A --set value that TOML does not read and that does not try to be a number, a
// string, an array or a table: read as a string (blowout.wheel=RL, name=ss-v10,
// tyre.front.tir_file=../tyres/my-tyre.tir). It must be UTF-8 (a TOML string is).
bool is_bare_word(std::string_view v) {
  if (v.empty() || std::string_view("\"'[{").find(v.front()) != std::string_view::npos)
    return false;
  return detail::is_utf8(v);
}

// A value that starts as a number does: 1e400, 1.5.2, 12abc are not strings.
bool looks_numeric(std::string_view v) {
  if (!v.empty() && (v.front() == '+' || v.front() == '-')) v.remove_prefix(1);
  return !v.empty() &&
         (std::isdigit(static_cast<unsigned char>(v.front())) ||
          (v.front() == '.' && v.size() > 1 && std::isdigit(static_cast<unsigned char>(v[1]))));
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

std::string location_of(const toml::source_region& src) {
  std::string s = src.path ? *src.path : std::string("<input>");
  if (src.begin.line > 0)
    s += ":" + std::to_string(src.begin.line) + ":" + std::to_string(src.begin.column);
  return s;
}

const toml::node* node_at(const toml::table& root, std::string_view key) {
  // A walk by the dots (toml++'s at_path also parses [index] and is several times slower).
  const toml::table* t = &root;
  for (;;) {
    const std::size_t dot = key.find('.');
    const toml::node* n = t->get(key.substr(0, dot));
    if (!n || dot == std::string_view::npos) return n;
    if (!(t = n->as_table())) return nullptr;
    key.remove_prefix(dot + 1);
  }
}

const Range* whole_number_range(std::string_view key) {
  const auto& whole = schema().whole;
  const auto it = whole.find(key);
  return it == whole.end() ? nullptr : &it->second;
}

const std::string* origin_of(const TomlDoc& doc, std::string_view key) {
  // The key itself, else the table it is in (--set 'vehicle={mass_kg=-1}'), else a key
  // inside it (--set Vehicle.mass_kg=1 makes the table 'Vehicle').
  for (std::string_view k = key;;) {
    if (auto it = doc.origins.find(k); it != doc.origins.end()) return &it->second;
    const std::size_t dot = k.rfind('.');
    if (dot == std::string_view::npos) break;
    k = k.substr(0, dot);
  }
  const std::string prefix = std::string(key) + ".";
  if (auto it = doc.origins.lower_bound(prefix);
      it != doc.origins.end() && it->first.rfind(prefix, 0) == 0)
    return &it->second;
  return nullptr;
}

std::string location(const TomlDoc& doc, std::string_view key, const toml::node& node) {
  if (const std::string* o = origin_of(doc, key)) return *o;
  if (!node.source().path && !doc.fallback_origin.empty()) return doc.fallback_origin;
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

namespace {

// Appends n to out as TOML on one line, stopping once out is longer than max.
void append_repr(std::string& out, const toml::node& n, std::size_t max, bool nested) {
  if (out.size() > max) return;
  if (const auto* f = n.as_floating_point()) {
    const double v = f->get();
    if (std::isnan(v))
      out += "nan";
    else if (std::isinf(v))
      out += v > 0 ? "inf" : "-inf";
    else
      out += nested ? number(v) : shortest(v);  // in an array: as TOML writes it
  } else if (const auto* i = n.as_integer()) {
    out += std::to_string(i->get());
  } else if (const auto* b = n.as_boolean()) {
    out += b->get() ? "true" : "false";
  } else if (const auto* s = n.as_string()) {
    out += '"' + shown(s->get(), max) + '"';
  } else if (const auto* a = n.as_array()) {
    out += a->empty() ? "[" : "[ ";
    for (std::size_t k = 0; k < a->size() && out.size() <= max; ++k) {
      if (k) out += ", ";
      append_repr(out, *a->get(k), max, true);
    }
    out += a->empty() ? "]" : " ]";
  } else if (const auto* t = n.as_table()) {
    out += '{';
    bool first = true;
    for (const auto& [k, v] : *t) {
      if (out.size() > max) break;
      out += first ? " " : ", ";
      first = false;
      out += shown(k.str(), max) + " = ";
      append_repr(out, v, max, true);
    }
    out += first ? "}" : " }";
  } else {
    // Dates and times: toml++ prints them from their integer fields.
    std::ostringstream os;
    n.visit([&](const auto& v) {
      using T = std::decay_t<decltype(v)>;
      if constexpr (toml::is_date<T> || toml::is_time<T> || toml::is_date_time<T>) os << v;
    });
    out += os.str();
  }
}

}  // namespace

std::string repr(const toml::node& n) {
  constexpr std::size_t kMax = 80;
  std::string r;
  append_repr(r, n, kMax, false);
  if (r.size() > kMax) r = r.substr(0, kMax - 3) + "...";
  return r;
}

namespace {

// Whether the UTF-8 character at t[i] is one that toml++ 3.3.0 counts as white space
// beyond ASCII (is_non_ascii_horizontal_whitespace and its vertical twin).
bool is_toml_pp_space(std::string_view t, std::size_t i) {
  const std::size_t n = utf8_length(t, i);
  if (n < 2) return false;
  char32_t c = static_cast<unsigned char>(t[i]) & (0x7F >> n);
  for (std::size_t k = 1; k < n; ++k) c = (c << 6) | (static_cast<unsigned char>(t[i + k]) & 0x3F);
  return toml::impl::is_whitespace(c);  // toml++'s own test (repaired in src/toml.hpp)
}

// The first byte beyond ASCII outside a string or a comment (or npos): TOML allows none
// there, and the message names the character and its place better than toml++'s. It
// reads values as toml++ looks ahead through them: from where a value that is not a
// string, an array or a table starts, up to a space, a line break, ']', '}', ',' or '#',
// through quotes and brackets (`x = 2"Щ"`, `x = [5.0["Щ"]`). toml++ itself no longer
// fails on such input (src/toml.hpp repairs its white-space test), so a place where this
// scan and toml++ disagree gets toml++'s own parse error.
// One more place: in a """string""", the first character after a backslash and any
// spaces and line breaks, when it is one of the characters beyond ASCII that toml++ takes
// for white space (U+00A0, U+3000, ...; TOML's white space is only space and tab).
// toml++ 3.3.0 would drop it with a line-ending backslash, silently; *unicode_space is
// then set, and the loader says so.
std::size_t non_ascii_outside_strings(std::string_view t, bool* unicode_space = nullptr) {
  enum class In { Code, Comment, Basic, Literal, MultiBasic, MultiLiteral } in = In::Code;
  const auto at = [&](std::size_t i, std::string_view w) { return t.compare(i, w.size(), w) == 0; };
  const auto beyond_ascii = [&](std::size_t i) { return static_cast<unsigned char>(t[i]) >= 0x80; };
  const auto ends_value = [](char c) {
    return std::string_view(" \t\r\n\v\f]},#").find(c) != std::string_view::npos;
  };
  // A run of quotes q inside a multi-line string, read as toml++ reads it: one or two
  // are text; three to five close the string (the first one or two of them are its last
  // characters: ''''x'''' is the string 'x'); i is left on the run's last quote.
  const auto close_multi = [&](std::size_t& i, char q) {
    std::size_t run = 1;
    while (run < 5 && i + run < t.size() && t[i + run] == q) ++run;
    if (run >= 3) in = In::Code;
    i += run - 1;
  };
  std::string nest;     // open arrays ('a') and inline tables ('t')
  bool header = false;  // inside a [table] header
  char prev = '\n';     // the last character of code, a line break at a line's start
  for (std::size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    switch (in) {
      case In::Code: {
        if (beyond_ascii(i)) return i;
        const bool value = prev == '=' || (!nest.empty() && nest.back() == 'a' && !header);
        const bool key = !value && std::string_view("\n{,.[").find(prev) != std::string_view::npos;
        if (c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f') break;
        if (c == '\n') {
          prev = '\n';
          if (nest.empty()) header = false;
          break;
        }
        if (c == '#') {
          in = In::Comment;
          break;
        }
        if ((c == '"' || c == '\'') && (value || key)) {
          const bool multi = at(i, c == '"' ? "\"\"\"" : "'''");
          in = c == '"' ? (multi ? In::MultiBasic : In::Basic)
                        : (multi ? In::MultiLiteral : In::Literal);
          if (multi) i += 2;
          prev = c;
          break;
        }
        if (c == '[') {
          if (nest.empty() && prev == '\n')
            header = true;
          else
            nest += 'a';
          prev = c;
          break;
        }
        if (c == '{') {
          nest += 't';
          prev = c;
          break;
        }
        if (c == ']' || c == '}') {
          if (!nest.empty()) nest.pop_back();
          prev = c;
          break;
        }
        if (c == '=' || c == ',' || c == '.' || !value) {
          prev = c;
          break;
        }
        // A value that is not a string, an array or a table (or a stray quote): read it
        // as toml++ looks ahead through it.
        const std::size_t start = i;
        for (; i < t.size() && !ends_value(t[i]); ++i)
          if (beyond_ascii(i)) return i;
        prev = t[i - 1];
        if (i > start) --i;  // the terminator is code (always: c is none)
        break;
      }
      case In::Comment:
        if (c == '\n') in = In::Code, prev = '\n';
        break;
      case In::Basic:
        if (c == '\\')
          ++i;
        else if (c == '"' || c == '\n')
          in = In::Code;
        break;
      case In::Literal:
        if (c == '\'' || c == '\n') in = In::Code;
        break;
      case In::MultiBasic:
        if (c == '\\') {
          std::size_t k = i + 1;
          while (k < t.size() && std::string_view(" \t\r\n").find(t[k]) != std::string_view::npos)
            ++k;
          if (k < t.size() && beyond_ascii(k) && is_toml_pp_space(t, k)) {
            if (unicode_space) *unicode_space = true;
            return k;
          }
          ++i;
        } else if (c == '"') {
          close_multi(i, c);
        }
        break;
      case In::MultiLiteral:
        if (c == '\'') close_multi(i, c);
        break;
    }
  }
  return std::string_view::npos;
}

// toml++ 3.3.0 garbles a quoted key in its "cannot redefine existing TYPE 'KEY'" message
// ('"blblowout.onset_s" ' for "blowout.onset_s"): the key is read back from the line the
// error is on, as written there (the text before '=', or inside a table header).
std::string redefinition_text(std::string_view description, std::string_view text,
                              std::size_t line) {
  const std::string d(description);
  const std::size_t at = d.find("cannot redefine existing ");
  const std::size_t open = at == std::string::npos ? at : d.find('\'', at);
  const std::size_t close = d.rfind('\'');
  if (open == std::string::npos || close <= open) return d;
  std::size_t begin = 0;
  for (std::size_t n = 1; n < line; ++n) {
    const std::size_t nl = text.find('\n', begin);
    if (nl == std::string_view::npos) return d;
    begin = nl + 1;
  }
  std::string_view l = text.substr(begin, text.find('\n', begin) - begin);
  l = trim(l);
  std::string_view key;
  if (!l.empty() && l.front() == '[') {
    const std::size_t b = l.find_first_not_of('['), e = l.find(']');
    if (b == std::string_view::npos || e == std::string_view::npos || e < b) return d;
    key = trim(l.substr(b, e - b));
  } else {
    char quote = 0;  // the '=' outside the key's quotes
    std::size_t eq = 0;
    for (; eq < l.size(); ++eq) {
      if (quote) {
        if (l[eq] == quote) quote = 0;
      } else if (l[eq] == '"' || l[eq] == '\'') {
        quote = l[eq];
      } else if (l[eq] == '=') {
        break;
      }
    }
    if (eq == l.size()) return d;
    key = trim(l.substr(0, eq));
  }
  if (key.empty()) return d;
  return d.substr(0, open) + "'" + std::string(key) + "'" + d.substr(close + 1);
}

}  // namespace

toml::table parse_toml_text(std::string_view text, const std::string& path) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // a UTF-8 byte-order mark
  bool unicode_space = false;
  if (const std::size_t bad = non_ascii_outside_strings(text, &unicode_space);
      bad != std::string_view::npos) {
    const std::size_t line_start = text.rfind('\n', bad) + 1;  // npos + 1 == 0
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i < line_start; ++i) line += text[i] == '\n';
    for (std::size_t i = line_start; i < bad; ++i)
      column += (static_cast<unsigned char>(text[i]) & 0xC0) != 0x80;
    const std::size_t n = utf8_length(text, bad);
    throw InputError(path + ":" + std::to_string(line) + ":" + std::to_string(column) +
                     (unicode_space
                          ? ": cannot read the character '" + shown(text.substr(bad, n ? n : 1)) +
                                "' after a backslash in a \"\"\"string\"\"\" (the TOML reader, "
                                "toml++ 3.3.0, takes it for white space and drops it); write it "
                                "as a \\u escape"
                          : ": malformed TOML: unexpected character '" +
                                shown(text.substr(bad, n ? n : 1)) +
                                "' outside a string or a comment (only ASCII is allowed there)"));
  }
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw InputError(location_of(e.source()) + ": malformed TOML: " +
                     shown(redefinition_text(e.description(), text, e.source().begin.line), 200));
  } catch (const TomlInternalError& e) {
    // A table header "[[[": toml++ 3.3.0 asserts where it should report an error.
    std::size_t line = 1;
    for (std::size_t p = 0; p < text.size(); p = text.find('\n', p) + 1, ++line) {
      const std::size_t b = text.find_first_not_of(" \t", p);
      if (b == std::string_view::npos) break;
      const std::size_t c = text.find_first_not_of(" \t", b + 2);
      if (text.compare(b, 2, "[[") == 0 && c != std::string_view::npos && text[c] == '[')
        throw InputError(path + ":" + std::to_string(line) + ":" + std::to_string(c - p + 1) +
                         ": malformed TOML: a table name cannot start with '['; expected "
                         "[table] or [[array-of-tables]]");
      if (text.find('\n', p) == std::string_view::npos) break;
    }
    throw InputError(path + ": malformed TOML: " + e.what());
  }
}

toml::table read_toml_file(const std::string& path, std::string_view what) {
  return parse_toml_text(read_input_file(path, what), path);
}

namespace {

void collect_entries(const toml::table& t, const std::string& prefix,
                     std::vector<std::pair<std::string, const toml::node*>>& out) {
  const KeyCollector& sch = schema();
  for (const auto& [k, node] : t) {
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    const bool leaf = sch.known.count(key) > 0;
    if (!leaf && node.is_table())
      collect_entries(*node.as_table(), key, out);
    else
      out.emplace_back(key, &node);
  }
}

}  // namespace

std::vector<std::pair<std::string, const toml::node*>> scenario_entries(const toml::table& t) {
  std::vector<std::pair<std::string, const toml::node*>> out;
  collect_entries(t, "", out);
  // In the order of the file (toml++'s tables are sorted by key): a sweep's last key
  // varies fastest.
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    const auto pa = a.second->source().begin, pb = b.second->source().begin;
    return pa.line != pb.line ? pa.line < pb.line : pa.column < pb.column;
  });
  return out;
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
  // The keys inside a table it replaces are gone, and so are their origins: a value
  // given there is this origin's (a dict's scenario["vehicle"]["mass_kg"] and then
  // --set 'vehicle={ mass_kg = -3 }' is the --set's).
  const std::string prefix = std::string(key) + ".";
  for (auto it = doc.origins.lower_bound(prefix);
       it != doc.origins.end() && it->first.compare(0, prefix.size(), prefix) == 0;)
    it = doc.origins.erase(it);
  doc.origins[std::string(key)] = std::move(origin);
}

void apply_set(TomlDoc& doc, const std::string& expr) {
  const std::string origin = "--set '" + shown(expr) + "'";
  for (const char c : expr)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      char code[8];
      std::snprintf(code, sizeof code, "U+%04X", static_cast<unsigned>(c));
      throw InputError(origin + ": a control character (" + code +
                       (c == '\n'   ? ", a newline"
                        : c == '\t' ? ", a tab"
                                    : "") +
                       "); a --set takes one key=value on one line, without control characters");
    }
  const std::size_t eq = expr.find('=');
  if (eq == std::string::npos)
    throw InputError(origin + ": expected section.key=value, e.g. blowout.wheel=RL");
  std::string key = expr.substr(0, eq), value = expr.substr(eq + 1);
  key = std::string(trim(key, " "));
  value = std::string(trim(value, " "));
  if (!is_key_path(key))
    throw InputError(origin + ": '" + shown(key) +
                     "' is not a key; expected section.key=value, e.g. blowout.wheel=RL");
  if (value.empty()) throw InputError(origin + ": no value after '='");
  // A word that starts with a letter is a TOML value only as true, false, inf or nan:
  // any other is a bare word, without asking toml++ (whose refusal is an exception).
  if (std::isalpha(static_cast<unsigned char>(value.front())) && value != "true" &&
      value != "false" && value != "inf" && value != "nan" && is_bare_word(value)) {
    set_value(doc, key, toml::value<std::string>(value), origin);
    return;
  }
  try {
    const std::string text = "v = " + value;
    // Not ASCII outside quotes: a bare word (name=café); toml++ must not see it
    // (parse_toml_text).
    if (non_ascii_outside_strings(text) != std::string::npos)
      throw TomlInternalError("not ASCII outside a string");
    const toml::table t = toml::parse(text, origin);
    set_value(doc, key, *t.get("v"), origin);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {  // toml::parse_error, TomlInternalError
    // For a key whose value is a string, any bare word is one (name=100km/h).
    if (looks_numeric(value) && !schema().strings.count(key)) {
      char* end = nullptr;
      errno = 0;
      const double d = std::strtod(value.c_str(), &end);
      if (end == value.c_str() + value.size() && (errno == ERANGE || !std::isfinite(d)) && d != 0.0)
        throw InputError(origin + ": " + shown(value) + detail::kBeyondDouble);
      const auto* pe = dynamic_cast<const toml::parse_error*>(&e);
      throw InputError(origin + ": '" + shown(value) + "' is not a number" +
                       (pe ? " (" + shown(pe->description(), 120) + ")" : std::string()));
    }
    if (!is_bare_word(value)) {
      const auto* pe = dynamic_cast<const toml::parse_error*>(&e);
      throw InputError(origin + ": '" + shown(value) + "' is not a TOML value" +
                       (pe ? " (" + shown(pe->description(), 120) + ")" : std::string()) +
                       "; allowed: a number, \"string\", bare word, boolean, array or inline "
                       "table");
    }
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

void check_run_bounds_in(const TomlDoc& doc, const Scenario& s) {
  try {
    check_run_bounds(s);
  } catch (const InputError& e) {
    // Named where the user gave one of the two keys: a --set first (the interval's, then
    // the end time's), else the file's line or the origin of the key itself (a dict's
    // keys), in the same order; else at the document's fallback origin.
    const std::string m = e.what();
    const std::string keys[] = {m.substr(0, m.find(" = ")), "simulation.t_end_s"};
    for (const std::string& k : keys)
      if (const std::string* origin = origin_of(doc, k); origin && origin->rfind("--set '", 0) == 0)
        throw InputError(*origin + ": " + m);
    for (const std::string& k : keys)
      if (const toml::node* n = node_at(doc.root, k))
        if (doc.fallback_origin.empty() || origin_of(doc, k) || n->source().path)
          throw InputError(location(doc, k, *n) + ": " + m);
    if (!doc.fallback_origin.empty()) throw InputError(doc.fallback_origin + ": " + m);
    throw;
  }
}

}  // namespace detail

namespace {

// The document of a scenario: the file (or built-in) with the overrides applied.
detail::TomlDoc scenario_doc(const std::string& path, const std::vector<std::string>& sets) {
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
  return doc;
}

// The scenario's warnings: appended to *to, or printed when to is null.
void give_warnings(const Scenario& s, std::vector<std::string>* to) {
  for (auto& w : scenario_warnings(s)) {
    if (to)
      to->push_back(std::move(w));
    else
      std::cerr << "blowout: warning: " << w << "\n";
  }
}

}  // namespace

Scenario load_scenario(const std::string& path, const std::vector<std::string>& sets,
                       std::vector<std::string>* warnings) {
  Scenario s = detail::scenario_from(scenario_doc(path, sets));
  give_warnings(s, warnings);
  return s;
}

Scenario load_scenario(const std::string& path, const std::vector<std::string>& sets) {
  return load_scenario(path, sets, nullptr);
}

Scenario load_run_scenario(const std::string& path, const std::vector<std::string>& sets,
                           std::vector<std::string>* warnings) {
  const detail::TomlDoc doc = scenario_doc(path, sets);
  Scenario s = detail::scenario_from(doc);
  detail::check_run_bounds_in(doc, s);
  give_warnings(s, warnings);
  return s;
}

Scenario load_run_scenario(const std::string& path, const std::vector<std::string>& sets) {
  return load_run_scenario(path, sets, nullptr);
}

std::vector<std::string> scenario_warnings(const Scenario& s) {
  std::vector<std::string> w;
  if (s.simulation.v_stop_mps >= s.initial.speed_mps)
    w.push_back("simulation.v_stop_mps = " + plain(s.simulation.v_stop_mps) +
                " m/s is at or above initial.speed_mps = " + plain(s.initial.speed_mps) +
                " m/s: the run ends at its start");
  if (s.blowout.wheel != kNoWheel && s.blowout.onset_s >= s.simulation.t_end_s)
    w.push_back("blowout.onset_s = " + plain(s.blowout.onset_s) +
                " s is at or after simulation.t_end_s = " + plain(s.simulation.t_end_s) +
                " s: the tyre does not burst in the run");
  double steer = s.steer.angle_rad;  // the largest in magnitude, with its sign
  for (const auto& p : s.steer.points)
    if (std::abs(p.second) > std::abs(steer)) steer = p.second;
  if (std::abs(steer) > 1.0)
    w.push_back("driver.steer: a steer angle of " + plain(steer) + " rad (" +
                plain(steer * 180.0 / 3.141592653589793) +
                " deg) is beyond +-1 rad; steer angles are in radians");
  return w;
}

std::string resolved_toml(const Scenario& s) {
  TomlWriter w;
  w.out << "# Scenario resolved by blowout " << kVersion
        << ": every parameter as used. SI units; see docs/conventions.md.\n";
  visit_fields(s, w);
  return w.out.str();
}

std::string terminal_safe(std::string_view text) {
  return detail::shown(text, std::string::npos);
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
