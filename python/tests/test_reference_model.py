"""The simulator against an independent re-implementation of its equations
(reference_model.py, numpy/scipy, integrated by Radau at rtol 1e-9): the paper's four
open-loop burst cases with the driver braking and no controller, and one harder case
("FL-lock": the driver brakes 2000 / 1000 N m and the burst tyre keeps its friction)
that reaches what the paper cases never do: locked wheels, held in the brake torque's
fade-out band below omega_eps, and the burst tyre's friction limit.

Three checks of increasing strictness:
- the algebra: at every output instant of the simulator's own trajectory, the reference's
  slips, loads, tyre forces, radii, brake torques and CG accelerations, computed from
  the simulator's state, equal the simulator's columns (no integration involved: only
  the load-transfer loops' tolerance of 1e-10 separates them);
- the trajectory at tight tolerance (rel_tol 1e-9): every state at every sample and the
  stop instant agree to about the reference's own integration error;
- the trajectory as the simulator runs by default (rel_tol 2e-5, abs_tol 1e-6 per step):
  agreement to a few times the measured global error of those settings.
The tolerances are a few times the largest difference measured over the five cases
(given next to each); a sensitivity test checks that a 1% change of one parameter on the
reference side alone breaks the tight comparison, so the tolerances are not loose.
The right-hand bursts are also checked to be the mirror images of the left-hand ones.
"""
import numpy as np
import pytest

import blowout
from reference_model import PaperCar, WHEELS, driver_brake, forces, simulate

STATE_COLUMNS = ["x_m", "y_m", "psi_rad", "vx_mps", "vy_mps", "r_radps",
                 "omega_fl_radps", "omega_fr_radps", "omega_rl_radps", "omega_rr_radps"]
OMEGAS = STATE_COLUMNS[6:]

TIGHT = {"numerics.rel_tol": 1e-9, "numerics.abs_tol": 1e-10}


def _case(wheel, **car):
    return ({"blowout.wheel": wheel, "controller.type": "none"},
            PaperCar(burst_wheel=WHEELS.index(wheel), **car))


_LOCK_RATIOS = {"ktx": 0.08, "kty": 0.10, "R": 2.0 / 3.0, "a": 2.0, "mu": 1.0}
# name: (the simulator's overrides, the reference's car)
CASES = {w: _case(w) for w in WHEELS}
CASES["FL-lock"] = (
    {**CASES["FL"][0], "blowout.ratio_friction": 1.0, "driver.brake.front_Nm": 2000.0,
     "driver.brake.rear_Nm": 1000.0},
    PaperCar(burst_wheel=0, ratio=_LOCK_RATIOS, T_front=2000.0, T_rear=1000.0))

# Largest absolute difference allowed per state, and on the stop instant (s).
# Measured maxima over the five cases in the comments (the paper cases' alone in
# brackets where the locking case sets the maximum).
TOL_DEFAULT = {  # the simulator's default error control against the reference
    "x_m": 1e-4,          # 2.1e-5 m, accumulated over 120 m [2.5e-6]
    "y_m": 1e-5,          # 1.6e-6 m
    "psi_rad": 3e-6,      # 6.8e-7 rad [8.5e-8]
    "vx_mps": 1e-4,       # 2.1e-5 m/s (the brake onset's fast wheel transient)
    "vy_mps": 5e-5,       # 8.9e-6 m/s [1.5e-6]
    "r_radps": 2e-5,      # 4.3e-6 rad/s
    "omega": 2e-2,        # 4.5e-3 rad/s on ~92 rad/s, just after the brakes come on
    "stop": 3e-6,         # 7.4e-7 s [4.9e-8]
}
TOL_TIGHT = {  # both at tight tolerance: what is left is mostly the reference's own error
    "x_m": 5e-9,          # 4.2e-10 m
    "y_m": 5e-9,          # 8.9e-10 m
    "psi_rad": 1e-9,      # 6.7e-11 rad
    "vx_mps": 2e-9,       # 1.9e-10 m/s
    "vy_mps": 5e-9,       # 1.1e-9 m/s [1.4e-10]
    "r_radps": 2e-9,      # 2.6e-10 rad/s
    "omega": 1e-6,        # 1.8e-7 rad/s
    "stop": 1e-10,        # 1.1e-11 s [1.0e-12]
}


def _cpp(case, **overrides):
    r = blowout.run(None, {**CASES[case][0], **overrides})
    return r.timeseries, r.metrics


_REF = {}


def _reference(case, car=None):
    """The reference run of a case at the simulator's output instants (cached unless
    another car is given)."""
    if car is None and case in _REF:
        return _REF[case]
    ts, _ = _cpp(case)
    ref = simulate(car or CASES[case][1], ts["t_s"][:-1])
    if car is None:
        _REF[case] = ref
    return ref


def differences(ts, metrics, ref):
    """Largest |simulator - reference| per state over the common output instants, and
    on the stop time."""
    t = ts["t_s"]
    n = min(len(t), len(ref.t)) - 1      # the samples before either side's stop
    np.testing.assert_array_equal(ref.t[:n], t[:n])
    d = {c: float(np.max(np.abs(ts[c][:n] - ref.y[k, :n]))) for k, c in enumerate(STATE_COLUMNS)}
    for k, c in enumerate(STATE_COLUMNS):  # and the final states
        d[c] = max(d[c], abs(ts[c][-1] - ref.y[k, -1]))
    d["omega"] = max(d.pop(c) for c in OMEGAS)
    d["stop"] = abs(metrics["stop_time_s"] - ref.stop_time)
    return d


def exceeded(d, tol):
    return {k: (v, tol[k]) for k, v in d.items() if not v <= tol[k]}


@pytest.mark.parametrize("case", CASES)
def test_slips_loads_forces_equal_the_reference_at_the_simulators_states(case):
    ts, _ = _cpp(case)
    car = CASES[case][1]
    worst = {}
    for k, t in enumerate(ts["t_s"]):
        x = np.array([ts[c][k] for c in STATE_COLUMNS])
        f = forces(car, t, x)
        Tb = driver_brake(car, t)
        for i, w in enumerate(w.lower() for w in WHEELS):
            for name, got, want in [
                    ("sx", ts[f"sx_{w}"][k], f["sx"][i]), ("sy", ts[f"sy_{w}"][k], f["sy"][i]),
                    ("R", ts[f"R_{w}_m"][k], f["R"][i]), ("Fz", ts[f"Fz_{w}_N"][k], f["Fz"][i]),
                    ("Fx", ts[f"Fx_{w}_N"][k], f["Fx"][i]), ("Fy", ts[f"Fy_{w}_N"][k], f["Fy"][i]),
                    ("Tb", ts[f"Tb_{w}_Nm"][k], Tb[i])]:
                worst[name] = max(worst.get(name, 0.0), abs(got - want))
        worst["ax"] = max(worst.get("ax", 0.0), abs(ts["ax_mps2"][k] - f["ax"]))
        worst["ay"] = max(worst.get("ay", 0.0), abs(ts["ay_mps2"][k] - f["ay"]))
    # Measured over the five cases: slips 2.6e-16, radii 5.6e-17, brake torques
    # 1.1e-13 N m (rounding); loads 1.4e-6 N on ~3.6 kN (both sides' load loops stop at
    # a relative 1e-10), tyre forces 1.2e-6 N (they follow the loads where a tyre
    # slides), accelerations 1.1e-10 m/s^2.
    tol = {"sx": 1e-12, "sy": 1e-12, "R": 1e-12, "Tb": 1e-9,
           "Fz": 1e-5, "Fx": 1e-5, "Fy": 1e-5, "ax": 1e-9, "ay": 1e-9}
    assert not exceeded(worst, tol), exceeded(worst, tol)


@pytest.mark.parametrize("case", CASES)
def test_trajectory_at_tight_tolerance_equals_the_reference(case):
    ts, metrics = _cpp(case, **TIGHT)
    ref = _reference(case)
    assert metrics["stopped"] and ref.stopped
    d = differences(ts, metrics, ref)
    assert not exceeded(d, TOL_TIGHT), exceeded(d, TOL_TIGHT)


@pytest.mark.parametrize("case", CASES)
def test_default_run_is_within_its_integration_error_of_the_reference(case):
    ts, metrics = _cpp(case)
    d = differences(ts, metrics, _reference(case))
    assert not exceeded(d, TOL_DEFAULT), exceeded(d, TOL_DEFAULT)


@pytest.mark.parametrize("left,right", [("FL", "FR"), ("RL", "RR")])
def test_right_burst_is_the_mirror_image_of_the_left(left, right):
    # Measured: bit for bit. The tolerance leaves room for a change of rounding only.
    a, ma = _cpp(left)
    b, mb = _cpp(right)
    assert ma["stop_time_s"] == pytest.approx(mb["stop_time_s"], abs=1e-12)
    assert len(a["t_s"]) == len(b["t_s"])
    for c in ["x_m", "vx_mps"]:
        np.testing.assert_allclose(b[c], a[c], rtol=0, atol=1e-9, err_msg=c)
    for c in ["y_m", "psi_rad", "vy_mps", "r_radps"]:
        np.testing.assert_allclose(b[c], -a[c], rtol=0, atol=1e-9, err_msg=c)
    # The wheels swap sides.
    for p, q in [("fl", "fr"), ("rl", "rr")]:
        np.testing.assert_allclose(b[f"omega_{p}_radps"], a[f"omega_{q}_radps"], rtol=0,
                                   atol=1e-9, err_msg=p)
        np.testing.assert_allclose(b[f"omega_{q}_radps"], a[f"omega_{p}_radps"], rtol=0,
                                   atol=1e-9, err_msg=q)


def test_a_one_percent_change_on_one_side_breaks_the_comparison():
    # The tolerances above must not be so loose that a wrong parameter passes: the
    # reference with a 1% larger wheel inertia no longer matches the tight run.
    ts, metrics = _cpp("FL", **TIGHT)
    ref = _reference("FL", PaperCar(burst_wheel=0, Iw=1.01))
    assert exceeded(differences(ts, metrics, ref), TOL_TIGHT)
