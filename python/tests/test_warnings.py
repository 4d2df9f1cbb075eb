"""Warnings (what makes a scenario or a run doubtful) reach the Python user: in
Result.warnings, as BlowoutWarning, once for a whole sweep, and through pickling."""
import pickle
import warnings

import numpy as np
import pytest

import blowout
from conftest import cli

RK4 = {"numerics.method": "rk4", "numerics.fixed_step_s": 4e-4}
RK4_WARNING = (
    "numerics.fixed_step_s = 0.0004 s is beyond rk4's stability limit: the stiffest wheel spin "
    "or actuator reached a decay rate of 7200 1/s, for which rk4 is stable only with steps up "
    "to 2.785 / rate = 0.000387 s; the results may be inaccurate (use numerics.fixed_step_s <= "
    "0.000387 or an adaptive numerics.method)")
LATE = ("blowout.onset_s = 20 s is at or after simulation.t_end_s = 15 s: the tyre does not "
        "burst in the run")


def test_a_run_beyond_rk4s_limit_warns_and_keeps_the_warning(tmp_path):
    with pytest.warns(blowout.BlowoutWarning) as caught:
        r = blowout.run(None, RK4, timeseries=False)
    assert [str(w.message) for w in caught] == [RK4_WARNING]
    assert caught[0].filename == __file__  # at the caller's line
    assert r.warnings == (RK4_WARNING,)
    # As the command line prints it.
    code, _, err = cli("run", "-q", "--set", "numerics.method=rk4", "--set",
                       "numerics.fixed_step_s=4e-4")
    assert code == 0 and err == "blowout: warning: paper-default: " + RK4_WARNING + "\n"
    # Pickled and copied with the result.
    assert pickle.loads(pickle.dumps(r)).warnings == (RK4_WARNING,)
    # A Result pickled before it had warnings has none.
    state = r.__getstate__()
    del state["warnings"]
    old = blowout.Result.__new__(blowout.Result)
    old.__setstate__(state)
    assert old.warnings == ()


def test_a_run_without_warnings_has_none():
    with warnings.catch_warnings():
        warnings.simplefilter("error", blowout.BlowoutWarning)
        r = blowout.run(None, {"numerics.method": "rk4", "numerics.fixed_step_s": 1e-4},
                        timeseries=False)
    assert r.warnings == ()


def test_a_scenarios_warnings_are_python_warnings_for_dicts_and_files(tmp_path, capfd):
    d = blowout.defaults()
    d["blowout"]["onset_s"] = 20.0
    f = tmp_path / "late.toml"
    f.write_text("[blowout]\nonset_s = 20.0\n")
    for scenario in (d, f, str(f)):
        with pytest.warns(blowout.BlowoutWarning) as caught:
            r = blowout.run(scenario, timeseries=False)
        assert [str(w.message) for w in caught] == [LATE]
        assert r.warnings == (LATE,)
        with pytest.warns(blowout.BlowoutWarning) as caught:
            blowout.load(scenario)
        assert [str(w.message) for w in caught] == [LATE]
        with pytest.warns(blowout.BlowoutWarning) as caught:
            blowout.tyre(scenario, Fz_N=4000.0, sx=0.0, sy=0.05)
        assert [str(w.message) for w in caught] == [LATE]
    # Said once, as a Python warning: not also printed by the library.
    assert "warning" not in capfd.readouterr().err
    # The scenario's first, then the run's.
    with pytest.warns(blowout.BlowoutWarning):
        r = blowout.run(d, RK4, timeseries=False)
    assert r.warnings == (LATE, RK4_WARNING)


@pytest.mark.parametrize("timeseries", [False, True])
def test_a_sweep_warns_once_and_has_each_cases_warnings(timeseries):
    with pytest.warns(blowout.BlowoutWarning) as caught:
        out = blowout.sweep({"numerics": {"method": "rk4"}},
                            {"numerics.fixed_step_s": [1e-4, 4e-4], "blowout.onset_s": [1.0, 20.0]},
                            jobs=2, timeseries=timeseries)
    table, runs = out if timeseries else (out, None)
    assert [str(w.message) for w in caught] == [
        "blowout.sweep: 3 of the 4 cases run warned (cases 1, 2, 3); case 1: " + LATE +
        "; each case's warnings are in the table's warnings column"]
    expected = [(), (LATE,), (RK4_WARNING,), (LATE, RK4_WARNING)]
    assert list(table["warnings"]) == [" | ".join(w) for w in expected]
    assert list(table["status"]) == ["ok"] * 4
    if timeseries:
        assert [r.warnings for r in runs] == expected


def test_a_large_sweep_gives_one_warning():
    with pytest.warns(blowout.BlowoutWarning) as caught:
        t = blowout.sweep(None, {"initial.speed_mps": {"from": 20.0, "to": 26.0, "count": 7},
                                 "simulation.t_end_s": [0.2]}, jobs=2)
    assert len(caught) == 1
    assert str(caught[0].message).startswith(
        "blowout.sweep: 7 of the 7 cases run warned (cases 0, 1, 2, 3, 4, ...); case 0: ")
    assert np.all(t["warnings"] != "")
