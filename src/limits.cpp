#include "blowout/limits.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

#include "blowout/errors.hpp"
#include "blowout/params.hpp"

namespace blowout {

namespace {

std::string number(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v + 0.0);
  return std::string(buf, end);
}

void check(double count, double bound, const char* what, const std::string& step_key, double step,
           double t_end) {
  if (count <= bound) return;
  // Just above the bound, "1e8 ...; at most 1e8" would say nothing: the count in full.
  std::string c = bound_text(count);
  if (c == bound_text(bound)) c = number(std::ceil(count));
  throw InputError(step_key + " = " + number(step) + " with simulation.t_end_s = " + number(t_end) +
                   ": " + c + " " + what + "; at most " + bound_text(bound) + " a run (raise " +
                   step_key + " or lower simulation.t_end_s)");
}

}  // namespace

std::string bound_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  std::string s = buf;
  // "1e+08" -> "1e8", "2.5e-07" -> "2.5e-7".
  if (const auto e = s.find('e'); e != std::string::npos) {
    std::string mant = s.substr(0, e), exp = s.substr(e + 1);
    const bool neg = exp[0] == '-';
    if (exp[0] == '+' || exp[0] == '-') exp.erase(0, 1);
    while (exp.size() > 1 && exp[0] == '0') exp.erase(0, 1);
    s = mant + "e" + (neg ? "-" : "") + exp;
  }
  return s;
}

void check_run_bounds(const Scenario& s) {
  const double t_end = s.simulation.t_end_s;
  const bool sampled = s.controller.type != ControllerType::None || s.controller.abs ||
                       s.controller.detection != DetectionMethod::Known;
  const bool driven = s.driver.model != DriverModel::OpenLoop;  // sampled every sample_time_s
  if (s.numerics.method == Method::Rk4) {
    // Each segment between events (output, controller and driver samples, the inputs'
    // kinks) ends with a step cut to fit: up to one step more a segment.
    const double segments = t_end / s.simulation.output_interval_s +
                            (sampled ? t_end / s.controller.sample_time_s : 0.0) +
                            (driven ? t_end / s.driver.sample_time_s : 0.0) +
                            static_cast<double>(s.steer.points.size()) + 8.0;
    check(t_end / s.numerics.fixed_step_s + segments, kMaxSteps, "rk4 steps",
          "numerics.fixed_step_s", s.numerics.fixed_step_s, t_end);
  }
  if (sampled)
    check(t_end / s.controller.sample_time_s, kMaxSteps, "controller samples",
          "controller.sample_time_s", s.controller.sample_time_s, t_end);
  if (driven)
    check(t_end / s.driver.sample_time_s, kMaxSteps, "driver samples", "driver.sample_time_s",
          s.driver.sample_time_s, t_end);
  check(t_end / s.simulation.output_interval_s, kMaxOutputRows, "output rows",
        "simulation.output_interval_s", s.simulation.output_interval_s, t_end);
}

}  // namespace blowout
