#!/usr/bin/python3
"""Which reading of the paper's delta v^2 (and of its thickness average) gives its l_c and tau?

The paper defines delta v^2 = <|v - <v>|^2> "of the velocity field along the flow direction".
That is either the x component alone (the incline's `dvx2`, what its summary and figures use), or
the full fluctuation dvx2 + dvy2 + dvz2; and `dvx2_local` removes the spread of the mean profile
across a slab. The thickness average can run over the bulk (the slabs wholly inside
[base + 2 d, H - 2 d], the incline's choice), the whole layer [0, H], or its middle half. For each
reading and range this script recomputes, from every steady, unordered run's profiles.csv:

  l_c / d   = mean(delta v) / (d mean|gammadot|)   (ratio of averages, the paper's Fig. 2a)
  tau prefactor c = tau_exp gammadot_bulk l_c / d   (the paper: tau = 0.26 d / (l_c gammadot))

and fits, per grain family, l_c / d = a (1 + b / I^beta) (the paper: a = 0.25, b = 1.5,
beta = 0.52; Dumont et al.). Needs numpy and the rheodem Python module (PYTHONPATH, docs/python.md).

    dv_readings.py --dir SWEEP_DIR [--out FILE.md]
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

PAPER = {"a": 0.25, "b": 1.5, "beta": 0.52, "tau_prefactor": 0.26}  # Dumont et al., Fig. 2a and Eq. for tau
READINGS = ("x", "x_local", "full")
RANGES = ("bulk", "layer", "middle")


def read_profiles(path: Path) -> dict:
    """profiles.csv as {column name: numpy array} (the '#' line skipped)."""
    with open(path) as f:
        lines = [ln for ln in f if not ln.startswith("#")]
    names = lines[0].strip().split(",")
    data = np.array([[float(v) for v in ln.strip().split(",")] for ln in lines[1:] if ln.strip()], dtype=float)
    return {n: data[:, k] for k, n in enumerate(names)}


def dv2(cols: dict, reading: str):
    """delta v^2 per slab in a reading; None where the profiles lack a column it needs."""
    if reading == "x":
        return cols["dvx2_m2_per_s2"]
    if reading == "x_local":
        return cols["dvx2_local_m2_per_s2"]
    if "dvy2_m2_per_s2" not in cols:
        return None  # profiles written before the y variance was recorded
    return cols["dvx2_m2_per_s2"] + cols["dvy2_m2_per_s2"] + cols["dvz2_m2_per_s2"]


def slab_mask(cols: dict, h_d: float, which: str):
    """Slabs (width w, in d) lying wholly inside the range, in d from the base top."""
    c = cols["z_over_d_from_base"]
    w = np.median(np.diff(c)) if len(c) > 1 else 1.0
    lo, hi = {"bulk": (2.0, h_d - 2.0), "layer": (0.0, h_d), "middle": (h_d / 4, 3 * h_d / 4)}[which]
    return (c - w / 2 >= lo - 1e-9) & (c + w / 2 <= hi + 1e-9)


def lc_over_d(cols: dict, d: float, h_d: float, reading: str, which: str) -> float:
    v2 = dv2(cols, reading)
    if v2 is None:
        return math.nan
    g = np.abs(cols["gammadot_per_s"])
    m = slab_mask(cols, h_d, which) & np.isfinite(v2) & np.isfinite(g) & (g > 0) & (v2 >= 0)
    if not m.any():
        return math.nan
    return float(np.sqrt(v2[m]).sum() / (d * g[m].sum()))


def number(x):
    return float(x) if isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) else math.nan


def runs_of(sweep_dir: Path):
    """(name, family, summary, profiles) of every finished steady run that has not ordered."""
    out = []
    for s in sorted((sweep_dir / "runs").glob("*/summary.json")):
        js = json.loads(s.read_text())
        prot = js.get("protocol", {})
        if prot.get("interrupted", True) or prot.get("state") != "steady":
            continue
        if js.get("structure", {}).get("ordered") is True:
            continue
        par = js.get("parameters", {})
        fam = ("frictionless" if par.get("friction") == "frictionless" else "frictional")
        if number(par.get("polydispersity", 0)) > 0:
            fam += "_poly"
        out.append((s.parent.name, fam, js, read_profiles(s.parent / "profiles.csv")))
    return out


def analyse(sweep_dir: Path):
    rows = []
    for name, fam, js, cols in runs_of(sweep_dir):
        d = number(js["parameters"].get("diameter_m", js["parameters"].get("diameter", 1e-3)))
        d = d if math.isfinite(d) else 1e-3
        h_d = number(js["results"].get("H_d"))
        mic = js.get("microscopic", {})
        row = {"name": name, "family": fam, "I": number(js["results"].get("I_bulk")),
               "gammadot": number(js["results"].get("gammadot_bulk_per_s")), "tau": number(mic.get("tau_exp_s")),
               "lc_summary": number(mic.get("lc_over_d"))}
        for r in READINGS:
            for w in RANGES:
                lc = lc_over_d(cols, d, h_d, r, w)
                row[f"lc_{r}_{w}"] = lc
                row[f"c_{r}_{w}"] = row["tau"] * row["gammadot"] * lc
        rows.append(row)
    return rows


def fit_family(rows, key):
    """Crossover fit of l_c / d (column key) against I over rows; None with fewer than 4 points or
    an I range narrower than a factor 2."""
    pts = [(r["I"], r[key]) for r in rows if math.isfinite(r["I"]) and math.isfinite(r[key]) and r["I"] > 0]
    if len(pts) < 4 or max(p[0] for p in pts) < 2 * min(p[0] for p in pts):
        return None  # too few runs, or too narrow a range of I for three parameters
    import rheodem  # the fit with its errors (analysis/cluster_length.hpp)
    f = rheodem.fit_crossover(np.array([p[0] for p in pts]), np.array([p[1] for p in pts]))
    return {"points": len(pts), "a": tuple(f.a), "b": tuple(f.b), "beta": tuple(f.beta), "converged": f.converged}


def table(rows) -> str:
    lines = ["# delta v^2 readings against the paper", "",
             "Written by examples/paper_sweep/dv_readings.py from the steady, unordered runs' profiles.csv. "
             "l_c/d: ratio of averages over the range; c: tau_exp gammadot_bulk l_c/d (the paper: 0.26); "
             "crossover: a (1 + b / I^beta) (the paper: a = 0.25, b = 1.5, beta = 0.52). 'full': "
             "dvx2 + dvy2 + dvz2 (n/a for profiles without dvy2).", "",
             "| family | reading | range | runs | l_c/d (min-max) | c median (min-max) | a | b | beta |",
             "|---|---|---|---|---|---|---|---|---|"]
    fams = sorted({r["family"] for r in rows})
    for fam in fams:
        fr = [r for r in rows if r["family"] == fam]
        for rd in READINGS:
            for w in RANGES:
                lc = [r[f"lc_{rd}_{w}"] for r in fr if math.isfinite(r[f"lc_{rd}_{w}"])]
                c = [r[f"c_{rd}_{w}"] for r in fr if math.isfinite(r[f"c_{rd}_{w}"])]
                if not lc:
                    lines.append(f"| {fam} | {rd} | {w} | 0 | n/a | n/a | | | |")
                    continue
                f = fit_family(fr, f"lc_{rd}_{w}")
                fit = ["%.3g ± %.2g" % f[k] for k in ("a", "b", "beta")] if f else ["(< 4 runs or I range < 2x)", "", ""]
                cs = "%.3g (%.3g-%.3g)" % (float(np.median(c)), min(c), max(c)) if c else "n/a"
                lines.append(f"| {fam} | {rd} | {w} | {len(lc)} | {min(lc):.3g}-{max(lc):.3g} | {cs} | " + " | ".join(fit) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dir", required=True, help="a sweep directory (or one kept with run --keep)")
    ap.add_argument("--out", help="write the table here (Markdown); default: stdout")
    ap.add_argument("--json", help="also write every run's values here")
    a = ap.parse_args(argv)
    rows = analyse(Path(a.dir))
    if not rows:
        print(f"dv_readings: no finished steady run in {a.dir}/runs", file=sys.stderr)
        return 1
    text = table(rows)
    if a.out:
        Path(a.out).write_text(text)
    else:
        sys.stdout.write(text)
    if a.json:
        clean = [{k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in r.items()} for r in rows]
        Path(a.json).write_text(json.dumps(clean, indent=1, allow_nan=False) + "\n")  # undefined: null
    return 0


if __name__ == "__main__":
    sys.exit(main())
