// blowout._core: the compiled part of the Python module (docs/python.md). Every key,
// metric and column comes from the library's one declared list: the scenario's field
// visitor (through the loader and the resolved-scenario writer), for_each_metric and
// timeseries_columns(). The GIL is released while a scenario is validated and run.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "blowout/output.hpp"
#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"
#include "blowout/sweep.hpp"
#include "scenario_toml.hpp"

namespace py = pybind11;
using namespace blowout;

namespace {

// A Python value as a TOML node; `where` names it in messages (scenario["vehicle"]["mass_kg"]).
toml::array to_array(const py::handle& seq, const std::string& where);

void insert_value(toml::table& t, const std::string& key, const py::handle& v,
                  const std::string& where) {
  if (py::isinstance<py::bool_>(v)) {
    t.insert_or_assign(key, v.cast<bool>());
  } else if (py::isinstance<py::int_>(v)) {
    t.insert_or_assign(key, v.cast<std::int64_t>());
  } else if (py::isinstance<py::float_>(v)) {
    t.insert_or_assign(key, v.cast<double>());
  } else if (py::isinstance<py::str>(v)) {
    t.insert_or_assign(key, v.cast<std::string>());
  } else if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v) ||
             py::isinstance<py::array>(v)) {
    t.insert_or_assign(key, to_array(v, where));
  } else if (py::hasattr(v, "__float__")) {  // numpy scalars
    t.insert_or_assign(key, v.attr("__float__")().cast<double>());
  } else {
    throw InputError(where + ": cannot be a scenario value: a " +
                     std::string(py::str(v.get_type().attr("__name__"))) +
                     " (allowed: a number, a string, a boolean or a list)");
  }
}

toml::array to_array(const py::handle& seq, const std::string& where) {
  toml::array arr;
  std::size_t i = 0;
  for (const py::handle item : py::iter(seq)) {
    toml::table tmp;
    insert_value(tmp, "v", item, where + "[" + std::to_string(i++) + "]");
    arr.push_back(std::move(*tmp.get("v")));
  }
  return arr;
}

// Fills the document from nested dicts, remembering where each leaf came from.
void add_dict(detail::TomlDoc& doc, const py::dict& d, const std::string& dotted,
              const std::string& where) {
  for (const auto& [k, v] : d) {
    if (!py::isinstance<py::str>(k))
      throw InputError(where + ": keys are strings, got " + std::string(py::repr(k)));
    const std::string key = k.cast<std::string>();
    const std::string full = dotted.empty() ? key : dotted + "." + key;
    const std::string at = where + "[\"" + key + "\"]";
    if (py::isinstance<py::dict>(v)) {
      // An empty table still exists (and check_known_keys looks at its name).
      detail::set_value(doc, full, toml::table{}, at);
      add_dict(doc, v.cast<py::dict>(), full, at);
      continue;
    }
    toml::table tmp;
    insert_value(tmp, "v", v, at);
    detail::set_value(doc, full, *tmp.get("v"), at);
  }
}

// A scenario source: a path (loaded as by `blowout run FILE --set ...`), or a dict.
struct Source {
  std::optional<std::string> path;
  detail::TomlDoc doc;
  std::vector<std::string> sets;

  Scenario load() const {
    if (path) return load_scenario(*path, sets);
    detail::TomlDoc d = doc;
    for (const auto& e : sets) detail::apply_set(d, e);
    return detail::scenario_from(d);
  }
};

Source source_of(const py::object& scenario, const std::vector<std::string>& sets) {
  Source src;
  src.sets = sets;
  if (scenario.is_none()) {
    src.path = "";
  } else if (py::isinstance<py::dict>(scenario)) {
    add_dict(src.doc, scenario.cast<py::dict>(), "", "scenario");
  } else {
    src.path = py::str(py::module_::import("os").attr("fspath")(scenario)).cast<std::string>();
  }
  return src;
}

py::dict metrics_dict(const Metrics& m) {
  py::dict d;
  for_each_metric(m, [&d](const char* name, const auto& v) {
    using T = std::decay_t<decltype(v)>;
    if constexpr (std::is_same_v<T, std::optional<double>>)
      d[name] = v ? py::object(py::float_(*v)) : py::object(py::none());
    else if constexpr (std::is_same_v<T, bool>)
      d[name] = py::bool_(v);
    else
      d[name] = py::float_(v);
  });
  return d;
}

// What a run gives Python: the metrics, the timeseries (columns x samples, or None),
// and the resolved scenario's text.
py::tuple run(const py::object& scenario, const std::vector<std::string>& sets, bool record) {
  const Source src = source_of(scenario, sets);
  Metrics metrics;
  std::vector<double> table;
  std::size_t n_samples = 0;
  std::string resolved;
  {
    py::gil_scoped_release release;
    const Scenario s = src.load();
    RunResult r;
    try {
      r = simulate(s, {.record = record});
    } catch (const SimulationError& e) {
      throw SimulationError(s.name + ": " + e.what());  // as the command line says it
    }
    metrics = r.metrics;
    if (record) {
      n_samples = r.samples.size();
      table = timeseries_table(r.samples);
    }
    resolved = resolved_toml(s);
  }
  py::object ts = py::none();
  if (record) {
    const std::size_t n_cols = n_samples ? table.size() / n_samples : 0;
    py::array_t<double> a({n_cols, n_samples});
    std::copy(table.begin(), table.end(), a.mutable_data());
    ts = std::move(a);
  }
  return py::make_tuple(metrics_dict(metrics), ts, resolved);
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "blowout's compiled core; use the blowout package (docs/python.md)";
  static py::exception<InputError> scenario_error(m, "ScenarioError", PyExc_ValueError);
  static py::exception<SimulationError> simulation_error(m, "SimulationError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      scenario_error(e.what());
    } catch (const SimulationError& e) {
      simulation_error(e.what());
    }
  });

  m.def(
      "defaults_toml", [] { return resolved_toml(Scenario{}); },
      "the paper configuration as a resolved scenario (TOML text)");
  m.def(
      "resolved_toml",
      [](const py::object& scenario, const std::vector<std::string>& sets) {
        const Source src = source_of(scenario, sets);
        py::gil_scoped_release release;
        return resolved_toml(src.load());
      },
      py::arg("scenario"), py::arg("sets") = std::vector<std::string>{},
      "loads and validates a scenario (a path, a dict or None) and returns it resolved (TOML)");
  m.def("run", &run, py::arg("scenario"), py::arg("sets"), py::arg("record"),
        "runs a scenario: (metrics dict, columns x samples array or None, resolved TOML)");
  m.def(
      "run_loop",
      [](const py::object& scenario, const std::vector<std::string>& sets, bool record, int n) {
        const Source src = source_of(scenario, sets);
        py::gil_scoped_release release;
        const Scenario s = src.load();
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < n; ++i) {
          const RunResult r = simulate(s, {.record = record});
          if (record) (void)timeseries_table(r.samples);
        }
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      },
      py::arg("scenario"), py::arg("sets"), py::arg("record"), py::arg("n"),
      "the benchmark's reference: runs the loaded scenario n times in C++, returns the seconds");
  m.def(
      "sweep_results_csv",
      [](const std::string& file, int jobs) {
        py::gil_scoped_release release;
        return sweep_results_csv(file, jobs);
      },
      py::arg("file"), py::arg("jobs") = 0, "a sweep file's results.csv text, writing nothing");
  m.def("timeseries_columns", &timeseries_columns, "the timeseries column names, in order");
  m.def(
      "metric_kinds",
      [] {
        std::vector<std::pair<std::string, std::string>> kinds;
        for_each_metric(Metrics{}, [&kinds](const char* name, const auto& v) {
          using T = std::decay_t<decltype(v)>;
          kinds.emplace_back(name, std::is_same_v<T, bool>                    ? "bool"
                                   : std::is_same_v<T, std::optional<double>> ? "optional"
                                                                              : "real");
        });
        return kinds;
      },
      "(name, kind) of every metric, kind bool, optional (None when absent) or real");
  m.def("scenario_keys", &scenario_keys, "every scenario key, dotted, in file order");
}
