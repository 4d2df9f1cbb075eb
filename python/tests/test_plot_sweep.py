"""tools/plot_sweep.py: no silent averaging (refusal, --where, --average), log axes,
colour scales spanning the data (diverging and centred on 0 for signed metrics)."""
import os
import shutil
import subprocess
import sys
import warnings

import numpy as np
import pytest

from conftest import SOURCE_DIR, cli

sys.path.insert(0, os.path.join(SOURCE_DIR, "tools"))
import plot_sweep  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

SCRIPT = os.path.join(SOURCE_DIR, "tools", "plot_sweep.py")


def plot(*args):
    p = subprocess.run([sys.executable, SCRIPT, *map(str, args)], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    f = d / "s.toml"
    f.write_text('[scenario]\nsimulation.t_end_s = 2.0\nblowout.wheel = "RL"\n'
                 '[grid]\n"controller.type" = ["none", "smc"]\n'
                 '"initial.speed_mps" = [20.0, 30.0]\n"blowout.onset_s" = [0.5, 1.0]\n'
                 '[random]\nsamples = 2\nseed = 3\n"tyre.rear.friction" = { uniform = [0.8, 1.0] }\n')
    code, _, err = cli("sweep", f, "--out", d / "out", "-j", "2")
    assert code == 0, err
    return d / "out"


def test_help_works():
    code, out, _ = plot("--help")
    assert code == 0 and "--where" in out and "--average" in out


def test_a_grid_key_not_plotted_is_refused(sweep_dir):
    code, out, err = plot(sweep_dir, "--x", "initial.speed_mps", "--split", "controller.type")
    assert code == 2 and out == ""
    assert err == ("plot_sweep: error: grid keys not plotted would be averaged: blowout.onset_s "
                   "(values: 0.5, 1). Pick a slice with --where KEY=VALUE, plot them (--split, "
                   "--y), or average them with --average\n")
    assert not os.path.exists(sweep_dir / "max_lateral_deviation_m.png")


def test_where_picks_a_slice(sweep_dir, tmp_path):
    ok = [r for r in plot_sweep.csv.DictReader(open(sweep_dir / "results.csv")) if r["status"] == "ok"]
    rows, notes = plot_sweep.select(ok, ["controller.type", "initial.speed_mps", "blowout.onset_s"],
                                    {"initial.speed_mps", "controller.type"},
                                    [("blowout.onset_s", "1")], False)
    assert {r["blowout.onset_s"] for r in rows} == {"1"} and len(rows) == len(ok) // 2
    assert notes == ["blowout.onset_s = 1"]
    png = tmp_path / "slice.png"
    code, _, err = plot(sweep_dir, "--x", "initial.speed_mps", "--split", "controller.type",
                        "--where", "blowout.onset_s=1.0", "--out", png)
    assert code == 0, err
    assert png.exists()
    code, _, err = plot(sweep_dir, "--x", "initial.speed_mps", "--split", "controller.type",
                        "--where", "blowout.onset_s=7", "--out", png)
    assert code == 2
    assert err == ("plot_sweep: error: --where blowout.onset_s=7: no case has this value; "
                   "values: 0.5, 1\n")


def test_average_is_explicit_and_said(sweep_dir, tmp_path):
    ok = [r for r in plot_sweep.csv.DictReader(open(sweep_dir / "results.csv")) if r["status"] == "ok"]
    rows, notes = plot_sweep.select(ok, ["controller.type", "initial.speed_mps", "blowout.onset_s"],
                                    {"initial.speed_mps"}, [], True)
    assert rows == ok and notes == ["mean over controller.type, blowout.onset_s"]
    png = tmp_path / "avg.png"
    code, _, err = plot(sweep_dir, "--x", "initial.speed_mps", "--y", "blowout.onset_s",
                        "--average", "--metric", "y_end_m", "--out", png)
    assert code == 0, err
    assert png.exists()


def test_random_draws_are_recognised_without_the_sweep_file():
    rows = [{"a": str(a), "d": str(0.1 * i + 0.01 * a)} for i, a in enumerate([1, 1, 2, 2])]
    assert plot_sweep.split_varied(rows, None, ["a", "d"]) == (["a"], ["d"])


def test_log_axis_detection():
    assert plot_sweep.is_log_spaced([1e-5, 1e-4, 1e-3, 1e-2])
    assert plot_sweep.is_log_spaced([8.0, 1.0, 2.0, 4.0])
    assert not plot_sweep.is_log_spaced([1.0, 2.0, 3.0])
    assert not plot_sweep.is_log_spaced([1.0, 10.0])          # two points: no spacing to see
    assert not plot_sweep.is_log_spaced([0.0, 1.0, 10.0])     # not all positive
    assert not plot_sweep.is_log_spaced([1.0, 1.0, 1.0])


def test_colour_scale_spans_the_data_and_diverges_for_signed_metrics():
    cmap, norm = plot_sweep.color_scale("max_lateral_deviation_m", [0.2, 3.0, float("nan")])
    assert cmap == "viridis" and (norm.vmin, norm.vmax) == (0.2, 3.0)
    cmap, norm = plot_sweep.color_scale("stop_time_s", [-3.0, -1.0])
    assert cmap == "viridis" and (norm.vmin, norm.vmax) == (-3.0, -1.0)
    for metric in ("y_end_m", "psi_end_rad", "lateral_offset_end_m", "heading_error_end_rad"):
        cmap, norm = plot_sweep.color_scale(metric, [0.1, 0.5])
        assert cmap == "RdBu_r" and (norm.vmin, norm.vcenter, norm.vmax) == (-0.5, 0.0, 0.5)
        assert norm(0.0) == 0.5
    cmap, norm = plot_sweep.color_scale("peak_yaw_rate_radps", [-2.0, 1.0])  # both signs
    assert cmap == "RdBu_r" and (norm.vmin, norm.vmax) == (-2.0, 2.0)


def captured_figure(monkeypatch, *args):
    """The figure plot_sweep.py draws for these arguments, read back before it is saved."""
    figs = []
    monkeypatch.setattr(plot_sweep, "save", lambda fig, path: figs.append(fig))
    assert plot_sweep.main(["plot_sweep.py", *map(str, args)]) == 0
    (fig,) = figs
    return fig


def ok_rows(sweep_dir):
    return [r for r in plot_sweep.csv.DictReader(open(sweep_dir / "results.csv"))
            if r["status"] == "ok"]


def test_line_plot_says_what_was_swept_names_controllers_and_draws_degrees(sweep_dir, monkeypatch):
    fig = captured_figure(monkeypatch, sweep_dir, "--x", "initial.speed_mps", "--split",
                          "controller.type", "--where", "blowout.onset_s=1", "--metric",
                          "peak_yaw_rate_radps", "--threshold", "0.05", "--out", "unused.png")
    assert fig._suptitle.get_text() == (
        "peak yaw rate against initial speed, per controller\nsweep s, 16 cases\n"
        "blowout.onset_s = 1; mean of 2 random draws of tyre.rear.friction")
    (ax,) = fig.axes
    assert ax.get_xlabel() == "initial speed (m/s)"
    assert ax.get_ylabel() == "peak yaw rate (deg/s)"
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        "no control", "SMC", "threshold 2.86 deg/s (0.05 in peak_yaw_rate_radps)"]
    rows = [r for r in ok_rows(sweep_dir) if r["blowout.onset_s"] == "1"]
    for line, ctrl in zip(ax.get_lines(), ["none", "smc"]):
        xs = sorted({float(r["initial.speed_mps"]) for r in rows})
        means = [np.mean([float(r["peak_yaw_rate_radps"]) for r in rows
                          if r["controller.type"] == ctrl and float(r["initial.speed_mps"]) == x])
                 for x in xs]
        assert list(line.get_xdata()) == xs
        np.testing.assert_allclose(line.get_ydata(), np.degrees(means), rtol=1e-12)
    threshold = ax.get_lines()[2]
    np.testing.assert_allclose(threshold.get_ydata(), [np.degrees(0.05)] * 2, rtol=1e-12)


def test_heat_map_panels_are_named_and_angles_are_in_degrees(sweep_dir, monkeypatch):
    fig = captured_figure(monkeypatch, sweep_dir, "--x", "initial.speed_mps", "--y",
                          "blowout.onset_s", "--split", "controller.type", "--metric",
                          "peak_sideslip_rad", "--out", "unused.png")
    assert fig._suptitle.get_text().startswith(
        "peak sideslip angle over initial speed and blow-out onset, per controller\n"
        "sweep s, 16 cases\n")
    panels = [ax for ax in fig.axes if ax.get_xlabel()]
    assert [ax.get_title() for ax in panels] == ["no control", "SMC"]
    bars = [ax for ax in fig.axes if not ax.get_xlabel()]
    assert [b.get_ylabel() for b in bars] == ["peak sideslip angle (deg)"] * 2
    rows = ok_rows(sweep_dir)
    for ax, ctrl in zip(panels, ["none", "smc"]):
        (mesh,) = ax.collections
        drawn = np.asarray(mesh.get_array()).ravel()
        means = []
        for y in sorted({float(r["blowout.onset_s"]) for r in rows}):
            for x in sorted({float(r["initial.speed_mps"]) for r in rows}):
                means.append(np.mean([float(r["peak_sideslip_rad"]) for r in rows
                                      if r["controller.type"] == ctrl
                                      and float(r["initial.speed_mps"]) == x
                                      and float(r["blowout.onset_s"]) == y]))
        np.testing.assert_allclose(drawn, np.degrees(means), rtol=1e-12)


def test_heat_map_threshold_is_a_contour_where_it_crosses_and_a_note_where_it_does_not(
        sweep_dir, monkeypatch):
    # A threshold between the uncontrolled panel's values, above every SMC value: the first
    # panel gets the contour, the second says all its values are below it (matplotlib,
    # asked for a contour there, would draw nothing and warn "No contour levels were found").
    rows = ok_rows(sweep_dir)
    def cell_means(ctrl):
        cells = {}
        for r in rows:
            if r["controller.type"] == ctrl:
                cells.setdefault((r["initial.speed_mps"], r["blowout.onset_s"]), []).append(
                    float(r["max_lateral_deviation_m"]))
        return [np.mean(v) for v in cells.values()]
    none, smc = cell_means("none"), cell_means("smc")
    level = 0.5 * (min(none) + max(none))
    assert max(smc) < level < max(none)
    args = [sweep_dir, "--x", "initial.speed_mps", "--y", "blowout.onset_s", "--split",
            "controller.type", "--metric", "max_lateral_deviation_m", "--out", "unused.png"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fig = captured_figure(monkeypatch, *args, "--threshold", repr(level))
    panels = [ax for ax in fig.axes if ax.get_xlabel()]
    assert [ax.get_title() for ax in panels] == [
        "no control", "SMC\n(all below the threshold %.3g)" % level]
    assert len(panels[0].collections) > len(panels[1].collections) == 1  # the mesh alone
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fig = captured_figure(monkeypatch, *args, "--threshold", "-1")
    panels = [ax for ax in fig.axes if ax.get_xlabel()]
    assert [ax.get_title() for ax in panels] == [
        "no control\n(all above the threshold -1)", "SMC\n(all above the threshold -1)"]
    assert plot_sweep.threshold_side([np.nan, np.nan], 1.0) == ""
    assert plot_sweep.threshold_side([0.5, np.nan, 1.5], 1.0) is None
    # matplotlib draws a level only strictly inside the range (else it warns): a level at
    # an end of the values is a side too.
    assert plot_sweep.threshold_side([1.0, 1.5], 1.0) == "at or above"
    assert plot_sweep.threshold_side([0.5, 1.0], 1.0) == "at or below"
    assert plot_sweep.threshold_side([1.0, 1.0], 1.0) == "at"
    for values in ([1.0, 1.5, 2.0], [0.5, 1.0, 1.0], [0.5, 1.0, 1.5]):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            fig, ax = plt.subplots()
            try:
                ax.tricontour([0, 1, 0], [0, 0, 1], values, levels=[1.0])
                crossed = True
            except UserWarning:
                crossed = False
            plt.close(fig)
        assert crossed == (plot_sweep.threshold_side(values, 1.0) is None), values


def test_the_title_counts_the_draws_each_point_averages(sweep_dir, monkeypatch, tmp_path):
    # Where a draw failed, its point averages fewer draws: the title gives the range, not
    # a mean count rounded to a whole number.
    d = tmp_path / "out"
    shutil.copytree(sweep_dir, d)
    with open(d / "results.csv", newline="") as f:
        reader = plot_sweep.csv.DictReader(f)
        fields, rows = reader.fieldnames, list(reader)
    next(r for r in rows if float(r["blowout.onset_s"]) == 1.0)["status"] = "failed"
    with open(d / "results.csv", "w", newline="") as f:
        w = plot_sweep.csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    fig = captured_figure(monkeypatch, d, "--x", "initial.speed_mps", "--split",
                          "controller.type", "--where", "blowout.onset_s=1", "--average",
                          "--metric", "peak_yaw_rate_radps", "--out", "unused.png")
    assert fig._suptitle.get_text().endswith("mean of 1 to 2 random draws of tyre.rear.friction")


def test_split_values_are_ordered_by_value_and_controllers_as_everywhere():
    rows = [{"k": v} for v in ["10", "9.5", "100", "9.5"]]
    assert plot_sweep.split_values("k", rows) == ["9.5", "10", "100"]
    rows = [{"controller.type": v} for v in ["smc", "lqr", "pid", "none"]]
    assert plot_sweep.split_values("controller.type", rows) == ["none", "smc", "pid", "lqr"]
    assert plot_sweep.value_label("blowout.onset_s", "1.0") == "blow-out onset = 1 s"
    assert plot_sweep.value_label("initial.psi_rad", "0.1") == "initial.psi = 5.73 deg"
    assert plot_sweep.value_label("controller.type", "none") == "no control"


def test_a_drawn_key_on_an_axis_plots_each_case_as_a_point(sweep_dir, monkeypatch):
    # tyre.rear.friction is drawn at random: every case has its own value, so a heat map
    # over it is a scatter of the cases coloured by the metric (a grid of one-case cells
    # before), and a line plot over it shows the cases as markers without a line.
    rows = ok_rows(sweep_dir)
    fig = captured_figure(monkeypatch, sweep_dir, "--x", "tyre.rear.friction", "--y",
                          "initial.speed_mps", "--split", "controller.type", "--where",
                          "blowout.onset_s=1.0", "--out", "unused.png")
    assert "each point a case (tyre.rear.friction drawn at random)" in fig._suptitle.get_text()
    assert "mean of" not in fig._suptitle.get_text()
    panels = [ax for ax in fig.axes if ax.get_xlabel()]
    for ax, ctrl in zip(panels, ["none", "smc"]):
        (points,) = ax.collections
        mine = [r for r in rows if r["controller.type"] == ctrl and float(r["blowout.onset_s"]) == 1.0]
        assert len(points.get_offsets()) == len(mine) == 4
        want = {(float(r["tyre.rear.friction"]), float(r["initial.speed_mps"])):
                float(r["max_lateral_deviation_m"]) for r in mine}
        got = {tuple(o): v for o, v in zip(points.get_offsets().tolist(),
                                           np.asarray(points.get_array()).ravel())}
        assert got.keys() == want.keys()
        np.testing.assert_allclose([got[k] for k in want], list(want.values()), rtol=1e-12)
    fig = captured_figure(monkeypatch, sweep_dir, "--x", "tyre.rear.friction", "--split",
                          "controller.type", "--where", "blowout.onset_s=1.0", "--where",
                          "initial.speed_mps=20.0", "--out", "unused.png")
    (ax,) = [a for a in fig.axes if a.get_xlabel()]
    for line in ax.get_lines():
        assert line.get_linestyle() == "None" and len(line.get_xdata()) == 2
