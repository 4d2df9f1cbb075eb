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
    assert [t.get_text() for t in fig.legends[0].get_texts()] == [
        "same (%s)" % runs[0], "same (%s)" % runs[1]]
