#!/usr/bin/python3
"""The figure of one run, or of several overlaid (`blowout plot RUN_DIR... --out FILE.png`):
yaw rate, sideslip, lateral deviation, trajectory with the lane, speed, heading, and the
brake torque at each wheel. A RUN_DIR is what `blowout run --out DIR` writes
(timeseries.csv, summary.json, scenario.resolved.toml; road.csv when the road has one:
its lane edges and where the car leaves the lane are drawn). Lines are styled by
controller (tools/plot_style.py) and labelled by scenario name, and by controller when
the runs have several. On the straight road the deviation is Y and the heading ψ; on a
curved one, the offset e_y from the centre line and the heading error e_ψ. The four
brake-torque panels share one scale.

Usage: /usr/bin/python3 tools/plot_run.py OUT.png RUN_DIR [RUN_DIR...]
"""
import json
import os
import sys
import tomllib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_style import (DEG, LANE_EXIT_M, controller_name, draw_exit_lines,  # noqa: E402
                        draw_straight_lane, fail, figure_legend, mark_onset, run_styles, save,
                        start_time_at_zero, unique_labels)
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


def is_straight(scenario, road):
    """True for the straight road along X (the paper's): its offset from the centre line is
    Y and its heading error is ψ. Every run writes road.csv; without the resolved scenario
    the road's shape says it."""
    kind = scenario.get("road", {}).get("type")
    if kind is not None:
        return kind == "straight"
    return road is None or not (np.any(road["y_m"]) or np.any(road["heading_rad"]))


def onset_of(scenario):
    b = scenario.get("blowout", {})
    return None if b.get("wheel", "FL") == "none" else b.get("onset_s")


def mark_onsets(ax, onsets):
    """The blow-out onsets of the overlaid runs: a line each, a label for those that are
    apart (closer than 6 % of the time axis, labels would overlap: one says it)."""
    labelled = None
    span = ax.get_xlim()[1] - ax.get_xlim()[0]
    for onset in sorted(o for o in onsets if o is not None):
        apart = labelled is None or onset - labelled >= 0.06 * span
        mark_onset(ax, onset, text=apart)
        if apart:
            labelled = onset


def main(argv):
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    out, dirs = argv[1], argv[2:]
    runs = [read_run(d) for d in dirs]
    styles = run_styles([s.get("controller") for _, s, _, _ in runs])
    names = [s.get("scenario", os.path.basename(os.path.normpath(d)))
             for d, (_, s, _, _) in zip(dirs, runs)]
    # Runs of different controllers say which (the colour alone does not say it).
    controllers = [s.get("controller") for _, s, _, _ in runs]
    if len(set(controllers)) > 1:
        names = ["%s, %s" % (n, controller_name(c)) for n, c in zip(names, controllers)]
    labels = unique_labels(names, dirs)
    onsets = {onset_of(sc) for _, _, sc, _ in runs}

    fig = plt.figure(figsize=(14, 14))
    gs = fig.add_gridspec(4, 4)
    a_r, a_b = fig.add_subplot(gs[0, :2]), fig.add_subplot(gs[0, 2:])
    a_y, a_xy = fig.add_subplot(gs[1, :2]), fig.add_subplot(gs[1, 2:])
    a_v, a_psi = fig.add_subplot(gs[2, :2]), fig.add_subplot(gs[2, 2:])
    # One torque scale for the four wheels: they are compared by eye.
    a_tb = [fig.add_subplot(gs[3, 0])]
    a_tb += [fig.add_subplot(gs[3, k], sharey=a_tb[0]) for k in range(1, 4)]
    # A curved road (any of the runs'): offsets from its centre line and heading errors;
    # on the straight road they are Y and ψ, labelled so (as in the reproduction's figures).
    on_road = not all(is_straight(sc, road) for _, _, sc, road in runs)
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
    for _, _, sc, road in runs:
        if road is None:  # an older run directory: the straight lane of its scenario
            draw_straight_lane(a_xy, lane_exit_of(sc))
            continue
        if (road.tobytes(), lane_exit_of(sc)) in drawn_roads:
            continue
        drawn_roads.add((road.tobytes(), lane_exit_of(sc)))
        a_xy.plot(road["left_x_m"], road["left_y_m"], color="k", lw=1.2)
        a_xy.plot(road["right_x_m"], road["right_y_m"], color="k", lw=1.2)
        # Where the CG leaves the lane: the exit offset either side of the centre line.
        nx, ny = -np.sin(road["heading_rad"]), np.cos(road["heading_rad"])
        for s in (-1, 1):
            a_xy.plot(road["x_m"] + s * lane_exit_of(sc) * nx,
                      road["y_m"] + s * lane_exit_of(sc) * ny, color="k", lw=0.7, ls="--")
        a_xy.plot(road["x_m"], road["y_m"], color="0.5", lw=0.7, ls=":")
    panels = [(a_r, "yaw rate r (deg/s)"), (a_b, "sideslip angle β (deg)"),
              (a_y, "offset from the centre line e_y (m)" if on_road
               else "lateral deviation Y (m)"),
              (a_v, "speed v = √(vx² + vy²) (km/h)"),
              (a_psi, "heading error e_ψ (deg)" if on_road else "heading ψ (deg)")]
    # The torque panels share one scale: its label once, on the first.
    panels += [(a_tb[0], "brake torque Tb (N m)")] + [(ax, "") for ax in a_tb[1:]]
    for ax, ylabel in panels:
        ax.set_xlabel("time t (s)")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        start_time_at_zero(ax)
        mark_onsets(ax, onsets)
    draw_exit_lines(a_y, [lane_exit_of(sc) for _, _, sc, _ in runs], "e_y" if on_road else "Y")
    for ax, w in zip(a_tb, WHEELS):
        ax.set_title("%s wheel (%s), driver + control" % (WHEEL_NAMES[w], w.upper()), fontsize=9)
    a_xy.set_xlabel("X (m)")
    a_xy.set_ylabel("Y (m), left positive")
    a_xy.grid(alpha=0.3)
    a_xy.set_title("trajectory of the CG: lane edges (solid), car leaves its lane (dashed)",
                   fontsize=9)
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
