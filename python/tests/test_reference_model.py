"""The simulator against an independent re-implementation of its equations
(reference_model.py, numpy/scipy, integrated by Radau at rtol 1e-9): the paper's four
open-loop burst cases with the driver braking and no controller, and one harder case
("FL-lock": the driver brakes 2000 / 1000 N m and the burst tyre keeps its friction)
that reaches what the paper cases never do: locked wheels, held in the brake torque's
fade-out band below omega_eps, and the burst tyre's friction limit.

Beyond the paper configuration, FL and RL bursts with the driver braking and no
controller: "-ext", brush tyres with rolling resistance (burst ratio 30), drag and a
front share of the lateral load transfer other than Lr / L; "-mf", the Magic Formula
tyre on both axles (the RL case spins); "-mf-wet", the same on a wet road; "RL-bmw", a
vehicle preset.

Three checks of increasing strictness:
- the algebra: at every output instant of the simulator's own trajectory, the reference's
  slips, loads, tyre forces, radii, brake torques and CG accelerations, computed from
  the simulator's state, equal the simulator's columns (no integration involved: only
  the load-transfer loops' tolerances separate them, 1e-10 in the simulator and 1e-12
  in the reference);
- the trajectory at tight tolerance (rel_tol 1e-9): every state at every sample and the
  stop instant agree to about both sides' integration error;
- the paper cases' trajectory as the simulator runs by default (rel_tol 2e-5, abs_tol
  1e-6 per step): agreement to a few times the measured global error of those settings.
The tolerances are a few times the largest difference measured (given next to each);
sensitivity tests check that a 1% change of one parameter, or a flipped sign, on the
reference side alone breaks the tight comparison, so the tolerances are not loose.
The right-hand bursts are also checked to be the mirror images of the left-hand ones.
"""
import dataclasses
from pathlib import Path

import numpy as np
import pytest

import blowout
import reference_model
from reference_model import (PaperCar, WHEELS, driver_brake, forces, read_tir, read_tir_text,
                             simulate)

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

# Beyond the paper configuration.
# "-ext": brush tyres with rolling resistance (its own blow-out ratio), drag and a front
# share of the lateral load transfer other than Lr / L.
EXT = {"tyre.front.rolling_resistance": 0.012, "tyre.rear.rolling_resistance": 0.015,
       "blowout.ratio_rolling_resistance": 30.0, "vehicle.drag_area_m2": 0.8,
       "vehicle.air_density_kgpm3": 1.15, "vehicle.roll_stiffness_front_share": 0.65}
EXT_CAR = dict(f_r=(0.012, 0.015), CdA=0.8, rho=1.15, eps_f=0.65)
EXT_RATIOS = {"ktx": 0.08, "kty": 0.10, "R": 2.0 / 3.0, "a": 2.0, "mu": 20.0, "rr": 30.0}
# "-mf": the Magic Formula tyre (the shipped PAC2002 file) on both axles, on its own
# rolling radius and rolling resistance (the file's UNLOADED_RADIUS and QSY1); the RL case
# sets a front radius and a rear rolling resistance, which win over the file's.
TIR = Path(__file__).resolve().parents[2] / "data" / "tyres" / "pac2002_commonroad.tir"
MF_TYRE = read_tir(TIR)
MF = {f"tyre.{axle}.{key}": value for axle in ("front", "rear")
      for key, value in (("model", "magic_formula"), ("tir_file", f"builtin:{TIR.name}"))}
MF_OWN = {"tyre.front.rolling_radius_m": 0.33, "tyre.rear.rolling_resistance": 0.02}
# "-mf-wet": the Magic Formula on a wet road (friction factor 0.55), the burst tyre
# keeping its friction and its rolling resistance rising 30-fold.
WET = {**MF, "road.friction_factor": 0.55, "blowout.ratio_friction": 1.0,
       "blowout.ratio_rolling_resistance": 30.0}
WET_RATIOS = {"ktx": 0.08, "kty": 0.10, "R": 2.0 / 3.0, "a": 2.0, "mu": 1.0, "rr": 30.0}
for w in ("FL", "RL"):
    k = WHEELS.index(w)
    CASES[f"{w}-ext"] = ({**CASES[w][0], **EXT},
                         PaperCar(burst_wheel=k, ratio=EXT_RATIOS, **EXT_CAR))
    CASES[f"{w}-mf"] = ({**CASES[w][0], **MF}, PaperCar(burst_wheel=k, tyre=(MF_TYRE, MF_TYRE)))
    CASES[f"{w}-mf-wet"] = ({**CASES[w][0], **WET},
                            PaperCar(burst_wheel=k, tyre=(MF_TYRE, MF_TYRE), ratio=WET_RATIOS,
                                     friction_factor=0.55))
# The rear burst with the Magic Formula and the paper's x20 friction spins the car: the
# burst tyre's shifts PVY1, RVY1 scale with its friction and push the rear sideways. Up
# to 2.5 s (the car turned by 0.9 rad, its yaw rate 2 rad/s): the reference is slow in
# the spin.
CASES["RL-mf"] = ({**CASES["RL-mf"][0], **MF_OWN, "simulation.t_end_s": 2.5},
                  PaperCar(burst_wheel=2, tyre=(MF_TYRE, MF_TYRE), R_axle=(0.33, None),
                           f_r=(None, 0.02), t_end=2.5))
# "RL-bmw": a preset, CommonRoad's BMW 320i (their parameters_vehicle2.yaml, v3.0.2) with
# the shipped PAC2002 tyre on both axles, and the burst tyre keeping its friction; the
# driver's torques given (the preset splits them by its own brake share).
CASES["RL-bmw"] = (
    {**CASES["RL"][0], "vehicle.preset": "bmw_320i", "blowout.ratio_friction": 1.0,
     "driver.brake.front_Nm": 700.0, "driver.brake.rear_Nm": 350.0},
    PaperCar(burst_wheel=2, m=1093.2952334674046, Iz=1791.5995300122856, Lf=1.1561957064,
             Lr=1.4227170936, Tf=1.38684, Tr=1.36398, h=0.5748689544000001, Iw=1.7,
             tyre=(MF_TYRE, MF_TYRE), ratio={**WET_RATIOS, "rr": 1.0}))
PAPER_CASES = ["FL", "FR", "RL", "RR", "FL-lock"]
EXT_CASES = [c for c in CASES if c not in PAPER_CASES]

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
TOL_TIGHT_EXT = {  # the same for the cases beyond the paper; measured maxima over the seven
    "x_m": 2e-8,          # 4.4e-9 m (RL-mf, in the spin; FL-ext 4.0e-9 over 94 m)
    "y_m": 1.5e-8,        # 3.7e-9 m (RL-mf-wet, at 5.9 m of lateral deviation)
    "psi_rad": 5e-10,     # 1.3e-10 rad (RL-mf)
    "vx_mps": 1e-8,       # 2.1e-9 m/s (RL-mf)
    "vy_mps": 1.5e-8,     # 4.3e-9 m/s (RL-mf; the others 3.3e-10)
    "r_radps": 1.5e-9,    # 3.9e-10 rad/s (RL-mf)
    "omega": 1e-6,        # 2.2e-7 rad/s (FL-ext, RL-ext)
    "stop": 1e-10,        # 2.7e-11 s (RL-ext)
}
# Both sides' integration error: the reference at rtol 1e-10 moves by as much (FL-ext:
# x 3.9e-9 m; RL-mf: vy 3.4e-9 m/s) and the simulator's run then agrees with it to 2.7e-9 m
# in Y (RL-mf-wet: 5e-10 of 5.9 m, the simulator's rel_tol of 1e-9).


def _tight_tol(case):
    return TOL_TIGHT if case in PAPER_CASES else TOL_TIGHT_EXT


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
    # Measured over the five paper cases: slips 2.6e-16, radii 5.6e-17, brake torques
    # 1.1e-13 N m (rounding); loads 1.4e-6 N on ~3.6 kN (the simulator's load loop stops
    # at a relative 1e-10, the reference's at 1e-12), tyre forces 1.2e-6 N (they follow
    # the loads where a tyre slides), accelerations 1.1e-10 m/s^2. Beyond the paper the
    # same, but with the Magic Formula the forces follow the loads at any slip (they are
    # nearly proportional to them): accelerations up to 7.3e-10 m/s^2 (RL-mf, in the
    # spin), slips 2.2e-16, loads 1.5e-6 N, forces 1.2e-6 N; with drag and rolling
    # resistance (brush) 3.4e-11 m/s^2.
    tol = {"sx": 1e-12, "sy": 1e-12, "R": 1e-12, "Tb": 1e-9,
           "Fz": 1e-5, "Fx": 1e-5, "Fy": 1e-5, "ax": 1e-9, "ay": 1e-9}
    if car.tyre != (None, None):
        tol.update(ax=3e-9, ay=3e-9)
    assert not exceeded(worst, tol), exceeded(worst, tol)


@pytest.mark.parametrize("case", CASES)
def test_trajectory_at_tight_tolerance_equals_the_reference(case):
    ts, metrics = _cpp(case, **TIGHT)
    ref = _reference(case)
    # Every case stops but RL-mf, which ends in its spin.
    assert metrics["stopped"] == ref.stopped == (case != "RL-mf")
    d = differences(ts, metrics, ref)
    assert not exceeded(d, _tight_tol(case)), exceeded(d, _tight_tol(case))


@pytest.mark.parametrize("case", PAPER_CASES)
def test_default_run_is_within_its_integration_error_of_the_reference(case):
    ts, metrics = _cpp(case)
    d = differences(ts, metrics, _reference(case))
    assert not exceeded(d, TOL_DEFAULT), exceeded(d, TOL_DEFAULT)


@pytest.mark.parametrize("left,right,extra", [
    ("FL", "FR", {}), ("RL", "RR", {}), ("FL", "FR", MF), ("RL", "RR", WET)])
def test_right_burst_is_the_mirror_image_of_the_left(left, right, extra):
    # Measured: bit for bit, the Magic Formula too (one .tir for all four tyres: the
    # right ones are its mirror image). The tolerance leaves room for a change of
    # rounding only.
    a, ma = _cpp(left, **extra)
    b, mb = _cpp(right, **extra)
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


def test_magic_formula_car_without_a_burst_runs_straight():
    # The file's shifts (PHY1, PVY1, RHX1, ...) push a tyre sideways at zero slip; its
    # mirror image on the other side cancels them, so the car runs straight.
    ts, _ = _cpp("FL-mf", **{"blowout.wheel": "none"})
    for c in ["y_m", "psi_rad", "vy_mps", "r_radps"]:
        assert np.max(np.abs(ts[c])) <= 1e-12, c


def _with_tyre(**coefficients):
    return {**MF_TYRE, **coefficients}


# A 1% change of one parameter, or a flipped sign, on the reference side only: each
# must break the tight comparison. To keep it quick, over the first 2 s of the case (the
# blow-out's and the brakes' ramps and 0.3 s of braking): the reference changed and run
# to 2 s against the samples before 2 s of the simulator's tight run, which the
# unchanged reference matches to TOL_TIGHT_EXT.
SHORT_END = 2.0


def prefix_differences(ts, ref):
    """Largest |simulator - reference| per state over the samples before SHORT_END."""
    n = int(np.searchsorted(ts["t_s"], SHORT_END))
    np.testing.assert_array_equal(ref.t[:n], ts["t_s"][:n])
    d = {c: float(np.max(np.abs(ts[c][:n] - ref.y[k, :n])))
         for k, c in enumerate(STATE_COLUMNS)}
    d["omega"] = max(d.pop(c) for c in OMEGAS)
    return d


MUTATIONS = {
    "rolling resistance, front": ("FL-ext", dict(f_r=(0.012 * 1.01, 0.015))),
    "rolling resistance, burst ratio": ("RL-ext", dict(ratio={**EXT_RATIOS, "rr": 30.3})),
    "rolling resistance, sign": ("RL-ext", dict(f_r=(-0.012, -0.015))),
    "drag area": ("FL-ext", dict(CdA=0.808)),
    "drag, sign": ("FL-ext", dict(CdA=-0.8)),
    "roll stiffness front share": ("RL-ext", dict(eps_f=0.65 * 1.01)),
    "MF rolling resistance QSY1": ("FL-mf", dict(tyre=(_with_tyre(QSY1=0.0101),) * 2)),
    "MF burst LKY ratio": ("FL-mf", dict(ratio={**PaperCar().ratio, "kty": 0.101})),
    "MF mirrored side": ("FL-mf", dict(tyre=(_with_tyre(TYRESIDE="RIGHT"),) * 2)),
    "MF shift PVY1, sign": ("RL-mf", dict(tyre=(_with_tyre(PVY1=-0.037318),) * 2)),
    "MF set rolling radius": ("RL-mf", dict(R_axle=(0.33 * 1.01, None))),
    "road friction factor": ("FL-mf-wet", dict(friction_factor=0.55 * 1.01)),
    "preset CG height": ("RL-bmw", dict(h=0.5748689544000001 * 1.01)),
    "MF burst rolling resistance ratio": ("RL-mf-wet", dict(ratio={**WET_RATIOS, "rr": 30.3})),
}


@pytest.mark.parametrize("mutation", MUTATIONS)
def test_a_one_percent_change_or_a_sign_beyond_the_paper_breaks_the_comparison(mutation):
    case, change = MUTATIONS[mutation]
    ts, _ = _cpp(case, **TIGHT)
    assert not exceeded(prefix_differences(ts, _reference(case)), TOL_TIGHT_EXT)
    car = dataclasses.replace(CASES[case][1], t_end=SHORT_END, **change)
    changed = simulate(car, ts["t_s"][ts["t_s"] < SHORT_END])
    assert exceeded(prefix_differences(ts, changed), TOL_TIGHT_EXT)


def test_the_references_magic_formula_equals_the_tools_one_with_every_coefficient_set():
    # The shipped tyre has no load dependence (its *2, *3 coefficients are 0) and every
    # scaling factor 1; tools/mf_reference.py's set (another evaluation of the same
    # formulas, which tests/test_magic_formula.cpp holds the C++ to) has them all.
    import importlib.util
    path = Path(__file__).resolve().parents[2] / "tools" / "mf_reference.py"
    spec = importlib.util.spec_from_file_location("mf_reference", path)
    other = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(other)
    tir = "\n".join(f"{k} = {v!r}" for k, v in other.C.items())
    P = read_tir_text(tir)
    worst = 0.0
    for Fz in (0.0, 1500.0, 4200.0, 7500.0):
        for sx in (-0.3, -0.02, 0.0, 0.004, 0.08, 0.6):
            for sy in (-0.25, -0.01, 0.0, 0.03, 0.4):
                for left in (True, False):
                    got = reference_model.mf_tyre(P, Fz, sx, sy, left)
                    want = other.ours(Fz, sx, sy, mirrored=not left)
                    worst = max(worst, *(abs(g - w) for g, w in zip(got, want)))
    # Measured: 0 (the same operations in the same order).
    assert worst <= 1e-9
