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
// sample at t = 0 and follows rate() between samples. DriverModelType below is this list
// as a concept: Driver's alternatives must satisfy it.
//
// Adding a driver (docs/model.md, "Adding a driver"): a header under drivers/ with such a
// struct (a source file of it in CMakeLists.txt's blowout_model) and its alternative in
// Driver below; its DriverModel and its name in params.hpp's kDriverModelChoices; its
// keys in DriverParams' field list. Nothing else: the simulator
// and the run bounds dispatch by these names (a choice without its alternative, or an
// alternative without its choice, does not compile).
#include <array>
#include <concepts>
#include <cstddef>
#include <optional>
#include <utility>
#include <variant>

#include "blowout/drivers/path_follower.hpp"
#include "blowout/params.hpp"
#include "blowout/seam.hpp"

namespace blowout {

// What the simulator asks of a driver (the list above).
template <class D>
concept DriverModelType = requires(D d, const D cd, double t, const StateVec& x, double delta) {
  { D::kModel } -> std::convertible_to<DriverModel>;
  requires std::constructible_from<D, const DriverParams&, const Model&, const Road&,
                                   const BlowoutParams&>;
  d.sample(t, x);
  { cd.command() } -> std::convertible_to<double>;
  { cd.rate(delta) } -> std::convertible_to<double>;
  { cd.applied(delta) } -> std::convertible_to<double>;
};

// The drivers' variant: an alternative that is not a DriverModelType fails here, naming
// the member it lacks.
template <DriverModelType... D>
using DriverVariant = std::variant<D...>;

using Driver = DriverVariant<PathFollower>;

// Each alternative's DriverModel, in Driver's order.
inline constexpr auto kDriverModels = alternative_tags<Driver>([]<class T>() { return T::kModel; });
static_assert(choices_match_alternatives(kDriverModels, kDriverModelChoices, DriverModel::OpenLoop),
              "kDriverModelChoices (less open_loop) and Driver must name the same drivers, each "
              "once");

// The scenario's driver; none for the open-loop steer input (the one choice without an
// alternative, above).
inline std::optional<Driver> make_driver(const DriverParams& p, const Model& md, const Road& road,
                                         const BlowoutParams& b) {
  return make_alternative<Driver>(index_of_tag(kDriverModels, p.model), p, md, road, b);
}

}  // namespace blowout
