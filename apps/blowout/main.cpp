// The blowout command line: parses, calls the library, reports. Exit codes: 0 success,
// 1 a run failed numerically, 2 bad input (scenario, option, output directory).
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <charconv>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "blowout/atomic_dir.hpp"
#include "blowout/limits.hpp"
#include "blowout/output.hpp"
#include "blowout/reproduce.hpp"
#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"
#include "blowout/sweep.hpp"
#include "blowout/tyre_table.hpp"
#include "blowout/version.hpp"
#include "did_you_mean.hpp"
#include "message_text.hpp"
#include "number_text.hpp"
#include "subprocess.hpp"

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

// SIGINT and SIGTERM during a sweep: the cases running finish, nothing more starts; a
// second signal ends the process at once (the handler is reset).
std::atomic<bool> g_stop{false};
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int sig) {
  g_signal = sig;
  g_stop.store(true);
}
void catch_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

// Every output of a run is written into a temporary directory and moved into place at
// the end: a run that fails leaves nothing (StagedDir).
int cmd_run(const std::string& file, const std::vector<std::string>& sets, const std::string& out,
            bool quiet) {
  std::vector<std::string> warnings;  // the scenario's (said at once), then the run's
  const Scenario s = load_run_scenario(file, sets, &warnings);
  for (const std::string& w : warnings) std::cerr << "blowout: warning: " << w << "\n";
  std::optional<StagedDir> staged;
  if (!out.empty()) staged.emplace(out);
  RunResult r;
  try {
    r = simulate(s, {.record = !out.empty()});
  } catch (const SimulationError& e) {
    return fail(s.name + ": " + e.what(), kExitFailure);
  }
  for (const std::string& w : r.warnings)
    std::cerr << "blowout: warning: " << s.name << ": " << w << "\n";
  warnings.insert(warnings.end(), r.warnings.begin(), r.warnings.end());
  if (staged) {
    staged->write([&](const fs::path& dir) { write_run_outputs(dir, s, r, warnings); });
    staged->commit();
  }
  if (!quiet) {
    std::cout << summary_text(s, r.metrics);
    if (!out.empty()) std::cout << "  outputs in " << out << "/\n";
  }
  return 0;
}

using detail::shortest;

constexpr const char* kPlotHint = "run tools/install-deps.sh for python3-matplotlib";

// A figure's file name, checked before anything runs: a .png name, in a folder that
// exists, and not a folder itself.
void check_figure_target(const char* option, const fs::path& png) {
  if (png.extension() != ".png")
    throw InputError(std::string(option) + ": expected a .png file name, got '" +
                     detail::shown(png.string(), 4096) + "'");
  std::error_code ec;
  const fs::path dir = png.parent_path().empty() ? fs::path(".") : png.parent_path();
  if (!fs::is_directory(dir, ec))
    throw InputError(png.string() + ": cannot write output file: no directory " + dir.string());
  if (fs::is_directory(png, ec))
    throw InputError(png.string() + ": cannot write output file: it is a directory");
}

// --progress: a number as the points file's progress column reads it, in [0, 1].
double parse_progress(const std::string& text) {
  double p = 0.0;
  const detail::NumberText read = detail::parse_number(text, p);
  if (read != detail::NumberText::Ok)
    throw InputError("--progress: expected a number in [0, 1], got '" + detail::shown(text) + "'");
  if (!(p >= 0.0 && p <= 1.0))
    throw InputError("--progress: must be in [0, 1], got " + shortest(p));
  return p;
}

struct TyreOptions {
  std::string wheel, points, out, plot;
  std::string progress;  // as given: read by parse_progress (CLI11 would take "" and 0x1)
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
  const double progress_value = o.has_progress ? parse_progress(o.progress) : 0.0;
  if (!o.points.empty()) {
    std::error_code ec;  // false (and ec set) while --out does not exist yet
    if (fs::equivalent(o.points, o.out, ec))
      throw InputError("tyre: --out " + o.out +
                       " is the points file itself; name another file for the forces");
  }
  const int wheel = parse_wheel(o.wheel);
  const Scenario scenario = load_scenario(file, sets);
  if (!o.points.empty()) {
    // Nor may the forces replace the scenario or a tyre file it reads (absolute paths
    // once loaded; a builtin: name is no file).
    std::error_code ec;
    for (const std::string& input :
         {file, scenario.tyre_front.tir_file, scenario.tyre_rear.tir_file})
      if (!input.empty() && fs::equivalent(input, o.out, ec))
        throw InputError("tyre: --out " + o.out + " is an input of the command (" + input +
                         "); name another file for the forces");
  }
  const Model model(scenario);

  if (!o.points.empty()) {
    const std::string csv = tyre_points_csv(model, wheel, o.points);
    write_file_atomic(o.out, csv);
    return 0;
  }

  const fs::path png = o.plot;
  check_figure_target("--plot", png);
  const std::optional<double> progress =
      o.has_progress ? std::optional<double>(progress_value) : std::nullopt;
  // The grid beside the figure, removed when it is drawn.
  const fs::path grid = o.plot + ".grid." + std::to_string(::getpid()) + ".csv";
  write_file_atomic(grid, tyre_curves_csv(model, wheel, progress));
  const auto& axle = is_front(wheel) ? model.front : model.rear;
  const std::string tyre_model = tyre_label(axle);
  char fz[32];
  std::snprintf(fz, sizeof fz, "%.0f", model.fz_static[wheel]);
  std::string title =
      std::string(kWheelNames[wheel]) + " tyre, " + tyre_model + ", static load " + fz + " N";
  if (progress) title += "; dashed: as burst, progress " + shortest(*progress);
  try {
    detail::run_plot_script({o.python, o.plot_script, grid.string(), png.string(), title},
                            kPlotHint);
  } catch (...) {
    std::error_code ec;
    fs::remove(grid, ec);
    throw;
  }
  std::error_code ec;
  fs::remove(grid, ec);
  std::cout << "figure: " << png.string() << "\n";
  return 0;
}

struct PlotOptions {
  std::vector<std::string> dirs;
  std::string out, python = "/usr/bin/python3", plot_script;
};

// `blowout plot`: the figure of one run, or of several overlaid (tools/plot_run.py).
int cmd_plot(const PlotOptions& o) {
  std::error_code ec;
  const std::string hint = " (write one with: blowout run SCENARIO --out DIR)";
  for (const auto& d : o.dirs) {
    if (!fs::is_directory(d, ec))
      throw InputError(d + ": not a run directory: " +
                       (fs::exists(d, ec) ? "it is not a directory" : "no such directory") + hint);
    for (const char* f : {"timeseries.csv", "summary.json"})
      if (!fs::is_regular_file(fs::path(d) / f, ec))
        throw InputError(d + ": not a run directory: no " + f + hint);
  }
  const fs::path png = !o.out.empty()       ? fs::path(o.out)
                       : o.dirs.size() == 1 ? fs::path(o.dirs[0]) / "run.png"
                                            : fs::path("runs.png");
  check_figure_target("--out", png);
  std::vector<std::string> argv = {o.python, o.plot_script, png.string()};
  argv.insert(argv.end(), o.dirs.begin(), o.dirs.end());
  detail::run_plot_script(argv, kPlotHint);
  std::cout << "figure: " << png.string() << "\n";
  return 0;
}

// The command-line bounds and the arguments CLI11 cannot check in the project's words.
int parse_jobs(const std::string& text) {
  int jobs = -1;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), jobs);
  if (ec != std::errc() || end != text.data() + text.size() || jobs < 0 || jobs > kMaxJobs)
    throw InputError("--jobs: must be between 1 and " + std::to_string(kMaxJobs) +
                     " (0: all cores), got " + text);
  return jobs;
}

// A path option given as "": refused (it would mean the current directory, or nothing).
void check_not_empty(const CLI::Option* opt, const std::string& value, const std::string& what) {
  if (opt->count() > 0 && value.empty()) throw InputError(what + ": empty path");
}

void require(bool given, const std::string& cmd, const std::string& what,
             const std::string& usage) {
  if (!given) throw InputError(cmd + ": missing " + what + "; usage: " + usage);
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
  CLI::Option* run_file = run->add_option(
      "scenario", file, "scenario file (TOML); every key optional, see scenarios/example.toml");
  CLI::Option* run_out = run->add_option(
      "--out,-o", out,
      "write timeseries.csv, summary.json, road.csv and scenario.resolved.toml here");
  run->add_option("--set", sets, set_help)->allow_extra_args(false);
  run->add_flag("--quiet,-q", quiet, "print nothing on success");

  CLI::App* check = app.add_subcommand("check", "validate a scenario file without running it");
  CLI::Option* check_file = check->add_option("scenario", file, "scenario file (TOML); required");
  check->add_option("--set", sets, set_help)->allow_extra_args(false);

  CLI::App* defaults = app.add_subcommand(
      "defaults",
      "print the paper configuration as a commented scenario file (every key, unit "
      "and meaning); with --columns, the columns of timeseries.csv and what each holds");
  bool list_columns = false;
  defaults->add_flag("--columns", list_columns,
                     "list the columns of timeseries.csv, in order, with their meaning");

  ReproOptions repro;
  repro.plot_script = tools_script("plot_reproduction.py");
  bool no_plots = false;
  CLI::App* reproduce_cmd = app.add_subcommand(
      "reproduce",
      "run the paper's study and five sets beyond it (wet road, burst-tyre friction, tyre "
      "models, a driver in the loop, what a controller must know): every case's outputs, "
      "summary.md/json, figures and index.md in DIR");
  CLI::Option* repro_out = reproduce_cmd->add_option("--out,-o", repro.out, "output directory");
  reproduce_cmd
      ->add_option("--only", repro.only, "run only these cases (ids as in summary.md; repeatable)")
      ->allow_extra_args(false);
  std::string repro_jobs = "0", sweep_jobs = "0";
  reproduce_cmd->add_option(
      "--jobs,-j", repro_jobs,
      "threads, at most " + std::to_string(kMaxJobs) + " (default: all cores)");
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
  CLI::Option* sweep_file =
      sweep_cmd->add_option("sweep", sweep.file, "sweep file (TOML), see scenarios/sweeps/");
  CLI::Option* sweep_out = sweep_cmd->add_option("--out,-o", sweep.out, "output directory");
  sweep_cmd->add_option("--jobs,-j", sweep_jobs,
                        "threads, at most " + std::to_string(kMaxJobs) + " (default: all cores)");
  CLI::Option* sweep_shard = sweep_cmd->add_option(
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
  CLI::Option* merge_out_opt = merge_cmd->add_option("--out,-o", merge_out, "output directory");
  CLI::Option* merge_in_opt =
      merge_cmd->add_option("shards", merge_in, "the shards' output directories");

  TyreOptions tyre;
  tyre.plot_script = tools_script("plot_tyre.py");
  CLI::App* tyre_cmd = app.add_subcommand(
      "tyre",
      "one wheel's steady-state tyre forces: at the points of a CSV file (--points, --out) "
      "or as the usual curves (--plot)");
  CLI::Option* tyre_file = tyre_cmd->add_option(
      "scenario", file, "scenario file (TOML); default: the paper configuration");
  tyre_cmd->add_option("--set", sets, set_help)->allow_extra_args(false);
  tyre_cmd->add_option("--wheel,-w", tyre.wheel, "the wheel: FL, FR, RL or RR")->required();
  CLI::Option* tyre_points =
      tyre_cmd->add_option("--points", tyre.points,
                           "CSV file of points: a header with the columns Fz_N, sx, sy (sx > 0 "
                           "braking, sy = tan(slip angle)) and optionally progress (blow-out "
                           "progress 0..1, as if this wheel burst), in any order");
  CLI::Option* tyre_out =
      tyre_cmd->add_option("--out,-o", tyre.out,
                           "with --points: the output CSV, the input columns and Fx_N, Fy_N (N, "
                           "wheel frame, Fx > 0 forward, Fy > 0 left)");
  CLI::Option* tyre_plot =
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

  PlotOptions plot;
  plot.plot_script = tools_script("plot_run.py");
  CLI::App* plot_cmd = app.add_subcommand(
      "plot",
      "draw the figure of a run directory (blowout run --out DIR), or overlay several: yaw "
      "rate, sideslip, lateral deviation, trajectory and lane, speed, heading, brake torques");
  CLI::Option* plot_dirs = plot_cmd->add_option("run_dirs", plot.dirs, "run directories");
  CLI::Option* plot_out =
      plot_cmd->add_option("--out,-o", plot.out,
                           "the PNG file (default: DIR/run.png for one run, runs.png for several)");
  plot_cmd->add_option("--python", plot.python, "Python 3 with numpy and matplotlib")
      ->capture_default_str();
  plot_cmd->add_option("--plot-script", plot.plot_script, "the plotting script")
      ->capture_default_str();
  // An unknown command, in the project's words (CLI11 would say a subcommand is required).
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  if (argc == 1)
    return fail("missing a command; usage: blowout COMMAND [ARGS] (commands: " + list +
                    "; see blowout --help)",
                kExitBadInput);
  if (argv[1][0] != '-') {
    if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
      return fail("unknown command '" + std::string(argv[1]) + "'" +
                      detail::did_you_mean(argv[1], names) + " (commands: " + list +
                      "; see blowout --help)",
                  kExitBadInput);
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    return fail(std::string(e.what()) + " (see blowout --help)", kExitBadInput);
  }

  try {
    const std::string sweep_usage =
        "blowout sweep SWEEP.toml --out DIR [--jobs N] [--shard I/N] [--resume] "
        "[--save-timeseries]";
    if (*run) {
      check_not_empty(run_file, file, "scenario file");
      check_not_empty(run_out, out, "--out");
    }
    if (*check) {
      require(check_file->count() > 0, "check", "the scenario file",
              "blowout check SCENARIO.toml [--set SECTION.KEY=VALUE]...");
      check_not_empty(check_file, file, "scenario file");
    }
    if (*tyre_cmd) {
      check_not_empty(tyre_file, file, "scenario file");
      check_not_empty(tyre_points, tyre.points, "--points");
      check_not_empty(tyre_out, tyre.out, "--out");
      check_not_empty(tyre_plot, tyre.plot, "--plot");
    }
    if (*plot_cmd) {
      require(plot_dirs->count() > 0, "plot", "the run directory",
              "blowout plot RUN_DIR... [--out FIGURE.png]");
      check_not_empty(plot_out, plot.out, "--out");
      for (const auto& d : plot.dirs)
        if (d.empty()) throw InputError("run directory: empty path");
    }
    if (*reproduce_cmd) {
      require(repro_out->count() > 0, "reproduce", "--out DIR",
              "blowout reproduce --out DIR [--only CASE]... [--jobs N] [--no-plots]");
      check_not_empty(repro_out, repro.out.string(), "--out");
      repro.jobs = parse_jobs(repro_jobs);
    }
    if (*sweep_cmd) {
      require(sweep_file->count() > 0, "sweep", "the sweep file", sweep_usage);
      require(sweep_out->count() > 0, "sweep", "--out DIR", sweep_usage);
      check_not_empty(sweep_file, sweep.file.string(), "sweep file");
      check_not_empty(sweep_out, sweep.out.string(), "--out");
      sweep.jobs = parse_jobs(sweep_jobs);
    }
    if (*merge_cmd) {
      const std::string usage = "blowout merge --out DIR SHARD_DIR...";
      require(merge_out_opt->count() > 0, "merge", "--out DIR", usage);
      require(merge_in_opt->count() > 0, "merge", "the shard directories", usage);
      check_not_empty(merge_out_opt, merge_out, "--out");
      for (const auto& d : merge_in)
        if (d.empty()) throw InputError("shard directory: empty path");
    }
    if (*run) return cmd_run(file, sets, out, quiet);
    if (*tyre_cmd) return cmd_tyre(file, sets, tyre);
    if (*plot_cmd) return cmd_plot(plot);
    if (*check) {
      const Scenario s = load_run_scenario(file, sets);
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
      if (sweep_shard->count() > 0) parse_shard(shard, sweep.shard_index, sweep.shard_count);
      sweep.progress_bar = isatty(STDERR_FILENO);
      sweep.stop = &g_stop;
      catch_stop_signals();
      const SweepReport r = run_sweep(sweep, std::cerr);
      if (r.interrupted) {
        const int sig = g_signal;
        std::cerr << "blowout: interrupted (" << (sig == SIGTERM ? "SIGTERM" : "SIGINT")
                  << "): " << r.skipped + r.ok + r.failed << " of " << r.in_shard
                  << " cases recorded in " << (sweep.out / "results.csv").string()
                  << "; continue with: " << resume_command(sweep) << "\n";
        return 128 + (sig == SIGTERM ? SIGTERM : SIGINT);
      }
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
      if (list_columns) {
        std::cout << timeseries_columns_md();
        return 0;
      }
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
