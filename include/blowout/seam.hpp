#pragma once
// What the seams share (the tyre models, tyre_models.hpp; the drivers, drivers/driver.hpp;
// the control laws, control/laws.hpp): a std::variant whose alternatives each name the
// choice they are (a tag: their kModel or kType), built from the scenario's choice.
#include <array>
#include <cstddef>
#include <optional>
#include <type_traits>
#include <utility>
#include <variant>

#include "blowout/fields.hpp"

namespace blowout {

// The tags (the values of their choices) of V's alternatives, in V's order: tag_of's
// answer for each alternative T, a lambda []<class T>() { return T::kModel; }.
template <class V, class F>
constexpr auto alternative_tags(F tag_of) {
  return [&]<std::size_t... I>(std::index_sequence<I...>) {
    return std::array{tag_of.template operator()<std::variant_alternative_t<I, V>>()...};
  }
  (std::make_index_sequence<std::variant_size_v<V>>());
}

// The seams' check: the tags and the choices' values are the same set, each once; a
// choice `unmatched` (open_loop: no driver), when given, is a choice once and no tag.
template <class E, std::size_t M, std::size_t N>
constexpr bool choices_match_alternatives(const std::array<E, M>& tags,
                                          const Choice<E> (&choices)[N],
                                          std::optional<std::type_identity_t<E>> unmatched = {}) {
  const auto tagged = [&](E v) {
    std::size_t n = 0;
    for (const E t : tags) n += t == v;
    return n;
  };
  const auto chosen = [&](E v) {
    std::size_t n = 0;
    for (const auto& c : choices) n += c.value == v;
    return n;
  };
  if (unmatched && (chosen(*unmatched) != 1 || tagged(*unmatched) != 0)) return false;
  for (const E t : tags)
    if (tagged(t) != 1 || chosen(t) != 1) return false;
  for (const auto& c : choices)
    if (!(unmatched && c.value == *unmatched) && tagged(c.value) != 1) return false;
  return true;
}

// The index of the tag t in tags; tags.size() when it is none of them.
template <class E, std::size_t M>
constexpr std::size_t index_of_tag(const std::array<E, M>& tags, E t) {
  std::size_t i = 0;
  while (i < M && tags[i] != t) ++i;
  return i;
}

// V's alternative number `index` built in place from args; none when index is not one.
template <class V, std::size_t I = 0, class... A>
std::optional<V> make_alternative(std::size_t index, const A&... args) {
  if constexpr (I == std::variant_size_v<V>) {
    return std::nullopt;
  } else {
    if (index == I) return std::optional<V>(std::in_place, std::in_place_index<I>, args...);
    return make_alternative<V, I + 1>(index, args...);
  }
}

}  // namespace blowout
