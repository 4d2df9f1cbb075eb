#pragma once
// The main job: the paper's study (docs/model.md) and the sets beyond it (a wet road; the
// burst tyre's friction; tyre models and a flat tyre's drag; a driver in the loop on real
// roads), run as one report: every case's outputs, summary tables and figures.
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "blowout/simulator.hpp"

namespace blowout {

// One case of the report: scenario overrides of the paper configuration, or of a shipped
// scenario.
struct ReproCase {
  std::string id;       // directory name, e.g. "fl-brake-smc"
  std::string section;  // report section: "paper", "paper-nobrake", "wet", "friction", "tyres",
                        // "driver"
  std::string label;    // legend text, e.g. "paper SMC"
  std::vector<std::string> overrides;  // scenario overrides, `section.key=value`
  std::string base = {};  // the scenario overridden (builtin:manoeuvres/...); empty: the paper's
};

// The full case list of `blowout reproduce`, in report order.
std::vector<ReproCase> reproduction_cases();

struct ReproOptions {
  std::filesystem::path out;
  std::vector<std::string> only;  // case ids to run (empty: all)
  int jobs = 0;                   // threads; 0: all cores
  bool plots = true;
  std::string python = "/usr/bin/python3";
  std::string plot_script;  // tools/plot_reproduction.py
};

// Runs the cases, writes DIR/cases/<id>/, DIR/summary.{md,json}, DIR/index.md and the
// figures; progress goes to `progress`. Returns the number of failed cases.
int reproduce(const ReproOptions& options, std::ostream& progress);

}  // namespace blowout
