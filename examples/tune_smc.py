#!/usr/bin/python3
"""Tunes the sliding-mode controller of the paper's rear-left blow-out with scipy.optimize:
the switching gain controller.gain_k and the boundary layer controller.boundary_layer that
minimise the peak lateral deviation (max_lateral_deviation_m) while the control torque
does not chatter more than a limit.

Chatter is computed here from the timeseries: the total variation of the control brake
torques, sum over the wheels of sum |T(t+dt) - T(t)| over the columns Tctrl_*_Nm (N m).

Usage: PYTHONPATH=build/python /usr/bin/python3 examples/tune_smc.py [OUT_DIR] [--chatter-limit NM]
Writes OUT_DIR/tune_smc.png (default OUT_DIR: a new temporary directory).
"""
import argparse
import os
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.optimize import minimize  # noqa: E402

import blowout  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
SCENARIO = os.path.join(HERE, "..", "scenarios", "paper", "rl-brake-smc.toml")
CONTROL_COLUMNS = [c for c in blowout.COLUMNS if c.startswith("Tctrl_")]


def chatter(ts):
    """Total variation of the control torques, N m."""
    return float(sum(np.abs(np.diff(ts[c])).sum() for c in CONTROL_COLUMNS))


def evaluate(base, k, phi):
    r = blowout.run(base, {"controller.gain_k": k, "controller.boundary_layer": phi})
    return r.metrics["max_lateral_deviation_m"], chatter(r.timeseries), r


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", nargs="?", help="output directory (default: a new temporary one)")
    ap.add_argument("--chatter-limit", type=float, default=1000.0,
                    help="largest total variation of the control torques, N m (default 1000)")
    a = ap.parse_args(argv[1:])
    out = a.out or tempfile.mkdtemp(prefix="blowout-tune-")
    os.makedirs(out, exist_ok=True)
    base = blowout.load(SCENARIO)
    k0, phi0 = base["controller"]["gain_k"], base["controller"]["boundary_layer"]

    # Minimise in log space (both positive); a chatter above the limit costs its excess.
    evaluations = []

    def cost(p):
        k, phi = np.exp(p)
        dev, ch, _ = evaluate(base, k, phi)
        evaluations.append((k, phi, dev, ch))
        return dev + 10.0 * max(0.0, ch / a.chatter_limit - 1.0)

    res = minimize(cost, np.log([k0, phi0]), method="Nelder-Mead",
                   options=dict(maxfev=60, xatol=0.02, fatol=1e-4, initial_simplex=np.log(
                       [[k0, phi0], [2 * k0, phi0], [k0, 2 * phi0]])))
    k1, phi1 = np.exp(res.x)
    dev0, ch0, r0 = evaluate(base, k0, phi0)
    dev1, ch1, r1 = evaluate(base, k1, phi1)
    print("paper gains: gain_k = %.3g rad/s^2, boundary_layer = %.3g rad/s: max lateral deviation "
          "%.3f m, chatter %.0f N m" % (k0, phi0, dev0, ch0))
    print("tuned:       gain_k = %.3g rad/s^2, boundary_layer = %.3g rad/s: max lateral deviation "
          "%.3f m, chatter %.0f N m (limit %.0f; %d runs)" % (k1, phi1, dev1, ch1, a.chatter_limit,
                                                               len(evaluations)))

    # The landscape around the optimum, the evaluated points and the two runs.
    ks = np.geomspace(0.25 * min(k0, k1), 4 * max(k0, k1), 9)
    phis = np.geomspace(0.25 * min(phi0, phi1), 4 * max(phi0, phi1), 9)
    dev = np.empty((len(phis), len(ks)))
    cht = np.empty_like(dev)
    for i, phi in enumerate(phis):
        for j, k in enumerate(ks):
            dev[i, j], cht[i, j], _ = evaluate(base, k, phi)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(13, 5))
    im = ax.pcolormesh(ks, phis, dev, shading="nearest", cmap="viridis")
    fig.colorbar(im, ax=ax, label="max lateral deviation (m)")
    cs = ax.contour(ks, phis, cht, levels=[a.chatter_limit], colors="w", linewidths=1.5)
    ax.clabel(cs, fmt="chatter %.0f N m")
    e = np.array(evaluations)
    ax.plot(e[:, 0], e[:, 1], ".", color="0.8", ms=4, label="evaluated by Nelder-Mead")
    ax.plot([k0], [phi0], "o", color="#c0392b", label="paper gains")
    ax.plot([k1], [phi1], "*", color="#f1c40f", ms=14, label="tuned")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("controller.gain_k (rad/s²)")
    ax.set_ylabel("controller.boundary_layer (rad/s)")
    ax.legend(fontsize=8)
    for r, lab, st in ((r0, "paper gains", dict(color="#c0392b")), (r1, "tuned", dict(color="#2471a3"))):
        bx.plot(r.timeseries["t_s"], r.timeseries["y_m"], label=lab, **st)
    bx.axhline(0.975, color="k", ls="--", lw=0.8)
    bx.set_xlabel("time t (s)")
    bx.set_ylabel("lateral deviation Y (m)")
    bx.grid(alpha=0.3)
    bx.legend()
    fig.suptitle("SMC tuning, rear-left blow-out, driver braking (chatter limit %.0f N m)" % a.chatter_limit)
    fig.tight_layout()
    png = os.path.join(out, "tune_smc.png")
    fig.savefig(png, dpi=100)
    print(png)
    # The tuned gains respect the limit and do no worse than the paper's (when those do).
    if ch1 > a.chatter_limit * 1.001 or (ch0 <= a.chatter_limit and dev1 > dev0):
        print("tune_smc: the optimisation did not improve on the paper gains", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
