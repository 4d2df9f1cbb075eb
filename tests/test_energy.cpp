// The energy balance of the vehicle model (docs/model.md, equations of motion).
//
// The car stores kinetic energy in its body and its wheels' spin, and nowhere else (no
// suspension, no pitch or roll, a flat road, no steering inertia):
//   T = 1/2 m (vx^2 + vy^2) + 1/2 Iz r^2 + sum_i 1/2 Iw omega_i^2.
// From eqs (1)-(7), with the body forces Fbx, Fby the wheel-frame forces Fx, Fy turned
// by the steer angle, the r vy and r vx terms of (1)-(2) cancel in vx (1) + vy (2), and
// Fbx (vx - r y_i) + Fby (vy + r x_i) = Fx u_i + Fy w_i (u, w the wheel centre's velocity
// along and across the wheel), so that
//   dT/dt = sum_i [Fx_i (u_i - omega_i R_i) + Fy_i w_i]        the tyres' slip power
//         - sum_i (Tb_i + f_r,i max(Fz_i, 0) R_i) clamp(omega_i / omega_eps, -1, 1) omega_i
//                                                             brakes, rolling resistance
//         - 1/2 rho CdA v^3                                   the drag.
// The kinematics here are computed from the state as the documentation states them, not
// read from the model; the forces and torques are the model's (its diagnostics). The
// model has no drive torque: "driving" below is a wheel turning faster than it rolls.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "blowout/inputs.hpp"
#include "blowout/magic_formula.hpp"
#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"
#include "blowout/vehicle.hpp"

using namespace blowout;

namespace {

// The paper's car with a front-left burst, drag and rolling resistance on (the burst
// tyre's rising thirtyfold), on brush or Magic Formula tyres.
// `more`: further settings.
Scenario energy_car(bool magic_formula, const std::vector<std::string>& more = {}) {
  std::vector<std::string> sets = {
      "vehicle.drag_area_m2=0.7", "tyre.front.rolling_resistance=0.013",
      "tyre.rear.rolling_resistance=0.013", "blowout.ratio_rolling_resistance=30"};
  if (magic_formula)
    for (const char* axle : {"front", "rear"}) {
      sets.push_back(std::string("tyre.") + axle + ".model=magic_formula");
      sets.push_back(std::string("tyre.") + axle + ".tir_file=builtin:pac2002_commonroad.tir");
    }
  sets.insert(sets.end(), more.begin(), more.end());
  return load_scenario("", sets);
}

double kinetic_energy(const Model& md, const StateVec& x) {
  double T = 0.5 * md.m * (x[st::Vx] * x[st::Vx] + x[st::Vy] * x[st::Vy]) +
             0.5 * md.Iz * x[st::R] * x[st::R];
  for (int i = 0; i < kWheels; ++i) T += 0.5 * md.Iw * x[st::Omega + i] * x[st::Omega + i];
  return T;
}

// The powers of what acts on the car at state x, from the forces and torques of the
// diagnostics d, p the blow-out's progress. `scale` is the sum of the magnitudes of the
// terms: the size rounding is relative to.
struct Powers {
  PerWheel<double> slip{};  // W, each tyre's slip power
  double tyres = 0.0, torques = 0.0, drag = 0.0, scale = 0.0;
  double total() const { return tyres + torques + drag; }
};

Powers powers(const Scenario& s, const StateVec& x, const Diagnostics& d, double p) {
  const auto& v = s.vehicle;
  const double lf = v.cg_to_front_axle_m, lr = v.cg_to_rear_axle_m;
  const PerWheel<double> xw{lf, lf, -lr, -lr};
  const PerWheel<double> yw{v.track_front_m / 2, -v.track_front_m / 2, v.track_rear_m / 2,
                            -v.track_rear_m / 2};
  const double vx = x[st::Vx], vy = x[st::Vy], r = x[st::R];
  Powers P;
  for (int i = 0; i < kWheels; ++i) {
    const double delta = is_front(i) ? d.delta : 0.0;
    const double vxi = vx - r * yw[i], vyi = vy + r * xw[i];
    const double u = vxi * std::cos(delta) + vyi * std::sin(delta);
    const double w = -vxi * std::sin(delta) + vyi * std::cos(delta);
    const double omega = x[st::Omega + i];
    const double along = d.Fx[i] * (u - omega * d.R[i]), across = d.Fy[i] * w;
    P.slip[i] = along + across;
    P.tyres += P.slip[i];
    // The torques opposing the spin: the brake and the rolling resistance, which rises
    // with the blow-out's ramp on the burst tyre.
    double f_r = is_front(i) ? s.tyre_front.rolling_resistance : s.tyre_rear.rolling_resistance;
    if (i == s.blowout.wheel) f_r *= 1.0 + (s.blowout.ratio_rolling_resistance - 1.0) * p;
    const double lock = std::clamp(omega / s.numerics.lock_speed_omega_radps, -1.0, 1.0);
    const double brake = -d.Tb[i] * lock * omega;
    const double rolling = -f_r * std::max(d.Fz[i], 0.0) * d.R[i] * lock * omega;
    P.torques += brake + rolling;
    P.scale += std::abs(d.Fx[i] * u) + std::abs(d.Fx[i] * omega * d.R[i]) + std::abs(across) +
               std::abs(brake) + std::abs(rolling);
  }
  const double speed = std::hypot(vx, vy);
  P.drag = -0.5 * v.air_density_kgpm3 * v.drag_area_m2 * speed * speed * speed;
  P.scale += std::abs(P.drag);
  return P;
}

// dT/dt from the state derivative.
double kinetic_energy_rate(const Model& md, const StateVec& x, const StateVec& dx) {
  double rate =
      md.m * (x[st::Vx] * dx[st::Vx] + x[st::Vy] * dx[st::Vy]) + md.Iz * x[st::R] * dx[st::R];
  for (int i = 0; i < kWheels; ++i) rate += md.Iw * x[st::Omega + i] * dx[st::Omega + i];
  return rate;
}

// One state of the balance: a name, the inputs and the state.
struct Case {
  std::string name;
  Inputs in;
  StateVec x;
};

// The states the balance is checked at: named ones (rolling, braking, driving, steered,
// sliding, locked, reversing wheels, below the slip floor, during and after the blow-out
// ramp), then random ones.
std::vector<Case> states(const Model& md, const Scenario& s) {
  std::vector<Case> cases;
  const double v0 = s.initial.speed_mps;
  const StateVec rolling = initial_state(md, v0);
  auto add = [&](std::string name, double t, auto&& edit) {
    Case c{std::move(name), OpenLoopInputs(s).at(t, PerWheel<double>{}), rolling};
    // The applied torques of an actuator lag and the ABS's factors, read only by the
    // cars that have them.
    c.x[st::Act + kFL] = 900.0, c.x[st::Act + kRR] = 2500.0;
    c.in.brake_factor = {1.0, 0.4, 0.0, 1.0};
    edit(c.in, c.x);
    cases.push_back(std::move(c));
  };
  auto scale_spins = [](StateVec& x, double f) {
    for (int i = 0; i < kWheels; ++i) x[st::Omega + i] *= f;
  };
  add("rolling", 0.5, [](Inputs&, StateVec&) {});
  add("braking", 3.0, [&](Inputs&, StateVec& x) { scale_spins(x, 0.97); });
  add("braking hard, control torque", 3.0, [&](Inputs& in, StateVec& x) {
    scale_spins(x, 0.8);
    in.Tcontrol = {1500.0, 0.0, 4000.0, -200.0};  // beyond T_max, and a negative one
  });
  add("driving", 0.5, [&](Inputs&, StateVec& x) { scale_spins(x, 1.05); });
  add("wheel spinning up", 0.5, [&](Inputs&, StateVec& x) { x[st::Omega + kRL] *= 1.6; });
  add("steered", 0.5, [&](Inputs& in, StateVec& x) {
    in.delta = 0.04;
    x[st::Vy] = 0.6;
    x[st::R] = 0.25;
  });
  add("steered and braking", 3.0, [&](Inputs& in, StateVec& x) {
    in.delta = -0.08;
    x[st::Vy] = -1.2;
    x[st::R] = -0.4;
    scale_spins(x, 0.9);
  });
  add("sliding sideways", 3.0, [&](Inputs& in, StateVec& x) {
    in.delta = 0.3;
    x[st::Vx] = 15.0;
    x[st::Vy] = 9.0;
    x[st::R] = 1.8;
    scale_spins(x, 0.5);
  });
  add("spinning backwards", 3.0, [&](Inputs&, StateVec& x) {
    x[st::Vx] = -6.0;
    x[st::Vy] = 4.0;
    x[st::R] = -2.5;
    x[st::Omega + kFL] = 0.3;   // inside the lock regularisation
    x[st::Omega + kFR] = -0.7;  // turning backwards
    x[st::Omega + kRL] = -20.0;
    x[st::Omega + kRR] = 0.0;
  });
  add("locked", 3.0, [&](Inputs&, StateVec& x) { scale_spins(x, 0.004); });
  add("slow, below the slip floor", 3.0, [&](Inputs& in, StateVec& x) {
    in.delta = 0.2;
    x[st::Vx] = 0.6;
    x[st::Vy] = 0.3;
    x[st::R] = 0.1;
    for (int i = 0; i < kWheels; ++i) x[st::Omega + i] = 1.5 + 0.4 * i;
  });
  add("blow-out ramp", 1.25, [&](Inputs& in, StateVec& x) {
    in.delta = 0.01;
    x[st::Vy] = 0.3;
    x[st::R] = 0.1;
    x[st::Omega + kFL] *= 0.9;
  });
  add("burst, braking", 1.6, [&](Inputs&, StateVec& x) {
    x[st::Vy] = -0.5;
    x[st::R] = 0.3;
    scale_spins(x, 0.95);
  });
  // Random states: speeds, yaw rates, slips and steer angles of every sign and size,
  // at times before, during and after the ramp and the braking.
  std::mt19937 gen(20240611);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int k = 0; k < 400; ++k) {
    add("random " + std::to_string(k), 2.0 * (1.0 + U(gen)), [&](Inputs& in, StateVec& x) {
      in.delta = 0.3 * U(gen);
      for (double& T : in.Tcontrol) T = 1500.0 * (1.0 + U(gen));
      x[st::Vx] = v0 * (0.6 + 0.6 * U(gen));
      x[st::Vy] = 5.0 * U(gen);
      x[st::R] = 1.5 * U(gen);
      for (int i = 0; i < kWheels; ++i)
        x[st::Omega + i] = (x[st::Vx] / md.rolling_radius(i, in.blowout_progress)) *
                           (k % 2 ? 1.0 + 0.3 * U(gen) : 0.5 * (1.0 + U(gen)));
    });
  }
  return cases;
}

}  // namespace

TEST(EnergyBalance, KineticEnergyChangesAtThePowerOfTheForcesAtEveryState) {
  const std::vector<std::pair<std::string, Scenario>> cars = {
      {"brush", energy_car(false)},
      {"Magic Formula", energy_car(true)},
      {"brush, slip limiter, actuator lag",
       energy_car(false, {"controller.type=smc", "controller.slip_limit=0.12",
                          "controller.actuator_time_constant_s=0.02"})},
      {"Magic Formula, ABS", energy_car(true, {"controller.type=smc", "controller.abs=true"})}};
  for (const auto& [car, s] : cars) {
    const bool mf = s.tyre_front.model == TyreModel::MagicFormula;
    const Model md(s);
    ASSERT_EQ(md.act_tau > 0.0, car.find("lag") != std::string::npos) << car;
    ASSERT_EQ(md.abs, car.find("ABS") != std::string::npos) << car;
    ASSERT_EQ(md.slip_limit > 0.0, car.find("limiter") != std::string::npos) << car;
    int unsolved = 0;
    const std::vector<Case> cases = states(md, s);
    for (const Case& c : cases) {
      Data data;
      StateVec dx;
      Diagnostics d;
      try {
        derivative(md, c.in, c.x, data, dx, &d);
      } catch (const SimulationError&) {
        // No loads solve the load-transfer loop: mid-ramp the burst tyre's friction is
        // several times the road's, and where that friction times the load an
        // acceleration moves onto the tyre exceeds the car's mass, each pass moves more
        // load than the last (a car that would tip over). A random state can be such a
        // one; there is no derivative there and no balance to check.
        ASSERT_EQ(c.name.rfind("random", 0), 0u) << c.name;
        ++unsolved;
        continue;
      }
      const Powers P = powers(s, c.x, d, c.in.blowout_progress);
      const double rate = kinetic_energy_rate(md, c.x, dx);
      // To rounding: the terms are summed in another order than the model's.
      EXPECT_NEAR(rate, P.total(), 1e-13 * P.scale + 1e-9)
          << car << ", " << c.name << ": tyres " << P.tyres << " W, torques " << P.torques
          << " W, drag " << P.drag << " W";
      // A tyre makes no energy: the brush tyre's slip power is never positive.
      if (!mf) {
        for (int i = 0; i < kWheels; ++i) EXPECT_LE(P.slip[i], 0.0) << c.name << ", wheel " << i;
      }
    }
    EXPECT_LE(unsolved, 2);  // the check is not vacuous
  }
}

TEST(EnergyBalance, KineticEnergyLostOverARunIsTheWorkOfTheForces) {
  // Whole runs, integrated tightly and sampled every quarter of a millisecond; the work of the
  // forces is the power's integral by Simpson's rule. The inputs' kinks (the blow-out's ramp, the
  // driver's brake ramp) fall on even samples, where Simpson's panels meet, and the controller acts
  // through an actuator lag, so that its torques are continuous.
  struct Run {
    std::string name;
    Scenario s;
    double rel = 1e-10;  // of the integral of |P|: the quadrature's and the integrator's error
  };
  std::vector<Run> runs;
  for (bool mf : {false, true}) {
    Scenario s = energy_car(mf);
    runs.push_back({mf ? "Magic Formula, open loop" : "brush, open loop", s});
    s.controller.type = ControllerType::Smc;
    s.controller.actuator_time_constant_s = 0.02;
    s.steer.angle_rad = 0.01;
    runs.push_back({mf ? "Magic Formula, SMC, steered" : "brush, SMC, steered", s});
  }
  // A spin on a wet road: every tyre sliding, wheels locking.
  Scenario wet = energy_car(false);
  wet.road.friction_factor = 0.55;
  // The slips' kinks where |u| falls below v_eps and the lock regularisation's make
  // the power less smooth: Simpson's rule is less accurate (its error falls from 3.6e-2
  // to 1.7e-3 and 6.5e-4 J as the step halves from 1 ms, while the others' fall by
  // eight or more each time).
  runs.push_back({"brush, wet road, spinning", wet, 1e-8});
  const double h = 2.5e-4;  // s, the sampling
  for (Run& run : runs) {
    Scenario& s = run.s;
    s.simulation.t_end_s = 4.0;
    s.simulation.output_interval_s = h;
    s.numerics.method = Method::Dopri5;
    s.numerics.rel_tol = s.numerics.abs_tol = 1e-12;
    const Model md(s);
    const OpenLoopInputs open(s);
    const RunResult r = simulate(s);
    ASSERT_FALSE(r.metrics.stopped) << run.name;
    const std::size_t n = r.samples.size() - 1;
    ASSERT_EQ(n, 16000u) << run.name;
    std::vector<double> P(n + 1);
    double magnitude = 0.0;  // the integral of |P|
    for (std::size_t k = 0; k <= n; ++k) {
      const Sample& smp = r.samples[k];
      ASSERT_NEAR(smp.t, h * k, 1e-12) << run.name;
      const Powers pw = powers(s, smp.x, smp.d, open.blowout_progress(smp.t));
      P[k] = pw.total();
      magnitude += h * std::abs(P[k]);
    }
    double work = 0.0;
    for (std::size_t k = 0; k + 2 <= n; k += 2) work += h / 3 * (P[k] + 4 * P[k + 1] + P[k + 2]);
    const double change =
        kinetic_energy(md, r.samples.back().x) - kinetic_energy(md, r.samples.front().x);
    EXPECT_NEAR(change, work, run.rel * magnitude)
        << run.name << ": T changes by " << change << " J, the forces do " << work << " J";
  }
}

namespace {

// The largest slip power per unit slip speed, Fx sx + Fy sy (the slip power divided by
// the slip denominator max(|u|, v_eps) > 0), of the car's front tyres and its rear left
// one, nominal and burst (half-way through the ramp and at its end), over slips of every
// sign and size from 1e-7 to 10 and loads up to 8 kN. A tyre that makes no energy gives
// at most 0.
double largest_slip_power(const Scenario& s) {
  const Model md(s);
  std::vector<double> slips{0.0};
  for (int k = 0; k <= 80; ++k) {
    slips.push_back(std::pow(10.0, -7.0 + 0.1 * k));
    slips.push_back(-slips.back());
  }
  double largest = -1.0;
  for (int wheel : {kFL, kFR, kRL})
    for (double p : {0.0, 0.5, 1.0})
      for (double fz : {500.0, 2000.0, 4000.0, 8000.0})
        for (double sx : slips)
          for (double sy : slips) {
            const TyreForce f = wheel_tyre_force(md, wheel, p, p > 0.0, sx, sy, fz);
            largest = std::max(largest, f.Fx * sx + f.Fy * sy);
          }
  return largest;
}

// The Magic Formula car with the file's shifts (SHx, SVx, SHy, SVy and the
// kappa-induced side force SVyk, which give a force at zero slip) removed.
Scenario without_shifts(Scenario s) {
  for (TyreParams* t : {&s.tyre_front, &s.tyre_rear}) {
    auto c = std::make_shared<MagicFormulaCoeffs>(*t->mf);
    c->PHX1 = c->PHX2 = c->PVX1 = c->PVX2 = 0.0;
    c->PHY1 = c->PHY2 = c->PVY1 = c->PVY2 = 0.0;
    c->RVY1 = c->RVY2 = 0.0;
    t->mf = c;
  }
  return s;
}

}  // namespace

TEST(EnergyBalance, ATyreMakesNoEnergyUnlessItsFormulaHasAForceAtZeroSlip) {
  // The brush tyre's force opposes its slip, always: Fx sx = -2 ktx a^2 G sx^2 <= 0.
  EXPECT_LE(largest_slip_power(energy_car(false)), 0.0);
  // So does the Magic Formula's without its shifts: even where the combined-slip weight
  // Gxa turns negative (RCX1 > 1: at 10% braking slip and a slip angle of 45 degrees or
  // more the tyre pushes forward), the lateral slip's dissipation outweighs it.
  const Scenario mf = energy_car(true);
  EXPECT_LE(largest_slip_power(without_shifts(mf)), 0.0);
  // With them, the shipped file's tyre has a force at zero slip, and so, between zero
  // slip and the slip of zero force, a force along its slip: it gives energy. That is
  // the formula's, not the model's (docs/model.md, blow-out: the burst tyre's side force).
  EXPECT_GT(largest_slip_power(mf), 0.0);
}
