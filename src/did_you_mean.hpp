#pragma once
// Internal: the one "did you mean" hint of every unknown-name message (scenario keys,
// sweep files, case ids).
#include <span>
#include <string>
#include <string_view>

namespace blowout::detail {

// "; did you mean 'CANDIDATE'?" for the candidate closest to word by edit distance (the
// first of equally close ones), when it is a likely typo: at most max(2, |word| / 3)
// edits away. Otherwise "" (then the caller's message lists what is allowed).
std::string did_you_mean(std::string_view word, std::span<const std::string> candidates);

// The Levenshtein distance (insertions, deletions, substitutions) behind every hint.
std::size_t edit_distance(std::string_view a, std::string_view b);

}  // namespace blowout::detail
