"""The road's geometry and the path-following driver against an independent
re-implementation (reference_driver.py), row by row and sample by sample.

The road: at every row the reference projects the CG (x_m, y_m) on its own centre line
(heading the exact integral of the curvature, position by Gauss-Legendre quadrature),
tracking the projection from the previous row's, and compares s*, e_y and e_psi (wrapped
to (-pi, pi]) with the columns s_m, lateral_offset_m and heading_error_rad; the metrics
that come from them (the lane exit, the largest and the final offset, the final heading
error, spun) are recomputed from its own e_y and e_psi; path_m is compared with the
speed's integral since the onset; road.csv with the centre line, its heading, curvature
and lane edges. The path coordinates are algebraic in the row's state (up to the
projection's Newton iteration and the quadrature of the centre line, both converged to
rounding): measured at most 4e-13 m (s*, e_y; runs up to 330 m along the line, one 24 m
off it) and 2e-15 rad (e_psi); allowed 1e-9 m and 1e-12 rad. path_m is an integral: the
reference integrates the speed by the trapezoidal rule with its end correction (the
speed's derivative from ax, ay), measured within 3.3e-9 m of the column at the tight
tolerances below, 1.2e-7 m with the stability controller (its torques change at every
sample, a kink the end correction does not see); allowed 1e-6 m.

The driver: its command is not a column, so the reference recomputes it at each driver
sample from the row there (preview, target, pure pursuit on the rear axle's direction of
motion with the understeer term, limited to max_angle_rad, the reaction hold from the
onset) and follows it through the arm (the rate-limited first-order lag, from the first
command at t = 0, in closed form between samples), then compares the steer angle with
delta_rad at every row, four rows per sample, at tight tolerances (rel_tol = abs_tol =
1e-10): measured at most 5e-12 rad where the arm's rate limit does not act, 2.1e-9 rad
where it switches on and off within the integrator's steps (the slow arm, the wet spin:
4e-11 at tolerances of 1e-12, so the integration's error); allowed 1e-8 rad. An error in
any step of the command shows through the lag: the mutation tests make one deliberate
error on the reference side each (in the road, the lane, the command and the arm) and
check that the comparison then fails by at least 1e3 times the tolerance (the closest:
1.3e-5 rad, the command held from the sample before the onset) and 1e4 for the road's.
"""
import math
import os

import numpy as np
import pytest

import blowout
from conftest import cli
from reference_driver import (MUTATIONS, DriverParams, commands, lane_exit,
                              path_coordinates, road_of, steer, wrap)

CURVE = "builtin:manoeuvres/curve-400m.toml"
DLC = "builtin:manoeuvres/double-lane-change.toml"
STRAIGHT = "builtin:manoeuvres/straight-path-follower.toml"
DENSE_TIGHT = {"simulation.output_interval_s": 0.0025, "numerics.rel_tol": 1e-10,
               "numerics.abs_tol": 1e-10}
NO_BURST = {"blowout.wheel": "none", "driver.brake.front_Nm": 0.0,
            "driver.brake.rear_Nm": 0.0}
# a winding road at 15 m/s: left and right curves of 33 m radius after clothoids; the road
# turns through more than pi, so theta and psi pass pi and come back
WINDING = {"road.type": "points", "initial.speed_mps": 15.0,
           "road.points": [[20.0, 0.0], [40.0, 0.03], [170.0, 0.03], [200.0, -0.03],
                           [240.0, -0.03], [255.0, 0.0]],
           "driver.model": "path_follower", "blowout.wheel": "RR", "blowout.onset_s": 10.0,
           "driver.reaction_time_s": 0.5, "driver.brake.start_after_onset_s": 2.0,
           "simulation.t_end_s": 20.0}

CASES = {
    # the shipped scenarios
    "curve": (CURVE, {}),
    "double-lane-change": (DLC, {}),
    "straight": (STRAIGHT, {}),
    # without a burst (and without braking: the run goes to t_end)
    "curve-no-burst": (CURVE, {**NO_BURST, "simulation.t_end_s": 12.0}),
    "double-lane-change-no-burst": (DLC, {**NO_BURST, "simulation.t_end_s": 10.0}),
    # short and long reactions, and none; a long one leaves the lane on the curve
    "curve-react-0": (CURVE, {"driver.reaction_time_s": 0.0}),
    "curve-react-1.5": (CURVE, {"driver.reaction_time_s": 1.5}),
    "double-lane-change-react-0.25": (DLC, {"driver.reaction_time_s": 0.25}),
    "straight-react-0": (STRAIGHT, {"driver.reaction_time_s": 0.0}),
    # with the stability controller
    "curve-smc-react-0.5": (CURVE, {"driver.reaction_time_s": 0.5, "controller.type": "smc"}),
    # a right-hand arc without a clothoid, the onset between two driver samples
    "arc-right-step": (CURVE, {"road.radius_m": -400.0, "road.transition_m": 0.0,
                               "road.start_m": 80.0, "blowout.onset_s": 6.005,
                               "driver.reaction_time_s": 0.5}),
    # a wet double lane change: the car spins (e_psi wraps at pi) and slides off the road
    "double-lane-change-wet": (DLC, {"road.friction_factor": 0.55}),
    # a points road that turns through more than pi, with a slow arm whose angle and rate
    # limits both act
    "winding-limits": (None, {**WINDING, "driver.max_angle_rad": 0.07,
                              "driver.rate_limit_radps": 0.06}),
    "winding": (None, WINDING),
}

S_TOL = 1e-9      # m: s*, e_y
PSI_TOL = 1e-12   # rad: e_psi
PATH_TOL = 1e-6   # m: path_m, an integral
DELTA_TOL = 1e-8  # rad: the steer angle, a state

_RUNS = {}


def _run(case):
    if case not in _RUNS:
        scenario, overrides = CASES[case]
        r = blowout.run(scenario, {**overrides, **DENSE_TIGHT})
        ts, sc = r.timeseries, r.scenario
        road = road_of(ts, sc)
        _RUNS[case] = (ts, sc, r.metrics, road, path_coordinates(ts, sc, road=road))
    return _RUNS[case]


def _commands(case, mutation=None):
    key = ("commands", case)
    if mutation is None and key in _RUNS:
        return _RUNS[key]
    ts, sc, _, road, _ = _run(case)
    out = commands(ts, sc, mutation, road=None if mutation else road)
    if mutation is None:
        _RUNS[key] = out
    return out


def _path_reference(ts, sc):
    """The CG's path since the onset (since t = 0 without a burst): the speed integrated
    by the trapezoidal rule with its end correction, h^2/12 (v'(a) - v'(b)), where
    v' = (vx ax + vy ay) / v."""
    t = ts["t_s"]
    v = np.hypot(ts["vx_mps"], ts["vy_mps"])
    dv = (ts["vx_mps"] * ts["ax_mps2"] + ts["vy_mps"] * ts["ay_mps2"]) / v
    h = np.diff(t)
    P = np.concatenate([[0.0], np.cumsum(0.5 * h * (v[1:] + v[:-1])
                                         + h * h / 12.0 * (dv[:-1] - dv[1:]))])
    b = sc["blowout"]
    t0 = b["onset_s"] if b["wheel"] != "none" else 0.0
    i0 = int(np.searchsorted(t, t0 - 1e-12))
    assert abs(t[i0] - t0) < 1e-12  # the onset is a row (else interpolate)
    return np.where(t >= t0 - 1e-12, P - P[i0], 0.0)


def _road_differences(ts, pc):
    return {"s": float(np.abs(pc["s"] - ts["s_m"]).max()),
            "e_y": float(np.abs(pc["e_y"] - ts["lateral_offset_m"]).max()),
            "e_psi": float(np.abs(pc["e_psi"] - ts["heading_error_rad"]).max())}


@pytest.mark.parametrize("case", CASES)
def test_path_coordinates_match_the_reference(case):
    ts, sc, metrics, road, pc = _run(case)
    diff = _road_differences(ts, pc)
    assert diff["s"] < S_TOL and diff["e_y"] < S_TOL and diff["e_psi"] < PSI_TOL, diff
    # the metrics that come from them
    t = ts["t_s"]
    assert metrics["lane_exit_time_s"] == lane_exit(t, pc["e_y"], sc)
    assert metrics["max_lateral_deviation_m"] == pytest.approx(np.abs(pc["e_y"]).max(),
                                                               rel=0, abs=S_TOL)
    assert metrics["lateral_offset_end_m"] == pytest.approx(pc["e_y"][-1], rel=0, abs=S_TOL)
    assert metrics["heading_error_end_rad"] == pytest.approx(pc["e_psi"][-1], rel=0,
                                                             abs=PSI_TOL)
    assert metrics["spun"] == bool(np.any(np.abs(pc["e_psi"]) > math.pi / 2))
    # the path since the onset
    assert np.abs(_path_reference(ts, sc) - ts["path_m"]).max() < PATH_TOL
    # on the straight road the path coordinates are X, Y and psi wrapped, exactly
    if sc["road"]["type"] == "straight":
        assert np.array_equal(ts["s_m"], ts["x_m"])
        assert np.array_equal(ts["lateral_offset_m"], ts["y_m"])
        assert np.array_equal(ts["heading_error_rad"], [wrap(x) for x in ts["psi_rad"]])


@pytest.mark.parametrize("case", CASES)
def test_steer_angle_matches_the_reference(case):
    ts, sc, _, _, _ = _run(case)
    ref = _commands(case)
    err = np.abs(steer(ts, sc, ref) - ts["delta_rad"])
    assert err.max() < DELTA_TOL, (err.max(), ts["t_s"][err.argmax()])
    # the comparison is not empty: four rows a sample, and the driver steers
    assert len(ts["t_s"]) > 3.5 * len(ref["rows"])
    assert np.abs(ts["delta_rad"]).max() > 0.005 or sc["road"]["type"] == "straight"


def _rate_limited(ts, sc, ref):
    """Samples from which the arm starts at its rate limit."""
    q = DriverParams(sc)
    delta = ts["delta_rad"][ref["rows"]]
    return np.abs(ref["cmd"] - delta) > q.rate * q.tau * (1 + 1e-9)


def test_the_cases_reach_what_they_are_for():
    # the hold: from the onset for reaction_time_s (0: none), with the command of the
    # onset's sample, or of the sample before an onset between samples
    for case in CASES:
        ts, sc, _, _, _ = _run(case)
        ref = _commands(case)
        q = DriverParams(sc)
        n_hold = int(ref["held"].sum())
        expected = 0 if q.reaction == 0 or q.t0 == math.inf else round(q.reaction / q.Ts)
        assert n_hold == expected, (case, n_hold, expected)
        if n_hold:
            held = ref["cmd"][ref["held"] > 0]
            assert np.all(held == held[0])
            # the pursuit moves during the hold: the hold matters (but at the angle limit)
            pursuit = ref["pursuit"][ref["held"] > 0]
            assert np.ptp(pursuit) > 1e-4 or np.all(np.abs(pursuit) == q.max_angle), case
    ref = _commands("arc-right-step")
    first = int(np.argmax(ref["held"] > 0))
    assert ref["t"][first] == pytest.approx(6.01) and ref["cmd"][first] == ref["cmd"][first - 1]
    ref = _commands("curve")
    first = int(np.argmax(ref["held"] > 0))
    assert ref["t"][first] == pytest.approx(6.0) and ref["cmd"][first] != ref["cmd"][first - 1]
    # the preview's minimum: the braked cars slow below 5 m/s before they stop
    for case in ("curve", "double-lane-change", "straight"):
        ts, sc, m, _, _ = _run(case)
        ref = _commands(case)
        assert m["stopped"] and np.sum(ref["d"] == 5.0) > 20, case
    # the arm at its rate limit, the command at its angle limit
    ts, sc, _, _, _ = _run("winding-limits")
    ref = _commands("winding-limits")
    assert _rate_limited(ts, sc, ref).sum() > 30
    assert np.sum(np.abs(ref["pursuit"]) == 0.07) > 50
    # (the default arm reaches its rate limit only in the spin)
    ts, sc, _, _, _ = _run("double-lane-change-wet")
    assert _rate_limited(ts, sc, _commands("double-lane-change-wet")).sum() > 30
    # the roads: the winding one turns through more than pi, the wet car spins
    ts, sc, m, road, pc = _run("winding")
    assert max(road.theta(s) for s in pc["s"]) > math.pi + 0.5
    ts, sc, m, road, pc = _run("double-lane-change-wet")
    assert m["spun"]
    unwrapped = ts["psi_rad"] - np.array([road.theta(s) for s in pc["s"]])
    assert np.abs(unwrapped).max() > math.pi + 0.5
    # lane exits: a long reaction on the curve; the burst in the double lane change
    assert _run("curve-react-1.5")[2]["lane_exit_time_s"] is not None
    assert _run("curve")[2]["lane_exit_time_s"] is None
    assert _run("double-lane-change")[2]["lane_exit_time_s"] is not None
    # the right-hand arc's step of curvature: e_y and theta negative
    ts, sc, m, road, pc = _run("arc-right-step")
    assert road.kappa(79.999) == 0.0 and road.kappa(80.0) == -1.0 / 400.0
    assert min(road.theta(s) for s in pc["s"]) < -0.2


def test_the_brakes_start_after_the_onset():
    """driver.brake.start_after_onset_s puts the ramp's start at the onset + that value
    (the shipped curve and double lane change), start_s otherwise (the straight road)."""
    for case in ("curve", "double-lane-change", "straight", "curve-react-0"):
        ts, sc, _, _, _ = _run(case)
        b = sc["driver"]["brake"]
        start = (sc["blowout"]["onset_s"] + b["start_after_onset_s"]
                 if "start_after_onset_s" in b else b["start_s"])
        assert start == {"straight": 1.5}.get(case, sc["blowout"]["onset_s"] + 1.0)
        ramp = np.clip((ts["t_s"] - start) / b["ramp_s"], 0.0, 1.0)
        for w, full in (("fl", b["front_Nm"]), ("rr", b["rear_Nm"])):
            np.testing.assert_allclose(ts["Tb_" + w + "_Nm"], full * ramp, rtol=0, atol=1e-9)


def test_road_csv_is_the_centre_line(tmp_path):
    """road.csv (every metre, 10 digits): the centre line, its heading and curvature and
    the lane's edges, half a lane width either side along the normal."""
    for case in ("double-lane-change", "arc-right-step"):
        scenario, overrides = CASES[case]
        out = tmp_path / case
        args = ["run", "-q", "--out", out]
        if scenario:
            args.append(scenario)
        for k, v in overrides.items():
            args += ["--set", "%s=%s" % (k, v)]
        code, _, err = cli(*args)
        assert code == 0, err
        rows = np.genfromtxt(os.path.join(out, "road.csv"), delimiter=",", names=True)
        ts, sc, _, road, _ = _run(case)
        half = 0.5 * sc["road"]["lane_width_m"]
        assert rows["s_m"][0] <= 0.0 and rows["s_m"][-1] > ts["s_m"].max()
        for r in rows:
            s = r["s_m"]
            x, y = road.point(s)
            th = road.theta(s)
            n = (-math.sin(th), math.cos(th))
            # at a step of curvature (the arc without a clothoid) either side's value
            kappa = road.kappa(s)
            if r["curvature_1pm"] == road.kappa(s - 1e-9):
                kappa = road.kappa(s - 1e-9)
            mine = {"x_m": x, "y_m": y, "heading_rad": th, "curvature_1pm": kappa,
                    "left_x_m": x + half * n[0], "left_y_m": y + half * n[1],
                    "right_x_m": x - half * n[0], "right_y_m": y - half * n[1]}
            for k, v in mine.items():
                assert r[k] == pytest.approx(v, rel=1e-9, abs=1e-9), (case, s, k)


# each mutation of the reference, and a case in which it must show
MUTATION_CASES = {
    "theta_linear_kappa_step": "curve",
    "position_midpoint": "double-lane-change",
    "e_y_sign": "curve",
    "e_psi_unwrapped": "double-lane-change-wet",
    "projection_first_guess": "curve-no-burst",
    "lane_full_width": "curve-react-1.5",
    "preview_no_minimum": "straight",
    "preview_from_cg": "curve-no-burst",
    "pursuit_heading_only": "double-lane-change",
    "no_understeer_term": "curve-no-burst",
    "understeer_sign": "curve-no-burst",
    "l_is_preview": "double-lane-change",
    "no_reaction_hold": "curve",
    "hold_previous_sample": "curve",
    "hold_one_sample_longer": "curve-react-1.5",
    "no_angle_limit": "winding-limits",
    "lag_tau_1pct": "double-lane-change",
    "no_rate_limit": "winding-limits",
    "rate_limit_1pct": "winding-limits",
    "lag_previous_command": "curve",
}
ROAD_MUTATIONS = {"theta_linear_kappa_step", "position_midpoint", "e_y_sign",
                  "e_psi_unwrapped", "projection_first_guess"}
ARM_MUTATIONS = {"lag_tau_1pct", "no_rate_limit", "rate_limit_1pct", "lag_previous_command"}


def test_every_mutation_has_a_case():
    assert set(MUTATION_CASES) == set(MUTATIONS)


@pytest.mark.parametrize("mutation", MUTATION_CASES)
def test_a_mutated_reference_fails(mutation):
    case = MUTATION_CASES[mutation]
    ts, sc, metrics, road, pc = _run(case)
    if mutation in ROAD_MUTATIONS:
        diff = _road_differences(ts, path_coordinates(ts, sc, mutation))
        assert max(diff["s"], diff["e_y"]) / S_TOL > 1e4 or diff["e_psi"] / PSI_TOL > 1e4, diff
        return
    if mutation == "lane_full_width":
        assert lane_exit(ts["t_s"], pc["e_y"], sc, mutation) != metrics["lane_exit_time_s"]
        return
    ref = _commands(case) if mutation in ARM_MUTATIONS else _commands(case, mutation)
    err = np.abs(steer(ts, sc, ref, mutation) - ts["delta_rad"]).max()
    assert err > 1e3 * DELTA_TOL, err
