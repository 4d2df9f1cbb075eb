#include "blowout/tyre_files.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>

#include "blowout/errors.hpp"
#include "blowout/tir.hpp"
#include "builtin_tyres.hpp"
#include "input_file.hpp"

namespace blowout {

namespace {

constexpr std::string_view kBuiltin = "builtin:";

struct Cache {
  std::mutex mutex;
  std::map<std::string, std::shared_ptr<const MagicFormulaCoeffs>, std::less<>> files;
};

Cache& cache() {
  static Cache c;
  return c;
}

}  // namespace

std::vector<std::string> builtin_tyre_files() {
  std::vector<std::string> names;
  for (const auto& f : detail::kBuiltinTyres) names.emplace_back(f.name);
  return names;
}

std::string_view builtin_tyre_text(std::string_view name) {
  for (const auto& f : detail::kBuiltinTyres)
    if (f.name == name) return f.text;
  return {};
}

std::shared_ptr<const MagicFormulaCoeffs> load_tyre_file(const std::string& path) {
  // The key: the builtin name, or the file's path and text (a file that changed is read
  // again).
  const bool builtin = path.rfind(kBuiltin, 0) == 0;
  std::string text;
  if (!builtin) {
    text = detail::read_input_file(path, "tyre property file");
  }
  const std::string key = builtin ? path : path + '\n' + text;
  Cache& c = cache();
  const std::lock_guard lock(c.mutex);
  if (auto it = c.files.find(key); it != c.files.end()) return it->second;
  std::vector<std::string> warnings;
  MagicFormulaCoeffs coeffs;
  if (builtin) {
    const std::string_view name = std::string_view(path).substr(kBuiltin.size());
    const std::string_view text = builtin_tyre_text(name);
    if (text.empty()) {
      std::string names;
      for (const auto& n : builtin_tyre_files()) names += (names.empty() ? "" : ", ") + n;
      throw InputError(path + ": no such shipped tyre file; shipped: " + names);
    }
    coeffs = parse_tir(text, "data/tyres/" + std::string(name), &warnings);
  } else {
    coeffs = parse_tir(text, path, &warnings);
  }
  for (const auto& w : warnings) std::cerr << "blowout: warning: " << w << "\n";
  auto p = std::make_shared<const MagicFormulaCoeffs>(coeffs);
  c.files.emplace(key, p);
  return p;
}

}  // namespace blowout
