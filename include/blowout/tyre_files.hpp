#pragma once
// Tyre property files for the scenario loader: a .tir path, or builtin:NAME for a file
// shipped in data/tyres/ (compiled into the library, so that presets need no data
// directory at run time).
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "blowout/magic_formula.hpp"

namespace blowout {

// The coefficients of a .tir file, read and checked once per process and file (later
// calls with the same path return the same coefficients; thread-safe). Its warnings
// (unused sections, unmodelled keys) go to stderr, once. Bad input: InputError.
std::shared_ptr<const MagicFormulaCoeffs> load_tyre_file(const std::string& path);

// The names of the shipped files (use them as builtin:NAME).
std::vector<std::string> builtin_tyre_files();

// The text of a shipped file, or empty when there is none of that name.
std::string_view builtin_tyre_text(std::string_view name);

}  // namespace blowout
