#!/usr/bin/python3
"""A parameter study written as a Python script: the incline at one angle, kept (keep_state),
then at the neighbouring angles started from it (continue_from), two runs at a time in a
concurrent.futures pool, each a call of rheodem.incline.run; prints mu and I of each.

  PYTHONPATH=build/python/rheodem_module /usr/bin/python3 examples/python/angle_scan.py --out out/angle_scan
      [--angles 22 26 28] [--parent 24] [--small]

--small: a 6 d x 6 d layer of 6 d and 0.1 s of measurement (seconds, not minutes; not steady).
"""
import argparse
import concurrent.futures
import os

import rheodem

SMALL = dict(lx=6, ly=6, H=6, tilt_duration=0.1, max_transient=0.3, measure=0.1)
PAPER = dict(lx=20, ly=20, H=20, measure=2)


def run(theta, out, size, parent=None):
    """One run; its summary (a dict). In a worker process: the pool runs several at once."""
    extra = dict(continue_from=parent) if parent else dict(keep_state=True)
    return rheodem.incline.run(theta=theta, out=out, quiet=True, plots=False, overwrite=True, **size, **extra)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="out/angle_scan")
    ap.add_argument("--parent", type=float, default=24)
    ap.add_argument("--angles", type=float, nargs="+", default=[22, 26])
    ap.add_argument("--small", action="store_true")
    ap.add_argument("-j", "--jobs", type=int, default=2)
    a = ap.parse_args()
    size = SMALL if a.small else PAPER
    first = os.path.join(a.out, "theta_%g" % a.parent)
    summaries = {a.parent: run(a.parent, first, size)}
    state = os.path.join(first, "state.ckpt")
    with concurrent.futures.ProcessPoolExecutor(max_workers=a.jobs) as pool:
        jobs = {t: pool.submit(run, t, os.path.join(a.out, "theta_%g" % t), size, state) for t in a.angles}
        for t, job in jobs.items():
            summaries[t] = job.result()  # a failed run raises here, with the program's message
    print("theta_deg  state      I        mu      tan_theta  steps  continued_from")
    for t in sorted(summaries):
        s = summaries[t]
        r, p = s["results"], s["protocol"]
        print("%8g  %-9s %7.4f  %7.4f  %7.4f  %7d  %s" % (t, p["state"], r["I_bulk"], r["mu_bulk"], r["tan_theta"],
                                                         s["performance"]["steps"], p["continued_from"] or "-"))


if __name__ == "__main__":
    main()
