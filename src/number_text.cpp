#include "number_text.hpp"

#include <locale.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>
#include <system_error>

namespace blowout::detail {

NumberText parse_number(std::string_view s, double& value) {
  std::string_view t = s;
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);  // from_chars takes '-' only
  if (t.empty() || t.front() == '+' || (s.front() == '+' && t.front() == '-'))
    return NumberText::NotANumber;
  double x = 0.0;
  auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
  if (end != t.data() + t.size()) return NumberText::NotANumber;
  if (ec == std::errc::result_out_of_range) {
    // Too large, or too small: the latter reads as the nearest double (0 or subnormal).
    static const locale_t c_locale = ::newlocale(LC_ALL_MASK, "C", locale_t{});
    x = ::strtod_l(std::string(t).c_str(), nullptr, c_locale);
    if (!std::isfinite(x)) return NumberText::OutOfRange;
  } else if (ec != std::errc()) {
    return NumberText::NotANumber;
  } else if (!std::isfinite(x)) {
    return NumberText::NotFinite;  // from_chars reads "nan" and "inf" too
  }
  value = x;
  return NumberText::Ok;
}

std::string shortest(double v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v + 0.0);
  return std::string(buf, end);
}

}  // namespace blowout::detail
