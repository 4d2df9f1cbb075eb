// `blowout sweep` and `blowout merge`, through the real binary: determinism across
// threads, shards, resume after a kill, failing cases, bad sweep files.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <set>
#include <thread>
#include <vector>

#include "cli_helpers.hpp"

using namespace blowout::testing;

namespace {

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

// A small sweep: 2 x 3 grid points, 4 random draws each (24 cases).
const std::string kSmall =
    R"(base = ")" + (kSource / "scenarios/paper/rl-brake-none.toml").string() + R"("
[scenario]
simulation.t_end_s = 3.0
[grid]
"controller.type" = ["none", "smc"]
"initial.speed_mps" = { from = 20.0, to = 30.0, count = 3 }
[random]
samples = 4
seed = 42
"blowout.onset_s" = { uniform = [0.5, 1.5] }
)";

}  // namespace

TEST(Sweep, ResultsHaveOneRowACaseWithTheVariedKeysAndMetrics) {
  const fs::path f = write("small.toml", kSmall), out = scratch() / "small";
  const Cli r = run_cli("sweep " + f.string() + " --out " + out.string() + " --save-timeseries");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out,
            "24 cases of 24: 24 ok, 0 failed; results in " + (out / "results.csv").string() + "\n");
  const auto rows = lines(slurp(out / "results.csv"));
  ASSERT_EQ(rows.size(), 25u);
  EXPECT_EQ(
      rows[0],
      "case,controller.type,initial.speed_mps,blowout.onset_s,stop_time_s,stopped,x_end_m,y_end_m,"
      "psi_end_rad,max_lateral_deviation_m,lane_exit_time_s,peak_yaw_rate_radps,peak_sideslip_rad,"
      "path_after_blowout_m,peak_brake_torque_control_Nm,control_effort_Nms,control_chatter_Nmps,"
      "detection_time_s,detected_wheel,status,error");
  // Case 0: the first grid point, first draw; the last grid axis varies fastest.
  EXPECT_EQ(rows[1].rfind("0,none,20,", 0), 0u) << rows[1];
  EXPECT_EQ(rows[5].rfind("4,none,25,", 0), 0u) << rows[5];
  EXPECT_EQ(rows[13].rfind("12,smc,20,", 0), 0u) << rows[13];
  std::set<std::string> onsets;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    EXPECT_NE(rows[k].find(",ok,"), std::string::npos) << rows[k];
    const auto c1 = rows[k].find(',', rows[k].find(',', rows[k].find(',') + 1) + 1);
    const double onset = std::stod(rows[k].substr(c1 + 1));
    EXPECT_GE(onset, 0.5);
    EXPECT_LE(onset, 1.5);
    onsets.insert(rows[k].substr(c1 + 1, 8));
  }
  EXPECT_EQ(onsets.size(), 24u);  // every case its own draw
  EXPECT_TRUE(fs::exists(out / "cases" / "7" / "timeseries.csv"));
  EXPECT_NE(slurp(out / "cases" / "7" / "scenario.resolved.toml").find("speed_mps = 25.0"),
            std::string::npos);
}

TEST(Sweep, SameResultsWhateverTheNumberOfThreads) {
  const fs::path f = write("jobs.toml", kSmall);
  ASSERT_EQ(
      run_cli("sweep " + f.string() + " --out " + (scratch() / "j1").string() + " --jobs 1").code,
      0);
  ASSERT_EQ(
      run_cli("sweep " + f.string() + " --out " + (scratch() / "j2").string() + " --jobs 2").code,
      0);
  ASSERT_EQ(
      run_cli("sweep " + f.string() + " --out " + (scratch() / "j5").string() + " --jobs 5").code,
      0);
  const std::string a = slurp(scratch() / "j1" / "results.csv");
  EXPECT_EQ(a, slurp(scratch() / "j2" / "results.csv"));
  EXPECT_EQ(a, slurp(scratch() / "j5" / "results.csv"));
}

TEST(Sweep, ShardsCoverEveryCaseOnceAndMergeBackToTheWhole) {
  const fs::path f = write("shards.toml", kSmall);
  ASSERT_EQ(run_cli("sweep " + f.string() + " --out " + (scratch() / "whole").string()).code, 0);
  std::multiset<std::string> seen;
  std::string dirs;
  for (int i = 1; i <= 5; ++i) {
    const fs::path d = scratch() / ("shard" + std::to_string(i));
    const Cli r = run_cli("sweep " + f.string() + " --out " + d.string() + " --shard " +
                          std::to_string(i) + "/5");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto rows = lines(slurp(d / "results.csv"));
    for (std::size_t k = 1; k < rows.size(); ++k) seen.insert(rows[k].substr(0, rows[k].find(',')));
    dirs += " " + d.string();
  }
  EXPECT_EQ(seen.size(), 24u);
  for (int k = 0; k < 24; ++k) EXPECT_EQ(seen.count(std::to_string(k)), 1u) << k;
  const Cli m = run_cli("merge --out " + (scratch() / "merged").string() + dirs);
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(slurp(scratch() / "merged" / "results.csv"),
            slurp(scratch() / "whole" / "results.csv"));
  // A shard missing, or given twice, is an error.
  const Cli missing =
      run_cli("merge --out " + (scratch() / "m2").string() + " " + (scratch() / "shard1").string());
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("19 of 24 cases are missing (first: 1 2 3 4 6)"), std::string::npos)
      << missing.err;
  const Cli twice =
      run_cli("merge --out " + (scratch() / "m3").string() + " " + (scratch() / "shard1").string() +
              " " + (scratch() / "shard1").string());
  EXPECT_EQ(twice.code, 2);
  EXPECT_NE(twice.err.find("shard 1/5 given twice"), std::string::npos) << twice.err;
}

TEST(Sweep, ResumeAfterAKillGivesTheUninterruptedResults) {
  // Enough cases that the kill lands mid-sweep: 400 full paper runs on one thread.
  const std::string text =
      "[random]\nsamples = 400\nseed = 3\n\"blowout.onset_s\" = { uniform = [0.8, 1.2] }\n";
  const fs::path f = write("resume.toml", text), out = scratch() / "resume";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(null, 2);
    execl(BLOWOUT_EXE, BLOWOUT_EXE, "sweep", f.c_str(), "--out", out.c_str(), "--jobs", "1",
          nullptr);
    _exit(127);
  }
  // Kill it once some cases are written.
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t written = 0;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    written = lines(slurp(out / "results.csv")).size();
    if (written > 20) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the sweep ended before it could be interrupted";
  const std::size_t partial = lines(slurp(out / "results.csv")).size();
  EXPECT_GT(partial, 20u);
  EXPECT_LT(partial, 401u);

  // Without --resume the directory is protected.
  const Cli again = run_cli("sweep " + f.string() + " --out " + out.string());
  EXPECT_EQ(again.code, 2);
  EXPECT_EQ(again.err,
            "blowout: error: " + (out / "results.csv").string() +
                ": results exist; pass --resume to continue that sweep, or choose another --out\n");
  const Cli resumed = run_cli("sweep " + f.string() + " --out " + out.string() + " --resume");
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_NE(resumed.out.find(" done before;"), std::string::npos) << resumed.out;
  const Cli whole =
      run_cli("sweep " + f.string() + " --out " + (scratch() / "resume-whole").string());
  ASSERT_EQ(whole.code, 0);
  EXPECT_EQ(slurp(out / "results.csv"), slurp(scratch() / "resume-whole" / "results.csv"));
}

TEST(Sweep, AFailingCaseIsRecordedAndTheSweepGoesOn) {
  const fs::path f = write("failing.toml", R"([scenario]
simulation.t_end_s = 2.0
[grid]
"numerics.rel_tol" = [1e-6, 1e-300]
"numerics.abs_tol" = [1e-6, 1e-300]
[random]
samples = 3
seed = 9
"tyre.front.friction" = { normal = [0.9, 2.0] }
)");
  const fs::path out = scratch() / "failing";
  const Cli r = run_cli("sweep " + f.string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = lines(slurp(out / "results.csv"));
  ASSERT_EQ(rows.size(), 13u);
  int ok = 0, collapsed = 0, bad_friction = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    if (rows[k].find(",ok,") != std::string::npos) ++ok;
    if (rows[k].find("the step size collapsed") != std::string::npos) ++collapsed;
    if (rows[k].find("tyre.front.friction: must be > 0") != std::string::npos) ++bad_friction;
  }
  EXPECT_GT(ok, 0);
  EXPECT_GT(collapsed, 0);
  EXPECT_GT(bad_friction, 0);  // a draw below zero
  EXPECT_EQ(ok + collapsed + bad_friction, 12);
  EXPECT_NE(r.out.find(" failed"), std::string::npos);
}

struct BadSweep {
  std::string name, text, args, message;
};

void PrintTo(const BadSweep& b, std::ostream* os) {
  *os << b.name;
}

class SweepBadInput : public ::testing::TestWithParam<BadSweep> {};

TEST_P(SweepBadInput, ClearErrorExitTwo) {
  const BadSweep& b = GetParam();
  const fs::path f = write(b.name + ".toml", b.text), out = scratch() / ("bad-" + b.name);
  const Cli r = run_cli("sweep " + f.string() + " --out " + out.string() + " " + b.args);
  EXPECT_EQ(r.code, 2);
  std::string expected = "blowout: error: " + b.message + "\n";
  for (std::size_t p; (p = expected.find("FILE")) != std::string::npos;)
    expected.replace(p, 4, f.string());
  EXPECT_EQ(r.err, expected);
  EXPECT_FALSE(fs::exists(out / "results.csv"));
}

INSTANTIATE_TEST_SUITE_P(
    All, SweepBadInput,
    ::testing::Values(
        BadSweep{"top_key", "bsae = \"x.toml\"\n", "",
                 "FILE:1:1: unknown key 'bsae' in a sweep file; did you mean 'base'? (allowed: "
                 "base, name, description, [scenario], [grid], [random])"},
        BadSweep{"grid_key", "[grid]\n\"blowout.whel\" = [\"FL\"]\n", "",
                 "FILE:2:18: [grid] \"blowout.whel\": unknown scenario key; did you mean "
                 "'blowout.wheel'? (keys are written section.key, as in scenarios/example.toml)"},
        BadSweep{"empty_list", "[grid]\n\"initial.speed_mps\" = []\n", "",
                 "FILE:2:23: [grid] \"initial.speed_mps\": empty list of values"},
        BadSweep{
            "empty_range",
            "[grid]\n\"initial.speed_mps\" = { from = 10.0, to = 20.0, count = 0 }\n", "",
            "FILE:2:57: [grid] \"initial.speed_mps\": empty range (count = 0; it must be >= 1)"},
        BadSweep{"bad_value", "[grid]\n\"blowout.wheel\" = [\"FL\", \"XX\"]\n", "",
                 "FILE:2:19: [grid] blowout.wheel = \"XX\": blowout.wheel: unknown value \"XX\"; "
                 "allowed: \"FL\", \"FR\", \"RL\", \"RR\", \"none\""},
        BadSweep{"distribution",
                 "[random]\nsamples = 2\n\"tyre.front.friction\" = { poisson = [0.9] }\n", "",
                 "FILE:3:25: [random] \"tyre.front.friction\": bad distribution; expected { "
                 "uniform = [low, high] } or { normal = [mean, sd] }"},
        BadSweep{
            "uniform_order",
            "[random]\nsamples = 2\n\"tyre.front.friction\" = { uniform = [1.0, 0.5] }\n", "",
            "FILE:3:25: [random] \"tyre.front.friction\": uniform needs low < high, got [1, 0.5]"},
        BadSweep{"normal_sd",
                 "[random]\nsamples = 2\n\"tyre.front.friction\" = { normal = [0.9, 0.0] }\n", "",
                 "FILE:3:25: [random] \"tyre.front.friction\": normal needs sd > 0, got 0"},
        BadSweep{"samples", "[random]\nsamples = 0\n", "",
                 "FILE:2:11: [random] samples: expected an integer >= 1, got 0"},
        BadSweep{"shard_syntax", "", "--shard 3",
                 "--shard '3': expected I/N with 1 <= I <= N, e.g. --shard 2/8"},
        BadSweep{"shard_range", "", "--shard 4/3",
                 "--shard '4/3': expected I/N with 1 <= I <= N, e.g. --shard 2/8"}),
    [](const auto& info) { return info.param.name; });
