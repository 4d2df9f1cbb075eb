// The toml++ implementation (parser, formatters), compiled with the checks of
// src/toml.hpp.
#define TOML_IMPLEMENTATION 1
#include "toml.hpp"

namespace blowout::detail {

void toml_check_failed(const char* what) {
  throw TomlInternalError(std::string("the TOML reader's internal check failed (") + what + ")");
}

}  // namespace blowout::detail
