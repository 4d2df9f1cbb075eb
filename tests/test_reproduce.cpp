// `blowout reproduce`: the case list, and a shortened run that writes everything.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <regex>
#include <set>
#include <sstream>

#include "blowout/reproduce.hpp"
#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"
#include "cli_helpers.hpp"
#include "report_text.hpp"

using namespace blowout;
using blowout::testing::scratch;
namespace fs = std::filesystem;

TEST(Reproduce, CaseListCoversThePaperStudyAndValidates) {
  const auto cases = reproduction_cases();
  std::set<std::string> ids;
  for (const auto& c : cases) {
    EXPECT_TRUE(ids.insert(c.id).second) << "duplicate " << c.id;
    EXPECT_NO_THROW(load_scenario(c.base, c.overrides)) << c.id;
  }
  for (const char* w : {"fl", "fr", "rl", "rr"})
    for (const char* b : {"brake", "nobrake"})
      for (const char* c : {"none", "smc", "smc-int", "pid"})
        EXPECT_TRUE(ids.count(std::string(w) + "-" + b + "-" + c)) << w << b << c;
  for (const char* id :
       {"wet-fl-none", "wet-fl-smc", "wet-fl-smc-abs", "mu1-fl-none", "wet-mu1-rl-smc"})
    EXPECT_TRUE(ids.count(id)) << id;
  // The paper cases are the shipped scenario files.
  const Scenario fromfile =
      load_scenario(std::string(BLOWOUT_SOURCE_DIR) + "/scenarios/paper/rl-nobrake-smc.toml");
  for (const auto& c : cases)
    if (c.id == "rl-nobrake-smc") {
      Scenario s = load_scenario("", c.overrides);
      s.name = fromfile.name;
      EXPECT_EQ(resolved_toml(s), resolved_toml(fromfile));
    }
}

TEST(Reproduce, ShortenedRunWritesCasesSummariesAndFigures) {
  const fs::path out = scratch() / "repro";
  const std::string log = (scratch() / "repro.log").string();
  const std::string cmd = std::string(BLOWOUT_EXE) + " reproduce --out " + out.string() +
                          " --only fl-brake-none --only fl-brake-smc --only rl-brake-none"
                          " --jobs 2 >" +
                          log + " 2>&1";
  const int st = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << text.str();
  EXPECT_NE(text.str().find("[3/3]"), std::string::npos) << text.str();
  for (const char* id : {"fl-brake-none", "fl-brake-smc", "rl-brake-none"})
    for (const char* f : {"timeseries.csv", "summary.json", "scenario.resolved.toml"})
      EXPECT_TRUE(fs::exists(out / "cases" / id / f)) << id << "/" << f;
  for (const char* f : {"summary.md", "summary.json", "index.md"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream js(out / "summary.json");
  const auto j = nlohmann::json::parse(js);
  ASSERT_EQ(j["cases"].size(), 3u);
  EXPECT_EQ(j["cases"][1]["case"], "fl-brake-smc");
  EXPECT_NEAR(j["cases"][1]["y_end_m"].get<double>(), 0.351, 0.002);
  ASSERT_EQ(j["comparisons"].size(), 1u);
  EXPECT_LT(j["comparisons"][0]["max_lateral_deviation_m_change_rel"].get<double>(), -0.8);
  // The figure of the FL group needs all four controllers: not drawn for this subset.
  EXPECT_EQ(j["figures"].size(), 0u);

  // The full FL braking group draws its figure pair.
  fs::remove_all(out);
  const std::string cmd2 = std::string(BLOWOUT_EXE) + " reproduce --out " + out.string() +
                           " --only fl-brake-none --only fl-brake-smc --only fl-brake-smc-int"
                           " --only fl-brake-pid >" +
                           log + " 2>&1";
  ASSERT_EQ(std::system(cmd2.c_str()), 0);
  EXPECT_GT(fs::file_size(out / "figures" / "fl-brake.png"), 10000u);
  EXPECT_GT(fs::file_size(out / "figures" / "fl-brake-torques.png"), 10000u);
  std::ifstream idx(out / "index.md");
  std::stringstream index;
  index << idx.rdbuf();
  EXPECT_NE(index.str().find("![fl-brake](figures/fl-brake.png)"), std::string::npos);
  EXPECT_NE(index.str().find("| fl-brake-smc | paper SMC | 0.351 |"), std::string::npos)
      << index.str();
  fs::remove_all(out);
  fs::remove(log);
}

TEST(Reproduce, UnknownCaseIsAnInputError) {
  ReproOptions o;
  o.out = scratch() / "never-written";
  o.only = {"fl-brake-nope"};
  std::ostringstream progress;
  try {
    reproduce(o, progress);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(
                  "--only: unknown case 'fl-brake-nope'; did you mean 'fl-brake-none'?; cases: "
                  "fl-brake-none ",
                  0),
              0u);
  }
  EXPECT_FALSE(fs::exists(o.out));
}

TEST(Reproduce, HeadingsThatRoundToZeroHaveNoSign) {
  // The no-brake runs with a controller end with headings of a few 1e-6 deg, of either
  // sign; the summary shows them as 0.00, never -0.00.
  ReproOptions o;
  o.out = scratch() / "zero-sign";
  o.only = {"fl-nobrake-smc-int", "fr-nobrake-smc-int", "rl-nobrake-pid", "rr-nobrake-pid"};
  o.plots = false;
  o.jobs = 1;
  std::ostringstream progress;
  ASSERT_EQ(reproduce(o, progress), 0);
  std::ifstream in(o.out / "summary.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("| 0.00 |"), std::string::npos);
  EXPECT_EQ(md.find("-0.00 "), std::string::npos);
  fs::remove_all(o.out);
}

namespace {

const ReproCase* find_case(const std::vector<ReproCase>& cases, const std::string& id) {
  for (const auto& c : cases)
    if (c.id == id) return &c;
  return nullptr;
}

bool has(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

}  // namespace

TEST(Reproduce, TyreModelCasesHaveTheirOverrides) {
  const auto cases = reproduction_cases();
  const Scenario paper = load_scenario("", {});
  for (const char* w : {"FL", "RL"}) {
    const std::string lw = w == std::string("FL") ? "fl" : "rl";
    for (const char* c : {"none", "smc"}) {
      const std::string ctrl = std::string("controller.type=") + c;
      const std::string wheel = std::string("blowout.wheel=") + w;
      const ReproCase* mf = find_case(cases, "bmw-" + lw + "-mf-" + c);
      const ReproCase* brush = find_case(cases, "bmw-" + lw + "-brush-" + c);
      const ReproCase* lit = find_case(cases, "lit-" + lw + "-" + c);
      ASSERT_TRUE(mf && brush && lit) << w << c;
      for (const ReproCase* k : {mf, brush, lit}) {
        EXPECT_EQ(k->section, "tyres") << k->id;
        EXPECT_TRUE(has(k->overrides, wheel) && has(k->overrides, ctrl)) << k->id;
      }
      // The preset with its Magic Formula tyres: the shipped file, nothing else changed.
      EXPECT_EQ(mf->overrides.size(), 3u);
      EXPECT_TRUE(has(mf->overrides, "vehicle.preset=bmw_320i"));
      const Scenario smf = load_scenario("", mf->overrides);
      EXPECT_EQ(smf.tyre_front.model, TyreModel::MagicFormula);
      EXPECT_EQ(smf.tyre_rear.tir_file, "builtin:pac2002_commonroad.tir");
      // The same car with brush tyres at the paper's values, the preset's radius kept.
      EXPECT_TRUE(has(brush->overrides, "vehicle.preset=bmw_320i"));
      EXPECT_TRUE(has(brush->overrides, "tyre.front.model=brush"));
      EXPECT_TRUE(has(brush->overrides, "tyre.rear.model=brush"));
      const Scenario sb = load_scenario("", brush->overrides);
      EXPECT_EQ(sb.vehicle.mass_kg, smf.vehicle.mass_kg);
      for (const auto* pair : {&sb.tyre_front, &sb.tyre_rear}) {
        const TyreParams& t = *pair;
        const TyreParams& p = pair == &sb.tyre_front ? paper.tyre_front : paper.tyre_rear;
        EXPECT_EQ(t.model, TyreModel::Brush);
        EXPECT_DOUBLE_EQ(t.rolling_radius_m, 0.344);
        EXPECT_DOUBLE_EQ(t.half_contact_length_m, p.half_contact_length_m);
        EXPECT_DOUBLE_EQ(t.tread_stiffness_x_Npm2, p.tread_stiffness_x_Npm2);
        EXPECT_DOUBLE_EQ(t.tread_stiffness_y_Npm2, p.tread_stiffness_y_Npm2);
        EXPECT_DOUBLE_EQ(t.friction, p.friction);
      }
      EXPECT_DOUBLE_EQ(sb.tyre_front.rolling_resistance, smf.tyre_front.rolling_resistance);
      // The literature blow-out on the paper car.
      for (const char* o :
           {"blowout.ratio_friction=1", "tyre.front.rolling_resistance=0.013",
            "tyre.rear.rolling_resistance=0.013", "blowout.ratio_rolling_resistance=30"})
        EXPECT_TRUE(has(lit->overrides, o)) << lit->id << " " << o;
      const Scenario sl = load_scenario("", lit->overrides);
      EXPECT_EQ(sl.vehicle.preset, Preset::Paper);
      EXPECT_DOUBLE_EQ(sl.blowout.ratio_rolling_resistance, 30.0);
    }
  }
}

namespace {

// The checks of one clause "the X rises from A to B unit (+N%)" / "the X stays at A unit"
// against the metric before and after.
void check_change_clause(const std::string& clause, double before, double now, double change,
                         double resolution) {
  static const std::regex moved(R"(^the .+? (rises|falls|lengthens|shortens) from (-?[0-9.]+) to )"
                                R"((-?[0-9.]+) .*$)");
  static const std::regex same(R"(^the .+? stays at (-?[0-9.]+) .*$)");
  std::smatch m;
  if (std::regex_match(clause, m, same)) {
    EXPECT_NEAR(std::stod(m[1]), before, resolution) << clause;
    EXPECT_NEAR(std::stod(m[1]), now, resolution) << clause;
    return;
  }
  ASSERT_TRUE(std::regex_match(clause, m, moved)) << clause;
  const bool up = m[1] == "rises" || m[1] == "lengthens";
  EXPECT_NEAR(std::stod(m[2]), before, resolution) << clause;
  EXPECT_NEAR(std::stod(m[3]), now, resolution) << clause;
  EXPECT_EQ(up, change > 0) << clause;
  EXPECT_EQ(up, std::stod(m[3]) > std::stod(m[2])) << clause;
}

}  // namespace

// Checks each comparison sentence of a section against the numbers of its two cases:
// every clause's direction and values, the lane, the heading (heading_key: the metric the
// section's tables show as the final heading). Adds the pairs that have a sentence to seen.
void check_findings(const nlohmann::json& j, const std::map<std::string, nlohmann::json>& cases,
                    const std::string& md, std::size_t section, const char* heading_key,
                    std::set<std::pair<std::string, std::string>>& seen) {
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  for (const auto& cmp : j["comparisons"]) {
    if (!cmp.contains("finding")) continue;
    const std::string base_id = cmp["baseline"], case_id = cmp["case"];
    seen.insert({base_id, case_id});
    const std::string s = cmp["finding"];
    SCOPED_TRACE(s);
    // The sentence is in the tyre-models section of summary.md, beside its table.
    EXPECT_GT(md.find("- " + s + "\n"), section);
    const auto &a = cases.at(base_id), &b = cases.at(case_id);
    ASSERT_EQ(s.back(), '.');
    std::vector<std::string> clauses;
    const std::string body = s.substr(s.find(": ") + 2, s.size() - s.find(": ") - 3);
    for (std::size_t p = 0, q; p <= body.size(); p = q + 2) {
      q = body.find("; ", p);
      if (q == std::string::npos) q = body.size();
      clauses.push_back(body.substr(p, q - p));
    }
    ASSERT_EQ(clauses.size(), 5u);
    const auto metric = [](const nlohmann::json& c, const char* k) { return c[k].get<double>(); };
    check_change_clause(clauses[0], metric(a, "max_lateral_deviation_m"),
                        metric(b, "max_lateral_deviation_m"),
                        cmp["max_lateral_deviation_m_change"].get<double>(), 0.0006);
    // The side: "ends on the other side" exactly where the final lateral offsets, as
    // printed (0.01 m), differ in sign; each side named against the burst wheel's.
    const double ya = metric(a, "lateral_offset_end_m"), yb = metric(b, "lateral_offset_end_m");
    const std::size_t other = clauses[0].find(", and the car ends on the other side");
    EXPECT_EQ(other != std::string::npos,
              ya * yb < 0 && std::abs(ya) >= 0.005 && std::abs(yb) >= 0.005);
    if (other != std::string::npos) {
      // These cases are told the onset: the detected wheel is the burst one.
      const auto side = [](const nlohmann::json& c, double y) {
        const bool left = c["detected_wheel"] == "FL" || c["detected_wheel"] == "RL";
        return (y > 0) == left ? "towards the burst side" : "away from the burst side";
      };
      char want[160];
      std::snprintf(want, sizeof want, "(%.2f m %s → %.2f m %s)", std::abs(ya), side(a, ya),
                    std::abs(yb), side(b, yb));
      EXPECT_NE(clauses[0].find(want, other), std::string::npos) << want;
    }
    // The lane: "stays in its lane" only where the run has no lane exit.
    const bool ea = !a["lane_exit_time_s"].is_null(), eb = !b["lane_exit_time_s"].is_null();
    const std::string& lane = clauses[1];
    if (lane == "the car stays in its lane in both") {
      EXPECT_FALSE(ea || eb);
    } else if (lane.rfind("the car now stays in its lane", 0) == 0) {
      EXPECT_TRUE(ea && !eb);
    } else if (lane.rfind("the car now leaves its lane", 0) == 0) {
      EXPECT_TRUE(!ea && eb);
    } else {
      ASSERT_EQ(lane.rfind("the car leaves its lane in both", 0), 0u) << lane;
      ASSERT_TRUE(ea && eb);
      const double ta = metric(a, "lane_exit_time_s"), tb = metric(b, "lane_exit_time_s");
      if (lane.find("later") != std::string::npos) {
        EXPECT_GT(tb, ta);
      } else if (lane.find("earlier") != std::string::npos) {
        EXPECT_LT(tb, ta);
      }
    }
    // The heading: the size, and a sign that flips only where the two headings differ in sign.
    const double pa = metric(a, heading_key) * kDeg, pb = metric(b, heading_key) * kDeg;
    std::string heading = clauses[2];
    const std::size_t flip = heading.find(" and its sign flips");
    EXPECT_EQ(flip != std::string::npos,
              pa * pb < 0 && std::abs(pa) >= 0.005 && std::abs(pb) >= 0.005);
    if (flip != std::string::npos) heading = heading.substr(0, flip);
    check_change_clause(heading, std::abs(pa), std::abs(pb),
                        cmp["abs_final_heading_rad_change"].get<double>(), 0.006);
    check_change_clause(clauses[3], metric(a, "peak_yaw_rate_radps") * kDeg,
                        metric(b, "peak_yaw_rate_radps") * kDeg,
                        cmp["peak_yaw_rate_radps_change"].get<double>(), 0.006);
    check_change_clause(clauses[4], metric(a, "path_after_blowout_m"),
                        metric(b, "path_after_blowout_m"),
                        cmp["path_after_blowout_m_change"].get<double>(), 0.006);
  }
}

// The cases of one report section (and extra ids) run without figures: summary.json, its
// cases by id, summary.md.
struct SectionRun {
  fs::path out;
  nlohmann::json j;
  std::map<std::string, nlohmann::json> cases;
  std::string md;
  std::size_t count = 0;  // cases asked for
};
void run_section(const std::string& section, const std::vector<std::string>& extra, SectionRun& r) {
  ReproOptions o;
  o.out = r.out = scratch() / section;
  o.plots = false;
  for (const auto& c : reproduction_cases())
    if (c.section == section) o.only.push_back(c.id);
  o.only.insert(o.only.end(), extra.begin(), extra.end());
  r.count = o.only.size();
  std::ostringstream progress;
  ASSERT_EQ(reproduce(o, progress), 0) << progress.str();
  std::ifstream js(o.out / "summary.json");
  r.j = nlohmann::json::parse(js);
  for (const auto& c : r.j["cases"]) {
    EXPECT_EQ(c["status"], "ok") << c["case"];
    r.cases[c["case"].get<std::string>()] = c;
  }
  r.md = blowout::testing::slurp(o.out / "summary.md");
}

TEST(Reproduce, TyreModelSentencesAgreeWithTheirNumbers) {
  SectionRun r;
  run_section("tyres", {"fl-brake-none", "fl-brake-smc", "rl-brake-none", "rl-brake-smc"}, r);
  const auto& j = r.j;
  const auto& cases = r.cases;
  EXPECT_EQ(cases.size(), r.count);

  std::set<std::string> figures;
  for (const auto& f : j["figures"]) figures.insert(f["name"].get<std::string>());
  for (const char* f : {"tyres-fl", "tyres-rl", "literature-fl", "literature-rl"})
    EXPECT_TRUE(figures.count(f)) << f;

  const std::string& md = r.md;
  const std::size_t section = md.find("\n## Beyond the paper: tyre models");
  ASSERT_NE(section, std::string::npos);
  const std::set<std::pair<std::string, std::string>> expected = {
      {"bmw-fl-brush-none", "bmw-fl-mf-none"}, {"bmw-fl-brush-smc", "bmw-fl-mf-smc"},
      {"bmw-rl-brush-none", "bmw-rl-mf-none"}, {"bmw-rl-brush-smc", "bmw-rl-mf-smc"},
      {"fl-brake-none", "lit-fl-none"},        {"fl-brake-smc", "lit-fl-smc"},
      {"rl-brake-none", "lit-rl-none"},        {"rl-brake-smc", "lit-rl-smc"}};
  std::set<std::pair<std::string, std::string>> seen;
  check_findings(j, cases, md, section, "psi_end_rad", seen);
  EXPECT_EQ(seen, expected);
  fs::remove_all(r.out);
}

TEST(Reproduce, DriverInTheLoopSentencesAgreeWithTheirNumbers) {
  SectionRun r;
  run_section("driver", {}, r);
  ASSERT_EQ(r.count, 27u);
  const auto& j = r.j;
  const auto& cases = r.cases;
  std::set<std::string> figures;
  for (const auto& f : j["figures"]) {
    figures.insert(f["name"].get<std::string>());
    EXPECT_TRUE(f["road"].get<bool>()) << f["name"];
  }
  for (const char* m : {"curve", "dlc", "straight"})
    for (const char* g : {"-reaction", "-control"})
      EXPECT_TRUE(figures.count(std::string(m) + g)) << m << g;
  // Every case directory has the road for the figures.
  EXPECT_TRUE(fs::exists(r.out / "cases" / "curve-r1.0-none" / "road.csv"));
  // The driver's settings in the text are the cases' own.
  const Scenario curve =
      load_scenario((r.out / "cases" / "curve-r1.0-none" / "scenario.resolved.toml").string(), {});
  char settings[96];
  std::snprintf(settings, sizeof settings, "(preview %.1f s, lag %.1f s)",
                curve.driver.preview_time_s, curve.driver.lag_s);
  EXPECT_NE(r.md.find(settings), std::string::npos) << settings;

  const std::string& md = r.md;
  const std::size_t section = md.find("\n## Beyond the paper: a driver in the loop");
  ASSERT_NE(section, std::string::npos);
  std::set<std::pair<std::string, std::string>> seen;
  check_findings(j, cases, md, section, "heading_error_end_rad", seen);
  EXPECT_EQ(seen.size(), 6u);  // per manoeuvre: no control against each of two controllers
  // The reaction-time sentence of each manoeuvre states what its numbers show.
  for (const char* m : {"curve", "dlc", "straight"}) {
    double prev = 0.0;
    bool grows = true;
    for (const char* r : {"0.5", "1.0", "1.5"}) {
      const double d =
          cases.at(std::string(m) + "-r" + r + "-none")["max_lateral_deviation_m"].get<double>();
      grows = grows && d + 5e-4 >= prev;
      prev = d;
    }
    const std::size_t at = md.find("no control: the max deviation is", section);
    ASSERT_NE(at, std::string::npos);
    const std::string claim = grows ? "it never falls as the driver reacts later"
                                    : "it does not grow steadily with the reaction time";
    EXPECT_NE(md.find(claim, section), std::string::npos) << m;
  }
  fs::remove_all(r.out);
}

TEST(Reproduce, KnowSectionStatesItsCasesSettings) {
  // The detector's rule and the wet road's friction, as the cases have them.
  SectionRun r;
  run_section("know", {}, r);
  const Scenario wheel = load_scenario(
      (r.out / "cases" / "know-fl-dry-wheel" / "scenario.resolved.toml").string(), {});
  const Scenario wet = load_scenario(
      (r.out / "cases" / "know-fl-wet-known" / "scenario.resolved.toml").string(), {});
  char text[128];
  std::snprintf(text, sizeof text, "it needs %g samples above %g", wheel.controller.detect_samples,
                1.0 + wheel.controller.detect_threshold);
  EXPECT_NE(r.md.find(text), std::string::npos) << text;
  std::snprintf(text, sizeof text, "- Wet here: the road's friction factor %g (",
                wet.road.friction_factor);
  EXPECT_NE(r.md.find(text), std::string::npos) << text;
  EXPECT_LT(wet.road.friction_factor, 1.0);
  fs::remove_all(r.out);
}

TEST(Reproduce, SectionSettingsStayWithOnlySomeOfTheirCases) {
  // The tyre and know sections describe their setting from the cases' scenarios: with
  // --only, cases that do not run still give it.
  SectionRun r;
  run_section("none", {"bmw-rl-mf-smc", "know-rr-wet-wheel"}, r);
  ASSERT_EQ(r.cases.size(), 2u);
  const auto scenario_of = [](const std::string& id) {
    for (const auto& c : reproduction_cases())
      if (c.id == id) return load_scenario(c.base, c.overrides);
    ADD_FAILURE() << "no case " << id;
    return Scenario{};
  };
  const Scenario lit = scenario_of("lit-fl-none"), wet = scenario_of("know-fl-wet-known");
  EXPECT_NE(r.md.find("- Magic Formula against brush tyres: the BMW 320i preset"),
            std::string::npos);
  char text[128];
  std::snprintf(text, sizeof text, "the burst tyre's ramping to %g times",
                lit.blowout.ratio_rolling_resistance);
  EXPECT_NE(r.md.find(text), std::string::npos) << text;
  std::snprintf(text, sizeof text, "- Wet here: the road's friction factor %g (",
                wet.road.friction_factor);
  EXPECT_NE(r.md.find(text), std::string::npos) << text;
  fs::remove_all(r.out);
}

TEST(Reproduce, WetRoadSentencesSayWhatTheirCarsDid) {
  // Each wet case's fate in words (spins or not, leaves its lane or not, how far, whether
  // it stopped) agrees with its own metrics, each number as the cases' table prints it.
  SectionRun r;
  run_section("wet", {}, r);
  const auto& cases = r.cases;
  const std::string& md = r.md;
  char buf[64];
  const auto format = [](const char* header) {
    return blowout::detail::report_column(header).format();
  };
  for (const char* w : {"fl", "rl"}) {
    const std::string W = w == std::string("fl") ? "FL" : "RL";
    const std::size_t at = md.find("- " + W + " burst on a wet road: ");
    ASSERT_NE(at, std::string::npos) << W;
    const std::string line = md.substr(at, md.find('\n', at) - at);
    SCOPED_TRACE(line);
    // The three fates, in the order none, smc, smc-abs.
    std::size_t from = 0;
    for (const char* c : {"-none", "-smc", "-smc-abs"}) {
      const auto& m = cases.at(std::string("wet-") + w + c);
      std::string fate = m["spun"].get<bool>() ? "spins, " : "does not spin, ";
      const std::size_t p = line.find(fate, from);
      ASSERT_NE(p, std::string::npos) << c;
      std::string expect;
      if (m["lane_exit_time_s"].is_null()) {
        expect = "stays in its lane";
      } else {
        std::snprintf(buf, sizeof buf,
                      ("leaves its lane at " + format("lane exit (s)") + " s").c_str(),
                      m["lane_exit_time_s"].get<double>());
        expect = buf;
      }
      EXPECT_NE(line.find(expect, p), std::string::npos) << c << ": " << expect;
      std::snprintf(buf, sizeof buf,
                    ("deviates " + format("max lateral deviation (m)") + " m").c_str(),
                    m["max_lateral_deviation_m"].get<double>());
      EXPECT_NE(line.find(buf, p), std::string::npos) << c << ": " << buf;
      ASSERT_TRUE(m["stopped"].get<bool>()) << c;  // every wet case stops
      std::snprintf(buf, sizeof buf, (" and stops at " + format("stop time (s)") + " s").c_str(),
                    m["stop_time_s"].get<double>());
      EXPECT_NE(line.find(buf, p), std::string::npos) << c << ": " << buf;
      from = p + 1;
    }
  }
  fs::remove_all(r.out);
}

namespace blowout {
namespace {

// Every "a → b (p%)" of a report states p as the change of the printed a and b, rounded,
// and a change that rounds to zero is "0%", without a sign.
void expect_percentages_of_printed_numbers(const std::string& md) {
  // "0.95 → 0.10 (-89%)", "7.442 → 0.168 m (-98%)", "from 1.70 to 3.59 deg/s (+111%)".
  const std::string num = "(-?[0-9]+(?:\\.[0-9]+)?)";
  const std::regex arrow(num + " → " + num + "(?: [a-z/]+)? \\(([-+]?[0-9]+)%\\)");
  const std::regex from_to("from " + num + " to " + num + " [a-z/]+ \\(([-+]?[0-9]+)%\\)");
  int seen = 0;
  for (const std::regex* re : {&arrow, &from_to})
    for (auto it = std::sregex_iterator(md.begin(), md.end(), *re); it != std::sregex_iterator();
         ++it, ++seen) {
      const double a = std::stod((*it)[1]), b = std::stod((*it)[2]);
      const std::string p = (*it)[3];
      SCOPED_TRACE(it->str());
      ASSERT_NE(a, 0.0);
      const double want = std::round(100.0 * (b - a) / std::abs(a));
      EXPECT_EQ(std::stod(p), want);
      if (want == 0.0) {
        EXPECT_EQ(p, "0");
      }
    }
  EXPECT_GT(seen, 10);
  // Growth beyond four times as a factor of the printed numbers, to two significant
  // figures ("0.14 → 86.70 (×620)"); a percentage never above +300%.
  const std::regex arrow_x(num + " → " + num + "(?: [a-z/]+)? \\(×([0-9.]+)\\)");
  const std::regex from_to_x("from " + num + " to " + num + " [a-z/]+ \\(×([0-9.]+)\\)");
  for (const std::regex* re : {&arrow_x, &from_to_x})
    for (auto it = std::sregex_iterator(md.begin(), md.end(), *re); it != std::sregex_iterator();
         ++it) {
      SCOPED_TRACE(it->str());
      // The factor of the printed numbers (the rule itself: ChangesAsPercentagesAnd...).
      EXPECT_GT(std::stod((*it)[2]) / std::stod((*it)[1]), 4.0);
      EXPECT_EQ("×" + std::string((*it)[3]),
                detail::relative_change(std::stod((*it)[2]), std::stod((*it)[1])));
    }
  const std::regex big("\\(\\+([0-9]+)%\\)");
  for (auto it = std::sregex_iterator(md.begin(), md.end(), big); it != std::sregex_iterator();
       ++it)
    EXPECT_LE(std::stoi((*it)[1]), 300) << it->str();
  EXPECT_EQ(md.find("(-0%)"), std::string::npos);
  EXPECT_EQ(md.find("(+0%)"), std::string::npos);
}

TEST(ReproduceReport, PercentagesAreThoseOfThePrintedNumbers) {
  SectionRun r;
  run_section("paper", {}, r);
  expect_percentages_of_printed_numbers(r.md);
  fs::remove_all(r.out);
  for (const char* section : {"wet", "tyres", "friction"}) {
    SectionRun w;
    const bool friction = section == std::string("friction");
    // The friction section's cases are compared with the paper's and the wet road's.
    run_section(section,
                friction ? std::vector<std::string>{"fl-brake-none", "fl-brake-smc",
                                                    "rl-brake-none", "rl-brake-smc", "wet-fl-none",
                                                    "wet-fl-smc", "wet-rl-none", "wet-rl-smc"}
                         : std::vector<std::string>{},
                w);
    expect_percentages_of_printed_numbers(w.md);
    if (friction) {
      // "with x1 the max lateral deviation changes by only -4% (3.514 → 3.376 m)": the
      // change of the printed numbers, at most 10%, as the table's x1 case against x20.
      const std::regex little("changes by only ([-+]?[0-9]+)% \\(([0-9.]+) → ([0-9.]+) m\\)");
      int n = 0;
      for (auto it = std::sregex_iterator(w.md.begin(), w.md.end(), little);
           it != std::sregex_iterator(); ++it, ++n) {
        const double a = std::stod((*it)[2]), b = std::stod((*it)[3]);
        EXPECT_EQ(std::stod((*it)[1]), std::round(100.0 * (b - a) / a)) << it->str();
        EXPECT_LE(std::abs(b - a), 0.1 * a) << it->str();
        EXPECT_NE(w.md.find(" → " + std::string((*it)[3]) + " ("), std::string::npos)
            << "the table's x1 case: " << it->str();
      }
      // One verdict a wheel (FL, RL): "matters little" or "changes the deviation".
      int changes = 0;
      for (std::size_t p = 0;
           (p = w.md.find("on a dry road the x20 changes the deviation", p)) != std::string::npos;
           ++p)
        ++changes;
      EXPECT_EQ(n + changes, 2);
    }
    fs::remove_all(w.out);
  }
}

TEST(ReproduceReport, EveryColumnHasALegendAndEverySectionItsSetting) {
  SectionRun r;
  run_section("tyres", {}, r);
  const std::string& md = r.md;
  // The cases' table header, and a legend entry for each of its columns.
  const std::size_t h = md.find("\n| case |");
  ASSERT_NE(h, std::string::npos);
  const std::string header = md.substr(h + 1, md.find('\n', h + 1) - h - 1);
  int columns = 0;
  for (std::size_t p = 1, q; (q = header.find(" |", p)) != std::string::npos; p = q + 2) {
    const std::string col = header.substr(p + 1, q - p - 1);
    EXPECT_NE(md.find("- **" + col + "**: "), std::string::npos) << col;
    ++columns;
  }
  EXPECT_EQ(columns, 15);
  // The constants the legend quotes are the model's, and no placeholder is left.
  EXPECT_NE(md.find("at speeds of at least " + std::to_string(int(kSideslipMinSpeed_mps)) + " m/s"),
            std::string::npos);
  EXPECT_NE(md.find("more than " +
                    std::to_string(int(std::lround(kSpinHeading_rad * 180.0 / std::numbers::pi))) +
                    "° from the road's"),
            std::string::npos);
  EXPECT_NE(md.find("brake_torque_max_Nm (" +
                    std::to_string(int(VehicleParams{}.brake_torque_max_Nm)) + " N m on"),
            std::string::npos);
  EXPECT_EQ(md.find("%g"), std::string::npos);
  // The setting line: the section's onsets and lane-exit offsets, with their counts.
  std::map<std::string, int> lanes, onsets;
  for (const auto& [id, c] : r.cases) {
    const Scenario sc = load_scenario((r.out / "cases" / id / "scenario.resolved.toml").string());
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f m", lane_exit_offset(sc));
    ++lanes[buf];
    std::snprintf(buf, sizeof buf, "%.2f s", sc.blowout.onset_s);
    ++onsets[buf];
  }
  EXPECT_EQ(lanes.size(), 2u);  // the BMW 320i's 1.844 m and the paper car's 1.8 m
  for (auto* values : {&lanes, &onsets})
    for (const auto& [v, n] : *values)
      EXPECT_NE(md.find(v + " (" + std::to_string(n) + (n == 1 ? " case)" : " cases)")),
                std::string::npos)
          << v;
  fs::remove_all(r.out);
}

TEST(ReproduceReport, CellsPrintTheirColumnsDigitsAndWords) {
  // The cases' table's cells, each from its column's declaration: the number with the
  // column's decimals, and the words for what has no number.
  using detail::report_cell;
  using detail::report_column;
  const Scenario s = load_scenario("", {});
  Metrics m;
  m.max_lateral_deviation_m = 0.35149;
  m.psi_end_rad = -1e-7;  // rounds to zero: no sign
  m.stop_time_s = 6.2774;
  m.stopped = false;
  m.spun = true;
  m.detected_wheel = "FL";
  m.detection_time_s = 1.1;
  EXPECT_EQ(report_cell(report_column("max lateral deviation (m)"), s, m), "0.351");
  EXPECT_EQ(report_cell(report_column("final heading (deg)"), s, m), "0.00");
  EXPECT_EQ(report_cell(report_column("lane exit (s)"), s, m), "none");
  EXPECT_EQ(report_cell(report_column("stop time (s)"), s, m), "6.277 (not stopped)");
  EXPECT_EQ(report_cell(report_column("spun"), s, m), "yes");
  EXPECT_EQ(report_cell(report_column("detected (wheel at s)"), s, m), "FL at 1.10");
  m.lane_exit_time_s = 3.4249;
  m.stopped = true;
  m.spun = false;
  m.detection_time_s.reset();
  EXPECT_EQ(report_cell(report_column("lane exit (s)"), s, m), "3.42");
  EXPECT_EQ(report_cell(report_column("stop time (s)"), s, m), "6.277");
  EXPECT_EQ(report_cell(report_column("spun"), s, m), "no");
  EXPECT_EQ(report_cell(report_column("detected (wheel at s)"), s, m), "never");
  EXPECT_THROW(report_column("no such column"), std::logic_error);
}

TEST(ReproduceReport, ChangesAsPercentagesAndGrowthAsFactors) {
  using detail::relative_change;
  EXPECT_EQ(relative_change(1.0, 1.0), "0%");
  EXPECT_EQ(relative_change(0.996, 1.0), "0%");  // rounds to zero: no sign
  EXPECT_EQ(relative_change(0.9, 1.0), "-10%");
  EXPECT_EQ(relative_change(-1.2, -1.0), "-20%");  // relative to the size of the base
  EXPECT_EQ(relative_change(0.0, 2.0), "-100%");
  EXPECT_EQ(relative_change(4.0, 1.0), "+300%");
  EXPECT_EQ(relative_change(4.004, 1.0), "+300%");  // the percentage rounds to 300
  EXPECT_EQ(relative_change(4.006, 1.0), "×4.0");
  EXPECT_EQ(relative_change(1.08, 0.25), "×4.3");
  EXPECT_EQ(relative_change(9.96, 1.0), "×10");  // two significant figures, not "10.0"
  EXPECT_EQ(relative_change(99.6, 1.0), "×100");
  EXPECT_EQ(relative_change(86.70, 0.14), "×620");
  EXPECT_EQ(relative_change(63.28, 0.49), "×130");
  EXPECT_EQ(relative_change(5.0, -1.0), "+600%");  // of two signs: no factor
  EXPECT_EQ(relative_change(3.0, 0.0), "n/a");
}

TEST(ReproduceReport, FrictionEffectIsWordedFromItsNumbers) {
  // The burst tyre's x20 friction against x1, on one road (no control in both).
  using detail::friction_effect;
  Metrics x20, x1;
  // Today's dry FL case: within a tenth, neither spins.
  x20.max_lateral_deviation_m = 3.5144;
  x1.max_lateral_deviation_m = 3.3764;
  EXPECT_EQ(friction_effect(x20, x1),
            "matters little: with x1 the max lateral deviation changes by only -4% "
            "(3.514 → 3.376 m)");
  // Neither spins and the deviations print the same: nothing "changes".
  x20.max_lateral_deviation_m = 0.4402;
  x1.max_lateral_deviation_m = 0.4398;
  EXPECT_EQ(friction_effect(x20, x1),
            "matters little: with x1 the max lateral deviation stays at 0.440 m");
  // A deviation within a tenth is not "matters little" when only one of the cars spins.
  x20.max_lateral_deviation_m = 3.5144;
  x1.max_lateral_deviation_m = 3.3764;
  x20.spun = true;
  EXPECT_EQ(friction_effect(x20, x1),
            "decides the outcome: the car spins with x20 and not with x1");
  x20.spun = false;
  x1.spun = true;
  EXPECT_EQ(friction_effect(x20, x1),
            "decides the outcome: the car spins with x1 and not with x20");
  // Both spin: the deviation says the rest.
  x20.spun = true;
  x20.max_lateral_deviation_m = 2.127;
  x1.max_lateral_deviation_m = 1.140;
  EXPECT_EQ(friction_effect(x20, x1), "changes the deviation from 1.14 to 2.13 m");
  // Beyond a tenth, but the same to 0.01 m: the third decimal shows the change.
  x20.max_lateral_deviation_m = 0.0440;
  x1.max_lateral_deviation_m = 0.0380;
  EXPECT_EQ(friction_effect(x20, x1), "changes the deviation from 0.038 to 0.044 m");
}

TEST(ReproduceReport, DriverSettingIsThatOfTheScenarios) {
  // The driver section's setting sentence reads the roads' scenarios: change one, and the
  // sentence says so.
  Scenario curve = load_scenario("builtin:manoeuvres/curve-400m.toml"),
           dlc = load_scenario("builtin:manoeuvres/double-lane-change.toml"),
           straight = load_scenario("builtin:manoeuvres/straight-path-follower.toml");
  const auto said = [&] {
    return detail::driver_setting({{"the curve", &curve},
                                   {"the double lane change", &dlc},
                                   {"the straight road", &straight}});
  };
  EXPECT_EQ(said(),
            " (preview 1.0 s, lag 0.2 s); after the blow-out it holds its command for the reaction "
            "time, and brakes with the paper's torques 1.0 s after the onset (on the straight road "
            "at 1.5 s, 0.5 s after it, as in the paper).");
  curve.brake.start_after_onset_s = 2.0;
  straight.brake.start_s = 1.25;
  EXPECT_EQ(said(),
            " (preview 1.0 s, lag 0.2 s); after the blow-out it holds its command for the reaction "
            "time, and brakes with the paper's torques 2.0 s after the onset (on the double lane "
            "change at 5.5 s, 1.0 s after it; on the straight road at 1.25 s, 0.25 s after it).");
  curve.brake.start_after_onset_s.reset();
  curve.brake.start_s = 5.5;  // before the onset at 6.0 s
  dlc.brake.front_Nm = 1000.0;
  dlc.driver.lag_s = 0.3;
  EXPECT_EQ(said(),
            "; after the blow-out it holds its command for the reaction time, and brakes with each "
            "road's torques (the curve 700 / 350 N m, the double lane change 1000 / 350 N m, the "
            "straight road 700 / 350 N m) 0.5 s before the onset (on the double lane change at "
            "5.5 s, 1.0 s after it; on the straight road at 1.25 s, 0.25 s after it).");
  for (Scenario* sc : {&curve, &dlc, &straight}) sc->brake.front_Nm = sc->brake.rear_Nm = 0.0;
  EXPECT_EQ(said(),
            "; after the blow-out it holds its command for the reaction time, and does not brake.");
}

TEST(ReproduceReport, DetectorTimingIsWordedFromItsNumbers) {
  using detail::detector_timing;
  Metrics dry, wet;
  dry.detection_time_s = 1.1;
  dry.detected_wheel = "FL";
  wet.detection_time_s = 1.1 - 1e-12;  // prints 1.10 as the table does
  wet.detected_wheel = "FL";
  EXPECT_EQ(detector_timing(dry, 1.0, wet, 1.0),
            "fires 0.10 s after the onset (FL) dry, 0.10 s after the onset (FL) wet");
  // The delay is that of the printed numbers: a detection at 1.104 s (printed 1.10) of a
  // burst at 0.996 s (printed 1.00) is 0.10 s after it, not the 0.11 of 0.108 s.
  dry.detection_time_s = 1.104;
  EXPECT_EQ(detector_timing(dry, 0.996, wet, 1.0),
            "fires 0.10 s after the onset (FL) dry, 0.10 s after the onset (FL) wet");
  // A detection before the burst (a false alarm) is not "-0.50 s after" it.
  dry.detection_time_s = 0.5;
  dry.detected_wheel = "RR";
  EXPECT_EQ(detector_timing(dry, 1.0, wet, 1.0),
            "fires 0.50 s before the onset (RR) dry, 0.10 s after the onset (FL) wet");
  // Never: not "fires never".
  wet.detection_time_s.reset();
  wet.detected_wheel = "none";
  EXPECT_EQ(detector_timing(dry, 1.0, wet, 1.0),
            "fires 0.50 s before the onset (RR) dry and does not fire wet");
}

TEST(ReproduceReport, MirrorImagesAreSameMetricsWithTheSidesSwapped) {
  Metrics a;
  a.stop_time_s = 6.2;
  a.stopped = true;
  a.x_end_m = 80.0;
  a.y_end_m = 3.5;
  a.psi_end_rad = 0.1;
  a.max_lateral_deviation_m = 3.5;
  a.lateral_offset_end_m = 3.5;
  a.heading_error_end_rad = 0.1;
  a.lane_exit_time_s = 3.4;
  a.peak_yaw_rate_radps = 0.03;
  a.control_chatter_Nmps = 170.0;
  a.detection_time_s = 1.0;
  a.detected_wheel = "FL";
  Metrics b = a;
  b.y_end_m = -3.5;
  b.psi_end_rad = -0.1;
  b.lateral_offset_end_m = -3.5;
  b.heading_error_end_rad = -0.1;
  b.detected_wheel = "FR";
  EXPECT_TRUE(detail::mirrored_metrics(a, b));
  Metrics c = b;
  c.control_chatter_Nmps = 171.0;  // any metric, not only the ones the report shows
  EXPECT_FALSE(detail::mirrored_metrics(a, c));
  c = b;
  c.detected_wheel = "RL";
  EXPECT_FALSE(detail::mirrored_metrics(a, c));
  c = b;
  c.y_end_m = 3.5;  // not mirrored
  EXPECT_FALSE(detail::mirrored_metrics(a, c));
  c = b;
  c.lane_exit_time_s.reset();
  EXPECT_FALSE(detail::mirrored_metrics(a, c));
  c = b;
  c.stop_time_s += 1e-12;  // within 1e-9 of its size
  EXPECT_TRUE(detail::mirrored_metrics(a, c));
}

TEST(ReproduceReport, PaperSentencesTakeTheirDirectionsFromTheMetrics) {
  SectionRun r;
  run_section("paper", {}, r);
  const std::string& md = r.md;
  char buf[128];
  for (const char* w : {"fl", "rl"}) {
    const auto& n = r.cases.at(std::string(w) + "-brake-none");
    const auto& s = r.cases.at(std::string(w) + "-brake-smc");
    const auto& p = r.cases.at(std::string(w) + "-brake-pid");
    // A left wheel's burst and a car that ends to the left (y > 0): towards the burst side.
    const bool towards = n["lateral_offset_end_m"].get<double>() > 0.0;
    std::snprintf(buf, sizeof buf, "blow-out while braking moves the car %.2f m %s",
                  n["max_lateral_deviation_m"].get<double>(),
                  towards ? "towards the burst side" : "away from the burst side");
    EXPECT_NE(md.find(buf), std::string::npos) << buf;
    const double before = n["path_after_blowout_m"].get<double>(),
                 now = s["path_after_blowout_m"].get<double>();
    std::snprintf(buf, sizeof buf, "the path after the blow-out %s by %.2f m (%.2f → %.2f m)",
                  now < before ? "shortens" : "lengthens", std::abs(now - before), before, now);
    EXPECT_NE(md.find(buf), std::string::npos) << buf;
    std::snprintf(buf, sizeof buf, "the PID baseline ends %.3f m off the lane's centre",
                  std::abs(p["lateral_offset_end_m"].get<double>()));
    EXPECT_NE(md.find(buf), std::string::npos) << buf;
  }
  EXPECT_NE(md.find("- The FR and RR cases are the mirror images of FL and RL"), std::string::npos);
  fs::remove_all(r.out);
  // Without the mirrored cases there is nothing to say about them.
  SectionRun only_left;
  run_section("none", {"fl-brake-none", "fl-brake-smc"}, only_left);
  EXPECT_EQ(only_left.md.find("mirror images"), std::string::npos);
  EXPECT_NE(only_left.md.find("blow-out while braking moves the car"), std::string::npos);
  fs::remove_all(only_left.out);
}

}  // namespace
}  // namespace blowout

namespace {

// The cells of a Markdown table row, trimmed: "| a | b |" -> {"a", "b"}.
std::vector<std::string> table_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t p = line.find('|');
  while (p != std::string::npos) {
    const std::size_t q = line.find('|', p + 1);
    if (q == std::string::npos) break;
    std::string c = line.substr(p + 1, q - p - 1);
    const std::size_t a = c.find_first_not_of(' '), b = c.find_last_not_of(' ');
    cells.push_back(a == std::string::npos ? "" : c.substr(a, b - a + 1));
    p = q;
  }
  return cells;
}

// The header and rows of the first table in `text` whose header starts with `head`.
std::vector<std::vector<std::string>> first_table(const std::string& text,
                                                  const std::string& head) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    if (!inside && line.rfind(head, 0) == 0) inside = true;
    if (!inside) continue;
    if (line.empty() || line[0] != '|') break;
    if (line.rfind("|---", 0) != 0) rows.push_back(table_cells(line));
  }
  return rows;
}

}  // namespace

// README.md quotes the paper cases' table of the reproduction: every number in it is the
// one `blowout reproduce` prints for that case today (a change of the model or of the
// report that moves a printed digit must update the README too).
TEST(Reproduce, ReadmeTableIsThatOfTheSummary) {
  ReproOptions o;
  o.out = scratch() / "readme-table";
  for (const char* w : {"fl", "rl"})
    for (const char* c : {"none", "smc", "smc-int", "pid"})
      o.only.push_back(std::string(w) + "-brake-" + c);
  o.plots = false;
  o.jobs = 2;
  std::ostringstream progress;
  ASSERT_EQ(reproduce(o, progress), 0) << progress.str();
  const auto summary = first_table(blowout::testing::slurp(o.out / "summary.md"), "| case |");
  const auto readme =
      first_table(blowout::testing::slurp(blowout::testing::kSource / "README.md"), "| case |");
  ASSERT_EQ(summary.size(), 9u);
  ASSERT_EQ(readme.size(), 9u) << "README.md: the table of the reproduction";
  const std::vector<std::string>& sh = summary[0];
  const std::vector<std::string>& rh = readme[0];
  ASSERT_GE(rh.size(), 3u);
  ASSERT_EQ(rh[0], "case");
  ASSERT_EQ(rh[1], "controller");
  for (std::size_t r = 1; r < readme.size(); ++r) {
    const std::vector<std::string>& row = readme[r];
    ASSERT_EQ(row.size(), rh.size()) << r;
    // "FL burst" and a controller's label (with lambda written as a Greek letter) name
    // the summary's row.
    std::string wheel = row[0].substr(0, row[0].find(' '));
    std::transform(wheel.begin(), wheel.end(), wheel.begin(), ::tolower);
    std::string controller = row[1];
    const std::string greek = "\xce\xbb";  // λ
    for (std::size_t p; (p = controller.find(greek)) != std::string::npos;)
      controller.replace(p, greek.size(), "lambda");
    const std::vector<std::string>* match = nullptr;
    for (std::size_t s = 1; s < summary.size(); ++s)
      if (summary[s][0].rfind(wheel + "-brake-", 0) == 0 && summary[s][1] == controller)
        match = &summary[s];
    ASSERT_NE(match, nullptr) << "README.md row " << r << ": " << row[0] << ", " << row[1];
    for (std::size_t c = 2; c < rh.size(); ++c) {
      const auto col = std::find(sh.begin(), sh.end(), rh[c]);
      ASSERT_NE(col, sh.end()) << "README.md column '" << rh[c] << "' is not in summary.md";
      EXPECT_EQ(row[c], (*match)[col - sh.begin()])
          << "README.md, " << row[0] << ", " << row[1] << ": " << rh[c];
    }
  }
  fs::remove_all(o.out);
}

TEST(Reproduce, NoCaseWarns) {
  // The report lists a case's warnings (the scenario's and the run's: a burst after the
  // end, rk4 beyond its stability limit) on stderr, in summary.json and in a Warnings
  // section of summary.md; none of its cases may have one.
  for (const auto& c : reproduction_cases()) {
    std::vector<std::string> warnings;
    const Scenario s = load_scenario(c.base, c.overrides, &warnings);
    const RunResult r = simulate(s, {.record = false});
    warnings.insert(warnings.end(), r.warnings.begin(), r.warnings.end());
    EXPECT_TRUE(warnings.empty()) << c.id << ": " << warnings.front();
  }
}

TEST(ReproduceAccuracy, PaperCasesAtTheDefaultsAreWithinATenthOfTheirLastPrintedDigit) {
  // Every number the paper's tables print (the 32 cases of its two sections, with and
  // without braking) comes out of the default integrator within a tenth of its last
  // printed digit of a Dormand-Prince solution at 1e-12 (docs/model.md, "Accuracy":
  // 0.055 measured, in the control chatter; 0.022 in the other columns). The digits are
  // those the cases' table prints each number with (its columns' declaration).
  using blowout::detail::CellKind;
  std::vector<const blowout::detail::ReportColumn*> columns;
  for (const auto& col : blowout::detail::report_columns())
    if (col.kind == CellKind::Number || col.kind == CellKind::StopTime) columns.push_back(&col);
  ASSERT_EQ(columns.size(), 10u);
  int cases = 0;
  for (const auto& c : reproduction_cases()) {
    if (c.section != "paper" && c.section != "paper-nobrake") continue;
    ++cases;
    const Scenario s = load_scenario(c.base, c.overrides);
    Scenario tight = s;
    tight.numerics.method = Method::Dopri5;
    tight.numerics.rel_tol = tight.numerics.abs_tol = 1e-12;
    const Metrics a = simulate(s, {.record = false}).metrics;
    const Metrics b = simulate(tight, {.record = false}).metrics;
    for (const auto* col : columns) {
      const double digit = std::pow(10.0, -col->decimals);
      const double va = *col->value(s, a), vb = *col->value(tight, b);
      EXPECT_LE(std::abs(va - vb), 0.1 * digit)
          << c.id << ": " << col->header << " " << va << " against " << vb;
    }
    EXPECT_EQ(a.spun, b.spun) << c.id;
    EXPECT_EQ(a.stopped, b.stopped) << c.id;
    ASSERT_EQ(a.lane_exit_time_s.has_value(), b.lane_exit_time_s.has_value()) << c.id;
    if (a.lane_exit_time_s) {  // a sample time: the same sample
      EXPECT_NEAR(*a.lane_exit_time_s, *b.lane_exit_time_s, 1e-9) << c.id;
    }
  }
  EXPECT_EQ(cases, 32);
}

TEST(Reproduce, TheShippedLiteratureScenarioIsTheFlatTyreDragCase) {
  // scenarios/blowout-literature.toml is the report's lit-fl-none case as a file: the
  // same run to the bit, and the drag it is for (rolling resistance 0.013, x30 on the
  // burst tyre, no friction ratio).
  const Scenario file =
      load_scenario((blowout::testing::kSource / "scenarios/blowout-literature.toml").string(), {});
  EXPECT_EQ(file.tyre_front.rolling_resistance, 0.013);
  EXPECT_EQ(file.tyre_rear.rolling_resistance, 0.013);
  EXPECT_EQ(file.blowout.ratio_rolling_resistance, 30.0);
  EXPECT_EQ(file.blowout.ratio_friction, 1.0);
  EXPECT_EQ(file.controller.type, ControllerType::None);
  int found = 0;
  for (const auto& c : reproduction_cases()) {
    if (c.id != "lit-fl-none") continue;
    ++found;
    const Metrics a = simulate(file, {.record = false}).metrics;
    const Metrics b = simulate(load_scenario(c.base, c.overrides), {.record = false}).metrics;
    EXPECT_EQ(a.max_lateral_deviation_m, b.max_lateral_deviation_m);
    EXPECT_EQ(a.stop_time_s, b.stop_time_s);
    EXPECT_EQ(a.psi_end_rad, b.psi_end_rad);
    EXPECT_EQ(a.path_after_blowout_m, b.path_after_blowout_m);
  }
  EXPECT_EQ(found, 1);
}
