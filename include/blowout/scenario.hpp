#pragma once
// Scenario files (TOML): loading with validation, command-line overrides, and the
// resolved echo. One field list (src/scenario.cpp) drives all of them.
#include <string>
#include <string_view>
#include <vector>

#include "blowout/errors.hpp"
#include "blowout/params.hpp"

namespace blowout {

// Loads a scenario: the paper configuration, overridden by the file (when path is
// not empty), then by each `section.key=value` expression in order. Its warnings
// (scenario_warnings) are appended to *warnings, or printed to stderr when it is null.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& sets,
                       std::vector<std::string>* warnings);
Scenario load_scenario(const std::string& path, const std::vector<std::string>& sets = {});
// The same, and the run's bounds (check_run_bounds in limits.hpp, which simulate() applies
// too) checked with the place the file or a --set gave the key: what `blowout run` and
// `blowout check` load.
Scenario load_run_scenario(const std::string& path, const std::vector<std::string>& sets,
                           std::vector<std::string>* warnings);
Scenario load_run_scenario(const std::string& path, const std::vector<std::string>& sets = {});

// The scenario as a TOML document with every parameter, unit and meaning: loading it
// gives back the same scenario, bit for bit.
std::string resolved_toml(const Scenario& s);

// What is legal but surely not meant: a stop speed at or above the initial speed, a
// blow-out onset at or after the end of the run, a steer angle beyond 1 rad. One line
// each; load_scenario prints them to stderr ("blowout: warning: ..."). A sweep puts them
// in its case's warnings cell, the Python module in Result.warnings.
std::vector<std::string> scenario_warnings(const Scenario& s);

// Text for the terminal: control characters and DEL written as \uXXXX, so that a name
// or value cannot carry terminal escape codes.
std::string terminal_safe(std::string_view text);

// Every leaf key of the schema, dotted ("vehicle.mass_kg"), in schema order.
std::vector<std::string> scenario_keys();

// Names used in files and outputs.
std::string_view wheel_name(int wheel);  // "FL".."RR", "none"
std::string_view controller_name(ControllerType t);
std::string_view allocation_name(Allocation a);
std::string_view method_name(Method m);

}  // namespace blowout
