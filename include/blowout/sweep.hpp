#pragma once
// Parameter sweeps: a base scenario, grids and random draws of any scenario key, run
// on threads, in shards, resumable; results as one CSV row a case.
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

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
};

// Reads and validates a sweep file (every case's scenario) without running it; returns
// its number of cases. Bad input: InputError.
long check_sweep(const std::filesystem::path& file);

// Parses "I/N" (1 <= I <= N); an InputError says what is wrong.
void parse_shard(const std::string& text, int& index, int& count);

struct SweepReport {
  long total = 0;  // cases in the whole sweep
  long in_shard = 0;
  long skipped = 0;  // already done (resume)
  long ok = 0, failed = 0;
};

// Runs the sweep (or its shard) and writes DIR/results.csv and DIR/sweep.json.
SweepReport run_sweep(const SweepOptions& options, std::ostream& progress);

// Joins the results of shards (directories written by run_sweep --shard) into out.
// Returns the number of cases merged; a case missing or given twice is an InputError.
long merge_sweeps(const std::vector<std::filesystem::path>& shards,
                  const std::filesystem::path& out);

}  // namespace blowout
