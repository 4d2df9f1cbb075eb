// blowout._core: the compiled part of the Python module (docs/python.md). Every key,
// metric and column comes from the library's one declared list: the scenario's field
// visitor (through the loader and the resolved-scenario writer), for_each_metric and
// timeseries_columns(). The GIL is released while a scenario is validated and run.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <type_traits>
#include <vector>

#include "blowout/limits.hpp"
#include "blowout/output.hpp"
#include "blowout/scenario.hpp"
#include "blowout/simulator.hpp"
#include "blowout/sweep.hpp"
#include "blowout/tyre_table.hpp"
#include "blowout/vehicle.hpp"
#include "number_text.hpp"
#include "scenario_toml.hpp"

namespace py = pybind11;
using namespace blowout;

namespace {

// The dict's keys as they locate a value in messages (scenario["vehicle"]["mass_kg"]).
// Built only for a dict the loader refused: the first try goes without them.
struct Where {
  const Where* parent = nullptr;
  std::string_view key;  // the caller's string, which outlives this
  // How many dicts and lists hold the value here, the scenario's dict the first (1).
  int level = parent ? parent->level + 1 : 1;
  std::string str() const {
    if (!parent) return std::string(key);
    // Appends (GCC 12 warns falsely on "[\"" + key + ..., PR 105329).
    std::string s = parent->str();
    if (!key.empty() && key.front() == '[') return s.append(key);
    return s.append("[\"").append(key).append("\"]");
  }
};

// A dict the loader refuses is converted again with every value's location.
struct Retry {};

// A scenario is a few dicts and lists deep; a deeper one (or one that holds itself) is
// refused before the conversion's recursion could overflow the stack. As
// blowout._MAX_LEVELS.
constexpr int kMaxLevels = 64;

// A dict or list at where: refused when it is deeper than kMaxLevels.
void check_level(const Where& where, bool located) {
  if (where.level <= kMaxLevels) return;
  if (!located) throw Retry{};
  throw InputError(where.str() + ": nested too deeply (more than " + std::to_string(kMaxLevels) +
                   " levels of dicts and lists)");
}

// A str as UTF-8 (the str's own, valid while it lives); one that has none (a lone
// surrogate, as os.fsdecode makes of a byte that is not UTF-8) is refused at where, as a
// value or as a key ("key").
std::string_view utf8(const py::handle& s, const Where& where, bool located, const char* what) {
  Py_ssize_t size = 0;
  const char* data = PyUnicode_AsUTF8AndSize(s.ptr(), &size);
  if (data) return {data, static_cast<std::size_t>(size)};
  PyErr_Clear();
  if (!located) throw Retry{};
  Py_UCS4 c = 0;
  for (Py_ssize_t i = 0, n = PyUnicode_GetLength(s.ptr()); i < n; ++i) {
    c = PyUnicode_ReadChar(s.ptr(), i);
    if (c >= 0xD800 && c <= 0xDFFF) break;
  }
  char code[8];
  std::snprintf(code, sizeof code, "U+%04X", static_cast<unsigned>(c));
  throw InputError(where.str() + ": cannot be a scenario " + what +
                   ": a str with a lone surrogate, " + code +
                   " (allowed: a str that encodes as UTF-8)");
}

toml::array to_array(const py::handle& seq, const Where& where, bool located);

// A numpy scalar (np.True_, np.int64(3), ...) or 0-d array: its Python value (item()).
bool is_numpy_scalar(const py::handle& v) {
  // numpy.generic, looked up once and kept (never freed: the module's statics may outlive
  // the interpreter).
  static PyObject* generic =
      py::object(py::module_::import("numpy").attr("generic")).release().ptr();
  const int r = PyObject_IsInstance(v.ptr(), generic);
  if (r < 0) throw py::error_already_set();
  return r == 1 ||
         (py::isinstance<py::array>(v) && py::reinterpret_borrow<py::array>(v).ndim() == 0);
}

// An int as a message shows it: its digits, or its size when they are many (str() of an
// int of more than 4300 digits raises).
std::string int_text(const py::handle& v) {
  const auto bits = v.attr("bit_length")().cast<long long>();
  if (bits > 256) return "an integer of " + std::to_string(bits) + " bits";
  return py::str(v).cast<std::string>();
}

// t[key] = the Python value v as a TOML node.
void insert_value(toml::table& t, std::string_view key, const py::handle& v, const Where& where,
                  bool located) {
  if (py::isinstance<py::bool_>(v)) {
    t.insert_or_assign(key, v.cast<bool>());
  } else if (py::isinstance<py::int_>(v)) {
    // A TOML integer is 64 bits: a larger one is refused, as a file's or a --set's is.
    int overflow = 0;
    const long long x = PyLong_AsLongLongAndOverflow(v.ptr(), &overflow);
    if (x == -1 && PyErr_Occurred()) throw py::error_already_set();
    if (overflow) {
      if (!located) throw Retry{};
      throw InputError(where.str() + ": " + int_text(v) + " is not representable in 64 bits");
    }
    t.insert_or_assign(key, static_cast<std::int64_t>(x));
  } else if (py::isinstance<py::float_>(v)) {
    t.insert_or_assign(key, v.cast<double>());
  } else if (py::isinstance<py::str>(v)) {
    t.insert_or_assign(key, std::string(utf8(v, where, located, "value")));
  } else if (is_numpy_scalar(v)) {
    insert_value(t, key, v.attr("item")(), where, located);
  } else if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v) ||
             py::isinstance<py::array>(v)) {
    check_level(where, located);
    t.insert_or_assign(key, to_array(v, where, located));
  } else if (py::isinstance<py::dict>(v)) {  // a table inside an array
    check_level(where, located);
    toml::table sub;
    for (const auto& [k, x] : v.cast<py::dict>()) {
      if (!py::isinstance<py::str>(k)) {
        if (!located) throw Retry{};
        throw InputError(where.str() + ": keys are strings, got " + std::string(py::repr(k)));
      }
      const std::string name(utf8(k, where, located, "key"));
      insert_value(sub, name, x, Where{&where, name}, located);
    }
    t.insert_or_assign(key, std::move(sub));
  } else if (py::hasattr(v, "__float__")) {  // a Decimal, a Fraction: its float
    double x = 0.0;
    try {
      x = py::float_(py::reinterpret_borrow<py::object>(v)).cast<double>();
    } catch (const py::error_already_set& e) {
      // One that has none (a signalling NaN, a Fraction beyond the doubles) at its keys.
      if (!located) throw Retry{};
      throw InputError(where.str() + ": cannot be a scenario value: a " +
                       std::string(py::str(v.get_type().attr("__name__"))) +
                       " that float() refuses (" + std::string(py::str(e.value())) + ")");
    }
    t.insert_or_assign(key, x);
  } else {
    if (!located) throw Retry{};
    throw InputError(where.str() + ": cannot be a scenario value: a " +
                     std::string(py::str(v.get_type().attr("__name__"))) +
                     " (allowed: a number, a string, a boolean, a list or a dict)");
  }
}

toml::array to_array(const py::handle& seq, const Where& where, bool located) {
  toml::array arr;
  std::size_t i = 0;
  for (const py::handle item : py::iter(seq)) {
    toml::table tmp;
    std::string index = "[";  // appended: GCC 12 warns falsely on "[" + ... (PR 105329)
    index.append(std::to_string(i++)).append("]");
    insert_value(tmp, "v", item, Where{&where, index}, located);
    arr.push_back(std::move(*tmp.get("v")));
  }
  return arr;
}

// Fills the table from nested dicts; located: each key's origin goes into the document
// (the messages then name scenario["section"]["key"]).
void add_dict(detail::TomlDoc& doc, toml::table& t, const py::dict& d, const std::string& dotted,
              const Where& where, bool located) {
  for (const auto& [k, v] : d) {
    if (!py::isinstance<py::str>(k)) {
      if (!located) throw Retry{};
      throw InputError(where.str() + ": keys are strings, got " + std::string(py::repr(k)));
    }
    // The key's text is the str's: held, so that it lives while it is used (a value's
    // __float__ or item() is Python code, which could take it out of the dict).
    const auto held = py::reinterpret_borrow<py::object>(k);
    const std::string_view key = utf8(held, where, located, "key");
    const Where at{&where, key};
    if (key.find('.') != std::string_view::npos) {
      // {"vehicle.mass_kg": 1} is not mass_kg in vehicle: refused, with the dict's ways.
      if (!located) throw Retry{};
      const std::string path = dotted.empty() ? std::string(key) : dotted + "." + std::string(key);
      std::string nested = where.str();
      for (std::size_t b = 0, e; b <= key.size(); b = e + 1) {
        e = std::min(key.find('.', b), key.size());
        nested.append("[\"").append(key, b, e - b).append("\"]");
      }
      throw InputError(at.str() + ": a key with a dot names no scenario key; nest the dicts (" +
                       nested + " = ...) or give it as an override ({\"" + path + "\": ...})");
    }
    std::string full;
    if (located) {
      full = dotted.empty() ? std::string(key) : dotted + "." + std::string(key);
      doc.origins[full] = at.str();
    }
    if (py::isinstance<py::dict>(v)) {
      check_level(at, located);
      toml::node& sub = t.insert_or_assign(key, toml::table{}).first->second;
      add_dict(doc, *sub.as_table(), v.cast<py::dict>(), full, at, located);
    } else {
      insert_value(t, key, v, at, located);
    }
  }
}

// A file name as the operating system takes it: str (surrogateescape), bytes or a
// PathLike, through os.fsencode, so that any name the file system has can be given.
// `what` names it when empty, as the command line does ("scenario file: empty path").
std::string file_name(const py::handle& name, const char* what) {
  std::string path = py::module_::import("os").attr("fsencode")(name).cast<std::string>();
  if (path.empty()) throw InputError(std::string(what) + ": empty path");
  // A command line cannot hold a NUL, and the system would read the name up to it. The
  // name is shown here (the NUL as \u0000): a message is read up to its first NUL.
  if (path.find('\0') != std::string::npos)
    throw InputError(terminal_safe(path) + ": cannot read " + what +
                     ": the name has a NUL character");
  return path;
}

// A scenario source: a path (loaded as by `blowout run FILE --set ...`), or a dict.
struct Source {
  std::optional<std::string> path;
  detail::TomlDoc doc;
  std::vector<std::string> sets;

  // Once: the overrides are applied to the document itself (no copy). The run's bounds
  // are checked as `blowout run` and `blowout check` check them, located alike. The
  // scenario's warnings are not printed: the callers hand scenario_warnings to Python.
  Scenario load() {
    std::vector<std::string> unprinted;
    if (path) return load_run_scenario(*path, sets, &unprinted);
    for (const auto& e : sets) detail::apply_set(doc, e);
    sets.clear();
    Scenario s = detail::scenario_from(doc);
    detail::check_run_bounds_in(doc, s);
    return s;
  }
};

Source source_of(const py::object& scenario, const std::vector<std::string>& sets, bool located) {
  Source src;
  src.sets = sets;
  if (scenario.is_none()) {
    src.path = "";
  } else if (py::isinstance<py::dict>(scenario)) {
    add_dict(src.doc, src.doc.root, scenario.cast<py::dict>(), "", Where{nullptr, "scenario"},
             located);
  } else {
    src.path = file_name(scenario, "scenario file");
  }
  return src;
}

// Runs work() on another thread while this one waits with the GIL released, and checks
// every 50 ms for a signal Python must handle (Ctrl-C): then *stop is set, work is
// waited for (it stops soon: the running cases finish) and the signal's exception
// (KeyboardInterrupt) is raised, its result dropped.
template <class F>
auto interruptible(std::atomic<bool>& stop, F work) -> decltype(work()) {
  using T = decltype(work());
  std::optional<T> result;
  std::exception_ptr error;
  std::mutex m;
  std::condition_variable cv;
  bool done = false, interrupted = false;
  {
    py::gil_scoped_release release;
    std::thread th;
    try {
      th = std::thread([&] {
        try {
          result.emplace(work());
        } catch (...) {
          error = std::current_exception();
        }
        const std::lock_guard lock(m);
        done = true;
        cv.notify_one();
      });
    } catch (const std::system_error&) {  // no thread: here, uninterruptible
      return work();
    }
    std::unique_lock lock(m);
    while (!cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; })) {
      if (interrupted) continue;
      lock.unlock();
      {
        const py::gil_scoped_acquire gil;
        interrupted = PyErr_CheckSignals() != 0;  // the exception stays set
      }
      if (interrupted) stop.store(true);
      lock.lock();
    }
    lock.unlock();
    th.join();
  }
  if (interrupted) throw py::error_already_set();
  if (error) std::rethrow_exception(error);
  return std::move(*result);
}

// The validated scenario (called with the GIL; released while validating). A dict is
// first converted without the locations of its values; when it is refused, again with
// them, for the message.
Scenario load(const py::object& scenario, const std::vector<std::string>& sets) {
  const bool dict = py::isinstance<py::dict>(scenario);
  try {
    Source src = source_of(scenario, sets, !dict);
    py::gil_scoped_release release;
    return src.load();
  } catch (const Retry&) {
  } catch (const InputError&) {
    if (!dict) throw;
  }
  Source src = source_of(scenario, sets, true);
  py::gil_scoped_release release;
  return src.load();
}

py::dict metrics_dict(const Metrics& m) {
  py::dict d;
  for_each_metric(m, [&d](const char* name, const auto& v) {
    using T = std::decay_t<decltype(v)>;
    if constexpr (std::is_same_v<T, std::optional<double>>)
      d[name] = v ? py::object(py::float_(*v)) : py::object(py::none());
    else if constexpr (std::is_same_v<T, bool>)
      d[name] = py::bool_(v);
    else if constexpr (std::is_same_v<T, std::string_view>)
      d[name] = py::str(std::string(v));
    else
      d[name] = py::float_(v);
  });
  return d;
}

// The timeseries tables handed to numpy come back here when their arrays are freed, and
// are reused: a paper run's table is about 300 kB, which glibc gives back to the kernel at each
// free and faults in again at the next run (docs/performance.md, the Python module).
// A table's capacity (in values) is stored in the double before its data.
class TablePool {
 public:
  static double* take(std::size_t n) {
    Pool& p = pool();
    {
      const std::lock_guard lock(p.m);
      for (std::size_t k = 0; k < p.free.size(); ++k)
        if (p.free[k][-1] >= static_cast<double>(n)) {
          double* d = p.free[k];
          p.free.erase(p.free.begin() + static_cast<std::ptrdiff_t>(k));
          return d;
        }
    }
    double* d = new double[n + 1] + 1;
    d[-1] = static_cast<double>(n);
    return d;
  }
  static void give_back(void* data) {
    double* d = static_cast<double*>(data);
    Pool& p = pool();
    {
      const std::lock_guard lock(p.m);
      if (p.free.size() < kKept && d[-1] <= kKeptValues) return p.free.push_back(d);
    }
    delete[](d - 1);
  }

 private:
  // At most four tables, none larger than 1 Mi values (8 MiB, a run of about 16,000
  // samples): the memory of a long run goes back to the system with its array.
  static constexpr std::size_t kKept = 4;
  static constexpr double kKeptValues = 1 << 20;
  struct Pool {
    std::mutex m;
    std::vector<double*> free;
  };
  static Pool& pool() {
    static Pool* p = new Pool;  // never destroyed: arrays may outlive the module's statics
    return *p;
  }
};

// A thread keeps the samples' memory of a run of at most this many samples for its next.
constexpr std::size_t kKeptSamples = 1 << 14;

// What a run gives Python: the metrics, the timeseries (columns x samples, or None),
// the scenario as run (its resolved text is written only when asked for) and the
// warnings (the scenario's, then the run's: a tuple of str). The
// samples are recorded into the memory of this thread's previous run (RunOptions::
// storage; docs/performance.md, the Python module).
py::tuple run(const py::object& scenario, const std::vector<std::string>& sets, bool record) {
  Scenario s = load(scenario, sets);         // the document freed before the run
  thread_local std::vector<Sample> storage;  // the samples' memory, kept between runs
  RunResult r;
  double* table = nullptr;  // columns x samples, not zeroed first
  {
    py::gil_scoped_release release;
    try {
      r = simulate(s, {.record = record, .storage = &storage});
    } catch (const SimulationError& e) {
      throw SimulationError(s.name + ": " + e.what());  // as the command line says it
    }
    if (record) {
      table = TablePool::take(r.samples.size() * timeseries_column_count());
      timeseries_table(r.samples, table);
    }
  }
  py::object ts = py::none();
  if (record) {
    // The array owns the table (no copy) and gives it back to the pool when freed.
    const py::capsule owner(table, &TablePool::give_back);
    ts = py::array_t<double>({timeseries_column_count(), r.samples.size()}, table, owner);
  }
  storage = std::move(r.samples);
  if (storage.capacity() > kKeptSamples) std::vector<Sample>().swap(storage);
  std::vector<std::string> warnings = scenario_warnings(s);
  warnings.insert(warnings.end(), r.warnings.begin(), r.warnings.end());
  return py::make_tuple(metrics_dict(r.metrics), ts,
                        py::cast(std::move(s), py::return_value_policy::move),
                        py::tuple(py::cast(warnings)));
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
      // As the command line prints it: control characters as \uXXXX, bytes that are not
      // UTF-8 as \xHH (a file name may have both), on one line.
      scenario_error(terminal_safe(e.what()).c_str());
    } catch (const SimulationError& e) {
      simulation_error(terminal_safe(e.what()).c_str());
    }
  });

  py::class_<Scenario>(m, "Scenario", "a validated scenario, as run")
      .def("resolved_toml", [](const Scenario& s) { return resolved_toml(s); })
      .def_property_readonly("name", [](const Scenario& s) {
        // A name from a file name that is not UTF-8: as the resolved scenario writes
        // it (U+FFFD for each bad byte), not a UnicodeDecodeError.
        PyObject* o =
            PyUnicode_DecodeUTF8(s.name.data(), static_cast<Py_ssize_t>(s.name.size()), "replace");
        if (!o) throw py::error_already_set();
        return py::reinterpret_steal<py::str>(o);
      });

  m.def(
      "defaults_toml", [] { return resolved_toml(Scenario{}); },
      "the paper configuration as a resolved scenario (TOML text)");
  m.def(
      "resolved_toml",
      [](const py::object& scenario, const std::vector<std::string>& sets) {
        const Scenario s = load(scenario, sets);
        std::string text;
        {
          py::gil_scoped_release release;
          text = resolved_toml(s);
        }
        return py::make_tuple(text, py::tuple(py::cast(scenario_warnings(s))));
      },
      py::arg("scenario"), py::arg("sets") = std::vector<std::string>{},
      "loads and validates a scenario (a path, a dict or None): (its resolved TOML, its "
      "warnings as a tuple of str)");
  m.def("run", &run, py::arg("scenario"), py::arg("sets"), py::arg("record"),
        "runs a scenario: (metrics dict, columns x samples array or None, Scenario, warnings "
        "tuple)");
  m.def(
      "run_loop",
      [](const py::object& scenario, const std::vector<std::string>& sets, bool record, int n) {
        const Scenario s = load(scenario, sets);
        py::gil_scoped_release release;
        const auto t0 = std::chrono::steady_clock::now();
        std::vector<Sample> storage;  // kept, as run() keeps its own
        for (int i = 0; i < n; ++i)
          storage = simulate(s, {.record = record, .storage = &storage}).samples;
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      },
      py::arg("scenario"), py::arg("sets"), py::arg("record"), py::arg("n"),
      "the benchmark's reference: simulate() n times on the loaded scenario, in C++; the seconds");
  m.def(
      "sweep_results_csv",
      [](const py::object& file, int jobs, const py::object& relative_to,
         bool record) -> py::object {
        const std::filesystem::path path = file_name(file, "sweep file");
        std::optional<std::filesystem::path> dir;
        if (!relative_to.is_none()) dir = file_name(relative_to, "folder");
        std::atomic<bool> stop{false};
        std::vector<SweepCaseRun> runs;
        std::string text = interruptible(stop, [&] {
          return sweep_results_csv(path, jobs, &stop, dir ? &*dir : nullptr,
                                   record ? &runs : nullptr);
        });
        if (!record) return py::str(text);
        // Each case's run as run() gives it: (case, metrics, columns x samples, Scenario).
        py::list out;
        for (SweepCaseRun& c : runs) {
          const std::vector<Sample>& samples = c.result.samples;
          py::array_t<double> table({timeseries_column_count(), samples.size()});
          timeseries_table(samples, table.mutable_data());
          out.append(
              py::make_tuple(c.k, metrics_dict(c.result.metrics), table,
                             py::cast(std::move(c.scenario), py::return_value_policy::move)));
          c.result.samples = {};  // freed as it goes
        }
        return py::make_tuple(text, out);
      },
      py::arg("file"), py::arg("jobs") = 0, py::arg("relative_to") = py::none(),
      py::arg("record") = false,
      "a sweep file's results.csv text, writing nothing; Ctrl-C stops it (KeyboardInterrupt); "
      "relative_to: where its relative paths are found (default: beside it); record: "
      "(text, [(case, metrics, columns x samples, Scenario) of each case that ran])");
  m.def(
      "tyre_forces",
      [](const py::object& scenario, const std::vector<std::string>& sets, int wheel,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& fz,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& sx,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& sy,
         const std::optional<py::array_t<double, py::array::c_style | py::array::forcecast>>&
             progress) {
        const Scenario s = load(scenario, sets);
        const Model md(s);
        const auto n = static_cast<std::size_t>(fz.size());
        if (static_cast<std::size_t>(sx.size()) != n || static_cast<std::size_t>(sy.size()) != n ||
            (progress && static_cast<std::size_t>(progress->size()) != n))
          throw std::invalid_argument("tyre_forces: the point arrays differ in length");
        const double *f = fz.data(), *a = sx.data(), *b = sy.data(),
                     *p = progress ? progress->data() : nullptr;
        // Each value as the command's points file has it, named by its array and index.
        const std::pair<const char*, TyrePointQuantity> names[] = {
            {"Fz_N", TyrePointQuantity::Fz},
            {"sx", TyrePointQuantity::Sx},
            {"sy", TyrePointQuantity::Sy},
            {"progress", TyrePointQuantity::Progress}};
        const double* columns[] = {f, a, b, p};
        for (std::size_t i = 0; i < n; ++i)
          for (int c = 0; c < 4; ++c)
            if (columns[c])
              if (const std::string why = tyre_point_problem(names[c].second, columns[c][i]);
                  !why.empty())
                throw InputError("tyre: " + std::string(names[c].first) + "[" + std::to_string(i) +
                                 "]: " + why);
        py::array_t<double> out_x(fz.size()), out_y(fz.size());
        double *x = out_x.mutable_data(), *y = out_y.mutable_data();
        {
          py::gil_scoped_release release;
          for (std::size_t i = 0; i < n; ++i) {
            const TyreForce F =
                wheel_tyre_force(md, wheel, p ? p[i] : 0.0, p != nullptr, a[i], b[i], f[i]);
            x[i] = F.Fx;
            y[i] = F.Fy;
          }
        }
        for (std::size_t i = 0; i < n; ++i)
          if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
            throw InputError("tyre: point " + std::to_string(i) +
                             ": the tyre's forces are not finite there (Fx " +
                             detail::shortest(x[i]) + " N, Fy " + detail::shortest(y[i]) +
                             " N): check the tyre's coefficients");
        return py::make_tuple(out_x, out_y, py::tuple(py::cast(scenario_warnings(s))));
      },
      py::arg("scenario"), py::arg("sets"), py::arg("wheel"), py::arg("Fz"), py::arg("sx"),
      py::arg("sy"), py::arg("progress") = py::none(),
      "one wheel's steady-state tyre forces (Fx_N, Fy_N arrays, and the scenario's warnings) "
      "at points of equal-length 1-D arrays, as blowout tyre --points computes them");
  m.def(
      "terminal_safe", [](const py::bytes& text) { return terminal_safe(std::string(text)); },
      py::arg("text"), "text as the command line prints it: control characters as \\uXXXX");
  m.attr("MAX_JOBS") = kMaxJobs;
  m.attr("WARNING_SEPARATOR") = kWarningSeparator;
  m.attr("WARNED_CASES_NAMED") = SweepReport::kWarnedCasesNamed;
  m.def("timeseries_columns", &timeseries_columns, "the timeseries column names, in order");
  m.def(
      "metric_kinds",
      [] {
        std::vector<std::pair<std::string, std::string>> kinds;
        for_each_metric(Metrics{}, [&kinds](const char* name, const auto& v) {
          using T = std::decay_t<decltype(v)>;
          kinds.emplace_back(name, std::is_same_v<T, bool>                    ? "bool"
                                   : std::is_same_v<T, std::optional<double>> ? "optional"
                                   : std::is_same_v<T, std::string_view>      ? "text"
                                                                              : "real");
        });
        return kinds;
      },
      "(name, kind) of every metric, kind bool, optional (None when absent), text or real");
  m.def("scenario_keys", &scenario_keys, "every scenario key, dotted, in file order");
}
