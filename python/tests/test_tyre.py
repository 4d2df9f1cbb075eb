"""blowout.tyre(): one wheel's steady-state tyre forces, the command's `blowout tyre`."""
import csv
import fractions

import numpy as np
import pytest

import blowout
from conftest import cli, cli_error

MF = {"tyre.front.model": "magic_formula", "tyre.front.tir_file": "builtin:pac2002_commonroad.tir",
      "tyre.rear.model": "magic_formula", "tyre.rear.tir_file": "builtin:pac2002_commonroad.tir"}


def _points():
    # Loads around a wheel's, braking and driving slips, both slip-angle signs, a burst.
    fz = np.array([0.0, 1500.0, 4000.0, 4000.0, 6000.0, 4000.0, 3000.0, 4000.0])
    sx = np.array([0.1, -0.05, 0.0, 0.3, 0.02, -0.2, 1.0, 0.05])
    sy = np.array([0.0, 0.02, 0.05, -0.1, 0.3, 0.0, -0.02, 0.1])
    progress = np.array([0.0, 0.0, 0.3, 1.0, 0.5, 1.0, 0.0, 0.8])
    return fz, sx, sy, progress


def _command(tmp_path, wheel, fz, sx, sy, progress, sets):
    points = tmp_path / "points.csv"
    with open(points, "w") as f:
        f.write("Fz_N,sx,sy" + (",progress" if progress is not None else "") + "\n")
        for i in range(len(fz)):
            row = [fz[i], sx[i], sy[i]] + ([progress[i]] if progress is not None else [])
            f.write(",".join(repr(float(v)) for v in row) + "\n")
    out = tmp_path / "forces.csv"
    args = ["tyre", "--wheel", wheel, "--points", points, "--out", out]
    for k, v in sets.items():
        args += ["--set", "%s=%s" % (k, v)]
    code, _, err = cli(*args)
    assert code == 0, err
    with open(out) as f:
        rows = list(csv.DictReader(f))
    return (np.array([float(r["Fx_N"]) for r in rows]),
            np.array([float(r["Fy_N"]) for r in rows]))


@pytest.mark.parametrize("sets", [{}, MF], ids=["brush", "magic_formula"])
@pytest.mark.parametrize("wheel", ["FL", "FR", "RL", "RR"])
@pytest.mark.parametrize("burst", [False, True], ids=["nominal", "burst"])
def test_the_forces_are_the_commands_to_the_bit(tmp_path, sets, wheel, burst):
    fz, sx, sy, progress = _points()
    p = progress if burst else None
    fx, fy = blowout.tyre(None, sets, wheel=wheel, Fz_N=fz, sx=sx, sy=sy, progress=p)
    want_x, want_y = _command(tmp_path, wheel, fz, sx, sy, p, sets)
    assert np.array_equal(fx, want_x) and np.array_equal(fy, want_y)
    assert fx[0] == 0.0 and fy[0] == 0.0  # no load, no force
    assert fx[3] < 0.0  # braking slip: a force backwards
    if burst:
        nominal_x, _ = blowout.tyre(None, sets, wheel=wheel, Fz_N=fz, sx=sx, sy=sy)
        assert not np.array_equal(fx, nominal_x)  # the burst tyre differs


def test_a_right_wheel_is_the_mirror_of_its_left_one():
    fz, sx, sy, progress = _points()
    for sets in ({}, MF):
        for left, right in (("FL", "FR"), ("RL", "RR")):
            lx, ly = blowout.tyre(None, sets, wheel=left, Fz_N=fz, sx=sx, sy=sy, progress=progress)
            rx, ry = blowout.tyre(None, sets, wheel=right, Fz_N=fz, sx=sx, sy=-sy,
                                  progress=progress)
            assert np.array_equal(lx, rx) and np.array_equal(ly, -ry)


def test_the_arrays_broadcast_and_keep_their_shape():
    fz = np.array([[2000.0], [4000.0]])  # 2 x 1
    sx = np.linspace(-0.1, 0.1, 3)       # 3
    fx, fy = blowout.tyre(wheel="FL", Fz_N=fz, sx=sx, sy=0.0)
    assert fx.shape == fy.shape == (2, 3)
    for i in range(2):
        for j in range(3):
            one_x, one_y = blowout.tyre(wheel="FL", Fz_N=fz[i, 0], sx=sx[j], sy=0.0)
            assert one_x.shape == () and fx[i, j] == one_x and fy[i, j] == one_y
    # The brush tyre is odd in its slips and, unsaturated, proportional to its load.
    assert np.array_equal(fx[:, 0], -fx[:, 2]) and fx[0, 1] == 0.0


def test_bad_points_are_refused_as_the_command_refuses_them(tmp_path):
    # The command's message for the same value, after its file, line and column.
    points = tmp_path / "p.csv"
    for arg, value in (("Fz_N", -1.0), ("sx", 2e6), ("sy", np.inf), ("progress", 1.5)):
        values = {"Fz_N": 4000.0, "sx": 0.0, "sy": 0.0, "progress": 0.5}
        values[arg] = value
        with open(points, "w") as f:
            f.write("Fz_N,sx,sy,progress\n%s\n" % ",".join(str(values[k]) for k in
                                                          ("Fz_N", "sx", "sy", "progress")))
        msg = cli_error("tyre", "--wheel", "FL", "--points", points, "--out", tmp_path / "o.csv")
        why = msg.split("): ", 1)[1]
        kw = {"Fz_N": 4000.0, "sx": 0.0, "sy": 0.0, "progress": 0.5}
        kw[arg] = [kw[arg], value]  # the second point is the bad one
        with pytest.raises(blowout.ScenarioError) as e:
            blowout.tyre(wheel="FL", **kw)
        assert str(e.value) == "tyre: %s[1]: %s" % (arg, why), msg
    with pytest.raises(blowout.ScenarioError,
                       match=r"^tyre: wheel=: unknown wheel 'fl'; allowed: FL, FR, RL, RR$"):
        blowout.tyre(wheel="fl", Fz_N=1.0, sx=0.0, sy=0.0)
    with pytest.raises(blowout.ScenarioError, match=r"^tyre: Fz_N, sx, sy: shape mismatch"):
        blowout.tyre(wheel="FL", Fz_N=[1.0, 2.0, 3.0], sx=[0.0, 1.0], sy=0.0)
    # Numbers only, each other value at its index in the broadcast arrays: float() would
    # make NaN of None ("must be a finite number, got nan"), 1 of True, a number of "4000"
    # or of a date, and raise OverflowError of an integer beyond the doubles.
    for kw, message in (
            (dict(sx="abc"), "sx[0]: expected a number, got 'abc' (str)"),
            (dict(Fz_N=None), "Fz_N[0]: expected a number, got None (NoneType)"),
            (dict(Fz_N=[4000.0, None]), "Fz_N[1]: expected a number, got None (NoneType)"),
            (dict(sx=[[0.0], [None]], sy=[0.0, 0.1]),
             "sx[2]: expected a number, got None (NoneType)"),
            (dict(Fz_N="4000"), "Fz_N[0]: expected a number, got '4000' (str)"),
            (dict(Fz_N=True), "Fz_N[0]: expected a number, got True (bool)"),
            # In a list, each element as given: numpy's conversion would make 1.0 of this
            # True, and strings of all of [4000, "x"].
            (dict(Fz_N=[4000.0, True]), "Fz_N[1]: expected a number, got True (bool)"),
            (dict(sx=(0.1, False)), "sx[1]: expected a number, got False (bool)"),
            (dict(Fz_N=[4000, "x"]), "Fz_N[1]: expected a number, got 'x' (str)"),
            (dict(Fz_N=[4000.0, 2**2000]), "Fz_N[1]: expected a number, got a value of type int "
                                           "that float() refuses (int too large to convert to "
                                           "float)"),
            (dict(sx=np.array([0.0, 0.1]), sy=np.array([False, True])),
             "sy[0]: expected a number, got False (bool)"),
            (dict(Fz_N=np.array(["2020-01-01"], dtype="datetime64[D]")),
             "Fz_N[0]: expected a number, got datetime.date(2020, 1, 1) (date)"),
            (dict(sy=0.1j), "sy[0]: expected a number, got 0.1j (complex)"),
            (dict(progress=[0.5, None]), "progress[1]: expected a number, got None (NoneType)"),
            (dict(Fz_N=2**2000), "Fz_N[0]: expected a number, got a value of type int that "
                                 "float() refuses (int too large to convert to float)")):
        args = dict(dict(Fz_N=4000.0, sx=0.0, sy=0.0), **kw)
        with pytest.raises(blowout.ScenarioError) as e:
            blowout.tyre(wheel="FL", **args)
        assert str(e.value) == "tyre: " + message
    # Other numbers are their floats: ints, numpy scalars, Fractions, an object array of them.
    ref = blowout.tyre(wheel="FL", Fz_N=4000.0, sx=[0.1, 0.0], sy=0.0)
    for fz, sx in ((4000, [fractions.Fraction(1, 10), 0]), ([4000], [0.1, 0]), ([4000], (0.1, 0)),
                   (np.float32(4000.0), np.array([0.1, 0], dtype=object))):
        got = blowout.tyre(wheel="FL", Fz_N=fz, sx=sx, sy=0.0)
        assert np.array_equal(got[0], ref[0]) and np.array_equal(got[1], ref[1])
    with pytest.raises(blowout.ScenarioError, match=r"vehicle.mass_kg: must be > 0"):
        blowout.tyre(None, {"vehicle.mass_kg": -1}, wheel="FL", Fz_N=1.0, sx=0.0, sy=0.0)
