#!/usr/bin/python3
"""Plots a sweep's results.csv (from `blowout sweep`).

Heat map of a metric over two varied keys, one panel per value of --split:
  /usr/bin/python3 tools/plot_sweep.py DIR --x initial.speed_mps --y blowout.onset_s \\
      --split controller.type --metric max_lateral_deviation_m
A metric against one varied key, one line per value of --split (and a threshold line):
  /usr/bin/python3 tools/plot_sweep.py DIR --x initial.speed_mps --split controller.type \\
      --metric max_lateral_deviation_m --threshold 0.975

A grid key that is neither plotted nor split is never averaged silently: pick a slice
with --where KEY=VALUE (repeatable), or average over it with --average (the title says
so). Random draws ([random]) sharing the plotted keys are averaged (the title says how
many; the line plot shades their range). A drawn key on an axis has a value of its own in
every case, so there is nothing to average or grid: each case is a point (the heat map a
scatter coloured by the metric, with --threshold as a contour through the points; the line
plot its cases as markers, no line). The colour scale spans the data; signed
metrics (and any metric with values of both signs) get a diverging map centred on 0.
Log-spaced values go on a log axis. Controllers keep their colours (tools/plot_style.py)
and their names ("no control", "SMC"). Angles and yaw rates are drawn in deg and deg/s, as
in the other figures (--threshold stays in the column's unit). The title names the sweep
and what it varied.
Failed cases are left out and counted in the title. Writes DIR/<metric>.png unless --out
says otherwise.
"""
import argparse
import collections
import csv
import json
import math
import os
import sys
import tomllib
from collections import defaultdict

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_style import (CONTROLLER_STYLES, DEG, controller_name, controller_style,  # noqa: E402
                        group_style, save)
import matplotlib.colors as mcolors  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# A column's name on the figure (without its unit; the unit comes from the column's suffix).
NAMES = {
    "initial.speed_mps": "initial speed",
    "blowout.onset_s": "blow-out onset",
    "driver.reaction_time_s": "driver's reaction time",
    "controller.type": "controller",
    "max_lateral_deviation_m": "max lateral deviation",
    "path_after_blowout_m": "path after blow-out",
    "peak_yaw_rate_radps": "peak yaw rate",
    "peak_sideslip_rad": "peak sideslip angle",
    "psi_end_rad": "final heading",
    "heading_error_end_rad": "final heading error",
    "lateral_offset_end_m": "final offset from the centre line",
    "y_end_m": "final lateral position Y",
    "x_end_m": "final position X",
    "speed_end_mps": "final speed",
    "stop_time_s": "stop time",
    "lane_exit_time_s": "lane-exit time",
    "detection_time_s": "detection time",
    "peak_brake_torque_control_Nm": "peak control brake torque",
    "control_effort_Nms": "control effort",
    "control_chatter_Nmps": "control chatter",
}
# A column's unit from its name's suffix: (suffix, unit shown, factor from the column's
# unit). Angles are shown in degrees, as in every other figure of blowout.
UNITS = [("_radps", "deg/s", DEG), ("_rad", "deg", DEG), ("_mps", "m/s", 1.0),
         ("_Nmps", "N m/s", 1.0), ("_Nms", "N m s", 1.0), ("_Nm", "N m", 1.0),
         ("_deg", "deg", 1.0), ("_m", "m", 1.0), ("_s", "s", 1.0), ("_N", "N", 1.0)]
# Metrics whose sign is a direction (left / right): a diverging colour map centred on 0.
SIGNED_METRICS = {"y_end_m", "psi_end_rad", "lateral_offset_end_m", "heading_error_end_rad"}


class PlotError(Exception):
    """Bad input: one line, exit code 2."""


def unit_of(key):
    """(unit shown, factor from the column's values to the shown ones); ("", 1) for a
    column without a unit suffix."""
    for suffix, unit, factor in UNITS:
        if key.endswith(suffix):
            return unit, factor
    return "", 1.0


def name_of(key):
    """A column's name on the figure: from NAMES, else the key without its unit suffix."""
    if key in NAMES:
        return NAMES[key]
    for suffix, _, _ in UNITS:
        if key.endswith(suffix):
            return key[:-len(suffix)]
    return key


def label(key):
    """An axis label: the column's name and its shown unit."""
    unit, _ = unit_of(key)
    return "%s (%s)" % (name_of(key), unit) if unit else name_of(key)


def shown(key, value):
    """A value of a column in the figure's unit (angles in degrees)."""
    return value * unit_of(key)[1]


def value_label(key, text):
    """One value of a varied key, as a legend or a panel title says it: "no control",
    "blow-out onset = 1 s"."""
    if key == "controller.type":
        return controller_name(text)
    unit, _ = unit_of(key)
    v = as_number(text)
    text = text if math.isnan(v) else "%.4g" % shown(key, v)
    return "%s = %s%s" % (name_of(key), text, " " + unit if unit else "")


def threshold_label(key, value):
    """The threshold line's legend entry, in the figure's unit (and the column's when the
    two differ, as the threshold is given in the column's)."""
    unit, factor = unit_of(key)
    text = "threshold %.3g%s" % (shown(key, value), " " + unit if unit else "")
    if factor != 1.0:
        text += " (%.3g in %s)" % (value, key)
    return text


def sweep_title(name, a, cases, failed):
    """What is shown against what was swept ("METRIC against X [and Y], per SPLIT"), and on
    a second line the sweep's name and its number of cases."""
    what = "%s against %s" % (name_of(a.metric), name_of(a.x))
    if a.y:
        what = "%s over %s and %s" % (name_of(a.metric), name_of(a.x), name_of(a.y))
    if a.split:
        what += ", per %s" % name_of(a.split)
    counted = "%d cases%s" % (cases, ", %d failed" % failed if failed else "")
    return "%s\n%s%s" % (what, "sweep %s, " % name if name else "", counted)


def as_number(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def is_log_spaced(values):
    """True for at least three distinct positive values in a geometric progression that is
    not also an arithmetic one (e.g. 1e-5, 1e-4, 1e-3)."""
    v = sorted({float(x) for x in values if not math.isnan(float(x))})
    if len(v) < 3 or v[0] <= 0:
        return False
    d, r = np.diff(v), np.diff(np.log(v))
    return bool(np.allclose(r, r[0], rtol=1e-6) and not np.allclose(d, d[0], rtol=1e-6))


def color_scale(metric, values):
    """(colour map, norm) spanning the data: diverging and centred on 0 for a signed metric
    or data of both signs, sequential from the smallest to the largest value otherwise."""
    v = np.asarray([x for x in values if not math.isnan(x)], dtype=float)
    if v.size == 0:
        return "viridis", mcolors.Normalize(0.0, 1.0)
    lo, hi = float(v.min()), float(v.max())
    if metric in SIGNED_METRICS or (lo < 0 < hi):
        m = max(abs(lo), abs(hi)) or 1.0
        return "RdBu_r", mcolors.TwoSlopeNorm(vmin=-m, vcenter=0.0, vmax=m)
    if lo == hi:
        lo, hi = lo - 0.5 * (abs(lo) or 1.0), hi + 0.5 * (abs(hi) or 1.0)
    return "viridis", mcolors.Normalize(lo, hi)


def varied_keys(directory, header):
    """(grid keys, random keys) of a sweep's results: from its sweep file when sweep.json
    names one that can be read, else the columns between case and the metrics, a column
    being a random draw when no two rows share its value."""
    columns = header[1:]
    try:
        with open(os.path.join(directory, "sweep.json")) as f:
            manifest = json.load(f)
        columns = manifest.get("columns", columns)
        with open(manifest["file"], "rb") as f:
            sweep = tomllib.load(f)
        grid = [k for k in columns if k in sweep.get("grid", {})]
        return grid, [k for k in columns if k not in grid]
    except (OSError, KeyError, ValueError, TypeError):
        return None, columns


def split_values(key, rows):
    """The values of the split key in the order they are drawn: numbers by value (not as
    text: 9.5 before 10), controllers in the order of tools/plot_style.py."""
    values = {r[key] for r in rows}
    if key == "controller.type":
        known = list(CONTROLLER_STYLES)
        return sorted(values, key=lambda v: (known.index(v) if v in known else len(known), v))
    return sorted(values, key=lambda v: (1, 0.0, v) if math.isnan(as_number(v))
                  else (0, as_number(v), v))


def sweep_name(directory):
    """The sweep's name (sweep.json), or None when it cannot be read."""
    try:
        with open(os.path.join(directory, "sweep.json")) as f:
            return json.load(f).get("sweep")
    except (OSError, ValueError, AttributeError):
        return None


def split_varied(rows, grid, candidates):
    """Splits unknown varied columns into grid keys and random draws by their values."""
    if grid is not None:
        return grid, candidates
    g, r = [], []
    for k in candidates:
        values = [row[k] for row in rows]
        (r if len(set(values)) == len(values) and len(values) > 1 else g).append(k)
    return g, r


def parse_where(items, rows):
    """--where KEY=VALUE pairs as (key, value text) after checking the key exists."""
    out = []
    for item in items or []:
        if "=" not in item:
            raise PlotError("--where %r: expected KEY=VALUE, e.g. --where blowout.onset_s=1.0" % item)
        k, v = item.split("=", 1)
        if rows and k not in rows[0]:
            raise PlotError("--where %s: no column %r; columns: %s" % (item, k, ", ".join(rows[0])))
        out.append((k, v))
    return out


def matches(row, key, value):
    a, b = as_number(row[key]), as_number(value)
    return a == b if not (math.isnan(a) or math.isnan(b)) else row[key] == value


def select(rows, grid, plotted, where, average):
    """The rows to plot and a note for the title. A grid key with several values that is
    neither plotted nor fixed by --where is refused unless --average is given."""
    for k, v in where:
        kept = [r for r in rows if matches(r, k, v)]
        if not kept:
            values = sorted({r[k] for r in rows}, key=lambda t: (as_number(t), t))
            raise PlotError("--where %s=%s: no case has this value; values: %s" %
                            (k, v, ", ".join(values)))
        rows = kept
    fixed = {k for k, _ in where}
    loose = [k for k in grid if k not in plotted and k not in fixed and
             len({r[k] for r in rows}) > 1]
    notes = ["%s = %s" % (k, v) for k, v in where]
    if loose and not average:
        hints = "; ".join("%s (values: %s)" % (k, ", ".join(
            sorted({r[k] for r in rows}, key=lambda t: (as_number(t), t)))) for k in loose)
        raise PlotError("grid keys not plotted would be averaged: %s. Pick a slice with --where "
                        "KEY=VALUE, plot them (--split, --y), or average them with --average"
                        % hints)
    if loose:
        notes.append("mean over " + ", ".join(loose))
    return rows, notes


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="plot_sweep.py", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", help="a sweep's output directory (results.csv, sweep.json)")
    ap.add_argument("--x", required=True, help="varied key on the x axis")
    ap.add_argument("--y", help="varied key on the y axis (heat map); none: a line plot")
    ap.add_argument("--split", help="one panel (heat map) or line per value of this key")
    ap.add_argument("--metric", default="max_lateral_deviation_m", help="the metric to plot")
    ap.add_argument("--threshold", type=float,
                    help="a horizontal line (line plot) or contour (heat map; a panel whose "
                    "values all lie on one side says so in its title), in the metric's "
                    "unit in results.csv (rad/s for peak_yaw_rate_radps: drawn in deg/s)")
    ap.add_argument("--where", action="append", metavar="KEY=VALUE",
                    help="plot only the cases with this value of a key (repeatable)")
    ap.add_argument("--average", action="store_true",
                    help="average over the grid keys that are not plotted (said in the title)")
    ap.add_argument("--out", help="output PNG (default DIR/<metric>.png)")
    return ap.parse_args(argv[1:])


def threshold_side(values, level):
    """None when the contour at `level` crosses these values (some below it and some above
    it: matplotlib draws a level only strictly inside the values' range); else where all
    of them lie, "below", "at or below", "at", "at or above" or "above"; or "" when no
    value is finite: the panels where a contour has no line, which matplotlib would only
    warn of."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return ""
    lo, hi = v.min(), v.max()
    if lo < level < hi:
        return None
    if lo == hi == level:
        return "at"
    if hi <= level:
        return "below" if hi < level else "at or below"
    return "above" if lo > level else "at or above"


def finish_panel(fig, ax, im, a, group, xs, ys, side):
    """A heat-map panel's axes, title and colour bar. side: where all its values lie
    against --threshold when it draws no contour (said in the title), else None."""
    if is_log_spaced(xs):
        ax.set_xscale("log")
    if is_log_spaced(ys):
        ax.set_yscale("log")
    ax.set_xlabel(label(a.x))
    ax.set_ylabel(label(a.y))
    panel = value_label(a.split, group) if a.split else ""
    if side:  # no contour to draw: say so instead of leaving the reader to guess
        note = "all %s the threshold %.3g" % (side, shown(a.metric, a.threshold))
        panel = panel + "\n(" + note + ")" if panel else note
    ax.set_title(panel)
    fig.colorbar(im, ax=ax, label=label(a.metric))


def main(argv):
    a = parse_args(argv)
    path = os.path.join(a.dir, "results.csv")
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            rows = list(reader)
            header = reader.fieldnames or []
    except OSError as e:
        raise PlotError("%s: cannot read: %s" % (path, e.strerror))
    if not rows:
        raise PlotError("%s has no rows" % path)
    for key in [a.x, a.y, a.split, a.metric]:
        if key and key not in rows[0]:
            raise PlotError("no column %r in %s; columns: %s" % (key, path, ", ".join(rows[0])))
    grid, candidates = varied_keys(a.dir, header[:header.index("stop_time_s")]
                                   if "stop_time_s" in header else header)
    ok = [r for r in rows if r["status"] == "ok"]
    failed = len(rows) - len(ok)
    grid, drawn = split_varied(ok, grid, [k for k in candidates if k != "case"])
    plotted = {k for k in (a.x, a.y, a.split) if k}
    ok, notes = select(ok, grid, plotted, parse_where(a.where, ok), a.average)
    draws = [k for k in drawn if k not in plotted]
    groups = split_values(a.split, ok) if a.split else [None]

    scattered = [k for k in (a.x, a.y) if k and k in drawn]  # a case a point
    title = sweep_title(sweep_name(a.dir), a, len(rows), failed)
    if draws and not scattered:
        per = collections.Counter(tuple(r[k] for k in plotted) for r in ok).values()
        lo, hi = min(per, default=0), max(per, default=0)
        # (fewer where draws failed: then the range, not a rounded mean count)
        notes.append("mean of %s random draw%s of %s"
                     % (lo if lo == hi else "%d to %d" % (lo, hi), "" if hi == 1 else "s",
                        ", ".join(draws)))
    if scattered:
        notes.append("each point a case (%s drawn at random)" % ", ".join(scattered))
    if notes:
        title += "\n" + "; ".join(notes)
    if a.y and scattered:
        fig, axes = plt.subplots(1, len(groups), figsize=(5.5 * len(groups), 4.8), squeeze=False)
        pts = [[(shown(a.x, as_number(r[a.x])), shown(a.y, as_number(r[a.y])),
                 shown(a.metric, as_number(r[a.metric])))
                for r in ok if not a.split or r[a.split] == g] for g in groups]
        cmap, norm = color_scale(a.metric, [p[2] for ps in pts for p in ps])
        for ax, g, ps in zip(axes[0], groups, pts):
            x, y, v = (np.array([p[i] for p in ps], dtype=float) for i in range(3))
            im = ax.scatter(x, y, c=v, cmap=cmap, norm=norm, s=18, edgecolors="none")
            side = None
            if a.threshold is not None and len(ps) >= 3:
                level = shown(a.metric, a.threshold)
                side = threshold_side(v, level)
                if side is None:
                    cs = ax.tricontour(x, y, v, levels=[level], colors="k", linewidths=1.2)
                    ax.clabel(cs, fmt="%.3g")
            finish_panel(fig, ax, im, a, g, sorted(set(x)), sorted(set(y)), side)
    elif a.y:
        fig, axes = plt.subplots(1, len(groups), figsize=(5.5 * len(groups), 4.8), squeeze=False)
        xs = sorted({shown(a.x, as_number(r[a.x])) for r in ok})
        ys = sorted({shown(a.y, as_number(r[a.y])) for r in ok})
        grids = []
        for g in groups:
            acc = defaultdict(list)
            for r in ok:
                if a.split and r[a.split] != g:
                    continue
                acc[(shown(a.x, as_number(r[a.x])), shown(a.y, as_number(r[a.y])))].append(
                    shown(a.metric, as_number(r[a.metric])))
            grid_v = np.full((len(ys), len(xs)), np.nan)
            for (x, y), v in acc.items():
                grid_v[ys.index(y), xs.index(x)] = np.nanmean(v)
            grids.append(grid_v)
        cmap, norm = color_scale(a.metric, [v for gv in grids for v in gv.flat])
        for ax, g, grid_v in zip(axes[0], groups, grids):
            im = ax.pcolormesh(xs, ys, grid_v, shading="nearest", cmap=cmap, norm=norm)
            side = None
            if a.threshold is not None and len(xs) > 1 and len(ys) > 1:
                level = shown(a.metric, a.threshold)
                side = threshold_side(grid_v, level)
                if side is None:  # the threshold crosses the panel's values: draw it
                    cs = ax.contour(xs, ys, grid_v, levels=[level], colors="w", linewidths=1.5)
                    ax.clabel(cs, fmt="%.3g")
            finish_panel(fig, ax, im, a, g, xs, ys, side)
    else:
        fig, ax = plt.subplots(figsize=(8, 5.3))
        for i, g in enumerate(groups):
            acc = defaultdict(list)
            for r in ok:
                if a.split and r[a.split] != g:
                    continue
                acc[shown(a.x, as_number(r[a.x]))].append(shown(a.metric, as_number(r[a.metric])))
            xs = sorted(acc)
            mean = [np.nanmean(acc[x]) for x in xs]
            st = controller_style(g) if a.split == "controller.type" else group_style(i)
            if scattered:  # the cases as markers: no line through draws
                st = dict(st, ls="none")
            line, = ax.plot(xs, mean, marker="o", ms=3,
                            label=value_label(a.split, g) if a.split else None, **st)
            if any(len(acc[x]) > 1 for x in xs):
                ax.fill_between(xs, [np.nanmin(acc[x]) for x in xs], [np.nanmax(acc[x]) for x in xs],
                                color=line.get_color(), alpha=0.2)
        if is_log_spaced([as_number(r[a.x]) for r in ok]):
            ax.set_xscale("log")
        if a.threshold is not None:
            ax.axhline(shown(a.metric, a.threshold), color="k", ls="--", lw=1,
                       label=threshold_label(a.metric, a.threshold))
        ax.set_xlabel(label(a.x))
        ax.set_ylabel(label(a.metric))
        ax.grid(alpha=0.3)
        if a.split or a.threshold is not None:
            ax.legend()
    fig.suptitle(title)
    fig.tight_layout()
    out = a.out or os.path.join(a.dir, a.metric + ".png")
    save(fig, out)
    print(out)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv))
    except PlotError as e:
        print("plot_sweep: error: %s" % e, file=sys.stderr)
        sys.exit(2)
