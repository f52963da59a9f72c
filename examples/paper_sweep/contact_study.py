#!/usr/bin/python3
"""The two contact compositions on the flow (docs/contact-models.md): frictional grains at
theta = 24 deg, H_i = 20 d on a 20 d x 20 d base, with --contact consistent, seeds 1-3, with the
same flags as the time-step study's 5 % runs (examples/paper_sweep/dt_study.py), which are the
LIGGGHTS-exact reference (docs/reproduction/dt_study/fric_t24_dt05_sN). One run at a time,
resumable as dt_study.py is. Then (or with --table-only) writes DOCS/table.md: per seed and
averaged over seeds, each quantity for both compositions and the shift consistent - liggghts
with its error.

usage: contact_study.py --incline build/examples/incline [--out out/contact_study]
                        [--docs docs/reproduction/contact_study] [--reference docs/reproduction/dt_study]
                        [--seeds 1 2 3] [--table-only] [--dry-run]
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dt_study  # noqa: E402  (run_one, finished)
import dt_study_table  # noqa: E402  (QUANTITIES, number)

QUANTITIES = dt_study_table.QUANTITIES + [("mu", "results", "mu_bulk", "mu_bulk_error", "%.4f")]


def name(seed):
    return "fric_t24_consistent_s%d" % seed


def reference_name(seed):
    return "fric_t24_dt05_s%d" % seed


def values(js):
    return [(dt_study_table.number(js[sec].get(k)), dt_study_table.number(js[sec].get(ek))) for _, sec, k, ek, _ in QUANTITIES]


def shift(a, ea, b, eb):
    """a - b with its error, relative to b, and whether it is beyond 2 combined sigma."""
    d, e = a - b, math.sqrt(ea * ea + eb * eb)
    rel = 100 * d / b if b else math.nan
    beyond = "**yes**" if abs(d) >= 2 * e else "no"
    return "%+.3g ± %.2g (%+.1f %%, %s)" % (d, e, rel, beyond)


mean_and_error = dt_study_table.mean_and_error


def write_table(docs, lines):
    """DOCS/table.md, and the same on stdout."""
    os.makedirs(docs, exist_ok=True)
    with open(os.path.join(docs, "table.md"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


def table(docs, reference, seeds):
    pairs = []
    for s in seeds:
        a, b = dt_study.finished(os.path.join(docs, name(s))), dt_study.finished(os.path.join(reference, reference_name(s)))
        if a and b:
            pairs.append((s, a, b))
    out = ["# Contact compositions on the flow: finished runs", "",
           "Written by examples/paper_sweep/contact_study.py. Frictional grains, theta = 24 deg, H_i = 20 d,",
           "20 d x 20 d, dt = 5 % T_R, 2 s of measurement in 8 blocks. 'consistent': --contact consistent",
           "(this folder); 'liggghts': the default composition (../dt_study/fric_t24_dt05_sN). Values ±",
           "block standard error (D_z, tau: fit error); shift = consistent - liggghts ± the combined",
           "error, relative to liggghts, and whether it is beyond 2 combined errors.", ""]
    head = ["seed", "composition", "steps", "wall (s)"] + [q[0] for q in QUANTITIES]
    out += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for s, a, b in pairs:
        for label, js in (("consistent", a), ("liggghts", b)):
            row = [str(s), label, str(js["performance"]["steps"]), "%.0f" % js["performance"]["wall_time_s"]]
            row += [(q[4] % v) + " ± " + ("%.2g" % e) for q, (v, e) in zip(QUANTITIES, values(js))]
            out.append("| " + " | ".join(row) + " |")
        row = [str(s), "shift", "", ""] + [shift(va, ea, vb, eb) for (va, ea), (vb, eb) in zip(values(a), values(b))]
        out.append("| " + " | ".join(row) + " |")
    if not pairs:
        out.append("| (no finished pairs yet) |" + " |" * (len(head) - 1))
    if len(pairs) >= 2:
        out += ["", "## Across seeds", "",
                "Mean over the %d seeds ± the standard error from their scatter (std / sqrt(n)); the shift" % len(pairs),
                "is the mean of the per-seed differences ± its standard error (the same seed shares the base).", ""]
        head = ["composition"] + [q[0] for q in QUANTITIES]
        out += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for label, k in (("consistent", 1), ("liggghts", 2)):
            cells = [label]
            for j, q in enumerate(QUANTITIES):
                m, e = mean_and_error([values(p[k])[j][0] for p in pairs])
                cells.append((q[4] % m) + " ± " + ("%.2g" % e))
            out.append("| " + " | ".join(cells) + " |")
        cells = ["shift"]
        for j in range(len(QUANTITIES)):
            d, e = mean_and_error([values(p[1])[j][0] - values(p[2])[j][0] for p in pairs])
            b, _ = mean_and_error([values(p[2])[j][0] for p in pairs])
            cells.append("%+.3g ± %.2g (%+.1f %%, %s)" % (d, e, 100 * d / b, "**yes**" if abs(d) >= 2 * e else "no"))
        out.append("| " + " | ".join(cells) + " |")
    write_table(docs, out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--incline")
    ap.add_argument("--out", default="out/contact_study")
    ap.add_argument("--docs", default="docs/reproduction/contact_study")
    ap.add_argument("--reference", default="docs/reproduction/dt_study")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--table-only", action="store_true")
    ap.add_argument("--dry-run", action="store_true")
    a = ap.parse_args()
    if not a.table_only:
        dt_study.begin_study("contact study", a.incline, a.out)
        for s in a.seeds:
            dt_study.run_one(a.incline, a.out, a.docs, name(s), ["--theta", "24", "--contact", "consistent", "--seed", str(s)] + dt_study.dt_args(0.05),
                             a.dry_run)
    table(a.docs, a.reference, a.seeds)


if __name__ == "__main__":
    main()
