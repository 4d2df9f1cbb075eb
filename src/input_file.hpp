#pragma once
// Internal: the one reader of every input file (scenario and sweep files, .tir files,
// tyre points CSV): a regular file (after symlinks) of at most kMaxInputBytes, or an
// InputError "PATH: cannot read WHAT: why". A named pipe, a device or a socket is
// refused before it is opened, so nothing blocks and nothing reads without end.
#include <cstddef>
#include <string>
#include <string_view>

namespace blowout::detail {

inline constexpr std::size_t kMaxInputBytes = std::size_t{16} << 20;  // 16 MB

// The whole text of the file at `path`; `what` names it in messages ("scenario file").
std::string read_input_file(const std::string& path, std::string_view what);

}  // namespace blowout::detail
