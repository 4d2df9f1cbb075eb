// The physics beyond the paper (docs/model.md): rolling resistance, aerodynamic drag,
// the roll-stiffness share, the road's friction factor, the Magic Formula tyre in the
// car, the presets, and the load loop solved from rest.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "blowout/inputs.hpp"
#include "blowout/magic_formula.hpp"
#include "blowout/presets.hpp"
#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"
#include "blowout/vehicle.hpp"
#include "test_cases.hpp"

using namespace blowout;

namespace {

// A coasting car: no blow-out, no braking.
Scenario coasting(std::vector<std::string> sets = {}) {
  sets.insert(sets.begin(), {"blowout.wheel=none", "driver.brake.front_Nm=0",
                             "driver.brake.rear_Nm=0", "simulation.t_end_s=4"});
  return load_scenario("", sets);
}

const std::vector<std::string> kMagicFormula = {
    "tyre.front.model=magic_formula", "tyre.front.tir_file=builtin:pac2002_commonroad.tir",
    "tyre.rear.model=magic_formula", "tyre.rear.tir_file=builtin:pac2002_commonroad.tir"};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace

TEST(RollingResistanceAndDrag, StraightCoastDeceleratesAsTheirSum) {
  // m a = -(F_aero + f_r m g) - 4 Iw a / R^2: the wheels' spin inertia slows with the car.
  for (const bool mf : {false, true}) {
    std::vector<std::string> sets = {"vehicle.drag_area_m2=0.7",
                                     "tyre.front.rolling_resistance=0.013",
                                     "tyre.rear.rolling_resistance=0.013"};
    if (mf) sets = with(sets, kMagicFormula);
    const Scenario s = coasting(sets);
    const RunResult r = simulate(s);
    const double m = s.vehicle.mass_kg, g = s.vehicle.gravity_mps2,
                 Iw = s.vehicle.wheel_inertia_kgm2;
    const double R = s.tyre_front.rolling_radius_m, rho = s.vehicle.air_density_kgpm3;
    int checked = 0;
    for (const Sample& smp : r.samples) {
      if (smp.t < 1.0) continue;  // after the wheels' slip has settled
      const double v = smp.x[st::Vx];
      const double a = -(0.5 * rho * 0.7 * v * v + 0.013 * m * g) / (m + 4 * Iw / (R * R));
      EXPECT_NEAR(smp.d.ax, a, 2e-3 * std::abs(a)) << smp.t << (mf ? " MF" : " brush");
      ++checked;
    }
    EXPECT_GT(checked, 100);
    EXPECT_EQ(r.metrics.y_end_m, 0.0);  // a symmetric car runs straight
    EXPECT_EQ(r.metrics.psi_end_rad, 0.0);
  }
}

TEST(RollingResistanceAndDrag, DragOpposesTheVelocityInBothDirections) {
  // At vx = 25, vy = 0.3 m/s (the tyres in their linear range, where the forces do not
  // depend on the loads), drag adds -0.5 rho CdA v (vx, vy) / m to (ax, ay).
  const Scenario s0 = load_scenario("", {}), s = load_scenario("", {"vehicle.drag_area_m2=0.7"});
  const Model m0(s0), m1(s);
  StateVec x = initial_state(m0, 25.0);
  x[st::Vy] = 0.3;
  const auto accelerations = [&](const Model& md) {
    Data data;
    StateVec dxdt;
    Diagnostics d;
    derivative(md, Inputs{}, x, data, dxdt, &d);
    return std::pair{d.ax, d.ay};
  };
  const auto [ax0, ay0] = accelerations(m0);
  const auto [ax1, ay1] = accelerations(m1);
  const double k =
      0.5 * s.vehicle.air_density_kgpm3 * 0.7 * std::hypot(25.0, 0.3) / s.vehicle.mass_kg;
  EXPECT_NEAR(ax1 - ax0, -k * 25.0, 1e-12);
  EXPECT_NEAR(ay1 - ay0, -k * 0.3, 1e-12);
  EXPECT_NE(ay0, 0.0);  // the tyres' own lateral force, the same in both
}

TEST(RollingResistanceAndDrag, NoSpeedGainWithoutDriveTorque) {
  // Coasting with neither resistance: the brush car keeps its speed; the Magic Formula
  // car (whose horizontal shift PHX1 gives a force at zero slip) only gives back a little
  // of its wheels' spin while they settle, and then never speeds up.
  const RunResult brush = simulate(coasting());
  for (const Sample& smp : brush.samples)
    EXPECT_NEAR(smp.x[st::Vx], brush.samples.front().x[st::Vx], 1e-9);
  const Scenario s = coasting(
      with({"tyre.front.rolling_resistance=0", "tyre.rear.rolling_resistance=0"}, kMagicFormula));
  const RunResult r = simulate(s);
  const double v0 = s.initial.speed_mps;
  double prev = 0.0;
  for (const Sample& smp : r.samples) {
    const double v = smp.x[st::Vx];
    EXPECT_LT(v, v0 * (1 + 1e-4)) << smp.t;
    if (smp.t > 0.5) {
      EXPECT_LE(v, prev + 1e-12) << smp.t;
    }
    prev = v;
  }
  // The horizontal shift's force is the wheels' doing: zero once their slip settles.
  for (int i = 0; i < kWheels; ++i) EXPECT_NEAR(r.samples.back().d.Fx[i], 0.0, 0.5) << i;
}

TEST(RollingResistance, ABurstTyresDragPullsTheCarToItsSide) {
  // The literature's blow-out: no friction change, thirty times the rolling resistance.
  for (const char* w : {"FL", "RL", "FR", "RR"}) {
    const Scenario s = load_scenario(
        "", {std::string("blowout.wheel=") + w, "blowout.ratio_friction=1",
             "blowout.ratio_rolling_resistance=30", "tyre.front.rolling_resistance=0.013",
             "tyre.rear.rolling_resistance=0.013", "driver.brake.front_Nm=0",
             "driver.brake.rear_Nm=0", "simulation.t_end_s=6"});
    const Metrics m = simulate(s, {.record = false}).metrics;
    const double side = (w[1] == 'L') ? 1.0 : -1.0;
    EXPECT_GT(side * m.y_end_m, 0.05) << w;
    // Without the extra drag the same blow-out pulls less.
    Scenario plain = s;
    plain.blowout.ratio_rolling_resistance = 1.0;
    EXPECT_LT(std::abs(simulate(plain, {.record = false}).metrics.y_end_m), std::abs(m.y_end_m))
        << w;
  }
}

TEST(RollStiffness, FrontShareMovesTheLateralTransferBetweenAxles) {
  Scenario s;
  const double ay = 5.0;
  const double m = s.vehicle.mass_kg, h = s.vehicle.cg_height_m;
  s.vehicle.roll_stiffness_front_share = 1.0;
  const auto all_front = Model(s).loads(0.0, ay);
  EXPECT_DOUBLE_EQ(all_front[kRL], all_front[kRR]);
  EXPECT_NEAR(all_front[kFR] - all_front[kFL], 2 * m * ay * h / s.vehicle.track_front_m, 1e-9);
  s.vehicle.roll_stiffness_front_share = 0.0;
  const auto all_rear = Model(s).loads(0.0, ay);
  EXPECT_DOUBLE_EQ(all_rear[kFL], all_rear[kFR]);
  // The default share Lr / L is the paper's transfer, to the bit.
  Scenario d;
  const Model paper(d);
  d.vehicle.roll_stiffness_front_share = roll_front_share(d.vehicle);
  const Model explicit_share(d);
  for (int i = 0; i < kWheels; ++i) EXPECT_EQ(paper.fz_ay[i], explicit_share.fz_ay[i]);
  // Any other share: eps m h / Tf to the front pair, (1 - eps) m h / Tr to the rear.
  s.vehicle.roll_stiffness_front_share = 0.7;
  const auto mixed = Model(s).loads(0.0, ay), level = Model(s).loads(0.0, 0.0);
  const double tf = s.vehicle.track_front_m, tr = s.vehicle.track_rear_m;
  EXPECT_NEAR(mixed[kFR] - level[kFR], 0.7 * m * h * ay / tf, 1e-9);
  EXPECT_NEAR(mixed[kFL] - level[kFL], -0.7 * m * h * ay / tf, 1e-9);
  EXPECT_NEAR(mixed[kRR] - level[kRR], 0.3 * m * h * ay / tr, 1e-9);
  EXPECT_NEAR(mixed[kRL] - level[kRL], -0.3 * m * h * ay / tr, 1e-9);
  // The general law at the share Lr / L is eqs (15)-(18).
  const double eps = roll_front_share(d.vehicle);
  const double gen[] = {-eps * m * h / tf, eps * m * h / tf, -(1 - eps) * m * h / tr,
                        (1 - eps) * m * h / tr};
  for (int i = 0; i < kWheels; ++i) EXPECT_NEAR(paper.fz_ay[i], gen[i], 1e-12 * m * h) << i;
}

TEST(RollStiffness, AStifferFrontUndersteersMore) {
  // A steady turn near the limit (brush tyres sliding): more of the transfer at the front
  // costs the front axle grip, so the car turns less.
  auto yaw_rate = [](double share) {
    Scenario s =
        coasting({"initial.speed_mps=22", "driver.steer.angle_rad=0.06", "simulation.t_end_s=3"});
    s.vehicle.roll_stiffness_front_share = share;
    return simulate(s).samples.back().x[st::R];
  };
  EXPECT_LT(yaw_rate(0.8), yaw_rate(0.3));
}

TEST(RoadFriction, FactorScalesEveryTyresFriction) {
  // Brush: mu 0.9 on a road of factor 0.5 is mu 0.45 on a dry road, bit for bit.
  Scenario a = test::paper(kFL, ControllerType::None);
  a.road.friction_factor = 0.5;
  Scenario b = test::paper(kFL, ControllerType::None);
  b.tyre_front.friction = b.tyre_rear.friction = 0.45;
  EXPECT_EQ(simulate(a, {.record = false}).metrics.y_end_m,
            simulate(b, {.record = false}).metrics.y_end_m);
  // Magic Formula: the force peak halves (LMUX, LMUY).
  const Scenario dry = load_scenario("", {"vehicle.preset=bmw_320i"});
  const Scenario wet = load_scenario("", {"vehicle.preset=bmw_320i", "road.friction_factor=0.5"});
  const Model md_dry(dry), md_wet(wet);
  double peak_dry = 0.0, peak_wet = 0.0, peak_y_dry = 0.0, peak_y_wet = 0.0;
  for (double sx = 0.0; sx < 1.0; sx += 1e-4) {
    peak_dry = std::max(peak_dry, -wheel_tyre_force(md_dry, kFL, 0, false, sx, 0, 4000).Fx);
    peak_wet = std::max(peak_wet, -wheel_tyre_force(md_wet, kFL, 0, false, sx, 0, 4000).Fx);
    peak_y_dry = std::max(peak_y_dry, -wheel_tyre_force(md_dry, kFL, 0, false, 0, sx, 4000).Fy);
    peak_y_wet = std::max(peak_y_wet, -wheel_tyre_force(md_wet, kFL, 0, false, 0, sx, 4000).Fy);
  }
  EXPECT_NEAR(peak_wet / peak_dry, 0.5, 2e-3);
  EXPECT_NEAR(peak_y_wet / peak_y_dry, 0.5, 5e-3);
  // A controller keeps the tyres' own friction: it does not know the road.
  EXPECT_EQ(md_dry.mu_ref, md_wet.mu_ref);
}

TEST(MagicFormulaCar, TheControllersFrictionIsTheFrontTyres) {
  // mu0 of the reference's bound: the front tyre's own friction, whatever the rear's. A
  // Magic Formula file's is |PDY1| LMUY at FNOMIN: 1.0489 for the shipped file.
  const Model mf_front(load_scenario(
      "", {"tyre.front.model=magic_formula", "tyre.front.tir_file=builtin:pac2002_commonroad.tir",
           "tyre.rear.friction=0.9"}));
  EXPECT_DOUBLE_EQ(mf_front.mu_ref, 1.0489);
  const Model mf_rear(load_scenario(
      "", {"tyre.rear.model=magic_formula", "tyre.rear.tir_file=builtin:pac2002_commonroad.tir",
           "tyre.front.friction=0.8"}));
  EXPECT_DOUBLE_EQ(mf_rear.mu_ref, 0.8);
  const Model brush(load_scenario("", {"tyre.front.friction=0.7", "tyre.rear.friction=0.95"}));
  EXPECT_DOUBLE_EQ(brush.mu_ref, 0.7);
  EXPECT_DOUBLE_EQ(Model(Scenario{}).mu_ref, 0.9);  // the paper's mu0
}

TEST(MagicFormulaCar, SpinJacobianMatchesFiniteDifferences) {
  // With the CG on the ground the loads do not move: the spin rows are exact.
  Scenario s = load_scenario(
      "", with({"vehicle.cg_height_m=1e-9", "driver.steer.angle_rad=0.03"}, kMagicFormula));
  const Model md(s);
  StateVec x = initial_state(md, s.initial.speed_mps);
  x[st::Vy] = 0.4;
  x[st::R] = 0.15;
  x[st::Omega + kFL] *= 0.999;
  x[st::Omega + kFR] *= 0.9;
  x[st::Omega + kRL] *= 1.05;
  x[st::Omega + kRR] *= 0.97;
  for (const double t : {1.3, 2.5}) {
    StateVec dx;
    SpinJacobian jac;
    test::derivative_at(md, s, x, t, Hold{}, dx, nullptr, nullptr, &jac);
    auto fd = [&](int wheel, int var) {
      StateVec xp = x, xm = x, dp, dm;
      const double e = 1e-6 * std::max(1.0, std::abs(x[var]));
      xp[var] += e;
      xm[var] -= e;
      test::derivative_at(md, s, xp, t, Hold{}, dp);
      test::derivative_at(md, s, xm, t, Hold{}, dm);
      return (dp[st::Omega + wheel] - dm[st::Omega + wheel]) / (2 * e);
    };
    for (int i = 0; i < kWheels; ++i) {
      const double scale = std::abs(jac.omega[i]);
      EXPECT_GT(scale, 10.0) << i;
      EXPECT_NEAR(jac.omega[i], fd(i, st::Omega + i), 1e-5 * scale) << i << " t " << t;
      EXPECT_NEAR(jac.vx[i], fd(i, st::Vx), 1e-5 * scale) << i << " t " << t;
      EXPECT_NEAR(jac.vy[i], fd(i, st::Vy), 1e-5 * scale) << i << " t " << t;
      EXPECT_NEAR(jac.r[i], fd(i, st::R), 1e-5 * scale) << i << " t " << t;
    }
  }
}

TEST(LoadLoop, ConvergesFromRestWhereNewtonAloneDoesNot) {
  // The states of a car sliding off the road (4.4 g sideways, both right wheels off the
  // ground) where Newton's method from rest circles: the bracketing fallback solves them,
  // to the loads of the warm-started solution.
  for (const bool mf : {false, true}) {
    Scenario s = test::sliding_off_case();
    if (mf) {
      const Scenario m = load_scenario("", kMagicFormula);
      s.tyre_front.model = s.tyre_rear.model = TyreModel::MagicFormula;
      s.tyre_front.mf = s.tyre_rear.mf = m.tyre_front.mf;
      s.tyre_front.rolling_radius_m = s.tyre_rear.rolling_radius_m = 0.344;
      s.numerics.rel_tol = s.numerics.abs_tol = 1e-6;
    }
    const RunResult r = simulate(s);
    const Model md(s);
    int checked = 0, hard = 0;
    for (const Sample& smp : r.samples) {
      StateVec cold, warm;
      Diagnostics dc, dw;
      test::derivative_at(md, s, smp.x, smp.t, smp.hold, cold, &dc);  // from rest
      LoadGuess g{smp.d.ax, smp.d.ay};
      test::derivative_at(md, s, smp.x, smp.t, smp.hold, warm, &dw, &g);
      for (int i = 0; i < kWheels; ++i)
        EXPECT_NEAR(dc.Fz[i], dw.Fz[i], 1e-6 * md.m * md.g) << smp.t << (mf ? " MF" : "");
      hard += dc.load_iterations > 40;  // solved by the fallback
      ++checked;
    }
    EXPECT_GT(checked, 100);
    if (!mf) {
      EXPECT_GT(hard, 0);  // the fallback was needed somewhere
    }
  }
}

TEST(Presets, SetTheCarAndItsTyresAndLetTheScenarioWin) {
  const Scenario bmw = load_scenario("", {"vehicle.preset=bmw_320i"});
  EXPECT_EQ(bmw.vehicle.preset, Preset::Bmw320i);
  EXPECT_DOUBLE_EQ(bmw.vehicle.mass_kg, 1093.2952334674046);
  EXPECT_DOUBLE_EQ(bmw.vehicle.cg_to_front_axle_m, 1.1561957064);
  EXPECT_DOUBLE_EQ(bmw.vehicle.wheel_inertia_kgm2, 1.7);
  // The car's own width sets the lane-exit limit: (3.75 - 1.61) / 2 = 1.07 m.
  EXPECT_DOUBLE_EQ(bmw.vehicle.width_m, 1.61);
  EXPECT_DOUBLE_EQ(preset_scenario(Preset::FordEscort).vehicle.width_m, 1.674);
  EXPECT_DOUBLE_EQ(preset_scenario(Preset::VwVanagon).vehicle.width_m, 1.844);
  EXPECT_EQ(bmw.tyre_front.model, TyreModel::MagicFormula);
  EXPECT_EQ(bmw.tyre_rear.tir_file, "builtin:pac2002_commonroad.tir");
  EXPECT_DOUBLE_EQ(bmw.tyre_front.rolling_radius_m, 0.344);
  ASSERT_TRUE(bmw.tyre_front.mf);
  EXPECT_DOUBLE_EQ(bmw.tyre_front.mf->PKY1, -21.92);
  EXPECT_DOUBLE_EQ(bmw.tyre_front.mf->FNOMIN, 4850.0);
  // The brake split: 66% of the paper's 1050 N m a side on the front wheel.
  EXPECT_NEAR(bmw.brake.front_Nm, 0.66 * 1050.0, 1e-9);
  const Scenario heavy = load_scenario("", {"vehicle.preset=bmw_320i", "vehicle.mass_kg=1500"});
  EXPECT_DOUBLE_EQ(heavy.vehicle.mass_kg, 1500.0);
  EXPECT_DOUBLE_EQ(heavy.vehicle.yaw_inertia_kgm2, bmw.vehicle.yaw_inertia_kgm2);
  // "paper" is the paper's car.
  const Scenario paper = load_scenario("", {"vehicle.preset=paper"});
  EXPECT_EQ(resolved_toml(paper), resolved_toml(Scenario{}));
  // The resolved scenario names the preset and loads back to the same scenario.
  const std::string text = resolved_toml(bmw);
  EXPECT_NE(text.find("preset = \"bmw_320i\""), std::string::npos);
  for (const Preset p : {Preset::FordEscort, Preset::Bmw320i, Preset::VwVanagon}) {
    const Scenario s = preset_scenario(p);
    const Metrics m = simulate(s, {.record = false}).metrics;
    EXPECT_TRUE(m.stopped);
    EXPECT_GT(m.max_lateral_deviation_m, 0.05);  // the FL blow-out pulls each of them
  }
}

TEST(MagicFormulaCar, BlowoutScalesTheTyresFactors) {
  const Scenario s = load_scenario("", {"vehicle.preset=bmw_320i"});
  const Model md(s);
  // In the linear range the force follows LKX: the burst tyre's slope is 0.08 times.
  const double sx = 1e-5;
  const double f0 = wheel_tyre_force(md, kFL, 0.0, true, sx, 0.0, 4000).Fx;
  const double f1 = wheel_tyre_force(md, kFL, 1.0, true, sx, 0.0, 4000).Fx;
  const double shift = wheel_tyre_force(md, kFL, 0.0, true, 0.0, 0.0, 4000).Fx;
  const double shift1 = wheel_tyre_force(md, kFL, 1.0, true, 0.0, 0.0, 4000).Fx;
  EXPECT_NEAR((f1 - shift1) / (f0 - shift), 0.08, 2e-3);
  EXPECT_NEAR(md.rolling_radius(kFL, 1.0), 0.344 * 2.0 / 3.0, 1e-12);
  // The other wheels keep their tyres.
  EXPECT_EQ(wheel_tyre_force(md, kFR, 1.0, false, sx, 0.01, 4000).Fy,
            wheel_tyre_force(md, kFR, 0.0, false, sx, 0.01, 4000).Fy);
}

// Each ratio of the blow-out acts on its own factor, in proportion to the ramp's
// progress: the burst tyre is the file's with LKX, LKY, LMUX, LMUY scaled (and the road's
// friction factor on LMUX, LMUY), its rolling radius and rolling resistance scaled too.
TEST(MagicFormulaCar, EachBlowoutRatioScalesItsFactor) {
  const Scenario s =
      load_scenario("", {"vehicle.preset=bmw_320i", "blowout.wheel=RL",
                         "blowout.ratio_stiffness_x=0.3", "blowout.ratio_stiffness_y=0.45",
                         "blowout.ratio_friction=0.6", "blowout.ratio_radius=0.8",
                         "blowout.ratio_rolling_resistance=7", "road.friction_factor=0.9"});
  const Model md(s);
  const MagicFormulaCoeffs& file = *s.tyre_rear.mf;
  for (const double p : {0.0, 0.35, 1.0}) {
    MagicFormulaCoeffs c = file;
    c.shapes = nullptr;
    c.LKX *= 1.0 + (0.3 - 1.0) * p;
    c.LKY *= 1.0 + (0.45 - 1.0) * p;
    c.LMUX *= 0.9 * (1.0 + (0.6 - 1.0) * p);
    c.LMUY *= 0.9 * (1.0 + (0.6 - 1.0) * p);
    for (const double sx : {-0.1, 0.0, 0.02, 0.3})
      for (const double sy : {-0.2, 0.0, 0.05})
        for (const double fz : {1500.0, 4000.0}) {
          // RL: the left side, the file's TYRESIDE (not mirrored).
          const TyreForce want = mf_force(c, sx, sy, fz, !file.tyre_side_left);
          const TyreForce got = wheel_tyre_force(md, kRL, p, true, sx, sy, fz);
          EXPECT_NEAR(got.Fx, want.Fx, 1e-10 * fz) << p << " " << sx << " " << sy;
          EXPECT_NEAR(got.Fy, want.Fy, 1e-10 * fz) << p << " " << sx << " " << sy;
        }
    EXPECT_NEAR(md.rolling_radius(kRL, p), 0.344 * (1.0 + (0.8 - 1.0) * p), 1e-12);
    // The rolling resistance the derivative uses (the file's QSY1, scaled).
    Inputs in;
    in.blowout_progress = p;
    LoadGuess guess;
    TyreSolution ts;
    solve_tyres(md, in, initial_state(md, 20.0), guess, ts, false);
    EXPECT_NEAR(ts.f_r[kRL], file.QSY1 * (1.0 + (7.0 - 1.0) * p), 1e-15);
    EXPECT_EQ(ts.f_r[kRR], file.QSY1);
  }
}

// The shape tables change a run by rounding only: the paper car with Magic Formula tyres
// and the BMW 320i preset, each wheel bursting, without control and with the SMC, end
// where the formula's runs end. Measured: within 7.2e-10 after an FL burst; up to 6e-8 (m,
// rad, s) after an RR burst, whose yawing runs carry a difference in the last digits
// furthest.
TEST(MagicFormulaCar, ShapeTablesChangeARunByRoundingOnly) {
  for (const std::vector<std::string>& car : {kMagicFormula, {"vehicle.preset=bmw_320i"}})
    for (const char* wheel : {"FL", "RR"})
      for (const char* control : {"none", "smc"}) {
        const std::vector<std::string> sets = with(
            car,
            {std::string("blowout.wheel=") + wheel, std::string("controller.type=") + control});
        const RunResult a = simulate(load_scenario("", sets), {.record = false});
        const RunResult b = simulate(
            load_scenario("", with(sets, {"numerics.mf_shape_tables=false"})), {.record = false});
        const std::string where = std::string(wheel) + " " + control;
        const double tol = std::string(wheel) == "FL" ? 3e-9 : 2e-7;
        EXPECT_NEAR(a.metrics.y_end_m, b.metrics.y_end_m, tol) << where;
        EXPECT_NEAR(a.metrics.x_end_m, b.metrics.x_end_m, tol) << where;
        EXPECT_NEAR(a.metrics.psi_end_rad, b.metrics.psi_end_rad, tol) << where;
        EXPECT_NEAR(a.metrics.stop_time_s, b.metrics.stop_time_s, tol) << where;
        EXPECT_NEAR(a.metrics.peak_yaw_rate_radps, b.metrics.peak_yaw_rate_radps, tol) << where;
      }
}

// A coefficient set handed in from C++ with another set's tables attached: the tyre never
// uses them (with tables off it evaluates the formula; with tables on, its own tables).
TEST(MagicFormulaCar, ACopiedSetsTablesAreNeverUsed) {
  Scenario s = load_scenario("", kMagicFormula);
  const MagicFormulaCoeffs own = *s.tyre_front.mf;
  MagicFormulaCoeffs other = own;
  other.PCX1 = 1.2;  // another Fx0 shape
  other.PEX1 = -0.5;
  const std::shared_ptr<const MfShapes> foreign = mf_shapes_for(other);
  MagicFormulaCoeffs handed = own;
  handed.shapes = foreign.get();
  s.tyre_front.mf = std::make_shared<const MagicFormulaCoeffs>(handed);
  for (bool tables : {false, true}) {
    s.numerics.mf_shape_tables = tables;
    const Model md(s);
    for (double sx : {-0.2, 0.05, 0.3}) {
      const double got = wheel_tyre_force(md, kFL, 0.0, false, sx, 0.02, 4000.0).Fx;
      const double want = mf_force(own, sx, 0.02, 4000.0, !own.tyre_side_left).Fx;
      if (tables)
        EXPECT_NEAR(got, want, 1e-12 * 4000.0) << sx;
      else
        EXPECT_EQ(got, want) << sx;
      EXPECT_GT(std::abs(mf_force(handed, sx, 0.02, 4000.0).Fx - want), 1.0) << sx;  // would show
    }
  }
}

// A non-finite shape factor or curvature gets no table (and no NaN key in the cache).
TEST(MagicFormulaCar, NoTableForANonFiniteShape) {
  MagicFormulaCoeffs c = *load_scenario("", kMagicFormula).tyre_front.mf;
  c.PCX1 = std::nan("");
  c.REX1 = std::numeric_limits<double>::infinity();
  const std::shared_ptr<const MfShapes> sh = mf_shapes_for(c);
  EXPECT_EQ(sh->fx[0], nullptr);
  EXPECT_EQ(sh->fx[1], nullptr);
  EXPECT_EQ(sh->gxa, nullptr);
  EXPECT_NE(sh->fy[0], nullptr);  // the others are the file's
}
