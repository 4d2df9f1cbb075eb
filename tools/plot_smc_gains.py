#!/usr/bin/python3
"""The SMC gains sweep (scenarios/sweeps/smc-gains.toml): the max lateral deviation and the
control chatter over the switching gain k and the boundary layer Phi, side by side.

Usage: /usr/bin/python3 tools/plot_smc_gains.py DIR [--out FILE.png]
  DIR: the sweep's output directory (its results.csv); FILE.png defaults to DIR/smc-gains.png.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402
import numpy as np  # noqa: E402

K, PHI = "controller.gain_k", "controller.boundary_layer"


def main(argv):
    args = argv[1:]
    out = None
    if "--out" in args:
        i = args.index("--out")
        if i + 1 >= len(args):
            print(__doc__, file=sys.stderr)
            return 2
        out = args[i + 1]
        del args[i:i + 2]
    if len(args) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    path = os.path.join(args[0], "results.csv")
    try:
        with open(path) as f:
            rows = [r for r in csv.DictReader(f) if r["status"] == "ok"]
    except OSError as e:
        print("plot_smc_gains: %s: %s" % (path, e.strerror), file=sys.stderr)
        return 2
    if not rows or K not in rows[0] or PHI not in rows[0]:
        print("plot_smc_gains: %s: no ok rows with columns %s and %s" % (path, K, PHI),
              file=sys.stderr)
        return 2
    ks = sorted({float(r[K]) for r in rows})
    phis = sorted({float(r[PHI]) for r in rows})
    dev = np.full((len(phis), len(ks)), np.nan)
    cht = np.full((len(phis), len(ks)), np.nan)
    for r in rows:
        i, j = phis.index(float(r[PHI])), ks.index(float(r[K]))
        dev[i, j] = float(r["max_lateral_deviation_m"])
        cht[i, j] = float(r["control_chatter_Nmps"])
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    for ax, z, title, unit in [(axes[0], dev, "max lateral deviation", "m"),
                               (axes[1], cht, "control chatter", "N m/s")]:
        cmap = plt.get_cmap("viridis").copy()
        cmap.set_bad("0.85")  # 0 on the log scale: no control torque at all
        im = ax.imshow(np.ma.masked_less_equal(z, 0.0), origin="lower", aspect="auto", cmap=cmap,
                       norm=LogNorm(vmin=np.nanmin(z[z > 0]), vmax=np.nanmax(z)))
        for i in range(len(phis)):
            for j in range(len(ks)):
                if np.isfinite(z[i, j]):
                    ax.text(j, i, "%.3g" % z[i, j], ha="center", va="center", fontsize=7,
                            color="w" if z[i, j] > 0 else "k")
        ax.set_xticks(range(len(ks)), ["%g" % k for k in ks])
        ax.set_yticks(range(len(phis)), ["%g" % p for p in phis])
        ax.set_xlabel("switching gain k (rad/s²)")
        ax.set_ylabel("boundary layer Φ (rad/s)")
        ax.set_title("%s (%s)" % (title, unit))
        fig.colorbar(im, ax=ax, label=unit)
    fig.suptitle("Paper SMC, FL burst while braking: the gains against the drift and the chatter")
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    out = out or os.path.join(args[0], "smc-gains.png")
    tmp = out + ".tmp.png"
    fig.savefig(tmp, dpi=100)
    os.replace(tmp, out)
    print("wrote %s" % out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
