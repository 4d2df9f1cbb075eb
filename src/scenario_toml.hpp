#pragma once
// Internal: the TOML side of scenario loading, shared by `run`, `check` and sweeps.
#include <toml++/toml.h>

#include <map>
#include <string>
#include <string_view>

#include "blowout/params.hpp"

namespace blowout::detail {

// A scenario document being assembled: the TOML tree and, for values that did not come
// from a file (command-line --set, sweep points), where they came from.
struct TomlDoc {
  toml::table root;
  std::map<std::string, std::string, std::less<>> origins;  // dotted key -> location
  std::string default_name = "paper-default";
};

// Parses a TOML file; a missing file or malformed TOML is an InputError.
toml::table read_toml_file(const std::string& path);

// Sets the dotted key to value (tables along the way are created), remembering origin.
void set_value(TomlDoc& doc, std::string_view key, const toml::node& value, std::string origin);

// Parses `section.key=value` (value as a TOML value; a bare word is a string).
void apply_set(TomlDoc& doc, const std::string& expr);

// Validates the document against the schema and builds the scenario.
Scenario scenario_from(const TomlDoc& doc);

// Where a node sits ("file:line:col"), or its recorded origin.
std::string location(const TomlDoc& doc, std::string_view key, const toml::node& node);
std::string location_of(const toml::source_region& src);

// The shortest text that reads back as the same double ("-0" printed as "0").
std::string shortest(double v);

// A node's value as a short string, for messages.
std::string repr(const toml::node& node);
std::string type_name(const toml::node& node);

}  // namespace blowout::detail
