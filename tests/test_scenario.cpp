// Scenario files: defaults, the field list, round trips, overrides, shipped files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"
#include "cli_helpers.hpp"

using namespace blowout;
namespace fs = std::filesystem;

namespace {

using blowout::testing::kSource;
using blowout::testing::slurp;

fs::path write_temp(const std::string& name, const std::string& text) {
  const fs::path p = blowout::testing::scratch() / name;
  std::ofstream(p) << text;
  return p;
}

// Two scenarios are equal when their resolved files are (every field, exact digits).
void expect_same(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(resolved_toml(a), resolved_toml(b));
}

std::string error_of(const std::string& path, const std::vector<std::string>& sets = {}) {
  try {
    load_scenario(path, sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(Scenario, NoFileGivesThePaperConfiguration) {
  const Scenario s = load_scenario("");
  expect_same(s, Scenario{});
  EXPECT_EQ(s.blowout.wheel, kFL);
  EXPECT_EQ(s.controller.type, ControllerType::None);
  EXPECT_DOUBLE_EQ(s.tyre_rear.tread_stiffness_y_Npm2, 3.25e6);
}

TEST(Scenario, ResolvedFileRoundTripsExactly) {
  Scenario s;
  s.name = "round \"trip\"";
  s.blowout.wheel = kRR;
  s.blowout.ratio_radius = 1.0 / 3.0;
  s.initial.speed_mps = 22.2;
  s.controller.type = ControllerType::Smc;
  s.controller.allocation = Allocation::BothSides;
  s.numerics.method = Method::Rk4;
  s.steer.points = {{0.0, 0.0}, {1.5, 0.01}, {3.0, -0.002}};
  const fs::path p = write_temp("roundtrip.toml", resolved_toml(s));
  const Scenario back = load_scenario(p.string());
  expect_same(back, s);
  EXPECT_EQ(back.steer.points.size(), 3u);
  EXPECT_EQ(back.blowout.ratio_radius, 1.0 / 3.0);
}

// The keys the resolved scenario marks "not used unless ..." (a law's gains under another
// law, the detector's without it, the ABS's with it off) are not used: a run with one of
// them changed is the same to the bit.
TEST(Scenario, KeysMarkedNotUsedDoNotChangeTheRun) {
  const std::vector<std::vector<std::string>> bases = {
      {},
      {"controller.type=smc"},
      {"controller.type=pid", "controller.detection=wheel_speed"},
      {"controller.type=lqr", "controller.abs=true"}};
  for (std::vector<std::string> sets : bases) {
    sets.push_back("simulation.t_end_s=3");
    const Scenario s = load_scenario("", sets);
    const Metrics ref = simulate(s, {.record = false}).metrics;
    std::istringstream text(resolved_toml(s));
    std::string section, line;
    int marked = 0;
    while (std::getline(text, line)) {
      if (line.starts_with("[")) section = line.substr(1, line.find(']') - 1);
      const std::size_t eq = line.find(" = "), note = line.find("  # not used ");
      if (line.starts_with("#") || eq == std::string::npos || note == std::string::npos) continue;
      const std::string key = section + "." + line.substr(0, eq);
      const std::string value = line.substr(eq + 3, note - eq - 3);
      std::string changed;
      if (value == "true" || value == "false") {
        changed = value == "true" ? "false" : "true";
      } else if (value.starts_with("\"")) {  // a choice: another of those its comment lists
        const std::size_t list = line.find("; \"", note) + 2;
        std::istringstream choices(line.substr(list, line.find(':', list) - list));
        for (std::string c; std::getline(choices, c, ',');) {
          c = c.substr(c.find('"'));
          if (c != value) {
            changed = c;
            break;
          }
        }
      } else if (value.find_first_of(".e") == std::string::npos)
        changed = std::to_string(std::stol(value) + 1);  // a count
      else {
        std::ostringstream v;
        v.precision(17);
        v << (std::stod(value) == 0.0 ? 1.0 : 0.5 * std::stod(value));
        changed = v.str();
      }
      std::vector<std::string> more = sets;
      more.push_back(key + "=" + changed);
      SCOPED_TRACE(more.front() + " " + key + "=" + changed);
      const Metrics m = simulate(load_scenario("", more), {.record = false}).metrics;
      EXPECT_EQ(m.stop_time_s, ref.stop_time_s);
      EXPECT_EQ(m.x_end_m, ref.x_end_m);
      EXPECT_EQ(m.y_end_m, ref.y_end_m);
      EXPECT_EQ(m.max_lateral_deviation_m, ref.max_lateral_deviation_m);
      EXPECT_EQ(m.peak_yaw_rate_radps, ref.peak_yaw_rate_radps);
      EXPECT_EQ(m.control_effort_Nms, ref.control_effort_Nms);
      EXPECT_EQ(m.control_chatter_Nmps, ref.control_chatter_Nmps);
      ++marked;
    }
    EXPECT_GE(marked, 8) << sets.front();  // two laws' gains at least
  }
}

TEST(Scenario, ExampleFileShowsEveryKeyAndIsThePaperConfiguration) {
  const fs::path ex = kSource / "scenarios/example.toml";
  const std::string text = slurp(ex);
  for (const std::string& key : scenario_keys()) {
    const std::string leaf =
        key.substr(key.rfind('.') == std::string::npos ? 0 : key.rfind('.') + 1);
    EXPECT_TRUE(text.find(leaf + " = ") != std::string::npos ||
                text.find("# " + leaf + ": unset; ") != std::string::npos)
        << key;
  }
  Scenario s = load_scenario(ex.string());
  EXPECT_EQ(s.name, "example");
  s.name = Scenario{}.name;
  expect_same(s, Scenario{});
  // It is `blowout defaults` under its own header (tools/update-example.sh writes it):
  // the schema's text, its units, ranges and meanings, the keys that do not apply too.
  std::string resolved = resolved_toml(Scenario{});
  resolved = resolved.substr(resolved.find('\n') + 1);  // the resolved file's first line
  const std::string name_line = resolved.substr(0, resolved.find('\n') + 1);
  resolved.replace(0, name_line.size(),
                   "name = \"example\"  # short name of the scenario (default: the file name)\n");
  const std::size_t body = text.find("\nname = ");
  ASSERT_NE(body, std::string::npos);
  EXPECT_EQ(text.substr(body + 1), resolved) << "run tools/update-example.sh";
}

TEST(Scenario, PaperCaseFilesLoad) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(kSource / "scenarios/paper")) {
    const Scenario s = load_scenario(e.path().string());
    const std::string stem = e.path().stem().string();
    EXPECT_EQ(s.name, stem);
    const std::string wheel = {char(std::toupper(stem[0])), char(std::toupper(stem[1]))};
    EXPECT_EQ(std::string(wheel_name(s.blowout.wheel)), wheel);
    const bool brake = stem.find("-brake-") != std::string::npos;
    EXPECT_EQ(s.brake.front_Nm, brake ? 700.0 : 0.0) << stem;
    EXPECT_EQ(s.simulation.t_end_s, brake ? 15.0 : 8.0) << stem;
    EXPECT_EQ(s.controller.type,
              stem.ends_with("-smc") ? ControllerType::Smc : ControllerType::None);
    ++n;
  }
  EXPECT_EQ(n, 16);
}

TEST(Scenario, SetOverridesFileValuesInOrder) {
  const fs::path p =
      write_temp("set.toml", "[vehicle]\nmass_kg = 1600\n[blowout]\nwheel = \"RL\"\n");
  const Scenario s = load_scenario(
      p.string(), {"vehicle.mass_kg=1700.5", "blowout.wheel=FR", "blowout.wheel=\"RR\"",
                   "driver.steer.points=[[0, 0], [1, 0.02]]", "controller.type=smc"});
  EXPECT_DOUBLE_EQ(s.vehicle.mass_kg, 1700.5);
  EXPECT_EQ(s.blowout.wheel, kRR);
  ASSERT_EQ(s.steer.points.size(), 2u);
  EXPECT_DOUBLE_EQ(s.steer.points[1].second, 0.02);
  EXPECT_EQ(s.controller.type, ControllerType::Smc);
  EXPECT_EQ(s.name, "set");  // the file name's stem
}

TEST(Scenario, IntegersAreAcceptedForNumbers) {
  const fs::path p = write_temp("int.toml", "[vehicle]\nmass_kg = 1600\n");
  EXPECT_EQ(load_scenario(p.string()).vehicle.mass_kg, 1600.0);
}

TEST(ScenarioErrors, MessagesNameFileLineKeyAndWhatIsAllowed) {
  const fs::path unknown = write_temp("unknown.toml", "[vehicle]\nmas_kg = 3\n");
  EXPECT_EQ(
      error_of(unknown.string()),
      unknown.string() + ":2:1: unknown key 'vehicle.mas_kg'; did you mean 'vehicle.mass_kg'?");
  const fs::path range = write_temp("range.toml", "[vehicle]\nmass_kg = -3\n");
  EXPECT_EQ(error_of(range.string()),
            range.string() + ":2:11: vehicle.mass_kg: must be > 0 (kg), got -3");
  const fs::path both =
      write_temp("both.toml", "[driver.steer]\nangle_rad = 0.1\npoints = [[0, 0]]\n");
  EXPECT_EQ(error_of(both.string()),
            both.string() +
                ":3:10: driver.steer.points: give either driver.steer.angle_rad (a "
                "constant) or driver.steer.points (a profile), not both");
  EXPECT_EQ(error_of("", {"blowout.ratio_friction=0"}),
            "--set 'blowout.ratio_friction=0': blowout.ratio_friction: must be > 0 (-), got 0");
  EXPECT_EQ(
      error_of("", {"controller.slip_limit=1.5"}),
      "--set 'controller.slip_limit=1.5': controller.slip_limit: must be in [0, 1) (-), got 1.5");
  EXPECT_EQ(error_of("", {"vehicle=3"}),
            "--set 'vehicle=3': vehicle: expected a table [vehicle], got an integer");
}

// The hint of an unknown key: the sibling with the name (with or without its unit) or a
// likely typo of it, else a key elsewhere with exactly that name, else the list.
TEST(ScenarioErrors, AnUnknownKeySuggestsTheKeyMeant) {
  const std::pair<const char*, const char*> cases[] = {
      {"vehicle.mass", "did you mean 'vehicle.mass_kg'?"},        // the unit left off
      {"vehicle.mas", "did you mean 'vehicle.mass_kg'?"},         // and a typo
      {"vehicle.masskg", "did you mean 'vehicle.mass_kg'?"},      // the underscore left off
      {"initial.speed", "did you mean 'initial.speed_mps'?"},     //
      {"controller.lamda", "did you mean 'controller.lambda'?"},  // a typo, no unit
      {"tyre.fron.model", "did you mean 'tyre.front'?"},          // a table
      {"vehicle.abs", "did you mean 'controller.abs'?"},          // in another section
      {"initial.foo", "valid keys in [initial]: speed_mps"},      // nothing close
      // Only units are cut, and only from siblings: no short stem matches far keys.
      {"controller.ki", "valid keys in [controller]: type "},   // not tyre.front.tir_file
      {"numerics.step", "valid keys in [numerics]: "},          // not controller.slip_limit
      {"tyre.rear.slip", "valid keys in [tyre.rear]: model "},  // the same
  };
  for (const auto& [key, hint] : cases) {
    const std::string set = std::string(key) + "=1";
    const std::string shown = std::string(key).substr(0, std::string(key).rfind(".model"));
    const std::string head = "--set '" + set + "': unknown key '" + shown + "'; " + hint;
    EXPECT_EQ(error_of("", {set}).substr(0, head.size()), head);
  }
}

TEST(ScenarioWarnings, OnlyRunsSurelyNotMeant) {
  EXPECT_TRUE(scenario_warnings(Scenario{}).empty());
  for (const auto& e : fs::directory_iterator(kSource / "scenarios/paper"))
    EXPECT_TRUE(scenario_warnings(load_scenario(e.path().string())).empty()) << e.path();
  Scenario s;
  s.simulation.v_stop_mps = s.initial.speed_mps;    // at: warned
  s.blowout.onset_s = s.simulation.t_end_s - 1e-9;  // before the end: not warned
  s.steer.points = {{0.0, 0.0}, {1.0, -1.0}};       // at 1 rad: not warned
  ASSERT_EQ(scenario_warnings(s).size(), 1u);
  EXPECT_EQ(scenario_warnings(s)[0].rfind("simulation.v_stop_mps = ", 0), 0u);
  s.simulation.v_stop_mps = 0.5;
  s.blowout.onset_s = s.simulation.t_end_s;
  s.steer.points.push_back({2.0, -1.0001});
  const auto w = scenario_warnings(s);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0],
            "blowout.onset_s = 15 s is at or after simulation.t_end_s = 15 s: the tyre "
            "does not burst in the run");
  EXPECT_EQ(w[1].rfind("driver.steer: a steer angle of -1.0001 rad", 0), 0u) << w[1];
}

TEST(ScenarioText, TerminalSafeEscapesEveryControlCharacter) {
  std::string all;
  for (int c = 0; c < 0x20; ++c) all += static_cast<char>(c);
  all += '\x7f';
  const std::string safe = terminal_safe(all);
  for (char c : safe) EXPECT_FALSE(static_cast<unsigned char>(c) < 0x20 || c == 0x7f);
  EXPECT_EQ(safe.substr(0, 12), "\\u0000\\u0001");
  EXPECT_EQ(safe.substr(safe.size() - 6), "\\u007f");
  EXPECT_EQ(terminal_safe("Щ ok é"), "Щ ok é");                    // UTF-8 as it is
  EXPECT_EQ(terminal_safe("a\xff"), "a\\xff");                     // a byte that is not UTF-8
  EXPECT_EQ(terminal_safe(std::string(1000, 'x')).size(), 1000u);  // not cut
}
