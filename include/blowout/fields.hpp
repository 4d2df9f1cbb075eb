#pragma once
// The vocabulary of the parameter field lists (params.hpp): the allowed interval of a
// number and the named values of a choice. Each parameter struct lists its fields once,
// in a static `fields(self, visitor)` beside them; loading, validation, the resolved
// echo, `blowout defaults` and the list of valid keys are visitors of those lists.
#include <cstdio>
#include <limits>
#include <string>
#include <string_view>

namespace blowout {

// The allowed interval of a number.
struct Range {
  double lo, hi;
  bool lo_incl, hi_incl;
  bool whole = false;  // a count: written without a fraction (scenario.cpp checks it)
  constexpr bool contains(double v) const {
    return (lo_incl ? v >= lo : v > lo) && (hi_incl ? v <= hi : v < hi);
  }
  // "> 0", ">= 0", "in [0, 1]", "a finite number".
  std::string describe() const {
    constexpr double inf = std::numeric_limits<double>::infinity();
    auto plain = [](double v) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", v);
      return std::string(buf);
    };
    if (lo == -inf && hi == inf) return "a finite number";
    if (hi == inf) return std::string(lo_incl ? ">= " : "> ") + plain(lo);
    if (lo == -inf) return std::string(hi_incl ? "<= " : "< ") + plain(hi);
    return std::string(whole ? "a whole number in " : "in ") + (lo_incl ? "[" : "(") + plain(lo) +
           ", " + plain(hi) + (hi_incl ? "]" : ")");
  }
};
inline constexpr double kInfinity = std::numeric_limits<double>::infinity();
inline constexpr Range kAnyNumber{-kInfinity, kInfinity, false, false};
inline constexpr Range kPositive{0.0, kInfinity, false, false};
inline constexpr Range kNonNegative{0.0, kInfinity, true, false};
inline constexpr Range kUnitInterval{0.0, 1.0, true, true};
inline constexpr Range kSlipLimit{0.0, 1.0, true, false};
inline constexpr Range kSteerLimit{0.0, 1.5707963267948966, false, false};
// The fallback of an optional value that has none (written as "unset").
inline constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
inline constexpr Range kOpenUnit{0.0, 1.0, false, false};
inline constexpr Range kReapplyStep{0.0, 1.0, false, true};
inline constexpr Range kCount{1.0, 1000.0, true, true, true};

// One named value of an enumeration, as written in files.
template <class E>
struct Choice {
  std::string_view name;
  E value;
};

template <class E, std::size_t N>
constexpr std::string_view name_of(const Choice<E> (&choices)[N], E value) {
  for (const auto& c : choices)
    if (c.value == value) return c.name;
  return "?";
}

// "\"a\", \"b\", \"c\"": the allowed names, for messages and comments.
template <class E, std::size_t N>
std::string allowed(const Choice<E> (&choices)[N]) {
  std::string s;
  for (const auto& c : choices) s += (s.empty() ? "\"" : ", \"") + std::string(c.name) + "\"";
  return s;
}

}  // namespace blowout
