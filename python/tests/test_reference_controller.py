"""The controller's sampled arithmetic against an independent re-implementation
(reference_controller.py), sample by sample.

At every controller sample t_k = k Ts the reference reads the measured quantities of
the simulator's timeseries row at t_k (r, vx, vy, delta, the loads, the rolling radii,
the wheel speeds, the slips) and the resolved scenario's parameters, and recomputes the
reference yaw rate, the sliding variable, the yaw-moment demand, the four commanded
control torques, the applied brake torques (driver + control, limited to T_max, times
the ABS factor), the ABS factors and the wheel-speed detector's ratio. No integration is
involved: the two must agree to rounding.

Timing (zero-order hold): the row at t_k carries the command computed from the state at
t_k itself, which is then held over [t_k, t_k+1). This is checked directly (the
comparison against the previous sample's command fails by far) and, with output rows
four times as dense as the samples, by the rows between samples showing the held
command while the driver's torque ramps under it.

Tolerance: the module's arrays are exact doubles (the CSV rounds to 10 digits, too
coarse for this). Allowed: 1e-12 of the column's largest magnitude (at least 1);
measured at most 1.3e-14 of it (the control torques of the steered FL case; the paper
cases 4.5e-16). Mutation tests make one deliberate error on the reference side each and
check that the comparison then fails by a wide margin.
"""
import numpy as np
import pytest

import blowout
from reference_controller import MUTATIONS, WHEELS, Params, reference

# Steer: left 0.05 rad from 1.2 to 1.6 s, held, then over to -0.05 rad and back to 0.
# At 100 km/h the linear bicycle model's yaw rate for 0.05 rad exceeds the friction
# bound 0.85 mu0 g / v, so the bound is active for part of the run.
STEER = [[0.0, 0.0], [1.2, 0.0], [1.6, 0.05], [2.5, 0.05], [3.0, -0.05], [4.0, -0.05],
         [4.5, 0.0]]
NO_BRAKE = {"driver.brake.front_Nm": 0.0, "driver.brake.rear_Nm": 0.0,
            "simulation.t_end_s": 6.0}

CASES = {
    # the paper's cases (straight, driver braking): r_d = 0
    "FL-smc": {"controller.type": "smc"},
    "RL-smc": {"controller.type": "smc", "blowout.wheel": "RL"},
    "FL-smc-int": {"controller.type": "smc", "controller.lambda": 2.0},
    "RL-smc-int": {"controller.type": "smc", "controller.lambda": 2.0, "blowout.wheel": "RL"},
    "FL-pid": {"controller.type": "pid"},
    "RL-pid": {"controller.type": "pid", "blowout.wheel": "RL"},
    # steered: the reference yaw rate, its backward difference, the friction bound, cos(delta)
    "FL-steer-smc": {"controller.type": "smc", "driver.steer.points": STEER, **NO_BRAKE},
    "RL-steer-both-int": {"controller.type": "smc", "controller.lambda": 2.0,
                          "controller.allocation": "both_sides", "blowout.wheel": "RL",
                          "driver.steer.points": STEER},
    "RL-steer-pid-kd": {"controller.type": "pid", "controller.pid_kd_Nms2": 2000.0,
                        "blowout.wheel": "RL", "driver.steer.points": STEER},
    # a gain large enough that driver + control exceeds the brake limit
    "FL-smc-k40": {"controller.type": "smc", "controller.gain_k": 40.0},
    # the wheel-speed detector (right-hand burst: the left side brakes), control 30 ms
    # after it fires
    "RR-smc-detect": {"controller.type": "smc", "controller.detection": "wheel_speed",
                      "controller.detect_delay_s": 0.03, "blowout.wheel": "RR"},
    # the two-threshold ABS on a wet road, where it releases
    "FL-smc-abs-wet": {"controller.type": "smc", "controller.abs": True,
                       "road.friction_factor": 0.55},
}

# reference output -> simulator column
QUANTITIES = ([("r_ref", "r_ref_radps"), ("s", "s_smc_radps"), ("dM", "dM_Nm")]
              + [("Tctrl_" + w, "Tctrl_" + w + "_Nm") for w in WHEELS]
              + [("Tb_" + w, "Tb_" + w + "_Nm") for w in WHEELS]
              + [("abs_" + w, "abs_factor_" + w) for w in WHEELS]
              + [("q_max", "detect_q_max"), ("detected", "detected")])
REL_TOL = 1e-12

_RUNS = {}


def _run(case):
    if case not in _RUNS:
        r = blowout.run(None, CASES[case])
        _RUNS[case] = (r.timeseries, r.scenario, r.metrics)
    return _RUNS[case]


def _differences(ts, ref, shift=0):
    """Largest |reference - simulator| per quantity, relative to max(1, column's size).
    shift = 1 compares the command computed at t_k with the simulator's row at t_k+1."""
    rows = ref["rows"]
    out = {}
    for name, col in QUANTITIES:
        sim = ts[col][rows]
        mine = ref[name]
        if shift:
            sim, mine = sim[shift:], mine[:-shift]
        scale = max(1.0, float(np.abs(ts[col]).max()))
        out[name] = float(np.abs(mine - sim).max()) / scale
    return out


def test_output_rows_are_the_controller_samples():
    ts, sc, _ = _run("FL-smc")
    Ts = sc["controller"]["sample_time_s"]
    assert sc["simulation"]["output_interval_s"] == Ts == 0.01
    t = ts["t_s"]
    k = np.arange(len(t) - 1)
    # every row but the last (the stop instant) is a sample
    np.testing.assert_allclose(t[:-1], k * Ts, rtol=0, atol=1e-12)
    assert t[-1] - t[-2] < Ts


@pytest.mark.parametrize("case", CASES)
def test_controller_matches_the_reference(case):
    ts, sc, metrics = _run(case)
    ref = reference(ts, sc)
    diff = _differences(ts, ref)
    assert max(diff.values()) < REL_TOL, diff
    # the comparison is not empty: the controller acts, on the side the allocation allows
    p = Params(sc)
    assert ref["active"].sum() > 100
    assert max(ref["Tctrl_" + w].max() for w in WHEELS) > 50.0
    if p.allocation == "opposite_side":
        burst = metrics["detected_wheel"].lower()
        side = ["fl", "rl"] if burst in ("fl", "rl") else ["fr", "rr"]
        assert all(ref["Tctrl_" + w].max() == 0.0 for w in side)


def test_the_cases_reach_what_they_are_for():
    """Each special case exercises the branch it is there for."""
    ts, sc, _ = _run("FL-steer-smc")
    ref = reference(ts, sc)
    p = Params(sc)
    v = np.maximum(ts["vx_mps"][ref["rows"]], p.v_eps)
    bound = 0.85 * p.mu0 * p.g / v
    clamped = np.abs(ref["r_ref"]) >= bound * (1 - 1e-12)
    assert clamped.sum() > 50 and (np.abs(ref["r_ref"]) > 0.05)[~clamped].sum() > 20
    ts, sc, _ = _run("RL-steer-both-int")
    ref = reference(ts, sc)
    assert all(ref["Tctrl_" + w].max() > 50.0 for w in WHEELS)  # both sides braked
    ts, sc, _ = _run("FL-smc-k40")
    assert ts["Tb_fr_Nm"].max() == Params(sc).Tmax < ts["Tctrl_fr_Nm"].max()
    ts, sc, m = _run("RR-smc-detect")
    ref = reference(ts, sc)
    first = ref["t"][np.argmax(ref["detected"] > 0)]
    assert m["detected_wheel"] == "RR" and first == pytest.approx(m["detection_time_s"])
    assert first > sc["blowout"]["onset_s"] + 0.05  # found from the wheel speeds, later
    first_active = ref["t"][np.argmax(ref["active"] > 0)]
    assert first_active == pytest.approx(first + 0.03)
    assert np.all(ts["Tctrl_fl_Nm"][ts["t_s"] < first_active - 1e-9] == 0.0)
    ts, sc, _ = _run("FL-smc-abs-wet")
    ref = reference(ts, sc)
    assert min(ref["abs_" + w].min() for w in WHEELS) < 1.0


def test_the_command_is_from_the_same_sample_and_held_between_samples():
    # the command set at t_k shown at t_k+1 instead: far off
    for case in ("FL-smc", "RL-pid"):
        ts, sc, _ = _run(case)
        diff = _differences(ts, reference(ts, sc), shift=1)
        assert diff["dM"] > 1e-3 and diff["Tctrl_fr"] > 1e-3, diff
    # rows four times as dense as the samples: between samples the command is held,
    # and the applied torque is the ramping driver torque plus the held command
    r = blowout.run(None, {**CASES["FL-smc"], "simulation.output_interval_s": 0.0025})
    ts, sc = r.timeseries, r.scenario
    ref = reference(ts, sc)
    p = Params(sc)
    t = ts["t_s"]
    assert len(ref["rows"]) < 0.3 * len(t)
    last = np.searchsorted(ref["t"], t + 1e-9, side="right") - 1  # the sample at or before t
    between = 0
    for w in WHEELS:
        held = ref["Tctrl_" + w][last]
        np.testing.assert_allclose(ts["Tctrl_" + w + "_Nm"], held, rtol=0, atol=1e-10)
        driver = np.array([p.driver_torque(w, x) for x in t])
        applied = np.clip(driver + held, 0.0, p.Tmax)
        np.testing.assert_allclose(ts["Tb_" + w + "_Nm"], applied, rtol=0, atol=1e-10)
        between += int(np.sum((held > 0) & (np.abs(t - ref["t"][last]) > 1e-9)))
    assert between > 1000
    # the driver's ramp (1.5 to 1.7 s) moves the applied torque between samples
    ramp = (t > 1.5) & (t < 1.7)
    assert np.ptp(np.diff(ts["Tb_fl_Nm"][ramp])) < 1e-9 < np.diff(ts["Tb_fl_Nm"][ramp]).min()


# each mutation of the reference, and a case in which it must show
MUTATION_CASES = {
    "understeer_sign": "FL-steer-smc",
    "no_friction_bound": "FL-steer-smc",
    "no_rd_dot": "FL-steer-smc",
    "mhat_sign": "FL-smc",
    "boundary_layer_x2": "FL-smc",
    "wrong_side": "RL-smc",
    "weights_swapped": "RL-smc",
    "no_cos_delta": "FL-steer-smc",
    "nominal_radius": "RL-steer-both-int",  # the burst wheel braked: its radius has shrunk
    "E_excludes_current": "FL-pid",
    "abs_no_hysteresis": "FL-smc-abs-wet",
    "detector_no_yaw_term": "RR-smc-detect",
}


def test_every_mutation_has_a_case():
    assert set(MUTATION_CASES) == set(MUTATIONS)


@pytest.mark.parametrize("mutation", MUTATION_CASES)
def test_a_mutated_reference_fails(mutation):
    ts, sc, _ = _run(MUTATION_CASES[mutation])
    diff = _differences(ts, reference(ts, sc, mutation))
    # at least a million times the tolerance
    assert max(diff.values()) > 1e6 * REL_TOL, diff
