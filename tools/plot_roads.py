#!/usr/bin/python3
"""Draws the roads of some runs: each run directory's road.csv (the centre line and the
lane edges), with the CG's path from its timeseries.csv.

Usage: /usr/bin/python3 tools/plot_roads.py OUT.png RUN_DIR [RUN_DIR ...]
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(argv):
    if len(argv) < 3 or argv[1] in ("-h", "--help"):
        print(__doc__, file=sys.stderr)
        return 2 if len(argv) < 3 else 0
    out, dirs = argv[1], argv[2:]
    fig, axes = plt.subplots(len(dirs), 1, figsize=(11, 3.2 * len(dirs)), squeeze=False)
    for ax, d in zip(axes[:, 0], dirs):
        road = np.genfromtxt(os.path.join(d, "road.csv"), delimiter=",", names=True)
        ts = np.genfromtxt(os.path.join(d, "timeseries.csv"), delimiter=",", names=True)
        keep = road["x_m"] <= np.max(ts["x_m"]) + 10.0
        r = road[keep]
        ax.fill(np.concatenate([r["left_x_m"], r["right_x_m"][::-1]]),
                np.concatenate([r["left_y_m"], r["right_y_m"][::-1]]), color="0.92")
        ax.plot(r["left_x_m"], r["left_y_m"], color="k", lw=1.0)
        ax.plot(r["right_x_m"], r["right_y_m"], color="k", lw=1.0)
        ax.plot(r["x_m"], r["y_m"], color="0.5", lw=0.8, ls="--", label="centre line")
        ax.plot(ts["x_m"], ts["y_m"], color="#c0392b", lw=1.4, label="CG path")
        # Where the curvature changes: the road's shape, in s.
        for s_mark in (0, 50, 100, 150, 200):
            if s_mark > r["s_m"].max():
                continue
            i = np.argmin(np.abs(r["s_m"] - s_mark))
            ax.plot(r["x_m"][i], r["y_m"][i], "k|", ms=10)
            ax.annotate("s = %d m" % s_mark, (r["x_m"][i], r["y_m"][i]), fontsize=7,
                        xytext=(2, -12), textcoords="offset points")
        ax.set_title(os.path.basename(os.path.normpath(d)), fontsize=10)
        ax.set_xlabel("X (m)")
        ax.set_ylabel("Y (m)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
