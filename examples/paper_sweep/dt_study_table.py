#!/usr/bin/python3
"""Tabulates the time-step study (docs/timestep.md): reads DIR/<name>/summary.json of the runs
written by dt_study.py (names <family>_dtXX_sN) and writes DIR/table.md: per family, seed and
dt, each quantity with its error, and whether it agrees with the same family and seed at dt = 5 %
within the combined error: |a - b| < 2 sqrt(ea^2 + eb^2); then, where two or more seeds have
finished, the same comparison of the means over seeds with their seed-to-seed errors.

usage: dt_study_table.py [DIR (default docs/reproduction/dt_study)]
"""
import json
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dt_study import sampled_interval_ok  # noqa: E402

# (column, section, key, error key, format)
QUANTITIES = [
    ("phi", "results", "phi_bulk", "phi_bulk_error", "%.4f"),
    ("I", "results", "I_bulk", "I_bulk_error", "%.4f"),
    ("v_surf (m/s)", "results", "v_surface_m_per_s", "v_surface_m_per_s_error", "%.4f"),
    ("D_z (m^2/s)", "microscopic", "D_z_msd_m2_per_s", "D_z_msd_error", "%.3e"),
    ("dv/(gammadot d)", "microscopic", "dv_over_gammadot_d", "dv_over_gammadot_d_error", "%.3f"),
    ("tau (s)", "microscopic", "tau_exp_s", "tau_exp_error", "%.3e"),
]
NAME = re.compile(r"^(?P<family>.+)_dt(?P<pct>\d+)_s(?P<seed>\d+)$")


def number(x):
    return float(x) if isinstance(x, (int, float)) else math.nan


def mean_and_error(vals):
    """The mean and its standard error from the scatter (std / sqrt(n)); nan error for one value."""
    m = sum(vals) / len(vals)
    if len(vals) < 2:
        return m, math.nan
    return m, math.sqrt(sum((x - m) ** 2 for x in vals) / (len(vals) - 1)) / math.sqrt(len(vals))


def agrees(a, ea, b, eb):
    """'yes'/'no' within 2 combined sigma; '-' for the reference itself or undefined values."""
    if not all(math.isfinite(v) for v in (a, ea, b, eb)):
        return "?"
    return "yes" if abs(a - b) < 2 * math.sqrt(ea * ea + eb * eb) else "**no**"


def load(root):
    runs = {}
    for name in sorted(os.listdir(root)):
        m = NAME.match(name)
        path = os.path.join(root, name, "summary.json")
        if not m or not os.path.exists(path):
            continue
        with open(path) as f:
            js = json.load(f)
        if js["protocol"]["interrupted"]:
            continue
        if not sampled_interval_ok(js):  # lags in the requested, not the sampled, interval: D_z, tau off
            for _, sec, key, ekey, _ in QUANTITIES:
                if key in ("D_z_msd_m2_per_s", "tau_exp_s"):
                    js[sec][key] = js[sec][ekey] = math.nan
        runs[(m["family"], int(m["seed"]), int(m["pct"]))] = js
    return runs


def across_seeds(runs):
    """Per family and dt with two or more seeds: the mean over seeds +- its standard error
    (seed-to-seed scatter / sqrt(n)), compared with the 5 % runs the same way."""
    groups = {}
    for (family, seed, pct), js in runs.items():
        groups.setdefault((family, pct), []).append(js)
    stats = {}
    for k, g in groups.items():
        if len(g) < 2:
            continue
        row = []
        for _, sec, key, _, _ in QUANTITIES:
            row.append(mean_and_error([number(js[sec].get(key)) for js in g]))
        stats[k] = (len(g), row)
    if not stats:
        return []
    out = ["", "## Across seeds", "",
           "Mean over the finished seeds ± the standard error from their scatter (std / sqrt(n)); each",
           "seed is another base and layer. 'agrees': with the 5 % mean, |a - b| < 2 sqrt(ea^2 + eb^2).", ""]
    head = ["family", "dt (% T_R)", "seeds"]
    for q in QUANTITIES:
        head += [q[0], "agrees"]
    out.append("| " + " | ".join(head) + " |")
    out.append("|" + "---|" * len(head))
    for (family, pct), (n, row) in sorted(stats.items()):
        ref = stats.get((family, 5))
        cells = [family, str(pct), str(n)]
        for q, (m, e), k in zip(QUANTITIES, row, range(len(row))):
            cells.append((q[4] % m) + " ± " + ("%.2g" % e))
            if pct == 5:
                cells.append("(ref)")
            elif ref is None:
                cells.append("no ref")
            else:
                cells.append(agrees(m, e, ref[1][k][0], ref[1][k][1]))
        out.append("| " + " | ".join(cells) + " |")
    return out


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "docs/reproduction/dt_study"
    runs = load(root)
    out = ["# Time-step study: finished runs", "",
           "Written by examples/paper_sweep/dt_study_table.py from the summary.json files here. Each value",
           "is ± its block standard error (8 blocks of the 2 s measurement; for D_z and tau the fit's",
           "error); 'agrees' compares with the same family and seed at dt = 5 % of T_R: yes when",
           "|a - b| < 2 sqrt(ea^2 + eb^2).", ""]
    head = ["family", "seed", "dt (% T_R)", "dt (s)", "state", "ordered", "steps", "wall (s)"]
    for q in QUANTITIES:
        head += [q[0], "agrees"]
    out.append("| " + " | ".join(head) + " |")
    out.append("|" + "---|" * len(head))
    for (family, seed, pct), js in sorted(runs.items()):
        ref = runs.get((family, seed, 5))
        row = [family, str(seed), str(pct), "%.4g" % js["parameters"]["dt_s"], js["protocol"]["state"],
               {True: "yes", False: "no"}.get(js["structure"]["ordered"], "?"), str(js["performance"]["steps"]),
               "%.0f" % js["performance"]["wall_time_s"]]
        for _, sec, key, ekey, fmt in QUANTITIES:
            a, ea = number(js[sec].get(key)), number(js[sec].get(ekey))
            row.append((fmt % a) + " ± " + ("%.2g" % ea))
            if pct == 5:
                row.append("(ref)")
            elif ref is None:
                row.append("no ref")
            else:
                row.append(agrees(a, ea, number(ref[sec].get(key)), number(ref[sec].get(ekey))))
        out.append("| " + " | ".join(row) + " |")
    if not runs:
        out.append("| (no finished runs yet) |" + " |" * (len(head) - 1))
    out += ["", "wall: seconds of wall time of the run (one thread, at idle priority on a shared machine: a",
            "cost indication only; steps is the exact cost). D_z and tau are nan for runs whose summary",
            "does not give the sampled correlation interval (binaries whose lag times were in the",
            "requested --corr-every instead, off by its rounding to whole steps); dt_study.py redoes them."]
    out += across_seeds(runs)
    with open(os.path.join(root, "table.md"), "w", encoding="utf-8") as f:
        f.write("\n".join(out) + "\n")
    print("\n".join(out))


if __name__ == "__main__":
    main()
