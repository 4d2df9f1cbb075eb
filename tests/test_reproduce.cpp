// `blowout reproduce`: the case list, and a shortened run that writes everything.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "blowout/reproduce.hpp"
#include "blowout/scenario.hpp"
#include "cli_helpers.hpp"

using namespace blowout;
using blowout::testing::scratch;
namespace fs = std::filesystem;

TEST(Reproduce, CaseListCoversThePaperStudyAndValidates) {
  const auto cases = reproduction_cases();
  std::set<std::string> ids;
  for (const auto& c : cases) {
    EXPECT_TRUE(ids.insert(c.id).second) << "duplicate " << c.id;
    EXPECT_NO_THROW(load_scenario("", c.overrides)) << c.id;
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
