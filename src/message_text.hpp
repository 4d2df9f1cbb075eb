#pragma once
// Internal: text echoed in messages, and the UTF-8 checks behind it.
#include <cstddef>
#include <string>
#include <string_view>

namespace blowout::detail {

// Text echoed in a message: control characters and DEL as \uXXXX (no terminal escape
// codes), bytes that are not UTF-8 as \xNN, cut after about max bytes with "...".
std::string shown(std::string_view text, std::size_t max = 80);

// The length of the UTF-8 sequence at s[i], 0 if it is not one; is_utf8: all of s is.
std::size_t utf8_length(std::string_view s, std::size_t i);
bool is_utf8(std::string_view s);

}  // namespace blowout::detail
