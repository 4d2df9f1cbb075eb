#pragma once
// The driver seam: the closed-loop drivers, chosen by value (driver.model; "open_loop" is
// no driver: the steer input of [driver.steer]). The simulator asks a driver only what
// this concept lists, through std::visit on a variant (no virtual call, no allocation):
//
//   struct D {
//     static constexpr DriverModel kModel;  // its driver.model
//     D(const DriverParams&, const Model&, const Road&, const BlowoutParams&);
//     // A sample at time t (every driver.sample_time_s from t = 0, zero-order hold: the
//     // simulator and the run bounds take the period from that key): the new command
//     // from the state x.
//     void sample(double t, const StateVec& x);
//     double command() const;            // the steer angle commanded, rad
//     double rate(double delta) const;   // d(delta)/dt of the arm at the angle delta
//     double applied(double delta) const;  // the angle the wheels get at delta
//   };
//
// The steer angle delta is a state of the simulation: it starts at command() after the
// sample at t = 0 and follows rate() between samples.
//
// Adding a driver (docs/model.md, "Adding a driver"): a header under drivers/ with such a
// struct (a source file of it in CMakeLists.txt's blowout_model) and its alternative in
// Driver below; its DriverModel and its name in params.hpp's kDriverModelChoices; its
// keys in DriverParams' field list. Nothing else: the simulator
// and the run bounds dispatch by these names (a choice without its alternative, or an
// alternative without its choice, does not compile).
#include <array>
#include <cstddef>
#include <optional>
#include <utility>
#include <variant>

#include "blowout/drivers/path_follower.hpp"
#include "blowout/params.hpp"

namespace blowout {

using Driver = std::variant<PathFollower>;

namespace detail {

// Every choice of driver.model but open_loop has its alternative, every alternative its
// choice, each once.
template <std::size_t... I>
constexpr bool every_driver_choice_has_its_model(std::index_sequence<I...>) {
  constexpr DriverModel models[] = {std::variant_alternative_t<I, Driver>::kModel...};
  constexpr DriverModel no_driver = DriverModel::OpenLoop;
  return choices_match_alternatives(models, kDriverModelChoices, &no_driver);
}
static_assert(
    every_driver_choice_has_its_model(std::make_index_sequence<std::variant_size_v<Driver>>()),
    "kDriverModelChoices (less open_loop) and Driver must name the same drivers, each once");

template <std::size_t I = 0>
std::optional<Driver> make_driver(const DriverParams& p, const Model& md, const Road& road,
                                  const BlowoutParams& b) {
  if constexpr (I == std::variant_size_v<Driver>) {
    return std::nullopt;  // open_loop (every other choice has its alternative, above)
  } else {
    if (p.model == std::variant_alternative_t<I, Driver>::kModel)
      return std::optional<Driver>(std::in_place, std::in_place_index<I>, p, md, road, b);
    return make_driver<I + 1>(p, md, road, b);
  }
}

}  // namespace detail

// The scenario's driver; none for the open-loop steer input.
inline std::optional<Driver> make_driver(const DriverParams& p, const Model& md, const Road& road,
                                         const BlowoutParams& b) {
  return detail::make_driver(p, md, road, b);
}

}  // namespace blowout
