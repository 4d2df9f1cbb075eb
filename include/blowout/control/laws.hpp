#pragma once
// Control laws: the yaw-rate error in, a yaw-moment demand out (docs/controller.md).
// Each law is one alternative of the std::variant `Law`, called with std::visit (no
// virtual call); the allocation and the per-wheel limits come after it (allocation.hpp).
// A law is a struct with
//   static constexpr ControllerType kType;  // its controller.type
//   explicit L(const ControllerParams&);    // its gains from the scenario
//   double demand(const Measurement&, const YawError&, const NominalCar&, double& s);
// (s: the law's sliding surface or its error, for the outputs). ControlLaw below is this
// list as a concept: Law's alternatives must satisfy it.
//
// Adding a law (docs/controller.md): such a struct here or in its own header under
// control/ (which includes yaw_error.hpp; a source file of it in CMakeLists.txt's
// blowout_model), and its alternative in `Law` below; its
// ControllerType and its name in params.hpp's kControllerChoices, and its keys in
// ControllerParams' field list. Nothing else: the controller builds the law of
// controller.type from these names (a choice without its law, or a law without its
// choice, does not compile).
#include <array>
#include <concepts>
#include <cstddef>
#include <utility>
#include <variant>

#include "blowout/control/measurement.hpp"
#include "blowout/control/yaw_error.hpp"
#include "blowout/params.hpp"
#include "blowout/seam.hpp"

namespace blowout {

// No law: the controller only detects (and the ABS, if on, acts).
struct NoLaw {
  static constexpr ControllerType kType = ControllerType::None;
  explicit NoLaw(const ControllerParams&) {}
  double demand(const Measurement&, const YawError&, const NominalCar&, double& s) {
    s = 0.0;
    return 0.0;
  }
};

// The paper's sliding-mode law: equivalent control of the nominal linear model plus a
// switching term smoothed by a boundary layer.
struct SmcLaw {
  static constexpr ControllerType kType = ControllerType::Smc;
  double gain_k, boundary_layer, lambda;
  explicit SmcLaw(const ControllerParams& p)
      : gain_k(p.gain_k), boundary_layer(p.boundary_layer), lambda(p.lambda) {}
  double demand(const Measurement& m, const YawError& y, const NominalCar& car, double& s);
};

// PID on the yaw-rate error: a restoring yaw moment.
struct PidLaw {
  static constexpr ControllerType kType = ControllerType::Pid;
  double kp, ki, kd;
  explicit PidLaw(const ControllerParams& p)
      : kp(p.pid_kp_Nms), ki(p.pid_ki_Nm), kd(p.pid_kd_Nms2) {}
  double demand(const Measurement& m, const YawError& y, const NominalCar& car, double& s);
};

// Discrete LQR on the linear bicycle model, states (vy - vy_ss, e, E), input the yaw
// moment; gains from the discrete algebraic Riccati equation at the sample time,
// recomputed when the speed estimate has moved by more than 1 m/s since the last ones.
struct LqrLaw {
  static constexpr ControllerType kType = ControllerType::Lqr;
  double q_vy, q_e, q_E, r_M, Ts;
  explicit LqrLaw(const ControllerParams& p)
      : q_vy(p.lqr_q_lateral_velocity),
        q_e(p.lqr_q_yaw_rate),
        q_E(p.lqr_q_integral),
        r_M(p.lqr_r_moment),
        Ts(p.sample_time_s) {}
  double v_gains = -1.0;      // m/s, the speed of the current gains (< 0: none yet)
  std::array<double, 3> K{};  // N m per (m/s, rad/s, rad)
  long recomputed = 0;        // how many times the gains were computed
  double demand(const Measurement& m, const YawError& y, const NominalCar& car, double& s);
};

// What the controller asks of a law (the list above).
template <class L>
concept ControlLaw = requires(L law, const Measurement& m, const YawError& y, const NominalCar& car,
                              double& s) {
  { L::kType } -> std::convertible_to<ControllerType>;
  requires std::constructible_from<L, const ControllerParams&>;
  { law.demand(m, y, car, s) } -> std::convertible_to<double>;
};

// The laws' variant: an alternative that is not a ControlLaw fails here, naming the member
// it lacks.
template <ControlLaw... L>
using LawVariant = std::variant<L...>;

using Law = LawVariant<NoLaw, SmcLaw, PidLaw, LqrLaw>;

// Each law's ControllerType, in Law's order.
inline constexpr auto kLawTypes = alternative_tags<Law>([]<class T>() { return T::kType; });
static_assert(choices_match_alternatives(kLawTypes, kControllerChoices),
              "kControllerChoices and Law must name the same laws, each once");

// The law of controller.type, with its gains (every type has its law, above).
inline Law make_law(const ControllerParams& p) {
  return *make_alternative<Law>(index_of_tag(kLawTypes, p.type), p);
}

// The LQR gains at speed v (m/s) for the nominal car: K of u = -K x, x = (vy - vy_ss, e, E).
std::array<double, 3> lqr_gains(const NominalCar& car, double v, double Ts, double q_vy, double q_e,
                                double q_E, double r_M);

}  // namespace blowout
