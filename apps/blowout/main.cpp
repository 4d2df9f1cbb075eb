// The blowout command line: parses, calls the library, reports. Exit codes: 0 success,
// 1 a run failed numerically, 2 bad input (scenario, option, output directory).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "blowout/output.hpp"
#include "blowout/reproduce.hpp"
#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"
#include "blowout/sweep.hpp"
#include "blowout/version.hpp"

namespace fs = std::filesystem;
using namespace blowout;

namespace {

constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

int fail(const std::string& msg, int code) {
  std::cerr << "blowout: error: " << msg << "\n";
  return code;
}

// The plotting script `name`: the installed copy (the data directory relative to this
// executable, found through /proc/self/exe), else the source tree blowout was built from.
std::string tools_script(const std::string& name) {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path() / BLOWOUT_INSTALLED_TOOLS_DIR / name;
    if (fs::is_regular_file(installed, ec)) return installed.lexically_normal().string();
  }
  return (fs::path(BLOWOUT_TOOLS_DIR) / name).string();
}

// Removes an output directory this run created, if nothing is in it.
void remove_if_created_and_empty(const fs::path& dir, bool created) {
  std::error_code ec;
  if (created && fs::is_empty(dir, ec)) fs::remove(dir, ec);
}

int cmd_run(const std::string& file, const std::vector<std::string>& sets, const std::string& out,
            bool quiet) {
  const Scenario s = load_scenario(file, sets);
  bool created = false;
  if (!out.empty()) created = prepare_output_dir(out);
  RunResult r;
  try {
    r = simulate(s, {.record = !out.empty()});
  } catch (const SimulationError& e) {
    if (!out.empty()) remove_if_created_and_empty(out, created);
    return fail(s.name + ": " + e.what(), kExitFailure);
  }
  if (!out.empty()) write_run_outputs(out, s, r);
  if (!quiet) {
    std::cout << summary_text(s, r.metrics);
    if (!out.empty()) std::cout << "  outputs in " << out << "/\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"blowout: tyre blow-out and stability-control simulator (SI units, ISO 8855 axes)",
               "blowout"};
  app.set_version_flag("--version", std::string("blowout ") + kVersion);
  app.require_subcommand(1);

  std::string file, out;
  std::vector<std::string> sets;
  bool quiet = false;
  const char* set_help =
      "override a scenario value, SECTION.KEY=VALUE (repeatable); VALUE is read as a TOML "
      "value, a bare word as a string: --set blowout.wheel=RL --set initial.speed_mps=22.2";

  CLI::App* run = app.add_subcommand(
      "run",
      "simulate one scenario and print its summary (default: the paper case, FL burst, "
      "driver braking, no control)");
  run->add_option("scenario", file,
                  "scenario file (TOML); every key optional, see scenarios/example.toml");
  run->add_option("--out,-o", out,
                  "write timeseries.csv, summary.json and scenario.resolved.toml here");
  run->add_option("--set", sets, set_help)->allow_extra_args(false);
  run->add_flag("--quiet,-q", quiet, "print nothing on success");

  CLI::App* check = app.add_subcommand("check", "validate a scenario file without running it");
  check->add_option("scenario", file, "scenario file (TOML)")->required();
  check->add_option("--set", sets, set_help)->allow_extra_args(false);

  CLI::App* defaults = app.add_subcommand(
      "defaults",
      "print the paper configuration as a commented scenario file (every key, unit "
      "and meaning)");

  ReproOptions repro;
  repro.plot_script = tools_script("plot_reproduction.py");
  bool no_plots = false;
  CLI::App* reproduce_cmd = app.add_subcommand(
      "reproduce",
      "run the paper's study and two sets beyond it (wet road, burst-tyre friction): every "
      "case's outputs, summary.md/json, figures and index.md in DIR");
  reproduce_cmd->add_option("--out,-o", repro.out, "output directory")->required();
  reproduce_cmd
      ->add_option("--only", repro.only, "run only these cases (ids as in summary.md; repeatable)")
      ->allow_extra_args(false);
  reproduce_cmd->add_option("--jobs,-j", repro.jobs, "threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  reproduce_cmd->add_flag("--no-plots", no_plots, "skip the figures (no Python needed)");
  reproduce_cmd->add_option("--python", repro.python, "Python 3 with numpy and matplotlib")
      ->capture_default_str();
  reproduce_cmd->add_option("--plot-script", repro.plot_script, "the plotting script")
      ->capture_default_str();

  SweepOptions sweep;
  std::string shard;
  CLI::App* sweep_cmd = app.add_subcommand(
      "sweep",
      "run a parameter sweep: grids and random draws of any scenario key over a base "
      "scenario; one row a case in DIR/results.csv");
  sweep_cmd->add_option("sweep", sweep.file, "sweep file (TOML), see scenarios/sweeps/")
      ->required();
  sweep_cmd->add_option("--out,-o", sweep.out, "output directory")->required();
  sweep_cmd->add_option("--jobs,-j", sweep.jobs, "threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  sweep_cmd->add_option(
      "--shard", shard,
      "run only part I of N (1 <= I <= N), e.g. --shard ${SLURM_ARRAY_TASK_ID}/8; "
      "join the parts with blowout merge");
  sweep_cmd->add_flag("--resume", sweep.resume,
                      "continue an interrupted sweep in DIR, without redoing done cases");
  sweep_cmd->add_flag("--save-timeseries", sweep.save_timeseries,
                      "also write each case's outputs to DIR/cases/<case>/");

  std::string merge_out;
  std::vector<std::string> merge_in;
  CLI::App* merge_cmd = app.add_subcommand("merge", "join the results of a sweep's shards");
  merge_cmd->add_option("--out,-o", merge_out, "output directory")->required();
  merge_cmd->add_option("shards", merge_in, "the shards' output directories")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    return fail(std::string(e.what()) + " (see blowout --help)", kExitBadInput);
  }

  try {
    if (*run) return cmd_run(file, sets, out, quiet);
    if (*check) {
      const Scenario s = load_scenario(file, sets);
      std::cout << file << ": ok (" << s.name << ": " << case_label(s) << ")\n";
      return 0;
    }
    if (*reproduce_cmd) {
      repro.plots = !no_plots;
      const int failed = reproduce(repro, std::cerr);
      std::cout << "report: " << (repro.out / "index.md").string()
                << " (tables: " << (repro.out / "summary.md").string() << ")\n";
      return failed ? kExitFailure : 0;
    }
    if (*sweep_cmd) {
      if (!shard.empty()) parse_shard(shard, sweep.shard_index, sweep.shard_count);
      sweep.progress_bar = isatty(STDERR_FILENO);
      const SweepReport r = run_sweep(sweep, std::cerr);
      std::cout << r.in_shard << " cases"
                << (sweep.shard_count > 1 ? " in shard " + shard : std::string()) << " of "
                << r.total << ": " << r.ok << " ok, " << r.failed << " failed"
                << (r.skipped ? ", " + std::to_string(r.skipped) + " done before" : std::string())
                << "; results in " << (sweep.out / "results.csv").string() << "\n";
      return 0;
    }
    if (*merge_cmd) {
      std::vector<fs::path> dirs(merge_in.begin(), merge_in.end());
      const long n = merge_sweeps(dirs, merge_out);
      std::cout << n << " cases merged into " << (fs::path(merge_out) / "results.csv").string()
                << "\n";
      return 0;
    }
    if (*defaults) {
      std::cout << resolved_toml(Scenario{});
      return 0;
    }
  } catch (const InputError& e) {
    return fail(e.what(), kExitBadInput);
  } catch (const std::exception& e) {
    return fail(e.what(), kExitFailure);
  }
  return 0;
}
