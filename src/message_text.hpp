#pragma once
// Internal: text echoed in messages, the UTF-8 checks behind it, and trimming.
#include <cstddef>
#include <string>
#include <string_view>

namespace blowout::detail {

// Text echoed in a message: control characters, DEL and the characters that show nothing
// (zero-width spaces, direction marks, a byte-order mark ...) as \uXXXX (no terminal escape
// codes), bytes that are not UTF-8 as \xNN, cut after about max bytes with "...".
std::string shown(std::string_view text, std::size_t max = 80);

// The length of the UTF-8 sequence at s[i], 0 if it is not one; is_utf8: all of s is.
std::size_t utf8_length(std::string_view s, std::size_t i);
bool is_utf8(std::string_view s);

// s without the characters of `blanks` at either end (the readers differ in which they
// strip: a .tir line also a form feed, a --set only spaces).
constexpr std::string_view trim(std::string_view s, std::string_view blanks = " \t\r") {
  const std::size_t b = s.find_first_not_of(blanks);
  if (b == std::string_view::npos) return {};
  return s.substr(b, s.find_last_not_of(blanks) - b + 1);
}

}  // namespace blowout::detail
