#pragma once
// Internal: the one way blowout includes toml++ (Debian's 3.3.0 headers). Its parser is
// compiled here, in src/toml_impl.cpp, rather than taken from the shared library, so
// that its internal checks are ours: a failed TOML_ASSERT or a TOML_UNREACHABLE (inputs
// such as `[[[a]]]` or `x = [Щ]` reach them in 3.3.0) throws TomlInternalError instead
// of aborting (Debug) or running into undefined behaviour (Release). The loaders report
// it as malformed TOML. Every file that uses toml++ includes this header, never
// <toml++/toml.h>: all of them must see the same macros.
#include <stdexcept>
#include <string>

namespace blowout::detail {

// A check inside the TOML parser failed: the input is not TOML it can read.
struct TomlInternalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

[[noreturn]] void toml_check_failed(const char* what);

}  // namespace blowout::detail

#undef TOML_HEADER_ONLY
#define TOML_HEADER_ONLY 0
#undef TOML_SHARED_LIB
#define TOML_SHARED_LIB 0
#include <toml++/impl/preprocessor.h>

// preprocessor.h has defined them (TOML_ASSERT as nothing under NDEBUG, TOML_UNREACHABLE
// as __builtin_unreachable, TOML_ASSUME as __builtin_assume with clang); toml.h includes
// it only once, so these stay.
#undef TOML_ASSERT
#define TOML_ASSERT(expr) \
  ((expr) ? static_cast<void>(0) : ::blowout::detail::toml_check_failed("assertion " #expr))
#undef TOML_ASSERT_ASSUME
#define TOML_ASSERT_ASSUME(expr) TOML_ASSERT(expr)
// No optimiser assumptions (clang's __builtin_assume): a wrong one is undefined behaviour.
#undef TOML_ASSUME
#define TOML_ASSUME(...) static_assert(true)
#undef TOML_UNREACHABLE
#define TOML_UNREACHABLE ::blowout::detail::toml_check_failed("unreachable code")

#include <toml++/toml.h>
