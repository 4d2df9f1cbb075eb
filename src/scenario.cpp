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

#include "blowout/version.hpp"
#include "scenario_toml.hpp"

namespace blowout {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The allowed interval of a number.
struct Range {
  double lo, hi;
  bool lo_incl, hi_incl;
  bool contains(double v) const {
    return (lo_incl ? v >= lo : v > lo) && (hi_incl ? v <= hi : v < hi);
  }
  std::string describe() const;
};
constexpr Range kAnyNumber{-kInf, kInf, false, false};
constexpr Range kPositive{0.0, kInf, false, false};
constexpr Range kNonNegative{0.0, kInf, true, false};
constexpr Range kSlipLimit{0.0, 1.0, true, false};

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

std::string Range::describe() const {
  if (lo == -kInf && hi == kInf) return "a finite number";
  if (hi == kInf) return std::string(lo_incl ? ">= " : "> ") + plain(lo);
  if (lo == -kInf) return std::string(hi_incl ? "<= " : "< ") + plain(hi);
  return std::string("in ") + (lo_incl ? "[" : "(") + plain(lo) + ", " + plain(hi) +
         (hi_incl ? "]" : ")");
}

template <class E>
struct Choice {
  std::string_view name;
  E value;
};
constexpr Choice<int> kWheelChoices[] = {
    {"FL", kFL}, {"FR", kFR}, {"RL", kRL}, {"RR", kRR}, {"none", kNoWheel}};
constexpr Choice<ControllerType> kControllerChoices[] = {
    {"none", ControllerType::None}, {"smc", ControllerType::Smc}, {"pid", ControllerType::Pid}};
constexpr Choice<Allocation> kAllocationChoices[] = {{"opposite_side", Allocation::OppositeSide},
                                                     {"both_sides", Allocation::BothSides}};
constexpr Choice<Method> kMethodChoices[] = {{"auto", Method::Auto},
                                             {"ark3", Method::Ark3},
                                             {"ark4", Method::Ark4},
                                             {"dopri5", Method::Dopri5},
                                             {"rk4", Method::Rk4}};

template <class E, std::size_t N>
std::string_view name_of(const Choice<E> (&choices)[N], E value) {
  for (const auto& c : choices)
    if (c.value == value) return c.name;
  return "?";
}

template <class E, std::size_t N>
std::string allowed(const Choice<E> (&choices)[N]) {
  std::string s;
  for (const auto& c : choices) s += (s.empty() ? "\"" : ", \"") + std::string(c.name) + "\"";
  return s;
}

// The schema: every section and key of a scenario file, in file order, with its unit,
// allowed values and meaning. Loading, validation, the resolved echo and the list of
// valid keys all walk this one list.
template <class S, class V>
void visit_fields(S& s, V& v) {
  v.section("", "");
  v.text("name", s.name, "short name of the scenario (default: the file name)");
  v.text("description", s.description, "what the scenario is for");

  v.section("simulation", "length of the run and output sampling");
  v.real("t_end_s", s.simulation.t_end_s, kPositive, "s",
         "end of the run if the car has not stopped");
  v.real("v_stop_mps", s.simulation.v_stop_mps, kNonNegative, "m/s",
         "the run ends when vx first falls to this speed");
  v.real("output_interval_s", s.simulation.output_interval_s, kPositive, "s",
         "time between rows of timeseries.csv (and the samples of the metrics)");

  v.section("initial", "initial state: straight ahead, wheels rolling freely");
  v.real("speed_mps", s.initial.speed_mps, kPositive, "m/s", "initial forward speed");

  v.section("vehicle", "body and wheels");
  auto& veh = s.vehicle;
  v.real("mass_kg", veh.mass_kg, kPositive, "kg", "vehicle mass m");
  v.real("yaw_inertia_kgm2", veh.yaw_inertia_kgm2, kPositive, "kg m^2", "yaw inertia Iz");
  v.real("cg_to_front_axle_m", veh.cg_to_front_axle_m, kPositive, "m", "CG to front axle Lf");
  v.real("cg_to_rear_axle_m", veh.cg_to_rear_axle_m, kPositive, "m", "CG to rear axle Lr");
  v.real("track_front_m", veh.track_front_m, kPositive, "m", "front track Tf");
  v.real("track_rear_m", veh.track_rear_m, kPositive, "m", "rear track Tr");
  v.real("cg_height_m", veh.cg_height_m, kPositive, "m", "CG height h");
  v.real("wheel_inertia_kgm2", veh.wheel_inertia_kgm2, kPositive, "kg m^2",
         "spin inertia Iw of each wheel");
  v.real("brake_torque_max_Nm", veh.brake_torque_max_Nm, kPositive, "N m",
         "brake torque limit T_max per wheel");
  v.real("gravity_mps2", veh.gravity_mps2, kPositive, "m/s^2", "gravity g");

  auto tyre = [&v](auto& t) {
    v.real("rolling_radius_m", t.rolling_radius_m, kPositive, "m", "rolling radius R0");
    v.real("half_contact_length_m", t.half_contact_length_m, kPositive, "m",
           "half contact length a0");
    v.real("tread_stiffness_x_Npm2", t.tread_stiffness_x_Npm2, kPositive, "N/m^2",
           "longitudinal tread stiffness ktx0 (C_kappa = 2 ktx a^2)");
    v.real("tread_stiffness_y_Npm2", t.tread_stiffness_y_Npm2, kPositive, "N/m^2",
           "lateral tread stiffness kty0 (C_alpha = 2 kty a^2)");
    v.real("friction", t.friction, kPositive, "-", "tyre-road friction mu0 (mu_x = mu_y)");
  };
  v.section("tyre.front", "both front tyres (nominal)");
  tyre(s.tyre_front);
  v.section("tyre.rear", "both rear tyres (nominal)");
  tyre(s.tyre_rear);

  v.section("blowout", "the burst tyre's parameters ramp linearly to ratio * nominal");
  auto& b = s.blowout;
  v.choice("wheel", b.wheel, kWheelChoices, "burst tyre");
  v.real("onset_s", b.onset_s, kNonNegative, "s", "blow-out onset t0");
  v.real("duration_s", b.duration_s, kPositive, "s", "length of the parameter ramp");
  v.real("ratio_stiffness_x", b.ratio_stiffness_x, kPositive, "-", "ktx burst / nominal");
  v.real("ratio_stiffness_y", b.ratio_stiffness_y, kPositive, "-", "kty burst / nominal");
  v.real("ratio_radius", b.ratio_radius, kPositive, "-", "rolling radius burst / nominal");
  v.real("ratio_contact_length", b.ratio_contact_length, kPositive, "-",
         "contact length burst / nominal");
  v.real("ratio_friction", b.ratio_friction, kPositive, "-",
         "friction burst / nominal (the paper's x20)");

  v.section("driver.brake", "driver brake torque: a ramp from start_s, then held");
  v.real("start_s", s.brake.start_s, kNonNegative, "s", "start of braking");
  v.real("ramp_s", s.brake.ramp_s, kNonNegative, "s", "ramp time to full torque (0: a step)");
  v.real("front_Nm", s.brake.front_Nm, kNonNegative, "N m", "torque on each front wheel");
  v.real("rear_Nm", s.brake.rear_Nm, kNonNegative, "N m", "torque on each rear wheel");

  v.section("driver.steer", "front steer angle (positive left)");
  v.steer("angle_rad", "points", s.steer);

  v.section("controller", "stability controller, sampled with a zero-order hold");
  auto& c = s.controller;
  v.choice("type", c.type, kControllerChoices, "control law");
  v.real("sample_time_s", c.sample_time_s, kPositive, "s", "sample period Ts");
  v.real("gain_k", c.gain_k, kPositive, "rad/s^2", "SMC switching gain k");
  v.real("boundary_layer", c.boundary_layer, kPositive, "rad/s", "SMC boundary layer Phi");
  v.real("lambda", c.lambda, kNonNegative, "1/s", "SMC integral weight (s = e + lambda E)");
  v.real("detect_delay_s", c.detect_delay_s, kNonNegative, "s",
         "control starts at blow-out onset + this");
  v.choice("allocation", c.allocation, kAllocationChoices,
           "which wheels brake: the side opposite the burst tyre, or either side");
  v.real("actuator_time_constant_s", c.actuator_time_constant_s, kNonNegative, "s",
         "first-order lag of the control brake torque (0: none)");
  v.real("slip_limit", c.slip_limit, kSlipLimit, "-",
         "ABS-like limit on the braking slip of every wheel (0: off)");
  v.real("pid_kp_Nms", c.pid_kp_Nms, kNonNegative, "N m s/rad", "PID proportional gain");
  v.real("pid_ki_Nm", c.pid_ki_Nm, kNonNegative, "N m/rad", "PID integral gain");
  v.real("pid_kd_Nms2", c.pid_kd_Nms2, kNonNegative, "N m s^2/rad", "PID derivative gain");

  v.section("numerics", "integration and regularisation");
  auto& n = s.numerics;
  v.real("slip_speed_floor_mps", n.slip_speed_floor_mps, kPositive, "m/s",
         "v_eps: slip denominators never fall below this");
  v.real("lock_speed_omega_radps", n.lock_speed_omega_radps, kPositive, "rad/s",
         "omega_eps: brake torque fades in below this wheel speed");
  v.choice("method", n.method, kMethodChoices,
           "integrator: auto (ark3 where the wheel spins are stiff, dopri5 where not), ark3 "
           "or ark4 (adaptive IMEX, implicit in the wheel spins), dopri5 (adaptive, explicit) "
           "or rk4 (fixed step); docs/model.md");
  v.real("rel_tol", n.rel_tol, kPositive, "-", "relative tolerance of the adaptive methods");
  v.real("abs_tol", n.abs_tol, kPositive, "-", "absolute tolerance of the adaptive methods");
  v.real("fixed_step_s", n.fixed_step_s, kPositive, "s", "rk4 step");
  v.real("load_transfer_tol", n.load_transfer_tol, kPositive, "-",
         "relative tolerance of the load-transfer loop");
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
  void text(std::string_view k, T&, std::string_view) {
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

  void section(std::string_view name, std::string_view) { sec_ = name; }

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

  void text(std::string_view k, std::string& out, std::string_view) {
    const std::string key = full(k);
    const toml::node* n = find(key);
    if (!n) return;
    if (!n->is_string()) fail(key, *n, "expected a string, got " + detail::type_name(*n));
    out = n->as_string()->get();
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

 private:
  std::string full(std::string_view k) const {
    return sec_.empty() ? std::string(k) : sec_ + "." + std::string(k);
  }
  const toml::node* find(const std::string& key) const { return doc_.root.at_path(key).node(); }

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

  const detail::TomlDoc& doc_;
  std::string sec_;
};

// Writes a scenario as TOML, one commented line a key.
class TomlWriter {
 public:
  std::ostringstream out;

  void section(std::string_view name, std::string_view doc) {
    if (name.empty()) return;
    out << "\n[" << name << "]  # " << doc << "\n";
  }
  void real(std::string_view k, const double& v, Range range, std::string_view unit,
            std::string_view doc) {
    line(k, number(v), std::string(unit) + ", " + range.describe() + ": " + std::string(doc));
  }
  void text(std::string_view k, const std::string& v, std::string_view doc) {
    line(k, quoted(v), std::string(doc));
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
    out << k << " = " << value << "  # " << doc << "\n";
  }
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

bool is_bare_word(std::string_view v) {
  return !v.empty() && std::all_of(v.begin(), v.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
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

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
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
  Scenario s;
  s.name = doc.default_name;
  Loader loader(doc);
  visit_fields(s, loader);
  return s;
}

}  // namespace detail

Scenario load_scenario(const std::string& path, const std::vector<std::string>& sets) {
  detail::TomlDoc doc;
  if (!path.empty()) {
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
  return name_of(kWheelChoices, wheel);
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
