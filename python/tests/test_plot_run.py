"""`blowout plot`: the figure of run directories (tools/plot_run.py)."""
import os

import numpy as np

from conftest import SOURCE_DIR, cli, cli_error

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def make_run(tmp_path, name, *sets):
    out = tmp_path / name
    args = [a for s in sets for a in ("--set", s)]
    code, _, err = cli("run", os.path.join(SOURCE_DIR, "scenarios", "paper", name + ".toml"),
                       *args, "--out", out, "-q")
    assert code == 0, err
    return out


def is_png(path):
    with open(path, "rb") as f:
        return f.read(8) == PNG_MAGIC


def test_plot_one_run_writes_a_png_in_the_run_dir(tmp_path):
    d = make_run(tmp_path, "rl-brake-smc", "simulation.t_end_s=3")
    code, out, err = cli("plot", d)
    assert code == 0, err
    assert out == "figure: %s\n" % (d / "run.png")
    assert is_png(d / "run.png")
    assert not [f for f in os.listdir(d) if ".tmp" in f]


def test_plot_overlays_several_runs(tmp_path):
    a = make_run(tmp_path, "rl-brake-smc", "simulation.t_end_s=3")
    b = make_run(tmp_path, "rl-brake-none", "simulation.t_end_s=3")
    png = tmp_path / "both.png"
    code, _, err = cli("plot", a, b, "--out", png)
    assert code == 0, err
    assert is_png(png)


def test_plot_draws_the_lane_of_road_csv(tmp_path):
    # A run directory with a road (as a road with a path writes it): its edges are drawn,
    # so the figure changes with the road (the same run on its own straight road first).
    d = make_run(tmp_path, "fl-brake-smc", "simulation.t_end_s=3")
    code, _, err = cli("plot", d, "--out", tmp_path / "straight.png")
    assert code == 0, err
    s = np.linspace(0.0, 120.0, 50)
    k = 1.0 / 400.0
    x, y, h = np.sin(k * s) / k, (1 - np.cos(k * s)) / k, k * s
    w = 3.75 / 2
    cols = [s, x, y, h, np.full_like(s, k), x - w * np.sin(h), y + w * np.cos(h),
            x + w * np.sin(h), y - w * np.cos(h)]
    np.savetxt(d / "road.csv", np.column_stack(cols), delimiter=",", comments="",
               header="s_m,x_m,y_m,heading_rad,curvature_1pm,left_x_m,left_y_m,right_x_m,right_y_m")
    code, _, err = cli("plot", d, "--out", tmp_path / "road.png")
    assert code == 0, err
    assert is_png(tmp_path / "road.png")
    import matplotlib.image
    curve = matplotlib.image.imread(tmp_path / "road.png")
    straight = matplotlib.image.imread(tmp_path / "straight.png")
    assert curve.shape == straight.shape
    assert np.abs(curve - straight).max() > 0.1  # whole pixels differ: the drawn lane


def test_plot_bad_dirs_are_one_line_and_exit_2(tmp_path):
    missing = tmp_path / "missing"
    assert cli_error("plot", missing) == (
        "%s: not a run directory: no such directory (write one with: blowout run SCENARIO "
        "--out DIR)" % missing)
    empty = tmp_path / "empty"
    empty.mkdir()
    assert cli_error("plot", empty) == (
        "%s: not a run directory: no timeseries.csv (write one with: blowout run SCENARIO "
        "--out DIR)" % empty)
    d = make_run(tmp_path, "rl-brake-smc", "simulation.t_end_s=1")
    assert cli_error("plot", d, "--out", tmp_path / "x.pdf") == (
        "--out: expected a .png file name, got '%s'" % (tmp_path / "x.pdf"))
    assert cli_error("plot", d, "--out", tmp_path / "no" / "x.png") == (
        "%s: cannot write output file: no directory %s" % (tmp_path / "no" / "x.png",
                                                           tmp_path / "no"))
    assert not os.path.exists(d / "run.png")
