// The blowout command line: parses, calls the library, reports. Exit codes: 0 success,
// 1 a run failed numerically, 2 bad input (scenario, option, output directory).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "blowout/output.hpp"
#include "blowout/reproduce.hpp"
#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"
#include "blowout/sweep.hpp"
#include "blowout/tyre_table.hpp"
#include "blowout/version.hpp"

namespace fs = std::filesystem;
using namespace blowout;

namespace {

constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

int fail(const std::string& msg, int code) {
  std::cerr << "blowout: error: " << terminal_safe(msg) << "\n";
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

// The shortest text that reads back as the same number.
std::string shortest(double v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v + 0.0);
  return std::string(buf, end);
}

struct TyreOptions {
  std::string wheel, points, out, plot;
  double progress = 0.0;
  bool has_progress = false;
  std::string python = "/usr/bin/python3", plot_script;
};

// `blowout tyre`: one wheel's steady-state tyre, at the points of a CSV file or plotted.
int cmd_tyre(const std::string& file, const std::vector<std::string>& sets, const TyreOptions& o) {
  if (o.points.empty() && o.plot.empty())
    throw InputError("tyre: give --points IN.csv --out OUT.csv, or --plot FILE.png");
  if (!o.points.empty() && !o.plot.empty())
    throw InputError("tyre: --points and --plot exclude each other; give one");
  if (!o.points.empty() && o.out.empty()) throw InputError("tyre: --points needs --out OUT.csv");
  if (!o.plot.empty() && !o.out.empty())
    throw InputError("tyre: --out goes with --points; --plot names its own file");
  if (!o.points.empty() && o.has_progress)
    throw InputError("tyre: --progress goes with --plot; with --points, give a progress column");
  if (o.has_progress && !(o.progress >= 0.0 && o.progress <= 1.0))
    throw InputError("--progress: must be in [0, 1], got " + shortest(o.progress));
  const int wheel = parse_wheel(o.wheel);
  const Model model(load_scenario(file, sets));

  if (!o.points.empty()) {
    const std::string csv = tyre_points_csv(model, wheel, o.points);
    write_file_atomic(o.out, csv);
    return 0;
  }

  std::error_code ec;
  const fs::path png = o.plot;
  const fs::path dir = png.parent_path().empty() ? fs::path(".") : png.parent_path();
  if (!fs::is_directory(dir, ec))
    throw InputError(o.plot + ": cannot write output file: no directory " + dir.string());
  const std::optional<double> progress =
      o.has_progress ? std::optional<double>(o.progress) : std::nullopt;
  // The grid beside the figure, removed when it is drawn.
  const fs::path grid = o.plot + ".grid." + std::to_string(::getpid()) + ".csv";
  write_file_atomic(grid, tyre_curves_csv(model, wheel, progress));
  const auto& axle = is_front(wheel) ? model.front : model.rear;
  const std::string tyre_model =
      std::holds_alternative<BrushTyre>(axle) ? "brush" : "Magic Formula";
  char fz[32];
  std::snprintf(fz, sizeof fz, "%.0f", model.fz_static[wheel]);
  std::string title =
      std::string(kWheelNames[wheel]) + " tyre, " + tyre_model + ", static load " + fz + " N";
  if (progress) title += "; dashed: as burst, progress " + shortest(*progress);
  const std::string cmd = "'" + o.python + "' '" + o.plot_script + "' '" + grid.string() + "' '" +
                          png.string() + "' '" + title + "'";
  const int rc = std::system(cmd.c_str());
  fs::remove(grid, ec);
  if (rc != 0)
    throw std::runtime_error("the figure could not be drawn (" + cmd +
                             " failed; run tools/install-deps.sh for python3-matplotlib)");
  std::cout << "figure: " << png.string() << "\n";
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
      "run the paper's study and three sets beyond it (wet road, burst-tyre friction, tyre "
      "models): every "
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

  TyreOptions tyre;
  tyre.plot_script = tools_script("plot_tyre.py");
  CLI::App* tyre_cmd = app.add_subcommand(
      "tyre",
      "one wheel's steady-state tyre forces: at the points of a CSV file (--points, --out) "
      "or as the usual curves (--plot)");
  tyre_cmd->add_option("scenario", file, "scenario file (TOML); default: the paper configuration");
  tyre_cmd->add_option("--set", sets, set_help)->allow_extra_args(false);
  tyre_cmd->add_option("--wheel,-w", tyre.wheel, "the wheel: FL, FR, RL or RR")->required();
  tyre_cmd->add_option("--points", tyre.points,
                       "CSV file of points: a header with the columns Fz_N, sx, sy (sx > 0 "
                       "braking, sy = tan(slip angle)) and optionally progress (blow-out "
                       "progress 0..1, as if this wheel burst), in any order");
  tyre_cmd->add_option("--out,-o", tyre.out,
                       "with --points: the output CSV, the input columns and Fx_N, Fy_N (N, "
                       "wheel frame, Fx > 0 forward, Fy > 0 left)");
  tyre_cmd->add_option("--plot", tyre.plot,
                       "draw Fx(sx), Fy(slip angle) at 0.5, 1, 1.5 times the static load and "
                       "the combined-slip envelope into this PNG file");
  tyre_cmd
      ->add_option("--progress", tyre.progress,
                   "with --plot: also draw the tyre as if it burst, at this blow-out progress "
                   "(0..1), dashed")
      ->each([&](const std::string&) { tyre.has_progress = true; });
  tyre_cmd->add_option("--python", tyre.python, "Python 3 with numpy and matplotlib")
      ->capture_default_str();
  tyre_cmd->add_option("--plot-script", tyre.plot_script, "the plotting script")
      ->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    return fail(std::string(e.what()) + " (see blowout --help)", kExitBadInput);
  }

  try {
    if (*run) return cmd_run(file, sets, out, quiet);
    if (*tyre_cmd) return cmd_tyre(file, sets, tyre);
    if (*check) {
      const Scenario s = load_scenario(file, sets);
      std::cout << file << ": ok (" << terminal_safe(s.name) << ": " << case_label(s) << ")\n";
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
