#pragma once
// Run outputs: timeseries.csv, summary.json, scenario.resolved.toml, and the printed
// summary. Files are written to a temporary name and renamed into place.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "blowout/params.hpp"
#include "blowout/simulator.hpp"

namespace blowout {

// The CSV header (one name a column, unit in the name) and one row a sample.
std::vector<std::string> timeseries_columns();
// Each column with what it holds, in order (for `blowout defaults --columns` and the docs).
std::vector<std::pair<std::string, std::string>> timeseries_column_docs();
// The same as a Markdown list (docs/conventions.md holds it).
std::string timeseries_columns_md();
std::string timeseries_csv(const std::vector<Sample>& samples);
// The same table as numbers in full precision, column after column, into out, which
// holds samples.size() * timeseries_column_count() values: the value of column c at
// sample i is out[c * samples.size() + i] (the Python module's arrays).
void timeseries_table(const std::vector<Sample>& samples, double* out);
std::size_t timeseries_column_count();

// The metrics of docs/model.md section 13 as JSON, under their names (lane_exit_time_s is
// null when the car stays in its lane).
nlohmann::ordered_json metrics_json(const Metrics& m);

// summary.json of one run: scenario name, version, the metrics and, when there are some,
// its warnings (the scenario's, then the run's: "warnings", a list of strings).
std::string summary_json(const Scenario& s, const Metrics& m,
                         const std::vector<std::string>& warnings);
std::string summary_json(const Scenario& s, const Metrics& m);

// A short human-readable table (m, deg, deg/s, s, km/h).
std::string summary_text(const Scenario& s, const Metrics& m);

// One line naming the case: burst tyre, braking, controller.
std::string case_label(const Scenario& s);

// Creates dir (and parents) and checks that a file can be written there; an
// InputError says why not. Returns true when the directory was created here.
bool prepare_output_dir(const std::filesystem::path& dir);

// Writes text to path through a temporary file in the same directory and a rename.
void write_file_atomic(const std::filesystem::path& path, const std::string& text);

// The road's centre line and lane edges every metre from s = -10 m to s_max + 20 m
// (road.csv: s_m, x_m, y_m, heading_rad, curvature_1pm, left_x_m, left_y_m, right_x_m,
// right_y_m).
std::string road_csv(const Scenario& s, double s_max);

// Writes the outputs of a run into dir (scenario.resolved.toml, timeseries.csv, road.csv,
// summary.json); summary.json lists the warnings given (the scenario's and the run's).
void write_run_outputs(const std::filesystem::path& dir, const Scenario& s, const RunResult& r,
                       const std::vector<std::string>& warnings);
// The same with the run's own warnings (r.warnings) only.
void write_run_outputs(const std::filesystem::path& dir, const Scenario& s, const RunResult& r);
// The files write_run_outputs() writes.
inline constexpr const char* kRunOutputFiles[] = {"scenario.resolved.toml", "timeseries.csv",
                                                  "road.csv", "summary.json"};

}  // namespace blowout
