#pragma once
// Internal: the TOML side of scenario loading, shared by `run`, `check` and sweeps.
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "blowout/params.hpp"
#include "message_text.hpp"
#include "number_text.hpp"
#include "toml.hpp"

namespace blowout::detail {

// A scenario document being assembled: the TOML tree and, for values that did not come
// from a file (command-line --set, sweep points), where they came from.
struct TomlDoc {
  toml::table root;
  std::map<std::string, std::string, std::less<>> origins;  // dotted key -> location
  std::string default_name = "paper-default";
  // When not empty: where a key is named whose node has neither an origin nor a place in
  // a file (a sweep's copy of its base file: toml++ copies no source), not "<input>".
  std::string fallback_origin;
};

// Parses a TOML file (`what` names it in messages); a file that cannot be read
// (read_input_file) or malformed TOML is an InputError.
toml::table read_toml_file(const std::string& path, std::string_view what = "scenario file");

// Parses TOML text; `path` names it in messages. Malformed TOML (and input that trips
// the TOML reader's own checks, src/toml.hpp) is an InputError.
toml::table parse_toml_text(std::string_view text, const std::string& path);

// The entries of a table of scenario keys, each written "section.key" = v (quoted) or
// section.key = v (a dotted key, which TOML makes nested tables): the dotted scenario key
// and its node, in file order. A table is descended into unless its path is a key of the
// schema (whose value may itself be a table, such as a sweep's range).
std::vector<std::pair<std::string, const toml::node*>> scenario_entries(const toml::table& t);

// Sets the dotted key to value (tables along the way are created), remembering origin.
void set_value(TomlDoc& doc, std::string_view key, const toml::node& value, std::string origin);

// Parses `section.key=value` (value as a TOML value; a bare word is a string).
void apply_set(TomlDoc& doc, const std::string& expr);

// Validates the document against the schema and builds the scenario.
Scenario scenario_from(const TomlDoc& doc);

// check_run_bounds (limits.hpp) with the message located where the document gave the key
// (a --set first, then another origin, then the file's line): what load_run_scenario
// checks.
// When neither key has a place of its own in doc (a sweep's copy of a base file keeps no
// lines), the error is named at doc.fallback_origin, if it has one.
void check_run_bounds_in(const TomlDoc& doc, const Scenario& s);

// The range of a key that takes only whole numbers (a count, such as
// controller.detect_samples), or null.
const Range* whole_number_range(std::string_view key);

// Where a node sits ("file:line:col"), or its recorded origin (that of the key, of the
// table it is in, or of a key inside it).
// The node of a dotted key (tables only, no [index]); null when the document lacks it.
const toml::node* node_at(const toml::table& root, std::string_view key);
const std::string* origin_of(const TomlDoc& doc, std::string_view key);
std::string location(const TomlDoc& doc, std::string_view key, const toml::node& node);
std::string location_of(const toml::source_region& src);

// A node's value on one line of at most 80 characters, for messages.
std::string repr(const toml::node& node);
std::string type_name(const toml::node& node);

}  // namespace blowout::detail
