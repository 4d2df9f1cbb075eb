"""The figures of `blowout reproduce` (tools/plot_reproduction.py), read back from the figure
objects: time axes start at 0, the legend names every line once and sits outside the panels."""
import os
import sys

import numpy as np
import pytest

from conftest import SOURCE_DIR

sys.path.insert(0, os.path.join(SOURCE_DIR, "tools"))
import plot_reproduction  # noqa: E402
import plot_run  # noqa: E402
import plot_style  # noqa: E402

COLUMNS = ["t_s", "x_m", "y_m", "psi_rad", "vx_mps", "vy_mps", "r_radps", "beta_rad",
           "Tb_fl_Nm", "Tb_fr_Nm", "Tb_rl_Nm", "Tb_rr_Nm"]


def series(scale):
    """A run of 6 s whose every column is a smooth, filled signal (larger the larger scale)."""
    t = np.linspace(0.0, 6.0, 121)
    cols = {c: scale * np.sin(t) for c in COLUMNS}
    cols["t_s"], cols["x_m"], cols["vx_mps"] = t, 27.0 * t, np.full_like(t, 27.0)
    out = np.zeros(t.size, dtype=[(c, float) for c in COLUMNS])
    for c in COLUMNS:
        out[c] = cols[c]
    return out


@pytest.fixture
def captured(monkeypatch):
    figs = []
    monkeypatch.setattr(plot_reproduction, "save", lambda fig, path: figs.append(fig))
    return figs


def spec():
    # Two lines share a label (as the lqr figure's FL and RL cases do).
    return dict(name="x", title="t", onset_s=1.0, lane_half_width_m=0.975,
                labels=["paper SMC", "LQR", "paper SMC", "LQR"],
                cases=["fl-smc", "fl-lqr", "rl-smc", "rl-lqr"],
                styles=plot_style.run_styles(["smc", "lqr", "smc", "lqr"]))


def test_time_axes_start_at_zero(captured):
    s, data = spec(), [series(k) for k in (1, 2, 3, 4)]
    plot_reproduction.motion_figure(s, data, "unused")
    plot_reproduction.torque_figure(s, data, "unused")
    time_axes = [ax for fig in captured for ax in fig.axes if ax.get_xlabel() == "time t (s)"]
    assert len(time_axes) == 5 + 2  # motion: all but the trajectory; torques: bottom row
    for ax in time_axes:
        assert ax.get_xlim()[0] == 0.0


def test_legend_names_each_line_once_and_is_outside_the_panels(captured):
    s, data = spec(), [series(k) for k in (1, 2, 3, 4)]
    plot_reproduction.motion_figure(s, data, "unused")
    plot_reproduction.torque_figure(s, data, "unused")
    for fig in captured:
        assert not [ax for ax in fig.axes if ax.get_legend() is not None]
        assert len(fig.legends) == 1
        texts = [t.get_text() for t in fig.legends[0].get_texts()]
        assert texts == ["paper SMC (fl-smc)", "LQR (fl-lqr)", "paper SMC (rl-smc)",
                         "LQR (rl-lqr)"]
        # Above every panel (and their titles): it covers none of the data.
        renderer = fig.canvas.get_renderer()
        legend_bottom = fig.legends[0].get_window_extent(renderer).y0
        for ax in fig.axes:
            assert ax.get_tightbbox(renderer).y1 <= legend_bottom + 1.0


def test_unique_labels_keeps_labels_that_are_unique():
    assert plot_style.unique_labels(["a", "b"], ["c1", "c2"]) == ["a", "b"]
    assert plot_style.unique_labels(["a", "a", "b"], ["c1", "c2", "c3"]) == [
        "a (c1)", "a (c2)", "b"]


def test_plot_run_time_axes_start_at_zero_and_legend_is_outside(tmp_path, monkeypatch):
    figs = []
    monkeypatch.setattr(plot_run, "save", lambda fig, path: figs.append(fig))
    runs = []
    for name, ctrl in [("a", "smc"), ("b", "none")]:
        d = tmp_path / name
        d.mkdir()
        np.savetxt(d / "timeseries.csv", np.column_stack([series(1)[c] for c in COLUMNS]),
                   delimiter=",", comments="", header=",".join(COLUMNS))
        (d / "summary.json").write_text('{"scenario": "same", "controller": "%s"}' % ctrl)
        runs.append(str(d))
    assert plot_run.main(["plot_run.py", "unused.png"] + runs) == 0
    (fig,) = figs
    time_axes = [ax for ax in fig.axes if ax.get_xlabel() == "time t (s)"]
    assert len(time_axes) == 9
    assert all(ax.get_xlim()[0] == 0.0 for ax in time_axes)
    assert not [ax for ax in fig.axes if ax.get_legend() is not None]
    # Two controllers: the legend says which line is which (the colour alone does not).
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["same, SMC", "same, no control"]


def run_dir(path, controller="smc", scenario="", road=None, torque=(1.0, 1.0, 1.0, 1.0)):
    """A run directory: series(1) with the brake torques of FL, FR, RL, RR scaled by torque,
    the offset and heading error of a road, a resolved scenario (TOML text) and a road.csv
    (columns: s_m, x_m, y_m, heading_rad) when given."""
    path.mkdir()
    d = series(1)
    cols = {c: d[c] for c in COLUMNS}
    for w, k in zip(["fl", "fr", "rl", "rr"], torque):
        cols["Tb_%s_Nm" % w] = k * np.abs(d["Tb_%s_Nm" % w])
    cols["lateral_offset_m"], cols["heading_error_rad"] = 0.5 * d["y_m"], 0.5 * d["psi_rad"]
    np.savetxt(path / "timeseries.csv", np.column_stack(list(cols.values())), delimiter=",",
               comments="", header=",".join(cols))
    (path / "summary.json").write_text('{"scenario": "%s", "controller": "%s"}'
                                       % (path.name, controller))
    (path / "scenario.resolved.toml").write_text(scenario)
    if road is not None:
        s, x, y, h = road
        w = 3.75 / 2
        np.savetxt(path / "road.csv", np.column_stack(
            [s, x, y, h, np.zeros_like(s), x - w * np.sin(h), y + w * np.cos(h),
             x + w * np.sin(h), y - w * np.cos(h)]), delimiter=",", comments="",
            header="s_m,x_m,y_m,heading_rad,curvature_1pm,left_x_m,left_y_m,right_x_m,right_y_m")
    return str(path)


def plot_run_figure(monkeypatch, dirs):
    figs = []
    monkeypatch.setattr(plot_run, "save", lambda fig, path: figs.append(fig))
    assert plot_run.main(["plot_run.py", "unused.png"] + dirs) == 0
    (fig,) = figs
    return fig


def panel(fig, ylabel_start):
    (ax,) = [ax for ax in fig.axes if ax.get_ylabel().startswith(ylabel_start)]
    return ax


def texts(ax, start):
    return [t.get_text() for t in ax.texts if t.get_text().startswith(start)]


def straight_road():
    s = np.linspace(-10.0, 200.0, 50)
    return s, s, np.zeros_like(s), np.zeros_like(s)


def curved_road():
    s = np.linspace(0.0, 200.0, 50)
    k = 1.0 / 400.0
    return s, np.sin(k * s) / k, (1 - np.cos(k * s)) / k, k * s


ARC = '[road]\ntype = "arc"\nlane_width_m = 3.75\n[vehicle]\nwidth_m = 1.8\n'
STRAIGHT = '[road]\ntype = "straight"\nlane_width_m = 3.75\n[vehicle]\nwidth_m = %s\n'


def test_plot_run_brake_torques_share_one_scale(tmp_path, monkeypatch):
    # FR's torque 8 times FL's: on one scale FL's line stays low, as it is.
    fig = plot_run_figure(monkeypatch, [run_dir(tmp_path / "a", torque=(100, 800, 50, 400))])
    torque_axes = [ax for ax in fig.axes if ax.get_title().endswith("driver + control")]
    assert len(torque_axes) == 4
    limits = {ax.get_ylim() for ax in torque_axes}
    assert len(limits) == 1
    (lo, hi), = limits
    assert lo <= 0.0 and hi >= 800.0 * np.abs(series(1)["Tb_fr_Nm"]).max()
    assert [ax.get_ylabel() for ax in torque_axes] == ["brake torque Tb (N m)", "", "", ""]


def test_plot_run_a_curved_road_says_e_y_and_the_straight_road_y(tmp_path, monkeypatch):
    fig = plot_run_figure(monkeypatch, [run_dir(tmp_path / "a", scenario=ARC, road=curved_road())])
    a_y = panel(fig, "offset from the centre line e_y (m)")
    assert texts(a_y, "lane exit") == ["lane exit (|e_y| = 0.975 m) "]
    # Its line is the offset from the centre line, not Y.
    np.testing.assert_allclose(a_y.get_lines()[0].get_ydata(), 0.5 * series(1)["y_m"])
    assert panel(fig, "heading error e_ψ (deg)")
    # The trajectory: lane edges, and the lane exit (dashed) along the curve.
    a_xy = panel(fig, "Y (m), left positive")
    dashed = [ln for ln in a_xy.get_lines() if ln.get_linestyle() == "--"]
    assert len(dashed) == 2
    s, x, y, h = curved_road()
    np.testing.assert_allclose(dashed[0].get_ydata(), y - 0.975 * np.cos(h))

    fig = plot_run_figure(monkeypatch, [run_dir(tmp_path / "b", scenario=STRAIGHT % 1.8,
                                                road=straight_road())])
    assert texts(panel(fig, "lateral deviation Y (m)"), "lane exit") == [
        "lane exit (|Y| = 0.975 m) "]
    assert panel(fig, "heading ψ (deg)")


def test_plot_run_overlaid_exits_and_onsets_are_labelled_once(tmp_path, monkeypatch):
    # Two car widths (two lane exits 0.05 m apart) and two onsets 0.1 s apart.
    dirs = [run_dir(tmp_path / "a", scenario=STRAIGHT % 1.8 + '[blowout]\nonset_s = 1.0\n',
                    road=straight_road()),
            run_dir(tmp_path / "b", scenario=STRAIGHT % 1.7 + '[blowout]\nonset_s = 1.1\n',
                    road=straight_road())]
    fig = plot_run_figure(monkeypatch, dirs)
    a_y = panel(fig, "lateral deviation Y (m)")
    assert texts(a_y, "lane exit") == ["lane exit (|Y| = 0.975, 1.025 m) "]
    exits = sorted(ln.get_ydata()[0] for ln in a_y.get_lines() if ln.get_linestyle() == "--")
    np.testing.assert_allclose(exits, [-1.025, -0.975, 0.975, 1.025])
    for ax in [ax for ax in fig.axes if ax.get_xlabel() == "time t (s)"]:
        assert texts(ax, " blow-out") == [" blow-out"]
        onsets = sorted(ln.get_xdata()[0] for ln in ax.get_lines() if ln.get_linestyle() == ":")
        assert onsets == [1.0, 1.1]
