#pragma once
// Internal: a number written in a text file (a .tir value, a points-file field), read
// the same way by every reader that is not TOML.
#include <string>
#include <string_view>

namespace blowout::detail {

enum class NumberText {
  Ok,          // value holds it (a value below the smallest double reads as 0 or subnormal)
  NotANumber,  // not a decimal number as a whole (also "+-1", "0x10", "1,5")
  NotFinite,   // "nan", "inf", "infinity" (any case, signed)
  OutOfRange,  // a number beyond the range of a double (about 1.8e308 in magnitude)
};

// The whole of s as a finite double: an optional sign ('+' or '-'), digits with an
// optional '.', an optional exponent; '.' whatever the locale.
NumberText parse_number(std::string_view s, double& value);

// The shortest text that reads back as the same double ("-0" printed as "0"): what every
// message quotes of a number it did not read as text.
std::string shortest(double v);

// What every reader says of a number beyond a double's range (after the value it quotes).
inline constexpr const char* kBeyondDouble =
    " is out of the range of a double (at most about 1.8e308 in magnitude)";

}  // namespace blowout::detail
