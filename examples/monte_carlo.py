#!/usr/bin/python3
"""A Monte-Carlo study of blow-outs: the burst wheel, the onset time and the initial speed
drawn at random, each draw run without control and with the paper's sliding-mode
controller (on Python threads: a run releases the GIL). Prints how often the car leaves
its lane and draws the histogram of the peak lateral deviation.

Usage: PYTHONPATH=build/python /usr/bin/python3 examples/monte_carlo.py [OUT_DIR] [--samples N]
Writes OUT_DIR/monte_carlo.png (default OUT_DIR: a new temporary directory).
"""
import argparse
import os
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import blowout  # noqa: E402

CONTROLLERS = {"none": dict(color="#c0392b", label="no control"),
               "smc": dict(color="#2471a3", label="paper SMC")}


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", nargs="?", help="output directory (default: a new temporary one)")
    ap.add_argument("--samples", type=int, default=150, help="random draws (default 150)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="threads")
    a = ap.parse_args(argv[1:])
    out = a.out or tempfile.mkdtemp(prefix="blowout-mc-")
    os.makedirs(out, exist_ok=True)

    rng = np.random.default_rng(a.seed)
    draws = [{"blowout.wheel": str(rng.choice(["FL", "FR", "RL", "RR"])),
              "blowout.onset_s": float(rng.uniform(0.5, 2.0)),
              "initial.speed_mps": float(rng.uniform(20.0, 35.0))} for _ in range(a.samples)]
    cases = [dict(d, **{"controller.type": c}) for d in draws for c in CONTROLLERS]
    base = blowout.defaults()  # the paper configuration: driver braking from 1.5 s
    with ThreadPoolExecutor(max_workers=a.jobs) as pool:
        results = list(pool.map(lambda o: blowout.run(base, o, timeseries=False).metrics, cases))

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.8))
    bins = np.linspace(0.0, max(m["max_lateral_deviation_m"] for m in results) * 1.02, 30)
    for c, style in CONTROLLERS.items():
        dev = np.array([m["max_lateral_deviation_m"] for o, m in zip(cases, results)
                        if o["controller.type"] == c])
        exits = np.mean(dev > 0.975)
        print("%-10s lane exit in %4.1f %% of %d draws; max lateral deviation median %.3f m, "
              "95th percentile %.3f m" % (style["label"], 100 * exits, len(dev), np.median(dev),
                                          np.percentile(dev, 95)))
        ax.hist(dev, bins=bins, alpha=0.6, color=style["color"],
                label="%s (lane exit %.0f %%)" % (style["label"], 100 * exits))
        for w, mk in zip(["FL", "FR", "RL", "RR"], "o^sv"):
            sel = [(o["initial.speed_mps"], m["max_lateral_deviation_m"]) for o, m in zip(cases, results)
                   if o["controller.type"] == c and o["blowout.wheel"] == w]
            if sel:
                v, d = np.array(sel).T
                bx.plot(v * 3.6, d, mk, color=style["color"], ms=4, alpha=0.7,
                        label="%s, %s burst" % (style["label"], w))
    for x in (ax,):
        x.axvline(0.975, color="k", ls="--", lw=0.8)
    bx.axhline(0.975, color="k", ls="--", lw=0.8)
    ax.set_xlabel("max lateral deviation (m)")
    ax.set_ylabel("draws")
    ax.legend()
    bx.set_xlabel("initial speed (km/h)")
    bx.set_ylabel("max lateral deviation (m)")
    bx.legend(fontsize=7, ncol=2)
    bx.grid(alpha=0.3)
    fig.suptitle("%d random blow-outs (wheel, onset 0.5-2 s, speed 72-126 km/h), driver braking"
                 % a.samples)
    fig.tight_layout()
    png = os.path.join(out, "monte_carlo.png")
    fig.savefig(png, dpi=100)
    print(png)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
