#!/usr/bin/python3
"""The paper's claims against a sweep: one Markdown table with a verdict per claim.

    paper_table.py --dir SWEEP_DIR [--out FILE.md] [--doc PAGE.md]

Reads what `sweep.py collect` and `sweep.py figures` wrote in SWEEP_DIR (results.csv,
steady_ranges.csv, figures/fits.json, figures/fit_inputs/) and each run's summary.json, and writes
(default SWEEP_DIR/table.md):

- the grid: runs per family and H_i, by final state, and their summed wall time;
- each claim of Dumont et al. with the paper's value, ours, the runs and I range behind it, and a
  verdict: "agrees" where |ours - paper| <= 2 sigma, sigma combining our error and the paper's
  (a value the paper gives as "about x" counts with half a unit of its last digit); "differs"
  with the distance in sigma otherwise; "not tested" where the sweep has too few runs;
- the steady band of angles per family and H_i.
Its numbers are those of `figures` (docs/sweep.md), so the table and the figures always agree;
its one fit of its own is a line in log-log with μ_c imposed (the section "γ with μ_c imposed"). With --doc, the claims table also replaces what stands between the lines
DOC_BEGIN and DOC_END of PAGE.md, so a page that quotes it never lags the runs.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from figure_kit import (PAPER_ALPHA, PAPER_BETA_I_MAX, PAPER_GAMMA, PAPER_GAMMA_I_SPLIT, PAPER_LC,  # noqa: E402
                        PAPER_MU_C_FRICTIONLESS, PAPER_PHI_C, PAPER_TAU, friction_series_runs, pv)

from collect import fnum, overlap_limit  # noqa: E402

NAN = float("nan")
DOC_BEGIN = "<!-- paper_table.py: the claims table, written from the runs -->"
DOC_END = "<!-- end of the claims table -->"


def rounding(text: str) -> float:
    """Half a unit of the last digit of a value quoted as 'about x' (0.64 -> 0.005)."""
    decimals = len(text.split(".")[1]) if "." in text else 0
    return 0.5 * 10 ** -decimals


def verdict(ours: float, err: float, paper: float, paper_err: float = 0.0) -> str:
    """'agrees (nσ)' within 2 sigma, '**differs** (nσ)' beyond; 'not tested' without a value or
    without an error bar of ours (a single run, a fit that gave none)."""
    if not math.isfinite(ours):
        return "not tested"
    if not math.isfinite(err):
        return "not tested (no error bar)"
    if paper != 0 and err >= abs(paper):  # e.g. a free threshold over less than a factor 2 in I
        return "not tested (our error exceeds the value)"
    s = math.hypot(err, paper_err)
    if s == 0:
        return "agrees (exactly)" if ours == paper else "**differs**"
    n = abs(ours - paper) / s
    shown = f"{n:.2f}" if 1.95 <= n < 2.05 else f"{n:.1f}"  # two digits where one would round to the cut
    return f"agrees ({shown}σ)" if n <= 2 else f"**differs** ({shown}σ)"


def fmt(v: float, e: float = NAN, digits: int = 3) -> str:
    if not math.isfinite(v):
        return "n/a"
    return f"{v:.{digits}g}" + (f" ± {e:.2g}" if math.isfinite(e) else "")


class Sweep:
    def __init__(self, d: Path):
        self.d = d
        for f in ("results.csv", "figures/fits.json"):
            if not (d / f).is_file():
                raise SystemExit(f"paper_table: {d / f} not found: run `sweep.py collect --dir {d}` and "
                                 f"`sweep.py figures --dir {d}` first")
        with open(d / "results.csv") as f:
            self.rows = list(csv.DictReader(ln for ln in f if not ln.startswith("#")))
        self.fits = json.loads((d / "figures" / "fits.json").read_text()).get("fits", {})

    def param(self, key: str, name: str):
        """(value, error) of a parameter of the fit `key`, (nan, nan) where it has none."""
        return pv(self.fits.get(key), name)

    def fit_span(self, key: str) -> str:
        """'N runs, I = lo-hi' of a fit, from its input file."""
        f = self.d / "figures" / "fit_inputs" / f"{key}.csv"
        if not (self.fits.get(key) or {}).get("ok") or not f.is_file():
            return "—"
        with open(f) as h:
            xs = [fnum(r["x"]) for r in csv.DictReader(h)]
        return f"{len(xs)} runs, I = {min(xs):.3g}–{max(xs):.3g}" if xs else "—"


def poly_of(r: dict) -> float:
    """A results.csv row's polydispersity, 0 where it has none."""
    p = fnum(r["polydispersity"])
    return p if math.isfinite(p) else 0.0


def family(r: dict) -> str:
    if r["friction"] == "frictionless":
        return "frictionless, 5 % polydisperse" if fnum(r["polydispersity"]) > 0 else "frictionless, monodisperse"
    if abs(fnum(r["mu_s"]) - 0.5) < 1e-9 and abs(fnum(r["mu_r"]) - 0.01) < 1e-9:
        return "frictional"
    poly = poly_of(r)
    return f"frictional, μ_s = {fnum(r['mu_s']):g}" + (f", {100 * poly:g} % polydisperse" if poly > 0 else "")


def final_state(r: dict) -> str:
    """A results.csv row's state for the grid table: the flow state, 'ordered' for a steady layered
    flow, or why there is none ('failed', 'not run yet')."""
    if r["status"] != "done":
        return {"missing": "not run yet"}.get(r["status"], r["status"])
    return "ordered" if r["state"] == "steady" and r.get("ordered") == "True" else r["state"]


def grid_section(sw: Sweep) -> list:
    groups = {}
    for r in sw.rows:
        state = final_state(r)
        g = groups.setdefault((family(r), fnum(r["H_i_d"])), {"n": 0, "states": {}, "wall": 0.0})
        g["n"] += 1
        g["states"][state] = g["states"].get(state, 0) + 1
        w = fnum(r.get("wall_time_s"))
        g["wall"] += w if math.isfinite(w) else 0.0
    out = ["## The grid", "", "| family | H_i (d) | runs | final states | wall time (h) |", "|---|---|---|---|---|"]
    total = 0.0
    for (fam, H), g in sorted(groups.items(), key=lambda kv: (kv[0][0], kv[0][1])):
        st = ", ".join(f"{k} {v}" for k, v in sorted(g["states"].items()))
        out.append(f"| {fam} | {H:g} | {g['n']} | {st} | {g['wall'] / 3600:.2f} |")
        total += g["wall"]
    out += ["", f"{len(sw.rows)} runs in the grid, {total / 3600:.1f} h of wall time summed over the finished runs (one core "
            "each; a failed run's time is not recorded). 'ordered': steady "
            "but layered or crystal-like by the structure rule, left out of every fit; 'failed': a simulation fault "
            "(its message in runs/NAME/sweep_failed.txt).", ""]
    return out


def ratio_stats(values: list):
    """mean and standard deviation of per-run ratios (nan for fewer than 2)."""
    v = [x for x in values if math.isfinite(x)]
    if len(v) < 2:
        return (v[0] if v else NAN), NAN, len(v), v
    return statistics.fmean(v), statistics.stdev(v), len(v), v


def claims_section(sw: Sweep) -> list:
    steady = [r for r in sw.rows if r["in_fits"] == "True"]
    fr = [r for r in steady if family(r) == "frictional"]
    fl = [r for r in steady if r["friction"] == "frictionless"]
    rows = []

    def claim(q, paper_text, ours, err, span, paper, paper_err=0.0, note=""):
        rows.append(f"| {q} | {paper_text} | {fmt(ours, err)} | {span} | {verdict(ours, err, paper, paper_err)} | {note} |")

    def ratio_claim(q, paper_text, rs, ratio, paper=1.0, note=""):
        """A per-run quantity the paper gives one value for: the runs' mean against it, with the
        mean's standard error (a bias common to the runs shows however wide their spread)."""
        m, s, n, v = ratio_stats([ratio(r) for r in rs])
        span = f"{n} runs" + (f", {min(v):.3g}–{max(v):.3g}, sd {s:.2g}" if len(v) > 1 else "")
        claim(q, paper_text, m, s / math.sqrt(n) if n > 1 else NAN, span, paper, 0.0,
              (note + "; " if note else "") + "mean ± its standard error over the runs")

    for lab, rs in (("frictional", fr), ("frictionless", fl)):
        ratio_claim(f"{lab}: μ_bulk / tan θ", "1 (momentum balance)", rs,
                    lambda r: fnum(r["mu_bulk"]) / fnum(r["tan_theta"]))
    # a layer that still accelerates by a drives less of its weight through its stress: the
    # balance with that part, a / (g sin theta) from <v_x>(t) over the measurement, added back
    for lab, rs in (("frictional", fr), ("frictionless", fl)):
        acc = [r for r in rs if math.isfinite(fnum(r.get("measure_accel_over_g_sin_theta")))]
        ratio_claim(f"{lab}: μ_bulk / tan θ + a / (g sin θ)", "1 (momentum balance of an accelerating layer)", acc,
                    lambda r: fnum(r["mu_bulk"]) / fnum(r["tan_theta"]) + fnum(r["measure_accel_over_g_sin_theta"]),
                    note="a: the slope of ⟨v_x⟩(t) over the measurement")
    lt, ge = f"fig1c_frictional_I_lt_{PAPER_GAMMA_I_SPLIT:g}", f"fig1c_frictional_I_ge_{PAPER_GAMMA_I_SPLIT:g}"
    v, e = sw.param(lt, "exponent")
    claim(f"frictional γ, I < {PAPER_GAMMA_I_SPLIT:g}", f"{PAPER_GAMMA['frictional']} ± 0.01", v, e,
          sw.fit_span(lt), PAPER_GAMMA["frictional"], 0.01, "μ − μ_c = A I^γ")
    v, e = sw.param(ge, "exponent")
    claim(f"frictional γ, I ≥ {PAPER_GAMMA_I_SPLIT:g}", "about 0.4 (large θ)", v, e, sw.fit_span(ge), 0.4, rounding("0.4"))
    v, e = sw.param("fig1c_frictional", "exponent")
    mc, mce = sw.param("fig1c_frictional", "threshold")
    rows.append(f"| frictional γ, all I (μ_c) | — | {fmt(v, e)} (μ_c = {fmt(mc, mce)}) | {sw.fit_span('fig1c_frictional')} | — | "
                "one law over both regimes |")
    per_h = [k.removeprefix("fig1c_").split("_H") for k in sw.fits if k.startswith("fig1c_") and "_H" in k]
    for lab, H in sorted(per_h, key=lambda p: (p[0], fnum(p[1]))):
        key = f"fig1c_{lab}_H{H}"
        v, e = sw.param(key, "exponent")
        mc, mce = sw.param(key, "threshold")
        rows.append(f"| {lab} γ at H_i = {H} d alone (μ_c) | one law for every H_i | {fmt(v, e)} (μ_c = {fmt(mc, mce)}) | "
                    f"{sw.fit_span(key)} | — | a local μ(I) does not depend on H_i |")
    for lab in ("frictional", "frictionless"):
        v, e = sw.param(f"fig1d_{lab}", "threshold")
        pt = f"{PAPER_PHI_C[lab]:g}"
        claim(f"{lab}: φ_c", f"about {pt}", v, e, sw.fit_span(f"fig1d_{lab}"), PAPER_PHI_C[lab], rounding(pt),
              "φ_c − φ = B I^α")
        a, ae = sw.param(f"fig1d_{lab}", "exponent")
        pe = {"frictional": 0.1, "frictionless": 0.34}[lab]
        claim(f"{lab}: α", f"{PAPER_ALPHA[lab]} ± {pe}", a, ae, sw.fit_span(f"fig1d_{lab}"), PAPER_ALPHA[lab], pe)
    v, e = sw.param("fig1c_frictionless", "threshold")
    claim("frictionless: μ_c", f"about {PAPER_MU_C_FRICTIONLESS:g}", v, e, sw.fit_span("fig1c_frictionless"),
          PAPER_MU_C_FRICTIONLESS, rounding(f"{PAPER_MU_C_FRICTIONLESS:g}"))
    v, e = sw.param("fig1c_frictionless", "exponent")
    claim("frictionless: γ", f"{PAPER_GAMMA['frictionless']} ± 0.01", v, e, sw.fit_span("fig1c_frictionless"),
          PAPER_GAMMA["frictionless"], 0.01)
    for part, key in ((f"I < {PAPER_GAMMA_I_SPLIT:g}", "lt"), (f"I ≥ {PAPER_GAMMA_I_SPLIT:g}", "ge")):
        k = f"fig1c_frictionless_I_{key}_{PAPER_GAMMA_I_SPLIT:g}"
        v, e = sw.param(k, "exponent")
        claim(f"frictionless: γ, {part}", f"{PAPER_GAMMA['frictionless']} ± 0.01 (one law)", v, e, sw.fit_span(k),
              PAPER_GAMMA["frictionless"], 0.01)
    pa, pb, pbeta = PAPER_LC
    v, e = sw.param("fig2a_power_low_I", "exponent")
    span = sw.fit_span("fig2a_power_low_I")
    below = [r for r in fr + fl if 0 < fnum(r["I_bulk"]) < PAPER_BETA_I_MAX and fnum(r["lc_over_d"]) > 0]
    n_fr = sum(1 for r in below if r["friction"] != "frictionless")
    low_note = (f"{n_fr} frictional and {len(below) - n_fr} frictionless runs" if len(below) >= 3 else
                f"too few runs below I = {PAPER_BETA_I_MAX:g}: the smallest I instead")
    claim(f"β, l_c/d ~ I^−β, I < {PAPER_BETA_I_MAX:g}", f"{pbeta} ± 0.01", v, e, span, pbeta, 0.01, low_note)
    for name, pv_ in (("a", pa), ("b", pb), ("beta", pbeta)):
        v, e = sw.param("fig2a_crossover", name)
        claim(f"crossover {name.replace('beta', 'β')} in a(1 + b/I^β)", f"{pv_:g}", v, e, sw.fit_span("fig2a_crossover"),
              pv_, rounding(f"{pv_:g}"), "both families, every I")
    curve = lambda r: pa * (1 + pb * fnum(r["I_bulk"]) ** -pbeta)  # noqa: E731
    lc = [r for r in fr + fl if fnum(r["lc_over_d"]) > 0 and fnum(r["I_bulk"]) > 0]
    for lab in ("frictional", "frictionless"):
        ratio_claim(f"{lab}: l_c/d over the paper's curve", f"1 ({pa:g}(1 + {pb:g}/I^{pbeta:g}))",
                    [r for r in lc if (r["friction"] == "frictionless") == (lab == "frictionless")],
                    lambda r: fnum(r["lc_over_d"]) / curve(r))
    ta = [r for r in fr + fl if fnum(r["tau_exp_s"]) > 0 and fnum(r["tau_predicted_0.26_d_over_lc_gammadot_s"]) > 0]
    for lab in ("frictional", "frictionless"):
        ratio_claim(f"{lab}: c in τ = c d/(l_c γ̇)", f"{PAPER_TAU}",
                    [r for r in ta if (r["friction"] == "frictionless") == (lab == "frictionless")],
                    lambda r: PAPER_TAU * fnum(r["tau_exp_s"]) / fnum(r["tau_predicted_0.26_d_over_lc_gammadot_s"]),
                    PAPER_TAU, "measured l_c and γ̇ of each run")
    kubo = [r for r in fr + fl if r.get("D_z_msd_diffusive") == "True" and fnum(r["D_z_msd_m2_per_s"]) > 0]
    ratio_claim("Kubo D_z / MSD D_z", "1", kubo, lambda r: fnum(r["D_z_kubo_m2_per_s"]) / fnum(r["D_z_msd_m2_per_s"]),
                note="runs whose MSD reached its diffusive regime")
    bag = [fnum(r["bagnold_relative_residual"]) for r in fr + fl if math.isfinite(fnum(r["bagnold_relative_residual"]))]
    if bag:
        rows.append(f"| Bagnold profile: relative residual | Bagnold | {min(bag):.3f}–{max(bag):.3f} | {len(bag)} runs | — | "
                    "shape only |")
    rows += scaling_rows(sw)
    head = ["## The paper's claims", "",
            "| quantity | paper | ours | runs | verdict | note |", "|---|---|---|---|---|---|"]
    return head + rows + [""]


def scaling_rows(sw: Sweep) -> list:
    f = sw.fits.get("scaling_check_frictionless") or {}
    if not f.get("ok"):
        return ["| scaling model ν from α, β, γ | ν = 0.5–0.6 from all three | n/a | — | not tested | |"]
    parts, ranges = [], []
    for x in f.get("exponents", []):
        lo, hi = fnum(x.get("nu_lo")), fnum(x.get("nu_hi"))
        parts.append(f"{x['name']}: {lo:.2f}–{hi:.2f}")
        if math.isfinite(lo) and math.isfinite(hi):
            ranges.append((lo, hi))
    if not ranges:
        return ["| scaling model ν from α, β, γ | ν = 0.5–0.6 from all three | n/a | — | not tested | |"]
    common = max(r[0] for r in ranges) <= min(r[1] for r in ranges)
    in_paper = common and max(r[0] for r in ranges) <= 0.6 and min(r[1] for r in ranges) >= 0.5
    v = "agrees" if in_paper else ("a common ν outside 0.5–0.6" if common else "**no common ν**")
    return [f"| scaling model: ν implied by α, β, γ (frictionless α, γ; β of both) | 0.5–0.6 from all three | "
            f"{'; '.join(parts)} | — | {v} | each exponent ± its error |"]


def loglog_line(xs: list, ys: list):
    """Least-squares line through (log x, log y): (slope, rms residual); nan for fewer than 3 points."""
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if x > 0 and y > 0]
    if len(pts) < 3 or len(pts) < len(xs):
        return NAN, NAN
    mx, my = statistics.fmean(p[0] for p in pts), statistics.fmean(p[1] for p in pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    if sxx == 0:
        return NAN, NAN
    slope = sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx
    res = [p[1] - my - slope * (p[0] - mx) for p in pts]
    return slope, math.sqrt(sum(r * r for r in res) / len(res))


def imposed_mu_c_section(sw: Sweep) -> list:
    """γ of each family and H_i with μ_c imposed: separates a change of μ_c from one of γ, which
    the three-parameter fit trades against each other."""
    steady = [r for r in sw.rows if r["in_fits"] == "True" and fnum(r["I_bulk"]) > 0 and math.isfinite(fnum(r["mu_bulk"]))]
    groups = {}
    for r in steady:
        groups.setdefault((family(r), fnum(r["H_i_d"])), []).append(r)
    groups = {k: v for k, v in groups.items() if len(v) >= 4}
    if not groups:
        return []
    imposed = {}
    for key in ("fig1c_frictional", "fig1c_frictionless"):
        v, _ = sw.param(key, "threshold")
        if math.isfinite(v):
            imposed[key.removeprefix("fig1c_")] = v
    out = ["## γ with μ_c imposed", "",
           "μ − μ_c = A I^γ as a line in log-log with μ_c fixed: γ (rms scatter of log(μ − μ_c) about the line, "
           "over the n points; '—' where a point has μ ≤ μ_c). "
           f"μ_c: 0.07 for frictionless grains (within the paper's 'about {PAPER_MU_C_FRICTIONLESS:g}'), "
           "the family's pooled fit, and each row's own fit.", "",
           "| family | H_i (d) | runs | μ_c = 0.07 | pooled μ_c | own μ_c |", "|---|---|---|---|---|---|"]
    # the families `figures` fits: the main frictional series, and the polydisperse frictionless
    # one where it has steady runs (else the monodisperse one)
    poly = any(family(r) == "frictionless, 5 % polydisperse" for r in steady)
    fitted = {"frictional": "frictional",
              ("frictionless, 5 % polydisperse" if poly else "frictionless, monodisperse"): "frictionless"}
    heights = {}  # every thickness of a family's steady runs
    for r in steady:
        heights.setdefault(family(r), set()).add(fnum(r["H_i_d"]))
    for (fam, H), rs in sorted(groups.items()):
        I, mu = [fnum(r["I_bulk"]) for r in rs], [fnum(r["mu_bulk"]) for r in rs]
        lab = fitted.get(fam)
        pooled = imposed.get(lab, NAN) if lab else NAN
        own, _ = sw.param(f"fig1c_{lab}_H{H:g}", "threshold") if lab else (NAN, NAN)
        if not math.isfinite(own) and len(heights[fam]) == 1:
            own = pooled  # one thickness: the pooled fit is its own
        cells = []
        for mc in (0.07 if fam.startswith("frictionless") else NAN, pooled, own):
            g, rms = loglog_line(I, [m - mc for m in mu]) if math.isfinite(mc) else (NAN, NAN)
            cells.append(f"{g:.3f} ({rms:.3f}) at {mc:.3g}" if math.isfinite(g) else "—")
        out.append(f"| {fam} | {H:g} | {len(rs)} | " + " | ".join(cells) + " |")
    return out + [""]


def friction_series_section(sw: Sweep) -> list:
    out = ["## The μ_s series (Fig. S1)", "",
           "| μ_s | steady runs | μ_c (μ = μ_c + b I) | its runs (I < 0.1 where 3 or more) | γ (all I) |", "|---|---|---|---|---|"]
    found = False
    for key in sorted(k for k in sw.fits if k.startswith("figS1_mu_linear_mus")):
        tag = key.removeprefix("figS1_mu_linear_mus")  # 0.3, or 0.3_p5 for 5 % polydisperse grains
        mus, _, poly = tag.partition("_p")
        mc, mce = sw.param(key, "intercept")
        g, ge = sw.param(f"figS1_mu_power_mus{tag}", "exponent")
        n = sum(1 for r in friction_series_runs(sw.rows) if r["in_fits"] == "True" and f"{fnum(r['mu_s']):g}" == mus
                and f"{100 * poly_of(r):g}" == (poly or "0"))
        out.append(f"| {mus}{f' ({poly} % polydisperse)' if poly else ''} | {n} | {fmt(mc, mce)} | {sw.fit_span(key)} | "
                   f"{fmt(g, ge)} |")
        found = True
    if not found:
        out.append("| — | not enough steady runs per μ_s to fit | | | |")
    ordered = {}  # the series' layers the structure rule calls ordered: left out of the fits
    for r in friction_series_runs(sw.rows):
        if r.get("ordered") == "True" and r.get("status") == "done" and r.get("state") == "steady":
            ordered.setdefault(family(r), []).append(r)
    notes = []
    for fam, rs in sorted(ordered.items()):
        angles = ", ".join(f"{a:g}" for a in sorted(fnum(r["theta_deg"]) for r in rs))
        cf = [fnum(r["crystal_fraction_above_5d"]) for r in rs]
        notes.append(f"{fam}: {angles}° (crystal fraction {min(cf):.2f}–{max(cf):.2f})")
    return out + ["", "At the μ_s series' H_i; μ_s = 0.5 is the main series there. The paper: μ_c grows with μ_s, the exponents do "
                  "not change." + (" Left out as ordered (crystallised layers): " + "; ".join(notes) + "." if notes else ""), ""]


def arrest_bracket(states_by_theta: str) -> str:
    """'A–L': the highest arrested angle below the lowest steady one L (a first h_stop: the layer
    stops somewhere in between), from steady_ranges.csv's 'theta:state' list."""
    pairs = [(a, st.split("(")[0]) for a, st in (p.split(":", 1) for p in states_by_theta.split() if ":" in p)]  # (drop "(overlap 0.6)")
    steady = [fnum(a) for a, st in pairs if st == "steady"]
    if not steady:
        return "—"
    lo = min(steady)
    if any(st == "arrested" and fnum(a) == lo for a, st in pairs):
        return f"at {lo:g} (seeds differ)"
    arrested = [fnum(a) for a, st in pairs if st == "arrested" and fnum(a) < lo]
    return f"{max(arrested):g}–{lo:g}" if arrested else f"below {lo:g}"


def band_section(sw: Sweep) -> list:
    f = sw.d / "steady_ranges.csv"
    out = ["## The steady band", "",
           "| family | H_i (d) | steady θ (deg) | stops between (deg) | smallest I in the fits | states by θ |",
           "|---|---|---|---|---|---|"]
    if f.is_file():
        with open(f) as h:
            for r in csv.DictReader(h):
                fam = family({**r, "mu_r": r.get("mu_r", "0.01")})
                lo, hi = r["theta_steady_min"], r["theta_steady_max"]
                band = f"{fnum(lo):g}–{fnum(hi):g}" if lo and hi else "none"
                runs = [x for x in sw.rows if x["in_fits"] == "True" and family(x) == fam and
                        fnum(x["H_i_d"]) == fnum(r["H_i_d"])]
                i_min = min((fnum(x["I_bulk"]) for x in runs), default=NAN)
                out.append(f"| {fam} | {fnum(r['H_i_d']):g} | {band} | {arrest_bracket(r['states_by_theta'])} | "
                           f"{fmt(i_min)} | {r['states_by_theta']} |")
    return out + ["", "'stops between': the highest arrested angle below the lowest steady one, a first h_stop(θ) "
                  "(each run starts from a fresh fill, first tilted at the start-up angle, --tilt-angle).", ""]


def fault_reading(run_dir: Path) -> str:
    """What a faulted run's time series (written up to the fault) shows: the steady-state
    detector's state then, and <v_x> over the last second before it."""
    try:
        with open(run_dir / "timeseries.csv") as h:
            ts = [(fnum(r["t_s"]), fnum(r["mean_vx_m_per_s"]), r["state"]) for r in csv.DictReader(h)]
    except (OSError, KeyError):
        return "no time series"
    if len(ts) < 2:
        return "no time series"
    t1, v1, state = ts[-1]
    t0, v0, _ = min(ts, key=lambda x: abs(x[0] - (t1 - 1.0)))
    grow = (v1 - v0) / (t1 - t0) / v1 if t1 > t0 and v1 > 0 else NAN
    return (f"t = {t1:.2f} s, detector: {state}, ⟨v_x⟩ {v0:.2f} → {v1:.2f} m/s over the last {t1 - t0:.1f} s "
            f"({100 * grow:+.1f} %/s)")


def faults_section(sw: Sweep) -> list:
    """The runs a fault stopped, with what their time series show: a flow that still accelerated, or
    one the detector had called steady (a limit stopped it, not the physics)."""
    out = ["## Runs stopped by a fault", "", "| run | fault | at the fault |", "|---|---|---|"]
    n = 0
    for r in sw.rows:
        if r.get("status") != "failed":
            continue
        try:
            msg = (sw.d / "runs" / r["name"] / "sweep_failed.txt").read_text()
        except OSError:
            msg = ""
        limit = overlap_limit(msg)
        kind = (f"overlap limit {100 * limit:g} %" if limit is not None else
                "non-finite value" if "non-finite" in msg else "other (sweep_failed.txt)")
        out.append(f"| {r['name']} | {kind} | {fault_reading(sw.d / 'runs' / r['name'])} |")
        n += 1
    if not n:
        out.append("| — | none | |")
    return out + ["", "A detector state 'steady' at the fault: the detector had called the flow steady when the limit stopped it; "
                  "'transient' with ⟨v_x⟩ still growing by several % per second: it was accelerating.", ""]


def replace_in_doc(page: Path, table: list) -> None:
    """The claims table into PAGE between DOC_BEGIN and DOC_END (through a temporary file)."""
    text = page.read_text()
    if text.count(DOC_BEGIN) != 1 or text.count(DOC_END) != 1 or text.index(DOC_BEGIN) > text.index(DOC_END):
        raise SystemExit(f"paper_table: {page} needs one line '{DOC_BEGIN}' and, below it, one '{DOC_END}'")
    head, rest = text.split(DOC_BEGIN)
    tail = rest.split(DOC_END)[1]
    tmp = page.with_name(page.name + ".tmp")
    tmp.write_text(head + DOC_BEGIN + "\n" + "\n".join(table) + "\n" + DOC_END + tail)
    tmp.replace(page)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dir", required=True, type=Path, help="a sweep directory after collect and figures")
    ap.add_argument("--out", type=Path, help="the Markdown file (default DIR/table.md)")
    ap.add_argument("--doc", type=Path, help="also put the claims table into this page, between its marker lines")
    a = ap.parse_args(argv)
    sw = Sweep(a.dir)
    text = ["# The paper's claims against this sweep", "",
            f"Written by `examples/paper_sweep/paper_table.py` from `{a.dir.name}/results.csv` and `figures/fits.json`. "
            "Verdict: agrees where |ours − paper| ≤ 2σ (σ: our fit's standard error or that of the runs' mean, and the paper's "
            "error, or half a unit of the last digit of a value the paper gives as 'about'). "
            "Dumont et al., *Microscopic foundation of the μ(I) rheology for dense granular flows on inclined planes*.",
            ""]
    claims = claims_section(sw)
    text += claims + imposed_mu_c_section(sw) + friction_series_section(sw) + band_section(sw) + faults_section(sw) + grid_section(sw)
    out = a.out or a.dir / "table.md"
    tmp = out.with_name(out.name + ".tmp")
    try:
        tmp.write_text("\n".join(text))
        tmp.replace(out)  # a failed write leaves the last table in place
    except OSError as e:
        print(f"paper_table: cannot write {out}: {e}", file=sys.stderr)
        return 1
    print(f"paper_table: {out}")
    if a.doc:
        try:
            replace_in_doc(a.doc, [ln for ln in claims if ln.startswith("|")])
        except OSError as e:
            print(f"paper_table: cannot update {a.doc}: {e}", file=sys.stderr)
            return 1
        print(f"paper_table: the claims table in {a.doc}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
