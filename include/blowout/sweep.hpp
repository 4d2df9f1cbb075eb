#pragma once
// Parameter sweeps: a base scenario, grids and random draws of any scenario key, run
// on threads, in shards, resumable; results as one CSV row a case.
#include <atomic>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"

namespace blowout {

struct SweepOptions {
  std::filesystem::path file;  // the sweep file (TOML)
  std::filesystem::path out;   // output directory
  int jobs = 0;                // threads; 0: all cores
  int shard_index = 1;         // 1..shard_count
  int shard_count = 1;
  bool resume = false;
  bool save_timeseries = false;
  bool progress_bar = false;  // a bar on a terminal; plain lines otherwise
  // Set (by a signal handler, say): no more cases are started; the running ones finish,
  // their rows are written and results.csv is left sorted (SweepReport::interrupted).
  const std::atomic<bool>* stop = nullptr;
};

// Reads and validates a sweep file (every case's scenario) without running it; returns
// its number of cases. Bad input: InputError.
long check_sweep(const std::filesystem::path& file);

// Parses "I/N" (1 <= I <= N); an InputError says what is wrong.
void parse_shard(const std::string& text, int& index, int& count);

// "blowout sweep FILE --out DIR [--shard I/N] [--save-timeseries] --resume": the command
// that continues the sweep of these options.
std::string resume_command(const SweepOptions& options);

// Joins a case's warnings in its warnings cell of results.csv.
inline constexpr const char* kWarningSeparator = " | ";

struct SweepReport {
  long total = 0;  // cases in the whole sweep
  long in_shard = 0;
  long skipped = 0;  // already done (resume)
  long ok = 0, failed = 0;
  bool interrupted = false;  // stopped by SweepOptions::stop before every case ran
  // The cases run (not those done before) that warned (scenario_warnings, then
  // RunResult::warnings; results.csv's warnings column holds each case's): how many, the
  // first kWarnedCasesNamed of them in case order, and the first one's first warning.
  // run_sweep says so in one line on its progress stream.
  static constexpr std::size_t kWarnedCasesNamed = 5;
  long warned = 0;
  std::vector<long> warned_cases;
  std::string first_warning;
};

// Runs the sweep (or its shard) and writes DIR/results.csv and DIR/sweep.json. Bad
// input, or a failure to write the outputs (the sweep stops; --resume continues it), is
// an InputError. Inside: parse_sweep (the file to its cases), run_cases (threads to rows
// in case order), both in src/sweep.cpp.
SweepReport run_sweep(const SweepOptions& options, std::ostream& progress);

// Joins the results of shards (directories written by run_sweep --shard) into out.
// Returns the number of cases merged; a case missing or given twice is an InputError.
long merge_sweeps(const std::vector<std::filesystem::path>& shards,
                  const std::filesystem::path& out);

// The sweep file's results without writing any file: the text of its results.csv (every
// case, in case order), run on jobs threads (0: all cores; at most kMaxJobs). For the
// Python module. When *stop is set, no more cases start and the text has only the rows
// of the cases that ran (the caller drops it). Relative paths in the file (a base, a .tir
// file) are found beside it, or in *relative_to when given (a sweep built from Python
// dicts: the working directory, as a run's).
// runs: when given, every case that ran is recorded (its timeseries) and appended to
// it, in case order: a failed case has none.
struct SweepCaseRun {
  long k = -1;        // the case
  Scenario scenario;  // as run (named NAME#k)
  RunResult result;   // with its samples
};
std::string sweep_results_csv(const std::filesystem::path& file, int jobs,
                              const std::atomic<bool>* stop = nullptr,
                              const std::filesystem::path* relative_to = nullptr,
                              std::vector<SweepCaseRun>* runs = nullptr);

}  // namespace blowout
