#include "blowout/reproduce.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <ostream>
#include <span>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "blowout/atomic_dir.hpp"
#include "blowout/output.hpp"
#include "blowout/scenario.hpp"
#include "blowout/version.hpp"
#include "did_you_mean.hpp"
#include "report_text.hpp"
#include "subprocess.hpp"

namespace blowout {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// A set of cases shown together: overlaid in a figure, and compared in pairs (baseline,
// case) in the tables; by default each case against the group's first.
struct ReproGroup {
  std::string id;
  std::string title;
  std::vector<std::string> cases;
  std::vector<std::pair<std::string, std::string>> pairs = {};
  // Appended to the figure legend of the members taken from another section.
  std::string borrowed_label = {};
  // One per pair, if any: the start of the sentence that says what changes in that pair.
  std::vector<std::string> pair_leads = {};
};

struct Controllers {
  const char* id;
  const char* label;
  std::vector<std::string> overrides;
};

const std::vector<Controllers>& paper_controllers() {
  static const std::vector<Controllers> c = {{"none", "no control", {"controller.type=none"}},
                                             {"smc", "paper SMC", {"controller.type=smc"}},
                                             {"smc-int",
                                              "SMC, integral surface (lambda = 2)",
                                              {"controller.type=smc", "controller.lambda=2"}},
                                             {"pid", "yaw-rate PID", {"controller.type=pid"}}};
  return c;
}

const std::vector<std::string> kWet = {"tyre.front.friction=0.5", "tyre.rear.friction=0.5"};
const std::vector<std::string> kNoBrake = {"driver.brake.front_Nm=0", "driver.brake.rear_Nm=0",
                                           "simulation.t_end_s=8"};
// Slip limit of the wet-road set: below the slip at which the locked wheels lose their
// side force, above the slip the driver's braking needs on mu = 0.5 (docs/controller.md).
const std::string kWetSlipLimit = "controller.slip_limit=0.1";
const std::string kFrictionRatio1 = "blowout.ratio_friction=1";
// The BMW 320i preset with brush tyres at the paper's values, the preset's rolling radius
// (0.344 m) and rolling resistance (0.01) kept: only the tyre model differs from the preset.
const std::vector<std::string> kBmw = {"vehicle.preset=bmw_320i"};
const std::vector<std::string> kBmwBrush = {"vehicle.preset=bmw_320i",
                                            "tyre.front.model=brush",
                                            "tyre.rear.model=brush",
                                            "tyre.front.half_contact_length_m=0.1",
                                            "tyre.rear.half_contact_length_m=0.1",
                                            "tyre.front.tread_stiffness_x_Npm2=4e6",
                                            "tyre.rear.tread_stiffness_x_Npm2=4e6",
                                            "tyre.front.tread_stiffness_y_Npm2=2.5e6",
                                            "tyre.rear.tread_stiffness_y_Npm2=3.25e6",
                                            "tyre.front.friction=0.9",
                                            "tyre.rear.friction=0.9"};
// The blow-out as published measurements describe it: the burst tyre keeps its friction,
// and its rolling resistance (0.013 inflated) rises about thirtyfold.
const std::vector<std::string> kFlatTyreDrag = {
    kFrictionRatio1, "tyre.front.rolling_resistance=0.013", "tyre.rear.rolling_resistance=0.013",
    "blowout.ratio_rolling_resistance=30"};

// The driver-in-the-loop set: the shipped manoeuvres, each with the path follower
// reacting after 0.5, 1.0 and 1.5 s.
struct Manoeuvre {
  const char* id;
  const char* file;
  const char* title;
  const char* road;  // "the curve": in a sentence
};
const std::vector<Manoeuvre> kManoeuvres = {
    {"curve", "builtin:manoeuvres/curve-400m.toml",
     "400 m left curve, RL (inner) burst in the curve", "the curve"},
    {"dlc", "builtin:manoeuvres/double-lane-change.toml",
     "double lane change (3.5 m), FL burst in the middle", "the double lane change"},
    {"straight", "builtin:manoeuvres/straight-path-follower.toml",
     "straight road (the paper's FL case), path follower", "the straight road"}};
const std::vector<std::string> kReactionTimes = {"0.5", "1.0", "1.5"};
// The controllers of the set: the first three of the paper's.
constexpr std::size_t kDriverControllers = 3;
std::string driver_case(const Manoeuvre& m, const std::string& reaction, const std::string& ctrl) {
  return std::string(m.id) + "-r" + reaction + "-" + ctrl;
}
// The section "what a controller must know": the wet road of the extensions (the road's
// friction factor), the wheel-speed detector, the ABS.
const std::string kRoadWet = "road.friction_factor=0.55";
const std::string kDetect = "controller.detection=wheel_speed";
const std::string kAbs = "controller.abs=true";

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::vector<ReproGroup> reproduction_groups() {
  std::vector<ReproGroup> g;
  for (const char* w : {"FL", "RL", "FR", "RR"})
    for (const char* b : {"brake", "nobrake"}) {
      ReproGroup grp{lower(w) + "-" + b,
                     std::string(w) + " burst, " +
                         (b == std::string("brake") ? "driver braking" : "no braking"),
                     {}};
      for (const auto& c : paper_controllers()) grp.cases.push_back(grp.id + "-" + c.id);
      g.push_back(grp);
    }
  for (const char* w : {"fl", "rl"}) {
    const std::string W = w == std::string("fl") ? "FL" : "RL";
    g.push_back({std::string("wet-") + w,
                 W + " burst, driver braking, wet road (mu = 0.5)",
                 {std::string("wet-") + w + "-none", std::string("wet-") + w + "-smc",
                  std::string("wet-") + w + "-smc-abs"}});
    // The friction groups compare each x1 case with its x20 twin from the other sets.
    for (const bool wet : {false, true}) {
      const std::string x20 = wet ? std::string("wet-") + w + "-" : std::string(w) + "-brake-";
      const std::string x1 = std::string(wet ? "wet-" : "") + "mu1-" + w + "-";
      g.push_back({std::string("friction-") + (wet ? "wet-" : "dry-") + w,
                   W + " burst, driver braking, " + (wet ? "wet" : "dry") +
                       ": burst-tyre friction x20 against x1",
                   {x20 + "none", x1 + "none", x20 + "smc", x1 + "smc"},
                   {{x20 + "none", x1 + "none"}, {x20 + "smc", x1 + "smc"}},
                   ", friction x20"});
    }
  }
  for (const char* w : {"fl", "rl"}) {
    const std::string W = w == std::string("fl") ? "FL" : "RL";
    const std::string bmw = std::string("bmw-") + w + "-", lit = std::string("lit-") + w + "-",
                      paper = std::string(w) + "-brake-";
    g.push_back({std::string("tyres-") + w,
                 W + " burst, driver braking, BMW 320i: Magic Formula against brush tyres",
                 {bmw + "brush-none", bmw + "mf-none", bmw + "brush-smc", bmw + "mf-smc"},
                 {{bmw + "brush-none", bmw + "mf-none"}, {bmw + "brush-smc", bmw + "mf-smc"}},
                 "",
                 {W + " burst, BMW 320i, no control, brush → Magic Formula tyres",
                  W + " burst, BMW 320i, paper SMC, brush → Magic Formula tyres"}});
    g.push_back({std::string("literature-") + w,
                 W + " burst, driver braking: flat-tyre drag (friction x1, rolling resistance "
                     "x30) against the paper's x20 friction",
                 {paper + "none", lit + "none", paper + "smc", lit + "smc"},
                 {{paper + "none", lit + "none"}, {paper + "smc", lit + "smc"}},
                 ", the paper's blow-out (friction x20)",
                 {W + " burst, no control, the paper's blow-out → flat-tyre drag",
                  W + " burst, paper SMC, the paper's blow-out → flat-tyre drag"}});
  }
  for (const auto& m : kManoeuvres) {
    ReproGroup react{std::string(m.id) + "-reaction",
                     std::string(m.title) + ": reaction times 0.5, 1.0, 1.5 s, no control",
                     {}};
    for (const auto& r : kReactionTimes) react.cases.push_back(driver_case(m, r, "none"));
    g.push_back(react);
    ReproGroup ctrl{std::string(m.id) + "-control",
                    std::string(m.title) + ": reaction 1.0 s, with and without control",
                    {}};
    for (std::size_t k = 0; k < kDriverControllers; ++k)
      ctrl.cases.push_back(driver_case(m, "1.0", paper_controllers()[k].id));
    for (std::size_t k = 1; k < kDriverControllers; ++k)
      ctrl.pair_leads.push_back(std::string(m.title) + ", reaction 1.0 s, no control → " +
                                paper_controllers()[k].label);
    g.push_back(ctrl);
  }
  for (const char* w : {"fl", "fr", "rl", "rr"}) {
    const std::string W = upper(w), k = std::string("know-") + w + "-";
    g.push_back({std::string("know-") + w,
                 W + " burst, driver braking, paper SMC: told the onset against the wheel-speed "
                     "detector, dry and wet (road friction 0.55)",
                 {k + "dry-known", k + "dry-wheel", k + "wet-known", k + "wet-wheel"},
                 {{k + "dry-known", k + "dry-wheel"}, {k + "wet-known", k + "wet-wheel"}}});
  }
  for (const char* w : {"fl", "rl"}) {
    const std::string W = upper(w), k = std::string("know-") + w + "-wet-";
    g.push_back(
        {std::string("abs-wet-") + w,
         W + " burst, driver braking, wet road (friction 0.55): ABS alone, SMC alone, "
             "SMC + ABS",
         {k + "none", k + "abs", k + "known", k + "smc-abs"},
         {{k + "none", k + "abs"}, {k + "none", k + "known"}, {k + "known", k + "smc-abs"}}});
  }
  g.push_back(
      {"lqr",
       "FL and RL bursts, driver braking: the paper SMC against the LQR",
       {"know-fl-dry-known", "know-fl-dry-lqr", "know-rl-dry-known", "know-rl-dry-lqr"},
       {{"know-fl-dry-known", "know-fl-dry-lqr"}, {"know-rl-dry-known", "know-rl-dry-lqr"}}});
  for (auto& grp : g)
    if (grp.pairs.empty())
      for (std::size_t k = 1; k < grp.cases.size(); ++k)
        grp.pairs.emplace_back(grp.cases.front(), grp.cases[k]);
  return g;
}

// The figures of the report: the groups drawn, in order.
const std::vector<std::string> kFigureGroups = {"fl-brake",
                                                "rl-brake",
                                                "fl-nobrake",
                                                "rl-nobrake",
                                                "wet-fl",
                                                "wet-rl",
                                                "friction-dry-fl",
                                                "friction-wet-fl",
                                                "tyres-fl",
                                                "tyres-rl",
                                                "literature-fl",
                                                "literature-rl",
                                                "curve-reaction",
                                                "curve-control",
                                                "dlc-reaction",
                                                "dlc-control",
                                                "straight-reaction",
                                                "straight-control",
                                                "know-fl",
                                                "know-rl",
                                                "abs-wet-fl",
                                                "abs-wet-rl",
                                                "lqr"};

// printf-formatted; a value that rounds to zero is shown without a sign ("0.00", not
// "-0.00": the sign of a heading of 1e-6 deg says nothing).
std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  std::string out = buf;
  if (out.size() > 1 && out[0] == '-' && out.find_first_not_of("0.", 1) == std::string::npos)
    out.erase(0, 1);
  return out;
}

std::string pct(double now, double before) {
  return detail::relative_change(now, before);
}

// The relative change of two values as printed with f, so that the percentage is that of
// the numbers beside it ("0.95 → 0.95 (0%)", never "(+1%)").
// (f_before: the format of `before`, when the two are printed differently.)
std::string pct_shown(double now, double before, const char* f, const char* f_before = nullptr) {
  return pct(std::stod(fmt(f, now)), std::stod(fmt(f_before ? f_before : f, before)));
}

struct Outcome {
  const ReproCase* c = nullptr;
  Scenario s;
  Metrics m;
  bool ok = false;
  std::string error;
  std::vector<std::string> warnings;  // the scenario's, then the run's (none expected)
};

// The final heading a table shows: psi on the straight road (the paper's), the heading
// error against the road on a curved one.
double final_heading(const Scenario& s, const Metrics& m) {
  return s.road.type == RoadType::Straight ? m.psi_end_rad : m.heading_error_end_rad;
}
double final_heading(const Outcome& o) {
  return final_heading(o.s, o.m);
}

using detail::CellKind;
using detail::ReportColumn;
using Value = std::optional<double>;
using Sc = const Scenario&;
using Me = const Metrics&;
constexpr ReportColumn kColumns[] = {
    {"case", CellKind::Case,
     "the case's name; its time series and resolved scenario are in cases/<case>/"},
    {"controller", CellKind::Controller,
     "what controls the car, and what differs from the section's setting"},
    {"max lateral deviation (m)", CellKind::Number,
     "the largest distance of the CG from the lane's centre line (the road's centre line on a "
     "curve or with the driver)",
     [](Sc, Me m) -> Value { return m.max_lateral_deviation_m; }, 3},
    {"lane exit (s)", CellKind::TimeOrNone,
     "the first output sample where that distance exceeds (lane width − car width) / 2, for the "
     "case's own car and lane; none: the car stays in its lane",
     [](Sc, Me m) -> Value { return m.lane_exit_time_s; }, 2},
    {"final heading (deg)", CellKind::Number,
     "ψ at the end on a straight road, the heading error against the road on a curved one",
     [](Sc s, Me m) -> Value { return final_heading(s, m) * kDeg; }, 2},
    {"peak yaw rate (deg/s)", CellKind::Number,
     "the largest |r| over the whole run, a manoeuvre before the blow-out included",
     [](Sc, Me m) -> Value { return m.peak_yaw_rate_radps * kDeg; }, 2},
    {"peak sideslip (deg)", CellKind::Number,
     "the largest |atan2(vy, vx)| over the whole run, at speeds of at least %g m/s",
     [](Sc, Me m) -> Value { return m.peak_sideslip_rad * kDeg; }, 2,
     [] { return kSideslipMinSpeed_mps; }},
    {"spun", CellKind::YesNo,
     "yes: the heading turned more than %g° from the road's at some sample",
     [](Sc, Me m) -> Value { return m.spun ? 1.0 : 0.0; }, 0,
     [] { return kSpinHeading_rad * kDeg; }},
    {"path after blow-out (m)", CellKind::Number,
     "the distance the CG travels from the onset to the end",
     [](Sc, Me m) -> Value { return m.path_after_blowout_m; }, 2},
    {"stop time (s)", CellKind::StopTime,
     "when the speed √(vx² + vy²) fell to v_stop; (not stopped): the end of the run, t_end",
     [](Sc, Me m) -> Value { return m.stop_time_s; }, 3},
    {"speed at the end (km/h)", CellKind::Number, "√(vx² + vy²) at the end",
     [](Sc, Me m) -> Value { return m.speed_end_mps * 3.6; }, 1},
    {"peak commanded control torque (N m)", CellKind::Number,
     "the largest brake torque the controller commands on one wheel; a brake applies at most "
     "brake_torque_max_Nm (%g N m on the paper's car), so a saturated controller shows more "
     "than that",
     [](Sc, Me m) -> Value { return m.peak_brake_torque_control_Nm; }, 0,
     [] { return VehicleParams{}.brake_torque_max_Nm; }},
    {"detected (wheel at s)", CellKind::Detection,
     "the wheel the controller takes for the burst one, and when it knew: at the onset when it "
     "is told (shown for every told case, with or without a controller), when the wheel-speed "
     "detector fired, or never",
     [](Sc, Me m) -> Value { return m.detection_time_s; }, 2},
    {"control effort (N m s)", CellKind::Number,
     "the integral over time of the commanded control torques, summed over the wheels",
     [](Sc, Me m) -> Value { return m.control_effort_Nms; }, 0},
    {"control chatter (N m/s)", CellKind::Number,
     "the total variation of the commanded control torques over the controller's samples, "
     "divided by the controlled time",
     [](Sc, Me m) -> Value { return m.control_chatter_Nmps; }, 0},
};

using detail::report_column;

// A value as column c prints it.
std::string printed(const ReportColumn& c, double v) {
  return fmt(c.format().c_str(), v);
}

std::string table_header() {
  std::string h = "|", rule = "|";
  for (const ReportColumn& c : kColumns) {
    h += " " + std::string(c.header) + " |";
    const bool text =
        c.kind == CellKind::Case || c.kind == CellKind::Controller || c.kind == CellKind::YesNo;
    rule += text ? "---|" : "---:|";
  }
  return h + "\n" + rule + "\n";
}

// The legend of the tables, under the report's title.
std::string legend() {
  std::string t = "How to read the tables (docs/model.md, \"Metrics\", defines each metric):\n\n";
  for (const ReportColumn& c : kColumns) {
    std::string meaning = c.meaning;
    if (c.quoted) meaning = meaning.replace(meaning.find("%g"), 2, fmt("%g", c.quoted()));
    t += "- **" + std::string(c.header) + "**: " + meaning + ".\n";
  }
  t += "- The comparison tables under them show a metric before → after, and the change "
       "relative to before, computed from the numbers as printed; their final heading is its "
       "size, |ψ| or |e_ψ|.\n";
  return t;
}

std::string table_row(const Outcome& o) {
  if (!o.ok)
    return "| " + o.c->id + " | " + o.c->label + " | failed: " + o.error + " |" +
           std::string(std::size(kColumns) - 3, '|') + "\n";
  std::string row = "|";
  for (const ReportColumn& c : kColumns) {
    const std::string cell = c.kind == CellKind::Case         ? o.c->id
                             : c.kind == CellKind::Controller ? o.c->label
                                                              : detail::report_cell(c, o.s, o.m);
    row += " " + cell + " |";
  }
  return row + "\n";
}

std::string comparison_header() {
  return "| against | case | max lateral deviation (m) | final heading's size (deg) | path after "
         "blow-out (m) | peak yaw rate (deg/s) |\n|---|---|---|---|---|---|\n";
}

// "3.514 -> 0.351 (-90%)"
std::string change(double before, double now, const char* f) {
  return fmt(f, before) + " → " + fmt(f, now) + " (" + pct_shown(now, before, f) + ")";
}

// The change of a column's value, printed as the cases' table prints it (size: of its
// absolute value).
std::string column_change(const char* header, const Outcome& base, const Outcome& o,
                          bool size = false) {
  const ReportColumn& c = report_column(header);
  const double a = *c.value(base.s, base.m), b = *c.value(o.s, o.m);
  return change(size ? std::abs(a) : a, size ? std::abs(b) : b, c.format().c_str());
}

std::string comparison_row(const Outcome& base, const Outcome& o) {
  return "| " + base.c->id + " | " + o.c->id + " | " +
         column_change("max lateral deviation (m)", base, o) + " | " +
         column_change("final heading (deg)", base, o, true) + " | " +
         column_change("path after blow-out (m)", base, o) + " | " +
         column_change("peak yaw rate (deg/s)", base, o) + " |\n";
}

json comparison_json(const Outcome& base, const Outcome& o) {
  json j;
  j["baseline"] = base.c->id;
  j["case"] = o.c->id;
  auto d = [&](const char* name, double before, double now) {
    j[std::string(name) + "_change"] = now - before;
    j[std::string(name) + "_change_rel"] =
        before != 0.0 ? json((now - before) / std::abs(before)) : json(nullptr);
  };
  d("max_lateral_deviation_m", base.m.max_lateral_deviation_m, o.m.max_lateral_deviation_m);
  d("abs_final_heading_rad", std::abs(final_heading(base)), std::abs(final_heading(o)));
  d("path_after_blowout_m", base.m.path_after_blowout_m, o.m.path_after_blowout_m);
  d("peak_yaw_rate_radps", base.m.peak_yaw_rate_radps, o.m.peak_yaw_rate_radps);
  return j;
}

// One clause of a comparison sentence: "the peak yaw rate rises from 1.70 to 3.59 deg/s
// (+111%)". The direction is that of the numbers as printed (the tables' precision), so the
// sentence never claims a change its table does not show.
std::string change_clause(const std::string& what, double before, double now, const char* f,
                          const std::string& unit, const char* up, const char* down) {
  const std::string b = fmt(f, before), n = fmt(f, now);
  const double db = std::stod(b), dn = std::stod(n);
  if (dn == db) return what + " stays at " + b + " " + unit;
  return what + " " + (dn > db ? up : down) + " from " + b + " to " + n + " " + unit + " (" +
         pct(dn, db) + ")";
}

// Whether two values, as printed, are of opposite signs (neither printed as zero).
bool opposite_signs(double a, double b, const char* f) {
  const double pa = std::stod(fmt(f, a)), pb = std::stod(fmt(f, b));
  return pa * pb < 0.0;
}

// Where a lateral offset lies against the burst wheel w (y > 0 is left).
std::string burst_side(int w, double offset) {
  return (offset > 0.0) == is_left(w) ? "towards the burst side" : "away from the burst side";
}

// ", and the car ends on the other side of the centre line (2.07 m towards the burst
// side → 10.80 m away from the burst side)" when the final lateral offsets, as printed,
// are of opposite signs.
std::string other_side_clause(const Outcome& base, const Outcome& o) {
  const double a = base.m.lateral_offset_end_m, b = o.m.lateral_offset_end_m;
  if (!opposite_signs(a, b, "%.2f")) return "";
  const auto side = [](const Outcome& c, double end) {
    const int w = c.s.blowout.wheel;
    return w == kNoWheel ? std::string(end > 0.0 ? "left" : "right") : burst_side(w, end);
  };
  return ", and the car ends on the other side of the centre line (" + fmt("%.2f", std::abs(a)) +
         " m " + side(base, a) + " → " + fmt("%.2f", std::abs(b)) + " m " + side(o, b) + ")";
}

// Whether the car leaves its lane, before and after.
std::string lane_clause(const Metrics& a, const Metrics& b) {
  const auto& ta = a.lane_exit_time_s;
  const auto& tb = b.lane_exit_time_s;
  if (!ta && !tb) return "the car stays in its lane in both";
  if (ta && !tb)
    return "the car now stays in its lane (before, it left at " + fmt("%.2f", *ta) + " s)";
  if (!ta && tb) return "the car now leaves its lane, at " + fmt("%.2f", *tb) + " s";
  const std::string sa = fmt("%.2f", *ta), sb = fmt("%.2f", *tb);
  const double da = std::stod(sa), db = std::stod(sb);
  return "the car leaves its lane in both, " +
         (da == db ? "at " + sa + " s"
                   : std::string(db > da ? "later" : "earlier") + " (" + sa + " → " + sb + " s)");
}

// What changes from `base` to `o`, in one sentence that repeats the comparison table's
// numbers: "<lead>: the max lateral deviation falls from ... ; the car ...; ...".
std::string comparison_sentence(const std::string& lead, const Outcome& base, const Outcome& o) {
  const Metrics &a = base.m, &b = o.m;
  return lead + ": " +
         change_clause("the max lateral deviation", a.max_lateral_deviation_m,
                       b.max_lateral_deviation_m, "%.3f", "m", "rises", "falls") +
         other_side_clause(base, o) + "; " + lane_clause(a, b) + "; " +
         change_clause(base.s.road.type == RoadType::Straight ? "the final heading's size"
                                                              : "the final heading error's size",
                       std::abs(final_heading(base)) * kDeg, std::abs(final_heading(o)) * kDeg,
                       "%.2f", "deg", "rises", "falls") +
         (opposite_signs(final_heading(base) * kDeg, final_heading(o) * kDeg, "%.2f")
              ? " and its sign flips (" + fmt("%.2f", final_heading(base) * kDeg) + " → " +
                    fmt("%.2f", final_heading(o) * kDeg) + " deg)"
              : "") +
         "; " +
         change_clause(base.s.driver.model != DriverModel::OpenLoop
                           ? "the peak yaw rate over the whole run (the manoeuvre's included)"
                           : "the peak yaw rate",
                       a.peak_yaw_rate_radps * kDeg, b.peak_yaw_rate_radps * kDeg, "%.2f", "deg/s",
                       "rises", "falls") +
         "; " +
         change_clause("the path after blow-out", a.path_after_blowout_m, b.path_after_blowout_m,
                       "%.2f", "m", "lengthens", "shortens") +
         ".";
}

// What happened to a car, in words from its metrics, each number as the cases' table
// prints it: "spins, leaves its lane at 3.15 s, deviates 9.351 m and is still going at
// 20.3 km/h when the run ends (15.000 s)".
std::string fate(const Outcome* o) {
  const Metrics& m = o->m;
  const auto shown = [&](const char* header) {
    const ReportColumn& c = report_column(header);
    return printed(c, *c.value(o->s, m));
  };
  std::string t = m.spun ? "spins" : "does not spin";
  t += m.lane_exit_time_s ? ", leaves its lane at " + shown("lane exit (s)") + " s"
                          : std::string(", stays in its lane");
  t += ", deviates " + shown("max lateral deviation (m)") + " m";
  t += m.stopped ? " and stops at " + shown("stop time (s)") + " s"
                 : " and is still going at " + shown("speed at the end (km/h)") +
                       " km/h when the run ends (" + shown("stop time (s)") + " s)";
  return t;
}

// Where a case's car goes against its burst wheel: "towards the burst side" when its
// final lateral offset is on that side (y > 0 is left) and is its largest, "away from the
// burst side" the other way, "aside (it ends ... m towards ...)" when its largest offset
// came before the end.
std::string side_of_burst(const Outcome& o) {
  const int w = o.s.blowout.wheel;
  const double end = o.m.lateral_offset_end_m, most = o.m.max_lateral_deviation_m;
  if (w == kNoWheel || end == 0.0) return "aside";
  const std::string side = burst_side(w, end);
  // The side of the largest offset is known when the car ends there; else say where.
  if (std::abs(std::abs(end) - most) <= 1e-9 * std::max(1.0, most)) return side;
  return "aside (it ends " + fmt("%.2f", std::abs(end)) + " m " + side + ")";
}

// "shortens by 7.9 m (89.72 → 81.82 m)", "lengthens by ...", "stays at ...".
std::string shorter_longer(double before, double now) {
  const std::string b = fmt("%.2f", before), n = fmt("%.2f", now);
  const double d = std::stod(n) - std::stod(b);
  if (d == 0.0) return "stays at " + b + " m";
  return std::string(d < 0.0 ? "shortens" : "lengthens") + " by " + fmt("%.2f", std::abs(d)) +
         " m (" + b + " → " + n + " m)";
}

// The FR and RR cases against FL and RL: mirror images when every metric is (see
// mirrored_metrics).
template <class Get>
std::string mirror_sentence(const Get& get) {
  int pairs = 0;
  bool mirrored = true;
  for (const char* c : {"brake-none", "brake-smc", "brake-smc-int", "brake-pid"})
    for (const auto& [l, r] : {std::pair{"fl-", "fr-"}, std::pair{"rl-", "rr-"}}) {
      const Outcome *a = get(std::string(l) + c), *b = get(std::string(r) + c);
      if (!a || !b) continue;
      ++pairs;
      mirrored = mirrored && detail::mirrored_metrics(a->m, b->m);
    }
  if (pairs == 0) return "";
  return mirrored ? "- The FR and RR cases are the mirror images of FL and RL: the same metrics, "
                    "with the lateral offset and the heading of opposite sign.\n"
                  : "- The FR and RR cases are not the mirror images of FL and RL: their metrics "
                    "differ by more than 1e-9 of their size.\n";
}

// "Blow-out at 1.00 s (16 cases); lane exit beyond a lateral deviation of 0.975 m (16
// cases)": the section's values as its cases have them, each with its number of cases.
std::string setting_line(const std::vector<const Outcome*>& cases) {
  const auto counted = [&](auto value_of) {
    std::vector<std::pair<std::string, int>> seen;  // in the cases' order
    for (const Outcome* o : cases) {
      const std::string v = value_of(*o);
      auto it = std::find_if(seen.begin(), seen.end(), [&](const auto& p) { return p.first == v; });
      if (it == seen.end())
        seen.emplace_back(v, 1);
      else
        ++it->second;
    }
    std::string t;
    for (std::size_t k = 0; k < seen.size(); ++k)
      t += (k ? ", " : "") + seen[k].first + " (" + std::to_string(seen[k].second) +
           (seen[k].second == 1 ? " case)" : " cases)");
    return t;
  };
  return "Blow-out at " + counted([](const Outcome& o) {
           return o.s.blowout.wheel == kNoWheel ? std::string("none")
                                                : fmt("%.2f", o.s.blowout.onset_s) + " s";
         }) +
         "; lane exit beyond a lateral deviation of " +
         counted([](const Outcome& o) { return fmt("%.3f", lane_exit_offset(o.s)) + " m"; }) + ".";
}

// What each set shows, in sentences built from the results.
// A section's setting bullets read their cases' scenarios, run or not (--only).
std::string findings(const std::string& set, const std::map<std::string, const Outcome*>& by_id,
                     const std::map<std::string, Scenario>& scenarios) {
  auto get = [&](const std::string& id) -> const Outcome* {
    auto it = by_id.find(id);
    return it != by_id.end() && it->second->ok ? it->second : nullptr;
  };
  auto scenario = [&](const std::string& id) -> const Scenario* {
    auto it = scenarios.find(id);
    return it != scenarios.end() ? &it->second : nullptr;
  };
  std::string t;
  if (set == "paper") {
    for (const char* w : {"fl", "rl"}) {
      const Outcome *n = get(std::string(w) + "-brake-none"),
                    *s = get(std::string(w) + "-brake-smc"),
                    *i = get(std::string(w) + "-brake-smc-int"),
                    *p = get(std::string(w) + "-brake-pid");
      if (!n || !s) continue;
      const std::string W = w == std::string("fl") ? "front-left" : "rear-left";
      t += "- A " + W + " blow-out while braking moves the car " +
           fmt("%.2f", n->m.max_lateral_deviation_m) + " m " + side_of_burst(*n);
      t += n->m.lane_exit_time_s
               ? ", out of its lane at " + fmt("%.2f", *n->m.lane_exit_time_s) + " s"
               : "";
      t += ". With the paper SMC the max lateral deviation is " +
           fmt("%.3f", s->m.max_lateral_deviation_m) + " m (" +
           pct_shown(s->m.max_lateral_deviation_m, n->m.max_lateral_deviation_m, "%.3f", "%.2f") +
           ") and the path after the blow-out " +
           shorter_longer(n->m.path_after_blowout_m, s->m.path_after_blowout_m);
      if (i)
        t += "; the integral surface takes the final heading from " +
             fmt("%.2f", s->m.psi_end_rad * kDeg) + " deg (paper SMC) to " +
             fmt("%.2f", i->m.psi_end_rad * kDeg) + " deg";
      if (p)
        t += "; the PID baseline ends " + fmt("%.3f", std::abs(p->m.lateral_offset_end_m)) +
             " m off the lane's centre";
      t += ".\n";
    }
    t += mirror_sentence(get);
  } else if (set == "paper-nobrake") {
    std::string devs;
    for (const char* w : {"fl", "rl"}) {
      const Outcome *n = get(std::string(w) + "-nobrake-none"),
                    *s = get(std::string(w) + "-nobrake-smc");
      if (!n || !s) continue;
      t += "- " + upper(w) + " burst without braking: the car moves " +
           fmt("%.2f", n->m.max_lateral_deviation_m) + " m " + side_of_burst(*n) +
           (n->m.lane_exit_time_s
                ? ", out of its lane at " + fmt("%.2f", *n->m.lane_exit_time_s) + " s,"
                : std::string()) +
           " within the " + fmt("%.1f", n->s.simulation.t_end_s) + " s run; with the SMC " +
           fmt("%.3f", s->m.max_lateral_deviation_m) + " m, and " +
           fmt("%.1f", s->m.speed_end_mps * 3.6) + " km/h at the end against " +
           fmt("%.1f", n->m.speed_end_mps * 3.6) + " km/h.\n";
    }
  } else if (set == "wet") {
    for (const char* w : {"fl", "rl"}) {
      const Outcome *n = get(std::string("wet-") + w + "-none"),
                    *s = get(std::string("wet-") + w + "-smc"),
                    *a = get(std::string("wet-") + w + "-smc-abs");
      if (!n || !s || !a) continue;
      t += std::string("- ") + upper(w) + " burst on a wet road: without control the car " +
           fate(n) + "; with the SMC it " + fate(s) + "; with the SMC and the slip limiter it " +
           fate(a) + ".\n";
    }
    std::string limiter;
    double slip_limit = 0.0;
    for (const char* w : {"fl", "rl"}) {
      const Outcome *s = get(std::string("wet-") + w + "-smc"),
                    *a = get(std::string("wet-") + w + "-smc-abs");
      if (!s || !a) continue;
      slip_limit = a->s.controller.slip_limit;
      limiter += (limiter.empty() ? "" : "; ") + upper(w) + " " +
                 fmt("%.3f", s->m.max_lateral_deviation_m) + " → " +
                 fmt("%.3f", a->m.max_lateral_deviation_m) + " m (" +
                 pct_shown(a->m.max_lateral_deviation_m, s->m.max_lateral_deviation_m, "%.3f") +
                 ")";
    }
    if (!limiter.empty())
      t += "- The slip limiter against the SMC alone, max lateral deviation: " + limiter +
           ". The limiter scales every wheel's brake torque, the driver's and the SMC's, down to "
           "none as its slip nears " +
           fmt("%g", slip_limit) + " (docs/controller.md).\n";
    t += "- A run ends when the speed sqrt(vx^2 + vy^2) falls to v_stop (docs/model.md): a car "
         "that spins and slides sideways with a small vx is still moving, and its run goes on.\n";
  } else if (set == "tyres") {
    const auto g = [](double v) { return fmt("%g", v); };
    // "0.344 m on both axles", or "0.344 m front, 0.35 m rear"; without on_both: "0.39".
    const auto axles = [&](double front, double rear, const std::string& unit = "",
                           bool on_both = true) {
      const std::string u = unit.empty() ? "" : " " + unit;
      return front == rear ? g(front) + u + (on_both ? " on both axles" : "")
                           : g(front) + u + " front, " + g(rear) + u + " rear";
    };
    if (const Scenario* mf = scenario("bmw-fl-mf-none")) {
      const TyreParams &f = mf->tyre_front, &r = mf->tyre_rear;
      t += "- Magic Formula against brush tyres: the BMW 320i preset (its body, rolling radius " +
           axles(f.rolling_radius_m, r.rolling_radius_m, "m") + " and rolling resistance " +
           axles(f.rolling_resistance, r.rolling_resistance) + ") with its PAC2002 tyres (" +
           f.tir_file + (r.tir_file == f.tir_file ? "" : ", " + r.tir_file) +
           "), then with brush tyres at the paper's values; the paper's blow-out (the "
           "contact-length ratio acts on the brush tyre only).\n";
    }
    const Scenario *lit = scenario("lit-fl-none"), *paper = scenario("fl-brake-none");
    if (lit && paper) {
      const double fr = lit->tyre_front.rolling_resistance;
      const BlowoutParams &bl = lit->blowout, &bp = paper->blowout;
      t += "- Flat-tyre drag against the paper's blow-out: the paper car with rolling resistance " +
           axles(fr, lit->tyre_rear.rolling_resistance) +
           " (so the intact tyres' drag is part of each change below), the burst tyre's ramping "
           "to " +
           g(bl.ratio_rolling_resistance) + " times (" +
           axles(fr * bl.ratio_rolling_resistance,
                 lit->tyre_rear.rolling_resistance * bl.ratio_rolling_resistance, "", false) +
           "; published measurements put a flat tyre's at about 30 times the inflated one's) "
           "and its friction ratio " +
           g(bl.ratio_friction) + ", against the paper's cases (rolling resistance " +
           axles(paper->tyre_front.rolling_resistance, paper->tyre_rear.rolling_resistance) +
           ", friction ratio " + g(bp.ratio_friction) +
           "); the other blow-out ratios are the "
           "paper's.\n";
    }
  } else if (set == "know") {
    if (const Scenario* wet = scenario("know-fl-wet-known"))
      t += "- Wet here: the road's friction factor " + fmt("%g", wet->road.friction_factor) +
           " (road.friction_factor, on every tyre's friction; the wet section above lowers "
           "the tyres' friction instead).\n";
    for (const char* w : {"fl", "fr", "rl", "rr"}) {
      const std::string k = std::string("know-") + w + "-";
      const Outcome *dk = get(k + "dry-known"), *dw = get(k + "dry-wheel"),
                    *wk = get(k + "wet-known"), *ww = get(k + "wet-wheel");
      if (!dk || !dw || !wk || !ww) continue;
      t += "- " + upper(w) + " burst: the wheel-speed detector " +
           detail::detector_timing(dw->m, dw->s.blowout.onset_s, ww->m, ww->s.blowout.onset_s) +
           "; the max lateral deviation is " + fmt("%.3f", dw->m.max_lateral_deviation_m) +
           " m against " + fmt("%.3f", dk->m.max_lateral_deviation_m) +
           " m told the onset (dry), " + fmt("%.3f", ww->m.max_lateral_deviation_m) +
           " m against " + fmt("%.3f", wk->m.max_lateral_deviation_m) + " m (wet).\n";
    }
    for (const char* w : {"fl", "rl"}) {
      const std::string k = std::string("know-") + w + "-wet-";
      const Outcome *n = get(k + "none"), *a = get(k + "abs"), *sm = get(k + "known"),
                    *sa = get(k + "smc-abs");
      if (!n || !a || !sm || !sa) continue;
      auto dev = [](const Outcome* o) {
        return fmt("%.3f", o->m.max_lateral_deviation_m) + " m" +
               (o->m.lane_exit_time_s ? " (out of its lane)" : "");
      };
      t += "- " + upper(w) + " burst on the wet road: max lateral deviation " + dev(n) +
           " without control, " + dev(a) + " with the ABS alone, " + dev(sm) +
           " with the SMC alone, " + dev(sa) + " with both; control effort " +
           fmt("%.0f", sm->m.control_effort_Nms) + " N m s (SMC) and " +
           fmt("%.0f", sa->m.control_effort_Nms) + " N m s (SMC + ABS).\n";
    }
    for (const char* w : {"fl", "rl"}) {
      const std::string k = std::string("know-") + w + "-dry-";
      const Outcome *sm = get(k + "known"), *lq = get(k + "lqr"), *lw = get(k + "lqr-wheel");
      if (!sm || !lq || !lw) continue;
      t += "- " + upper(w) + " burst, dry: the LQR's max lateral deviation is " +
           fmt("%.3f", lq->m.max_lateral_deviation_m) + " m against the paper SMC's " +
           fmt("%.3f", sm->m.max_lateral_deviation_m) + " m (both told the onset), " +
           fmt("%.3f", lw->m.max_lateral_deviation_m) +
           " m with the wheel-speed detector; control effort " +
           fmt("%.0f", lq->m.control_effort_Nms) + " N m s against " +
           fmt("%.0f", sm->m.control_effort_Nms) + " N m s, chatter " +
           fmt("%.0f", lq->m.control_chatter_Nmps) + " N m/s against " +
           fmt("%.0f", sm->m.control_chatter_Nmps) + " N m/s.\n";
    }
    const Outcome* det = get("know-fl-dry-wheel");
    t += "- The detector compares each wheel's speed with the fastest other wheel's, moved to "
         "its track by the yaw rate (docs/controller.md)" +
         (det ? "; it needs " + fmt("%g", det->s.controller.detect_samples) + " samples above " +
                    fmt("%g", 1.0 + det->s.controller.detect_threshold)
              : std::string()) +
         ". The gains sweep scenarios/sweeps/smc-gains.toml draws the deviation and the chatter "
         "over the SMC's gain k and boundary layer Φ (tools/plot_smc_gains.py).\n";
  } else if (set == "friction") {
    for (const char* w : {"fl", "rl"}) {
      const Outcome* pair[2][2] = {};  // [dry, wet][x20, x1]
      for (const bool wet : {false, true}) {
        const std::string pre = wet ? "wet-" : "";
        const Outcome *a = get(pre + w + (wet ? "-none" : "-brake-none")),
                      *b = get(pre + "mu1-" + w + "-none");
        if (!a || !b) continue;
        pair[wet][0] = a;
        pair[wet][1] = b;
        t += "- " + upper(w) + " burst, " + (wet ? "wet" : "dry") +
             " road, no control: max lateral deviation " +
             fmt("%.2f", a->m.max_lateral_deviation_m) + " m with the paper's x20 friction, " +
             fmt("%.2f", b->m.max_lateral_deviation_m) + " m with x1; final heading " +
             fmt("%.2f", a->m.psi_end_rad * kDeg) + " against " +
             fmt("%.2f", b->m.psi_end_rad * kDeg) + " deg" +
             (a->m.spun != b->m.spun
                  ? std::string("; the car spins ") + (a->m.spun ? "with x20 only" : "with x1 only")
                  : std::string(a->m.spun ? "; the car spins in both" : "")) +
             ".\n";
      }
      if (!pair[0][0] || !pair[1][0]) continue;
      t += "- " + upper(w) + " burst: on a dry road the x20 " +
           detail::friction_effect(pair[0][0]->m, pair[0][1]->m) + "; on a wet road it " +
           detail::friction_effect(pair[1][0]->m, pair[1][1]->m) + ".\n";
    }
  } else if (set == "driver") {
    // The setting, from the no-control cases at the reaction time the control cases share
    // (1.0 s).
    std::vector<std::pair<std::string, const Scenario*>> roads;
    for (const auto& mv : kManoeuvres)
      if (const Scenario* sc = scenario(driver_case(mv, "1.0", "none")))
        roads.emplace_back(mv.road, sc);
    t += "- The path follower (docs/model.md, the driver) steers along the centre line" +
         detail::driver_setting(roads) +
         " Lateral deviation and lane exit are measured from the road's centre line; the final "
         "heading is the heading error against the road.\n";
    for (const auto& mv : kManoeuvres) {
      std::vector<const Outcome*> r;
      for (const auto& rt : kReactionTimes) r.push_back(get(driver_case(mv, rt, "none")));
      if (std::find(r.begin(), r.end(), nullptr) != r.end()) continue;
      bool grows = true;
      std::string devs, exits;
      for (std::size_t k = 0; k < r.size(); ++k) {
        devs += (k ? " / " : "") + fmt("%.3f", r[k]->m.max_lateral_deviation_m);
        if (k && std::stod(fmt("%.3f", r[k]->m.max_lateral_deviation_m)) <
                     std::stod(fmt("%.3f", r[k - 1]->m.max_lateral_deviation_m)))
          grows = false;
      }
      int left = 0, spun = 0;
      for (const auto* o : r) left += o->m.lane_exit_time_s.has_value(), spun += o->m.spun;
      t += std::string("- ") + mv.title + ", no control: the max deviation is " + devs +
           " m for reaction times 0.5 / 1.0 / 1.5 s (" +
           (grows ? "it never falls as the driver reacts later"
                  : "it does not grow steadily with the reaction time") +
           "); the car leaves its lane in " + std::to_string(left) + " of the 3" +
           (spun ? " and spins in " + std::to_string(spun) : std::string()) + ".\n";
    }
  }
  return t;
}

const std::map<std::string, std::string>& set_titles() {
  static const std::map<std::string, std::string> t = {
      {"paper", "The paper's cases, driver braking (docs/model.md)"},
      {"paper-nobrake", "The paper's cases without braking"},
      {"wet",
       "Beyond the paper: a wet road (tyre friction 0.5, the burst tyre's x20 of it as in the "
       "paper)"},
      {"friction",
       "Beyond the paper: the burst tyre's twentyfold friction (ratio_friction 1 against 20)"},
      {"tyres",
       "Beyond the paper: tyre models (the BMW 320i with Magic Formula and brush tyres) and a "
       "flat tyre's drag"},
      {"driver",
       "Beyond the paper: a driver in the loop (a path follower that reacts late) on a curve, a "
       "double lane change and the straight road"},
      {"know",
       "Beyond the paper: what a controller must know (a blow-out detector from wheel speeds, "
       "ABS, LQR)"}};
  return t;
}

const std::vector<std::string> kSetOrder = {"paper", "paper-nobrake", "wet", "friction",
                                            "tyres", "driver",        "know"};

}  // namespace

namespace detail {

std::span<const ReportColumn> report_columns() {
  return kColumns;
}

const ReportColumn& report_column(std::string_view header) {
  for (const ReportColumn& c : kColumns)
    if (header == c.header) return c;
  throw std::logic_error("the report has no column '" + std::string(header) + "'");
}

std::string report_cell(const ReportColumn& c, const Scenario& s, const Metrics& m) {
  const std::optional<double> v = c.value ? c.value(s, m) : std::nullopt;
  const double x = v.value_or(std::numeric_limits<double>::quiet_NaN());
  switch (c.kind) {
    case CellKind::Case:
    case CellKind::Controller:
      break;
    case CellKind::Number:
      return printed(c, x);
    case CellKind::TimeOrNone:
      return v ? printed(c, x) : "none";
    case CellKind::StopTime:
      return printed(c, x) + (m.stopped ? "" : " (not stopped)");
    case CellKind::YesNo:
      return x != 0.0 ? "yes" : "no";
    case CellKind::Detection:
      return v ? std::string(m.detected_wheel) + " at " + printed(c, x) : "never";
  }
  throw std::logic_error(std::string("report_cell: column '") + c.header + "' is not a metric");
}

std::string relative_change(double now, double before) {
  if (before == 0.0) return "n/a";
  const double p = std::round(100.0 * (now - before) / std::abs(before));
  const double ratio = now / before;
  if (p > 300.0 && ratio > 4.0 && std::isfinite(ratio)) {
    const double unit = std::pow(10.0, std::floor(std::log10(ratio)) - 1.0);
    const double two = std::round(ratio / unit) * unit;  // two significant figures
    return two < 10.0 ? fmt("×%.1f", two) : fmt("×%.0f", two);
  }
  return p == 0.0 ? "0%" : fmt("%+.0f%%", p);
}

std::string friction_effect(const Metrics& x20, const Metrics& x1) {
  if (x20.spun != x1.spun)
    return std::string("decides the outcome: the car spins with ") +
           (x20.spun ? "x20 and not with x1" : "x1 and not with x20");
  // As the comparison table beside it: the x1 case against the paper's, as printed.
  const ReportColumn& table = report_column("max lateral deviation (m)");
  const std::string s20 = printed(table, x20.max_lateral_deviation_m),
                    s1 = printed(table, x1.max_lateral_deviation_m);
  const double d20 = std::stod(s20), d1 = std::stod(s1);
  if (d1 == d20) return "matters little: with x1 the max lateral deviation stays at " + s20 + " m";
  if (std::abs(d1 - d20) <= 0.1 * std::abs(d20))
    return "matters little: with x1 the max lateral deviation changes by only " + pct(d1, d20) +
           " (" + s20 + " → " + s1 + " m)";
  // A change of more than a tenth: shown to 0.01 m, or to 0.001 m where that hides it.
  const char* f =
      fmt("%.2f", x1.max_lateral_deviation_m) == fmt("%.2f", x20.max_lateral_deviation_m) ? "%.3f"
                                                                                          : "%.2f";
  return "changes the deviation from " + fmt(f, x1.max_lateral_deviation_m) + " to " +
         fmt(f, x20.max_lateral_deviation_m) + " m";
}

std::string driver_setting(const std::vector<std::pair<std::string, const Scenario*>>& roads) {
  if (roads.empty()) return ".";
  // Seconds to 0.1 s, or to as many more digits as they need.
  const auto secs = [](double v) {
    std::string t;
    for (int digits = 1; digits <= 6; ++digits) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.*f", digits, v);
      t = buf;
      if (std::abs(std::stod(t) - v) <= 1e-9 * std::max(1.0, std::abs(v))) break;
    }
    return t;
  };
  const auto when = [&](double delay, const char* onset) {
    return secs(std::abs(delay)) + " s " + (delay < 0.0 ? "before " : "after ") + onset;
  };
  const Scenario& s0 = *roads.front().second;
  const DriverParams& first = s0.driver;
  bool same_steer = true, same_torques = true;
  for (const auto& [road, sc] : roads) {
    same_steer = same_steer && sc->driver.preview_time_s == first.preview_time_s &&
                 sc->driver.lag_s == first.lag_s;
    same_torques = same_torques && sc->brake.front_Nm == s0.brake.front_Nm &&
                   sc->brake.rear_Nm == s0.brake.rear_Nm;
  }
  std::string t = same_steer ? " (preview " + secs(first.preview_time_s) + " s, lag " +
                                   secs(first.lag_s) + " s)"
                             : std::string();
  t += "; after the blow-out it holds its command for the reaction time, and ";
  const DriverBrakeParams paper;
  const BlowoutParams paper_burst;
  const auto torques = [](const DriverBrakeParams& b) {
    return fmt("%g", b.front_Nm) + " / " + fmt("%g", b.rear_Nm) + " N m";
  };
  if (!same_torques) {
    t += "brakes with each road's torques (";
    for (std::size_t k = 0; k < roads.size(); ++k)
      t += (k ? ", " : "") + roads[k].first + " " + torques(roads[k].second->brake);
    t += ") ";
  } else if (s0.brake.front_Nm == 0.0 && s0.brake.rear_Nm == 0.0) {
    return t + "does not brake.";
  } else {
    t += "brakes with " +
         (s0.brake.front_Nm == paper.front_Nm && s0.brake.rear_Nm == paper.rear_Nm
              ? std::string("the paper's torques")
              : torques(s0.brake)) +
         " ";
  }
  // When each road's braking starts, against its onset: the first road's delay, and the
  // roads with another one in brackets.
  const auto start = [](const Scenario& sc) {
    const DriverBrakeParams& b = sc.brake;
    return b.start_after_onset_s ? sc.blowout.onset_s + *b.start_after_onset_s : b.start_s;
  };
  const std::string delay0 = when(start(s0) - s0.blowout.onset_s, "the onset");
  std::string others;
  for (const auto& [road, sc] : roads) {
    const std::string delay = when(start(*sc) - sc->blowout.onset_s, "it");
    if (delay == when(start(s0) - s0.blowout.onset_s, "it")) continue;
    others += (others.empty() ? "" : "; ") + std::string("on ") + road + " at " + secs(start(*sc)) +
              " s, " + delay +
              (start(*sc) == paper.start_s && sc->blowout.onset_s == paper_burst.onset_s
                   ? ", as in the paper"
                   : "");
  }
  return t + delay0 + (others.empty() ? "" : " (" + others + ")") + ".";
}

std::string detector_timing(const Metrics& dry, double dry_onset_s, const Metrics& wet,
                            double wet_onset_s) {
  // The delay as the numbers beside it give it: the detection time as the table prints
  // it (0.01 s) less the onset as the section's setting prints it.
  const auto when = [](const Metrics& m, double onset_s) {
    const double d =
        std::stod(printed(report_column("detected (wheel at s)"), *m.detection_time_s)) -
        std::stod(fmt("%.2f", onset_s));
    return fmt("%.2f", std::abs(d)) + " s " + (d < 0.0 ? "before" : "after") + " the onset (" +
           std::string(m.detected_wheel) + ")";
  };
  if (dry.detection_time_s && wet.detection_time_s)
    return "fires " + when(dry, dry_onset_s) + " dry, " + when(wet, wet_onset_s) + " wet";
  const auto fate = [&](const Metrics& m, double onset_s) {
    return m.detection_time_s ? "fires " + when(m, onset_s) : std::string("does not fire");
  };
  return fate(dry, dry_onset_s) + " dry and " + fate(wet, wet_onset_s) + " wet";
}

bool mirrored_metrics(const Metrics& ma, const Metrics& mb) {
  const auto same = [](double x, double y) {
    return std::abs(x - y) <= 1e-9 * std::max({1.0, std::abs(x), std::abs(y)});
  };
  const auto mirror_wheel = [](std::string_view w) -> std::string_view {
    for (int i = 0; i < kWheels; ++i)
      if (w == kWheelNames[i]) return kWheelNames[i ^ 1];  // FL <-> FR, RL <-> RR
    return w;
  };
  bool ok = true;
  for_each_metric(ma, [&](const char* name, const auto& x) {
    for_each_metric(mb, [&](const char* other, const auto& y) {
      using X = std::decay_t<decltype(x)>;
      if constexpr (std::is_same_v<X, std::decay_t<decltype(y)>>) {
        if (std::string_view(name) != other) return;
        const std::string_view n = name;
        const double sign = n == "y_end_m" || n == "psi_end_rad" || n == "lateral_offset_end_m" ||
                                    n == "heading_error_end_rad"
                                ? -1.0
                                : 1.0;
        if constexpr (std::is_same_v<X, double>)
          ok = ok && same(x, sign * y);
        else if constexpr (std::is_same_v<X, std::optional<double>>)
          ok = ok && x.has_value() == y.has_value() && (!x || same(*x, *y));
        else if constexpr (std::is_same_v<X, std::string_view>)
          ok = ok && x == mirror_wheel(y);
        else
          ok = ok && x == y;
      }
    });
  });
  return ok;
}

}  // namespace detail

std::vector<ReproCase> reproduction_cases() {
  std::vector<ReproCase> cs;
  for (const bool brake : {true, false})
    for (const char* w : {"FL", "FR", "RL", "RR"})
      for (const auto& c : paper_controllers()) {
        std::vector<std::string> sets = {std::string("blowout.wheel=") + w};
        if (!brake) sets = concat(sets, kNoBrake);
        cs.push_back({lower(w) + (brake ? "-brake-" : "-nobrake-") + c.id,
                      brake ? "paper" : "paper-nobrake", c.label, concat(sets, c.overrides)});
      }
  for (const char* w : {"FL", "RL"}) {
    const std::vector<std::string> base = concat({std::string("blowout.wheel=") + w}, kWet);
    const std::string id = "wet-" + lower(w);
    cs.push_back({id + "-none", "wet", "no control", concat(base, {"controller.type=none"})});
    cs.push_back({id + "-smc", "wet", "paper SMC", concat(base, {"controller.type=smc"})});
    cs.push_back({id + "-smc-abs", "wet", "paper SMC + slip limiter 0.1",
                  concat(base, {"controller.type=smc", kWetSlipLimit})});
  }
  for (const bool wet : {false, true})
    for (const char* w : {"FL", "RL"}) {
      std::vector<std::string> base = {std::string("blowout.wheel=") + w, kFrictionRatio1};
      if (wet) base = concat(base, kWet);
      const std::string id = std::string(wet ? "wet-" : "") + "mu1-" + lower(w);
      cs.push_back({id + "-none", "friction", "no control, friction x1",
                    concat(base, {"controller.type=none"})});
      cs.push_back({id + "-smc", "friction", "paper SMC, friction x1",
                    concat(base, {"controller.type=smc"})});
    }
  for (const char* w : {"FL", "RL"}) {
    const std::string wheel = std::string("blowout.wheel=") + w;
    for (const char* c : {"none", "smc"}) {
      const std::string ctrl = std::string("controller.type=") + c,
                        label = c == std::string("none") ? "no control" : "paper SMC";
      const std::string id = "bmw-" + lower(w);
      cs.push_back({id + "-brush-" + c, "tyres", label + ", brush tyres",
                    concat(concat({wheel}, kBmwBrush), {ctrl})});
      cs.push_back({id + "-mf-" + c, "tyres", label + ", Magic Formula tyres",
                    concat(concat({wheel}, kBmw), {ctrl})});
    }
    for (const char* c : {"none", "smc"})
      cs.push_back(
          {"lit-" + lower(w) + "-" + c, "tyres",
           std::string(c == std::string("none") ? "no control" : "paper SMC") + ", flat-tyre drag",
           concat(concat({wheel}, kFlatTyreDrag), {std::string("controller.type=") + c})});
  }
  for (const auto& m : kManoeuvres)
    for (const auto& r : kReactionTimes)
      for (std::size_t k = 0; k < kDriverControllers; ++k) {
        const auto& c = paper_controllers()[k];
        ReproCase rc{driver_case(m, r, c.id), "driver",
                     std::string(c.label) + ", reaction " + r + " s",
                     concat(c.overrides, {"driver.reaction_time_s=" + r})};
        rc.base = m.file;
        cs.push_back(rc);
      }
  for (const char* w : {"FL", "FR", "RL", "RR"}) {
    const std::string wheel = std::string("blowout.wheel=") + w, k = "know-" + lower(w) + "-";
    const std::string smc = "controller.type=smc";
    cs.push_back({k + "dry-known", "know", "paper SMC, told the onset", {wheel, smc}});
    cs.push_back(
        {k + "dry-wheel", "know", "paper SMC, wheel-speed detector", {wheel, smc, kDetect}});
    cs.push_back(
        {k + "wet-known", "know", "wet, paper SMC, told the onset", {wheel, kRoadWet, smc}});
    cs.push_back({k + "wet-wheel",
                  "know",
                  "wet, paper SMC, wheel-speed detector",
                  {wheel, kRoadWet, smc, kDetect}});
  }
  for (const char* w : {"FL", "RL"}) {
    const std::string wheel = std::string("blowout.wheel=") + w, k = "know-" + lower(w) + "-";
    cs.push_back({k + "wet-none", "know", "wet, no control", {wheel, kRoadWet}});
    cs.push_back({k + "wet-abs", "know", "wet, ABS alone", {wheel, kRoadWet, kAbs}});
    cs.push_back({k + "wet-smc-abs",
                  "know",
                  "wet, paper SMC + ABS, told the onset",
                  {wheel, kRoadWet, "controller.type=smc", kAbs}});
    cs.push_back({k + "wet-wheel-abs",
                  "know",
                  "wet, paper SMC + ABS, wheel-speed detector",
                  {wheel, kRoadWet, "controller.type=smc", kAbs, kDetect}});
    cs.push_back({k + "dry-lqr", "know", "LQR, told the onset", {wheel, "controller.type=lqr"}});
    cs.push_back({k + "dry-lqr-wheel",
                  "know",
                  "LQR, wheel-speed detector",
                  {wheel, "controller.type=lqr", kDetect}});
  }
  return cs;
}

// The figures' prerequisites, checked before anything runs or is written: the plotting
// script is a file, and the interpreter runs and imports numpy and matplotlib.
constexpr const char* kPlotHint =
    "run tools/install-deps.sh for python3-matplotlib, or pass --no-plots";

void check_plotting(const ReproOptions& opt) {
  std::error_code ec;
  if (!fs::is_regular_file(opt.plot_script, ec))
    throw InputError("--plot-script: " + opt.plot_script + ": " +
                     (fs::exists(opt.plot_script, ec) ? "not a file" : "no such file") +
                     "; it draws the figures (tools/plot_reproduction.py), or pass --no-plots");
  if (!detail::python_can_plot(opt.python))
    throw InputError("--python: '" + opt.python +
                     "' does not run, or cannot import numpy and matplotlib (" + kPlotHint + ")");
}

int reproduce(const ReproOptions& opt, std::ostream& progress) {
  // Select and validate every case before anything runs or is written.
  const std::vector<ReproCase> all = reproduction_cases();
  std::vector<const ReproCase*> chosen;
  for (const std::string& id : opt.only)
    if (std::none_of(all.begin(), all.end(), [&](const ReproCase& c) { return c.id == id; })) {
      std::vector<std::string> ids;
      std::string list;
      for (const auto& c : all) ids.push_back(c.id), list += " " + c.id;
      throw InputError("--only: unknown case '" + id + "'" + detail::did_you_mean(id, ids) +
                       "; cases:" + list);
    }
  for (const auto& c : all)
    if (opt.only.empty() || std::find(opt.only.begin(), opt.only.end(), c.id) != opt.only.end())
      chosen.push_back(&c);
  std::map<std::string, Scenario> scenarios;  // every case's, for the sections' settings
  std::map<std::string, std::vector<std::string>> load_warnings;  // said with the case run
  for (const auto& c : all)
    scenarios.emplace(c.id, load_scenario(c.base, c.overrides, &load_warnings[c.id]));
  std::vector<Outcome> outcomes(chosen.size());
  for (std::size_t k = 0; k < chosen.size(); ++k) {
    outcomes[k].c = chosen[k];
    outcomes[k].s = scenarios.at(chosen[k]->id);
    outcomes[k].s.name = chosen[k]->id;
    outcomes[k].warnings = load_warnings.at(chosen[k]->id);
  }
  if (opt.plots) check_plotting(opt);
  // Everything (cases, tables, figures) is written into a staging directory and moved
  // into opt.out at the end: a failure on the way leaves opt.out as it was.
  StagedDir stage(opt.out);
  const fs::path& out = stage.path();
  // The names the commit needs, checked before the work (the figures' are not known yet).
  for (const char* f : {"summary.md", "summary.json", "index.md"}) stage.takes(f, false);
  if (stage.takes("cases", true))
    for (const auto& o : outcomes)
      if (stage.takes(fs::path("cases") / o.c->id, true))
        for (const char* f : kRunOutputFiles) stage.takes(fs::path("cases") / o.c->id / f, false);

  // Run the cases on a pool of threads; each writes its own directory.
  int jobs =
      std::min<int>(opt.jobs > 0 ? opt.jobs : std::max(1u, std::thread::hardware_concurrency()),
                    static_cast<int>(std::max<std::size_t>(1, outcomes.size())));
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  std::mutex io;
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (std::size_t k; (k = next++) < outcomes.size();) {
      Outcome& o = outcomes[k];
      try {
        const RunResult r = simulate(o.s);
        o.warnings.insert(o.warnings.end(), r.warnings.begin(), r.warnings.end());
        const fs::path dir = out / "cases" / o.c->id;
        fs::create_directories(dir);
        write_run_outputs(dir, o.s, r, o.warnings);
        o.m = r.metrics;
        o.ok = true;
      } catch (const std::exception& e) {
        o.error = stage.named(e.what());
      }
      const std::lock_guard lock(io);
      const int n = ++done;
      progress << "[" << (n < 10 && outcomes.size() >= 10 ? " " : "") << n << "/" << outcomes.size()
               << "] " << o.c->id << " (" << o.c->section << "): " << o.c->label
               << (o.ok ? "" : " FAILED: " + o.error) << "\n";
      for (const auto& w : o.warnings)
        progress << "blowout: warning: " << o.c->id << ": " << terminal_safe(w) << "\n";
      progress << std::flush;
    }
  };
  std::vector<std::thread> pool;
  const int want = std::min<int>(jobs, static_cast<int>(outcomes.size()));
  pool.reserve(static_cast<std::size_t>(std::max(0, want)));
  for (int j = 0; j < want; ++j) {
    try {
      pool.emplace_back(worker);
    } catch (const std::system_error& e) {  // no more threads: run on those started
      progress << "blowout: warning: could start only " << pool.size() << " of " << want
               << " threads (" << e.what() << ")\n";
      break;
    }
  }
  if (pool.empty()) worker();
  for (auto& th : pool) th.join();
  if (static_cast<int>(pool.size()) < want) jobs = std::max<int>(1, static_cast<int>(pool.size()));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // Tables, comparisons and the figure list.
  std::map<std::string, const Outcome*> by_id;
  for (const auto& o : outcomes) by_id[o.c->id] = &o;
  const std::vector<ReproGroup> groups = reproduction_groups();

  json summary;
  summary["version"] = kVersion;
  summary["cases"] = json::array();
  for (const auto& o : outcomes) {
    json c;
    c["case"] = o.c->id;
    c["set"] = o.c->section;
    c["label"] = o.c->label;
    c["description"] = case_label(o.s);
    c["overrides"] = o.c->overrides;
    c["status"] = o.ok ? "ok" : "failed";
    c["error"] = o.error;
    if (!o.warnings.empty()) c["warnings"] = o.warnings;  // no case warns today
    if (o.ok) c.update(metrics_json(o.m));
    summary["cases"].push_back(c);
  }
  summary["comparisons"] = json::array();
  summary["figures"] = json::array();
  std::map<std::string, std::string> comparisons_md;  // by set
  std::map<std::string, std::string> sentences_md;    // by set
  for (const auto& g : groups) {
    std::vector<const Outcome*> members;
    for (const auto& id : g.cases)
      if (auto it = by_id.find(id); it != by_id.end() && it->second->ok)
        members.push_back(it->second);
    if (members.empty()) continue;
    const std::string set = members.back()->c->section;
    for (std::size_t k = 0; k < g.pairs.size(); ++k) {
      const auto base = by_id.find(g.pairs[k].first), other = by_id.find(g.pairs[k].second);
      if (base == by_id.end() || other == by_id.end() || !base->second->ok || !other->second->ok)
        continue;
      json cj = comparison_json(*base->second, *other->second);
      if (k < g.pair_leads.size()) {
        const std::string sentence =
            comparison_sentence(g.pair_leads[k], *base->second, *other->second);
        cj["finding"] = sentence;
        sentences_md[set] += "- " + sentence + "\n";
      }
      summary["comparisons"].push_back(cj);
      comparisons_md[set] += comparison_row(*base->second, *other->second);
    }
    if (std::find(kFigureGroups.begin(), kFigureGroups.end(), g.id) != kFigureGroups.end() &&
        members.size() == g.cases.size()) {
      json f;
      f["name"] = g.id;
      f["title"] = g.title;
      f["cases"] = g.cases;
      // Some groups take the paper's x20 cases from the other sets.
      json labels = json::array();
      for (const auto* m : members)
        labels.push_back(m->c->label + (m->c->section != set ? g.borrowed_label : ""));
      f["labels"] = labels;
      f["onset_s"] = members.front()->s.blowout.onset_s;
      f["lane_half_width_m"] = lane_exit_offset(members.front()->s);
      // On a curved road the figures draw the lane along the road (each case's road.csv)
      // and the offset from its centre line.
      f["road"] = members.front()->s.road.type != RoadType::Straight ||
                  members.front()->s.driver.model != DriverModel::OpenLoop;
      f["lane_width_m"] = members.front()->s.road.lane_width_m;
      summary["figures"].push_back(f);
    }
  }

  std::string md = "# blowout " + std::string(kVersion) + ": the paper reproduction\n\n";
  md +=
      "Mo et al. (2013), *Design and simulation of the sliding mode controller for the vehicle "
      "blow-out process control*, as specified in docs/model.md. The paper's setting: its car "
      "at 100 km/h on a straight road, the blow-out at 1.0 s, lateral deviation measured from "
      "the lane's centre. The sections beyond the paper say what they change; each names its "
      "blow-out onsets and the lateral deviation at which its cars leave their lane.\n\n" +
      legend();
  std::string index = md;
  for (const auto& set : kSetOrder) {
    std::string rows;
    std::vector<const Outcome*> in_set;
    for (const auto& o : outcomes)
      if (o.c->section == set) rows += table_row(o), in_set.push_back(&o);
    if (rows.empty()) continue;
    std::string sec = "\n## " + set_titles().at(set) + "\n\n" + setting_line(in_set) + "\n\n";
    const std::string what = findings(set, by_id, scenarios) + sentences_md[set];
    if (!what.empty()) sec += what + "\n";
    sec += table_header() + rows;
    if (!comparisons_md[set].empty())
      sec += "\nWhat changes from one case to the other (before → after, and relative):\n\n" +
             comparison_header() + comparisons_md[set];
    md += sec;
    index += sec;
    if (opt.plots)
      for (const auto& f : summary["figures"])
        if (by_id.at(f["cases"].back().get<std::string>())->c->section == set) {
          const std::string name = f["name"];
          index += "\n### " + f["title"].get<std::string>() + "\n\n![" + name + "](figures/" +
                   name + ".png)\n\n![" + name + " brake torques](figures/" + name +
                   "-torques.png)\n";
        }
  }
  // What makes a case doubtful, after the tables (no case warns today).
  std::string warned;
  for (const auto& o : outcomes)
    for (const auto& w : o.warnings) warned += "- `" + o.c->id + "`: " + w + "\n";
  if (!warned.empty()) {
    const std::string section = "\n## Warnings\n\nThese cases' results are doubtful:\n\n" + warned;
    md += section;
    index += section;
  }
  index +=
      "\nEach case's `timeseries.csv`, `summary.json` and `scenario.resolved.toml` are in "
      "`cases/<case>/`.\n";
  stage.write([&](const fs::path& dir) {
    write_file_atomic(dir / "summary.md", md);
    write_file_atomic(dir / "summary.json",
                      summary.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
    write_file_atomic(dir / "index.md", index);
  });

  int failed = 0, warned_cases = 0;
  for (const auto& o : outcomes) failed += !o.ok, warned_cases += !o.warnings.empty();
  progress << outcomes.size() << " cases in " << fmt("%.2f", wall) << " s on " << jobs
           << (jobs == 1 ? " thread" : " threads")
           << (failed ? ", " + std::to_string(failed) + " failed" : std::string())
           << (warned_cases ? ", " + std::to_string(warned_cases) + " warned (see summary.md)"
                            : std::string())
           << "\n";

  if (opt.plots) {
    progress << "drawing figures with " << opt.python << " " << opt.plot_script << "\n"
             << std::flush;
    // Nothing is written when the figures fail: the staging folder goes with the error.
    try {
      detail::run_plot_script({opt.python, opt.plot_script, out.string()}, kPlotHint);
    } catch (const InputError&) {
      throw;
    } catch (const std::runtime_error&) {  // named with the target, not the staging folder
      throw std::runtime_error("the figures could not be drawn: " + opt.plot_script +
                               " failed on " + opt.out.string() +
                               " (its error output is above); nothing was written");
    }
  }
  stage.commit();
  return failed;
}

}  // namespace blowout
