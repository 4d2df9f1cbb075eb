#!/usr/bin/python3
"""The figure of one run, or of several overlaid (`blowout plot RUN_DIR... --out FILE.png`):
yaw rate, sideslip, lateral deviation, trajectory with the lane, speed, heading, and the
brake torque at each wheel. A RUN_DIR is what `blowout run --out DIR` writes
(timeseries.csv, summary.json, scenario.resolved.toml; road.csv when the road has one:
its lane edges are drawn, else the straight lane). Lines are styled by controller
(tools/plot_style.py) and labelled by scenario name.

Usage: /usr/bin/python3 tools/plot_run.py OUT.png RUN_DIR [RUN_DIR...]
"""
import json
import os
import sys
import tomllib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_style import (DEG, LANE_EXIT_M, draw_exit_lines, draw_straight_lane,  # noqa: E402
                        fail, figure_legend, mark_onset, run_styles, save, start_time_at_zero,
                        unique_labels)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

WHEELS = ["fl", "fr", "rl", "rr"]
WHEEL_NAMES = {"fl": "front left", "fr": "front right", "rl": "rear left", "rr": "rear right"}


def read_run(d):
    """(timeseries, summary, scenario, road or None) of a run directory; a file that cannot
    be read or parsed is bad input (fail)."""
    try:
        return read_run_files(d)
    except (OSError, ValueError) as e:  # json, tomllib and numpy's parse errors included
        fail("%s: not a readable run directory: %s" % (d, e))


def read_run_files(d):
    ts = np.atleast_1d(np.genfromtxt(os.path.join(d, "timeseries.csv"), delimiter=",",
                                     names=True))
    needed = ["t_s", "x_m", "y_m", "psi_rad", "vx_mps", "vy_mps", "r_radps", "beta_rad"]
    needed += ["Tb_%s_Nm" % w for w in WHEELS]
    missing = [c for c in needed if c not in (ts.dtype.names or ())]
    if missing:
        raise ValueError("timeseries.csv has no column %s" % missing[0])
    with open(os.path.join(d, "summary.json")) as f:
        summary = json.load(f)
    scenario = {}
    p = os.path.join(d, "scenario.resolved.toml")
    if os.path.exists(p):
        with open(p, "rb") as f:
            scenario = tomllib.load(f)
    road_path = os.path.join(d, "road.csv")
    road = np.genfromtxt(road_path, delimiter=",", names=True) if os.path.exists(road_path) else None
    return ts, summary, scenario, road


def lane_exit_of(scenario):
    """The CG's deviation at which the car leaves its lane: (lane width - car width) / 2."""
    lane = scenario.get("road", {}).get("lane_width_m")
    width = scenario.get("vehicle", {}).get("width_m")
    if lane is None or width is None:
        return LANE_EXIT_M
    return 0.5 * (lane - width)


def onset_of(scenario):
    b = scenario.get("blowout", {})
    return None if b.get("wheel", "FL") == "none" else b.get("onset_s")


def main(argv):
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    out, dirs = argv[1], argv[2:]
    runs = [read_run(d) for d in dirs]
    styles = run_styles([s.get("controller") for _, s, _, _ in runs])
    labels = unique_labels([s.get("scenario", os.path.basename(os.path.normpath(d)))
                            for d, (_, s, _, _) in zip(dirs, runs)], dirs)
    onsets = {onset_of(sc) for _, _, sc, _ in runs}

    fig = plt.figure(figsize=(14, 14))
    gs = fig.add_gridspec(4, 4)
    a_r, a_b = fig.add_subplot(gs[0, :2]), fig.add_subplot(gs[0, 2:])
    a_y, a_xy = fig.add_subplot(gs[1, :2]), fig.add_subplot(gs[1, 2:])
    a_v, a_psi = fig.add_subplot(gs[2, :2]), fig.add_subplot(gs[2, 2:])
    a_tb = [fig.add_subplot(gs[3, k]) for k in range(4)]
    on_road = any(road is not None for _, _, _, road in runs)
    for (d, _, _, road), label, st in zip(runs, labels, styles):
        t = d["t_s"]
        # On a road with a path, the deviation is the offset from the lane centre line.
        lateral = d["lateral_offset_m"] if "lateral_offset_m" in d.dtype.names else d["y_m"]
        a_r.plot(t, d["r_radps"] * DEG, label=label, **st)
        a_b.plot(t, d["beta_rad"] * DEG, label=label, **st)
        a_y.plot(t, lateral, label=label, **st)
        a_xy.plot(d["x_m"], d["y_m"], label=label, **st)
        a_v.plot(t, np.hypot(d["vx_mps"], d["vy_mps"]) * 3.6, label=label, **st)
        heading = d["heading_error_rad"] if "heading_error_rad" in d.dtype.names else d["psi_rad"]
        a_psi.plot(t, heading * DEG, label=label, **st)
        for ax, w in zip(a_tb, WHEELS):
            ax.plot(t, d["Tb_%s_Nm" % w], label=label, **st)
    drawn_roads = set()
    for _, _, _, road in runs:
        if road is None or road.tobytes() in drawn_roads:
            continue
        drawn_roads.add(road.tobytes())
        a_xy.plot(road["left_x_m"], road["left_y_m"], color="k", lw=1.2)
        a_xy.plot(road["right_x_m"], road["right_y_m"], color="k", lw=1.2)
        a_xy.plot(road["x_m"], road["y_m"], color="0.5", lw=0.7, ls=":")
    if not on_road:
        draw_straight_lane(a_xy, lane_exit_of(runs[0][2]))
    panels = [(a_r, "yaw rate r (deg/s)"), (a_b, "sideslip angle β (deg)"),
              (a_y, "lateral offset from the lane centre (m)" if on_road
               else "lateral deviation Y (m)"),
              (a_v, "speed √(vx² + vy²) (km/h)"),
              (a_psi, "heading error (deg)" if on_road else "heading ψ (deg)")]
    for ax, ylabel in panels + [(ax, "brake torque Tb (N m)") for ax in a_tb]:
        ax.set_xlabel("time t (s)")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        start_time_at_zero(ax)
        for onset in onsets:
            mark_onset(ax, onset)
    for exit_m in sorted({lane_exit_of(sc) for _, _, sc, _ in runs}):
        draw_exit_lines(a_y, exit_m)
    for ax, w in zip(a_tb, WHEELS):
        ax.set_title("%s wheel (%s), driver + control" % (WHEEL_NAMES[w], w.upper()), fontsize=9)
    a_xy.set_xlabel("X (m)")
    a_xy.set_ylabel("Y (m), left positive")
    a_xy.grid(alpha=0.3)
    a_xy.set_title("trajectory of the CG: lane edges (solid)%s" %
                   ("" if on_road else ", car leaves its lane (dashed)"), fontsize=9)
    if len(runs) == 1:
        s = runs[0][1]
        title = "%s: %s burst, controller %s" % (labels[0], s.get("burst_wheel", "?"),
                                                 s.get("controller", "?"))
    else:
        title = "%d runs: %s" % (len(runs), ", ".join(labels))
    fig.suptitle(title, fontsize=13)
    fig.tight_layout(rect=(0, 0, 1, figure_legend(fig, a_r, 0.97)))
    save(fig, out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
