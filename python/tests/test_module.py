"""The Python module against the command line: the same metrics bit for bit, the same
messages, the same keys and columns; threads; the dict round trip; sweeps."""
import csv
import json
import os
import struct
import sys
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import blowout
from conftest import SOURCE_DIR, cli, cli_error, paper_files


def bits(v):
    """A metric as exact bits (floats), or itself (bool, None)."""
    return struct.pack("<d", v).hex() if isinstance(v, float) else v


def cli_summary(tmp_path, *args):
    out = tmp_path / "out"
    code, _, err = cli("run", *args, "--out", out, "-q")
    assert code == 0, err
    with open(out / "summary.json") as f:
        return json.load(f), out


@pytest.mark.parametrize("path", paper_files(), ids=os.path.basename)
def test_metrics_equal_summary_json_bit_for_bit(tmp_path, path):
    summary, _ = cli_summary(tmp_path, path)
    r = blowout.run(path, timeseries=False)
    assert list(r.metrics) == blowout.METRICS
    for name, value in r.metrics.items():
        assert bits(value) == bits(summary[name]), name
    assert r.scenario["name"] == summary["scenario"]
    # With the timeseries recorded, the run is the same.
    assert r.metrics == blowout.run(path).metrics


def test_timeseries_columns_and_values_are_timeseries_csv(tmp_path):
    path = os.path.join(SOURCE_DIR, "scenarios", "paper", "rl-brake-smc.toml")
    _, out = cli_summary(tmp_path, path)
    with open(out / "timeseries.csv") as f:
        rows = list(csv.reader(f))
    header, values = rows[0], np.array(rows[1:], dtype=float)
    r = blowout.run(path)
    assert list(r.timeseries) == header == blowout.COLUMNS
    for i, name in enumerate(header):
        # timeseries.csv has 10 significant digits; the module has every bit.
        np.testing.assert_allclose(r.timeseries[name], values[:, i], rtol=1e-9, atol=1e-300,
                                   err_msg=name)
    assert r.timeseries["t_s"][-1] == pytest.approx(r.metrics["stop_time_s"], abs=0)


def test_overrides_are_set(tmp_path):
    path = os.path.join(SOURCE_DIR, "scenarios", "paper", "fl-brake-none.toml")
    summary, _ = cli_summary(tmp_path, path, "--set", "blowout.wheel=RL", "--set",
                             "controller.type=smc", "--set", "initial.speed_mps=25")
    r = blowout.run(path, {"blowout.wheel": "RL", "controller.type": "smc",
                           "initial.speed_mps": 25}, timeseries=False)
    assert {k: bits(v) for k, v in r.metrics.items()} == \
        {k: bits(summary[k]) for k in blowout.METRICS}
    assert r.scenario["blowout"]["wheel"] == "RL"


# --- errors: ScenarioError with the CLI's message --------------------------------------

def test_bad_key_in_a_file(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[vehicle]\nmas_kg = 1500.0\n")
    msg = cli_error("run", p)
    assert "did you mean 'vehicle.mass_kg'" in msg
    with pytest.raises(blowout.ScenarioError) as e:
        blowout.run(str(p))
    assert str(e.value) == msg
    with pytest.raises(blowout.ScenarioError) as e:
        blowout.load(p)
    assert str(e.value) == msg


def test_bad_value_in_a_file_and_in_an_override(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[initial]\nspeed_mps = -3.0\n")
    msg = cli_error("run", p)
    assert msg.startswith(str(p) + ":2:")
    with pytest.raises(blowout.ScenarioError) as e:
        blowout.run(p)
    assert str(e.value) == msg
    msg = cli_error("run", "--set", "blowout.wheel=XX")
    with pytest.raises(blowout.ScenarioError) as e:
        blowout.run(None, {"blowout.wheel": "XX"})
    assert str(e.value) == msg
    msg = cli_error("run", "--set", "vehicle.mass_kg=-1")
    with pytest.raises(blowout.ScenarioError) as e:
        blowout.run(None, {"vehicle.mass_kg": -1})
    assert str(e.value) == msg


def test_bad_file(tmp_path):
    missing = tmp_path / "missing.toml"
    msg = cli_error("run", missing)
    with pytest.raises(blowout.ScenarioError) as e:
        blowout.run(missing)
    assert str(e.value) == msg == str(missing) + ": cannot read scenario file: no such file"
    broken = tmp_path / "broken.toml"
    broken.write_text("[vehicle\nmass_kg = 1\n")
    msg = cli_error("check", broken)
    with pytest.raises(blowout.ScenarioError) as e:
        blowout.load(broken)
    assert str(e.value) == msg and "malformed TOML" in msg


def test_a_dict_names_the_value_it_refuses():
    # The loader's own message, located by the dict's keys instead of a file and line.
    msg = cli_error("run", "--set", "vehicle.mass_kg=-1")
    what = msg.split(": ", 1)[1]  # "vehicle.mass_kg: must be > 0 (kg), got -1"
    s = blowout.defaults()
    s["vehicle"]["mass_kg"] = -1
    with pytest.raises(blowout.ScenarioError) as e:
        blowout.run(s)
    assert str(e.value) == 'scenario["vehicle"]["mass_kg"]: ' + what
    s = blowout.defaults()
    s["vehicle"]["mas_kg"] = 1.0
    with pytest.raises(blowout.ScenarioError) as e:
        blowout.run(s)
    assert str(e.value) == ('scenario["vehicle"]["mas_kg"]: unknown key \'vehicle.mas_kg\'; '
                            "did you mean 'vehicle.mass_kg'?")
    with pytest.raises(blowout.ScenarioError, match=r'scenario\["initial"\]\["speed_mps"\]: '
                       r"cannot be a scenario value: a object"):
        blowout.run({"initial": {"speed_mps": object()}})
    assert issubclass(blowout.ScenarioError, ValueError)


def test_a_decimal_or_a_fraction_is_its_float_in_a_dict_and_an_override_alike():
    # A dict scenario took any number with __float__ while an override refused a Decimal.
    from decimal import Decimal
    from fractions import Fraction

    short = {"simulation.t_end_s": 1.5}
    want = blowout.run(None, dict(short, **{"vehicle.mass_kg": 1437.5}), timeseries=False)
    for value in (Decimal("1437.5"), Fraction(2875, 2)):
        by_override = blowout.run(None, dict(short, **{"vehicle.mass_kg": value}),
                                  timeseries=False)
        s = blowout.defaults()
        s["vehicle"]["mass_kg"] = value
        s["simulation"]["t_end_s"] = 1.5
        by_dict = blowout.run(s, timeseries=False)
        assert by_override.metrics == want.metrics, value
        assert by_dict.metrics == want.metrics, value
    with pytest.raises(blowout.ScenarioError, match=r"cannot be a scenario value: a object"):
        blowout.run(None, {"vehicle.mass_kg": object()})


def test_a_dotted_key_in_a_dict_is_refused_with_the_dicts_ways():
    # Not TOML's advice: nested dicts or an override.
    with pytest.raises(blowout.ScenarioError) as e:
        blowout.run({"tyre": {"front.friction": 0.8}})
    assert str(e.value) == (
        'scenario["tyre"]["front.friction"]: a key with a dot names no scenario key; nest the '
        'dicts (scenario["tyre"]["front"]["friction"] = ...) or give it as an override '
        '({"tyre.front.friction": ...})')
    # Both ways it suggests load.
    assert blowout.load({"tyre": {"front": {"friction": 0.8}}})["tyre"]["front"]["friction"] == 0.8
    assert blowout.load(None, {"tyre.front.friction": 0.8})["tyre"]["front"]["friction"] == 0.8


def test_simulation_error_is_the_cli_message():
    # An accuracy no step can meet.
    sets = {"numerics.rel_tol": 1e-300, "numerics.abs_tol": 1e-300}
    code, _, err = cli("run", *[a for k, v in sets.items() for a in ("--set", "%s=%r" % (k, v))])
    assert code == 1
    with pytest.raises(blowout.SimulationError) as e:
        blowout.run(None, sets)
    assert "blowout: error: " + str(e.value) + "\n" == err
    assert str(e.value).startswith("paper-default: numerical failure at t = ")


# --- defaults() and load() -------------------------------------------------------------

def flatten(d, prefix=""):
    out = {}
    for k, v in d.items():
        key = prefix + k
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def test_defaults_are_the_cli_defaults():
    import tomllib
    code, out, _ = cli("defaults")
    assert code == 0
    d = blowout.defaults()
    assert d == tomllib.loads(out)
    assert d["simulation"]["t_end_s"] == 15.0
    assert d["tyre"]["front"]["model"] == "brush"
    assert set(flatten(d)) <= set(blowout.KEYS)
    r0, r1 = blowout.run(None, timeseries=False), blowout.run(d, timeseries=False)
    assert r0.metrics == r1.metrics


@pytest.mark.parametrize("path", paper_files(), ids=os.path.basename)
def test_load_round_trip(path):
    name = os.path.basename(path)
    s = blowout.load(path)
    a, b = blowout.run(path), blowout.run(s)
    assert {k: bits(v) for k, v in a.metrics.items()} == {k: bits(v) for k, v in b.metrics.items()}
    for c in blowout.COLUMNS:
        assert np.array_equal(a.timeseries[c], b.timeseries[c]), c
    assert a.scenario == b.scenario == s
    assert s["name"] == name[:-5]


def test_load_round_trip_magic_formula(tmp_path):
    # A relative .tir path, a preset, the unset roll share: the resolved dict runs the same.
    s = blowout.load(None, {"vehicle.preset": "bmw_320i", "tyre.front.model": "magic_formula",
                            "tyre.front.tir_file": "builtin:pac2002_commonroad.tir"})
    assert "roll_stiffness_front_share" not in s["vehicle"]
    assert "friction" not in s["tyre"]["front"]
    a = blowout.run(None, {"vehicle.preset": "bmw_320i", "tyre.front.model": "magic_formula",
                           "tyre.front.tir_file": "builtin:pac2002_commonroad.tir"},
                    timeseries=False)
    assert blowout.run(s, timeseries=False).metrics == a.metrics


# --- threads ---------------------------------------------------------------------------

CASES = [{"blowout.wheel": w, "controller.type": c} for w in ("FL", "RL") for c in ("none", "smc")]


def test_threads_give_the_serial_results():
    serial = [blowout.run(None, o) for o in CASES]
    with ThreadPoolExecutor(max_workers=4) as pool:
        parallel = list(pool.map(lambda o: blowout.run(None, o), CASES * 2))
    for s, p in zip(serial * 2, parallel):
        assert s.metrics == p.metrics
        for c in blowout.COLUMNS:
            assert np.array_equal(s.timeseries[c], p.timeseries[c])


def test_the_gil_is_released_during_a_run():
    # With an endless switch interval, no thread takes the GIL from one that holds it: a
    # Python thread can run while a run is in progress only if the run released it.
    in_run, seen, stop = [False], [0], threading.Event()

    def watcher():
        while not stop.is_set():
            if in_run[0]:
                seen[0] += 1
            stop.wait(0.001)  # sleeps without the GIL, so the main thread can return

    old = sys.getswitchinterval()
    sys.setswitchinterval(1000.0)
    t = threading.Thread(target=watcher)
    t.start()
    try:
        for _ in range(20):
            in_run[0] = True
            blowout.run(None, {"simulation.t_end_s": 15.0, "controller.type": "smc"},
                        timeseries=False)
            in_run[0] = False
            if seen[0]:
                break
    finally:
        stop.set()
        t.join()
        sys.setswitchinterval(old)
    assert seen[0] > 0


# --- sweeps ----------------------------------------------------------------------------

def test_sweep_rows_are_single_runs():
    t = blowout.sweep(grid={"blowout.wheel": ["FL", "RL"], "controller.type": ["none", "smc"]},
                      jobs=2)
    assert list(t.dtype.names[:3]) == ["case", "blowout.wheel", "controller.type"]
    assert list(t["case"]) == [0, 1, 2, 3]
    assert list(t["status"]) == ["ok"] * 4
    for row in t:
        r = blowout.run(None, {"blowout.wheel": str(row["blowout.wheel"]),
                               "controller.type": str(row["controller.type"])}, timeseries=False)
        for name, v in r.metrics.items():
            got = row[name]
            if v is None:
                assert np.isnan(got)
            else:
                assert bits(type(v)(got)) == bits(v), name


def test_sweep_of_a_file_is_the_cli_results_csv(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('base = "%s"\n[grid]\n"initial.speed_mps" = { from = 20.0, to = 30.0, count = 3 }\n'
                 '[random]\nsamples = 2\nseed = 7\n"blowout.onset_s" = { uniform = [0.5, 1.5] }\n'
                 % os.path.join(SOURCE_DIR, "scenarios", "paper", "rl-brake-smc.toml"))
    code, _, err = cli("sweep", f, "--out", tmp_path / "out", "-j", "2")
    assert code == 0, err
    with open(tmp_path / "out" / "results.csv") as fh:
        rows = list(csv.DictReader(fh))
    t = blowout.sweep(file=f, jobs=2)
    assert len(t) == len(rows) == 6
    for row, ref in zip(t, rows):
        for name in ref:
            if name in ("status", "error", "warnings", "detected_wheel"):
                assert row[name] == ref[name]
            elif ref[name] in ("true", "false"):  # the boolean metrics (stopped, spun)
                assert bool(row[name]) == (ref[name] == "true")
            elif ref[name] == "":
                assert np.isnan(row[name])
            else:
                assert bits(float(row[name])) == bits(float(ref[name])), name


def test_sweep_of_dicts_finds_relative_tyre_files_from_the_working_directory(tmp_path, monkeypatch):
    # As blowout.run() does: a relative .tir name in a dict is the working directory's,
    # in the base and in the grid alike; the cells show it as given.
    tir = os.path.join(SOURCE_DIR, "data", "tyres", "pac2002_commonroad.tir")
    with open(tir) as src, open(tmp_path / "mine.tir", "w") as dst:
        dst.write(src.read())
    monkeypatch.chdir(tmp_path)
    mf = {"tyre": {"front": {"model": "magic_formula", "tir_file": "mine.tir"}},
          "simulation": {"t_end_s": 2.0}}
    t = blowout.sweep(base=mf, grid={"tyre.front.tir_file": ["mine.tir", "builtin:pac2002_commonroad.tir"]})
    assert list(t["status"]) == ["ok", "ok"]
    assert list(t["tyre.front.tir_file"]) == ["mine.tir", "builtin:pac2002_commonroad.tir"]
    assert bits(float(t["x_end_m"][0])) == bits(float(t["x_end_m"][1]))
    r = blowout.run(mf, timeseries=False)
    assert bits(float(t["x_end_m"][0])) == bits(r.metrics["x_end_m"])
    g = blowout.sweep(grid={"tyre.front.model": ["magic_formula"], "tyre.front.tir_file": ["mine.tir"],
                            "simulation.t_end_s": [2.0]})
    assert list(g["status"]) == ["ok"]


def test_sweep_bad_input():
    with pytest.raises(blowout.ScenarioError) as e:
        blowout.sweep(grid={"initial.sped_mps": [20.0]})
    assert str(e.value) == ('sweep: [grid] "initial.sped_mps": unknown scenario key; did you mean '
                            "'initial.speed_mps'? (keys are written section.key, as in "
                            "scenarios/example.toml)")
    with pytest.raises(blowout.ScenarioError) as e:
        blowout.sweep(grid={"initial.speed_mps": [20.0, -1.0]})
    assert str(e.value) == ("sweep: [grid] initial.speed_mps = -1: initial.speed_mps: must be > 0 "
                            "(m/s), got -1")


def test_sweep_file_bad_input_is_the_cli_message(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('[grid]\n"blowout.wheel" = ["FL", "XL"]\n')
    msg = cli_error("sweep", f, "--out", tmp_path / "out")
    with pytest.raises(blowout.ScenarioError) as e:
        blowout.sweep(file=f)
    assert str(e.value) == msg and msg.startswith(str(f) + ":2:")
    assert not os.path.exists(tmp_path / "out")


def test_sweep_random_draws_and_a_failed_case():
    t = blowout.sweep(None, random={"blowout.onset_s": {"uniform": [0.5, 1.5]}}, samples=3, seed=1)
    assert len(t) == 3 and np.all((t["blowout.onset_s"] > 0.5) & (t["blowout.onset_s"] < 1.5))
    assert len(set(t["blowout.onset_s"])) == 3
    t = blowout.sweep({"numerics": {"abs_tol": 1e-300}}, grid={"numerics.rel_tol": [2e-5, 1e-300]})
    assert list(t["status"]) == ["ok", "failed"]
    assert t["error"][1] != "" and np.isnan(t["max_lateral_deviation_m"][1])


# --- pandas ----------------------------------------------------------------------------

def test_without_pandas_the_dataframes_say_so():
    try:
        import pandas  # noqa: F401
        pytest.skip("pandas is installed")
    except ImportError:
        pass
    r = blowout.run(None, {"simulation.t_end_s": 2.0})
    with pytest.raises(ImportError, match="needs pandas"):
        r.to_pandas()
    with pytest.raises(ImportError, match="needs pandas"):
        blowout.sweep(grid={"blowout.wheel": ["FL"]}, dataframe=True)


def test_to_pandas():
    pytest.importorskip("pandas")
    r = blowout.run(None, {"simulation.t_end_s": 2.0})
    df = r.to_pandas()
    assert list(df.columns) == blowout.COLUMNS
    assert np.array_equal(df["y_m"].to_numpy(), r.timeseries["y_m"])
    grid = {"blowout.wheel": ["FL", "RL"], "simulation.t_end_s": [2.0]}
    table = blowout.sweep(grid=grid)
    frame = blowout.sweep(grid=grid, dataframe=True)
    assert list(frame.columns) == list(table.dtype.names)
    assert list(frame["blowout.wheel"]) == ["FL", "RL"]
    assert np.array_equal(frame["max_lateral_deviation_m"].to_numpy(),
                          table["max_lateral_deviation_m"])


def test_the_first_example_of_python_md_gives_the_number_it_quotes():
    # docs/python.md quotes the metric of its first example to the last digit.
    text = open(os.path.join(SOURCE_DIR, "docs", "python.md"), encoding="utf-8").read()
    line = next(l for l in text.splitlines() if l.startswith('r.metrics["max_lateral_deviation_m"]'))
    quoted = float(line.split("#")[1].split(",")[0])
    s = blowout.defaults()
    s["blowout"]["wheel"] = "RL"
    r = blowout.run(s, {"controller.type": "smc"})
    assert r.metrics["max_lateral_deviation_m"] == quoted


def test_a_results_timeseries_is_its_own_after_later_runs():
    # The tables are reused once their arrays are freed, never while an array holds one.
    a = blowout.run(None, {"blowout.wheel": "RL"})
    y_a = a.timeseries["y_m"].copy()
    for wheel in ("FR", "RR", "FL", "RL"):
        blowout.run(None, {"blowout.wheel": wheel})  # freed at once: its table reused
    b = blowout.run(None, {"blowout.wheel": "FR"})
    assert np.array_equal(a.timeseries["y_m"], y_a)
    assert not np.array_equal(b.timeseries["y_m"], y_a)
    # A reused table holds the new run's values: the same as a run that reused nothing.
    again = blowout.run(None, {"blowout.wheel": "RL"})
    assert np.array_equal(again.timeseries["y_m"], y_a)
    assert again.timeseries["t_s"].shape == a.timeseries["t_s"].shape


def _rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_a_long_runs_memory_goes_back_with_its_result():
    # 68,000 samples (a paper run recorded every 0.1 ms): its table and samples are not
    # kept for the next run once the result is freed (a paper run's would be).
    import gc

    blowout.run(None, {"simulation.output_interval_s": 0.01})
    gc.collect()
    before = _rss_bytes()
    r = blowout.run(None, {"simulation.output_interval_s": 1e-4})
    assert r.timeseries["t_s"].size > 60000
    during = _rss_bytes()
    assert during - before > 25e6  # the table, 60 columns x 68,000 samples
    del r
    gc.collect()
    after = _rss_bytes()
    assert after - before < 10e6, (before, during, after)


def test_to_pandas_of_a_run_without_the_timeseries_says_so():
    # It gave an empty DataFrame, as if the run had recorded nothing.
    r = blowout.run(None, {"simulation.t_end_s": 0.5}, timeseries=False)
    assert r.timeseries == {}
    with pytest.raises(ValueError, match=r"made with timeseries=False, so it recorded no "
                                         r"timeseries; run it again with timeseries=True"):
        r.to_pandas()


# --- pickling: multiprocessing ---------------------------------------------------------

def assert_same_result(a, b):
    assert list(a.metrics) == list(b.metrics) == blowout.METRICS
    assert {k: bits(v) for k, v in a.metrics.items()} == {k: bits(v) for k, v in b.metrics.items()}
    assert list(a.timeseries) == list(b.timeseries)
    for c in a.timeseries:
        assert a.timeseries[c].tobytes() == b.timeseries[c].tobytes(), c
    assert a.resolved_toml == b.resolved_toml
    assert a.scenario == b.scenario
    assert repr(a) == repr(b)


@pytest.mark.parametrize("timeseries", [True, False])
def test_a_result_pickles_and_copies_whole(timeseries):
    import copy
    import pickle
    r = blowout.run(None, {"blowout.wheel": "RL", "controller.type": "smc",
                           "simulation.t_end_s": 3.0}, timeseries=timeseries)
    assert len(r.timeseries) == (len(blowout.COLUMNS) if timeseries else 0)
    for protocol in range(pickle.HIGHEST_PROTOCOL + 1):
        q = pickle.loads(pickle.dumps(r, protocol))
        assert_same_result(q, r)
        assert_same_result(pickle.loads(pickle.dumps(q, protocol)), r)  # and again
    assert_same_result(copy.deepcopy(r), r)
    assert_same_result(copy.copy(r), r)
    if not timeseries:
        with pytest.raises(ValueError, match="timeseries=False"):
            pickle.loads(pickle.dumps(r)).to_pandas()


def test_runs_in_a_process_pool_are_the_serial_runs():
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    cases = [{"blowout.wheel": w, "controller.type": "smc", "simulation.t_end_s": 2.0}
             for w in ("FL", "RR")]
    # spawn: each worker imports blowout afresh, as on macOS and Windows.
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        results = list(pool.map(blowout.run, [None] * len(cases), cases))
        with pytest.raises(blowout.ScenarioError, match="vehicle.mass_kg: must be > 0"):
            pool.submit(blowout.run, None, {"vehicle.mass_kg": -1}).result()
    for case, r in zip(cases, results):
        assert_same_result(r, blowout.run(None, case))
    assert results[0].metrics != results[1].metrics


# --- a sweep's per-case runs -----------------------------------------------------------

def test_a_sweep_with_timeseries_gives_each_cases_run_as_run_gives_it(tmp_path):
    base = {"numerics": {"abs_tol": 1e-300}, "simulation": {"t_end_s": 2.0}}
    grid = {"initial.speed_mps": [20.0, 30.0], "numerics.rel_tol": [2e-5, 1e-300]}
    t, runs = blowout.sweep(base, grid=grid, jobs=2, timeseries=True)
    assert t.tobytes() == blowout.sweep(base, grid=grid, jobs=1).tobytes()  # the same table
    assert len(runs) == len(t) == 4
    assert [r is None for r in runs] == [s == "failed" for s in t["status"]] == [False, True] * 2
    for i, r in enumerate(runs):
        if r is None:
            continue
        assert r.scenario["name"] == "sweep#%d" % t["case"][i]
        for name, v in r.metrics.items():  # the table's row
            assert bits(float("nan") if v is None else v) == bits(t[name][i].item()), name
        single = blowout.run(base, {k: t[k][i].item() for k in grid})
        assert {k: bits(v) for k, v in r.metrics.items()} == \
            {k: bits(v) for k, v in single.metrics.items()}
        assert list(r.timeseries) == blowout.COLUMNS
        for c in blowout.COLUMNS:
            assert r.timeseries[c].tobytes() == single.timeseries[c].tobytes(), c
    assert runs[0].metrics != runs[2].metrics
    # A sweep file, and with dataframe=True, alike.
    f = tmp_path / "s.toml"
    f.write_text('[scenario]\nsimulation.t_end_s = 2.0\nnumerics.abs_tol = 1e-300\n'
                 'numerics.rel_tol = 2e-5\n[grid]\n"initial.speed_mps" = [20.0, 30.0]\n')
    ft, fruns = blowout.sweep(file=f, timeseries=True)
    assert [r.metrics for r in fruns] == [runs[0].metrics, runs[2].metrics]
    try:
        import pandas
    except ImportError:
        return
    df, druns = blowout.sweep(file=f, timeseries=True, dataframe=True)
    assert isinstance(df, pandas.DataFrame) and [r.metrics for r in druns] == [r.metrics for r in fruns]


def test_the_docs_give_each_functions_signature_as_it_is():
    # docs/python.md states each function's arguments and defaults in one backquoted
    # call; a keyword added (sweep's timeseries=) must be there too.
    # (The examples' calls, blowout.run(None, {...}), start with a value, not a name.)
    import inspect
    import re
    with open(os.path.join(SOURCE_DIR, "docs", "python.md"), encoding="utf-8") as f:
        text = " ".join(f.read().split())
    for f in (blowout.defaults, blowout.load, blowout.run, blowout.sweep, blowout.tyre):
        sig = inspect.signature(f)
        first = next(iter(sig.parameters), "")
        stated = [a for a in re.findall(r"`blowout\.%s(\([^`]*\))`" % f.__name__, text)
                  if a.startswith("(" + first) and (first or a == "()")]
        assert [a.replace('"', "'") for a in stated] == [str(sig)], f.__name__
