#pragma once
// Where time advances: the simulator samples the controller, holds its torques,
// integrates to the next event (the integrator unit, src/integrator.hpp), records
// outputs and locates the stop.
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "blowout/controller.hpp"
#include "blowout/errors.hpp"
#include "blowout/params.hpp"
#include "blowout/road.hpp"
#include "blowout/vehicle.hpp"

namespace blowout {

// One recorded instant (every output interval, and the final instant).
struct Sample {
  double t = 0.0;
  StateVec x{};           // the state
  double path_m = 0.0;    // m, the path since the blow-out onset (since t = 0 without one)
  PathCoords road;        // the CG's path coordinates on the road (s, e_y, e_psi)
  double beta_rad = 0.0;  // rad, the sideslip atan2(vy, vx)
  Diagnostics d;
  Hold hold;  // the commanded control torques held at t
  ControlSignals ctrl;
};

// docs/model.md.
struct Metrics {
  double stop_time_s = 0.0;
  bool stopped = false;
  double speed_end_mps = 0.0;
  double x_end_m = 0.0, y_end_m = 0.0, psi_end_rad = 0.0;
  double max_lateral_deviation_m = 0.0;
  double lateral_offset_end_m = 0.0;
  double heading_error_end_rad = 0.0;
  std::optional<double> lane_exit_time_s;
  double peak_yaw_rate_radps = 0.0;
  double peak_sideslip_rad = 0.0;
  bool spun = false;
  double path_after_blowout_m = 0.0;
  double peak_brake_torque_control_Nm = 0.0;
  double control_effort_Nms = 0.0;           // integral of the summed commanded control torques
  double control_chatter_Nmps = 0.0;         // their total variation over the controlled time
  std::optional<double> detection_time_s;    // when the detector fired, or none
  std::string_view detected_wheel = "none";  // FL, FR, RL, RR or none
};

// The metrics by name, in the order of docs/model.md: f(name, value), value a double, a bool,
// an optional<double> or a std::string_view (a name). The one list behind summary.json, the report
// and results.csv.
template <class F>
void for_each_metric(const Metrics& m, F&& f) {
  f("stop_time_s", m.stop_time_s);
  f("stopped", m.stopped);
  f("speed_end_mps", m.speed_end_mps);
  f("x_end_m", m.x_end_m);
  f("y_end_m", m.y_end_m);
  f("psi_end_rad", m.psi_end_rad);
  f("max_lateral_deviation_m", m.max_lateral_deviation_m);
  f("lateral_offset_end_m", m.lateral_offset_end_m);
  f("heading_error_end_rad", m.heading_error_end_rad);
  f("lane_exit_time_s", m.lane_exit_time_s);
  f("peak_yaw_rate_radps", m.peak_yaw_rate_radps);
  f("peak_sideslip_rad", m.peak_sideslip_rad);
  f("spun", m.spun);
  f("path_after_blowout_m", m.path_after_blowout_m);
  f("peak_brake_torque_control_Nm", m.peak_brake_torque_control_Nm);
  f("control_effort_Nms", m.control_effort_Nms);
  f("control_chatter_Nmps", m.control_chatter_Nmps);
  f("detection_time_s", m.detection_time_s);
  f("detected_wheel", m.detected_wheel);
}

// How far the CG may drift from the centre line before the car leaves its lane, m:
// (lane width - car width) / 2 (0.975 m for the paper's 1.8 m car in a 3.75 m lane).
inline double lane_exit_offset(const Scenario& s) {
  return 0.5 * (s.road.lane_width_m - s.vehicle.width_m);
}

// Below this speed the sideslip angle is not counted in its peak (it means nothing near
// standstill), m/s.
inline constexpr double kSideslipMinSpeed_mps = 5.0;

// The car has spun (Metrics::spun) once its heading error against the road exceeds this,
// rad (90 degrees).
inline constexpr double kSpinHeading_rad = 0.5 * std::numbers::pi;

struct RunResult {
  Metrics metrics;
  std::vector<Sample> samples;  // empty unless recording was asked for
  long steps = 0;               // accepted integrator steps
  long rejected = 0;            // rejected integrator steps (adaptive methods)
  // What makes the results doubtful, one line each (rk4 at a step beyond its stability
  // limit); the command line prints them as warnings.
  std::vector<std::string> warnings;
};

struct RunOptions {
  bool record = true;  // keep every sample (for timeseries.csv)
  // Memory for the samples, not null: taken by the run (its contents dropped), to be given
  // back by the caller (storage = std::move(result.samples)). A caller that records many
  // runs (the Python module, per thread) so allocates it once, instead of a few hundred
  // kilobytes that glibc hands back to the kernel and faults in again at every run.
  std::vector<Sample>* storage = nullptr;
};

// Runs one scenario from its initial state to t_end or the stop. Throws
// SimulationError on a numerical failure.
RunResult simulate(const Scenario& scenario, const RunOptions& options = {});

}  // namespace blowout
