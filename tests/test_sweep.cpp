// `blowout sweep` and `blowout merge`, through the real binary: determinism across
// threads, shards, resume after a kill, failing cases, bad sweep files.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>
#include <vector>

#include "blowout/sweep.hpp"
#include "cli_helpers.hpp"

using namespace blowout::testing;

namespace {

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

// Runs the sweep file f as n shards, into scratch()/NAME1 .. NAMEn; returns their
// directories as merge takes them (" DIR1 DIR2 ...").
std::string run_shards(const fs::path& f, int n, const std::string& name) {
  std::string dirs;
  for (int i = 1; i <= n; ++i) {
    const fs::path d = scratch() / (name + std::to_string(i));
    const Cli r = run_cli("sweep " + f.string() + " --out " + d.string() + " --shard " +
                          std::to_string(i) + "/" + std::to_string(n));
    EXPECT_EQ(r.code, 0) << r.err;
    dirs += " " + d.string();
  }
  return dirs;
}

}  // namespace

TEST(Sweep, RandomDrawsHaveTheirDistributions) {
  // 4000 short cases: the uniform draws fill [20, 30] evenly (mean 25, each tenth of the
  // range about a tenth of the draws), the normal ones have their mean and deviation.
  const fs::path f = write("draws.toml", R"([scenario]
simulation.t_end_s = 0.01
blowout.wheel = "none"
[random]
samples = 4000
seed = 5
"initial.speed_mps" = { uniform = [20.0, 30.0] }
"vehicle.mass_kg" = { normal = [1500.0, 50.0] }
)");
  const fs::path out = scratch() / "draws";
  const Cli r = run_cli("sweep " + f.string() + " --out " + out.string() + " --jobs 2");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = lines(slurp(out / "results.csv"));
  ASSERT_EQ(rows.size(), 4001u);
  const auto split_csv = [](const std::string& row) {  // these rows quote no cell
    std::vector<std::string> cells;
    std::stringstream in(row);
    for (std::string c; std::getline(in, c, ',');) cells.push_back(c);
    return cells;
  };
  const auto header = split_csv(rows[0]);
  const auto col = [&](const std::string& name) {
    return std::find(header.begin(), header.end(), name) - header.begin();
  };
  const auto iu = col("initial.speed_mps"), in = col("vehicle.mass_kg");
  ASSERT_LT(static_cast<std::size_t>(iu), header.size());
  ASSERT_LT(static_cast<std::size_t>(in), header.size());
  const double n = 4000.0;
  double su = 0.0, sn = 0.0, sn2 = 0.0;
  std::array<int, 10> tenths{};
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const auto cells = split_csv(rows[k]);
    const double u = std::stod(cells[iu]), m = std::stod(cells[in]);
    ASSERT_GT(u, 20.0);
    ASSERT_LT(u, 30.0);
    ++tenths[static_cast<std::size_t>((u - 20.0) / 1.0)];
    su += u;
    sn += m;
    sn2 += m * m;
  }
  // Standard errors: uniform 10 / sqrt(12 n) = 0.046, normal 50 / sqrt(n) = 0.79; 4 of them.
  EXPECT_NEAR(su / n, 25.0, 4 * 0.046);
  for (int c : tenths) EXPECT_NEAR(c, n / 10, 4 * std::sqrt(n * 0.1 * 0.9)) << c;
  const double mean = sn / n, sd = std::sqrt(sn2 / n - mean * mean);
  EXPECT_NEAR(mean, 1500.0, 4 * 0.79);
  EXPECT_NEAR(sd, 50.0, 4 * 50.0 / std::sqrt(2 * n));
  fs::remove_all(out);
}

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
      "case,controller.type,initial.speed_mps,blowout.onset_s,stop_time_s,stopped,speed_end_mps,"
      "x_end_m,y_end_m,psi_end_rad,max_lateral_deviation_m,lateral_offset_end_m,"
      "heading_error_end_rad,lane_exit_time_s,peak_yaw_rate_radps,peak_sideslip_rad,spun,"
      "path_after_blowout_m,peak_brake_torque_control_Nm,control_effort_Nms,control_chatter_Nmps,"
      "detection_time_s,detected_wheel,status,error,warnings");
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

TEST(Sweep, AVariedKeyOverridesItsValueInTheScenarioTable) {
  // [scenario] is part of the base: a key it sets and [grid] or [random] varies runs at
  // the varied values (as a base dict's key does in Python's sweep); the others as set.
  const fs::path f = write("override.toml", R"([scenario]
simulation.t_end_s = 2.0
initial.speed_mps = 10.0
blowout.onset_s = 0.2
[grid]
"initial.speed_mps" = [20.0, 30.0]
[random]
samples = 2
"blowout.onset_s" = { uniform = [0.5, 1.5] }
)");
  std::vector<blowout::SweepCaseRun> runs;
  blowout::sweep_results_csv(f, 1, nullptr, nullptr, &runs);
  ASSERT_EQ(runs.size(), 4u);
  for (const auto& r : runs) {
    EXPECT_EQ(r.scenario.initial.speed_mps, r.k < 2 ? 20.0 : 30.0) << r.k;
    EXPECT_GE(r.scenario.blowout.onset_s, 0.5) << r.k;
    EXPECT_LE(r.scenario.blowout.onset_s, 1.5) << r.k;
    EXPECT_EQ(r.scenario.simulation.t_end_s, 2.0) << r.k;
  }
}

TEST(Sweep, CountsWrittenAsWholeFloatsAreTheIntegers) {
  // samples = 2.0, seed = 3.0 and count = 3.0 are the counts 2, 3 and 3, as the
  // scenario's counting keys take whole floats: the same cases, the same draws.
  const std::string body = R"([scenario]
simulation.t_end_s = 2.0
[grid]
"initial.speed_mps" = { from = 20.0, to = 30.0, count = COUNT }
[random]
samples = SAMPLES
seed = SEED
"blowout.onset_s" = { uniform = [0.5, 1.5] }
)";
  const auto text = [&](const std::string& count, const std::string& samples,
                        const std::string& seed) {
    std::string t = body;
    for (const auto& [k, v] :
         {std::pair{std::string("COUNT"), count}, {"SAMPLES", samples}, {"SEED", seed}})
      t = t.substr(0, t.find(k)) + v + t.substr(t.find(k) + k.size());
    return t;
  };
  const std::string a = blowout::sweep_results_csv(write("whole-int.toml", text("3", "2", "3")), 1);
  const std::string b =
      blowout::sweep_results_csv(write("whole-float.toml", text("3.0", "2.0", "3.0")), 1);
  EXPECT_EQ(std::count(a.begin(), a.end(), '\n'), 7);  // a header and 3 x 2 cases
  EXPECT_EQ(a, b);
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
  const std::string dirs = run_shards(f, 5, "shard");
  ASSERT_FALSE(testing::Test::HasFailure());
  for (int i = 1; i <= 5; ++i) {
    const auto rows = lines(slurp(scratch() / ("shard" + std::to_string(i)) / "results.csv"));
    for (std::size_t k = 1; k < rows.size(); ++k) seen.insert(rows[k].substr(0, rows[k].find(',')));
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

TEST(Sweep, MergeRefusesAnOutputThatIsOneOfTheShards) {
  // --out one of the shards, by its name, another spelling or a symlink: refused, the
  // shard left as it was (it was overwritten with the merge, shard 1/1).
  const fs::path f = write("into-shard.toml",
                           "[scenario]\nsimulation.t_end_s = 0.2\n[grid]\n"
                           "\"initial.speed_mps\" = [20.0, 25.0, 30.0]\n");
  const std::string dirs = run_shards(f, 3, "into-shard");
  ASSERT_FALSE(testing::Test::HasFailure());
  const fs::path one = scratch() / "into-shard1", two = scratch() / "into-shard2";
  const fs::path link = scratch() / "into-shard-link";
  fs::remove(link);
  fs::create_directory_symlink(one, link);
  const std::string manifest = slurp(one / "sweep.json"), csv = slurp(one / "results.csv");
  for (const fs::path& out : {one, one / ".", link, two / ".." / "into-shard1"}) {
    const Cli r = run_cli("merge --out " + out.string() + dirs);
    EXPECT_EQ(r.code, 2) << out;
    EXPECT_EQ(r.err, "blowout: error: " + out.string() + ": --out is the shard directory " +
                         one.string() +
                         " (the merge would overwrite it); choose an --out that is not a shard\n");
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(slurp(one / "sweep.json"), manifest) << out;
    EXPECT_EQ(slurp(one / "results.csv"), csv) << out;
  }
  // The last shard too; and another directory merges.
  const Cli last = run_cli("merge --out " + (scratch() / "into-shard3").string() + dirs);
  EXPECT_EQ(last.code, 2);
  EXPECT_NE(last.err.find(": --out is the shard directory "), std::string::npos) << last.err;
  fs::remove_all(scratch() / "into-shard-merged");
  EXPECT_EQ(run_cli("merge --out " + (scratch() / "into-shard-merged").string() + dirs).code, 0);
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

TEST(Sweep, ABasesTyreFileIsFoundBesideTheBase) {
  // The base in a folder of its own names its .tir file relative to itself; the sweep runs
  // from another working directory (run_cli's), and every case finds the file.
  const fs::path sub = scratch() / "base-folder";
  fs::create_directories(sub);
  fs::copy_file(kSource / "data/tyres/pac2002_commonroad.tir", sub / "tyre.tir");
  std::ofstream(sub / "base.toml") << "[tyre.front]\nmodel = \"magic_formula\"\n"
                                      "tir_file = \"tyre.tir\"\n[simulation]\nt_end_s = 2.0\n";
  const fs::path f =
      write("relative-tyre.toml",
            "base = \"base-folder/base.toml\"\n[grid]\n\"initial.speed_mps\" = [20.0, 25.0]\n");
  const fs::path out = scratch() / "relative-tyre";
  const Cli r = run_cli("sweep " + f.string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = lines(slurp(out / "results.csv"));
  ASSERT_EQ(rows.size(), 3u);
  for (std::size_t k = 1; k < rows.size(); ++k)
    EXPECT_NE(rows[k].find(",ok,"), std::string::npos) << rows[k];
}

TEST(Sweep, ATyreModelAndItsFileVaryTogetherFoundBesideTheSweepFile) {
  // tyre.front.model = "magic_formula" is not valid alone (it needs a file), but each case
  // of this grid names one: the sweep runs. Its .tir names are relative to the sweep
  // file's folder (run_cli runs elsewhere), and the cells show them as written.
  const fs::path sub = scratch() / "sweep-folder";
  fs::create_directories(sub);
  fs::copy_file(kSource / "data/tyres/pac2002_commonroad.tir", sub / "mine.tir",
                fs::copy_options::overwrite_existing);
  std::ofstream(sub / "together.toml")
      << "[scenario]\nsimulation.t_end_s = 2.0\n[grid]\n\"tyre.front.model\" = "
         "[\"magic_formula\"]\n\"tyre.front.tir_file\" = [\"mine.tir\", "
         "\"builtin:pac2002_commonroad.tir\"]\n";
  const fs::path out = scratch() / "together";
  const Cli r = run_cli("sweep " + (sub / "together.toml").string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = lines(slurp(out / "results.csv"));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1].rfind("0,magic_formula,mine.tir,", 0), 0u) << rows[1];
  EXPECT_EQ(rows[2].rfind("1,magic_formula,builtin:pac2002_commonroad.tir,", 0), 0u) << rows[2];
  // The same file by two names: the same run.
  const auto metrics = [](const std::string& row) { return row.substr(row.find(".tir,") + 5); };
  EXPECT_EQ(metrics(rows[1]), metrics(rows[2]));
  // Whatever the order of the values: the file's value is valid in a later case (the
  // brush case that has it fails, and is recorded as failed).
  std::ofstream(sub / "order.toml")
      << "[scenario]\nsimulation.t_end_s = 2.0\n[grid]\n\"tyre.front.model\" = [\"brush\", "
         "\"magic_formula\"]\n\"tyre.front.tir_file\" = [\"mine.tir\"]\n";
  const Cli o = run_cli("sweep " + (sub / "order.toml").string() + " --out " +
                        (scratch() / "order").string());
  ASSERT_EQ(o.code, 0) << o.err;
  const auto orows = lines(slurp(scratch() / "order" / "results.csv"));
  ASSERT_EQ(orows.size(), 3u);
  EXPECT_NE(orows[1].find(",failed,"), std::string::npos) << orows[1];
  EXPECT_NE(orows[1].find("a .tir file is read only by a magic_formula tyre"), std::string::npos)
      << orows[1];
  EXPECT_NE(orows[2].find(",ok,"), std::string::npos) << orows[2];
  // Nor does a long axis after them (64 speeds): the coupled axes are counted first.
  std::ofstream(sub / "long.toml")
      << "[scenario]\nsimulation.t_end_s = 0.2\n[grid]\n\"tyre.front.model\" = [\"brush\", "
         "\"magic_formula\"]\n\"tyre.front.tir_file\" = [\"mine.tir\"]\n\"initial.speed_mps\" = "
         "{ from = 15.0, to = 40.0, count = 64 }\n";
  const Cli l = run_cli("sweep " + (sub / "long.toml").string() + " --out " +
                        (scratch() / "long").string() + " --shard 1/128");
  EXPECT_EQ(l.code, 0) << l.err;
  // A missing file is named by its own axis, and looked for where the sweep file is.
  std::ofstream(sub / "missing.toml")
      << "[grid]\n\"tyre.front.model\" = [\"magic_formula\"]\n\"tyre.front.tir_file\" = "
         "[\"nosuch.tir\"]\n";
  const Cli m = run_cli("sweep " + (sub / "missing.toml").string() + " --out " +
                        (scratch() / "missing-tyre").string());
  EXPECT_EQ(m.code, 2);
  EXPECT_EQ(m.err, "blowout: error: " + (sub / "missing.toml").string() +
                       ":3:25: [grid] tyre.front.tir_file = \"nosuch.tir\": tyre.front.tir_file: " +
                       (sub / "nosuch.tir").lexically_normal().string() +
                       ": cannot read tyre property file: no such file\n");
  EXPECT_FALSE(fs::exists(scratch() / "missing-tyre"));
}

TEST(Sweep, ARunBoundBrokenWithTheBasesKeysIsNamedAtTheGridValue) {
  // The base's keys have no line left in the sweep's copies of it: the value that breaks
  // the bound is named instead (not "<input>").
  std::ofstream(scratch() / "long-base.toml")
      << "[simulation]\nt_end_s = 200000.0\noutput_interval_s = 1.0\n[controller]\ntype = "
         "\"none\"\nsample_time_s = 0.001\n";
  const fs::path f = write("long-base-sweep.toml",
                           "base = \"long-base.toml\"\n[grid]\n\"controller.type\" = [\"smc\"]\n");
  const Cli r = run_cli("sweep " + f.string() + " --out " + (scratch() / "long-base").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "blowout: error: " + f.string() +
                       ":3:21: [grid] controller.type = \"smc\": controller.sample_time_s = 0.001 "
                       "with simulation.t_end_s = 2e+05: 2e8 controller samples; at most 1e8 a run "
                       "(raise controller.sample_time_s or lower simulation.t_end_s)\n");
}

TEST(Sweep, AScenarioKeyNotValidWithTheBaseAlonePassesWhenACaseIsValid) {
  // Each [scenario] key below is refused with the base alone (its speed of 27.78 m/s, its
  // brush tyre, its open-loop driver, its 2.5 m lane) but valid in every case of its grid:
  // the sweep runs, every case ok.
  const std::string sweeps[] = {
      "[scenario]\nsimulation.t_end_s = 0.2\nroad.type = \"arc\"\nroad.radius_m = 300\n"
      "road.start_m = 7\n[grid]\n\"initial.speed_mps\" = [40, 50]\n",
      "[scenario]\nsimulation.t_end_s = 0.2\ntyre.front.tir_file = "
      "\"builtin:pac2002_commonroad.tir\"\n[grid]\n\"tyre.front.model\" = [\"magic_formula\"]\n",
      "[scenario]\nsimulation.t_end_s = 0.2\ndriver.reaction_time_s = 0.5\n[grid]\n"
      "\"driver.model\" = [\"path_follower\"]\n",
      "[scenario]\nsimulation.t_end_s = 0.2\nvehicle.width_m = 4\n[grid]\n"
      "\"road.lane_width_m\" = [5, 6]\n",
  };
  int n = 0;
  for (const std::string& text : sweeps) {
    const std::string name = "scenario-in-cases-" + std::to_string(n++);
    const fs::path f = write(name + ".toml", text), out = scratch() / name;
    const Cli r = run_cli("sweep " + f.string() + " --out " + out.string());
    ASSERT_EQ(r.code, 0) << text << r.err;
    const auto rows = lines(slurp(out / "results.csv"));
    ASSERT_GE(rows.size(), 2u) << text;
    for (std::size_t k = 1; k < rows.size(); ++k)
      EXPECT_NE(rows[k].find(",ok,"), std::string::npos) << text << rows[k];
  }
  // Valid in no case (30 m/s for 0.2 s is 6 m): the error of the base alone, at the
  // [scenario] key's line; nothing written.
  const fs::path f = write("scenario-in-no-case.toml",
                           "[scenario]\nsimulation.t_end_s = 0.2\nroad.type = \"arc\"\n"
                           "road.start_m = 7\n[grid]\n\"initial.speed_mps\" = [20, 30]\n");
  const fs::path out = scratch() / "scenario-in-no-case";
  const Cli r = run_cli("sweep " + f.string() + " --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "blowout: error: " + f.string() +
                       ":4:16: road.start_m: the transition ends at 7 m, beyond the 5.55556 m the "
                       "car can cover in this run (initial.speed_mps x simulation.t_end_s); "
                       "allowed: start_m + transition_m <= 5.55556 m\n");
  EXPECT_FALSE(fs::exists(out));
}

TEST(Sweep, AnErrorOfTheBasesKeysIsNamedAtTheSweepsValue) {
  // The curve's road (base file keys, no line left in the sweep's copies) is too long for
  // 5 m/s: named at the grid value or the draw that breaks it (not "<input>").
  const std::string base =
      "base = \"" + (kSource / "scenarios/manoeuvres/curve-400m.toml").string() + "\"\n";
  const std::string why =
      ": road.transition_m: the transition ends at 100 m, beyond the 75 m the car can cover in "
      "this run (initial.speed_mps x simulation.t_end_s); allowed: start_m + transition_m <= "
      "75 m\n";
  const fs::path g =
      write("curve-grid.toml", base + "[grid]\n\"initial.speed_mps\" = [5, 10, 20, 30]\n");
  const Cli rg = run_cli("sweep " + g.string() + " --out " + (scratch() / "curve-grid").string());
  EXPECT_EQ(rg.code, 2);
  EXPECT_EQ(rg.err, "blowout: error: " + g.string() + ":3:23: [grid] initial.speed_mps = 5" + why);
  EXPECT_FALSE(fs::exists(scratch() / "curve-grid"));
  const fs::path d =
      write("curve-draw.toml", base +
                                   "[random]\nsamples = 2\n"
                                   "\"initial.speed_mps\" = { uniform = [5, 30] }\n");
  const Cli rd = run_cli("sweep " + d.string() + " --out " + (scratch() / "curve-draw").string());
  EXPECT_EQ(rd.code, 2);
  EXPECT_EQ(rd.err,
            "blowout: error: " + d.string() + ":4:23: [random] initial.speed_mps low end 5" + why);
  EXPECT_FALSE(fs::exists(scratch() / "curve-draw"));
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

TEST(Sweep, TheProgressLineShowsTheNameWithoutTerminalCodesAndWhole) {
  // An escape sequence in the name is shown as `blowout run` shows it (\u001b), and a long
  // name is not cut (with it the line's newline).
  const std::string long_name(300, 'x');
  for (const auto& [name, shown] :
       {std::pair<std::string, std::string>{"n\\u001b[2J\\u0007", "n\\u001b[2J\\u0007"},
        {long_name, long_name}}) {
    const fs::path f = write(
        "named.toml",
        "name = \"" + name + "\"\n[scenario]\nsimulation.t_end_s = 0.2\nblowout.onset_s = 0.1\n");
    const Cli r = run_cli("sweep " + f.string() + " --out " + (scratch() / "named").string());
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err.rfind("sweep " + shown + ": 1/1 cases (100%), ", 0), 0u) << r.err;
    EXPECT_EQ(r.err.find_first_of("\x1b\x07"), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
    EXPECT_EQ(r.err.back(), '\n');
    EXPECT_EQ(r.err.substr(r.err.size() - 6), " left\n");
    fs::remove_all(scratch() / "named");
  }
}

// The cells of a results.csv row (RFC 4180: a quoted cell may hold commas and quotes).
std::vector<std::string> csv_cells(const std::string& row) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (std::size_t i = 0; i < row.size(); ++i) {
    const char c = row[i];
    if (quoted && c == '"' && i + 1 < row.size() && row[i + 1] == '"')
      cells.back() += '"', ++i;
    else if (c == '"')
      quoted = !quoted;
    else if (c == ',' && !quoted)
      cells.emplace_back();
    else
      cells.back() += c;
  }
  return cells;
}

TEST(SweepWarnings, EachCaseHasItsWarningsInTheLastColumnAndOneLineCountsThem) {
  // rk4 at 4e-4 s is beyond its stability limit near the stop (7200 1/s: 3.87e-4 s); a
  // burst at 20 s is after the end (15 s). Case 1 has the scenario's warning, case 2 the
  // run's, case 3 both (the scenario's first), case 0 none.
  const fs::path f = write("warn.toml", R"(name = "warn"
[scenario]
numerics.method = "rk4"
[grid]
"numerics.fixed_step_s" = [1e-4, 4e-4]
"blowout.onset_s" = [1.0, 20.0]
)");
  const fs::path out = scratch() / "warn";
  const Cli r = run_cli("sweep " + f.string() + " --out " + out.string() + " -j 2");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = lines(slurp(out / "results.csv"));
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(csv_cells(rows[0]).back(), "warnings");
  const std::string late =
      "blowout.onset_s = 20 s is at or after simulation.t_end_s = 15 s: the tyre does not "
      "burst in the run";
  const std::string rk4 =
      "numerics.fixed_step_s = 0.0004 s is beyond rk4's stability limit: the stiffest wheel "
      "spin or actuator reached a decay rate of 7200 1/s, for which rk4 is stable only with "
      "steps up to 2.785 / rate = 0.000387 s; the results may be inaccurate (use "
      "numerics.fixed_step_s <= 0.000387 or an adaptive numerics.method)";
  const std::string expected[] = {"", late, rk4, late + " | " + rk4};
  for (int k = 0; k < 4; ++k) {
    const auto cells = csv_cells(rows[k + 1]);
    ASSERT_EQ(cells.size(), csv_cells(rows[0]).size()) << rows[k + 1];
    EXPECT_EQ(cells[cells.size() - 3], "ok") << rows[k + 1];  // a warned case is still ok
    EXPECT_EQ(cells.back(), expected[k]) << "case " << k;
  }
  // One line on standard error, after the progress: how many, which, the first warning.
  const auto err = lines(r.err);
  ASSERT_FALSE(err.empty());
  EXPECT_EQ(err.back(),
            "blowout: warning: sweep warn: 3 of the 4 cases run warned (cases 1, 2, "
            "3); case 1: " +
                late + "; each case's warnings are in the warnings column of " +
                (out / "results.csv").string())
      << r.err;
  // With --save-timeseries, each case's summary.json lists the same warnings.
  const fs::path saved = scratch() / "warn-saved";
  const Cli rs =
      run_cli("sweep " + f.string() + " --out " + saved.string() + " -j 2 --save-timeseries");
  ASSERT_EQ(rs.code, 0) << rs.err;
  for (int k = 0; k < 4; ++k) {
    const auto j =
        nlohmann::json::parse(slurp(saved / "cases" / std::to_string(k) / "summary.json"));
    std::string joined;
    for (const auto& w : j.value("warnings", nlohmann::json::array()))
      joined += (joined.empty() ? "" : " | ") + w.get<std::string>();
    EXPECT_EQ(joined, expected[k]) << "case " << k;
  }
  // Shards carry the column and merge into the same file.
  const std::string dirs = run_shards(f, 2, "warn-shard");
  const Cli m = run_cli("merge --out " + (scratch() / "warn-merged").string() + dirs);
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(slurp(scratch() / "warn-merged" / "results.csv"), slurp(out / "results.csv"));
}

TEST(SweepWarnings, ManyWarnedCasesGiveOneLineNamingTheFirstFive) {
  const fs::path f = write("late.toml", R"(name = "late"
[scenario]
simulation.t_end_s = 0.2
[grid]
"initial.speed_mps" = { from = 20.0, to = 26.0, count = 7 }
)");
  const fs::path out = scratch() / "late";
  const Cli r = run_cli("sweep " + f.string() + " --out " + out.string() + " -j 2");
  ASSERT_EQ(r.code, 0) << r.err;
  std::size_t warned_lines = 0;
  for (const auto& l : lines(r.err)) warned_lines += l.rfind("blowout: warning: ", 0) == 0;
  EXPECT_EQ(warned_lines, 1u) << r.err;
  EXPECT_NE(r.err.find("blowout: warning: sweep late: 7 of the 7 cases run warned (cases 0, 1, "
                       "2, 3, 4, ...); case 0: blowout.onset_s = 1 s is at or after "
                       "simulation.t_end_s = 0.2 s: the tyre does not burst in the run; "),
            std::string::npos)
      << r.err;
  // Resumed with nothing left to run: no case run, none warned.
  const Cli again = run_cli("sweep " + f.string() + " --out " + out.string() + " --resume");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(again.err.find("warning"), std::string::npos) << again.err;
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
  if (const std::size_t p = expected.find("DIR/"); p != std::string::npos)
    expected = expected.substr(0, p) + (f.parent_path() / "").string() + expected.substr(p + 4);
  EXPECT_EQ(r.err, expected);
  EXPECT_FALSE(fs::exists(out)) << "output left behind";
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
        // A base that cannot be read is named at the sweep file's line.
        BadSweep{"base_missing", "base = \"no-such-base.toml\"\n", "",
                 "FILE:1:8: base: DIR/no-such-base.toml: cannot read scenario file: no such file"},
        BadSweep{"base_dir", "base = \".\"\n", "",
                 "FILE:1:8: base: DIR/.: cannot read scenario file: it is a directory"},
        BadSweep{"samples", "[random]\nsamples = 0\n", "",
                 "FILE:2:11: [random] samples: expected a whole number >= 1, got 0"},
        BadSweep{"samples_fraction", "[random]\nsamples = 2.5\n", "",
                 "FILE:2:11: [random] samples: expected a whole number >= 1, got 2.5"},
        BadSweep{"seed_fraction", "[random]\nseed = -3.5\n", "",
                 "FILE:2:8: [random] seed: expected a whole number, got -3.5"},
        BadSweep{"seed_beyond_64_bits", "[random]\nseed = 1e19\n", "",
                 "FILE:2:8: [random] seed: expected a whole number, got 1e+19"},
        BadSweep{"count_fraction",
                 "[grid]\n\"initial.speed_mps\" = { from = 10.0, to = 20.0, count = 2.5 }\n", "",
                 "FILE:2:57: [grid] \"initial.speed_mps\" count: expected a whole number >= 1, "
                 "got 2.5"},
        BadSweep{"shard_syntax", "", "--shard 3",
                 "--shard '3': expected I/N with 1 <= I <= N, e.g. --shard 2/8"},
        BadSweep{"shard_range", "", "--shard 4/3",
                 "--shard '4/3': expected I/N with 1 <= I <= N, e.g. --shard 2/8"}),
    [](const auto& info) { return info.param.name; });

// A key quoted once and dotted once (or under [grid.initial]) is one key given twice: TOML
// sees two keys, and the second spelling silently won (or made a second column).
INSTANTIATE_TEST_SUITE_P(
    Twice, SweepBadInput,
    ::testing::Values(
        BadSweep{"grid_twice",
                 "[grid]\n\"initial.speed_mps\" = [20.0]\ninitial.speed_mps = [25.0]\n", "",
                 "FILE:3:21: [grid] \"initial.speed_mps\": already given on line 2 (quoted or "
                 "not, it is the same key); each key may be given once"},
        BadSweep{"grid_table_twice",
                 "[grid]\n\"initial.speed_mps\" = [20.0]\n[grid.initial]\nspeed_mps = [25.0]\n", "",
                 "FILE:4:13: [grid] \"initial.speed_mps\": already given on line 2 (quoted or "
                 "not, it is the same key); each key may be given once"},
        BadSweep{"scenario_twice",
                 "[scenario]\n\"initial.speed_mps\" = 20.0\ninitial.speed_mps = 25.0\n", "",
                 "FILE:3:21: [scenario] \"initial.speed_mps\": already given on line 2 (quoted "
                 "or not, it is the same key); each key may be given once"},
        BadSweep{"random_twice",
                 "[random]\nsamples = 2\ninitial.speed_mps = { uniform = [20.0, 25.0] }\n"
                 "\"initial.speed_mps\" = { uniform = [20.0, 30.0] }\n",
                 "",
                 "FILE:4:23: [random] \"initial.speed_mps\": already given on line 3 (quoted or "
                 "not, it is the same key); each key may be given once"}),
    [](const auto& info) { return info.param.name; });

// ---- merge: shards damaged by hand ----

// A sweep of 4 cases run as 2 shards; the first shard's sweep.json or its results.csv's
// second row (line 3, case 2) edited. The message names the file (JSON, CSV: the first
// shard's sweep.json and results.csv) and, for a row, its line; nothing is merged.
struct BadShard {
  std::string name;
  std::function<void(nlohmann::ordered_json&)> manifest;
  std::function<std::string(std::string)> row;
  std::string message;
};

void PrintTo(const BadShard& b, std::ostream* os) {
  *os << b.name;
}

class MergeBadShard : public ::testing::TestWithParam<BadShard> {};

TEST_P(MergeBadShard, ClearErrorExitTwoNothingMerged) {
  const BadShard& b = GetParam();
  const fs::path f = write("four.toml",
                           "[scenario]\nsimulation.t_end_s = 0.2\n[grid]\n"
                           "\"initial.speed_mps\" = [20.0, 25.0, 30.0, 35.0]\n");
  const fs::path one = scratch() / "one", two = scratch() / "two", out = scratch() / "merged";
  ASSERT_EQ(run_cli("sweep " + f.string() + " --out " + one.string() + " --shard 1/2").code, 0);
  ASSERT_EQ(run_cli("sweep " + f.string() + " --out " + two.string() + " --shard 2/2").code, 0);
  if (b.manifest) {
    auto j = nlohmann::ordered_json::parse(slurp(one / "sweep.json"));
    b.manifest(j);
    std::ofstream(one / "sweep.json") << j.dump(2);
  }
  if (b.row) {
    auto rows = lines(slurp(one / "results.csv"));
    ASSERT_EQ(rows.size(), 3u);
    rows[2] = b.row(rows[2]);
    std::ofstream csv(one / "results.csv");
    for (const auto& r : rows) csv << r << "\n";
  }
  const Cli r = run_cli("merge --out " + out.string() + " " + one.string() + " " + two.string());
  EXPECT_EQ(r.code, 2);
  std::string expected = "blowout: error: " + b.message + "\n";
  for (const auto& [mark, path] : {std::pair{std::string("JSON"), one / "sweep.json"},
                                   std::pair{std::string("CSV"), one / "results.csv"}})
    for (std::size_t p; (p = expected.find(mark)) != std::string::npos;)
      expected.replace(p, mark.size(), path.string());
  EXPECT_EQ(r.err, expected);
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(fs::exists(out)) << "output left behind";
}

const std::string kDoNotEdit = " (the file is written by blowout sweep; do not edit it)";

INSTANTIATE_TEST_SUITE_P(
    Manifest, MergeBadShard,
    ::testing::Values(
        BadShard{"shard_word", [](auto& j) { j["shard"] = "2/x"; }, nullptr,
                 "JSON: \"shard\": expected I/N with 1 <= I <= N, got \"2/x\"" + kDoNotEdit},
        BadShard{"shard_zero", [](auto& j) { j["shard"] = "0/2"; }, nullptr,
                 "JSON: \"shard\": expected I/N with 1 <= I <= N, got \"0/2\"" + kDoNotEdit},
        BadShard{"shard_over", [](auto& j) { j["shard"] = "3/2"; }, nullptr,
                 "JSON: \"shard\": expected I/N with 1 <= I <= N, got \"3/2\"" + kDoNotEdit},
        BadShard{"columns_other",
                 [](auto& j) { j["columns"] = nlohmann::ordered_json::array({"blowout.onset_s"}); },
                 nullptr,
                 "JSON: \"columns\": [\"blowout.onset_s\"] do not match \"header\" "
                 "(case,initial.speed_mps,stop_time_s,stopped,speed_end_mps,x_end_m,y_end_m,psi_"
                 "end...)" +
                     kDoNotEdit},
        BadShard{
            "columns_more",
            [](auto& j) {
              j["columns"] = nlohmann::ordered_json::array({"initial.speed_mps", "stop_time_s"});
            },
            nullptr,
            "JSON: \"columns\": [\"initial.speed_mps\",\"stop_time_s\"] do not match "
            "\"header\" (case,initial.speed_mps,stop_time_s,stopped,speed_end_mps,x_end_m,"
            "y_end_m,psi_end...)" +
                kDoNotEdit},
        BadShard{"columns_type", [](auto& j) { j["columns"] = "initial.speed_mps"; }, nullptr,
                 "JSON: \"columns\": expected an array of strings, got \"initial.speed_mps\"" +
                     kDoNotEdit},
        BadShard{"columns_none", [](auto& j) { j.erase("columns"); }, nullptr,
                 "JSON: \"columns\": expected an array of strings, got nothing" + kDoNotEdit},
        BadShard{"header_tail",
                 [](auto& j) { j["header"] = "case,initial.speed_mps,stop_time_s,error"; }, nullptr,
                 "JSON: \"header\": expected case, the varied keys, the metrics, status, "
                 "error and warnings, got 'case,initial.speed_mps,stop_time_s,error'" +
                     kDoNotEdit}),
    [](const auto& info) { return info.param.name; });

// A row with field i replaced (the rows of this sweep hold no quoted cells).
std::function<std::string(std::string)> with_field(std::size_t i, std::string value) {
  return [i, value](std::string r) {
    std::size_t b = 0;
    for (std::size_t f = 0; f < i; ++f) b = r.find(',', b) + 1;
    return r.replace(b, r.find(',', b) - b, value);
  };
}

// Rows written by blowout sweep are "2,30,0.2,false,30,...,0,,none,ok,,WARNING": fields 0
// case, 2 stop_time_s, 3 stopped, 11 lane_exit_time_s, 20 detected_wheel, 21 status, 22
// error, 23 warnings (the burst at 1 s is after the end, 0.2 s).
INSTANTIATE_TEST_SUITE_P(
    Rows, MergeBadShard,
    ::testing::Values(
        BadShard{"case_word", nullptr, with_field(0, "abc"),
                 "CSV:3: case 'abc': expected an integer >= 0" + kDoNotEdit},
        BadShard{"case_negative", nullptr, with_field(0, "-1"),
                 "CSV:3: case '-1': expected an integer >= 0" + kDoNotEdit},
        BadShard{"case_exponent", nullptr, with_field(0, "1e0"),
                 "CSV:3: case '1e0': expected an integer >= 0" + kDoNotEdit},
        BadShard{"extra_field", nullptr, [](std::string r) { return r + ",x"; },
                 "CSV:3: 25 fields, expected 24 as in the header" + kDoNotEdit},
        BadShard{"missing_field", nullptr, [](std::string r) { return r.substr(0, r.rfind(',')); },
                 "CSV:3: 23 fields, expected 24 as in the header" + kDoNotEdit},
        BadShard{"status", nullptr, with_field(21, "done"),
                 "CSV:3: status 'done': expected ok or failed" + kDoNotEdit},
        BadShard{"metric_nan", nullptr, with_field(2, "nan"),
                 "CSV:3: stop_time_s 'nan': expected a finite number" + kDoNotEdit},
        BadShard{"metric_empty", nullptr, with_field(2, ""),
                 "CSV:3: stop_time_s '': expected a finite number" + kDoNotEdit},
        BadShard{"lane_exit_inf", nullptr, with_field(11, "inf"),
                 "CSV:3: lane_exit_time_s 'inf': expected a finite number or nothing" + kDoNotEdit},
        BadShard{"flag", nullptr, with_field(3, "yes"),
                 "CSV:3: stopped 'yes': expected true or false" + kDoNotEdit},
        BadShard{"wheel", nullptr, with_field(20, "XX"),
                 "CSV:3: detected_wheel 'XX': expected FL, FR, RL, RR or none" + kDoNotEdit},
        BadShard{"failed_with_metrics", nullptr, with_field(21, "failed"),
                 "CSV:3: stop_time_s '0.2': expected nothing, the case failed" + kDoNotEdit}),
    [](const auto& info) { return info.param.name; });

TEST(MergeRows, ADamagedRowIsNamedByItsLineAfterCellsWithNewlinesAndRefusedByResume) {
  const fs::path f = write("lines.toml", R"([scenario]
simulation.t_end_s = 0.2
blowout.onset_s = 0.1
[grid]
"description" = ["two\nlines", "plain"]
)");
  const fs::path out = scratch() / "lines";
  ASSERT_EQ(run_cli("sweep " + f.string() + " --out " + out.string()).code, 0);
  // Case 0's row takes lines 2 and 3; case 1's is line 4.
  std::string csv = slurp(out / "results.csv");
  const std::size_t at = csv.find(",ok,,\n", csv.find("\n1,plain,"));
  ASSERT_NE(at, std::string::npos) << csv;
  csv.replace(at, 4, ",done,");
  std::ofstream(out / "results.csv") << csv;
  const std::string msg = "blowout: error: " + (out / "results.csv").string() +
                          ":4: status 'done': expected ok or failed" + kDoNotEdit + "\n";
  const Cli m = run_cli("merge --out " + (scratch() / "m").string() + " " + out.string());
  EXPECT_EQ(m.code, 2);
  EXPECT_EQ(m.err, msg);
  EXPECT_FALSE(fs::exists(scratch() / "m"));
  const Cli r = run_cli("sweep " + f.string() + " --out " + out.string() + " --resume");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, msg);
  EXPECT_EQ(slurp(out / "results.csv"), csv);  // left as it was
}

// ---- Sweep case order, cell text, round trips, bounds (the io hardening) ----

TEST(SweepOrder, GridKeysVaryInFileOrderTheLastFastest) {
  // Written out of alphabetical order: the file order decides columns and case numbers.
  const fs::path f = write("order.toml", R"([scenario]
simulation.t_end_s = 0.5
[grid]
"initial.speed_mps" = [20.0, 30.0]
"controller.type" = ["none", "smc", "pid"]
[random]
seed = 1
samples = 2
"tyre.rear.friction" = { uniform = [0.8, 1.0] }
"blowout.onset_s" = { uniform = [0.1, 0.4] }
)");
  const fs::path out = scratch() / "order";
  const Cli r = run_cli("sweep " + f.string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = lines(slurp(out / "results.csv"));
  ASSERT_EQ(rows.size(), 13u);
  EXPECT_EQ(rows[0].rfind("case,initial.speed_mps,controller.type,tyre.rear.friction,"
                          "blowout.onset_s,stop_time_s,",
                          0),
            0u)
      << rows[0];
  const char* expected[] = {"0,20,none,", "1,20,none,", "2,20,smc,",  "3,20,smc,",
                            "4,20,pid,",  "5,20,pid,",  "6,30,none,", "7,30,none,",
                            "8,30,smc,",  "9,30,smc,",  "10,30,pid,", "11,30,pid,"};
  for (std::size_t k = 0; k < 12; ++k)
    EXPECT_EQ(rows[k + 1].rfind(expected[k], 0), 0u) << rows[k + 1];
}

TEST(SweepOrder, RangeValuesAreTheShortestDecimalsAndReadBackAsRun) {
  // 0.1 + 0.6 * 5 / 6 is 0.6000000000000001 in binary arithmetic; the range holds 0.6.
  const fs::path f = write("range.toml", R"([scenario]
simulation.t_end_s = 0.2
[grid]
"tyre.front.friction" = { from = 0.1, to = 0.7, count = 7 }
)");
  const fs::path out = scratch() / "range";
  ASSERT_EQ(run_cli("sweep " + f.string() + " --out " + out.string() + " --save-timeseries").code,
            0);
  const auto rows = lines(slurp(out / "results.csv"));
  ASSERT_EQ(rows.size(), 8u);
  const char* values[] = {"0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7"};
  for (int k = 0; k < 7; ++k) {
    EXPECT_EQ(rows[k + 1].rfind(std::to_string(k) + "," + values[k] + ",", 0), 0u) << rows[k + 1];
    // The case ran with that very number.
    EXPECT_NE(slurp(out / "cases" / std::to_string(k) / "scenario.resolved.toml")
                  .find("friction = " + std::string(values[k]) + "  #"),
              std::string::npos)
        << k;
  }
}

TEST(SweepOrder, ARangeNearTheLargestDoublesHasFiniteValues) {
  // to - from overflows to infinity; the values are still -1e308, 0 and 1e308.
  const fs::path f = write("huge.toml", R"([scenario]
simulation.t_end_s = 0.05
[grid]
"driver.steer.angle_rad" = { from = -1e308, to = 1e308, count = 3 }
)");
  const fs::path out = scratch() / "huge";
  const Cli r = run_cli("sweep " + f.string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = lines(slurp(out / "results.csv"));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[1].rfind("0,-1e+308,", 0), 0u) << rows[1];
  EXPECT_EQ(rows[2].rfind("1,0,", 0), 0u) << rows[2];
  EXPECT_EQ(rows[3].rfind("2,1e+308,", 0), 0u) << rows[3];
}

TEST(SweepRoundTrip, StringCellsWithNewlinesSurviveResumeAndMerge) {
  const fs::path f = write("strings.toml", R"([scenario]
simulation.t_end_s = 0.2
[grid]
"description" = ["two\nlines", "comma, \"quotes\"", "plain"]
"initial.speed_mps" = [20.0, 25.0]
)");
  const fs::path whole = scratch() / "whole";
  ASSERT_EQ(run_cli("sweep " + f.string() + " --out " + whole.string()).code, 0);
  const std::string expected = slurp(whole / "results.csv");
  EXPECT_NE(expected.find("\n0,\"two\nlines\",20,"), std::string::npos) << expected;
  EXPECT_NE(expected.find("\n2,\"comma, \"\"quotes\"\"\",20,"), std::string::npos) << expected;
  // Shards merged: the same file.
  const std::string dirs = run_shards(f, 3, "part");
  ASSERT_FALSE(testing::Test::HasFailure());
  const Cli m = run_cli("merge --out " + (scratch() / "merged").string() + dirs);
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(m.out, "6 cases merged into " + (scratch() / "merged" / "results.csv").string() + "\n");
  EXPECT_EQ(slurp(scratch() / "merged" / "results.csv"), expected);
  // Cut inside the quoted newline of the first row (as a kill would): resume redoes it.
  const fs::path cut = scratch() / "cut";
  fs::create_directories(cut);
  fs::copy_file(whole / "sweep.json", cut / "sweep.json");
  const std::size_t at = expected.find("two\n") + 4;
  std::ofstream(cut / "results.csv") << expected.substr(0, at);
  const Cli r = run_cli("sweep " + f.string() + " --out " + cut.string() + " --resume");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out,
            "6 cases of 6: 6 ok, 0 failed; results in " + (cut / "results.csv").string() + "\n");
  EXPECT_EQ(slurp(cut / "results.csv"), expected);
}

TEST(SweepRoundTrip, ResumeAfterRowsOutOfOrderSortsTheFile) {
  // Rows of two sessions: the second resumed the cases the first had not done.
  const fs::path f = write("two.toml", kSmall), whole = scratch() / "whole";
  ASSERT_EQ(run_cli("sweep " + f.string() + " --out " + whole.string()).code, 0);
  const std::string expected = slurp(whole / "results.csv");
  auto rows = lines(expected);
  const fs::path part = scratch() / "part";
  fs::create_directories(part);
  fs::copy_file(whole / "sweep.json", part / "sweep.json");
  std::ofstream out(part / "results.csv");
  out << rows[0] << "\n";
  for (std::size_t k = 1; k < rows.size(); k += 3) out << rows[k] << "\n";  // 0, 3, 6, ...
  out.close();
  const Cli r = run_cli("sweep " + f.string() + " --out " + part.string() + " --resume");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "24 cases of 24: 16 ok, 0 failed, 8 done before; results in " +
                       (part / "results.csv").string() + "\n");
  EXPECT_EQ(slurp(part / "results.csv"), expected);
}

INSTANTIATE_TEST_SUITE_P(
    Bounds, SweepBadInput,
    ::testing::Values(
        BadSweep{"grid_overflow",
                 "[grid]\n\"initial.speed_mps\" = { from = 10.0, to = 20.0, count = 65536 }\n"
                 "\"blowout.onset_s\" = { from = 0.5, to = 2.0, count = 65536 }\n"
                 "\"tyre.front.friction\" = { from = 0.5, to = 1.0, count = 65536 }\n"
                 "\"tyre.rear.friction\" = { from = 0.5, to = 1.0, count = 65536 }\n",
                 "",
                 "FILE: too many cases: 65536 x 65536 x 65536 x 65536 x 1 (samples) is more "
                 "than 1000000000, the most a sweep may have"},
        BadSweep{"samples_overflow",
                 "[random]\nsamples = 4611686018427387904\n\"blowout.onset_s\" = { uniform = "
                 "[0.5, 1.5] }\n",
                 "",
                 "FILE: too many cases: 4611686018427387904 (samples) is more than 1000000000, "
                 "the most a sweep may have"},
        BadSweep{"just_over",
                 "[grid]\n\"initial.speed_mps\" = { from = 10.0, to = 20.0, count = 1000 }\n"
                 "[random]\nsamples = 1000001\n\"blowout.onset_s\" = { uniform = [0.5, 1.5] }\n",
                 "",
                 "FILE: too many cases: 1000 x 1000001 (samples) is more than 1000000000, the "
                 "most a sweep may have"},
        BadSweep{"range_count",
                 "[grid]\n\"initial.speed_mps\" = { from = 10.0, to = 20.0, count = 10000001 }\n",
                 "",
                 "FILE:2:57: [grid] \"initial.speed_mps\": count 10000001 too large (at most "
                 "10000000)"},
        BadSweep{"uniform_high_end",
                 "[random]\nsamples = 200\n\"controller.slip_limit\" = { uniform = [0.5, 3.0] }\n",
                 "",
                 "FILE:3:27: [random] controller.slip_limit high end 3: controller.slip_limit: "
                 "must be in [0, 1) (-), got 3"},
        BadSweep{"uniform_low_end",
                 "[random]\nsamples = 2\n\"tyre.front.friction\" = { uniform = [-1.0, 1.0] }\n", "",
                 "FILE:3:25: [random] tyre.front.friction low end -1: tyre.front.friction: must "
                 "be > 0 (-), got -1"},
        // A draw over a count gives fractions: refused, not 200 failed cases.
        BadSweep{"uniform_whole",
                 "[random]\nsamples = 2\n\"controller.detect_samples\" = { uniform = [1, 5] }\n",
                 "",
                 "FILE:3:31: [random] \"controller.detect_samples\": takes whole numbers only (a "
                 "whole number in [1, 1000]), and a uniform draw gives fractions; draws are "
                 "allowed over keys that take any number in a range (vary this one in [grid], "
                 "e.g. [1, 2, 3])"},
        BadSweep{"normal_whole",
                 "[random]\nsamples = 2\ncontroller.detect_samples = { normal = [4, 1] }\n", "",
                 "FILE:3:29: [random] \"controller.detect_samples\": takes whole numbers only (a "
                 "whole number in [1, 1000]), and a normal draw gives fractions; draws are "
                 "allowed over keys that take any number in a range (vary this one in [grid], "
                 "e.g. [1, 2, 3])"},
        BadSweep{"grid_interval", "[grid]\n\"simulation.output_interval_s\" = [0.01, 5e-10]\n", "",
                 "FILE:2:34: [grid] simulation.output_interval_s = 5e-10: "
                 "simulation.output_interval_s: must be >= 1e-06 (s), got 5e-10"},
        BadSweep{"grid_rk4_steps",
                 "[scenario]\nnumerics.method = \"rk4\"\n[grid]\n\"numerics.fixed_step_s\" = "
                 "[1e-4, 1e-12]\n",
                 "",
                 "FILE:4:27: [grid] numerics.fixed_step_s = 1e-12: numerics.fixed_step_s = "
                 "1e-12 with simulation.t_end_s = 15: 1.5e13 rk4 steps; at most 1e8 a run (raise "
                 "numerics.fixed_step_s or lower simulation.t_end_s)"},
        BadSweep{"base_rows", "[scenario]\nsimulation.t_end_s = 1e6\n", "",
                 "FILE: the base scenario: simulation.output_interval_s = 0.01 with "
                 "simulation.t_end_s = 1e+06: 1e8 output rows; at most 1e7 a run (raise "
                 "simulation.output_interval_s or lower simulation.t_end_s)"},
        BadSweep{"jobs_negative", "", "--jobs -1",
                 "--jobs: must be between 1 and 256 (0: all cores), got -1"},
        BadSweep{"jobs_too_many", "", "--jobs 1000",
                 "--jobs: must be between 1 and 256 (0: all cores), got 1000"},
        BadSweep{"shard_empty", "", "--shard ''",
                 "--shard '': expected I/N with 1 <= I <= N, e.g. --shard 2/8"},
        BadSweep{"base_empty", "base = \"\"\n", "",
                 "FILE:1:8: base: empty path; give a scenario file"}),
    [](const auto& info) { return info.param.name; });

TEST(SweepArguments, MissingOrEmptyArgumentsAreNamedWithTheUsage) {
  const std::string usage =
      "; usage: blowout sweep SWEEP.toml --out DIR [--jobs N] [--shard I/N] [--resume] "
      "[--save-timeseries]\n";
  const fs::path f = write("ok.toml", "");
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"sweep", "sweep: missing the sweep file" + usage},
      {"sweep " + f.string(), "sweep: missing --out DIR" + usage},
      {"sweep '' --out x", "sweep file: empty path\n"},
      {"sweep " + f.string() + " --out ''", "--out: empty path\n"},
      {"merge x", "merge: missing --out DIR; usage: blowout merge --out DIR SHARD_DIR...\n"},
      {"merge --out x",
       "merge: missing the shard directories; usage: blowout merge --out DIR SHARD_DIR...\n"},
      {"merge --out '' x", "--out: empty path\n"},
      {"merge --out x ''", "shard directory: empty path\n"},
  };
  for (const Case& c : cases) {
    const Cli r = run_cli(c.args);
    EXPECT_EQ(r.code, 2) << c.args;
    EXPECT_EQ(r.err, "blowout: error: " + c.message) << c.args;
    EXPECT_FALSE(fs::exists("x")) << c.args;
  }
}
