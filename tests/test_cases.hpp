#pragma once
// Scenarios and checks shared by several test files.
#include <gtest/gtest.h>

#include <cmath>

#include "blowout/params.hpp"

namespace blowout::test {

// The paper configuration with the given burst tyre and controller; without braking the
// car coasts and the run ends at 8 s.
inline Scenario paper(int wheel, ControllerType type, bool braking = true) {
  Scenario s;
  s.blowout.wheel = wheel;
  s.controller.type = type;
  if (!braking) {
    s.brake.front_Nm = s.brake.rear_Nm = 0.0;
    s.simulation.t_end_s = 8.0;
  }
  return s;
}

// The same with the given integration method.
inline Scenario paper(int wheel, ControllerType type, Method method) {
  Scenario s = paper(wheel, type);
  s.numerics.method = method;
  return s;
}

// value within a relative tolerance of reference.
inline void expect_within(double value, double reference, double rel, const char* what) {
  EXPECT_NEAR(value, reference, rel * std::abs(reference)) << what;
}

// A spinning car: a wet rear axle, strong front braking, a burst front tyre with twenty
// times the grip. From a random sweep, where its load-transfer loop, started from rest,
// did not converge at 4.14 s (two wheels nearly off the ground).
inline Scenario spinning_case() {
  Scenario s;
  s.controller.type = ControllerType::Smc;
  s.blowout.onset_s = 1.0658711420303482;
  s.blowout.ratio_friction = 19.98218870766832;
  s.controller.actuator_time_constant_s = 0.03481980215662502;
  s.controller.slip_limit = 0.19861316478470037;
  s.brake.front_Nm = 1496.5522705951544;
  s.steer.angle_rad = -0.005032876420488124;
  s.initial.speed_mps = 26.88098580241852;
  s.tyre_front.friction = 0.8090699213910946;
  s.tyre_rear.friction = 0.4828778293793552;
  s.numerics.method = Method::Dopri5;
  s.numerics.rel_tol = s.numerics.abs_tol = 1e-6;
  return s;
}

// Another, where the loop from rest does not converge even with halved steps (4.17 s:
// 4.4 g sideways, both right wheels off the ground).
inline Scenario sliding_off_case() {
  Scenario s;
  s.controller.type = ControllerType::Smc;
  s.blowout.onset_s = 0.7505929594878988;
  s.blowout.ratio_friction = 18.026486417280566;
  s.controller.actuator_time_constant_s = 0.008307014448196995;
  s.controller.slip_limit = 0.08560554472698018;
  s.brake.front_Nm = 475.2512670194444;
  s.steer.angle_rad = -0.002217706944692418;
  s.initial.speed_mps = 39.67978256447712;
  s.tyre_front.friction = 0.9648824922037276;
  s.tyre_rear.friction = 0.3534231118298403;
  s.numerics.method = Method::Dopri5;
  s.numerics.rel_tol = s.numerics.abs_tol = 1e-10;
  return s;
}

}  // namespace blowout::test

#include "blowout/controller.hpp"
#include "blowout/inputs.hpp"
#include "blowout/vehicle.hpp"

namespace blowout::test {

// dx/dt of scenario s's car (md) at (x, t) under its open-loop inputs and the hold; the
// load loop starts from *guess (and updates it) when given, else from rest.
inline void derivative_at(const Model& md, const Scenario& s, const StateVec& x, double t,
                          const Hold& hold, StateVec& dx, Diagnostics* diag = nullptr,
                          LoadGuess* guess = nullptr, SpinJacobian* jac = nullptr) {
  Data data;
  if (guess) data.guess = *guess;
  derivative(md, OpenLoopInputs(s).at(t, hold.Tcontrol), x, data, dx, diag, jac);
  if (guess) *guess = data.guess;
}

}  // namespace blowout::test
