// The blowout command line: parses, calls the library, reports. Exit codes: 0 success,
// 1 a run failed numerically, 2 bad input (scenario, option, output directory).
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
  repro.plot_script = std::string(BLOWOUT_TOOLS_DIR) + "/plot_reproduction.py";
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
