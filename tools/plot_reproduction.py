#!/usr/bin/python3
"""Figures of `blowout reproduce`: reads DIR/summary.json and each case's timeseries.csv,
writes DIR/figures/<name>.png (motion) and DIR/figures/<name>-torques.png (brake torques).

Usage: /usr/bin/python3 tools/plot_reproduction.py DIR
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_style import (DEG, LANE_HALF_WIDTH_M, draw_exit_lines, figure_legend,  # noqa: E402
                        mark_onset, run_styles, save, start_time_at_zero, unique_labels)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

WHEELS = ["fl", "fr", "rl", "rr"]
WHEEL_NAMES = {"fl": "front left", "fr": "front right", "rl": "rear left", "rr": "rear right"}


def load(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def load_road(path):
    return np.genfromtxt(path, delimiter=",", names=True) if os.path.exists(path) else None


def motion_figure(spec, data, out, road=None):
    onset = spec["onset_s"]
    exit_y = spec["lane_half_width_m"]
    on_road = bool(spec.get("road")) and road is not None
    lane_half = spec.get("lane_width_m", 2 * LANE_HALF_WIDTH_M) / 2
    fig, axes = plt.subplots(3, 2, figsize=(12, 10.5))
    (a_r, a_b), (a_y, a_xy), (a_v, a_psi) = axes
    for d, label, st in zip(data, unique_labels(spec["labels"], spec["cases"]), spec["styles"]):
        t = d["t_s"]
        a_r.plot(t, d["r_radps"] * DEG, label=label, **st)
        a_b.plot(t, d["beta_rad"] * DEG, label=label, **st)
        a_y.plot(t, d["lateral_offset_m"] if on_road else d["y_m"], label=label, **st)
        a_xy.plot(d["x_m"], d["y_m"], label=label, **st)
        a_v.plot(t, np.hypot(d["vx_mps"], d["vy_mps"]) * 3.6, label=label, **st)
        a_psi.plot(t, (d["heading_error_rad"] if on_road else d["psi_rad"]) * DEG, label=label,
                   **st)
    dev_label = "offset from the centre line e_y (m)" if on_road else "lateral deviation Y (m)"
    psi_label = "heading error e_ψ (deg)" if on_road else "heading ψ (deg)"
    for ax, ylabel in [(a_r, "yaw rate r (deg/s)"), (a_b, "sideslip angle β (deg)"),
                       (a_y, dev_label), (a_v, "speed v = √(vx² + vy²) (km/h)"),
                       (a_psi, psi_label)]:
        ax.set_xlabel("time t (s)")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        start_time_at_zero(ax)
        mark_onset(ax, onset)
    draw_exit_lines(a_y, exit_y, "e_y" if on_road else "Y")
    a_xy.set_xlabel("X (m)")
    a_xy.set_ylabel("Y (m), left positive")
    a_xy.grid(alpha=0.3)
    if on_road:
        # The lane along the road: its edges, and where the CG leaves it.
        xmax = max(np.max(d["x_m"]) for d in data) + 10.0
        rd = road[road["x_m"] <= xmax]
        a_xy.plot(rd["left_x_m"], rd["left_y_m"], color="k", lw=1.2)
        a_xy.plot(rd["right_x_m"], rd["right_y_m"], color="k", lw=1.2)
        nx, ny = -np.sin(rd["heading_rad"]), np.cos(rd["heading_rad"])
        for s in (-1, 1):
            a_xy.plot(rd["x_m"] + s * exit_y * nx, rd["y_m"] + s * exit_y * ny, color="k", lw=0.7,
                      ls="--")
        a_xy.plot(rd["x_m"], rd["y_m"], color="0.6", lw=0.7, ls=":")
    else:
        for s in (-1, 1):
            a_xy.axhline(s * lane_half, color="k", lw=1.2)
            a_xy.axhline(s * exit_y, color="k", lw=0.7, ls="--")
    a_xy.set_title("trajectory of the CG: lane edges (solid), car leaves its lane (dashed)", fontsize=9)
    fig.suptitle(spec["title"], fontsize=13)
    fig.tight_layout(rect=(0, 0, 1, figure_legend(fig, a_r, 0.965)))
    save(fig, os.path.join(out, spec["name"] + ".png"))


def torque_figure(spec, data, out):
    onset = spec["onset_s"]
    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex=True, sharey=True)
    for ax, w in zip(axes.flat, WHEELS):
        for d, label, st in zip(data, unique_labels(spec["labels"], spec["cases"]),
                                spec["styles"]):
            ax.plot(d["t_s"], d["Tb_%s_Nm" % w], label=label, **st)
        ax.set_title("%s wheel (%s)" % (WHEEL_NAMES[w], w.upper()), fontsize=10)
        ax.set_ylabel("brake torque Tb (N m)")
        ax.grid(alpha=0.3)
        start_time_at_zero(ax)
        mark_onset(ax, onset)
    for ax in axes[1]:
        ax.set_xlabel("time t (s)")
    fig.suptitle(spec["title"] + ": brake torque applied at each wheel (driver + control)", fontsize=12)
    fig.tight_layout(rect=(0, 0, 1, figure_legend(fig, axes[0][0], 0.955)))
    save(fig, os.path.join(out, spec["name"] + "-torques.png"))


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    plot_all(argv[1])
    return 0


def plot_all(root):
    with open(os.path.join(root, "summary.json")) as f:
        summary = json.load(f)
    out = os.path.join(root, "figures")
    os.makedirs(out, exist_ok=True)
    for spec in summary["figures"]:
        data = [load(os.path.join(root, "cases", c, "timeseries.csv")) for c in spec["cases"]]
        # Each controller in its colour and line style, the same in every figure.
        controllers = []
        for c in spec["cases"]:
            with open(os.path.join(root, "cases", c, "summary.json")) as f:
                controllers.append(json.load(f).get("controller"))
        spec["styles"] = run_styles(controllers)
        road = load_road(os.path.join(root, "cases", spec["cases"][0], "road.csv"))
        motion_figure(spec, data, out, road)
        torque_figure(spec, data, out)
        print("  figures/%s.png, figures/%s-torques.png" % (spec["name"], spec["name"]))


if __name__ == "__main__":
    sys.exit(main(sys.argv))
