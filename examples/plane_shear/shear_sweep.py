#!/usr/bin/python3
"""The mu(I) sweep of plane_shear: runs the program over a list of wall velocities V at a fixed
pressure P, for frictional and frictionless grains; merges the bulk values into one CSV; fits them
with the incline analysis's fits (paper_sweep_fit: mu - mu_c = A I^gamma, phi_c - phi = B I^alpha,
phi linear in I) and with mu(I) = mu_s + (mu_2 - mu_s) / (1 + I0 / I); and draws them (PNG + PDF)
with the inclined-plane points of docs/reproduction (docs/plane-shear.md).

A run whose summary.json holds the requested parameters is not run again: an interrupted sweep
goes on where it stopped. Only the Python standard library, numpy, scipy and matplotlib."""
from __future__ import annotations

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
# series: (mu_s, mu_r, polydispersity); frictional: the program's defaults. p5: radii uniform in
# d/2 (1 +- 0.05), as the incline's frictionless series, which a monodisperse layer orders
SERIES = {"frictional": (0.5, 0.01, 0.0), "frictionless": (0.0, 0.0, 0.0),
          "frictional_p5": (0.5, 0.01, 0.05), "frictionless_p5": (0.0, 0.0, 0.05)}
COLUMNS = ["name", "series", "mu_s", "mu_r", "polydispersity", "P_Pa", "V_m_per_s", "lx_d", "ly_d", "H_d", "seed", "I", "I_error", "mu",
           "mu_error", "phi", "phi_error", "wall_mu", "wall_mu_error", "gammadot_per_s", "P_bulk_Pa", "gap_d",
           "slip_bottom_over_V", "slip_top_over_V", "bulk_share_of_V", "wall_force_over_PA", "mobile_grains", "steps",
           "wall_s", "in_fits", "excluded"]
# Monodisperse frictionless grains order between the walls (their bulk phi reaches that of a
# close-packed crystal, 0.74), as they do on the incline; like the incline's analysis, the fits
# leave them out. A run whose bulk takes less than this share of V slides as a block on the walls:
# its bulk is not sheared and gives no point of mu(I).
NOT_FITTED = {"frictionless": "monodisperse frictionless: the layer orders"}
MIN_BULK_SHARE = 0.1


def run_name(series: str, v: float) -> str:
    return series.replace("frictionless", "fl").replace("frictional", "fr") + f"_V{v:g}"


def wanted(args, series: str, v: float) -> dict:
    """The parameters a run's summary.json must hold to count as this run."""
    mu_s, mu_r, poly = SERIES[series]
    return {"pressure_Pa": args.P, "velocity_m_per_s": v, "lx_d": args.lx, "ly_d": args.ly, "H_d": args.H,
            "transient_strain": args.transient_strain, "ramp_strain": args.ramp_strain, "measure_strain": args.measure_strain, "blocks": args.blocks,
            "mu_s": mu_s, "mu_r": mu_r, "polydispersity": poly, "seed": args.seed}


def command(args, series: str, v: float, out: Path) -> list:
    mu_s, mu_r, poly = SERIES[series]
    return [str(args.exe), "--quiet", "--overwrite", "--P", f"{args.P:g}", "--V", f"{v:g}", "--lx", f"{args.lx:g}",
            "--ly", f"{args.ly:g}", "--H", f"{args.H:g}", "--transient-strain", f"{args.transient_strain:g}", "--ramp-strain", f"{args.ramp_strain:g}",
            "--measure-strain", f"{args.measure_strain:g}", "--blocks", str(args.blocks), "--mu-s", f"{mu_s:g}",
            "--mu-r", f"{mu_r:g}", "--polydispersity", f"{poly:g}", "--seed", str(args.seed), "--out", str(out)]


def done(run_dir: Path, want: dict) -> bool:
    """True when run_dir holds a finished run of these parameters; an error when it holds another run."""
    f = run_dir / "summary.json"
    if not f.is_file():
        return False
    par = json.loads(f.read_text())["parameters"]
    diff = {k: (par.get(k), v) for k, v in want.items() if not (isinstance(par.get(k), (int, float)) and math.isclose(par[k], v))}
    if diff:
        raise SystemExit(f"shear_sweep: {run_dir} holds a run of other parameters ({diff}: found, wanted); "
                         "choose another --out")
    return True


def run_all(args, out: Path) -> list:
    """Runs the missing runs; a failed run is reported and the sweep goes on (a later sweep tries
    it again). Returns the names of the failed runs."""
    # the fast runs first, both frictions in turn: an interrupted sweep already spans both curves
    todo = [(f, v) for v in sorted(args.V, reverse=True) for f in args.series]
    log = out / "commands.txt"
    failed = []
    for k, (series, v) in enumerate(todo):
        rd = out / "runs" / run_name(series, v)
        if done(rd, wanted(args, series, v)):
            print(f"[{k + 1}/{len(todo)}] {rd.name}: done before, kept", flush=True)
            continue
        cmd = command(args, series, v, rd)
        if args.nice:
            cmd = ["nice", "-n", str(args.nice)] + cmd
        # paths inside the repository as relative to it, as the commands are committed
        line = " ".join(os.path.relpath(c, REPO) if c.startswith(str(REPO) + os.sep) else c for c in cmd)
        print(f"[{k + 1}/{len(todo)}] {rd.name}: {line}", flush=True)
        t0 = time.monotonic()
        p = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.monotonic() - t0
        with open(log, "a") as o:
            o.write(f"{line}  # {wall:.1f} s wall" + (f", failed (exit {p.returncode})" if p.returncode else "") + "\n")
        if p.returncode != 0:
            print(f"    failed (exit {p.returncode}) after {wall:.1f} s: {p.stderr.strip()}", flush=True)
            failed.append(rd.name)
            continue
        print(f"    {wall:.1f} s wall", flush=True)
    return failed


def collect(args, out: Path) -> list:
    rows = []
    for series in args.series:
        for v in args.V:
            rd = out / "runs" / run_name(series, v)
            if not done(rd, wanted(args, series, v)):
                print(f"shear_sweep: {rd.name} not run yet, left out", file=sys.stderr)
                continue
            j = json.loads((rd / "summary.json").read_text())
            res, par, sy = j["results"], j["parameters"], j["system"]
            row = {"name": rd.name, "series": series, "mu_s": par["mu_s"], "mu_r": par["mu_r"],
                   "polydispersity": par["polydispersity"], "P_Pa": par["pressure_Pa"],
                   "V_m_per_s": v, "lx_d": par["lx_d"], "ly_d": par["ly_d"], "H_d": par["H_d"], "seed": par["seed"],
                   "mobile_grains": sy["mobile_grains"], "steps": j["run"]["steps"], "wall_s": j["run"]["wall_s"]}
            for k in COLUMNS:
                if k not in row:
                    row[k] = res.get(k, "")
            share = 1 - fnum(row["slip_bottom_over_V"]) - fnum(row["slip_top_over_V"])
            row["bulk_share_of_V"] = share
            why = NOT_FITTED.get(series, "")
            if not share >= MIN_BULK_SHARE:
                why = f"not sheared: the bulk takes {share:.2f} of V (< {MIN_BULK_SHARE:g})"
            if not all(math.isfinite(fnum(row[k])) for k in ("I", "mu", "phi")):
                why = "I, mu or phi not computed"
            row["in_fits"], row["excluded"] = not why, why
            rows.append(row)
    with open(out / "results.csv", "w", newline="") as o:
        w = csv.DictWriter(o, COLUMNS)
        w.writeheader()
        w.writerows(rows)
    return rows


def fnum(x) -> float:
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


def fit_tool(args, work: Path, key: str, model: str, x, y, s) -> dict:
    work.mkdir(parents=True, exist_ok=True)
    f = work / f"{key}.csv"
    with open(f, "w") as o:
        o.write("x,y,sigma\n")
        for a, b, c in zip(x, y, s):
            o.write(f"{a!r},{b!r},{c!r}\n")
    p = subprocess.run([str(args.fit_tool), model, str(f)], capture_output=True, text=True)
    try:
        res = json.loads(p.stdout)
    except ValueError:
        res = {"ok": False, "error": (p.stderr or p.stdout).strip()}
    res["file"] = f"{work.name}/{f.name}"  # relative to the sweep directory
    return res


def fit_jop(x, y, s) -> dict:
    """mu = mu_s + (mu_2 - mu_s) / (1 + I0 / I), weighted by the block errors (scipy curve_fit, the
    errors scaled by the reduced chi^2)."""
    import numpy as np
    from scipy.optimize import curve_fit

    def f(i, mu_s, mu_2, i0):
        return mu_s + (mu_2 - mu_s) / (1 + i0 / i)

    x, y, s = map(np.asarray, (x, y, s))
    try:
        p, c = curve_fit(f, x, y, p0=(y.min(), y.max() + 0.2, 0.3), sigma=s, maxfev=20000)
    except (RuntimeError, ValueError) as e:
        return {"ok": False, "error": str(e)}
    e = np.sqrt(np.diag(c))
    chi2 = float(np.sum(((y - f(x, *p)) / s) ** 2) / max(1, len(x) - 3))
    # data that do not bend over in the range measured leave mu_2 and I0 unbounded
    ok = bool(np.all(np.isfinite(e)) and np.all(e < np.abs(p)))
    r = {"model": "mu_s + (mu_2 - mu_s) / (1 + I0 / I)", "ok": ok, "points": len(x),
         "params": {n: {"value": float(a), "error": float(b)} for n, a, b in zip(("mu_s", "mu_2", "I0"), p, e)},
         "chi2_reduced": chi2}
    if not ok:
        r["error"] = "ill-determined: a parameter's error exceeds its value (mu does not bend over in the range of I)"
    return r


def fit_all(args, out: Path, rows: list) -> dict:
    fits = {}
    for series in args.series:
        rs = [r for r in rows if r["series"] == series and r["in_fits"]]
        if len(rs) < 4:
            continue
        x = [fnum(r["I"]) for r in rs]
        err = lambda k: [fnum(r[k + "_error"]) if fnum(r[k + "_error"]) > 0 else 1e-3 for r in rs]
        mu, phi = [fnum(r["mu"]) for r in rs], [fnum(r["phi"]) for r in rs]
        work = out / "fit_inputs"
        fits[f"mu_{series}_above"] = fit_tool(args, work, f"mu_{series}", "above", x, mu, err("mu"))
        fits[f"mu_{series}_jop"] = fit_jop(x, mu, err("mu"))
        fits[f"phi_{series}_below"] = fit_tool(args, work, f"phi_{series}", "below", x, phi, err("phi"))
        fits[f"phi_{series}_linear"] = fit_tool(args, work, f"phi_{series}_linear", "linear", x, phi, err("phi"))
    (out / "fits.json").write_text(json.dumps({"note": "plane_shear sweep fits; x = I, weights 1 / block error", "fits": fits},
                                              indent=1) + "\n")
    return fits


def incline_points() -> dict:
    """The inclined-plane bulk points committed in docs/reproduction: the quick sweep's runs in its
    fits (results.csv, in_fits), and the paper-scale runs (runs/*/summary.json), split by whether
    their layer is ordered."""
    pts = {}
    f = REPO / "docs" / "reproduction" / "results.csv"
    if f.is_file():
        for r in csv.DictReader(open(f)):
            if r["in_fits"] == "True" and fnum(r["mu_r"]) in (0.0, 0.01) and fnum(r["mu_s"]) in (0.0, 0.5):
                poly = f", polydispersity {fnum(r['polydispersity']):g}" if fnum(r["polydispersity"]) else ", monodisperse"
                pts.setdefault(f"incline quick sweep, {r['friction']}{poly}", []).append(
                    (fnum(r["I_bulk"]), fnum(r["mu_bulk"]), fnum(r["phi_bulk"])))
    for s in sorted((REPO / "docs" / "reproduction" / "paper_scale" / "runs").glob("*/summary.json")):
        j = json.loads(s.read_text())
        res, par = j["results"], j["parameters"]
        fr = "frictional" if par.get("mu_s", 0) > 0 else "frictionless"
        poly = f", polydispersity {par.get('polydispersity', 0):g}" if par.get("polydispersity", 0) else ", monodisperse"
        ordered = j.get("structure", {}).get("ordered") is True
        key = f"incline paper scale, {fr}{poly}" + (" (ordered layer)" if ordered else "")
        pts.setdefault(key, []).append((fnum(res["I_bulk"]), fnum(res["mu_bulk"]), fnum(res["phi_bulk"])))
    return pts


def compare_incline(args, out: Path, rows: list) -> None:
    """incline_comparison.csv: each fitted plane-shear point against the incline's mu and phi at
    its I, interpolated linearly in log I between the incline points of the same grains (not
    ordered) that bracket it; empty where none do."""
    import numpy as np
    pts = incline_points()
    match = {"frictional": "frictional, monodisperse", "frictional_p5": "frictional, polydispersity 0.05",
             "frictionless": "frictionless, monodisperse", "frictionless_p5": "frictionless, polydispersity 0.05"}
    with open(out / "incline_comparison.csv", "w", newline="") as o:
        w = csv.writer(o)
        w.writerow(["name", "I", "mu", "phi", "incline_points", "mu_incline", "phi_incline", "mu_minus_incline",
                    "phi_minus_incline"])
        for r in rows:
            if not r["in_fits"]:
                continue
            ps = sorted(p for k, v in pts.items() if k.endswith(match[r["series"]]) for p in v)
            i = fnum(r["I"])
            if len(ps) < 2 or not ps[0][0] <= i <= ps[-1][0]:
                w.writerow([r["name"], i, r["mu"], r["phi"], len(ps), "", "", "", ""])
                continue
            li = np.log([p[0] for p in ps])
            mu_i = float(np.interp(np.log(i), li, [p[1] for p in ps]))
            phi_i = float(np.interp(np.log(i), li, [p[2] for p in ps]))
            w.writerow([r["name"], i, r["mu"], r["phi"], len(ps), mu_i, phi_i, fnum(r["mu"]) - mu_i, fnum(r["phi"]) - phi_i])


def plot(args, out: Path, rows: list, fits: dict) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 7.5))
    style = {"frictional": dict(color="C0", marker="o"), "frictionless": dict(color="C3", marker="D", mfc="none"),
             "frictional_p5": dict(color="C2", marker="o", mfc="none"), "frictionless_p5": dict(color="C3", marker="D")}
    for series in args.series:
        out_of_fits = [r for r in rows if r["series"] == series and not r["in_fits"]]
        for ax, k in ((a1, "mu"), (a2, "phi")):
            ax.plot([fnum(r["I"]) for r in out_of_fits], [fnum(r[k]) for r in out_of_fits], ls="none", ms=6, color="0.6",
                    marker=style[series]["marker"], mfc="none", label=f"plane shear, {series}, not fitted" if out_of_fits else None)
        rs = [r for r in rows if r["series"] == series and r["in_fits"]]
        if not rs:
            continue
        x = np.array([fnum(r["I"]) for r in rs])
        for ax, k in ((a1, "mu"), (a2, "phi")):
            ax.errorbar(x, [fnum(r[k]) for r in rs], yerr=[fnum(r[k + "_error"]) for r in rs],
                        xerr=[fnum(r["I_error"]) for r in rs], ls="none", ms=6, label=f"plane shear, {series}",
                        **style[series])
        xs = np.geomspace(x.min() * 0.8, x.max() * 1.2, 200)
        f = fits.get(f"mu_{series}_jop", {})
        if f.get("ok"):
            p = {n: v["value"] for n, v in f["params"].items()}
            a1.plot(xs, p["mu_s"] + (p["mu_2"] - p["mu_s"]) / (1 + p["I0"] / xs), "-", color=style[series]["color"], lw=1,
                    label=f"$\\mu_s$ + ($\\mu_2$-$\\mu_s$)/(1+$I_0$/I): {p['mu_s']:.3f}, {p['mu_2']:.3f}, {p['I0']:.3f}")
        f = fits.get(f"mu_{series}_above", {})
        if f.get("ok"):
            p = {n: v["value"] for n, v in f["params"].items()}
            a1.plot(xs, p["threshold"] + p["amplitude"] * xs ** p["exponent"], ":", color=style[series]["color"], lw=1,
                    label=f"$\\mu_c$ + A $I^\\gamma$: $\\mu_c$ = {p['threshold']:.3f}, $\\gamma$ = {p['exponent']:.2f}")
        f = fits.get(f"phi_{series}_linear", {})
        if f.get("ok"):
            p = {n: v["value"] for n, v in f["params"].items()}
            a2.plot(xs, p["intercept"] + p["slope"] * xs, "-", color=style[series]["color"], lw=1,
                    label=f"{p['intercept']:.3f} {p['slope']:+.3f} I")
    k = 4
    for other in args.compare:  # other sweeps' fitted points: another P, size or seed
        groups = {}
        for r in csv.DictReader(open(other / "results.csv")):
            if r["in_fits"] == "True":
                groups.setdefault(r["series"], []).append(r)
        for series, rs in groups.items():
            r0 = rs[0]
            lab = (f"plane shear, {series}, P = {fnum(r0['P_Pa']):g} Pa, {fnum(r0['lx_d']):g} x {fnum(r0['ly_d']):g} d, "
                   f"H = {fnum(r0['H_d']):g} d, seed {r0['seed']}")
            for ax, q in ((a1, "mu"), (a2, "phi")):
                ax.errorbar([fnum(r["I"]) for r in rs], [fnum(r[q]) for r in rs], yerr=[fnum(r[q + "_error"]) for r in rs],
                            ls="none", ms=5, color=f"C{k}", marker=style.get(series, {}).get("marker", "o"), mfc="none", label=lab)
            k += 1
    grey = {"frictional": "0.45", "frictionless": "C1"}
    for k, (key, ps) in enumerate(incline_points().items()):
        fr = "frictionless" if "frictionless" in key else "frictional"
        if not any(x.split("_")[0] == fr for x in args.series):
            continue
        x = [p[0] for p in ps]
        open_marker = "ordered" in key or "quick" in key
        sty = dict(ls="none", ms=5, marker="s" if "quick" in key else "^" if "polydispersity" in key else "v", color=grey[fr],
                   mfc="none" if open_marker else grey[fr], label=key)
        a1.plot(x, [p[1] for p in ps], **sty)
        a2.plot(x, [p[2] for p in ps], **sty)
    for ax, lab in ((a1, r"$\mu$"), (a2, r"$\phi$")):
        ax.set_xscale("log")
        ax.set_xlabel("$I$")
        ax.set_ylabel(lab)
        ax.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=1, frameon=False)
    fig.suptitle(f"plane shear (p5: polydispersity 0.05) at P = {args.P:g} Pa, {args.lx:g} d x {args.ly:g} d, H = {args.H:g} d, "
                 f"strains {args.transient_strain:g} + {args.measure_strain:g}; grey/orange: inclined plane", fontsize=9)
    fig.tight_layout()
    fig.subplots_adjust(bottom=0.36)
    for ext in ("png", "pdf"):
        fig.savefig(out / f"mu_phi_I.{ext}", dpi=150)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=REPO / "out" / "plane_shear_sweep", help="sweep directory (runs/, results.csv, ...)")
    ap.add_argument("--exe", type=Path, default=REPO / "build" / "examples" / "plane_shear")
    ap.add_argument("--fit-tool", type=Path, default=REPO / "build" / "examples" / "paper_sweep" / "paper_sweep_fit")
    ap.add_argument("--V", type=float, nargs="+", default=[0.04, 0.1, 0.2, 0.5, 1.0, 2.0, 3.0], help="wall velocities, m/s")
    ap.add_argument("--series", nargs="+", choices=list(SERIES), default=["frictional", "frictionless"],
                    help="grain series: friction and polydispersity (SERIES)")
    ap.add_argument("--P", type=float, default=1000.0)
    ap.add_argument("--lx", type=float, default=10.0)
    ap.add_argument("--ly", type=float, default=10.0)
    ap.add_argument("--H", type=float, default=12.0)
    ap.add_argument("--transient-strain", type=float, default=10.0)
    ap.add_argument("--ramp-strain", type=float, default=1.0)
    ap.add_argument("--measure-strain", type=float, default=20.0)
    ap.add_argument("--blocks", type=int, default=5)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--nice", type=int, default=19, help="niceness of the runs (0: none)")
    ap.add_argument("--compare", type=Path, nargs="*", default=[], help="other sweep directories whose fitted points the figure shows")
    ap.add_argument("--no-run", action="store_true", help="only merge, fit and plot the finished runs")
    ap.add_argument("--no-plot", action="store_true")
    args = ap.parse_args(argv)
    if any(not (v > 0) for v in args.V):
        ap.error("--V: every velocity must be > 0 m/s")
    args.out.mkdir(parents=True, exist_ok=True)
    failed = []
    if not args.no_run:
        if not os.access(args.exe, os.X_OK):
            ap.error(f"--exe: {args.exe} is not an executable (build it: cmake --build build --target plane_shear)")
        failed = run_all(args, args.out)
    rows = collect(args, args.out)
    fits = fit_all(args, args.out, rows) if args.fit_tool.is_file() else {}
    if not args.fit_tool.is_file():
        print(f"shear_sweep: no fit tool at {args.fit_tool}: no fits (build paper_sweep_fit)", file=sys.stderr)
    compare_incline(args, args.out, rows)
    if not args.no_plot:
        plot(args, args.out, rows, fits)
    for k, f in fits.items():
        ps = ", ".join(f"{n} = {v['value']:.4g} +- {v['error']:.2g}" for n, v in f.get("params", {}).items())
        print(f"{k}: {ps if f.get('ok') else f.get('error', 'failed')}")
    if failed:
        print(f"shear_sweep: {len(failed)} run(s) failed, left out: {' '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
