#include "blowout/output.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <numbers>
#include <optional>
#include <type_traits>

#include "blowout/atomic_dir.hpp"
#include "blowout/scenario.hpp"
#include "blowout/version.hpp"

namespace blowout {

namespace fs = std::filesystem;

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// A column's name in parts, joined only when the header is written: base, then for a
// per-wheel column "_" and the wheel, then the unit ("omega" "fl" "_radps").
struct ColumnName {
  std::string_view base;
  std::string_view wheel = {};
  std::string_view unit = {};

  std::string str() const {
    std::string n(base);
    if (!wheel.empty()) n.append("_").append(wheel);
    return n.append(unit);
  }
};

// The timeseries table: f(name, value, meaning) for every column of one sample, in CSV
// order. The only place a column is named and described, so none can be named without
// being filled, and `blowout defaults --columns` and docs/conventions.md list these.
template <class F>
void visit_columns(const Sample& s, F&& f) {
  const auto& x = s.x;
  const auto& d = s.d;
  f(ColumnName{"t_s"}, s.t, "time");
  f(ColumnName{"x_m"}, x[st::X], "CG position X, earth frame");
  f(ColumnName{"y_m"}, x[st::Y], "CG position Y, earth frame (positive to the left of the start)");
  f(ColumnName{"psi_rad"}, x[st::Psi], "yaw angle psi (positive counter-clockwise)");
  f(ColumnName{"vx_mps"}, x[st::Vx], "longitudinal velocity of the CG, body frame");
  f(ColumnName{"vy_mps"}, x[st::Vy], "lateral velocity of the CG, body frame (positive left)");
  f(ColumnName{"r_radps"}, x[st::R], "yaw rate r");
  f(ColumnName{"beta_rad"}, s.beta_rad, "sideslip angle atan2(vy, vx)");
  f(ColumnName{"ax_mps2"}, d.ax, "longitudinal acceleration, body frame");
  f(ColumnName{"ay_mps2"}, d.ay, "lateral acceleration, body frame");
  f(ColumnName{"delta_rad"}, d.delta,
    "front steer angle as applied (the path follower's lagged angle when it steers)");
  auto wheels = [&f](std::string_view base, std::string_view unit, std::string_view meaning,
                     auto&& value) {
    for (int w = 0; w < kWheels; ++w) f(ColumnName{base, kWheelSuffix[w], unit}, value(w), meaning);
  };
  wheels("omega", "_radps", "wheel spin rate", [&](int w) { return x[st::Omega + w]; });
  wheels("Fz", "_N", "vertical load", [&](int w) { return d.Fz[w]; });
  wheels("Fx", "_N", "longitudinal tyre force, wheel frame (braking: < 0)",
         [&](int w) { return d.Fx[w]; });
  wheels("Fy", "_N", "lateral tyre force, wheel frame (positive left)",
         [&](int w) { return d.Fy[w]; });
  wheels("sx", "", "longitudinal slip ratio (braking: > 0)", [&](int w) { return d.sx[w]; });
  wheels("sy", "", "lateral slip (positive: the wheel moves to its left)",
         [&](int w) { return d.sy[w]; });
  wheels("Tb", "_Nm",
         "brake torque applied: driver + control, limited to T_max, after the actuator lag and "
         "the slip limiter, times the ABS factor",
         [&](int w) { return d.Tb[w]; });
  wheels("Tctrl", "_Nm", "control torque the controller commands, held between its samples",
         [&](int w) { return s.hold.Tcontrol[w]; });
  wheels("R", "_m", "rolling radius", [&](int w) { return d.R[w]; });
  f(ColumnName{"r_ref_radps"}, s.ctrl.r_ref, "the controller's reference yaw rate");
  f(ColumnName{"s_smc_radps"}, s.ctrl.s,
    "the controller's sliding variable s = e + lambda E (the PID and the LQR: the yaw-rate "
    "error e)");
  f(ColumnName{"dM_Nm"}, s.ctrl.dM, "the controller's yaw-moment demand");
  f(ColumnName{"path_m"}, s.path_m,
    "path length of the CG since the blow-out onset (0 before it; since the start without a "
    "blow-out)");
  f(ColumnName{"s_m"}, s.road.s, "the CG's arc length along the road's centre line");
  f(ColumnName{"lateral_offset_m"}, s.road.e_y,
    "the CG's offset e_y from the centre line (positive to the left)");
  f(ColumnName{"heading_error_rad"}, s.road.e_psi, "heading error against the road, e_psi");
  f(ColumnName{"detect_q_max"}, s.ctrl.q_max,
    "the wheel-speed detector's largest ratio q (0 for the known-onset detector)");
  f(ColumnName{"detected"}, s.ctrl.detected ? 1.0 : 0.0, "1 once the detector has fired, else 0");
  wheels("abs_factor", "",
         "the ABS's factor on the brake torque (1 without the ABS or while not released)",
         [&](int w) { return s.hold.abs ? s.hold.brake_factor[w] : 1.0; });
}

void put(std::string& out, double v) {
  v += 0.0;  // no "-0" in the file
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 10);
  out.append(buf, end);
}

}  // namespace

std::vector<std::string> timeseries_columns() {
  std::vector<std::string> c;
  for (auto& [name, meaning] : timeseries_column_docs()) c.push_back(std::move(name));
  return c;
}

std::vector<std::pair<std::string, std::string>> timeseries_column_docs() {
  std::vector<std::pair<std::string, std::string>> c;
  visit_columns(Sample{}, [&c](const ColumnName& name, double, std::string_view meaning) {
    c.emplace_back(name.str(), std::string(meaning));
  });
  return c;
}

std::string timeseries_columns_md() {
  // One line a column, or a wheel group's four columns on one line when they mean the same.
  std::string out;
  const auto docs = timeseries_column_docs();
  for (std::size_t i = 0; i < docs.size();) {
    std::size_t j = i + 1;
    while (j < docs.size() && docs[j].second == docs[i].second) ++j;
    for (std::size_t k = i; k < j; ++k) out += (k == i ? "- `" : ", `") + docs[k].first + "`";
    out += ": " + docs[i].second + "\n";
    i = j;
  }
  return out;
}

std::string timeseries_csv(const std::vector<Sample>& samples) {
  std::string out;
  const auto cols = timeseries_columns();
  for (std::size_t i = 0; i < cols.size(); ++i) out += (i ? "," : "") + cols[i];
  out += '\n';
  out.reserve(out.size() + samples.size() * cols.size() * 12);
  for (const Sample& s : samples) {
    bool first = true;
    visit_columns(s, [&](const ColumnName&, double v, std::string_view) {
      if (!first) out += ',';
      first = false;
      put(out, v);
    });
    out += '\n';
  }
  return out;
}

std::size_t timeseries_column_count() {
  static const std::size_t n = [] {
    std::size_t c = 0;
    visit_columns(Sample{}, [&c](const ColumnName&, double, std::string_view) { ++c; });
    return c;
  }();
  return n;
}

void timeseries_table(const std::vector<Sample>& samples, double* out) {
  const std::size_t rows = samples.size();
  for (std::size_t i = 0; i < rows; ++i) {
    std::size_t c = 0;
    visit_columns(samples[i],
                  [&](const ColumnName&, double x, std::string_view) { out[c++ * rows + i] = x; });
  }
}

nlohmann::ordered_json metrics_json(const Metrics& m) {
  nlohmann::ordered_json j;
  for_each_metric(m, [&j](const char* name, const auto& v) {
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::optional<double>>)
      j[name] = v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
    else if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::string_view>)
      j[name] = std::string(v);
    else
      j[name] = v;
  });
  return j;
}

std::string summary_json(const Scenario& s, const Metrics& m,
                         const std::vector<std::string>& warnings) {
  nlohmann::ordered_json j;
  j["scenario"] = s.name;
  j["version"] = kVersion;
  j["burst_wheel"] = wheel_name(s.blowout.wheel);
  j["controller"] = controller_name(s.controller.type);
  j.update(metrics_json(m));
  if (!warnings.empty()) j["warnings"] = warnings;
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

std::string summary_json(const Scenario& s, const Metrics& m) {
  return summary_json(s, m, {});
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

// One line of the summary: the name in a column, then the value as printf formats it
// (the attribute lets the compiler check each format against its arguments).
[[gnu::format(printf, 3, 4)]] static void row(std::string& out, const char* name, const char* fmt,
                                              ...) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "  %-30s ", name);
  out += buf;
  std::va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  out += buf;
  out += '\n';
}

std::string summary_text(const Scenario& s, const Metrics& m) {
  std::string out;
  out += "blowout " + std::string(kVersion) + " | " + terminal_safe(s.name) + ": " + case_label(s) +
         "\n";
  row(out, "initial speed", "%.1f km/h", s.initial.speed_mps * 3.6);
  if (s.blowout.wheel != kNoWheel) row(out, "blow-out onset", "%.3f s", s.blowout.onset_s);
  row(out, m.stopped ? "stop time" : "end time (not stopped)", "%.3f s", m.stop_time_s);
  row(out, "speed at the end", "%.1f km/h", m.speed_end_mps * 3.6);
  row(out, "final position x, y", "%.2f m, %.3f m", m.x_end_m, m.y_end_m);
  row(out, "final heading", "%.2f deg", m.psi_end_rad * kDeg);
  row(out, "max lateral deviation", "%.3f m", m.max_lateral_deviation_m);
  if (s.road.type != RoadType::Straight) {
    row(out, "final offset from centre line", "%.3f m", m.lateral_offset_end_m);
    row(out, "final heading error", "%.2f deg", m.heading_error_end_rad * kDeg);
  }
  char lane_buf[48];
  std::snprintf(lane_buf, sizeof lane_buf, "lane exit (|e_y| > %g m)", lane_exit_offset(s));
  const std::string lane_label = lane_buf;
  if (m.lane_exit_time_s)
    row(out, lane_label.c_str(), "at %.2f s", *m.lane_exit_time_s);
  else
    row(out, lane_label.c_str(), "none");
  row(out, "peak yaw rate", "%.2f deg/s", m.peak_yaw_rate_radps * kDeg);
  char sideslip_buf[48], spun_buf[48];
  std::snprintf(sideslip_buf, sizeof sideslip_buf, "peak sideslip (above %g m/s)",
                kSideslipMinSpeed_mps);
  std::snprintf(spun_buf, sizeof spun_buf, "spun (|e_psi| > %g deg)", kSpinHeading_rad * kDeg);
  row(out, sideslip_buf, "%.2f deg", m.peak_sideslip_rad * kDeg);
  row(out, spun_buf, "%s", m.spun ? "yes" : "no");
  row(out, s.blowout.wheel == kNoWheel ? "path" : "path after blow-out", "%.2f m",
      m.path_after_blowout_m);
  row(out, "peak control brake torque", "%.0f N m", m.peak_brake_torque_control_Nm);
  row(out, "control effort, chatter", "%.0f N m s, %.0f N m/s", m.control_effort_Nms,
      m.control_chatter_Nmps);
  if (m.detection_time_s)
    row(out, "blow-out detected", "%s at %.2f s", std::string(m.detected_wheel).c_str(),
        *m.detection_time_s);
  else if (s.blowout.wheel != kNoWheel)
    row(out, "blow-out detected", "never");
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
  // POSIX calls, so that the message says why (errno is read before any cleanup).
  auto fail = [&](int e) {
    ::unlink(tmp.c_str());
    throw InputError(path.string() + ": cannot write output file: " + errno_text(e));
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int e = errno;
    throw InputError(path.string() + ": cannot write output file: " + errno_text(e));
  }
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = n < 0 ? errno : ENOSPC;
      ::close(fd);
      fail(e);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) fail(errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail(errno);
}

std::string road_csv(const Scenario& s, double s_max) {
  const Road road = road_of(s);
  const double half = 0.5 * s.road.lane_width_m;
  std::string out = "s_m,x_m,y_m,heading_rad,curvature_1pm,left_x_m,left_y_m,right_x_m,right_y_m\n";
  // Every metre, or every k metres beyond 100 km, so that a file has at most about 100,000
  // rows (a long run's road would be tens of megabytes; an absurd one without end).
  const double end = std::ceil(std::min(std::max(s_max, 0.0), 1e15)) + 20.0;
  const double step = std::max(1.0, std::ceil((end + 10.0) / 100'000.0));
  for (long i = 0;; ++i) {
    const double q = -10.0 + static_cast<double>(i) * step;
    if (q > end) break;
    const RoadPose p = road.at(q);
    const double nx = -std::sin(p.theta), ny = std::cos(p.theta);  // the left normal
    const double v[] = {q,
                        p.x,
                        p.y,
                        p.theta,
                        p.kappa,
                        p.x + half * nx,
                        p.y + half * ny,
                        p.x - half * nx,
                        p.y - half * ny};
    for (std::size_t i = 0; i < std::size(v); ++i) {
      if (i) out += ',';
      put(out, v[i]);
    }
    out += '\n';
  }
  return out;
}

void write_run_outputs(const fs::path& dir, const Scenario& s, const RunResult& r) {
  write_run_outputs(dir, s, r, r.warnings);
}

void write_run_outputs(const fs::path& dir, const Scenario& s, const RunResult& r,
                       const std::vector<std::string>& warnings) {
  write_file_atomic(dir / "scenario.resolved.toml", resolved_toml(s));
  write_file_atomic(dir / "timeseries.csv", timeseries_csv(r.samples));
  double s_max = 0.0;
  for (const Sample& smp : r.samples) s_max = std::max(s_max, smp.road.s);
  write_file_atomic(dir / "road.csv", road_csv(s, s_max));
  write_file_atomic(dir / "summary.json", summary_json(s, r.metrics, warnings));
}

}  // namespace blowout
