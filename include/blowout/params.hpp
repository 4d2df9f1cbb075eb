#pragma once
// Scenario parameters. Every default below is the paper configuration (docs/model.md);
// this is the only place in C++ where those numbers live. All values are SI.
//
// Each struct lists its fields once, beside them: `fields(self, v)` calls
// v.real(key, member, range, unit, doc), v.text(...), v.choice(...) per field, in file
// order. The scenario file's key of a field is its section (scenario.cpp) and that key.
// Loading, validation, the resolved echo, `blowout defaults` and the key list all walk
// these lists (fields.hpp).
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "blowout/fields.hpp"
#include "blowout/limits.hpp"
#include "blowout/types.hpp"

namespace blowout {

struct MagicFormulaCoeffs;  // magic_formula.hpp

struct SimulationParams {
  double t_end_s = 15.0;            // s, > 0: end of the run if the car has not stopped
  double v_stop_mps = 0.5;          // m/s, >= 0: the run ends when the speed falls to this
  double output_interval_s = 0.01;  // s, > 0: time between rows of timeseries.csv

  template <class S, class V>
  static void fields(S& s, V& v) {
    v.real("t_end_s", s.t_end_s, kPositive, "s", "end of the run if the car has not stopped");
    v.real("v_stop_mps", s.v_stop_mps, kNonNegative, "m/s",
           "the run ends when the CG's speed sqrt(vx^2 + vy^2) first falls to this");
    v.real("output_interval_s", s.output_interval_s, kEventInterval, "s",
           "time between rows of timeseries.csv (and the samples of the metrics)");
  }
};

struct InitialParams {
  double speed_mps = 100.0 / 3.6;  // m/s, > 0: initial forward speed, wheels free rolling

  template <class S, class V>
  static void fields(S& s, V& v) {
    v.real("speed_mps", s.speed_mps, kPositive, "m/s", "initial forward speed");
  }
};

// A named car (vehicle.preset): its body, wheels and tyres (docs/presets.md).
enum class Preset { Paper, FordEscort, Bmw320i, VwVanagon };
inline constexpr Choice<Preset> kPresetChoices[] = {{"paper", Preset::Paper},
                                                    {"ford_escort", Preset::FordEscort},
                                                    {"bmw_320i", Preset::Bmw320i},
                                                    {"vw_vanagon", Preset::VwVanagon}};

struct VehicleParams {
  Preset preset = Preset::Paper;        // the car the other values start from
  double mass_kg = 1500.0;              // m
  double yaw_inertia_kgm2 = 2500.0;     // Iz
  double cg_to_front_axle_m = 1.20;     // Lf
  double cg_to_rear_axle_m = 1.40;      // Lr
  double track_front_m = 1.55;          // Tf
  double track_rear_m = 1.55;           // Tr
  double cg_height_m = 0.55;            // h
  double wheel_inertia_kgm2 = 1.0;      // Iw, spin inertia of each wheel
  double brake_torque_max_Nm = 3000.0;  // T_max, per wheel
  double gravity_mps2 = 9.81;           // g
  double drag_area_m2 = 0.0;            // CdA (0: no drag, the paper)
  double air_density_kgpm3 = 1.2;       // rho
  double width_m = 1.8;                 // overall width (for the lane)
  // Front share of the lateral load transfer, in [0, 1]; unset: Lr / L (the paper's).
  std::optional<double> roll_stiffness_front_share;

  template <class S, class V>
  static void fields(S& s, V& v) {
    v.choice("preset", s.preset, kPresetChoices,
             "the car every other value starts from (docs/presets.md); keys given here win");
    v.real("mass_kg", s.mass_kg, kPositive, "kg", "vehicle mass m");
    v.real("yaw_inertia_kgm2", s.yaw_inertia_kgm2, kPositive, "kg m^2", "yaw inertia Iz");
    v.real("cg_to_front_axle_m", s.cg_to_front_axle_m, kPositive, "m", "CG to front axle Lf");
    v.real("cg_to_rear_axle_m", s.cg_to_rear_axle_m, kPositive, "m", "CG to rear axle Lr");
    v.real("track_front_m", s.track_front_m, kPositive, "m", "front track Tf");
    v.real("track_rear_m", s.track_rear_m, kPositive, "m", "rear track Tr");
    v.real("cg_height_m", s.cg_height_m, kPositive, "m", "CG height h");
    v.real("wheel_inertia_kgm2", s.wheel_inertia_kgm2, kPositive, "kg m^2",
           "spin inertia Iw of each wheel");
    v.real("brake_torque_max_Nm", s.brake_torque_max_Nm, kPositive, "N m",
           "brake torque limit T_max per wheel");
    v.real("gravity_mps2", s.gravity_mps2, kPositive, "m/s^2", "gravity g");
    v.real("drag_area_m2", s.drag_area_m2, kNonNegative, "m^2",
           "aerodynamic drag area CdA (0: no drag)");
    v.real("air_density_kgpm3", s.air_density_kgpm3, kPositive, "kg/m^3", "air density rho");
    v.real("width_m", s.width_m, kPositive, "m", "overall width of the car (for the lane)");
    v.optional_real("roll_stiffness_front_share", s.roll_stiffness_front_share, roll_front_share(s),
                    kUnitInterval, "-",
                    "front axle's share of the lateral load transfer (unset: Lr / L)");
  }
};

enum class TyreModel { Brush, MagicFormula };
inline constexpr Choice<TyreModel> kTyreModelChoices[] = {
    {"brush", TyreModel::Brush}, {"magic_formula", TyreModel::MagicFormula}};

// Why a brush tyre's key is refused for a tyre of another model.
inline std::string brush_keys_refusal(TyreModel model) {
  std::string why = "read only by a brush tyre, and this axle's model is \"" +
                    std::string(name_of(kTyreModelChoices, model)) + "\"";
  if (model == TyreModel::MagicFormula)
    why += " (its .tir file gives its stiffness and friction; a wet road: road.friction_factor)";
  return why;
}

// One axle's tyres (both tyres of an axle share these values). The brush keys are
// used by the brush model (a scenario file that gives them for a Magic Formula tyre is
// refused); a Magic Formula tyre takes its coefficients from a .tir file. The scenario
// loader sets its rolling_radius_m and rolling_resistance from the file (UNLOADED_RADIUS,
// QSY1) unless the file sets them; a scenario built in C++ sets them itself.
struct TyreParams {
  TyreModel model = TyreModel::Brush;
  std::string tir_file{};                 // Magic Formula: the .tir property file
  double rolling_radius_m = 0.30;         // R0 (MF: the file's UNLOADED_RADIUS unless set)
  double half_contact_length_m = 0.10;    // a0 (brush)
  double tread_stiffness_x_Npm2 = 4.0e6;  // ktx0, longitudinal, per unit length (brush)
  double tread_stiffness_y_Npm2 = 2.5e6;  // kty0, lateral, per unit length (brush)
  double friction = 0.9;                  // mu0 (mu_x = mu_y) (brush)
  double rolling_resistance = 0.0;        // f_r (MF: the file's QSY1 unless set)
  // The coefficients of tir_file (filled by the scenario loader; set it directly when
  // building a scenario in C++).
  std::shared_ptr<const MagicFormulaCoeffs> mf{};

  template <class S, class V>
  static void fields(S& s, V& v) {
    v.choice("model", s.model, kTyreModelChoices, "tyre model (docs/model.md)");
    v.text("tir_file", s.tir_file,
           "magic_formula: the .tir property file, relative to this file's folder (from "
           "--set: to the working directory); builtin:NAME for a file shipped in data/tyres/");
    v.real("rolling_radius_m", s.rolling_radius_m, kPositive, "m",
           "rolling radius R0 (magic_formula: the file's UNLOADED_RADIUS unless set)");
    // The brush model's own keys: refused for another model (a Magic Formula tyre's file
    // has them). A model with keys of its own declares them the same way, after
    // v.applies(s.model == ITS_MODEL, ...).
    v.applies(s.model == TyreModel::Brush, brush_keys_refusal(s.model));
    v.real("half_contact_length_m", s.half_contact_length_m, kPositive, "m",
           "brush: half contact length a0");
    v.real("tread_stiffness_x_Npm2", s.tread_stiffness_x_Npm2, kPositive, "N/m^2",
           "brush: longitudinal tread stiffness ktx0 (C_kappa = 2 ktx a^2)");
    v.real("tread_stiffness_y_Npm2", s.tread_stiffness_y_Npm2, kPositive, "N/m^2",
           "brush: lateral tread stiffness kty0 (C_alpha = 2 kty a^2)");
    v.real("friction", s.friction, kPositive, "-", "brush: tyre-road friction mu0 (mu_x = mu_y)");
    v.applies(true, "");
    v.real("rolling_resistance", s.rolling_resistance, kNonNegative, "-",
           "rolling resistance coefficient f_r (magic_formula: the file's QSY1 unless set)");
  }
};

// The burst tyre's parameters ramp linearly to ratio * nominal (docs/model.md).
struct BlowoutParams {
  int wheel = kFL;                        // kFL..kRR, or kNoWheel
  double onset_s = 1.0;                   // t0
  double duration_s = 0.5;                // length of the ramp
  double ratio_stiffness_x = 0.08;        // ktx (MF: LKX) burst / nominal
  double ratio_stiffness_y = 0.10;        // kty (MF: LKY) burst / nominal
  double ratio_radius = 2.0 / 3.0;        // R burst / nominal
  double ratio_contact_length = 2.0;      // a burst / nominal (brush only)
  double ratio_friction = 20.0;           // mu (MF: LMUX, LMUY) burst / nominal (the paper's x20)
  double ratio_rolling_resistance = 1.0;  // f_r burst / nominal

  static constexpr Choice<int> kWheelChoices[] = {
      {"FL", kFL}, {"FR", kFR}, {"RL", kRL}, {"RR", kRR}, {"none", kNoWheel}};

  template <class S, class V>
  static void fields(S& s, V& v) {
    v.choice("wheel", s.wheel, kWheelChoices, "burst tyre");
    v.real("onset_s", s.onset_s, kNonNegative, "s", "blow-out onset t0");
    v.real("duration_s", s.duration_s, kPositive, "s", "length of the parameter ramp");
    v.real("ratio_stiffness_x", s.ratio_stiffness_x, kPositive, "-",
           "longitudinal stiffness burst / nominal (brush ktx, magic_formula LKX)");
    v.real("ratio_stiffness_y", s.ratio_stiffness_y, kPositive, "-",
           "lateral stiffness burst / nominal (brush kty, magic_formula LKY)");
    v.real("ratio_radius", s.ratio_radius, kPositive, "-", "rolling radius burst / nominal");
    v.real("ratio_contact_length", s.ratio_contact_length, kPositive, "-",
           "contact length burst / nominal (brush only: the Magic Formula has none)");
    v.real("ratio_friction", s.ratio_friction, kPositive, "-",
           "friction burst / nominal (the paper's x20; magic_formula LMUX, LMUY)");
    v.real("ratio_rolling_resistance", s.ratio_rolling_resistance, kPositive, "-",
           "rolling resistance burst / nominal (published measurements: about 30)");
  }
};

// The driver's brake torque per wheel, a ramp from start_s.
struct DriverBrakeParams {
  double start_s = 1.5;     // t_brake
  double ramp_s = 0.2;      // t_ramp, >= 0 (0: a step)
  double front_Nm = 700.0;  // on each front wheel
  double rear_Nm = 350.0;   // on each rear wheel
  // When set, braking starts at the blow-out onset + this (start_s is not read).
  std::optional<double> start_after_onset_s;

  template <class S, class V>
  static void fields(S& s, V& v) {
    v.real("start_s", s.start_s, kNonNegative, "s", "start of braking");
    v.optional_real("start_after_onset_s", s.start_after_onset_s, kUnset, kNonNegative, "s",
                    "when set, braking starts at blowout.onset_s + this instead of start_s");
    v.real("ramp_s", s.ramp_s, kNonNegative, "s", "ramp time to full torque (0: a step)");
    v.real("front_Nm", s.front_Nm, kNonNegative, "N m", "torque on each front wheel");
    v.real("rear_Nm", s.rear_Nm, kNonNegative, "N m", "torque on each rear wheel");
  }
};

// Steering angle of both front wheels: a constant, or a piecewise-linear profile
// (held at its first and last values outside the given times).
struct DriverSteerParams {
  double angle_rad = 0.0;
  std::vector<std::pair<double, double>> points;  // (t_s, delta_rad), t increasing

  template <class S, class V>
  static void fields(S& s, V& v) {
    v.steer("angle_rad", "points", s);
  }
};

enum class ControllerType { None, Smc, Pid, Lqr };
enum class Allocation { OppositeSide, BothSides };
enum class DetectionMethod { Known, WheelSpeed };
inline constexpr Choice<ControllerType> kControllerChoices[] = {{"none", ControllerType::None},
                                                                {"smc", ControllerType::Smc},
                                                                {"pid", ControllerType::Pid},
                                                                {"lqr", ControllerType::Lqr}};
inline constexpr Choice<Allocation> kAllocationChoices[] = {
    {"opposite_side", Allocation::OppositeSide}, {"both_sides", Allocation::BothSides}};
inline constexpr Choice<DetectionMethod> kDetectionChoices[] = {
    {"known", DetectionMethod::Known}, {"wheel_speed", DetectionMethod::WheelSpeed}};

// The sliding-mode controller and the PID baseline (docs/controller.md).
struct ControllerParams {
  ControllerType type = ControllerType::None;
  double sample_time_s = 0.01;   // Ts, zero-order hold
  double gain_k = 2.0;           // k, rad/s^2, switching gain
  double boundary_layer = 0.02;  // Phi, rad/s
  double lambda = 0.0;           // 1/s, integral weight of the surface
  double detect_delay_s = 0.0;   // control starts at the detection (known: the onset) + this
  Allocation allocation = Allocation::OppositeSide;
  double actuator_time_constant_s = 0.0;  // first-order lag of the control torque; 0: none
  double slip_limit = 0.0;                // ABS-like limit on braking slip; 0: off
  // PID baseline on the yaw-rate error e = r - r_d (yaw-moment demand, N m).
  double pid_kp_Nms = 250000.0;  // N m per rad/s
  double pid_ki_Nm = 500000.0;   // N m per rad
  double pid_kd_Nms2 = 0.0;      // N m per rad/s^2
  // LQR on the linear bicycle model (docs/controller.md): the weights of its cost.
  double lqr_q_yaw_rate = 1.0e4;          // 1/(rad/s)^2, on the yaw-rate error
  double lqr_q_integral = 1.0e5;          // 1/rad^2, on the yaw-rate error's integral
  double lqr_q_lateral_velocity = 1.0e2;  // 1/(m/s)^2, on vy from its steady value
  double lqr_r_moment = 1.0e-7;           // 1/(N m)^2, on the yaw moment
  // Blow-out detection (docs/controller.md): told by the scenario, or from wheel speeds.
  DetectionMethod detection = DetectionMethod::Known;
  double detect_threshold = 0.05;  // q_i > 1 + this
  double detect_samples = 3;       // for this many consecutive samples
  // ABS: a two-threshold law on the total brake torque of each wheel, sampled every Ts.
  // The defaults are the first-generation law (released to the factor, reapplied at
  // once); the last three keys refine it (docs/controller.md).
  bool abs = false;
  double abs_slip_high = 0.15;         // release above this slip
  double abs_slip_low = 0.05;          // reapply below this slip
  double abs_release_factor = 0.3;     // released torque / commanded torque
  bool abs_release_repeat = false;     // release again at every sample above abs_slip_high
  double abs_reapply_step = 1.0;       // reapplied per sample, a fraction of the command
  double abs_reapply_speed_mps = 0.0;  // below this speed the step scales with the speed

  template <class S, class V>
  static void fields(S& s, V& v) {
    v.choice("type", s.type, kControllerChoices, "control law");
    v.real("sample_time_s", s.sample_time_s, kEventInterval, "s", "sample period Ts");
    // The laws' gains, the detector's and the ABS's keys are read whatever the choices
    // they depend on (a sweep may vary controller.type over a base that sets gains); the
    // resolved scenario says which are not used.
    const auto unless = [](std::string_view key, std::string_view value) {
      return "not used unless " + std::string(key) + " = " + std::string(value);
    };
    const auto unless_type = [&](ControllerType t) {
      return unless("controller.type", "\"" + std::string(name_of(kControllerChoices, t)) + "\"");
    };
    v.in_use(s.type == ControllerType::Smc, unless_type(ControllerType::Smc));
    v.real("gain_k", s.gain_k, kPositive, "rad/s^2", "SMC switching gain k");
    v.real("boundary_layer", s.boundary_layer, kPositive, "rad/s", "SMC boundary layer Phi");
    v.real("lambda", s.lambda, kNonNegative, "1/s", "SMC integral weight (s = e + lambda E)");
    v.in_use(s.type != ControllerType::None,
             "not used with controller.type = \"" +
                 std::string(name_of(kControllerChoices, ControllerType::None)) + "\"");
    v.real("detect_delay_s", s.detect_delay_s, kNonNegative, "s",
           "control starts when the blow-out is detected (known: at its onset) + this");
    v.choice("allocation", s.allocation, kAllocationChoices,
             "which wheels brake: the side opposite the burst tyre, or either side");
    v.real("actuator_time_constant_s", s.actuator_time_constant_s, kNonNegative, "s",
           "first-order lag of the control brake torque (0: none)");
    v.in_use(true, "");
    v.real("slip_limit", s.slip_limit, kSlipLimit, "-",
           "ABS-like limit on the braking slip of every wheel (0: off)");
    v.in_use(s.type == ControllerType::Pid, unless_type(ControllerType::Pid));
    v.real("pid_kp_Nms", s.pid_kp_Nms, kNonNegative, "N m s/rad", "PID proportional gain");
    v.real("pid_ki_Nm", s.pid_ki_Nm, kNonNegative, "N m/rad", "PID integral gain");
    v.real("pid_kd_Nms2", s.pid_kd_Nms2, kNonNegative, "N m s^2/rad", "PID derivative gain");
    v.in_use(s.type == ControllerType::Lqr, unless_type(ControllerType::Lqr));
    v.real("lqr_q_yaw_rate", s.lqr_q_yaw_rate, kPositive, "1/(rad/s)^2",
           "LQR weight on the yaw-rate error");
    v.real("lqr_q_integral", s.lqr_q_integral, kPositive, "1/rad^2",
           "LQR weight on the integral of the yaw-rate error");
    v.real("lqr_q_lateral_velocity", s.lqr_q_lateral_velocity, kPositive, "1/(m/s)^2",
           "LQR weight on the lateral velocity's departure from its steady value");
    v.real("lqr_r_moment", s.lqr_r_moment, kPositive, "1/(N m)^2", "LQR weight on the yaw moment");
    v.in_use(true, "");
    v.choice("detection", s.detection, kDetectionChoices,
             "how the controller learns of the blow-out: known (told the wheel and onset, the "
             "paper) or wheel_speed (from the wheel speeds)");
    v.in_use(
        s.detection == DetectionMethod::WheelSpeed,
        unless("controller.detection",
               "\"" + std::string(name_of(kDetectionChoices, DetectionMethod::WheelSpeed)) + "\""));
    v.real("detect_threshold", s.detect_threshold, kPositive, "-",
           "wheel_speed: a wheel is burst when its speed ratio q exceeds 1 + this");
    v.real("detect_samples", s.detect_samples, kCount, "-",
           "wheel_speed: for this many consecutive samples");
    v.in_use(true, "");
    v.boolean("abs", s.abs, "anti-lock braking on every wheel (replaces slip_limit)");
    v.in_use(s.abs, unless("controller.abs", "true"));
    v.real("abs_slip_high", s.abs_slip_high, kOpenUnit, "-",
           "ABS: release a wheel's torque when its slip exceeds this");
    v.real("abs_slip_low", s.abs_slip_low, kOpenUnit, "-",
           "ABS: reapply it when the slip falls below this (< abs_slip_high)");
    v.real("abs_release_factor", s.abs_release_factor, kOpenUnit, "-",
           "ABS: the released torque, a fraction of the commanded one");
    v.boolean("abs_release_repeat", s.abs_release_repeat,
              "ABS: release again by abs_release_factor at every sample the slip stays above "
              "abs_slip_high (false: released once, to the factor)");
    v.real("abs_reapply_step", s.abs_reapply_step, kReapplyStep, "-",
           "ABS: below abs_slip_low the torque comes back in steps of this fraction of the "
           "command per sample (1: at once)");
    v.real("abs_reapply_speed_mps", s.abs_reapply_speed_mps, kNonNegative, "m/s",
           "ABS: where a wheel's speed along its heading is below this, its reapply step "
           "shrinks in proportion to that speed (a change of wheel speed is a larger slip "
           "at a lower speed; 0: never)");
  }
};

enum class RoadType { Straight, Arc, Points };
inline constexpr Choice<RoadType> kRoadTypeChoices[] = {
    {"straight", RoadType::Straight}, {"arc", RoadType::Arc}, {"points", RoadType::Points}};

// The road (docs/model.md, road and lane): its centre line starts at the origin heading
// along +X; its curvature is a function of the arc length s. Its friction factor
// multiplies every tyre's friction.
struct RoadParams {
  RoadType type = RoadType::Straight;
  double radius_m = 400.0;    // arc: signed radius (positive: the road turns left)
  double start_m = 0.0;       // arc: straight lead-in before the transition
  double transition_m = 0.0;  // arc: clothoid from curvature 0 to 1 / radius_m
  std::vector<std::pair<double, double>> points;  // points: (s_m, curvature_1pm), s increasing
  double lane_width_m = 3.75;                     // the lane around the centre line
  double friction_factor = 1.0;                   // -, > 0 (a wet road: about 0.55)

  template <class S, class V>
  static void fields(S& s, V& v) {
    v.choice("type", s.type, kRoadTypeChoices,
             "shape of the centre line: straight, an arc after a lead-in and a clothoid, or "
             "curvature points");
    v.applies(s.type == RoadType::Arc, "read only by an arc road (road.type = \"arc\")");
    v.real("radius_m", s.radius_m, kAnyNumber, "m",
           "arc: radius, signed (positive: the road turns left), |radius_m| >= 1");
    v.real("start_m", s.start_m, kNonNegative, "m", "arc: straight lead-in before the transition");
    v.real("transition_m", s.transition_m, kNonNegative, "m",
           "arc: length of the clothoid from curvature 0 to 1 / radius_m (0: none)");
    v.applies(s.type == RoadType::Points, "read only by a points road (road.type = \"points\")");
    v.pairs("points", s.points, "s_m", "curvature_1pm",
            "points: [[s_m, curvature_1pm], ...], s increasing, curvature positive to the left "
            "and |curvature| <= 1, piecewise linear, held outside");
    v.applies(true, "");
    v.real("lane_width_m", s.lane_width_m, kPositive, "m",
           "width of the lane around the centre line (the car leaves it when |e_y| > "
           "(lane_width_m - vehicle.width_m) / 2)");
    v.real("friction_factor", s.friction_factor, kPositive, "-",
           "multiplies the friction of every tyre (brush mu, magic_formula LMUX and LMUY); a "
           "wet road is about 0.55");
  }
};

enum class DriverModel { OpenLoop, PathFollower };
inline constexpr Choice<DriverModel> kDriverModelChoices[] = {
    {"open_loop", DriverModel::OpenLoop}, {"path_follower", DriverModel::PathFollower}};

// Who steers (docs/model.md, the driver): the open-loop angle or profile of
// [driver.steer], or a path follower that steers along the road's centre line (pure
// pursuit, a reaction time after the blow-out, a lagged, rate-limited arm).
struct DriverParams {
  DriverModel model = DriverModel::OpenLoop;
  double sample_time_s = 0.01;  // the driver's sample period (zero-order hold)
  double preview_time_s = 1.0;  // preview distance d = max(preview_min_m, this * vx)
  double preview_min_m = 5.0;
  double gain = 1.0;              // on the steady-state steer of the pure-pursuit curvature
  double reaction_time_s = 1.0;   // from the onset the command is held this long
  double lag_s = 0.2;             // first-order lag of the steer angle (the arm)
  double rate_limit_radps = 0.5;  // at the road wheels
  double max_angle_rad = 0.6;     // |delta| at most this

  template <class S, class V>
  static void fields(S& s, V& v) {
    v.choice("model", s.model, kDriverModelChoices,
             "open_loop: the steer angle or profile of [driver.steer]; path_follower: steers "
             "along the road's centre line");
    v.applies(s.model != DriverModel::OpenLoop,
              "read only by a driver that steers (driver.model other than \"open_loop\")");
    v.real("sample_time_s", s.sample_time_s, kEventInterval, "s", "the driver's sample period");
    v.applies(s.model == DriverModel::PathFollower,
              "read only by the path follower (driver.model = \"path_follower\")");
    v.real("preview_time_s", s.preview_time_s, kNonNegative, "s",
           "preview distance = max(preview_min_m, preview_time_s * vx)");
    v.real("preview_min_m", s.preview_min_m, kPositive, "m", "shortest preview distance");
    v.real("gain", s.gain, kPositive, "-",
           "multiplies the steady-state steer angle of the pure-pursuit curvature");
    v.real("reaction_time_s", s.reaction_time_s, kNonNegative, "s",
           "after the blow-out onset the driver holds the command it had for this long");
    v.real("lag_s", s.lag_s, kPositive, "s", "first-order lag of the steer angle (the arm)");
    v.real("rate_limit_radps", s.rate_limit_radps, kPositive, "rad/s",
           "largest steer rate at the road wheels");
    v.real("max_angle_rad", s.max_angle_rad, kSteerLimit, "rad", "largest steer angle |delta|");
  }
};

enum class Method { Auto, Ark3, Ark4, Dopri5, Rk4 };
inline constexpr Choice<Method> kMethodChoices[] = {{"auto", Method::Auto},
                                                    {"ark3", Method::Ark3},
                                                    {"ark4", Method::Ark4},
                                                    {"dopri5", Method::Dopri5},
                                                    {"rk4", Method::Rk4}};

// The adaptive methods' tolerances: > 0 and at most 0.1. A step is accepted when its
// error estimate is below abs_tol + rel_tol * |x|; looser than a tenth (of the value, or
// of the state's unit) accepts errors as large as what is computed: no digit is right
// (the paper's SMC case, rows every 0.5 s: its peak yaw rate 4 to 5 times too large at
// rel_tol = 0.5).
inline constexpr Range kTolerance{0.0, 0.1, false, true};

struct NumericsParams {
  double slip_speed_floor_mps = 1.0;    // v_eps: slip denominators never fall below this
  double lock_speed_omega_radps = 1.0;  // omega_eps: brake torque fades in below this
  Method method = Method::Auto;         // auto, ark3, ark4, dopri5: adaptive; rk4: fixed
  double rel_tol = 2e-5;                // relative tolerance of the adaptive methods, <= 0.1
  double abs_tol = 1e-6;                // absolute tolerance of the adaptive methods, <= 0.1
  double fixed_step_s = 1e-4;           // rk4 step
  double load_transfer_tol = 1e-10;     // relative tolerance of the load loop
  bool mf_shape_tables = true;          // Magic Formula shapes from tables (mf_shapes.hpp)

  template <class S, class V>
  static void fields(S& s, V& v) {
    v.real("slip_speed_floor_mps", s.slip_speed_floor_mps, kPositive, "m/s",
           "v_eps: slip denominators never fall below this");
    v.real("lock_speed_omega_radps", s.lock_speed_omega_radps, kPositive, "rad/s",
           "omega_eps: brake torque fades in below this wheel speed");
    v.choice("method", s.method, kMethodChoices,
             "integrator: auto (ark3 where the wheel spins are stiff, dopri5 where not), ark3 "
             "or ark4 (adaptive IMEX, implicit in the wheel spins), dopri5 (adaptive, explicit) "
             "or rk4 (fixed step); docs/model.md");
    v.real("rel_tol", s.rel_tol, kTolerance, "-", "relative tolerance of the adaptive methods");
    v.real("abs_tol", s.abs_tol, kTolerance, "-",
           "absolute tolerance of the adaptive methods, in each state entry's own unit (m, m/s, "
           "rad, rad/s, N m)");
    v.real("fixed_step_s", s.fixed_step_s, kPositive, "s", "rk4 step");
    v.real("load_transfer_tol", s.load_transfer_tol, kPositive, "-",
           "relative tolerance of the load-transfer loop");
    v.boolean("mf_shape_tables", s.mf_shape_tables,
              "Magic Formula tyres: their shape functions (sin(C atan(...)), cos(C atan(...)), "
              "atan) from piecewise-polynomial tables, within 1.6e-14 of the formula and at "
              "half its cost; false: the formula and its load pass in dual numbers, as before "
              "the tables (docs/model.md)");
  }
};

struct Scenario {
  std::string name = "paper-default";
  std::string description;
  SimulationParams simulation;
  InitialParams initial;
  VehicleParams vehicle;
  TyreParams tyre_front;
  TyreParams tyre_rear{.tread_stiffness_y_Npm2 = 3.25e6};
  RoadParams road;
  BlowoutParams blowout;
  DriverParams driver;
  DriverBrakeParams brake;
  DriverSteerParams steer;
  ControllerParams controller;
  NumericsParams numerics;

  // The sections of a scenario file, in file order: v.section(name, doc), then the
  // section's own field list.
  template <class S, class V>
  static void fields(S& s, V& v) {
    v.section("", "");
    v.text("name", s.name, "short name of the scenario (default: the file name)");
    v.text("description", s.description, "what the scenario is for");
    v.section("simulation", "length of the run and output sampling");
    SimulationParams::fields(s.simulation, v);
    v.section("initial", "initial state: straight ahead, wheels rolling freely");
    InitialParams::fields(s.initial, v);
    v.section("vehicle", "body and wheels");
    VehicleParams::fields(s.vehicle, v);
    v.section("tyre.front", "both front tyres (nominal)");
    TyreParams::fields(s.tyre_front, v);
    v.section("tyre.rear", "both rear tyres (nominal)");
    TyreParams::fields(s.tyre_rear, v);
    v.section("road", "the road");
    RoadParams::fields(s.road, v);
    v.section("blowout", "the burst tyre's parameters ramp linearly to ratio * nominal");
    BlowoutParams::fields(s.blowout, v);
    v.section("driver", "who steers: the open-loop inputs, or a path follower");
    DriverParams::fields(s.driver, v);
    v.section("driver.brake", "driver brake torque: a ramp from start_s, then held");
    DriverBrakeParams::fields(s.brake, v);
    v.section("driver.steer", "open-loop front steer angle (positive left)");
    v.applies(s.driver.model == DriverModel::OpenLoop,
              "an open-loop steer input, read only with driver.model = \"open_loop\" (any other "
              "driver steers itself; one driver steers)");
    DriverSteerParams::fields(s.steer, v);
    v.section("controller", "stability controller, sampled with a zero-order hold");
    ControllerParams::fields(s.controller, v);
    v.section("numerics", "integration and regularisation");
    NumericsParams::fields(s.numerics, v);
  }
};

// The front axle's share of the lateral load transfer as used: the scenario's, else
// Lr / L.
inline double roll_front_share(const VehicleParams& v) {
  return v.roll_stiffness_front_share.value_or(v.cg_to_rear_axle_m /
                                               (v.cg_to_front_axle_m + v.cg_to_rear_axle_m));
}

}  // namespace blowout
