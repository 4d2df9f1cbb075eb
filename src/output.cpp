#include "blowout/output.hpp"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <optional>
#include <type_traits>

#include "blowout/scenario.hpp"
#include "blowout/version.hpp"

namespace blowout {

namespace fs = std::filesystem;

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// Per-wheel column groups, in CSV order.
struct WheelColumn {
  const char* prefix;
  const char* unit;  // suffix after the wheel, "" for dimensionless
};
constexpr WheelColumn kWheelColumns[] = {
    {"omega", "_radps"}, {"Fz", "_N"},  {"Fx", "_N"},     {"Fy", "_N"}, {"sx", ""},
    {"sy", ""},          {"Tb", "_Nm"}, {"Tctrl", "_Nm"}, {"R", "_m"},
};

void put(std::string& out, double v) {
  v += 0.0;  // no "-0" in the file
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 10);
  out.append(buf, end);
}

}  // namespace

std::vector<std::string> timeseries_columns() {
  std::vector<std::string> c = {"t_s",     "x_m",      "y_m",     "psi_rad", "vx_mps",   "vy_mps",
                                "r_radps", "beta_rad", "ax_mps2", "ay_mps2", "delta_rad"};
  for (const auto& wc : kWheelColumns)
    for (auto sfx : kWheelSuffix)
      c.push_back(std::string(wc.prefix) + "_" + std::string(sfx) + wc.unit);
  for (const char* extra : {"r_ref_radps", "s_smc", "dM_Nm", "path_m"}) c.push_back(extra);
  return c;
}

std::string timeseries_csv(const std::vector<Sample>& samples) {
  std::string out;
  const auto cols = timeseries_columns();
  for (std::size_t i = 0; i < cols.size(); ++i) out += (i ? "," : "") + cols[i];
  out += '\n';
  out.reserve(out.size() + samples.size() * cols.size() * 12);
  for (const Sample& s : samples) {
    const auto& x = s.x;
    const auto& d = s.d;
    const double head[] = {s.t,       x[st::X],  x[st::Y], x[st::Psi],
                           x[st::Vx], x[st::Vy], x[st::R], std::atan2(x[st::Vy], x[st::Vx]),
                           d.ax,      d.ay,      d.delta};
    bool first = true;
    for (double v : head) {
      if (!first) out += ',';
      first = false;
      put(out, v);
    }
    const PerWheel<double> omega = {x[st::Omega], x[st::Omega + 1], x[st::Omega + 2],
                                    x[st::Omega + 3]};
    for (const PerWheel<double>* group :
         {&omega, &d.Fz, &d.Fx, &d.Fy, &d.sx, &d.sy, &d.Tb, &s.hold.Tcontrol, &d.R})
      for (double v : *group) {
        out += ',';
        put(out, v);
      }
    for (double v : {s.ctrl.r_ref, s.ctrl.s, s.ctrl.dM, s.path_m}) {
      out += ',';
      put(out, v);
    }
    out += '\n';
  }
  return out;
}

nlohmann::ordered_json metrics_json(const Metrics& m) {
  nlohmann::ordered_json j;
  for_each_metric(m, [&j](const char* name, const auto& v) {
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::optional<double>>)
      j[name] = v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
    else
      j[name] = v;
  });
  return j;
}

std::string summary_json(const Scenario& s, const Metrics& m) {
  nlohmann::ordered_json j;
  j["scenario"] = s.name;
  j["version"] = kVersion;
  j["burst_wheel"] = wheel_name(s.blowout.wheel);
  j["controller"] = controller_name(s.controller.type);
  j.update(metrics_json(m));
  return j.dump(2) + "\n";
}

std::string case_label(const Scenario& s) {
  std::string label = s.blowout.wheel == kNoWheel
                          ? std::string("no blow-out")
                          : std::string(wheel_name(s.blowout.wheel)) + " burst";
  const bool braking = s.brake.front_Nm > 0 || s.brake.rear_Nm > 0;
  label += braking ? ", driver braking" : ", no braking";
  label += ", controller " + std::string(controller_name(s.controller.type));
  return label;
}

std::string summary_text(const Scenario& s, const Metrics& m) {
  char buf[160];
  std::string out;
  auto row = [&](const char* name, const char* fmt, auto... v) {
    std::snprintf(buf, sizeof buf, "  %-30s ", name);
    out += buf;
    std::snprintf(buf, sizeof buf, fmt, v...);
    out += buf;
    out += '\n';
  };
  out += "blowout " + std::string(kVersion) + " | " + s.name + ": " + case_label(s) + "\n";
  row("initial speed", "%.1f km/h", s.initial.speed_mps * 3.6);
  if (s.blowout.wheel != kNoWheel) row("blow-out onset", "%.3f s", s.blowout.onset_s);
  row(m.stopped ? "stop time" : "end time (not stopped)", "%.3f s", m.stop_time_s);
  row("final position x, y", "%.2f m, %.3f m", m.x_end_m, m.y_end_m);
  row("final heading", "%.2f deg", m.psi_end_rad * kDeg);
  row("max lateral deviation", "%.3f m", m.max_lateral_deviation_m);
  if (m.lane_exit_time_s)
    row("lane exit (|y| > 0.975 m)", "at %.2f s", *m.lane_exit_time_s);
  else
    row("lane exit (|y| > 0.975 m)", "none");
  row("peak yaw rate", "%.2f deg/s", m.peak_yaw_rate_radps * kDeg);
  row("peak sideslip", "%.2f deg", m.peak_sideslip_rad * kDeg);
  row(s.blowout.wheel == kNoWheel ? "path" : "path after blow-out", "%.2f m",
      m.path_after_blowout_m);
  row("peak control brake torque", "%.0f N m", m.peak_brake_torque_control_Nm);
  return out;
}

bool prepare_output_dir(const fs::path& dir) {
  std::error_code ec;
  const bool existed = fs::exists(dir, ec);
  if (existed && !fs::is_directory(dir, ec))
    throw InputError(dir.string() + ": cannot write output: it exists and is not a directory");
  if (!existed && !fs::create_directories(dir, ec))
    throw InputError(dir.string() + ": cannot create output directory: " + ec.message());
  // Permission bits do not stop root: try to create a file instead of asking.
  const fs::path probe = dir / (".blowout-probe." + std::to_string(getpid()));
  std::ofstream(probe.c_str()) << "";
  if (!fs::exists(probe, ec)) {
    if (!existed) fs::remove(dir, ec);
    throw InputError(dir.string() + ": cannot write output: the directory is not writable");
  }
  fs::remove(probe, ec);
  return !existed;
}

void write_file_atomic(const fs::path& path, const std::string& text) {
  fs::path tmp = path;
  tmp += ".tmp." + std::to_string(getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw InputError(path.string() + ": cannot write output file");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(path.string() + ": cannot write output file: " + ec.message());
  }
}

void write_run_outputs(const fs::path& dir, const Scenario& s, const RunResult& r) {
  write_file_atomic(dir / "scenario.resolved.toml", resolved_toml(s));
  write_file_atomic(dir / "timeseries.csv", timeseries_csv(r.samples));
  write_file_atomic(dir / "summary.json", summary_json(s, r.metrics));
}

}  // namespace blowout
