#!/usr/bin/python3
"""Continuation against fresh runs (docs/incline.md, docs/sweep.md): frictional grains, H_i = 20 d
on a 20 d x 20 d base, seed 1, with the time-step study's flags (dt = 5 % T_R, 2 s of measurement
in 8 blocks). A fresh run at 24 deg keeps its state (--keep-state); runs at 22 and 26 deg start
from it (--continue-from) and are compared with fresh runs at the same angles: steady values with
their block errors, and the transient each took. One run at a time, at idle priority, resumable
as dt_study.py is. Then (or with --table-only) writes DOCS/table.md.

usage: continuation_study.py --incline build/examples/incline [--out out/continuation_study]
                             [--docs docs/reproduction/continuation_study] [--table-only] [--dry-run]
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import contact_study  # noqa: E402  (QUANTITIES, values, shift, write_table)
import dt_study  # noqa: E402  (run_one, finished, copy_small)

PARENT = ("fric_t24_keep_s1", ["--theta", "24", "--seed", "1", "--keep-state"] + dt_study.dt_args(0.05))
ANGLES = [22, 26]


def continued(theta):
    return "fric_t%d_from24_s1" % theta


def fresh(theta):
    return "fric_t%d_fresh_s1" % theta


def transient_s(js):
    """Time from the start of the transient (the tilt's end, or the parent's end) to the steady
    state; None when no steady state was found."""
    p = js["protocol"]
    steady = p.get("steady_since_s")  # null, or -1 in summaries before schema_version: never steady
    return steady - p["tilt_end_s"] if steady is not None and steady >= 0 else None


def table(docs):
    out = ["# Continuation against fresh runs: finished pairs", "",
           "Written by examples/paper_sweep/continuation_study.py. Frictional grains, H_i = 20 d, 20 d x 20 d,",
           "seed 1, dt = 5 % T_R, 2 s of measurement in 8 blocks. 'continued': started from the kept state",
           "of the 24 deg run (--continue-from ../fric_t24_keep_s1); 'fresh': fill, settling and tilt of",
           "its own. Values ± block standard error (D_z, tau: fit error); shift = continued - fresh ± the",
           "combined error, relative to fresh, and whether it is beyond 2 combined errors. 'transient':",
           "seconds from the start of the held angle to the steady state; 'steps': the run's own steps.", ""]
    head = ["theta", "run", "steps", "transient (s)"] + [q[0] for q in contact_study.QUANTITIES]
    out += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    pairs = 0
    for theta in ANGLES:
        a, b = dt_study.finished(os.path.join(docs, continued(theta))), dt_study.finished(os.path.join(docs, fresh(theta)))
        if not (a and b):
            continue
        pairs += 1
        for label, js in (("continued", a), ("fresh", b)):
            tr = transient_s(js)
            row = [str(theta), label, str(js["performance"]["steps"]), "%.2f" % tr if tr is not None else "not steady"]
            row += [(q[4] % v) + " ± " + ("%.2g" % e) for q, (v, e) in zip(contact_study.QUANTITIES, contact_study.values(js))]
            out.append("| " + " | ".join(row) + " |")
        row = [str(theta), "shift", "", ""] + [contact_study.shift(va, ea, vb, eb) for (va, ea), (vb, eb) in
                                                zip(contact_study.values(a), contact_study.values(b))]
        out.append("| " + " | ".join(row) + " |")
    if not pairs:
        out.append("| (no finished pairs yet) |" + " |" * (len(head) - 1))
    contact_study.write_table(docs, out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--incline")
    ap.add_argument("--out", default="out/continuation_study")
    ap.add_argument("--docs", default="docs/reproduction/continuation_study")
    ap.add_argument("--table-only", action="store_true")
    ap.add_argument("--dry-run", action="store_true")
    a = ap.parse_args()
    if not a.table_only:
        dt_study.begin_study("continuation study", a.incline, a.out)
        # the parent's state lives in OUT (too large for DOCS): it runs whenever that is missing
        name, args = PARENT
        state = os.path.join(a.out, name, "state.ckpt")
        if not os.path.exists(state):
            dt_study.run_one(a.incline, a.out, None, name, args, a.dry_run)
        dt_study.copy_small(os.path.join(a.out, name), a.docs, name)
        for theta in ANGLES:
            dt_study.run_one(a.incline, a.out, a.docs, continued(theta),
                             ["--theta", str(theta), "--seed", "1", "--continue-from", state] + dt_study.dt_args(0.05), a.dry_run)
            dt_study.run_one(a.incline, a.out, a.docs, fresh(theta), ["--theta", str(theta), "--seed", "1"] + dt_study.dt_args(0.05), a.dry_run)
    table(a.docs)


if __name__ == "__main__":
    main()
