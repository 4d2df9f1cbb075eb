"""The controller's sampled arithmetic against an independent re-implementation
(reference_controller.py), sample by sample.

At every controller sample t_k = k Ts the reference reads the measured quantities of
the simulator's timeseries row at t_k (r, vx, vy, delta, the loads, the rolling radii,
the wheel speeds, the slips) and the resolved scenario's parameters, and recomputes the
reference yaw rate, the sliding variable, the yaw-moment demand (SMC, PID, LQR with its
gains from the Riccati equation, recomputed as the speed estimate moves), the four
commanded control torques, the applied brake torques (driver + control, limited to
T_max, scaled by the slip limiter, times the ABS factor), the ABS factors (with the
repeated release, the stepped reapply and its low-speed scaling) and the wheel-speed
detector's ratio. No integration is involved: the two must agree to rounding.

The brake actuator's lag is the exception: the actuated torque is a state, and the
applied torque is compared at every row with the exact solution of the lag's equation
under the held commands, to the integration error of a run at tight tolerances (below).

Timing (zero-order hold): the row at t_k carries the command computed from the state at
t_k itself, which is then held over [t_k, t_k+1). This is checked directly (the
comparison against the previous sample's command fails by far) and, with output rows
four times as dense as the samples, by the rows between samples showing the held
command while the driver's torque ramps under it.

Tolerance: the module's arrays are exact doubles (the CSV rounds to 10 digits, too
coarse for this). Allowed: 1e-12 of the column's largest magnitude (at least 1);
measured at most 1.3e-14 of it (the control torques of the steered FL case; the paper
cases 4.5e-16; the LQR cases 8e-15). Mutation tests make one deliberate error on the
reference side each and check that the comparison then fails by a wide margin.
"""
import numpy as np
import pytest

import blowout
from reference_controller import (MUTATIONS, WHEELS, Params, applied, lqr_gains,
                                  reference, speed_estimate, wheel_heading_speed)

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
    # the LQR: the paper's braking case (the speed falls from 27.8 m/s to the stop, so
    # the gains are recomputed along the way), and steered (r_d != 0: the steady lateral
    # velocity in the state, the friction bound)
    "FL-lqr": {"controller.type": "lqr"},
    "RL-steer-lqr": {"controller.type": "lqr", "blowout.wheel": "RL",
                     "driver.steer.points": STEER},
    # the ABS's refinements: released again at every sample above the threshold; and
    # reapplied in steps, scaled down at low speed
    "FL-smc-abs-repeat-wet": {"controller.type": "smc", "controller.abs": True,
                              "controller.abs_release_repeat": True,
                              "road.friction_factor": 0.55},
    "RL-smc-abs-stepped-wet": {"controller.type": "smc", "controller.abs": True,
                               "controller.abs_reapply_step": 0.2,
                               "controller.abs_reapply_speed_mps": 10.0,
                               "road.friction_factor": 0.55, "blowout.wheel": "RL"},
    # the same on the wheels of a car that only brakes hard (no blow-out, no control)
    # and steers 0.02 rad from 1.5 s, so that a wheel's speed along its heading is not vx
    "abs-stepped-steer-wet": {"controller.type": "none", "blowout.wheel": "none",
                              "controller.abs": True, "controller.abs_reapply_step": 0.2,
                              "controller.abs_reapply_speed_mps": 10.0,
                              "road.friction_factor": 0.5, "driver.brake.front_Nm": 1500.0,
                              "driver.brake.rear_Nm": 800.0,
                              "driver.steer.points": [[0.0, 0.0], [1.5, 0.0], [1.6, 0.02]]},
    # the stepped reapply after an FL burst: the wheels reapply below the slip speed
    # floor too, where the ABS recovers u from a slip over v_eps
    "FL-smc-abs-stepped-wet": {"controller.type": "smc", "controller.abs": True,
                               "controller.abs_reapply_step": 0.2,
                               "controller.abs_reapply_speed_mps": 10.0,
                               "road.friction_factor": 0.55},
    # the refined law (all three refinements) on a hard-braking car: releases from a
    # partly reapplied level
    "abs-refined-wet": {"controller.type": "none", "blowout.wheel": "none",
                        "controller.abs": True, "controller.abs_release_repeat": True,
                        "controller.abs_reapply_step": 0.2,
                        "controller.abs_reapply_speed_mps": 10.0,
                        "road.friction_factor": 0.5, "driver.brake.front_Nm": 1500.0,
                        "driver.brake.rear_Nm": 800.0},
    # the LQR on a wet road: its wheels lock, the speed estimate falls below v_eps while
    # the car still slides, and the model's speed stays at v_eps
    "FL-lqr-wet": {"controller.type": "lqr", "road.friction_factor": 0.55},
    # the continuous slip limiter on a wet road (the reproduction's 0.1), with a brake
    # limit low enough that driver + control is clamped where the limiter scales
    "FL-smc-limit-wet": {"controller.type": "smc", "controller.slip_limit": 0.1,
                         "road.friction_factor": 0.55, "vehicle.brake_torque_max_Nm": 750.0},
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
    if p.type == "none":
        return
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
    # the LQR's gains are recomputed as the car slows; in its steered case r_d != 0
    ts, sc, _ = _run("FL-lqr")
    ref = reference(ts, sc)
    speeds = np.unique(ref["lqr_v"][ref["active"] > 0])
    assert len(speeds) > 20 and speeds.max() - speeds.min() > 20.0
    ts, sc, _ = _run("RL-steer-lqr")
    assert (np.abs(reference(ts, sc)["r_ref"]) > 0.05).sum() > 50
    # repeated release: the factor falls to 0.3^2 and below
    ts, sc, _ = _run("FL-smc-abs-repeat-wet")
    ref = reference(ts, sc)
    f = np.concatenate([ref["abs_" + w] for w in WHEELS])
    assert f.min() < 0.3 ** 2 + 1e-12
    # stepped reapply: levels between 0.3 and 1, a release from such a level, steps of
    # the full 0.2 and steps scaled down by the wheel's speed
    for case in ("RL-smc-abs-stepped-wet", "abs-stepped-steer-wet"):
        ts, sc, _ = _run(case)
        ref = reference(ts, sc)
        partial = released_from_partial = full_steps = scaled_steps = 0
        for w in WHEELS:
            f = ref["abs_" + w]
            df = np.diff(f)
            partial += int(np.sum((f > 0.3 + 1e-9) & (f < 1.0 - 1e-9)))
            released_from_partial += int(np.sum((f[1:] == 0.3) & (f[:-1] > 0.3 + 1e-9)
                                                & (f[:-1] < 1.0)))
            rising = df[(df > 0) & (f[1:] < 1.0)]
            full_steps += int(np.sum(np.abs(rising - 0.2) < 1e-12))
            scaled_steps += int(np.sum(rising < 0.2 - 1e-6))
        assert partial > 20 and released_from_partial > 3, case
        assert full_steps > 3 and scaled_steps > 3, case
    # the stepped reapply below the slip speed floor: steps scaled by a u < v_eps
    ts, sc, _ = _run("FL-smc-abs-stepped-wet")
    ref = reference(ts, sc)
    p = Params(sc)
    below_floor = 0
    for w in WHEELS:
        f = ref["abs_" + w]
        for n in np.nonzero((np.diff(f) > 0) & (f[1:] < 1.0))[0] + 1:
            row = {c: ts[c][ref["rows"][n]] for c in ts}
            below_floor += int(0.0 < wheel_heading_speed(p, row, w) < p.v_eps)
    assert below_floor > 3
    # the refined law: a release from a partly reapplied level goes below 0.3
    ref = reference(*_run("abs-refined-wet")[:2])
    deeper = 0
    for w in WHEELS:
        f = ref["abs_" + w]
        deeper += int(np.sum((f[:-1] > 0.3 + 1e-9) & (f[:-1] < 1.0) & (f[1:] < 0.3 - 1e-9)))
    assert deeper > 3
    # the LQR on the wet road: samples where the speed estimate is below v_eps while the
    # car slides faster than 5 m/s, the gains' speed within the 1 m/s hysteresis of v_eps
    ts, sc, _ = _run("FL-lqr-wet")
    ref = reference(ts, sc)
    p = Params(sc)
    floored = 0
    for n, k in enumerate(ref["rows"]):
        row = {c: ts[c][k] for c in ts}
        floored += int(ref["active"][n] > 0 and speed_estimate(p, row) < p.v_eps
                       and row["vx_mps"] > 5.0 and ref["lqr_v"][n] <= p.v_eps + 1.0)
    assert floored > 10
    # the slip limiter scales the torque, and in some samples the clamped one
    ts, sc, _ = _run("FL-smc-limit-wet")
    ref = reference(ts, sc)
    p = Params(sc)
    lim = np.concatenate([ref["limiter_" + w] for w in WHEELS])
    assert np.sum((lim > 0.0) & (lim < 1.0)) > 500 and lim.min() < 0.7
    clamped = 0
    for w in WHEELS:
        total = np.array([p.driver_torque(w, x) for x in ref["t"]]) + ref["Tctrl_" + w]
        clamped += int(np.sum((total > p.Tmax) & (ref["limiter_" + w] < 1.0)))
    assert clamped > 5


def test_the_lqr_gains_are_the_documented_ones():
    # K at 27.8 m/s and Ts = 0.01 s with the default weights, as the docs print them
    _, sc, _ = _run("FL-lqr")
    K = lqr_gains(Params(sc), 27.8)
    assert K == pytest.approx([-320.272, 170355.0, 557191.0], rel=2e-6)


def test_the_slip_limiter_at_every_row():
    """The limiter is continuous (in the derivative, not sampled): between samples too the
    applied torque is clamp(Tdriver(t) + the held command, 0, T_max) scaled by the factor
    at the row's own slip."""
    r = blowout.run(None, {**CASES["FL-smc-limit-wet"], "simulation.output_interval_s": 0.0025})
    ts, sc = r.timeseries, r.scenario
    ref = reference(ts, sc)
    tb = applied(ts, sc, ref)
    assert len(ref["rows"]) < 0.3 * len(ts["t_s"])
    for w in WHEELS:
        col = ts["Tb_" + w + "_Nm"]
        assert np.abs(tb[w] - col).max() < REL_TOL * max(1.0, np.abs(col).max()), w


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
    "lqr_gain_1pct": "FL-lqr",
    "lqr_vy_ss_sign": "RL-steer-lqr",
    "lqr_euler": "FL-lqr",
    "lqr_recompute_late": "FL-lqr",
    "lqr_speed_vx": "FL-lqr",
    "abs_no_repeat": "FL-smc-abs-repeat-wet",
    "abs_step_1pct": "abs-stepped-steer-wet",
    "abs_no_speed_scaling": "RL-smc-abs-stepped-wet",
    "abs_previous_slip": "abs-stepped-steer-wet",
    "limiter_band_1pct": "FL-smc-limit-wet",
    "limiter_control_only": "FL-smc-limit-wet",
    "limiter_previous_slip": "FL-smc-limit-wet",
    "limiter_before_clamp": "FL-smc-limit-wet",
}

# The brake actuator's lag: the actuated control torque is a state, so the applied torque
# is compared at every row (output four times as dense as the samples) with the exact
# solution of dT/dt = (T_cmd - T)/tau under the held commands, at tight integration
# tolerances. Measured: at most 9e-12 of the column's size; allowed 1e-9. With the lag,
# with the LQR, with the slip limiter and with the ABS.
DENSE_TIGHT = {"simulation.output_interval_s": 0.0025, "numerics.rel_tol": 1e-10,
               "numerics.abs_tol": 1e-10}
TAU = "controller.actuator_time_constant_s"
LAG_CASES = {
    "FL-smc-lag": {"controller.type": "smc", TAU: 0.05},
    "RR-lqr-lag": {"controller.type": "lqr", TAU: 0.02, "blowout.wheel": "RR"},
    "FL-smc-lag-limit-wet": {"controller.type": "smc", TAU: 0.03, "controller.slip_limit": 0.1,
                             "road.friction_factor": 0.55},
    "RL-pid-lag-abs-wet": {"controller.type": "pid", TAU: 0.03, "controller.abs": True,
                           "road.friction_factor": 0.55, "blowout.wheel": "RL"},
}
LAG_TOL = 1e-9
LAG_MUTATION_CASES = {
    "lag_tau_1pct": "FL-smc-lag",
    "lag_previous_command": "RR-lqr-lag",
    "lag_none": "FL-smc-lag-limit-wet",
}


def _run_lag(case):
    key = "lag:" + case
    if key not in _RUNS:
        r = blowout.run(None, {**LAG_CASES[case], **DENSE_TIGHT})
        _RUNS[key] = (r.timeseries, r.scenario, r.metrics)
    return _RUNS[key]


def _lag_differences(ts, sc, mutation=None):
    ref = reference(ts, sc, mutation)
    tb = applied(ts, sc, ref, mutation)
    return {w: float(np.abs(tb[w] - ts["Tb_" + w + "_Nm"]).max())
            / max(1.0, float(np.abs(ts["Tb_" + w + "_Nm"]).max())) for w in WHEELS}


@pytest.mark.parametrize("case", LAG_CASES)
def test_the_actuated_torque_follows_the_lag(case):
    ts, sc, _ = _run_lag(case)
    # the sampled arithmetic is unchanged by the lag: exact to rounding
    ref = reference(ts, sc)
    diff = _differences(ts, ref)
    assert max(v for k, v in diff.items() if not k.startswith("Tb_")) < REL_TOL, diff
    # the applied torque follows the exact lag
    lag = _lag_differences(ts, sc)
    assert max(lag.values()) < LAG_TOL, lag
    # and the lag matters: the actuated torque is far from the held command somewhere
    p = Params(sc)
    t = ts["t_s"]
    last = np.searchsorted(ref["t"], t + 1e-9, side="right") - 1
    gap = 0.0
    tb = applied(ts, sc, ref)
    for w in WHEELS:
        act = tb["actuated_" + w]
        gap = max(gap, float(np.abs(act - ref["Tctrl_" + w][last]).max()))
        # actuated and commanded are both measured against the driver's torque under
        # the limits; where nothing limits, Tb - Tdriver is the actuated torque itself
        free = (ts["Tb_" + w + "_Nm"] < p.Tmax) & (ts["Tb_" + w + "_Nm"] > 0)
        if p.slip_limit > 0:
            free &= ts["sx_" + w] < 0.8 * p.slip_limit
        if p.abs:
            free &= ref["abs_" + w][last] == 1.0
        driver = np.array([p.driver_torque(w, x) for x in t])
        np.testing.assert_allclose((ts["Tb_" + w + "_Nm"] - driver)[free], act[free],
                                   rtol=0, atol=LAG_TOL * max(1.0, p.Tmax))
    assert gap > 50.0, gap


def test_every_mutation_has_a_case():
    assert set(MUTATION_CASES) | set(LAG_MUTATION_CASES) == set(MUTATIONS)
    assert not set(MUTATION_CASES) & set(LAG_MUTATION_CASES)


@pytest.mark.parametrize("mutation", MUTATION_CASES)
def test_a_mutated_reference_fails(mutation):
    ts, sc, _ = _run(MUTATION_CASES[mutation])
    diff = _differences(ts, reference(ts, sc, mutation))
    # at least a million times the tolerance
    assert max(diff.values()) > 1e6 * REL_TOL, diff


@pytest.mark.parametrize("mutation", LAG_MUTATION_CASES)
def test_a_mutated_lag_fails(mutation):
    ts, sc, _ = _run_lag(LAG_MUTATION_CASES[mutation])
    diff = _lag_differences(ts, sc, mutation)
    # at least 1e5 times the tolerance
    assert max(diff.values()) > 1e5 * LAG_TOL, diff
