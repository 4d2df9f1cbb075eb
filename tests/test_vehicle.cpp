// The vehicle model: loads, the load-transfer loop, straight-line and cornering
// limits, the blow-out ramp, mirror symmetry (docs/model.md).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "blowout/control/laws.hpp"
#include "blowout/drivers/driver.hpp"
#include "blowout/inputs.hpp"
#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"
#include "blowout/tyre_models.hpp"
#include "blowout/vehicle.hpp"
#include "test_cases.hpp"

using namespace blowout;

namespace {

Scenario no_blowout_no_brake() {
  Scenario s;
  s.blowout.wheel = kNoWheel;
  s.brake.front_Nm = s.brake.rear_Nm = 0.0;
  return s;
}

}  // namespace

TEST(Loads, SumToWeightForAnyAcceleration) {
  const Scenario s;
  const Model md(s);
  for (double ax : {-8.0, 0.0, 3.0})
    for (double ay : {-6.0, 0.0, 7.5}) {
      const auto fz = md.loads(ax, ay);
      EXPECT_NEAR(fz[0] + fz[1] + fz[2] + fz[3], md.m * md.g, 1e-9 * md.m * md.g);
    }
  // Static loads: axle shares from the CG position, equal left and right.
  const auto fz = md.loads(0, 0);
  EXPECT_DOUBLE_EQ(fz[kFL], fz[kFR]);
  EXPECT_NEAR((fz[kFL] + fz[kFR]) / (md.m * md.g), md.lr / md.L, 1e-15);
  // Braking moves load forward; a left turn (ay > 0) moves it to the right wheels.
  EXPECT_GT(md.loads(-5, 0)[kFL], fz[kFL]);
  EXPECT_GT(md.loads(0, 5)[kFR], fz[kFR]);
}

TEST(Loads, LoopSolutionReproducesTheAccelerationsItUsed) {
  // A wet road with locked, sliding wheels: the forces depend on the loads.
  Scenario s;
  s.blowout.wheel = kNoWheel;
  s.tyre_front.friction = s.tyre_rear.friction = 0.5;
  const Model md(s);
  StateVec x = initial_state(md, s.initial.speed_mps);
  x[st::Vy] = 1.5;
  x[st::R] = 0.3;
  for (int i = 0; i < kWheels; ++i) x[st::Omega + i] *= 0.6;  // strong braking slip
  StateVec dx;
  Diagnostics d;
  test::derivative_at(md, s, x, 2.0, Hold{}, dx, &d);
  EXPECT_GT(d.load_iterations, 2);
  const auto fz = md.loads(d.ax, d.ay);
  double fx = 0, fy = 0;
  for (int i = 0; i < kWheels; ++i) {
    EXPECT_NEAR(fz[i], d.Fz[i], 1e-9 * md.m * md.g);
    const double c = is_front(i) ? std::cos(d.delta) : 1.0,
                 sn = is_front(i) ? std::sin(d.delta) : 0.0;
    fx += d.Fx[i] * c - d.Fy[i] * sn;
    fy += d.Fx[i] * sn + d.Fy[i] * c;
    // The tyres are saturated: the loads matter.
    EXPECT_NEAR(std::hypot(d.Fx[i], d.Fy[i]), 0.5 * d.Fz[i], 0.1 * d.Fz[i]);
  }
  EXPECT_NEAR(d.ax, fx / md.m, 1e-12);
  EXPECT_NEAR(d.ay, fy / md.m, 1e-12);
  EXPECT_NEAR(dx[st::Vx], d.ax + x[st::R] * x[st::Vy], 1e-12);
}

TEST(Loads, LoopConvergesWhenTheCarSpins) {
  // FL burst on a wet road: the car spins with every tyre sliding, where a plain
  // fixed-point iteration of the loop does not converge.
  Scenario s;
  s.tyre_front.friction = s.tyre_rear.friction = 0.5;
  const RunResult r = simulate(s);
  EXPECT_GT(std::abs(r.metrics.psi_end_rad), 1.5);  // it spins
  int worst = 0;
  for (const Sample& smp : r.samples) worst = std::max(worst, smp.d.load_iterations);
  EXPECT_LE(worst, 12);
  // And the answer is the integrator's, not the loop's: RK4 agrees.
  Scenario rk = s;
  rk.numerics.method = Method::Rk4;
  rk.numerics.fixed_step_s = 2e-5;
  const Metrics m = simulate(rk, {.record = false}).metrics;
  EXPECT_NEAR(m.peak_yaw_rate_radps, r.metrics.peak_yaw_rate_radps, 1e-4);
  EXPECT_NEAR(m.y_end_m, r.metrics.y_end_m, 1e-4);
}

TEST(Vehicle, StraightLineAtConstantSpeedWithoutInputs) {
  Scenario s = no_blowout_no_brake();
  s.simulation.t_end_s = 5.0;
  const RunResult r = simulate(s);
  const double v0 = s.initial.speed_mps;
  for (const Sample& smp : r.samples) {
    EXPECT_EQ(smp.x[st::Y], 0.0);
    EXPECT_EQ(smp.x[st::Psi], 0.0);
    EXPECT_EQ(smp.x[st::Vy], 0.0);
    EXPECT_EQ(smp.x[st::R], 0.0);
    EXPECT_NEAR(smp.x[st::Vx], v0, 1e-12);
    EXPECT_NEAR(smp.x[st::X], v0 * smp.t, 1e-9);
  }
  EXPECT_FALSE(r.metrics.stopped);
  EXPECT_DOUBLE_EQ(r.metrics.stop_time_s, 5.0);
  EXPECT_NEAR(r.metrics.path_after_blowout_m, v0 * 5.0, 1e-8);
}

TEST(Vehicle, StraightBrakingStopsOnItsLineAtTheBrakingDistance) {
  Scenario s = no_blowout_no_brake();
  s.brake = DriverBrakeParams{};  // 700 / 350 N m from 1.5 s
  const RunResult r = simulate(s);
  for (const Sample& smp : r.samples) {
    EXPECT_EQ(smp.x[st::Y], 0.0);
    EXPECT_EQ(smp.x[st::Psi], 0.0);
    EXPECT_EQ(smp.x[st::Vy], 0.0);
    EXPECT_EQ(smp.x[st::R], 0.0);
  }
  ASSERT_TRUE(r.metrics.stopped);
  EXPECT_NEAR(r.samples.back().x[st::Vx], s.simulation.v_stop_mps, 1e-9);

  // Steady braking: m a = sum (T_i - Iw a / R) / R, the wheels' inertia giving back a
  // little of the torque. The ramp of length tau costs a tau / 2 of speed.
  const double m = s.vehicle.mass_kg, R = s.tyre_front.rolling_radius_m,
               Iw = s.vehicle.wheel_inertia_kgm2;
  const double T = 2 * s.brake.front_Nm + 2 * s.brake.rear_Nm;
  const double a = T / R / (m + 4 * Iw / (R * R));
  const double v0 = s.initial.speed_mps, tau = s.brake.ramp_s, t1 = s.brake.start_s;
  const double v1 = v0 - a * tau / 2;
  const double vs = s.simulation.v_stop_mps;
  const double x_expected =
      v0 * t1 + (v0 * tau - a * tau * tau / 6) + (v1 * v1 - vs * vs) / (2 * a);
  const double t_expected = t1 + tau + (v1 - vs) / a;
  EXPECT_NEAR(r.metrics.x_end_m, x_expected, 0.005 * x_expected);
  EXPECT_NEAR(r.metrics.stop_time_s, t_expected, 0.005 * t_expected);
}

TEST(Vehicle, SmallSteerMatchesTheLinearBicycleModel) {
  Scenario s = no_blowout_no_brake();
  s.initial.speed_mps = 20.0;
  s.steer.angle_rad = 0.005;
  s.simulation.t_end_s = 6.0;
  const RunResult r = simulate(s);
  const Sample& end = r.samples.back();
  const double v = end.x[st::Vx];
  const auto& f = s.tyre_front;
  const auto& rr = s.tyre_rear;
  const double Cf =
      4 * f.tread_stiffness_y_Npm2 * f.half_contact_length_m * f.half_contact_length_m;
  const double Cr =
      4 * rr.tread_stiffness_y_Npm2 * rr.half_contact_length_m * rr.half_contact_length_m;
  const double lf = s.vehicle.cg_to_front_axle_m, lr = s.vehicle.cg_to_rear_axle_m, L = lf + lr;
  const double K = s.vehicle.mass_kg / (L * L) * (lr / Cf - lf / Cr);
  const double r_bicycle = v * s.steer.angle_rad / (L * (1 + K * v * v));
  EXPECT_GT(end.x[st::R], 0.0);  // a left steer turns left
  EXPECT_NEAR(end.x[st::R], r_bicycle, 0.02 * r_bicycle);
  // Steady state: the yaw rate has settled.
  const Sample& before = r.samples[r.samples.size() - 101];
  EXPECT_NEAR(before.x[st::R], end.x[st::R], 1e-3 * end.x[st::R]);
}

TEST(Blowout, RampReachesBurstValuesAtOnsetPlusDurationAndHolds) {
  const Scenario s;
  const Model md(s);
  const OpenLoopInputs in(s);
  const auto& b = s.blowout;
  const BrushTyre& tyre = std::get<BrushTyre>(md.front);
  const TyreState q0 = tyre.nominal;
  const double t0 = b.onset_s, t1 = b.onset_s + b.duration_s;
  auto expect_ratio = [&](double t, double p) {
    EXPECT_NEAR(in.blowout_progress(t), p, 1e-12);
    const TyreState q = tyre.state_at(in.blowout_progress(t));
    EXPECT_NEAR(q.ktx, q0.ktx * (1 + (b.ratio_stiffness_x - 1) * p), 1e-9 * q0.ktx);
    EXPECT_NEAR(q.kty, q0.kty * (1 + (b.ratio_stiffness_y - 1) * p), 1e-9 * q0.kty);
    EXPECT_NEAR(q.a, q0.a * (1 + (b.ratio_contact_length - 1) * p), 1e-12);
    EXPECT_NEAR(q.mu_x, q0.mu_x * (1 + (b.ratio_friction - 1) * p), 1e-12);
    EXPECT_NEAR(q.mu_y, q0.mu_y * (1 + (b.ratio_friction - 1) * p), 1e-12);
    EXPECT_NEAR(q.R, q0.R * (1 + (b.ratio_radius - 1) * p), 1e-12);
    EXPECT_NEAR(md.rolling_radius(kFL, in.blowout_progress(t)), q.R, 1e-15);
  };
  expect_ratio(0.0, 0.0);
  expect_ratio(t0, 0.0);
  expect_ratio(t0 + 0.25 * b.duration_s, 0.25);
  expect_ratio(t1, 1.0);
  expect_ratio(t1 + 3.0, 1.0);
  EXPECT_NEAR(md.rolling_radius(kFL, 1.0), 0.2, 1e-12);  // the rim on the road
  // The other tyres do not change.
  for (int w : {kFR, kRL, kRR}) {
    EXPECT_EQ(md.rolling_radius(w, 1.0), md.rolling_radius(w, 0.0));
    EXPECT_EQ(wheel_tyre_force(md, w, 1.0, false, 0.05, 0.02, 4000.0).Fx,
              wheel_tyre_force(md, w, 0.0, false, 0.05, 0.02, 4000.0).Fx);
  }
}

namespace {

// Runs a case and its mirror (the burst tyre on the other side) and compares them
// sample by sample.
void expect_mirror(int wheel, ControllerType type, const Scenario& base = {}) {
  Scenario a = base;
  a.blowout.wheel = wheel;
  a.controller.type = type;
  Scenario b = a;
  b.blowout.wheel = mirror_wheel(wheel);
  const RunResult ra = simulate(a), rb = simulate(b);
  // Left and right are summed pairwise, so the mirror is exact to the bit.
  ASSERT_EQ(ra.samples.size(), rb.samples.size());
  for (std::size_t k = 0; k < ra.samples.size(); ++k) {
    const auto& xa = ra.samples[k].x;
    const auto& xb = rb.samples[k].x;
    ASSERT_EQ(ra.samples[k].t, rb.samples[k].t);
    EXPECT_EQ(xa[st::X], xb[st::X]);
    EXPECT_EQ(xa[st::Y], -xb[st::Y]);
    EXPECT_EQ(xa[st::Psi], -xb[st::Psi]);
    EXPECT_EQ(xa[st::Vx], xb[st::Vx]);
    EXPECT_EQ(xa[st::Vy], -xb[st::Vy]);
    EXPECT_EQ(xa[st::R], -xb[st::R]);
    EXPECT_EQ(xa[st::Path], xb[st::Path]);
    for (int i = 0; i < kWheels; ++i) {
      EXPECT_EQ(xa[st::Omega + i], xb[st::Omega + mirror_wheel(i)]);
      EXPECT_EQ(ra.samples[k].hold.Tcontrol[i], rb.samples[k].hold.Tcontrol[mirror_wheel(i)]);
    }
  }
  EXPECT_NE(ra.metrics.y_end_m, 0.0);
  EXPECT_EQ(ra.metrics.y_end_m, -rb.metrics.y_end_m);
  EXPECT_EQ(ra.metrics.stop_time_s, rb.metrics.stop_time_s);
}

}  // namespace

TEST(Symmetry, FrontRightBurstMirrorsFrontLeft) {
  expect_mirror(kFL, ControllerType::None);
}
TEST(Symmetry, RearRightBurstMirrorsRearLeft) {
  expect_mirror(kRL, ControllerType::None);
}
TEST(Symmetry, MagicFormulaTyresMirrorToTheBit) {
  // The BMW 320i with its PAC2002 tyres (whose shifts PHY1, PVY1, RHX1 make a left and a
  // right tyre differ): the right tyres are the left ones' mirror images.
  const Scenario bmw = load_scenario("", {"vehicle.preset=bmw_320i"});
  expect_mirror(kFL, ControllerType::Smc, bmw);
  expect_mirror(kRL, ControllerType::None, bmw);
}

namespace {

// Central differences of the spin accelerations with respect to one state variable.
double spin_fd(const Model& md, const Scenario& s, StateVec x, double t, const Hold& hold,
               int wheel, int var) {
  const double e = 1e-6 * std::max(1.0, std::abs(x[var]));
  StateVec dp, dm;
  x[var] += e;
  test::derivative_at(md, s, x, t, hold, dp);
  x[var] -= 2 * e;
  test::derivative_at(md, s, x, t, hold, dm);
  return (dp[st::Omega + wheel] - dm[st::Omega + wheel]) / (2 * e);
}

void expect_spin_jacobian_matches(const Scenario& s, const StateVec& x, double t,
                                  const Hold& hold) {
  const Model md(s);
  StateVec dx;
  SpinJacobian jac;
  test::derivative_at(md, s, x, t, hold, dx, nullptr, nullptr, &jac);
  for (int i = 0; i < kWheels; ++i) {
    const double scale = std::abs(jac.omega[i]);  // the stiff eigenvalue, 1/s
    EXPECT_GT(scale, 10.0) << "wheel " << i;
    EXPECT_NEAR(jac.omega[i], spin_fd(md, s, x, t, hold, i, st::Omega + i), 1e-6 * scale) << i;
    EXPECT_NEAR(jac.vx[i], spin_fd(md, s, x, t, hold, i, st::Vx), 1e-6 * scale) << i;
    EXPECT_NEAR(jac.vy[i], spin_fd(md, s, x, t, hold, i, st::Vy), 1e-6 * scale) << i;
    EXPECT_NEAR(jac.r[i], spin_fd(md, s, x, t, hold, i, st::R), 1e-6 * scale) << i;
    if (s.controller.actuator_time_constant_s > 0.0) {
      EXPECT_NEAR(jac.act[i], spin_fd(md, s, x, t, hold, i, st::Act + i), 1e-7) << i;
    }
  }
}

}  // namespace

TEST(SpinJacobian, MatchesFiniteDifferencesWithoutLoadTransfer) {
  // With the CG on the ground the loads do not move, so the partial derivatives of the
  // spin accelerations are exact: adhering and sliding patches, steering, a burst tyre.
  Scenario s;
  s.vehicle.cg_height_m = 0.0;
  s.steer.angle_rad = 0.03;
  const Model md(s);
  StateVec x = initial_state(md, s.initial.speed_mps);
  x[st::Vy] = 0.4;
  x[st::R] = 0.15;
  x[st::Omega + kFL] *= 0.999;  // small slip: the patch adheres
  x[st::Omega + kFR] *= 0.9;    // braking: sliding
  x[st::Omega + kRL] *= 1.05;   // driving slip
  x[st::Omega + kRR] *= 0.97;
  expect_spin_jacobian_matches(s, x, 1.3, Hold{});  // during the blow-out ramp, braking off
  expect_spin_jacobian_matches(s, x, 2.5, Hold{});  // after it, driver braking on
}

TEST(SpinJacobian, CoversTheSlipFloorLockAndLimiter) {
  Scenario s;
  s.vehicle.cg_height_m = 0.0;
  s.controller.type = ControllerType::Smc;
  s.controller.actuator_time_constant_s = 0.02;
  const Model md(s);
  StateVec x = initial_state(md, s.initial.speed_mps);
  x[st::Vx] = 0.8;  // below the slip-speed floor v_eps = 1 m/s
  x[st::Vy] = 0.05;
  x[st::Omega + kFL] = 0.5;   // below omega_eps: the lock regularisation acts
  x[st::Omega + kFR] = 2.55;  // near free rolling
  x[st::Omega + kRL] = 2.41;
  x[st::Omega + kRR] = -0.3;  // turning backwards, locked
  for (int i = 0; i < kWheels; ++i) x[st::Act + i] = 200.0 * (i + 1);
  Hold hold;
  hold.Tcontrol = {100.0, 200.0, 300.0, 400.0};
  expect_spin_jacobian_matches(s, x, 3.0, hold);

  // The slip limiter's band (braking slip between 0.08 and 0.1), at speed.
  s.controller.slip_limit = 0.1;
  x[st::Vx] = 20.0;
  for (int i = 0; i < kWheels; ++i) x[st::Omega + i] = 20.0 * (1 - 0.09) / 0.3;
  x[st::Omega + kFL] = 20.0 * (1 - 0.085) / 0.3;
  expect_spin_jacobian_matches(s, x, 0.5, hold);
}

TEST(Loads, NewtonFromRestConvergesInASpin) {
  // A spinning car at 4.14 s of a case where the full Newton steps from rest circled
  // without converging; halving the steps that do not reduce the residual converges, to
  // the loads of the warm-started solution.
  Scenario s = test::spinning_case();
  const RunResult r = simulate(s);
  const Model md(s);
  int checked = 0;
  for (const Sample& smp : r.samples) {
    if (smp.t < 4.0 || smp.t > 4.3) continue;
    StateVec cold, warm;
    Diagnostics dc, dw;
    test::derivative_at(md, s, smp.x, smp.t, smp.hold, cold, &dc);  // from rest
    LoadGuess g{smp.d.ax, smp.d.ay};
    test::derivative_at(md, s, smp.x, smp.t, smp.hold, warm, &dw, &g);
    for (int i = 0; i < kWheels; ++i) EXPECT_NEAR(dc.Fz[i], dw.Fz[i], 1e-6 * md.m * md.g) << smp.t;
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

// The tyre seam's registry: each tyre.*.model choice builds the model it names, which
// reads a .tir file exactly when its name says so, and names itself in titles; a scenario
// with that model on both axles runs (a model left out of make_axle_tyre would silently
// be another).
// The seams' compile-time check (tyres, drivers, laws) on a made-up enumeration: each
// way a choice list and a variant's alternatives can disagree is caught.
namespace seam_check {
enum class K { A, B, C };
constexpr Choice<K> kChoices[] = {{"a", K::A}, {"b", K::B}, {"c", K::C}};
constexpr Choice<K> kTwoChoices[] = {{"a", K::A}, {"b", K::B}};
constexpr Choice<K> kChoiceTwice[] = {{"a", K::A}, {"b", K::B}, {"c", K::C}, {"c2", K::C}};
constexpr std::array kAll{K::C, K::A, K::B};
constexpr std::array kTwo{K::A, K::B};
constexpr std::array kTagTwice{K::A, K::B, K::C, K::C};
constexpr K kNone = K::C;  // a choice with no alternative (open_loop: no driver)
}  // namespace seam_check

TEST(Seams, TheChoicesAndTheAlternativesMustBeTheSameSetEachOnce) {
  using namespace seam_check;
  static_assert(choices_match_alternatives(kAll, kChoices));   // in any order
  static_assert(!choices_match_alternatives(kTwo, kChoices));  // a choice without its alternative
  static_assert(
      !choices_match_alternatives(kAll, kTwoChoices));  // an alternative without its choice
  static_assert(!choices_match_alternatives(kTagTwice, kChoices));  // an alternative twice
  static_assert(!choices_match_alternatives(kAll, kChoiceTwice));   // a choice twice
  static_assert(
      choices_match_alternatives(kTwo, kChoices, kNone));  // none: a choice, no alternative
  static_assert(!choices_match_alternatives(kAll, kChoices, kNone));     // none with an alternative
  static_assert(!choices_match_alternatives(kTwo, kTwoChoices, kNone));  // none not a choice
  static_assert(!choices_match_alternatives(kTwo, kChoiceTwice, kNone));  // none chosen twice
  // And at run time, for the record of the test run.
  EXPECT_TRUE(choices_match_alternatives(kAll, kChoices));
  EXPECT_FALSE(choices_match_alternatives(kTwo, kChoices));
}

// The seams' concepts: every alternative satisfies its seam's, and a model that lacks one
// member, or has it with the wrong type, does not (its variant would not compile).
namespace concept_check {
struct TyreWithoutSlopes : BrushTyre {
  using BrushTyre::BrushTyre;
  static void slopes() = delete;
};
struct TyreWithoutFriction : MagicFormulaTyre {
  using MagicFormulaTyre::MagicFormulaTyre;
  double friction() = delete;
};
struct TyreWithAnIntModel : BrushTyre {
  using BrushTyre::BrushTyre;
  static constexpr int kModel = 0;
};
struct TyreWithoutItsConstructor : BrushTyre {
  TyreWithoutItsConstructor() : BrushTyre(TyreParams{}, BlowoutParams{}, 1.0, NumericsParams{}) {}
};
struct DriverWithoutRate : PathFollower {
  using PathFollower::PathFollower;
  double rate(double) const = delete;
};
struct DriverWithoutSample : PathFollower {
  using PathFollower::PathFollower;
  void sample(double, const StateVec&) = delete;
};
struct LawWithoutDemand : SmcLaw {
  using SmcLaw::SmcLaw;
  void demand() = delete;
};
struct LawWithoutGains : SmcLaw {
  LawWithoutGains() : SmcLaw(ControllerParams{}) {}
};
struct LawWithoutType : PidLaw {
  using PidLaw::PidLaw;
  static constexpr double kType = 1.0;
};
}  // namespace concept_check

TEST(Seams, EveryAlternativeSatisfiesItsSeamsConceptAndAnIncompleteOneDoesNot) {
  using namespace concept_check;
  static_assert(TyreModelType<BrushTyre> && TyreModelType<MagicFormulaTyre>);
  static_assert(!TyreModelType<TyreWithoutSlopes>);
  static_assert(!TyreModelType<TyreWithoutFriction>);
  static_assert(!TyreModelType<TyreWithAnIntModel>);
  static_assert(!TyreModelType<TyreWithoutItsConstructor>);
  static_assert(DriverModelType<PathFollower>);
  static_assert(!DriverModelType<DriverWithoutRate>);
  static_assert(!DriverModelType<DriverWithoutSample>);
  static_assert(ControlLaw<NoLaw> && ControlLaw<SmcLaw> && ControlLaw<PidLaw> &&
                ControlLaw<LqrLaw>);
  static_assert(!ControlLaw<LawWithoutDemand>);
  static_assert(!ControlLaw<LawWithoutGains>);
  static_assert(!ControlLaw<LawWithoutType>);
  // And at run time, for the record of the test run.
  EXPECT_TRUE(TyreModelType<BrushTyre>);
  EXPECT_FALSE(TyreModelType<TyreWithoutSlopes>);
}

TEST(TyreSeam, EveryModelChoiceBuildsTheModelItNames) {
  std::set<std::string> labels;
  for (const auto& c : kTyreModelChoices) {
    SCOPED_TRACE(std::string(c.name));
    std::vector<std::string> sets;
    for (const char* axle : {"front", "rear"}) {
      sets.push_back(std::string("tyre.") + axle + ".model=" + std::string(c.name));
      if (reads_tir_file(c.value))
        sets.push_back(std::string("tyre.") + axle + ".tir_file=builtin:pac2002_commonroad.tir");
    }
    const Scenario s = load_scenario("", sets);
    EXPECT_EQ(s.tyre_front.model, c.value);
    EXPECT_EQ(s.tyre_front.mf != nullptr, reads_tir_file(c.value));
    const Model md(s);
    for (const AxleTyre* t : {&md.front, &md.rear}) {
      const TyreModel built =
          std::visit([](const auto& m) { return std::decay_t<decltype(m)>::kModel; }, *t);
      EXPECT_EQ(built, c.value);
    }
    labels.insert(tyre_label(md.front));
    sets.push_back("simulation.t_end_s=1.5");
    EXPECT_GT(simulate(load_scenario("", sets), {.record = false}).metrics.path_after_blowout_m,
              0.0);
  }
  EXPECT_EQ(labels.size(), std::size(kTyreModelChoices));  // a distinct title each
}
