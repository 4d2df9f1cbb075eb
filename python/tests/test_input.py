"""Input at the edges: the module takes it, or refuses it with the command line's message."""
import os
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import blowout
from conftest import SOURCE_DIR, cli, cli_error

NOT_UTF8 = b"n\xffame.toml"


def error(f, *args, **kwargs):
    """The ScenarioError message of f(*args, **kwargs)."""
    with pytest.raises(blowout.ScenarioError) as e:
        f(*args, **kwargs)
    return str(e.value)


# --- integers beyond 64 bits ------------------------------------------------------------

def test_an_integer_beyond_64_bits_in_a_dict_is_refused_where_it_is():
    # A file's or a --set's value says so; a dict's says so at its keys.
    assert cli_error("run", "--set", "vehicle.mass_kg=%d" % 2**63).endswith(
        "'%d' is not representable in 64 bits)" % 2**63)
    for v in (2**63, 2**70, -2**63 - 1):
        assert error(blowout.run, {"vehicle": {"mass_kg": v}}) == (
            'scenario["vehicle"]["mass_kg"]: %d is not representable in 64 bits' % v)
    assert error(blowout.load, {"road": {"type": "points", "points": [[0, 0], [10, 2**64]]}}) == (
        'scenario["road"]["points"][1][1]: %d is not representable in 64 bits' % 2**64)
    # Too many digits for str(): its size instead.
    assert error(blowout.run, {"vehicle": {"mass_kg": 2**20000}}) == (
        'scenario["vehicle"]["mass_kg"]: an integer of 20001 bits is not representable in 64 bits')
    # As an override, the --set's own message.
    assert error(blowout.run, None, {"vehicle.mass_kg": 2**63}) == cli_error(
        "run", "--set", "vehicle.mass_kg=%d" % 2**63)
    # The ends of the range are integers.
    s = blowout.load({"vehicle": {"mass_kg": 2**63 - 1}, "driver": {"steer": {"angle_rad": -2**63}}})
    assert s["vehicle"]["mass_kg"] == float(2**63 - 1)
    assert s["driver"]["steer"]["angle_rad"] == float(-2**63)


def test_an_integer_beyond_64_bits_in_a_sweep_is_refused_where_it_is():
    # sweep()'s dicts and keywords become a sweep file's text: refused at their keys, as a
    # dict's are, not as a TOML error of the temporary file that names no key.
    random = {"blowout.onset_s": {"uniform": [0.5, 1.5]}}
    for v in (2**63, 2**70, -2**63 - 1):
        assert error(blowout.sweep, random=random, samples=v) == (
            'random["samples"]: %d is not representable in 64 bits' % v)
        assert error(blowout.sweep, random=random, samples=2, seed=v) == (
            'random["seed"]: %d is not representable in 64 bits' % v)
        assert error(blowout.sweep, grid={"controller.detect_samples": [3, v]}) == (
            'grid["controller.detect_samples"][1]: %d is not representable in 64 bits' % v)
        assert error(blowout.sweep, grid={"initial.speed_mps": {"from": 20, "to": 25,
                                                                "count": v}}) == (
            'grid["initial.speed_mps"]["count"]: %d is not representable in 64 bits' % v)
        assert error(blowout.sweep, random={"initial.speed_mps": {"uniform": [20, v]}},
                     samples=2) == (
            'random["initial.speed_mps"]["uniform"][1]: %d is not representable in 64 bits' % v)
        assert error(blowout.sweep, base={"controller": {"detect_samples": v}}) == (
            'base["controller"]["detect_samples"]: %d is not representable in 64 bits' % v)
    assert error(blowout.sweep, random=random, samples=2, seed=np.uint64(2**64 - 1)) == (
        'random["seed"]: %d is not representable in 64 bits' % (2**64 - 1))
    # The ends of the range are integers: seeds as a sweep file takes them.
    assert len(blowout.sweep(random=random, samples=2, seed=2**63 - 1, jobs=1)) == 2
    assert len(blowout.sweep(random=random, samples=2, seed=-2**63, jobs=1)) == 2


# --- numpy values -----------------------------------------------------------------------

def test_numpy_scalars_and_0d_arrays_are_their_python_values():
    plain = blowout.load({"controller": {"abs": True}, "vehicle": {"mass_kg": 1600.0},
                          "driver": {"steer": {"points": [[0.0, 0.0], [2.0, 0.01]]}}})
    for abs_, mass, t in ((np.True_, np.float64(1600.0), np.int64(2)),
                          (np.array(True), np.array(1600.0), np.array(2)),
                          (np.True_, np.array(1600), np.array(2.0))):
        s = {"controller": {"abs": abs_}, "vehicle": {"mass_kg": mass},
             "driver": {"steer": {"points": [[0.0, 0.0], [t, np.array(0.01)]]}}}
        assert blowout.load(s) == plain
        assert blowout.load(None, {"controller.abs": abs_, "vehicle.mass_kg": mass,
                                   "driver.steer.points": [[0.0, 0.0], [t, np.array(0.01)]]}) == plain
        t1 = blowout.sweep(s, grid={"initial.speed_mps": [np.array(20.0)]}, jobs=1)
        t2 = blowout.sweep({"controller": {"abs": True}, "vehicle": {"mass_kg": 1600.0},
                            "driver": {"steer": {"points": [[0.0, 0.0], [2.0, 0.01]]}}},
                           grid={"initial.speed_mps": [20.0]}, jobs=1)
        assert t1.tobytes() == t2.tobytes()
    assert blowout.run({"controller": {"abs": np.True_}}).scenario["controller"]["abs"] is True
    # A bool key still refuses a number.
    assert "controller.abs" in error(blowout.run, {"controller": {"abs": np.float64(1.0)}})


# --- the run's bounds -------------------------------------------------------------------

def test_the_runs_bounds_are_checked_and_located_as_run_and_check_do(tmp_path):
    msg = cli_error("run", "--set", "numerics.method=rk4", "--set", "numerics.fixed_step_s=1e-9")
    assert msg.startswith("--set 'numerics.fixed_step_s=1e-9': numerics.fixed_step_s = 1e-09 ")
    assert error(blowout.run, None, {"numerics.method": "rk4", "numerics.fixed_step_s": "1e-9"}) == msg
    assert error(blowout.load, None, {"numerics.method": "rk4", "numerics.fixed_step_s": "1e-9"}) == msg
    f = tmp_path / "rk.toml"
    f.write_text('[numerics]\nmethod = "rk4"\nfixed_step_s = 1e-9\n')
    msg = cli_error("check", f)
    assert msg.startswith(str(f) + ":3:16: numerics.fixed_step_s = 1e-09 ")
    assert msg == cli_error("run", f)
    assert error(blowout.load, f) == error(blowout.run, f) == msg
    # A sweep's base: the sweep's own message, as blowout sweep gives it.
    sweep_file = tmp_path / "sweep.toml"
    sweep_file.write_text('base = "rk.toml"\n[grid]\n"initial.speed_mps" = [20.0]\n')
    what = msg.split(": ", 1)[1]
    assert cli_error("sweep", sweep_file, "--out", tmp_path / "out") == (
        "%s: the base scenario: %s" % (sweep_file, what))
    assert error(blowout.sweep, f) == "sweep: the base scenario: " + what
    # The --set first, as the command line names it.
    msg = cli_error("run", f, "--set", "simulation.t_end_s=20")
    assert error(blowout.run, f, {"simulation.t_end_s": 20}) == msg
    # A dict's: at its keys; an override of the other key before them, as with a file.
    what = msg.split(": ", 1)[1].replace("= 20", "= 15").replace("2e10", "1.5e10")
    s = {"numerics": {"method": "rk4", "fixed_step_s": 1e-9}}
    assert error(blowout.run, s) == 'scenario["numerics"]["fixed_step_s"]: ' + what
    assert error(blowout.run, s, {"simulation.t_end_s": 20}) == msg
    assert error(blowout.load, {"simulation": {"t_end_s": 1e9}}).startswith(
        'scenario["simulation"]["t_end_s"]: simulation.output_interval_s = 0.01 with ')


# --- file names -------------------------------------------------------------------------

def test_an_empty_file_name_is_refused_as_the_command_line_does(tmp_path):
    msg = cli_error("run", "")
    assert msg == cli_error("check", "") == "scenario file: empty path"
    for name in ("", b""):
        assert error(blowout.run, name) == error(blowout.load, name) == msg
    msg = cli_error("sweep", "", "--out", tmp_path / "out")
    assert msg == "sweep file: empty path" == error(blowout.sweep, file="")
    # A sweep's base: the sweep file's own message.
    assert error(blowout.sweep, "") == "sweep: base: empty path; give a scenario file"
    # None is the paper configuration.
    assert blowout.load(None) == blowout.defaults()


def test_file_names_with_control_characters_or_not_utf8(tmp_path):
    msg = cli_error("run", "a\nb.toml")
    assert msg == "a\\u000ab.toml: cannot read scenario file: no such file"
    assert error(blowout.run, "a\nb.toml") == error(blowout.load, "a\nb.toml") == msg
    msg = cli_error("run", os.fsdecode(NOT_UTF8))
    assert msg == "n\\xffame.toml: cannot read scenario file: no such file"
    for name in (NOT_UTF8, os.fsdecode(NOT_UTF8), pathlib.Path(os.fsdecode(NOT_UTF8))):
        assert error(blowout.run, name) == error(blowout.load, name) == msg
    msg = cli_error("sweep", os.fsdecode(NOT_UTF8), "--out", tmp_path / "out")
    assert error(blowout.sweep, file=NOT_UTF8) == msg
    # Such a file runs, from any of its names; its name (the file's) as the resolved
    # scenario writes it.
    f = os.path.join(os.fsencode(tmp_path), NOT_UTF8)
    with open(f, "w") as out:
        out.write("[initial]\nspeed_mps = 20.0\n")
    ref = blowout.run(None, {"initial.speed_mps": 20.0}).metrics
    for name in (f, os.fsdecode(f), pathlib.Path(os.fsdecode(f))):
        r = blowout.run(name)
        assert r.metrics == ref
        assert r.scenario["name"] == "n\ufffdame" and "n\ufffdame" in repr(r)
    assert blowout.load(f)["initial"]["speed_mps"] == 20.0
    # A sweep's base is written into a sweep file, UTF-8 text.
    assert error(blowout.sweep, f, grid={"initial.speed_mps": [20.0]}).startswith(
        os.fsencode(tmp_path).decode() + "/n\\xffame.toml: a sweep's base needs a UTF-8 file name")
    t = blowout.sweep(blowout.load(f), grid={"initial.speed_mps": [20.0]})
    assert t["max_lateral_deviation_m"][0] == ref["max_lateral_deviation_m"]


# --- overrides given as tables ----------------------------------------------------------

def test_an_override_given_as_a_table_is_named_as_its_dotted_keys(tmp_path):
    f = tmp_path / "v.toml"
    f.write_text("[vehicle]\nmass_kg = 1500\n")
    msg = cli_error("run", f, "--set", "vehicle.mass_kg=-3")
    assert msg == "--set 'vehicle.mass_kg=-3': vehicle.mass_kg: must be > 0 (kg), got -3"
    assert error(blowout.run, f, {"vehicle": {"mass_kg": -3}}) == msg
    assert error(blowout.run, {"vehicle": {"mass_kg": 1500}}, {"vehicle": {"mass_kg": -3}}) == msg
    # The dict's own value, still at its keys.
    assert error(blowout.run, {"vehicle": {"mass_kg": -3}}, {"initial.speed_mps": 20}) == (
        'scenario["vehicle"]["mass_kg"]: vehicle.mass_kg: must be > 0 (kg), got -3')


def test_an_override_given_as_a_table_merges_key_by_key(tmp_path):
    f = tmp_path / "tbl.toml"
    f.write_text('[controller]\ntype = "smc"\ngain_k = 3.0\n[driver.steer]\n'
                 'points = [[0.0, 0.0], [1.0, 0.01], [2.0, 0.02]]\n')
    for scenario in (f, blowout.load(f)):
        s = blowout.load(scenario, {"controller": {"boundary_layer": 0.05}})
        assert s["controller"]["type"] == "smc" and s["controller"]["gain_k"] == 3.0
        assert s["controller"]["boundary_layer"] == 0.05
        assert s == blowout.load(scenario, {"controller.boundary_layer": 0.05})
        # Deeper tables too; a list is one value, replaced whole.
        s = blowout.load(scenario, {"driver": {"steer": {"points": [[0.0, 0.0], [5.0, 0.03]]}},
                                    "tyre": {"front": {"friction": 0.8}}})
        assert s["driver"]["steer"]["points"] == [[0.0, 0.0], [5.0, 0.03]]
        assert s == blowout.load(scenario, {"driver.steer.points": [[0.0, 0.0], [5.0, 0.03]],
                                            "tyre.front.friction": 0.8})
        # An empty table sets nothing.
        assert blowout.load(scenario, {"controller": {}}) == blowout.load(scenario)
    r = blowout.run(f, {"controller": {"boundary_layer": 0.05}}, timeseries=False)
    assert r.metrics == blowout.run(f, {"controller.boundary_layer": 0.05}, timeseries=False).metrics
    # The command line's --set of a table replaces it, as before.
    code, out, err = cli("run", f, "--set", "controller={ boundary_layer = 0.05 }",
                         "--out", tmp_path / "out")
    assert code == 0, err
    resolved = (tmp_path / "out" / "scenario.resolved.toml").read_text()
    assert 'type = "none"' in resolved.split("[controller]")[1].split("[")[0]


# --- sweep()'s keywords -----------------------------------------------------------------

RANDOM = {"blowout.onset_s": {"uniform": [0.5, 1.5]}}


def test_sweep_samples_and_seed_follow_the_sweep_files_rules(tmp_path):
    for samples, shown in ((2.7, "2.7"), (True, "true"), (0, "0"), (np.float64(2.5), "2.5")):
        f = tmp_path / "s.toml"
        f.write_text('[random]\nsamples = %s\n"blowout.onset_s" = { uniform = [0.5, 1.5] }\n'
                     % blowout._toml_value(samples))
        msg = cli_error("sweep", f, "--out", tmp_path / "out")
        assert msg == "%s:2:11: [random] samples: expected a whole number >= 1, got %s" % (f, shown)
        assert error(blowout.sweep, random=RANDOM, samples=samples) == (
            "sweep: [random] samples: expected a whole number >= 1, got " + shown)
        assert error(blowout.sweep, random=dict(RANDOM, samples=samples)) == (
            "sweep: [random] samples: expected a whole number >= 1, got " + shown)
    for seed, shown in ((1.9, "1.9"), (False, "false")):
        assert error(blowout.sweep, random=RANDOM, samples=2, seed=seed) == (
            "sweep: [random] seed: expected a whole number, got " + shown)
    t = blowout.sweep(random=RANDOM, samples=np.int64(2), seed=np.array(7))
    assert t.tobytes() == blowout.sweep(random=RANDOM, samples=2, seed=7).tobytes()
    assert len(t) == 2
    # Whole floats are counts, as in a sweep file (and the scenario's counting keys).
    assert blowout.sweep(random=RANDOM, samples=np.float64(2.0), seed=7.0).tobytes() == t.tobytes()


def test_sweep_jobs_follows_the_command_lines_jobs(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('[grid]\n"initial.speed_mps" = [20.0]\n')
    for jobs in (-1, 257, 1000, 2.9, True, 2**31):
        msg = cli_error("sweep", f, "--out", tmp_path / "out", "--jobs", jobs)
        assert msg == "--jobs: must be between 1 and 256 (0: all cores), got %s" % jobs
        assert error(blowout.sweep, grid={"initial.speed_mps": [20.0]}, jobs=jobs) == msg
        assert error(blowout.sweep, file=f, jobs=jobs) == msg
    assert not os.path.exists(tmp_path / "out")
    ref = blowout.sweep(file=f, jobs=1)
    for jobs in (0, 256, np.int64(2)):
        assert blowout.sweep(file=f, jobs=jobs).tobytes() == ref.tobytes()


# --- Ctrl-C -----------------------------------------------------------------------------

CHILD = r"""
import sys, time, blowout
print("start", flush=True)
t0 = time.monotonic()
try:
    blowout.sweep(grid={"initial.speed_mps": {"from": 10.0, "to": 50.0, "count": 20000}}, jobs=2)
    print("finished", flush=True)
except KeyboardInterrupt:
    print("KeyboardInterrupt", flush=True)
"""


def test_ctrl_c_stops_a_sweep(tmp_path):
    # 20,000 cases: 10-20 s on two threads; SIGINT after 1 s stops it before its end (it
    # prints KeyboardInterrupt, not "finished"), its temporary sweep file removed. How
    # soon it stops is a latency, not asserted here (0.1 s on the development machine).
    env = dict(os.environ, TMPDIR=str(tmp_path))
    p = subprocess.Popen([sys.executable, "-c", CHILD], stdout=subprocess.PIPE, text=True, env=env)
    try:
        assert p.stdout.readline() == "start\n"
        time.sleep(1.0)
        p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=60)
    finally:
        p.kill()
    assert out == "KeyboardInterrupt\n"
    assert os.listdir(tmp_path) == []


# --- values nested too deeply -----------------------------------------------------------

TOO_DEEP = ": nested too deeply (more than 64 levels of dicts and lists)"


def test_values_nested_too_deeply_are_refused_at_their_keys():
    # A list that holds itself, or dicts and lists thousands deep: refused where the 65th
    # level starts (the scenario's dict the first), not a crash nor a RecursionError.
    a = []
    a.append(a)
    deep_list = []
    for _ in range(30000):
        deep_list = [deep_list]
    deep_dict = {}
    for _ in range(30000):
        deep_dict = {"a": deep_dict}
    points = '["road"]["points"]' + "[0]" * 62
    for v in (a, deep_list):
        for f in (blowout.run, blowout.load):
            assert error(f, {"road": {"type": "points", "points": v}}) == "scenario" + points + TOO_DEEP
            assert error(f, None, {"road.type": "points", "road.points": v}) == (
                'overrides["road.points"]' + "[0]" * 62 + TOO_DEEP)
            assert error(f, None, {"road": {"type": "points", "points": v}}) == (
                "overrides" + points + TOO_DEEP)
        assert error(blowout.sweep, {"road": {"points": v}}, grid={"initial.speed_mps": [20.0]}) == (
            "base" + points + TOO_DEEP)
        # A grid's values are values of its key's level: [v] holds v at the level of
        # scenario["road"]["points"].
        assert error(blowout.sweep, grid={"road.points": [v]}) == (
            'grid["road.points"][0]' + "[0]" * 62 + TOO_DEEP)
    assert error(blowout.run, deep_dict) == "scenario" + '["a"]' * 64 + TOO_DEEP
    assert error(blowout.run, None, deep_dict) == "overrides" + '["a"]' * 64 + TOO_DEEP
    assert error(blowout.run, None, {"a": [deep_dict]}) == (
        'overrides["a"][0]' + '["a"]' * 62 + TOO_DEEP)
    assert error(blowout.sweep, deep_dict) == "base" + '["a"]' * 64 + TOO_DEEP
    # 64 levels are converted: the loader's own message.
    v = 0.0
    for _ in range(62):
        v = [v]
    msg = error(blowout.run, {"road": {"type": "points", "points": v}})
    assert msg.startswith('scenario["road"]["points"]') and TOO_DEEP not in msg
    msg = error(blowout.run, None, {"road.type": "points", "road.points": v})
    assert msg.startswith("--set 'road.points=[[[[") and TOO_DEEP not in msg


# --- values Python cannot give the loader -----------------------------------------------

SURROGATE = "cannot be a scenario %s: a str with a lone surrogate, U+DCFF (allowed: a str that encodes as UTF-8)"
NONE = "cannot be a scenario value: a NoneType (allowed: a number, a string, a boolean, a list or a dict)"


def test_values_python_cannot_give_are_refused_at_their_keys():
    value, key = SURROGATE % "value", SURROGATE % "key"
    for f in (blowout.run, blowout.load):
        # A lone surrogate (os.fsdecode's for a byte that is not UTF-8), in a value or a key.
        assert error(f, {"name": "\udcff"}) == 'scenario["name"]: ' + value
        assert error(f, {"road": {"points": [[0, 0], ["a\udcff", 1]]}}) == (
            'scenario["road"]["points"][1][0]: ' + value)
        assert error(f, {"vehicle": {"\udcff": 1}}) == 'scenario["vehicle"]: ' + key
        assert error(f, {"\udcff": 1}) == "scenario: " + key
        assert error(f, None, {"name": "\udcff"}) == 'overrides["name"]: ' + value
        assert error(f, None, {"driver.steer.points": [["\udcff", 0]]}) == (
            'overrides["driver.steer.points"][0][0]: ' + value)
        assert error(f, None, {"\udcff": 1}) == "overrides: " + key
        assert error(f, None, {"vehicle": {"\udcff": 1}}) == 'overrides["vehicle"]: ' + key
        # None.
        assert error(f, {"vehicle": {"mass_kg": None}}) == 'scenario["vehicle"]["mass_kg"]: ' + NONE
        assert error(f, None, {"vehicle.mass_kg": None}) == 'overrides["vehicle.mass_kg"]: ' + NONE
        assert error(f, None, {"vehicle": {"mass_kg": None}}) == (
            'overrides["vehicle"]["mass_kg"]: ' + NONE)
        assert error(f, None, {1: 2}) == "overrides: keys are strings, got 1"
        # An integer whose digits str() refuses: its size, as in a dict.
        big = 'an integer of 16610 bits is not representable in 64 bits'
        assert error(f, {"vehicle": {"mass_kg": 10**5000}}) == 'scenario["vehicle"]["mass_kg"]: ' + big
        assert error(f, None, {"vehicle.mass_kg": 10**5000}) == 'overrides["vehicle.mass_kg"]: ' + big
        assert error(f, None, {"road.points": [[0, 10**5000]]}) == (
            'overrides["road.points"][0][1]: ' + big)
    # A sweep's dicts.
    grid = {"initial.speed_mps": [20.0]}
    assert error(blowout.sweep, {"name": "\udcff"}, grid=grid) == 'base["name"]: ' + value
    assert error(blowout.sweep, {"\udcff": 1}, grid=grid) == "base: " + key
    assert error(blowout.sweep, grid={"name": ["\udcff"]}) == 'grid["name"][0]: ' + value
    assert error(blowout.sweep, grid={"\udcff": [1]}) == "grid: " + key
    assert error(blowout.sweep, grid={"vehicle.mass_kg": [None]}) == 'grid["vehicle.mass_kg"][0]: ' + NONE
    assert error(blowout.sweep, grid={"vehicle.mass_kg": None}) == 'grid["vehicle.mass_kg"]: ' + NONE
    assert error(blowout.sweep, grid={"vehicle.mass_kg": [10**5000]}) == (
        'grid["vehicle.mass_kg"][0]: an integer of 16610 bits is not representable in 64 bits')
    assert error(blowout.sweep, random={"blowout.onset_s": {"uniform": [None, 1]}}, samples=2) == (
        'random["blowout.onset_s"]["uniform"][0]: ' + NONE)
    assert error(blowout.sweep, grid=grid, name="\udcff") == "name: " + value
    # A control character in a key is shown, as the command line shows it.
    assert error(blowout.run, None, {"vehicle": {"mass_kg": {"a\nb": None}}}) == (
        'overrides["vehicle"]["mass_kg"]["a\\u000ab"]: ' + NONE)


def test_a_file_name_with_a_nul_is_shown_whole():
    msg = "a\\u0000b.toml: cannot read scenario file: the name has a NUL character"
    for name in ("a\0b.toml", b"a\0b.toml", pathlib.Path("a\0b.toml")):
        assert error(blowout.run, name) == error(blowout.load, name) == msg
    assert error(blowout.sweep, file="a\0b.toml") == (
        "a\\u0000b.toml: cannot read sweep file: the name has a NUL character")


# --- a sweep given as dicts: its temporary file named nowhere ---------------------------

def test_a_failed_cases_error_names_the_sweep_not_its_temporary_file(tmp_path):
    t = blowout.sweep(grid={"tyre.front.model": ["brush", "magic_formula"],
                            "tyre.front.tir_file": ["builtin:pac2002_commonroad.tir"]}, jobs=1)
    assert list(t["status"]) == ["failed", "ok"]
    assert t["error"][0] == (
        'sweep: [grid] tyre.front.tir_file = "builtin:pac2002_commonroad.tir": tyre.front.tir_file: '
        'a .tir file is read only by a magic_formula tyre, and tyre.front.model is "brush" '
        '(set tyre.front.model = "magic_formula")')
    assert t["error"][1] == ""
    # The same case in a sweep file names the file and its line, as blowout sweep does.
    f = tmp_path / "s.toml"
    f.write_text('[grid]\n"tyre.front.model" = ["brush", "magic_formula"]\n'
                 '"tyre.front.tir_file" = ["builtin:pac2002_commonroad.tir"]\n')
    assert blowout.sweep(file=f, jobs=1)["error"][0].startswith(str(f) + ":3:")
    for name in t.dtype.names:
        if t.dtype[name].kind == "U":
            assert not any("blowout-sweep-" in c for c in t[name]), name


# --- a preset or a tyre model from defaults() -------------------------------------------

def test_a_preset_or_tyre_model_is_given_as_an_override_not_in_a_defaults_dict():
    # As docs/python.md says: defaults() spells out every key, and those win over the preset.
    s = blowout.defaults()
    s["vehicle"]["preset"] = "bmw_320i"
    assert blowout.load(s)["vehicle"]["mass_kg"] == blowout.defaults()["vehicle"]["mass_kg"]
    assert blowout.load(None, {"vehicle.preset": "bmw_320i"})["vehicle"]["mass_kg"] == 1093.2952334674046
    mf = {"tyre.front.model": "magic_formula", "tyre.front.tir_file": "builtin:pac2002_commonroad.tir"}
    assert blowout.load(None, mf)["tyre"]["front"]["model"] == "magic_formula"
    s = blowout.defaults()
    s["tyre"]["front"].update(model="magic_formula", tir_file="builtin:pac2002_commonroad.tir")
    assert error(blowout.run, s).startswith(
        'scenario["tyre"]["front"]["half_contact_length_m"]: tyre.front.half_contact_length_m: '
        'read only by a brush tyre, and this axle\'s model is "magic_formula"')


# --- bool flags ------------------------------------------------------------------------

@pytest.mark.parametrize("value", ["no", "False", 0, 1, None, [], 0.0, np.array([True])])
def test_a_flag_that_is_not_a_bool_is_refused_naming_it(value):
    # Taken by its truth value, "no" recorded the timeseries and 0 did not.
    with pytest.raises(TypeError) as e:
        blowout.run(None, {"simulation.t_end_s": 0.5}, timeseries=value)
    assert str(e.value) == "run: timeseries= expected a bool (True or False), got %r (%s)" % (
        value, type(value).__name__)
    with pytest.raises(TypeError) as e:
        blowout.sweep(grid={"simulation.t_end_s": [0.5]}, dataframe=value)
    assert str(e.value).startswith("sweep: dataframe= expected a bool (True or False), got ")
    with pytest.raises(TypeError, match=r"^sweep: timeseries= expected a bool \(True or False\)"):
        blowout.sweep(grid={"simulation.t_end_s": [0.5]}, timeseries=value)


def test_a_flag_takes_a_bool_or_a_numpy_bool():
    # As jobs= takes a numpy integer and a scenario a numpy scalar.
    for value, recorded in ((True, True), (False, False), (np.True_, True), (np.False_, False),
                            (np.array(True), True)):
        r = blowout.run(None, {"simulation.t_end_s": 0.5}, timeseries=value)
        assert bool(r.timeseries) == recorded, value
    t = blowout.sweep(grid={"simulation.t_end_s": [0.5]}, dataframe=np.False_)
    assert isinstance(t, np.ndarray)


# --- numbers without a float ------------------------------------------------------------

def test_a_number_whose_float_fails_is_refused_at_its_keys():
    # A Decimal or a Fraction is taken as its float(); one that has none (a signalling
    # NaN, a Fraction beyond the doubles) raised float()'s own ValueError or
    # OverflowError, naming no key, in a dict, an override and a sweep alike.
    from decimal import Decimal
    from fractions import Fraction
    cases = ((Decimal("sNaN"), "Decimal", "cannot convert signaling NaN to float"),
             (Fraction(10**400, 3), "Fraction", "integer division result too large for a float"))
    for value, kind, why in cases:
        refused = "cannot be a scenario value: a %s that float() refuses (%s)" % (kind, why)
        assert error(blowout.run, {"vehicle": {"mass_kg": value}}) == (
            'scenario["vehicle"]["mass_kg"]: ' + refused)
        assert error(blowout.run, {"road": {"type": "points", "points": [[0, 0], [10, value]]}}) == (
            'scenario["road"]["points"][1][1]: ' + refused)
        assert error(blowout.run, None, {"vehicle.mass_kg": value}) == (
            'overrides["vehicle.mass_kg"]: ' + refused)
        assert error(blowout.sweep, grid={"vehicle.mass_kg": [1500.0, value]}) == (
            'grid["vehicle.mass_kg"][1]: ' + refused)
