#!/usr/bin/python3
"""The Python module's per-run overhead over the C++ run (docs/performance.md).

For the paper SMC case (FL burst, driver braking, the C++ benchmark's BM_PaperRunSmc),
without and with the timeseries: the C++ loop (simulate() N times inside the module, no
Python in between) against N calls of blowout.run() from Python, the scenario given as
overrides of the paper configuration (None: the paper configuration), as the paper's
scenario file scenarios/paper/fl-brake-smc.toml (read and validated every run) and as a
full dict (blowout.defaults()). Times are
the calling thread's CPU time (time.thread_time: the C++ loop runs on that thread too),
so that other processes on a busy machine count less; rounds alternate between the
ways, and the best round of each counts.

Usage: PYTHONPATH=build/python /usr/bin/python3 bench/bench_python.py [--runs N] [--rounds R]
"""
import argparse
import os
import sys
import time

import blowout
from blowout import _core

OVERRIDES = {"controller.type": "smc"}
PAPER_FILE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenarios", "paper",
                          "fl-brake-smc.toml")


def cpp(record, n):
    t0 = time.thread_time()
    _core.run_loop(None, ["controller.type=smc"], record, n)
    return (time.thread_time() - t0) / n


def python(scenario, record, n):
    overrides = None if isinstance(scenario, str) else OVERRIDES
    t0 = time.thread_time()
    for _ in range(n):
        r = blowout.run(scenario, overrides, timeseries=record)
        if record:
            r.timeseries["y_m"]  # the dict of arrays is built on first use: count it
    return (time.thread_time() - t0) / n


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=200, help="runs per round (default 200)")
    ap.add_argument("--rounds", type=int, default=5, help="rounds (default 5)")
    a = ap.parse_args(argv[1:])
    full = blowout.defaults()
    rows = []
    for record in (False, True):
        ways = {"C++ loop": lambda: cpp(record, a.runs),
                "run(None, overrides)": lambda: python(None, record, a.runs),
                "run(paper file)": lambda: python(PAPER_FILE, record, a.runs),
                "run(dict, overrides)": lambda: python(full, record, a.runs)}
        best = dict.fromkeys(ways, float("inf"))
        for _ in range(a.rounds):
            for name, f in ways.items():
                best[name] = min(best[name], f())
        ref = best["C++ loop"]
        for name, t in best.items():
            rows.append((("timeseries" if record else "metrics only"), name, t * 1e3,
                         100.0 * (t - ref) / ref))
    print("paper SMC run, %d runs x %d rounds, best round" % (a.runs, a.rounds))
    print("%-13s %-22s %11s %10s" % ("recording", "how", "CPU ms/run", "overhead"))
    for rec, name, ms, ov in rows:
        print("%-13s %-22s %11.3f %9.1f%%" % (rec, name, ms, ov))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
