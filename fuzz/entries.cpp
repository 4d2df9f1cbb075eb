#include "entries.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "blowout/errors.hpp"
#include "blowout/scenario.hpp"
#include "blowout/sweep.hpp"
#include "blowout/tir.hpp"
#include "scenario_toml.hpp"

namespace blowout::fuzz {

namespace {

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::abort();
}

// Runs f; an InputError is the expected answer to bad input, anything else a finding.
template <class F>
int guarded(F&& f) {
  try {
    f();
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    finding(std::string("unexpected exception: ") + e.what());
  } catch (...) {
    finding("unexpected exception of an unknown type");
  }
  return 0;
}

// The resolved text of s must load back into the same resolved text.
void round_trip(const Scenario& s) {
  const std::string first = resolved_toml(s);
  std::string second;
  try {
    detail::TomlDoc doc;
    doc.root = detail::parse_toml_text(first, "resolved.toml");
    second = resolved_toml(detail::scenario_from(doc));
  } catch (const InputError& e) {
    finding(std::string("the resolved scenario does not load: ") + e.what() + "\n" + first);
  }
  if (second != first)
    finding("the resolved scenario loads differently:\n" + first + "\n" + second);
}

std::string text_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace

int scenario(const std::uint8_t* data, std::size_t size) {
  return guarded([&] {
    detail::TomlDoc doc;
    doc.root = detail::parse_toml_text(text_of(data, size), "fuzz.toml");
    round_trip(detail::scenario_from(doc));
  });
}

int sweep(const std::uint8_t* data, std::size_t size) {
  const std::string text = text_of(data, size);
  // Ranges of many points validate a scenario per point: slow, not interesting.
  try {
    const toml::table t = detail::parse_toml_text(text, "fuzz-sweep.toml");
    if (const toml::table* grid = t["grid"].as_table())
      for (const auto& [key, node] : detail::scenario_entries(*grid))
        if (const toml::table* range = node->as_table())
          if (const auto* c = range->get("count"); c && c->is_integer() && c->value_or(0) > 1000)
            return 0;
  } catch (const InputError&) {
  }
  // The file, in a folder of this process removed when it ends.
  struct Dir {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("blowout-fuzz-" + std::to_string(::getpid()));
    Dir() { std::filesystem::create_directories(path); }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir dir;
  const std::filesystem::path file = dir.path / "sweep.toml";
  std::ofstream(file, std::ios::binary | std::ios::trunc) << text;
  return guarded([&] { check_sweep(file); });
}

int set(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> exprs(1);
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == 0)
      exprs.emplace_back();
    else
      exprs.back() += static_cast<char>(data[i]);
  }
  return guarded([&] {
    detail::TomlDoc doc;
    for (const auto& e : exprs) detail::apply_set(doc, e);
    round_trip(detail::scenario_from(doc));
  });
}

int tir(const std::uint8_t* data, std::size_t size) {
  return guarded([&] {
    std::vector<std::string> warnings;
    parse_tir(text_of(data, size), "fuzz.tir", &warnings);
  });
}

Entry entry(std::string_view name) {
  if (name == "scenario") return scenario;
  if (name == "sweep") return sweep;
  if (name == "set") return set;
  if (name == "tir") return tir;
  return nullptr;
}

}  // namespace blowout::fuzz
