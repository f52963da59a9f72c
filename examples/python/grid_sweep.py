#!/usr/bin/python3
"""A sweep's grid written as a Python list and run by the sweep driver (examples/paper_sweep):
sweep.run_grid runs each grid point through rheodem.incline.run in a worker process
(engine="module"), two at a time, in a sweep directory that it can resume (finished runs are
kept, interrupted ones continue from their checkpoints: run the script again); prints mu and I.

  PYTHONPATH=build/python/rheodem_module /usr/bin/python3 examples/python/grid_sweep.py --dir out/grid_sweep
      [--angles 22 24 26] [--restitution 0.6] [--small] [-j 2]

--small: a 6 d x 6 d layer of 6 d and 0.1 s of measurement (seconds, not minutes; not steady).
Then `examples/paper_sweep/sweep.py collect --dir DIR` (and `figures`) work on the directory.
"""
import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "paper_sweep"))
import sweep  # noqa: E402

SMALL = dict(lx=6, ly=6, H=6, tilt_duration=0.1, max_transient=0.3, measure=0.1)
PAPER = dict(lx=20, ly=20, H=20, measure=2)


def fmt(x):
    return "    nan" if x is None else "%7.4f" % x  # (null in a summary: no value, e.g. no bulk slab)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dir", default="out/grid_sweep")
    ap.add_argument("--angles", type=float, nargs="+", default=[22, 24, 26])
    ap.add_argument("--restitution", type=float, help="an incline flag passed on to every run (e.g. 0.6)")
    ap.add_argument("--small", action="store_true")
    ap.add_argument("-j", "--jobs", type=int, default=2)
    a = ap.parse_args()
    size = SMALL if a.small else PAPER
    extra = {"restitution": a.restitution} if a.restitution is not None else {}
    # one run object per grid point: the keys of a grid file's runs (examples/paper_sweep/user_grid.py)
    runs = [dict(friction="frictional", theta=t, **size, **extra) for t in a.angles]
    try:
        summaries = sweep.run_grid(runs, a.dir, jobs=a.jobs, engine="module")
    except sweep.user_grid.GridError as e:  # a bad key or value, named with its run
        sys.exit(f"grid_sweep: {e}")
    print("name                              state      I        mu      tan_theta")
    for name, s in summaries.items():
        if s is None or s["protocol"]["interrupted"]:
            print(f"{name:33s} unfinished (run again to continue)")
            continue
        r = s["results"]
        print(f"{name:33s} {s['protocol']['state']:9s} " + "  ".join(fmt(r[k]) for k in ("I_bulk", "mu_bulk", "tan_theta")))


if __name__ == "__main__":  # (required: the worker processes import this script)
    main()
