// Outputs under failure, through the real binary: a full disk, a name taken by a
// directory, threads that cannot start, signals, damaged sweep directories. Each failure
// is one line naming the file, exit code 2, and nothing half-written left behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "blowout/limits.hpp"
#include "blowout/output.hpp"
#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"
#include "blowout/version.hpp"
#include "cli_helpers.hpp"

using namespace blowout::testing;

namespace {

// Every entry under dir, relative, sorted ("a", "a/b", ...).
std::set<std::string> tree(const fs::path& dir) {
  std::set<std::string> s;
  if (!fs::exists(dir)) return s;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    s.insert(fs::relative(e.path(), dir).string());
  return s;
}

// A small tmpfs: a disk that fills up. Needs root (mount); the tests that use one are
// skipped otherwise.
class SmallDisk {
 public:
  explicit SmallDisk(const std::string& size) : dir_(scratch() / "disk") {
    fs::create_directories(dir_);
    mounted_ =
        ::geteuid() == 0 &&
        std::system(("mount -t tmpfs -o size=" + size + " tmpfs " + dir_.string() + " 2>/dev/null")
                        .c_str()) == 0;
  }
  ~SmallDisk() {
    if (mounted_) std::system(("umount " + dir_.string()).c_str());
  }
  bool mounted() const { return mounted_; }
  const fs::path& dir() const { return dir_; }
  void grow(const std::string& size) {
    ASSERT_EQ(std::system(("mount -o remount,size=" + size + " " + dir_.string()).c_str()), 0);
  }

 private:
  fs::path dir_;
  bool mounted_ = false;
};

// 20 short cases (1 s each).
const std::string kShort = R"([scenario]
simulation.t_end_s = 1.0
[random]
samples = 20
seed = 5
"blowout.onset_s" = { uniform = [0.1, 0.9] }
)";

}  // namespace

TEST(OutputFailure, RunIntoADirectoryWhoseFileNameIsTakenLeavesNothing) {
  const fs::path out = scratch() / "t";
  fs::create_directories(out / "timeseries.csv");
  const Cli r = run_cli("run -q --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "blowout: error: " + (out / "timeseries.csv").string() +
                       ": cannot write output file: a directory has its name\n");
  EXPECT_EQ(tree(out), std::set<std::string>{"timeseries.csv"});  // nothing added
}

TEST(OutputFailure, RunReplacesThePreviousRunsFilesAndKeepsOthers) {
  const fs::path out = scratch() / "again";
  ASSERT_EQ(run_cli("run -q --out " + out.string()).code, 0);
  std::ofstream(out / "notes.txt") << "mine";
  const std::string before = slurp(out / "summary.json");
  ASSERT_EQ(run_cli("run -q --set initial.speed_mps=20 --out " + out.string()).code, 0);
  EXPECT_EQ(tree(out), (std::set<std::string>{"notes.txt", "road.csv", "scenario.resolved.toml",
                                              "summary.json", "timeseries.csv"}));
  std::set<std::string> listed{"notes.txt"};  // the list the reproduction checks up front
  for (const char* f : blowout::kRunOutputFiles) listed.insert(f);
  EXPECT_EQ(tree(out), listed);
  EXPECT_NE(slurp(out / "summary.json"), before);
  EXPECT_EQ(slurp(out / "notes.txt"), "mine");
}

// Every file under dir with its contents.
std::map<std::string, std::string> contents(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) m[fs::relative(e.path(), dir).string()] = slurp(e.path());
  return m;
}

TEST(OutputFailure, AReproductionWhoseFiguresFailLeavesTheDirectoryAsItWas) {
  const fs::path out = scratch() / "repro-staged";
  const std::string only = "reproduce --only fl-brake-smc --out " + out.string();
  ASSERT_EQ(run_cli(only + " --no-plots").code, 0);
  std::ofstream(out / "notes.txt") << "mine";
  const auto before = contents(out);
  // A plotting script that writes a file, then fails.
  const fs::path script = scratch() / "failing_plot.py";
  std::ofstream(script) << "import sys\nopen(sys.argv[1] + '/partial.txt', 'w').write('x')\n"
                           "sys.exit(3)\n";
  const Cli r = run_cli("reproduce --only fl-brake-none --out " + out.string() +
                        " --python /usr/bin/python3 --plot-script " + script.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("blowout: error: the figures could not be drawn: " + script.string() +
                       " failed on " + out.string() +
                       " (its error output is above); nothing was written\n"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(contents(out), before);  // no case, table or partial figure added or replaced
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(e.path().filename().string().find("repro-staged.blowout-tmp"), std::string::npos);
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".blowout-tmp"), std::string::npos);

  // A second reproduction into the same directory adds its case beside the first and
  // replaces the tables; other files stay.
  ASSERT_EQ(run_cli("reproduce --only fl-brake-none --out " + out.string() + " --no-plots").code,
            0);
  EXPECT_TRUE(fs::exists(out / "cases" / "fl-brake-smc" / "timeseries.csv"));
  EXPECT_TRUE(fs::exists(out / "cases" / "fl-brake-none" / "timeseries.csv"));
  EXPECT_EQ(slurp(out / "notes.txt"), "mine");
  EXPECT_NE(slurp(out / "summary.md"), before.at("summary.md"));
  EXPECT_NE(slurp(out / "summary.md").find("fl-brake-none"), std::string::npos);
}

// A move that fails partway through the commit (here: over a file that another file is
// mounted on, EBUSY) takes back the files moved before it.
TEST(OutputFailure, ACommitThatFailsMidwayPutsBackWhatItReplaced) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root (mount --bind)";
  const fs::path out = scratch() / "midway";
  ASSERT_EQ(run_cli("run -q --out " + out.string()).code, 0);
  const auto before = contents(out);
  // timeseries.csv is the last of the four files moved (they move in name order).
  const fs::path cover = scratch() / "cover.csv";
  std::ofstream(cover) << "x";
  const std::string ts = (out / "timeseries.csv").string();
  if (std::system(("mount --bind " + cover.string() + " " + ts + " 2>/dev/null").c_str()) != 0)
    GTEST_SKIP() << "mount --bind not allowed here";
  const Cli r = run_cli("run -q --set initial.speed_mps=20 --out " + out.string());
  ASSERT_EQ(std::system(("umount " + ts).c_str()), 0);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "blowout: error: " + ts +
                       ": cannot write output file: Device or resource busy; the files replaced "
                       "before it were put back\n");
  EXPECT_EQ(contents(out), before);  // road.csv, scenario.resolved.toml, summary.json too
}

// A subdirectory of the target that is a link to a directory is written through.
TEST(OutputFailure, ALinkToADirectoryInTheTargetIsWrittenThrough) {
  const fs::path out = scratch() / "linked", elsewhere = scratch() / "elsewhere" / "cases";
  fs::create_directories(out);
  fs::create_directories(elsewhere);
  fs::create_directory_symlink(elsewhere, out / "cases");
  const Cli r = run_cli("reproduce --only fl-brake-smc --no-plots --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(out / "cases"));
  EXPECT_TRUE(fs::exists(elsewhere / "fl-brake-smc" / "timeseries.csv"));
}

TEST(OutputFailure, ADirectoryNameTakenByAFileStopsTheCommitBeforeAnythingMoves) {
  const fs::path out = scratch() / "repro-taken";
  fs::create_directories(out);
  std::ofstream(out / "cases") << "a file";
  const Cli r = run_cli("reproduce --only fl-brake-smc --no-plots --out " + out.string());
  EXPECT_EQ(r.code, 2);
  // Before any case runs (the commit would say the same after all of them).
  EXPECT_EQ(r.err, "blowout: error: " + (out / "cases").string() +
                       ": cannot write output directory: a file has its name\n");
  EXPECT_EQ(tree(out), std::set<std::string>{"cases"});  // no table moved in either
  EXPECT_EQ(slurp(out / "cases"), "a file");
}

// A process id that no process has now: a child that has exited and been reaped.
static pid_t dead_pid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  ::waitpid(pid, nullptr, 0);
  return pid;
}

TEST(Output, TheTimeseriesAndTheLaneAndSpinMetricsAreTheRunsOwn) {
  // timeseries.csv against the samples of simulate() (its columns to their 10 digits),
  // and the lane exit and spin metrics against the samples, recomputed here: a narrower
  // lane for a wider car, and a wet run that spins.
  using namespace blowout;
  const std::vector<std::vector<std::string>> cases = {
      {"road.lane_width_m=3.0", "vehicle.width_m=2.2"},
      {"road.friction_factor=0.5", "simulation.t_end_s=8"}};
  for (const auto& sets : cases) {
    const Scenario s = load_scenario("", sets);
    const RunResult r = simulate(s);
    const double half = 0.5 * (s.road.lane_width_m - s.vehicle.width_m);
    std::optional<double> exit;
    double max_psi = 0.0;
    for (const Sample& smp : r.samples) {
      if (!exit && std::abs(smp.road.e_y) > half) exit = smp.t;
      max_psi = std::max(max_psi, std::abs(smp.road.e_psi));
    }
    ASSERT_TRUE(exit.has_value()) << sets[0];
    EXPECT_EQ(r.metrics.lane_exit_time_s, exit) << sets[0];
    EXPECT_EQ(r.metrics.spun, max_psi > std::numbers::pi / 2) << sets[0];
    std::string args = "run -q --out " + (scratch() / "own").string();
    for (const auto& kv : sets) args += " --set " + kv;
    ASSERT_EQ(run_cli(args).code, 0);
    const auto rows = lines(slurp(scratch() / "own" / "timeseries.csv"));
    ASSERT_EQ(rows.size(), r.samples.size() + 1);
    std::vector<std::string> header;
    {
      std::stringstream in(rows[0]);
      for (std::string c; std::getline(in, c, ',');) header.push_back(c);
    }
    const auto at = [&](const std::string& row, const std::string& name) {
      const auto k = std::find(header.begin(), header.end(), name) - header.begin();
      std::stringstream in(row);
      std::string c;
      for (long i = 0; i <= k; ++i) std::getline(in, c, ',');
      return std::stod(c);
    };
    for (std::size_t k = 0; k < r.samples.size(); k += 37) {
      const Sample& smp = r.samples[k];
      const std::string& row = rows[k + 1];
      const auto near = [](double a, double b) {
        return std::abs(a - b) <= 1e-9 * (std::abs(b) + 1e-3);
      };
      EXPECT_TRUE(near(at(row, "t_s"), smp.t)) << k;
      EXPECT_TRUE(near(at(row, "y_m"), smp.x[st::Y])) << k;
      EXPECT_TRUE(near(at(row, "psi_rad"), smp.x[st::Psi])) << k;
      EXPECT_TRUE(near(at(row, "Fy_fl_N"), smp.d.Fy[kFL])) << k;
      EXPECT_TRUE(near(at(row, "Fx_rr_N"), smp.d.Fx[kRR])) << k;
      EXPECT_TRUE(near(at(row, "lateral_offset_m"), smp.road.e_y)) << k;
    }
    fs::remove_all(scratch() / "own");
  }
}

TEST(OutputFailure, ARunRemovesWhatAKilledRunOfTheSameTargetLeftBehind) {
  const fs::path out = scratch() / "killed";
  const std::string dead = std::to_string(dead_pid());
  const std::string alive = std::to_string(::getpid());  // this test: still running
  // A killed first run leaves its staging beside the new target...
  fs::create_directories(scratch() / ("killed.blowout-tmp." + dead));
  fs::create_directories(scratch() / ("killed.blowout-tmp." + alive));
  fs::create_directories(scratch() / ("other.blowout-tmp." + dead));  // another target's
  ASSERT_EQ(run_cli("run -q --out " + out.string()).code, 0);
  EXPECT_FALSE(fs::exists(scratch() / ("killed.blowout-tmp." + dead)));
  EXPECT_TRUE(fs::exists(scratch() / ("killed.blowout-tmp." + alive))) << "a running process's";
  EXPECT_TRUE(fs::exists(scratch() / ("other.blowout-tmp." + dead)));
  // ... and a killed later run, inside it.
  fs::create_directories(out / (".blowout-tmp." + dead) / "partial");
  ASSERT_EQ(run_cli("run -q --out " + out.string()).code, 0);
  EXPECT_EQ(tree(out), (std::set<std::string>{"road.csv", "scenario.resolved.toml", "summary.json",
                                              "timeseries.csv"}));
}

TEST(OutputFailure, ARelativeTargetFindsWhatAKilledRunLeftBesideIt) {
  // --out NAME in the working directory; the killed run's staging is beside NAME, and
  // NAME exists by now (a later run made it): it is still found.
  const fs::path dir = scratch() / "relative-stale";
  fs::create_directories(dir / "kd");
  const std::string dead = std::to_string(dead_pid());
  fs::create_directories(dir / ("kd.blowout-tmp." + dead) / "partial");
  fs::create_directories(dir / ("fresh.blowout-tmp." + dead) / "partial");
  for (const char* target : {"kd", "fresh"}) {
    const std::string cmd = "cd " + dir.string() + " && " + BLOWOUT_EXE + " run -q --out " +
                            target + " >/dev/null 2>&1 </dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << target;
    EXPECT_FALSE(fs::exists(dir / (std::string(target) + ".blowout-tmp." + dead))) << target;
    EXPECT_TRUE(fs::exists(dir / target / "summary.json")) << target;
  }
  fs::remove_all(dir);
}

TEST(OutputFailure, RunOnAFullDiskLeavesNeitherFilesNorTheDirectoriesItMade) {
  SmallDisk disk("64k");
  if (!disk.mounted()) GTEST_SKIP() << "needs root to mount a small tmpfs";
  const fs::path out = disk.dir() / "a" / "b" / "c";
  const Cli r = run_cli("run -q --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "blowout: error: " + (out / "timeseries.csv").string() +
                       ": cannot write output file: No space left on device\n");
  EXPECT_TRUE(tree(disk.dir()).empty()) << *tree(disk.dir()).begin();
  // Into an existing directory: it keeps what it held.
  fs::create_directories(disk.dir() / "old");
  std::ofstream(disk.dir() / "old" / "summary.json") << "{}";
  const Cli again = run_cli("run -q --out " + (disk.dir() / "old").string());
  EXPECT_EQ(again.code, 2);
  EXPECT_EQ(tree(disk.dir() / "old"), std::set<std::string>{"summary.json"});
  EXPECT_EQ(slurp(disk.dir() / "old" / "summary.json"), "{}");
}

TEST(OutputFailure, MergeOnAFullDiskLeavesNothing) {
  SmallDisk disk("4k");
  if (!disk.mounted()) GTEST_SKIP() << "needs root to mount a small tmpfs";
  const fs::path f = write("short.toml", kShort), whole = scratch() / "whole";
  ASSERT_EQ(run_cli("sweep " + f.string() + " --out " + whole.string()).code, 0);
  const fs::path out = disk.dir() / "merged";
  std::ofstream(disk.dir() / "fill") << std::string(4096, 'x');  // the disk is full
  const Cli r = run_cli("merge --out " + out.string() + " " + whole.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "blowout: error: " + (out / "results.csv").string() +
                       ": cannot write output file: No space left on device\n");
  EXPECT_EQ(tree(disk.dir()), std::set<std::string>{"fill"});
}

TEST(OutputFailure, ASweepThatCannotStartOnAFullDiskLeavesNothing) {
  SmallDisk disk("4k");
  if (!disk.mounted()) GTEST_SKIP() << "needs root to mount a small tmpfs";
  std::ofstream(disk.dir() / "fill") << std::string(4096, 'x');
  const fs::path f = write("short.toml", kShort), out = disk.dir() / "s";
  const Cli r = run_cli("sweep " + f.string() + " --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "blowout: error: " + (out / "sweep.json").string() +
                       ": cannot write output file: No space left on device\n");
  EXPECT_EQ(tree(disk.dir()), std::set<std::string>{"fill"});
}

TEST(OutputFailure, ASweepThatCannotWriteACaseStopsAndResumeRedoesIt) {
  SmallDisk disk("400k");
  if (!disk.mounted()) GTEST_SKIP() << "needs root to mount a small tmpfs";
  const fs::path f = write("short.toml", kShort), whole = scratch() / "whole";
  ASSERT_EQ(run_cli("sweep " + f.string() + " --out " + whole.string() + " --save-timeseries").code,
            0);
  const fs::path out = disk.dir() / "s";
  const Cli r =
      run_cli("sweep " + f.string() + " --out " + out.string() + " --save-timeseries --jobs 2");
  EXPECT_EQ(r.code, 2);
  // The message names the file that failed, the cases recorded and how to go on.
  const auto err = lines(r.err);
  ASSERT_FALSE(err.empty());
  EXPECT_NE(err.back().find(": cannot write output file: No space left on device; the sweep "
                            "stopped with "),
            std::string::npos)
      << r.err;
  EXPECT_NE(err.back().find(" of 20 cases recorded; continue with: blowout sweep " + f.string() +
                            " --out " + out.string() + " --save-timeseries --resume"),
            std::string::npos)
      << r.err;
  // No case is recorded as failed for want of space; the rows written are whole.
  const std::string partial = slurp(out / "results.csv");
  EXPECT_EQ(partial.find(",failed,"), std::string::npos);
  EXPECT_LT(lines(partial).size(), 21u);
  // With room again, --resume runs the missing cases: the uninterrupted results.
  disk.grow("20m");
  const Cli resumed =
      run_cli("sweep " + f.string() + " --out " + out.string() + " --save-timeseries --resume");
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_EQ(slurp(out / "results.csv"), slurp(whole / "results.csv"));
  for (int k = 0; k < 20; ++k)
    EXPECT_EQ(slurp(out / "cases" / std::to_string(k) / "timeseries.csv"),
              slurp(whole / "cases" / std::to_string(k) / "timeseries.csv"))
        << k;
  for (const auto& e : tree(out / "cases"))
    EXPECT_EQ(e.find("tmp"), std::string::npos) << e;  // no temporary left
}

TEST(Threads, ThreadsThatCannotStartAreReportedAndTheRestRunTheSweep) {
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer reserves terabytes of address space for its shadow memory: under
  // ulimit -v the program cannot start at all.
  GTEST_SKIP() << "under AddressSanitizer";
#endif
  // 256 threads of 8 MB stacks do not fit in 300 MB of address space.
  const fs::path f = write("many.toml", R"([scenario]
simulation.t_end_s = 0.2
[random]
samples = 300
"blowout.onset_s" = { uniform = [0.05, 0.15] }
)");
  const fs::path one = scratch() / "one", limited = scratch() / "limited";
  ASSERT_EQ(run_cli("sweep " + f.string() + " --out " + one.string() + " --jobs 1").code, 0);
  const fs::path err = scratch() / "limited.err";
  const std::string cmd = "(ulimit -v 300000; exec " BLOWOUT_EXE " sweep " + f.string() +
                          " --out " + limited.string() + " --jobs 256) >/dev/null 2>" +
                          err.string() + " </dev/null";
  const int st = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 0) << slurp(err);
  EXPECT_NE(slurp(err).find("blowout: warning: could start only "), std::string::npos)
      << slurp(err);
  EXPECT_NE(slurp(err).find(" of 256 threads (Resource temporarily unavailable); running on "),
            std::string::npos)
      << slurp(err);
  EXPECT_EQ(slurp(limited / "results.csv"), slurp(one / "results.csv"));
}

TEST(Threads, JobsOutsideTheBoundAreRefused) {
  for (const char* j : {"-1", "257", "1e9", "abc", "2.5"}) {
    for (const char* cmd : {"sweep x.toml --out o", "reproduce --out o --no-plots"}) {
      const Cli r = run_cli(std::string(cmd) + " --jobs " + j);
      EXPECT_EQ(r.code, 2);
      EXPECT_EQ(r.err, "blowout: error: --jobs: must be between 1 and " +
                           std::to_string(blowout::kMaxJobs) + " (0: all cores), got " + j + "\n");
    }
  }
}

// A sweep run in the background, stopped by a signal part-way.
struct Interrupted {
  int status = 0;
  std::string err;
};

Interrupted interrupt(const fs::path& file, const fs::path& out, int sig, std::size_t after_rows) {
  const fs::path err = out.string() + ".err";
  const pid_t pid = fork();
  if (pid == 0) {
    freopen("/dev/null", "w", stdout);
    freopen(err.c_str(), "w", stderr);
    execl(BLOWOUT_EXE, BLOWOUT_EXE, "sweep", file.c_str(), "--out", out.c_str(), "--jobs", "2",
          "--resume", nullptr);
    _exit(127);
  }
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60) &&
         lines(slurp(out / "results.csv")).size() <= after_rows)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, sig);
  Interrupted r;
  waitpid(pid, &r.status, 0);
  r.err = slurp(err);
  return r;
}

TEST(Signals, SigintAndSigtermStopASweepCleanlyAndResumeCompletesIt) {
  // 800 paper runs (about 2 s on two threads).
  const fs::path f = write("long.toml",
                           "[grid]\n\"controller.type\" = [\"none\", \"smc\"]\n[random]\n"
                           "samples = 400\nseed = 3\n\"blowout.onset_s\" = { uniform = [0.8, "
                           "1.2] }\n");
  const fs::path whole = scratch() / "whole", out = scratch() / "stopped";
  ASSERT_EQ(run_cli("sweep " + f.string() + " --out " + whole.string()).code, 0);
  const std::string expected = slurp(whole / "results.csv");
  std::size_t rows = 0;
  for (const auto& [sig, code, name] :
       {std::tuple{SIGINT, 130, "SIGINT"}, std::tuple{SIGTERM, 143, "SIGTERM"}}) {
    const Interrupted r = interrupt(f, out, sig, rows + 50);
    ASSERT_TRUE(WIFEXITED(r.status)) << "ended by the signal itself";
    EXPECT_EQ(WEXITSTATUS(r.status), code);
    const auto now = lines(slurp(out / "results.csv"));
    ASSERT_LT(now.size(), 801u) << "the sweep ended before the signal";
    EXPECT_GT(now.size(), rows + 50);
    rows = now.size();
    // The rows written: whole, sorted, each the uninterrupted run's row.
    long last = -1;
    for (std::size_t i = 1; i < now.size(); ++i) {
      const long k = std::stol(now[i]);
      EXPECT_GT(k, last);
      last = k;
      EXPECT_NE(expected.find("\n" + now[i] + "\n"), std::string::npos) << now[i];
    }
    EXPECT_EQ(lines(r.err).back(),
              std::string("blowout: interrupted (") + name + "): " + std::to_string(rows - 1) +
                  " of 800 cases recorded in " + (out / "results.csv").string() +
                  "; continue with: blowout sweep " + f.string() + " --out " + out.string() +
                  " --resume");
  }
  const Cli done = run_cli("sweep " + f.string() + " --out " + out.string() + " --resume");
  ASSERT_EQ(done.code, 0) << done.err;
  EXPECT_EQ(slurp(out / "results.csv"), expected);
}

// Damaged or foreign sweep directories.

class SweepDirs : public ::testing::Test {
 protected:
  void SetUp() override {
    file = write("s.toml", kShort);
    out = scratch() / "s";
    ASSERT_EQ(run_cli("sweep " + file.string() + " --out " + out.string()).code, 0);
  }
  Cli resume() const {
    return run_cli("sweep " + file.string() + " --out " + out.string() + " --resume");
  }
  void edit_manifest(const std::function<void(nlohmann::ordered_json&)>& edit) const {
    auto j = nlohmann::ordered_json::parse(slurp(out / "sweep.json"));
    edit(j);
    std::ofstream(out / "sweep.json") << j.dump(2);
  }
  fs::path file, out;
};

TEST_F(SweepDirs, AManifestOfTheWrongTypesIsNamedWithItsKey) {
  edit_manifest([](auto& j) { j["hash"] = 5; });
  const Cli r = resume();
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "blowout: error: " + (out / "sweep.json").string() +
                       ": \"hash\": expected a string, got number (the file is written by "
                       "blowout sweep; do not edit it)\n");
  std::ofstream(out / "sweep.json") << "[1, 2]";
  EXPECT_EQ(resume().err, "blowout: error: " + (out / "sweep.json").string() +
                              ": expected a JSON object (a sweep's sweep.json), got array\n");
  const Cli m = run_cli("merge --out " + (scratch() / "m").string() + " " + out.string());
  EXPECT_EQ(m.code, 2);
  EXPECT_FALSE(fs::exists(scratch() / "m"));
}

TEST_F(SweepDirs, ResumeRefusesTheResultsOfAnotherVersion) {
  edit_manifest([](auto& j) { j["version"] = "0.0.1"; });
  const Cli r = resume();
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "blowout: error: " + (out / "sweep.json").string() +
                       ": written by blowout 0.0.1, this is blowout " + blowout::kVersion +
                       "; its results would not match: choose another --out\n");
}

TEST_F(SweepDirs, ARowOutsideTheSweepIsRefusedByResumeAndMerge) {
  // A well-formed row (as many fields as the header) for a case the sweep does not have.
  const std::string csv = slurp(out / "results.csv");
  const std::string head = csv.substr(0, csv.find('\n'));
  const auto fields = static_cast<std::size_t>(std::count(head.begin(), head.end(), ',')) + 1;
  std::string row99 = "99";
  for (std::size_t f = 1; f + 2 < fields; ++f) row99 += ",0";
  row99 += ",ok,\n";
  std::ofstream(out / "results.csv", std::ios::app) << row99;
  const std::string msg = "blowout: error: " + (out / "results.csv").string() +
                          ": holds a row for case 99, not a case of this sweep (cases 0 to 19)\n";
  const Cli r = resume();
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, msg);
  const Cli m = run_cli("merge --out " + (scratch() / "m").string() + " " + out.string());
  EXPECT_EQ(m.code, 2);
  EXPECT_EQ(m.err, msg);
  EXPECT_FALSE(fs::exists(scratch() / "m"));
}

TEST_F(SweepDirs, MergeRefusesADirectoryHoldingAnotherSweep) {
  const fs::path other = write("other.toml", kShort + "# another sweep\n");
  const fs::path theirs = scratch() / "theirs";
  ASSERT_EQ(run_cli("sweep " + other.string() + " --out " + theirs.string()).code, 0);
  const std::string before = slurp(theirs / "results.csv");
  const Cli m = run_cli("merge --out " + theirs.string() + " " + out.string());
  EXPECT_EQ(m.code, 2);
  EXPECT_EQ(m.err, "blowout: error: " + theirs.string() +
                       ": holds another sweep's output (its sweep.json); choose another --out\n");
  EXPECT_EQ(slurp(theirs / "results.csv"), before);
  // The same sweep merged again into its directory: replaced, the same rows.
  const Cli again = run_cli("merge --out " + (scratch() / "m").string() + " " + out.string());
  ASSERT_EQ(again.code, 0) << again.err;
  ASSERT_EQ(run_cli("merge --out " + (scratch() / "m").string() + " " + out.string()).code, 0);
  EXPECT_EQ(slurp(scratch() / "m" / "results.csv"), slurp(out / "results.csv"));
}

// The event logic, below the validation: intervals shorter than the simulator's time
// tolerance (1e-9 s) cannot freeze the state; the car still covers v t.
TEST(EventLogic, IntervalsBelowTheTimeToleranceDoNotFreezeTheState) {
  for (const bool controlled : {false, true}) {
    blowout::Scenario s;
    s.simulation.t_end_s = 1e-5;
    if (controlled) {
      s.controller.type = blowout::ControllerType::Smc;
      s.controller.sample_time_s = 5e-10;
    } else {
      s.simulation.output_interval_s = 5e-10;
    }
    const blowout::RunResult r = blowout::simulate(s, {.record = false});
    // The end within the tolerance of t_end, the state integrated all the way to it.
    EXPECT_NEAR(r.metrics.stop_time_s, 1e-5, 1e-9) << controlled;
    EXPECT_NEAR(r.metrics.x_end_m, s.initial.speed_mps * r.metrics.stop_time_s, 1e-12)
        << controlled;
    EXPECT_GT(r.steps, 1000) << controlled;
  }
}
