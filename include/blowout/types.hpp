#pragma once
// Wheel indexing and small shared types. Conventions: docs/conventions.md.
#include <array>
#include <string_view>

// For the small functions of the derivative's inner loops that the compiler would
// otherwise call (measured: docs/performance.md).
#define BLOWOUT_INLINE [[gnu::always_inline]] inline

namespace blowout {

// Wheel order everywhere (arrays, columns, files): FL, FR, RL, RR.
inline constexpr int kWheels = 4;
inline constexpr int kFL = 0, kFR = 1, kRL = 2, kRR = 3;
// Marks "no wheel" (no blow-out).
inline constexpr int kNoWheel = -1;

template <class T>
using PerWheel = std::array<T, kWheels>;

inline constexpr std::array<std::string_view, kWheels> kWheelNames{"FL", "FR", "RL", "RR"};
// Lower-case suffixes used in CSV columns (omega_fl_radps, ...).
inline constexpr std::array<std::string_view, kWheels> kWheelSuffix{"fl", "fr", "rl", "rr"};

constexpr bool is_front(int wheel) {
  return wheel < 2;
}
constexpr bool is_left(int wheel) {
  return wheel % 2 == 0;
}
// The wheel on the other side of the same axle (FL <-> FR, RL <-> RR).
constexpr int mirror_wheel(int wheel) {
  return wheel < 0 ? wheel : (wheel ^ 1);
}

}  // namespace blowout
