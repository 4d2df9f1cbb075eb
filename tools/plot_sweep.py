#!/usr/bin/python3
"""Plots a sweep's results.csv (from `blowout sweep`).

Heat map of a metric over two varied keys, one panel per value of --split:
  /usr/bin/python3 tools/plot_sweep.py DIR --x initial.speed_mps --y blowout.onset_s \\
      --split controller.type --metric max_lateral_deviation_m
A metric against one varied key, one line per value of --split (and a threshold line):
  /usr/bin/python3 tools/plot_sweep.py DIR --x initial.speed_mps --split controller.type \\
      --metric max_lateral_deviation_m --threshold 0.975
Cases that share the plotted keys (random draws) are averaged; the line plot also shades
their range. Failed cases are left out and counted in the title. Writes DIR/<metric>.png
unless --out says otherwise.
"""
import argparse
import csv
import math
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

LABELS = {
    "initial.speed_mps": "initial speed (m/s)",
    "blowout.onset_s": "blow-out onset (s)",
    "max_lateral_deviation_m": "max lateral deviation (m)",
    "path_after_blowout_m": "path after blow-out (m)",
    "peak_yaw_rate_radps": "peak yaw rate (rad/s)",
    "psi_end_rad": "final heading (rad)",
    "stop_time_s": "stop time (s)",
}


def label(key):
    return LABELS.get(key, key)


def as_number(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir")
    ap.add_argument("--x", required=True, help="varied key on the x axis")
    ap.add_argument("--y", help="varied key on the y axis (heat map); none: a line plot")
    ap.add_argument("--split", help="one panel (heat map) or line per value of this key")
    ap.add_argument("--metric", default="max_lateral_deviation_m")
    ap.add_argument("--threshold", type=float, help="a horizontal line (line plot) or contour (heat map)")
    ap.add_argument("--out", help="output PNG (default DIR/<metric>.png)")
    a = ap.parse_args(argv[1:])

    path = os.path.join(a.dir, "results.csv")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit("plot_sweep: %s has no rows" % path)
    for key in [a.x, a.y, a.split, a.metric]:
        if key and key not in rows[0]:
            sys.exit("plot_sweep: no column %r in %s; columns: %s" % (key, path, ", ".join(rows[0])))
    ok = [r for r in rows if r["status"] == "ok"]
    failed = len(rows) - len(ok)
    groups = sorted({r[a.split] for r in ok}) if a.split else [None]

    title = "%s (%d cases%s)" % (label(a.metric), len(rows), ", %d failed" % failed if failed else "")
    if a.y:
        fig, axes = plt.subplots(1, len(groups), figsize=(5.5 * len(groups), 4.6), squeeze=False)
        xs = sorted({as_number(r[a.x]) for r in ok})
        ys = sorted({as_number(r[a.y]) for r in ok})
        values = [[as_number(r[a.metric]) for r in ok if (not a.split or r[a.split] == g)] for g in groups]
        vmax = max((v for vs in values for v in vs if not math.isnan(v)), default=1.0)
        for ax, g in zip(axes[0], groups):
            acc = defaultdict(list)
            for r in ok:
                if a.split and r[a.split] != g:
                    continue
                acc[(as_number(r[a.x]), as_number(r[a.y]))].append(as_number(r[a.metric]))
            grid = np.full((len(ys), len(xs)), np.nan)
            for (x, y), v in acc.items():
                grid[ys.index(y), xs.index(x)] = np.nanmean(v)
            im = ax.pcolormesh(xs, ys, grid, shading="nearest", vmin=0.0, vmax=vmax, cmap="viridis")
            if a.threshold is not None and len(xs) > 1 and len(ys) > 1:
                cs = ax.contour(xs, ys, grid, levels=[a.threshold], colors="w", linewidths=1.5)
                ax.clabel(cs, fmt="%.3g")
            ax.set_xlabel(label(a.x))
            ax.set_ylabel(label(a.y))
            ax.set_title("%s = %s" % (a.split, g) if a.split else "")
            fig.colorbar(im, ax=ax, label=label(a.metric))
    else:
        fig, ax = plt.subplots(figsize=(8, 5))
        for g in groups:
            acc = defaultdict(list)
            for r in ok:
                if a.split and r[a.split] != g:
                    continue
                acc[as_number(r[a.x])].append(as_number(r[a.metric]))
            xs = sorted(acc)
            mean = [np.nanmean(acc[x]) for x in xs]
            line, = ax.plot(xs, mean, marker="o", ms=3, label="%s = %s" % (a.split, g) if a.split else None)
            if any(len(acc[x]) > 1 for x in xs):
                ax.fill_between(xs, [np.nanmin(acc[x]) for x in xs], [np.nanmax(acc[x]) for x in xs],
                                color=line.get_color(), alpha=0.2)
        if a.threshold is not None:
            ax.axhline(a.threshold, color="k", ls="--", lw=1, label="threshold %.3g" % a.threshold)
        ax.set_xlabel(label(a.x))
        ax.set_ylabel(label(a.metric))
        ax.grid(alpha=0.3)
        ax.legend()
    fig.suptitle(title)
    fig.tight_layout()
    out = a.out or os.path.join(a.dir, a.metric + ".png")
    tmp = out + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, out)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
