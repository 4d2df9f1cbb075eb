"""blowout: tyre blow-out and stability-control simulator (docs/python.md).

    import blowout
    s = blowout.defaults()                     # the paper configuration, nested dicts
    s["blowout"]["wheel"] = "RL"
    r = blowout.run(s, {"controller.type": "smc"})
    r.metrics["max_lateral_deviation_m"], r.timeseries["y_m"]

Scenarios are nested dicts with the keys and units of the scenario files
(scenarios/example.toml), or the path of a scenario file. Every key, metric and
timeseries column comes from the C++ library's own lists, so the module names exactly
what `blowout defaults`, summary.json and timeseries.csv name.
"""

import csv as _csv
import io as _io
import json as _json
import math as _math
import os as _os
import re as _re
import reprlib as _reprlib
import tempfile as _tempfile
import tomllib as _tomllib
import warnings as _warnings

import numpy as _np

from . import _core
from ._core import ScenarioError, SimulationError

__all__ = ["defaults", "load", "run", "sweep", "tyre", "Result", "ScenarioError",
           "SimulationError", "BlowoutWarning", "METRICS", "COLUMNS", "KEYS"]

#: The metrics of a run, in the order of summary.json.
METRICS = [name for name, _ in _core.metric_kinds()]
#: The timeseries columns, in the order of timeseries.csv.
COLUMNS = list(_core.timeseries_columns())
#: Every scenario key, dotted ("vehicle.mass_kg"), in file order.
KEYS = list(_core.scenario_keys())



class BlowoutWarning(UserWarning):
    """What makes a scenario or a run's results doubtful (the command line's "blowout:
    warning: ..." lines): a blow-out at or after the end of the run, a stop speed at or
    above the initial speed, a steer angle beyond 1 rad, rk4 at a step beyond its
    stability limit. run(), load() and tyre() warn each one; sweep() once for all its
    cases. Silence them with warnings.filterwarnings("ignore", category=BlowoutWarning)."""


def _warn(messages, stacklevel=3):
    """Each message as a BlowoutWarning at the caller of the public function."""
    for m in messages:
        _warnings.warn(m, BlowoutWarning, stacklevel=stacklevel)


#: Joins a sweep case's warnings in its warnings cell (as results.csv has it).
_WARNING_SEPARATOR = _core.WARNING_SEPARATOR
#: How many of the cases that warned a sweep's warning names (as blowout sweep).
_WARNED_CASES_NAMED = _core.WARNED_CASES_NAMED

_BARE_KEY = _re.compile(r"^[A-Za-z0-9_-]+$")

#: A scenario is a few dicts and lists deep; a deeper value (or one that holds itself)
#: is refused, as _core refuses it in a dict: levels counted from the scenario's own dict
#: (1), so {"road.points": v} holds v at the level of scenario["road"]["points"] (3).
_MAX_LEVELS = 64
_ALLOWED = "(allowed: a number, a string, a boolean, a list or a dict)"


def _error(message):
    """A ScenarioError with message as the command line prints it (on one line, control
    characters as \\uXXXX), as _core's are."""
    return ScenarioError(_core.terminal_safe(message.encode("utf-8", "backslashreplace")))


def _too_deep(where, level):
    if level > _MAX_LEVELS:
        raise _error("%s: nested too deeply (more than %d levels of dicts and lists)"
                     % (where, _MAX_LEVELS))


def _text(s, where, what="value"):
    """s, a str, if it encodes as UTF-8 (a scenario's text); a lone surrogate (as
    os.fsdecode makes of a byte that is not UTF-8) is refused at where, as _core does."""
    try:
        s.encode("utf-8")
    except UnicodeEncodeError:
        c = next(c for c in s if 0xD800 <= ord(c) <= 0xDFFF)
        raise _error("%s: cannot be a scenario %s: a str with a lone surrogate, U+%04X "
                     "(allowed: a str that encodes as UTF-8)" % (where, what, ord(c))) from None
    return s


def _key(k, where):
    """A dict's key k (checked: a str, UTF-8) at where, the dict's location."""
    if not isinstance(k, str):
        raise _error("%s: keys are strings, got %r" % (where, k))
    return _text(k, where, "key")


def _toml_key(k, where):
    k = _key(k, where)
    return k if _BARE_KEY.match(k) else _json.dumps(k, ensure_ascii=False)


def _at(where, k):
    """The location of a dict's value: overrides["vehicle.mass_kg"], base["road"]["points"][1]."""
    return "%s[%d]" % (where, k) if isinstance(k, int) else '%s["%s"]' % (where, k)


def _plain(v):
    """A numpy scalar or 0-d array as its Python value (bool, int, float, str); else v."""
    if isinstance(v, _np.generic) or (isinstance(v, _np.ndarray) and v.ndim == 0):
        return v.item()
    return v


def _float_like(v):
    """Whether v is a number by its type's __float__ (a Fraction, a Decimal, a numpy
    number), not a string, bytes or a complex number."""
    return not isinstance(v, (str, bytes, complex)) and hasattr(type(v), "__float__")


def _float(v, where):
    """float(v), or a ScenarioError at where when v has none (a signalling NaN Decimal, a
    Fraction beyond the doubles), as _core says it in a dict."""
    try:
        return float(v)
    except (ValueError, OverflowError, TypeError) as e:
        raise _error("%s: cannot be a scenario value: a %s that float() refuses (%s)"
                     % (where, type(v).__name__, e)) from None


def _toml_value(v, where="value", level=1, int64=False):
    """A Python value as TOML text (numbers exactly: repr is the shortest round trip).
    where: its location, for the messages; level: the level of the dicts and lists that
    hold it, itself included if it is one (the scenario's dict is 1). int64: refuse an
    integer beyond 64 bits at where, as _core does in a dict (a sweep file's text, whose
    TOML error would name only the temporary file's line); else such an integer is
    written out for the reader's own message (a --set's)."""
    v = _plain(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        # As _core says it in a dict: str() of an int of more than 4300 digits raises.
        if v.bit_length() > 256:
            raise _error("%s: an integer of %d bits is not representable in 64 bits"
                                % (where, v.bit_length()))
        if int64 and not -2**63 <= v < 2**63:
            raise _error("%s: %d is not representable in 64 bits" % (where, v))
        return str(int(v))
    if isinstance(v, float) or (not isinstance(v, (dict, list, tuple, _np.ndarray))
                                and _float_like(v)):
        # Any other number (a Decimal, a Fraction) as its float, as in a dict scenario.
        v = _float(v, where)
        return repr(v) if _math.isfinite(v) else ("nan" if v != v else ("inf" if v > 0 else "-inf"))
    if isinstance(v, str):
        return _json.dumps(_text(v, where), ensure_ascii=False)
    if isinstance(v, dict):
        _too_deep(where, level)
        return "{ " + ", ".join("%s = %s" % (_toml_key(k, where),
                                             _toml_value(x, _at(where, k), level + 1, int64))
                                for k, x in v.items()) + " }"
    if isinstance(v, (list, tuple, _np.ndarray)):
        _too_deep(where, level)
        return "[" + ", ".join(_toml_value(x, _at(where, i), level + 1, int64)
                               for i, x in enumerate(v)) + "]"
    raise _error("%s: cannot be a scenario value: a %s %s" % (where, type(v).__name__, _ALLOWED))


def _levels(dotted):
    """The level of the value of a dotted key ("road.points": 3, in scenario["road"])."""
    return dotted.count(".") + 2


def _sets(overrides):
    """Overrides {"section.key": value} as --set expressions: a string goes as written
    (the same rules as --set: a TOML value, a bare word a string), anything else as TOML.
    A dict is merged key by key: {"controller": {"gain_k": 3}} is {"controller.gain_k": 3}."""
    if not overrides:
        return []
    if not isinstance(overrides, dict):
        raise TypeError("overrides: expected a dict {\"section.key\": value}, got %r" % (overrides,))
    sets = []

    def add(d, prefix, where):
        for k, v in d.items():
            key, at = prefix + _key(k, where), _at(where, k)
            if isinstance(v, dict):
                _too_deep(at, _levels(key))
                add(v, key + ".", at)
            else:
                sets.append("%s=%s" % (key, _text(v, at) if isinstance(v, str)
                                       else _toml_value(v, at, _levels(key))))

    add(overrides, "", "overrides")
    return sets


def _source(scenario):
    """A dict or None as given, a path as str, bytes or PathLike (_core takes it through
    os.fsencode: any name the file system has)."""
    if scenario is None or isinstance(scenario, (dict, str, bytes, _os.PathLike)):
        return scenario
    raise TypeError("scenario: expected a dict (blowout.defaults()), a file path or None, got %r"
                    % type(scenario).__name__)


def defaults():
    """The paper configuration as nested dicts (what `blowout defaults` prints)."""
    return _tomllib.loads(_core.defaults_toml())


def load(path, overrides=None):
    """A scenario file, validated and resolved (every key, as used), as nested dicts.
    run(load(path)) gives the same run as run(path), bit for bit. The scenario's warnings
    (as `blowout check` prints them) are BlowoutWarnings."""
    text, warnings = _core.resolved_toml(_source(path), _sets(overrides))
    _warn(warnings)
    return _tomllib.loads(text)


def _flag(value, where):
    """A bool argument, where naming it ("run: timeseries="): True or False (a numpy bool
    as its value). Anything else is refused: "no", 0 or None would otherwise count as
    true or false by their truth value, whatever was meant."""
    if value is True or value is False:
        return value
    v = _plain(value)
    if isinstance(v, bool):
        return v
    raise TypeError("%s expected a bool (True or False), got %r (%s)"
                    % (where, value, type(value).__name__))


class Result:
    """One run: .metrics (dict, the names of summary.json), .timeseries (dict of numpy
    arrays keyed by the timeseries.csv columns; empty with timeseries=False), .scenario
    (the resolved scenario, nested dicts), .resolved_toml (its text), .warnings (a tuple
    of str, empty when none: the scenario's, then the run's, as `blowout run` prints them).

    A Result pickles (multiprocessing, concurrent.futures.ProcessPoolExecutor, copy):
    its metrics, timeseries, warnings and resolved scenario go, not the library's
    scenario object, which the unpickled one does without."""

    # _name: the scenario's name, set only in an unpickled Result (whose _run is None).
    __slots__ = ("metrics", "warnings", "_table", "_timeseries", "_run", "_resolved", "_scenario",
                 "_name")

    def __init__(self, metrics, table, scenario, warnings=()):
        self.metrics = metrics
        self.warnings = tuple(warnings)
        self._table = table
        self._timeseries = None
        self._run = scenario  # the C++ scenario as run: its text is written when asked for
        self._resolved = None
        self._scenario = None

    @property
    def resolved_toml(self):
        if self._resolved is None:
            self._resolved = self._run.resolved_toml()
        return self._resolved

    @property
    def timeseries(self):
        if self._timeseries is None:
            self._timeseries = {} if self._table is None else dict(zip(COLUMNS, self._table))
        return self._timeseries

    @property
    def scenario(self):
        if self._scenario is None:
            self._scenario = _tomllib.loads(self.resolved_toml)
        return self._scenario

    def to_pandas(self):
        """The timeseries as a pandas DataFrame (one column per timeseries.csv column).
        A run made with timeseries=False has none: ValueError."""
        if self._table is None:
            raise ValueError("blowout: Result.to_pandas(): this run was made with "
                             "timeseries=False, so it recorded no timeseries; run it again "
                             "with timeseries=True (the default) to get one")
        try:
            import pandas
        except ImportError as e:
            raise ImportError("blowout: Result.to_pandas() needs pandas, which is not installed "
                              "(Debian: apt-get install python3-pandas); .timeseries is a dict of "
                              "numpy arrays") from e
        return pandas.DataFrame(self.timeseries)

    @property
    def _scenario_name(self):
        return self._run.name if self._run is not None else self._name

    def __getstate__(self):
        # The columns go with the table: an unpickled Result names its rows as they were.
        return {"metrics": self.metrics, "name": self._scenario_name,
                "resolved_toml": self.resolved_toml, "table": self._table,
                "columns": None if self._table is None else COLUMNS,
                "warnings": self.warnings}

    def __setstate__(self, state):
        self.metrics = state["metrics"]
        self.warnings = tuple(state.get("warnings", ()))  # a Result pickled before had none
        self._table = state["table"]
        self._timeseries = None if self._table is None else dict(zip(state["columns"], self._table))
        self._run = None
        self._name = state["name"]
        self._resolved = state["resolved_toml"]
        self._scenario = None

    def __repr__(self):
        return "<blowout.Result %s: max_lateral_deviation_m=%.4g>" % (
            self._scenario_name, self.metrics["max_lateral_deviation_m"])


def run(scenario=None, overrides=None, *, timeseries=True):
    """Runs one scenario: a dict (as from defaults() or load()), a file path, or None (the
    paper configuration); overrides {"section.key": value} apply after it, as --set does.
    timeseries=False records nothing (faster; .timeseries is then empty); it is a bool
    (anything else: TypeError).
    Bad input raises ScenarioError with the command line's message; a run that fails
    numerically raises SimulationError. What makes the results doubtful is in .warnings and
    is warned (BlowoutWarning), each line as `blowout run` prints it."""
    metrics, table, ran, warnings = _core.run(_source(scenario), _sets(overrides),
                                              _flag(timeseries, "run: timeseries="))
    _warn(warnings)
    return Result(metrics, table, ran, warnings)


_WHEELS = {"FL": 0, "FR": 1, "RL": 2, "RR": 3}


def _points(name, a):
    """A tyre() point array (flat, broadcast) as floats. Numbers only: None, a bool, a
    string, a date, a complex number are refused at their index, where float() would
    make NaN of None, 1 of True and a number of "4000" or of a date."""
    if a.dtype.kind in "iuf":
        return a.astype(float)
    if a.dtype == object and {type(x) for x in a} <= {int, float}:
        try:
            return a.astype(float)
        except OverflowError:
            pass  # an int beyond the doubles: the loop below names its index
    for i, x in enumerate(a):
        v = _plain(x)
        if isinstance(v, bool) or not (isinstance(v, (int, float)) or _float_like(v)):
            raise _error("tyre: %s[%d]: expected a number, got %s (%s)"
                         % (name, i, _reprlib.repr(v), type(v).__name__))
    out = _np.empty(len(a))
    for i, x in enumerate(a):
        try:
            out[i] = float(_plain(x))
        except (ValueError, OverflowError, TypeError) as e:
            raise _error("tyre: %s[%d]: expected a number, got a value of type %s that float() "
                         "refuses (%s)"
                         % (name, i, type(_plain(x)).__name__, e)) from None
    return out


def tyre(scenario=None, overrides=None, *, wheel="FL", Fz_N, sx, sy, progress=None):
    """One wheel's steady-state tyre forces, as `blowout tyre --points` computes them:
    returns (Fx_N, Fy_N), numpy arrays of the broadcast shape of Fz_N, sx, sy (and
    progress): loads in N, slip ratio sx (> 0 braking) and lateral slip sy = tan(alpha),
    forces in the wheel frame (Fx forward, Fy left). progress (0..1) gives the tyre as if
    this wheel burst, at that blow-out progress; None, the nominal tyre. scenario and
    overrides as run() takes them (the wheel's axle, tyre model, load and road). Bad
    values raise ScenarioError naming the array and the (flat) index."""
    if not isinstance(wheel, str) or wheel not in _WHEELS:
        raise _error("tyre: wheel=: unknown wheel %r; allowed: FL, FR, RL, RR" % (wheel,))
    names = ["Fz_N", "sx", "sy"] + ([] if progress is None else ["progress"])
    arrays = [Fz_N, sx, sy] + ([] if progress is None else [progress])
    try:
        # A list keeps its elements as given: numpy would make 1.0 of the True in
        # [4000.0, True] and strings of the numbers in [4000, "x"].
        arrays = _np.broadcast_arrays(
            *[_np.asarray(a, dtype=object if isinstance(a, (list, tuple)) else None)
              for a in arrays])
    except (TypeError, ValueError) as e:
        raise _error("tyre: %s: %s" % (", ".join(names), e)) from None
    shape = arrays[0].shape
    flat = [_points(n, _np.ascontiguousarray(a).reshape(-1)) for n, a in zip(names, arrays)]
    fx, fy, warnings = _core.tyre_forces(_source(scenario), _sets(overrides), _WHEELS[wheel],
                                         flat[0], flat[1], flat[2],
                                         flat[3] if progress is not None else None)
    _warn(warnings)
    return fx.reshape(shape), fy.reshape(shape)


def _sweep_file_text(base, grid, random, name):
    lines = ["name = %s" % _toml_value(name, "name", 1)]
    if isinstance(base, dict):
        flat = []

        def walk(d, prefix, where):
            for k, v in d.items():
                key, at = prefix + [_toml_key(k, where)], _at(where, k)
                if isinstance(v, dict):
                    _too_deep(at, len(key) + 1)
                    walk(v, key, at)
                else:
                    flat.append("%s = %s" % (".".join(key), _toml_value(v, at, len(key) + 1, True)))

        walk(base, [], "base")
        scenario_lines = ["", "[scenario]"] + flat
    else:
        if base is not None:
            # "" stays "": the sweep file's own message for an empty base.
            path = _os.path.abspath(_os.fsdecode(base)) if _os.fspath(base) else ""
            try:
                path.encode("utf-8")
            except UnicodeEncodeError:
                raise ScenarioError(
                    "%s: a sweep's base needs a UTF-8 file name (a sweep file is UTF-8 text); "
                    "give the scenario as a dict instead (blowout.load(path))"
                    % _core.terminal_safe(_os.fsencode(base))) from None
            lines.append("base = %s" % _toml_value(path, "base", 1))
        scenario_lines = []
    lines += scenario_lines
    for section, table in (("grid", grid), ("random", random)):
        if table:
            if not isinstance(table, dict):
                raise TypeError("%s: expected a dict {\"section.key\": ...}, got %r" % (section, table))
            lines += ["", "[%s]" % section]
            # A value's alternatives (a list, or {"from": ...}) hold values of the key's
            # level.
            lines += ["%s = %s" % (_json.dumps(_key(k, section), ensure_ascii=False),
                                   _toml_value(v, _at(section, k), _levels(k) - 1, True))
                      for k, v in table.items()]
    return "\n".join(lines) + "\n"


def _jobs(jobs):
    """jobs= checked as the command line checks --jobs: an integer from 0 (all cores) to
    _core.MAX_JOBS (a bool is not one), refused with its message."""
    v = _plain(jobs)
    if isinstance(v, int) and not isinstance(v, bool) and 0 <= v <= _core.MAX_JOBS:
        return v
    raise ScenarioError("--jobs: must be between 1 and %d (0: all cores), got %s"
                        % (_core.MAX_JOBS, v if isinstance(v, (int, float)) else repr(v)))


def _results_array(text, renamed=None):
    """results.csv's text as a structured array; renamed: a function applied to each
    cell (the temporary sweep file's name in a failed case's error made `sweep`)."""
    rows = list(_csv.reader(_io.StringIO(text)))
    if renamed is not None:
        rows = [[renamed(c) for c in r] for r in rows]
    header, rows = rows[0], rows[1:]
    kinds = dict(_core.metric_kinds())
    fields, columns = [], []
    for i, name in enumerate(header):
        cells = [r[i] for r in rows]
        if name == "case":
            col = _np.array([int(c) for c in cells], dtype=_np.int64)
        elif kinds.get(name) == "bool":
            col = _np.array([c == "true" for c in cells], dtype=bool)
        elif kinds.get(name) == "text":  # detected_wheel: FL..RR or none
            col = _np.array(cells, dtype=str) if cells else _np.array([], dtype="U1")
        elif name in kinds:
            col = _np.array([float(c) if c else _math.nan for c in cells], dtype=float)
        else:  # a varied key (numbers, or words such as "smc"), or status, error, warnings
            col = None
            if name not in ("status", "error", "warnings"):
                try:
                    col = _np.array([float(c) for c in cells], dtype=float)
                except ValueError:
                    pass
            if col is None:
                col = _np.array(cells, dtype=str) if cells else _np.array([], dtype="U1")
        fields.append((name, col.dtype))
        columns.append(col)
    out = _np.empty(len(rows), dtype=fields)
    for (name, _), col in zip(fields, columns):
        out[name] = col
    return out


def _renamed(path, text):
    """text with the temporary sweep file path (and its line and column) named `sweep`."""
    names = {path, _core.terminal_safe(_os.fsencode(path))}  # as a message shows it
    return _re.sub("(%s)(:\\d+:\\d+)?" % "|".join(map(_re.escape, names)), "sweep", text)


def sweep(base=None, grid=None, random=None, *, samples=None, seed=None, jobs=0, name="sweep",
          file=None, dataframe=False, timeseries=False):
    """Runs a parameter sweep without writing any file and returns its results table (the
    rows and columns of results.csv) as a numpy structured array, or a pandas DataFrame with
    dataframe=True.

    base: a scenario dict, a scenario file path or None (the paper configuration).
    grid: {"section.key": [values] or {"from": a, "to": b, "count": n}}.
    random: {"section.key": {"uniform": [low, high]} or {"normal": [mean, sd]}}, with
    samples= and seed= (or "samples" and "seed" in the dict), as in a sweep file.
    file: a sweep file instead (exactly `blowout sweep FILE`).
    Failed cases have status "failed" and their message in error. A case's warnings (what
    run() would warn) are in its warnings column, joined by " | " (empty: none); the sweep
    warns once (BlowoutWarning) how many cases warned, naming the first few.
    jobs: 0 (all cores) to 256 threads, as the command line's --jobs.
    timeseries=True: returns (table, runs), runs[i] the Result of the table's row i, with
    its timeseries and warnings (None for a failed case); every case's timeseries is held
    in memory.
    Ctrl-C stops the sweep (the running cases finish) and raises KeyboardInterrupt."""
    jobs = _jobs(jobs)
    dataframe = _flag(dataframe, "sweep: dataframe=")
    record = _flag(timeseries, "sweep: timeseries=")
    if file is not None:
        if base is not None or grid or random or samples is not None or seed is not None:
            raise TypeError("sweep: file= replaces base, grid, random, samples and seed")
        if not isinstance(file, (str, bytes, _os.PathLike)):
            raise TypeError("sweep: file= expected a sweep file path (str, bytes or os.PathLike), "
                            "got %r" % type(file).__name__)
        text = _core.sweep_results_csv(file, jobs, None, record)
        renamed = None
    else:
        random = dict(random or {})
        # As written, not converted: the sweep file's rules decide (samples = 2.7 and
        # seed = true are refused there).
        if samples is not None:
            random["samples"] = samples
        if seed is not None:
            random["seed"] = seed
        if base is not None and not isinstance(base, dict):
            base = _source(base)
        with _tempfile.TemporaryDirectory(prefix="blowout-sweep-") as tmp:
            path = _os.path.join(tmp, "sweep.toml")
            with open(path, "w", encoding="utf-8") as f:
                f.write(_sweep_file_text(base, grid, random, name))
            try:
                # Relative .tir names in the dicts: from the working directory, as in run()
                # (none left: then beside the temporary file, where no name is found).
                try:
                    cwd = _os.getcwd()
                except FileNotFoundError:
                    cwd = None
                text = _core.sweep_results_csv(path, jobs, cwd, record)
            except ScenarioError as e:
                # The sweep was given in Python: name it so, not by the temporary file
                # and its lines; so too in a failed case's error.
                raise ScenarioError(_renamed(path, str(e))) from None
        renamed = None
        if "blowout-sweep-" in (text[0] if record else text):
            renamed = lambda cell: _renamed(path, cell) if "blowout-sweep-" in cell else cell  # noqa: E731
    runs = None
    if record:
        text, ran = text
    table = _results_array(text, renamed)
    cells = {int(k): w for k, w in zip(table["case"], table["warnings"])}
    split = {k: tuple(w.split(_WARNING_SEPARATOR)) if w else () for k, w in cells.items()}
    if record:
        by_case = {k: Result(metrics, ts, scenario, split[k]) for k, metrics, ts, scenario in ran}
        runs = [by_case.get(int(k)) for k in table["case"]]
    warned = [k for k in table["case"] if split[int(k)]]
    if warned:
        # One warning for the sweep, whatever its size, as `blowout sweep` says it.
        named = ", ".join(str(k) for k in warned[:_WARNED_CASES_NAMED])
        _warnings.warn("blowout.sweep: %d of the %d cases run warned (case%s %s%s); case %d: "
                       "%s; each case's warnings are in the table's warnings column"
                       % (len(warned), len(table), "s" if len(warned) > 1 else "", named,
                          ", ..." if len(warned) > _WARNED_CASES_NAMED else "", warned[0],
                          split[int(warned[0])][0]), BlowoutWarning, stacklevel=2)
    if dataframe:
        try:
            import pandas
        except ImportError as e:
            raise ImportError("blowout.sweep(dataframe=True) needs pandas, which is not installed "
                              "(Debian: apt-get install python3-pandas)") from e
        table = pandas.DataFrame(table)
    return table if runs is None else (table, runs)
