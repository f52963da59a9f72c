"""The figures of the paper sweep (`sweep.py figures`): Fig. 1b-d, 2a-d, S1-S3 (PNG + CSV) and the
fits (fits.json) in DIR/figures, from the runs that `sweep.py collect` merges. See docs/sweep.md."""
from __future__ import annotations

import contextlib
import csv
import json
import math
import os
import subprocess
import sys
import traceback
from pathlib import Path

from sweep import REPO, collect, fnum, load_grid, sweep_dir, why_excluded

# The paper's published values, marked where the figures compare with them (docs/reproduction.md).
PAPER = "Dumont et al."
PAPER_GAMMA = {"frictional": 0.95, "frictionless": 0.40}  # mu - mu_c = A I^gamma (frictional: I < 0.1)
PAPER_ALPHA = {"frictional": 0.89, "frictionless": 0.73}  # phi_c - phi = B I^alpha
PAPER_PHI_C = {"frictional": 0.6, "frictionless": 0.64}
PAPER_MU_C_FRICTIONLESS = 0.1
PAPER_LC = (0.25, 1.5, 0.52)  # l_c/d = a (1 + b / I^beta)
PAPER_TAU = 0.26  # tau = 0.26 d / (l_c gammadot)
PAPER_BETA_I_MAX = 0.07  # l_c/d ~ I^-0.52 "for small I values (I < 0.07)"
PAPER_GAMMA_I_SPLIT = 0.1  # frictional gamma = 0.95 for I <~ 0.1, closer to 0.4 above


def find_fit_tool(args) -> Path:
    for c in (getattr(args, "fit_tool", None), os.environ.get("RHEODEM_SWEEP_FIT"),
              REPO / "build" / "examples" / "paper_sweep" / "paper_sweep_fit"):
        if c and Path(c).is_file():
            return Path(c).resolve()
    raise SystemExit("sweep: paper_sweep_fit not found; build it (cmake --build build --target paper_sweep_fit, with "
                     "add_subdirectory(paper_sweep) in examples/CMakeLists.txt) or pass --fit-tool PATH")


class Fitter:
    def __init__(self, tool: Path, work: Path):
        self.tool, self.work, self.fits = tool, work, {}
        work.mkdir(parents=True, exist_ok=True)

    def __call__(self, key: str, model: str, x, y, sigma=None) -> dict:
        f = self.work / f"{key}.csv"
        with open(f, "w") as o:
            o.write("x,y,sigma\n" if sigma is not None else "x,y\n")
            for k in range(len(x)):
                o.write(f"{x[k]!r},{y[k]!r}" + (f",{sigma[k]!r}" if sigma is not None else "") + "\n")
        p = subprocess.run([str(self.tool), model, str(f)], capture_output=True, text=True)
        try:
            res = json.loads(p.stdout)
        except ValueError:
            res = {"ok": False, "error": (p.stderr or p.stdout).strip()}
        res["points"] = res.get("points", len(x))
        if "file" in res:  # relative to figures/, so that a committed fits.json names no machine's path
            res["file"] = f"{self.work.name}/{f.name}"
        self.fits[key] = res
        return res

    def scaling(self, key, alpha, beta, gamma):
        a = [str(v) for e in (alpha, beta, gamma) for v in e]
        p = subprocess.run([str(self.tool), "scaling", *a], capture_output=True, text=True)
        try:
            self.fits[key] = json.loads(p.stdout)
        except ValueError:
            self.fits[key] = {"ok": False, "error": p.stderr.strip()}


def pv(fit, name):
    """(value, error) of a parameter, or (nan, nan)."""
    if not fit or not fit.get("ok"):
        return float("nan"), float("nan")
    q = (fit.get("params") or {}).get(name) or {}
    v, e = q.get("value"), q.get("error")
    return (float("nan") if v is None else v), (float("nan") if e is None else e)


def pm(fit, name, digits=2):
    v, e = pv(fit, name)
    if not math.isfinite(v):
        return "n/a"
    return f"{v:.{digits}f}" + (f" ± {e:.{digits}f}" if math.isfinite(e) else "")


def pmg(fit, name):
    v, e = pv(fit, name)
    return "n/a" if not math.isfinite(v) else f"{v:.4g} ± {e:.2g}"


def write_csv(path: Path, header: list, rows: list, notes=()):
    with open(path, "w", newline="") as f:
        for n in notes:
            f.write(f"# {n}\n")
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow(["" if (isinstance(v, float) and not math.isfinite(v)) else v for v in r])


def read_profiles(path: Path):
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#")]
    rd = csv.DictReader(lines)
    cols = {}
    for row in rd:
        for k, v in row.items():
            cols.setdefault(k, []).append(fnum(v))
    return cols


def read_table(path: Path):
    return read_profiles(path)


def cmd_figures(args):
    import numpy as np  # noqa: F401  (matplotlib needs it)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = sweep_dir(args)
    g = load_grid(args, d, write=False)
    rows = collect(d, g, quiet=True)
    tool = find_fit_tool(args)
    out = d / "figures"
    out.mkdir(parents=True, exist_ok=True)
    fit = Fitter(tool, out / "fit_inputs")
    notes = []
    drawn, failed = {}, {}  # figure -> its legend texts; figure -> why it could not be drawn

    @contextlib.contextmanager
    def section(name):
        """One figure: whatever stops it (a file that cannot be read, a value that is not a number)
        is reported with the figure's name, and the other figures are still drawn."""
        try:
            yield
        except Exception as e:  # noqa: BLE001  (reported, and the exit status says so)
            where = traceback.extract_tb(e.__traceback__)[-1]
            failed[name] = f"{type(e).__name__}: {e} ({Path(where.filename).name} line {where.lineno})"
            print(f"figures: error: {name}: {failed[name]}", file=sys.stderr)
        finally:
            plt.close("all")

    summaries = {}

    def summary_of(r):
        """A run's summary.json, {} where it cannot be read (collect has said so in results.csv)."""
        if r["name"] not in summaries:
            try:
                s = json.loads((d / "runs" / r["name"] / "summary.json").read_text())
            except (OSError, ValueError):
                s = {}
            summaries[r["name"]] = s if isinstance(s, dict) else {}
        return summaries[r["name"]]

    def err(r, key):
        """A run's error from its summary.json (the block standard errors of results, the fits' errors
        of microscopic); nan where the summary does not define it."""
        s = summary_of(r)
        for part in ("results", "microscopic"):
            v = (s.get(part) or {}).get(key)
            if v is not None:
                return fnum(v)
        return float("nan")

    done = [r for r in rows if r["status"] == "done" and math.isfinite(fnum(r["I_bulk"])) and fnum(r["I_bulk"]) > 0]
    steady = [r for r in done if r["in_fits"]]
    excluded = [r for r in done if not r["in_fits"]]
    msg = (f"fits use the {len(steady)} finished steady runs; {len(excluded)} finished non-steady runs are drawn as open "
           f"grey markers and excluded from every fit" + (": " + ", ".join(f"{r['name']} ({why_excluded(r)})" for r in excluded)
                                                          if excluded else ""))
    notes.append(msg)
    print("figures: " + msg)

    def is_fl(r):
        return r["friction"] == "frictionless"

    def main_fr(r):
        return r["friction"] == "frictional" and abs(fnum(r["mu_s"]) - 0.5) < 1e-9 and abs(fnum(r["mu_r"]) - 0.01) < 1e-9

    FR = dict(marker="o", color="C0", ls="none", mfc="C0", ms=6)
    FL = dict(marker="D", color="C3", ls="none", mfc="C3", ms=6)
    EXC = dict(ls="none", mfc="none", color="0.6", ms=6)

    def col(rs, k):
        return [fnum(r[k]) for r in rs]

    fr = [r for r in steady if main_fr(r)]
    fl = [r for r in steady if is_fl(r)]
    # One frictionless family in the fits: the polydisperse one where it has steady runs (the
    # monodisperse runs order, and are excluded anyway), never the two mixed.
    fl_poly = [r for r in fl if fnum(r["polydispersity"]) > 0]
    if fl_poly and len(fl_poly) != len(fl):
        dropped = [r["name"] for r in fl if fnum(r["polydispersity"]) <= 0 or not math.isfinite(fnum(r["polydispersity"]))]
        notes.append("frictionless fits use the polydisperse series only; monodisperse steady runs not fitted: " +
                     ", ".join(dropped))
    if fl_poly:
        fl = fl_poly
        steady = [r for r in steady if not is_fl(r) or r in fl]
    FL_LAB = "frictionless, 5 % polydisperse" if fl_poly else "frictionless"

    def disp(lab):  # legend text of a family key
        return FL_LAB if lab == "frictionless" else lab

    def mu_of(r):
        m = fnum(r["mu_bulk"])
        return m if math.isfinite(m) else fnum(r["tan_theta"])

    def mu_err(r):  # tan(theta), used where mu_bulk is undefined, has no error bar
        return err(r, "mu_bulk_error") if math.isfinite(fnum(r["mu_bulk"])) else float("nan")

    def points(ax, rs, xk, ys, yerr, xerr_key="I_bulk_error", **sty):
        """Runs as markers with error bars (x: the error named xerr_key, y: yerr, one per run)."""
        xerr = [err(r, xerr_key) for r in rs] if xerr_key else None
        ax.errorbar(col(rs, xk), ys, xerr=xerr, yerr=yerr, capsize=2, elinewidth=0.8, **sty)

    def paper_slope(ax, rs, ys, form, label, color):
        """The paper's exponent as a guide line through the middle run: form(k, I) = k I^expo."""
        pts = sorted((fnum(r["I_bulk"]), y) for r, y in zip(rs, ys) if math.isfinite(y))
        if not pts:
            return
        i0, y0 = pts[len(pts) // 2]
        k = form(None, i0, y0)
        xs = Ispan(rs)
        ax.plot(xs, form(k, xs, None), "-.", color=color, lw=1, alpha=0.7, label=label)

    def scatter_excluded(ax, xk, yfun):
        ex_fr = [r for r in excluded if not is_fl(r)]
        ex_fl = [r for r in excluded if is_fl(r)]
        for grp, m, lab in ((ex_fr, "o", "frictional, not steady or ordered (excluded)"),
                            (ex_fl, "D", "frictionless, not steady or ordered (excluded)")):
            xs = [fnum(r[xk]) for r in grp]
            ys = [yfun(r) for r in grp]
            # arrested runs (I ~ 1e-7: creep) would stretch the I axis over decades: left out of the plot
            lo = 1e-4 if xk == "I_bulk" else 0.0
            pts = [(a, b) for a, b in zip(xs, ys) if math.isfinite(a) and math.isfinite(b) and a > lo and b > 0]
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=m, label=disp(lab), **EXC)

    def by_H(rs):
        out_ = {}
        for r in rs:
            out_.setdefault(fnum(r["H_i_d"]), []).append(r)
        return dict(sorted(out_.items()))

    def save(fig, name):
        """NAME.png (raster) and NAME.pdf (vector; no creation date, so the same runs give the same file)."""
        fig.tight_layout()
        fig.savefig(out / f"{name}.png", dpi=130)
        fig.savefig(out / f"{name}.pdf", metadata={"CreationDate": None})
        drawn[name] = [t.get_text() for a in fig.axes if a.get_legend() for t in a.get_legend().get_texts()]
        plt.close(fig)

    def finish(fig, ax, name, title):
        ax.set_title(title, fontsize=9)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
        save(fig, name)

    def Ispan(rs, lo=None, hi=None):
        xs = [fnum(r["I_bulk"]) for r in rs]
        a, b = (min(xs), max(xs)) if xs else (1e-3, 1)
        return np.geomspace(lo or a * 0.8, hi or b * 1.2, 100)

    fits_1c, fits_1d, f_pow = {}, {}, None  # the fits the scaling check uses, whichever figures fail
    # --- Fig. 1b: mu(I) ---------------------------------------------------------------------
    with section("fig1b_mu_I"):
        fig, ax = plt.subplots(figsize=(5, 4))
        rows_1b = []
        for H, rs in by_H(fr).items():
            points(ax, rs, "I_bulk", [mu_of(r) for r in rs], [mu_err(r) for r in rs], label=f"frictional, $H_i$ = {H:g} d",
                   **{**FR, "color": None, "mfc": None})
        if fl:
            points(ax, fl, "I_bulk", [mu_of(r) for r in fl], [mu_err(r) for r in fl], label=FL_LAB, **FL)
            ax.axhline(PAPER_MU_C_FRICTIONLESS, color="C3", ls=":", lw=1,
                       label=f"frictionless $\\mu_c \\approx$ {PAPER_MU_C_FRICTIONLESS:g} ({PAPER})")
        scatter_excluded(ax, "I_bulk", mu_of)
        for r in fr + fl + excluded:
            rows_1b.append([r["name"], r["friction"], r["mu_s"], r["H_i_d"], r["theta_deg"], r["state"], r["in_fits"],
                            fnum(r["I_bulk"]), mu_of(r), fnum(r["tan_theta"])])
        ax.set_xscale("log")
        ax.set_xlabel("$I$")
        ax.set_ylabel(r"$\mu$")
        finish(fig, ax, "fig1b_mu_I", "Fig. 1b: friction law (circles frictional, diamonds frictionless)")
        write_csv(out / "fig1b_mu_I.csv", ["name", "friction", "mu_s", "H_i_d", "theta_deg", "state", "in_fits", "I", "mu",
                                           "tan_theta"], rows_1b, notes=["mu = -sigma_xz/sigma_zz in the bulk (mu_bulk)", msg])

    # --- Fig. 1c: mu - mu_c vs I, fits mu - mu_c = A I^gamma ----------------------------------
    with section("fig1c_mu_minus_muc"):
        fits_1c = {}
        for lab, rs in (("frictional", fr), ("frictionless", fl)):
            if len(rs) >= 4:
                fits_1c[lab] = fit(f"fig1c_{lab}", "above", col(rs, "I_bulk"), [mu_of(r) for r in rs])
            per_h = by_H(rs)
            for H, rh in per_h.items():  # per thickness too: a local mu(I) would not depend on H_i
                if len(per_h) > 1 and len(rh) >= 4:
                    fit(f"fig1c_{lab}_H{H:g}", "above", col(rh, "I_bulk"), [mu_of(r) for r in rh])
            small = [r for r in rs if fnum(r["I_bulk"]) < PAPER_GAMMA_I_SPLIT]
            large = [r for r in rs if fnum(r["I_bulk"]) >= PAPER_GAMMA_I_SPLIT]
            # the paper's change of exponent (frictional grains); the frictionless split for comparison
            for part, op, sel in (("lt", "<", small), ("ge", ">=", large)):  # fits.json: fig1c_FAMILY_I_lt_0.1, ...
                if len(sel) >= 4 and len(sel) < len(rs):
                    cut = f"{PAPER_GAMMA_I_SPLIT:g}"
                    fits_1c[f"{lab}_I{op}{cut}"] = fit(f"fig1c_{lab}_I_{part}_{cut}", "above", col(sel, "I_bulk"),
                                                       [mu_of(r) for r in sel])
        fig, ax = plt.subplots(figsize=(5, 4))
        rows_1c = []
        for lab, rs, sty, ls in (("frictional", fr, FR, "-"), ("frictionless", fl, FL, "--")):
            f = fits_1c.get(lab)
            muc, _ = pv(f, "threshold")
            if not rs:
                continue
            shown = f"$\\mu_c$ = {muc:.3f}"
            if not math.isfinite(muc):  # too few steady runs to fit: shift by the smallest value, for display only
                muc = min(mu_of(r) for r in rs) - 1e-3
                shown = f"no fit ({len(rs)} runs), shifted by {muc:.3f}"
            ys = [mu_of(r) - muc for r in rs]
            points(ax, rs, "I_bulk", ys, [mu_err(r) for r in rs], label=f"{disp(lab)} ({shown})", **sty)
            paper_slope(ax, rs, ys, lambda k, i, y, g_=PAPER_GAMMA[lab]: y / i ** g_ if k is None else k * i ** g_,
                        f"{lab}: $\\gamma$ = {PAPER_GAMMA[lab]:g}" + (" ($I$ < 0.1)" if lab == "frictional" else "") + f" ({PAPER})",
                        sty["color"])
            for r, y in zip(rs, ys):
                rows_1c.append([r["name"], lab, r["H_i_d"], r["theta_deg"], fnum(r["I_bulk"]), mu_of(r), muc, y])
            if f and f.get("ok"):
                A, _ = pv(f, "amplitude")
                gam, _ = pv(f, "exponent")
                xs = Ispan(rs)
                ax.plot(xs, A * xs ** gam, ls, color=sty["color"], label=f"fit: $\\gamma$ = {pm(f, 'exponent')}")
        f = fits_1c.get(f"frictional_I<{PAPER_GAMMA_I_SPLIT:g}")
        if f and f.get("ok"):
            muc, _ = pv(f, "threshold")
            A, _ = pv(f, "amplitude")
            gam, _ = pv(f, "exponent")
            xs = Ispan([r for r in fr if fnum(r["I_bulk"]) < PAPER_GAMMA_I_SPLIT])
            ax.plot(xs, A * xs ** gam, ":", color="C0",
                    label=f"frictional, $I$ < {PAPER_GAMMA_I_SPLIT:g}: $\\gamma$ = {pm(f, 'exponent')}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("$I$")
        ax.set_ylabel(r"$\mu - \mu_c$")
        finish(fig, ax, "fig1c_mu_minus_muc", r"Fig. 1c: $\mu - \mu_c = A I^\gamma$ (dash-dot: the paper's $\gamma$)")
        write_csv(out / "fig1c_mu_minus_muc.csv", ["name", "friction", "H_i_d", "theta_deg", "I", "mu", "mu_c", "mu_minus_mu_c"],
                  rows_1c, notes=[f"fit {k}: mu_c = {pm(v, 'threshold', 4)}, A = {pm(v, 'amplitude', 3)}, "
                                  f"gamma = {pm(v, 'exponent', 3)}" for k, v in fits_1c.items()] + [msg])

    # --- Fig. 1d: phi/phi_c vs I, fits phi_c - phi = B I^alpha --------------------------------
    with section("fig1d_phi_over_phic"):
        fits_1d = {}
        for lab, rs in (("frictional", fr), ("frictionless", fl)):
            if len(rs) >= 4:
                fits_1d[lab] = fit(f"fig1d_{lab}", "below", col(rs, "I_bulk"), col(rs, "phi_bulk"))
        fig, ax = plt.subplots(figsize=(5, 4))
        rows_1d = []
        for lab, rs, sty, ls in (("frictional", fr, FR, "-"), ("frictionless", fl, FL, "--")):
            if not rs:
                continue
            f = fits_1d.get(lab)
            phic, _ = pv(f, "threshold")
            shown = f"$\\phi_c$ = {phic:.3f}"
            if not math.isfinite(phic):
                phic = PAPER_PHI_C[lab]  # the paper's value, for display only
                shown = f"no fit ({len(rs)} runs), paper's $\\phi_c$ = {phic:g}"
            ys = [fnum(r["phi_bulk"]) / phic for r in rs]
            points(ax, rs, "I_bulk", ys, [err(r, "phi_bulk_error") / phic for r in rs], label=f"{disp(lab)} ({shown})", **sty)
            ax.axhline(PAPER_PHI_C[lab] / phic, color=sty["color"], ls=":", lw=1,
                       label=f"{lab}: $\\phi_c \\approx$ {PAPER_PHI_C[lab]:g} ({PAPER})")
            paper_slope(ax, rs, ys,
                        lambda k, i, y, a_=PAPER_ALPHA[lab]: (1 - y) / i ** a_ if k is None else 1 - k * i ** a_,
                        f"{lab}: $\\alpha$ = {PAPER_ALPHA[lab]:g} ({PAPER})", sty["color"])
            for r, y in zip(rs, ys):
                rows_1d.append([r["name"], lab, r["H_i_d"], r["theta_deg"], fnum(r["I_bulk"]), fnum(r["phi_bulk"]), phic, y])
            if f and f.get("ok"):
                B, _ = pv(f, "amplitude")
                al, _ = pv(f, "exponent")
                xs = Ispan(rs)
                ax.plot(xs, 1 - B / phic * xs ** al, ls, color=sty["color"], label=f"fit: $\\alpha$ = {pm(f, 'exponent')}")
        scatter_excluded(ax, "I_bulk", lambda r: fnum(r["phi_bulk"]) / 0.6)
        ax.set_xscale("log")
        ax.set_xlabel("$I$")
        ax.set_ylabel(r"$\phi/\phi_c$")
        finish(fig, ax, "fig1d_phi_over_phic", r"Fig. 1d: $\phi/\phi_c = 1 - a I^\alpha$ (dash-dot: the paper's $\alpha$)")
        write_csv(out / "fig1d_phi_over_phic.csv", ["name", "friction", "H_i_d", "theta_deg", "I", "phi", "phi_c", "phi_over_phi_c"],
                  rows_1d, notes=[f"fit {k}: phi_c = {pm(v, 'threshold', 4)}, B = {pm(v, 'amplitude', 3)}, "
                                  f"alpha = {pm(v, 'exponent', 3)}" for k, v in fits_1d.items()] + [msg])

    # --- Fig. 2a: delta v / (gammadot d) vs I: I^-beta at small I, crossover a (1 + b / I^beta) ---
    with section("fig2a_dv_over_gammadot_d"):
        both = [r for r in fr + fl if math.isfinite(fnum(r["lc_over_d"])) and fnum(r["lc_over_d"]) > 0]
        low = [r for r in both if fnum(r["I_bulk"]) < PAPER_BETA_I_MAX]
        low_label = f"I < {PAPER_BETA_I_MAX:g}"
        if len(low) < 3:  # the paper's range holds too few runs: the smallest I values instead
            low = sorted(both, key=lambda r: fnum(r["I_bulk"]))[:max(3, len(both) // 2)]
            low_label = f"the {len(low)} smallest I (too few runs with I < {PAPER_BETA_I_MAX:g})"
        f_pow = fit("fig2a_power_low_I", "power", col(low, "I_bulk"), col(low, "lc_over_d")) if len(low) >= 3 else None
        f_cross = fit("fig2a_crossover", "crossover", col(both, "I_bulk"), col(both, "lc_over_d")) if len(both) >= 4 else None
        fig, ax = plt.subplots(figsize=(5, 4))
        for lab, rs, sty in (("frictional", [r for r in both if not is_fl(r)], FR), ("frictionless", [r for r in both if is_fl(r)], FL)):
            if rs:
                points(ax, rs, "I_bulk", col(rs, "lc_over_d"), [err(r, "lc_over_d_error") for r in rs], label=disp(lab), **sty)
        scatter_excluded(ax, "I_bulk", lambda r: fnum(r["lc_over_d"]))
        xs = Ispan(both or done, 3e-3, 1.0)
        if f_pow and f_pow.get("ok"):
            c, _ = pv(f_pow, "prefactor")
            be, _ = pv(f_pow, "exponent")
            ax.plot(xs, c * xs ** -be, "k--", label=f"$I^{{-\\beta}}$ fit ({low_label}): $\\beta$ = {pm(f_pow, 'exponent')}")
        if f_cross and f_cross.get("ok"):
            a, _ = pv(f_cross, "a")
            b, _ = pv(f_cross, "b")
            be, _ = pv(f_cross, "beta")
            ax.plot(xs, a * (1 + b * xs ** -be), "k-",
                    label=f"$a(1+b/I^\\beta)$: a = {pm(f_cross, 'a')}, b = {pm(f_cross, 'b')}, $\\beta$ = {pm(f_cross, 'beta')}")
        pa, pb, pbeta = PAPER_LC
        ax.plot(xs, pa * (1 + pb * xs ** -pbeta), ":", color="0.4", label=f"{PAPER}: {pa:g} (1 + {pb:g}/$I^{{{pbeta:g}}}$)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("$I$")
        ax.set_ylabel(r"$\overline{\delta v}/(\overline{\dot\gamma} d)$")
        finish(fig, ax, "fig2a_dv_over_gammadot_d", "Fig. 2a: cluster length $l_c/d$")
        write_csv(out / "fig2a_dv_over_gammadot_d.csv", ["name", "friction", "mu_s", "H_i_d", "theta_deg", "I", "dv_over_gammadot_d"],
                  [[r["name"], r["friction"], r["mu_s"], r["H_i_d"], r["theta_deg"], fnum(r["I_bulk"]), fnum(r["lc_over_d"])]
                   for r in both],
                  notes=[f"power fit c I^-beta over {low_label}: c = {pm(f_pow, 'prefactor', 3)}, beta = {pm(f_pow, 'exponent', 3)}",
                         f"crossover fit: a = {pm(f_cross, 'a', 3)}, b = {pm(f_cross, 'b', 3)}, beta = {pm(f_cross, 'beta', 3)}", msg])

    # --- Fig. 2b: delta v^2(z) for several theta, thickest main-series layer -------------------
    fr_done = [r for r in done if main_fr(r)]
    Hs = sorted({fnum(r["H_i_d"]) for r in fr_done if math.isfinite(fnum(r["H_i_d"]))})
    with section("fig2b_dv2_profiles"):
        fig, ax = plt.subplots(figsize=(5, 4))
        rows_2b, fits_2b = [], {}
        if Hs:
            Hmax = Hs[-1]
            sel = sorted([r for r in fr_done if fnum(r["H_i_d"]) == Hmax], key=lambda r: fnum(r["theta_deg"]))
            for k, r in enumerate(sel):
                pf = d / "runs" / r["name"] / "profiles.csv"
                if not pf.is_file():
                    continue
                p = read_profiles(pf)
                z, v2 = p.get("z_over_d_from_base", []), p.get("dvx2_m2_per_s2", [])
                H = fnum(r["H_d"])
                pts = [(a, b) for a, b, ph in zip(z, v2, p.get("phi", [])) if math.isfinite(a) and math.isfinite(b) and a >= 0
                       and (not math.isfinite(H) or a <= H)]
                if not pts:
                    continue
                c = f"C{k % 10}"
                st = "" if r["in_fits"] else f", {why_excluded(r)}"
                ax.plot([q[0] for q in pts], [q[1] for q in pts], "o" if r["in_fits"] else "s", color=c, ms=4,
                        mfc=c if r["in_fits"] else "none", label=f"$\\theta$ = {fnum(r['theta_deg']):g}°{st}")
                bulk = [q for q in pts if math.isfinite(H) and 2 <= q[0] <= H - 2]
                if r["in_fits"] and len(bulk) >= 3:
                    fl_ = fit(f"fig2b_linear_{r['name']}", "linear", [q[0] for q in bulk], [q[1] for q in bulk])
                    fits_2b[r["name"]] = fl_
                    i0, _ = pv(fl_, "intercept")
                    s1, _ = pv(fl_, "slope")
                    if math.isfinite(s1):
                        zz = np.linspace(0, H, 20)
                        ax.plot(zz, i0 + s1 * zz, "-", color=c, lw=0.8)
                for q in pts:
                    rows_2b.append([r["name"], r["theta_deg"], r["state"], q[0], q[1]])
            ax.set_title(f"$H_i$ = {Hmax:g} d", fontsize=8)
        ax.set_xlabel("$z/d$")
        ax.set_ylabel(r"$\delta v^2$ (m$^2$/s$^2$)")
        finish(fig, ax, "fig2b_dv2_profiles", "Fig. 2b: $\\delta v^2(z)$, affine guides fitted over the bulk")
        write_csv(out / "fig2b_dv2_profiles.csv", ["name", "theta_deg", "state", "z_over_d", "dvx2_m2_per_s2"], rows_2b,
                  notes=[f"linear fit {k}: intercept {pmg(v, 'intercept')} m2/s2, slope {pmg(v, 'slope')} m2/s2 per d" for k, v in
                         fits_2b.items()])

    # --- Fig. 2c: D_z vs delta v ---------------------------------------------------------------
    with section("fig2c_Dz_vs_dv"):
        dz = [r for r in fr + fl if math.isfinite(fnum(r["D_z_msd_m2_per_s"])) and math.isfinite(fnum(r["dv_bulk_m_per_s"]))]
        dz_fr = [r for r in dz if not is_fl(r)]
        f_2c = fit("fig2c_linear_frictional", "linear", col(dz_fr, "dv_bulk_m_per_s"), col(dz_fr, "D_z_msd_m2_per_s")) \
            if len(dz_fr) >= 3 else None
        fig, ax = plt.subplots(figsize=(5, 4))
        for lab, rs, sty in (("frictional", dz_fr, FR), ("frictionless", [r for r in dz if is_fl(r)], FL)):
            if rs:
                points(ax, rs, "dv_bulk_m_per_s", col(rs, "D_z_msd_m2_per_s"), col(rs, "D_z_msd_error"),
                       xerr_key="dv_bulk_m_per_s_error", label=f"{disp(lab)}, MSD", **sty)
                kub = [(fnum(r["dv_bulk_m_per_s"]), fnum(r["D_z_kubo_m2_per_s"])) for r in rs]
                kub = [q for q in kub if math.isfinite(q[1])]
                if kub:
                    ax.plot([q[0] for q in kub], [q[1] for q in kub], marker=sty["marker"], ls="none", mfc="none",
                            color=sty["color"], ms=8, label=f"{disp(lab)}, Kubo")
        if f_2c and f_2c.get("ok"):
            i0, _ = pv(f_2c, "intercept")
            s1, _ = pv(f_2c, "slope")
            xs = np.linspace(0, max(col(dz_fr, "dv_bulk_m_per_s")) * 1.1, 20)
            ax.plot(xs, i0 + s1 * xs, "k-", label=f"$D_z$ = {i0:.2e} + ({s1:.2e} m) $\\delta v$")
        ax.set_xlabel(r"$\overline{\delta v}$ (m/s)")
        ax.set_ylabel(r"$\overline{D_z}$ (m$^2$/s)")
        finish(fig, ax, "fig2c_Dz_vs_dv", "Fig. 2c: diffusion vs velocity fluctuations")
        write_csv(out / "fig2c_Dz_vs_dv.csv", ["name", "friction", "H_i_d", "theta_deg", "dv_m_per_s", "D_z_msd_m2_per_s",
                                              "D_z_msd_error", "D_z_kubo_m2_per_s", "D_z_kubo_error"],
                  [[r["name"], r["friction"], r["H_i_d"], r["theta_deg"], fnum(r["dv_bulk_m_per_s"]), fnum(r["D_z_msd_m2_per_s"]),
                    fnum(r["D_z_msd_error"]), fnum(r["D_z_kubo_m2_per_s"]), fnum(r["D_z_kubo_error"])] for r in dz],
                  notes=[f"linear fit (frictional, MSD): intercept {pmg(f_2c, 'intercept')} m2/s, slope {pmg(f_2c, 'slope')} m"])

    # --- Fig. 2d: tau vs I with 0.26 d / (l_c gammadot) -----------------------------------------
    with section("fig2d_tau_vs_I"):
        ta = [r for r in fr + fl if math.isfinite(fnum(r["tau_exp_s"])) and fnum(r["tau_exp_s"]) > 0]
        fig, ax = plt.subplots(figsize=(5, 4))
        rows_2d = []
        for lab, rs, sty in (("frictional", [r for r in ta if not is_fl(r)], FR), ("frictionless", [r for r in ta if is_fl(r)], FL)):
            if not rs:
                continue
            points(ax, rs, "I_bulk", col(rs, "tau_exp_s"), col(rs, "tau_exp_error"), label=f"{disp(lab)}: $\\tau$ (exponential fit)",
                   **sty)
            rs = sorted(rs, key=lambda r: fnum(r["I_bulk"]))
            I = np.array(col(rs, "I_bulk"))
            gd = np.abs(np.array(col(rs, "gammadot_bulk_per_s")))
            pa, pb, pbeta = PAPER_LC
            lc_paper = pa * (1 + pb * I ** -pbeta)
            pred = PAPER_TAU / (lc_paper * gd)
            # markers, not a line: each run has its own shear rate (it depends on H as well as on I)
            ax.plot(I, pred, "s", mfc="none", ls="none", color="k" if lab == "frictional" else "0.4",
                    label=f"{disp(lab)}: {PAPER}, {PAPER_TAU:g} d/($l_c\\dot\\gamma$), $l_c/d$ = {pa:g}(1 + {pb:g}/$I^{{{pbeta:g}}}$)")
            ax.plot(I, col(rs, "tau_predicted_0.26_d_over_lc_gammadot_s"), "x", color=sty["color"],
                    label=f"{disp(lab)}: {PAPER}, {PAPER_TAU:g} d/($l_c\\dot\\gamma$), measured $l_c$")
            for r, p_ in zip(rs, pred):
                rows_2d.append([r["name"], lab, r["H_i_d"], r["theta_deg"], fnum(r["I_bulk"]), fnum(r["tau_exp_s"]),
                                fnum(r["tau_exp_error"]), fnum(r["gammadot_bulk_per_s"]), p_,
                                fnum(r["tau_predicted_0.26_d_over_lc_gammadot_s"])])
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("$I$")
        ax.set_ylabel(r"$\overline{\tau}$ (s)")
        finish(fig, ax, "fig2d_tau_vs_I", "Fig. 2d: correlation time")
        write_csv(out / "fig2d_tau_vs_I.csv", ["name", "friction", "H_i_d", "theta_deg", "I", "tau_exp_s", "tau_exp_error",
                                              "gammadot_per_s", "tau_model_paper_lc_s", "tau_model_measured_lc_s"], rows_2d,
                  notes=["tau_model = 0.26 d / (l_c gammadot), d = 1 grain diameter (in l_c/d)"])

    # --- Fig. S1: mu - mu_c and phi_c - phi for the mu_s series --------------------------------
    with section("figS1_friction_series"):
        ser = [r for r in steady if "mu_s" in str(r["series"]).split("+") or (r["series"] == "extra" and r["friction"] == "frictional")]
        by_mus = {}
        for r in ser:
            by_mus.setdefault(fnum(r["mu_s"]), []).append(r)
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 4))
        rows_s1, fits_s1 = [], {}
        for k, (mus, rs) in enumerate(sorted(by_mus.items())):
            c = f"C{k % 10}"
            I = col(rs, "I_bulk")
            small = [r for r in rs if fnum(r["I_bulk"]) < 0.1]
            base = small if len(small) >= 3 else rs
            if len(base) < 3:
                for r in rs:
                    rows_s1.append([r["name"], mus, r["theta_deg"], fnum(r["I_bulk"]), mu_of(r), "", fnum(r["phi_bulk"]), ""])
                a1.plot(I, [mu_of(r) for r in rs], "o", color=c, label=f"$\\mu_s$ = {mus:g} (too few runs to fit)")
                continue
            fm = fit(f"figS1_mu_linear_mus{mus:g}", "linear", col(base, "I_bulk"), [mu_of(r) for r in base])
            fp = fit(f"figS1_phi_linear_mus{mus:g}", "linear", col(base, "I_bulk"), col(base, "phi_bulk"))
            fits_s1[mus] = (fm, fp)
            if len(rs) >= 4:
                fits_s1[mus] += (fit(f"figS1_mu_power_mus{mus:g}", "above", I, [mu_of(r) for r in rs]),
                                 fit(f"figS1_phi_power_mus{mus:g}", "below", I, col(rs, "phi_bulk")))
            muc, _ = pv(fm, "intercept")
            phic, _ = pv(fp, "intercept")
            points(a1, rs, "I_bulk", [mu_of(r) - muc for r in rs], [mu_err(r) for r in rs], fmt="o", color=c,
                    label=f"$\\mu_s$ = {mus:g}: $\\mu_c$ = {muc:.3f}, slope {pm(fm, 'slope')}")
            points(a2, rs, "I_bulk", [phic - fnum(r["phi_bulk"]) for r in rs], [err(r, "phi_bulk_error") for r in rs], fmt="o", color=c,
                    label=f"$\\mu_s$ = {mus:g}: $\\phi_c$ = {phic:.3f}, slope {pm(fp, 'slope')}")
            xs = np.linspace(0, max(I) * 1.1, 10)
            s1, _ = pv(fm, "slope")
            s2, _ = pv(fp, "slope")
            a1.plot(xs, s1 * xs, "-", color=c, lw=0.8)
            a2.plot(xs, -s2 * xs, "-", color=c, lw=0.8)
            for r in rs:
                rows_s1.append([r["name"], mus, r["theta_deg"], fnum(r["I_bulk"]), mu_of(r), mu_of(r) - muc, fnum(r["phi_bulk"]),
                                phic - fnum(r["phi_bulk"])])
        a1.set_xlabel("$I$")
        a1.set_ylabel(r"$\mu - \mu_c$")
        a2.set_xlabel("$I$")
        a2.set_ylabel(r"$\phi_c - \phi$")
        for a in (a1, a2):
            if a.get_legend_handles_labels()[0]:
                a.legend(fontsize=7)
        a1.set_title("Fig. S1a: friction series, linear fits at small I", fontsize=9)
        a2.set_title("Fig. S1b", fontsize=9)
        save(fig, "figS1_friction_series")
        write_csv(out / "figS1_friction_series.csv", ["name", "mu_s", "theta_deg", "I", "mu", "mu_minus_mu_c", "phi", "phi_c_minus_phi"],
                  rows_s1, notes=[f"mu_s = {m:g}: mu = mu_c + b I: mu_c = {pm(v[0], 'intercept', 4)}, b = {pm(v[0], 'slope', 3)}; "
                                  f"phi = phi_c - b' I: phi_c = {pm(v[1], 'intercept', 4)}, slope {pm(v[1], 'slope', 3)}"
                                  + (f"; power laws: gamma = {pm(v[2], 'exponent', 3)}, alpha = {pm(v[3], 'exponent', 3)}"
                                     if len(v) > 2 else "") for m, v in sorted(fits_s1.items())] + [msg])

    # --- Fig. S2 and S3: profiles, MSD and VACF for several theta at one thickness -------------
    with section("figS2_profiles"):
        # The paper uses H_i = 30 d; otherwise the main-series thickness closest to it.
        pick = []
        if Hs:
            Hs2 = min(Hs, key=lambda h: abs(h - 30))
            pick = sorted([r for r in fr_done if fnum(r["H_i_d"]) == Hs2], key=lambda r: fnum(r["theta_deg"]))
            if len(pick) > 6:  # at most 6 curves, spread over the angles
                idx = sorted({round(k * (len(pick) - 1) / 5) for k in range(6)})
                pick = [pick[k] for k in idx]
        fig, axs = plt.subplots(1, 3, figsize=(12, 4))
        rows_s2 = []
        g_ = 9.81
        for k, r in enumerate(pick):
            pf = d / "runs" / r["name"] / "profiles.csv"
            if not pf.is_file():
                continue
            p = read_profiles(pf)
            missing = [k for k in ("z_over_d_from_base", "vx_m_per_s", "phi", "I") if k not in p]
            if missing:
                raise ValueError(f"{pf} has no column {', '.join(missing)}")
            dm = fnum(r["diameter_m"]) if math.isfinite(fnum(r["diameter_m"])) else 1e-3
            z = np.array(p["z_over_d_from_base"])
            vx, phi, I = np.array(p["vx_m_per_s"]), np.array(p["phi"]), np.array(p["I"])
            c = f"C{k % 10}"
            lab = f"$\\theta$ = {fnum(r['theta_deg']):g}°" + ("" if r["in_fits"] else f" ({why_excluded(r)})")
            vs = vx / math.sqrt(g_ * dm)
            axs[0].plot(z, vs, "o", ms=3, color=c, label=disp(lab))
            bag = (summary_of(r).get("results") or {}).get("bagnold") or {}
            H, v0, A = fnum(r["H_d"]), fnum(bag.get("v0_m_per_s")), fnum(bag.get("A_per_sqrt_m_s"))
            if bag.get("ok") and math.isfinite(H) and math.isfinite(v0) and math.isfinite(A):
                zz = np.linspace(0, H, 60)
                Hm, zm = H * dm, zz * dm
                vfit = v0 + A * (Hm ** 1.5 - (Hm - zm) ** 1.5)
                axs[0].plot(zz, vfit / math.sqrt(g_ * dm), "-", color=c, lw=0.8)
            axs[1].plot(z, phi, "-o", ms=2, color=c, label=disp(lab))
            axs[2].plot(z, I, "-o", ms=2, color=c, label=disp(lab))
            for q in range(len(z)):
                rows_s2.append([r["name"], r["theta_deg"], r["state"], z[q], vs[q], phi[q], I[q]])
        axs[0].set_ylabel(r"$v_x/\sqrt{g d}$ (lines: Bagnold fits)")
        axs[1].set_ylabel(r"$\phi$")
        axs[2].set_ylabel("$I$")
        axs[2].set_yscale("log")
        if pick:
            axs[2].set_ylim(1e-3, 3)  # I diverges at the free surface (P -> 0)
        for a in axs:
            a.set_xlabel("$z/d$")
            if a.get_legend_handles_labels()[0]:
                a.legend(fontsize=7)
        axs[0].set_title("Fig. S2" + (f": $H_i$ = {fnum(pick[0]['H_i_d']):g} d" if pick else ""), fontsize=9)
        save(fig, "figS2_profiles")
        write_csv(out / "figS2_profiles.csv", ["name", "theta_deg", "state", "z_over_d", "vx_over_sqrt_gd", "phi", "I"], rows_s2)

    with section("figS3_msd_vacf"):
            fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 4))
            ins = a2.inset_axes([0.5, 0.5, 0.45, 0.45])
            rows_s3 = []
            for k, r in enumerate(pick):
                rd = d / "runs" / r["name"]
                c = f"C{k % 10}"
                lab = f"$\\theta$ = {fnum(r['theta_deg']):g}°" + ("" if r["in_fits"] else f" ({why_excluded(r)})")
                if (rd / "msd.csv").is_file():
                    m = read_table(rd / "msd.csv")
                    t, mz = np.array(m["t_s"]), np.array(m["msd_z_m2"])
                    ok = (t > 0) & (mz > 0)
                    a1.plot(t[ok], mz[ok], "-", color=c, label=disp(lab))
                    D = fnum(r["D_z_msd_m2_per_s"])
                    if math.isfinite(D):
                        a1.plot(t[ok], 2 * D * t[ok], ":", color=c, lw=0.8)
                    for q in np.nonzero(ok)[0]:
                        rows_s3.append([r["name"], r["theta_deg"], "msd_z_m2", t[q], mz[q]])
                if (rd / "vacf.csv").is_file():
                    v = read_table(rd / "vacf.csv")
                    t, C = np.array(v["t_s"]), np.array(v["C"])
                    a2.plot(t, C, "-", color=c, label=disp(lab))
                    pos = C > 0
                    ins.plot(t[pos], C[pos], "-", color=c)
                    for q in range(len(t)):
                        rows_s3.append([r["name"], r["theta_deg"], "vacf_C", t[q], C[q]])
            a1.set_xscale("log")
            a1.set_yscale("log")
            a1.set_xlabel("$t$ (s)")
            a1.set_ylabel(r"$\Delta_z$ (m$^2$), dotted: $2 D_z t$")
            a2.set_xlabel("$t$ (s)")
            a2.set_ylabel(r"$\langle w(t) w(0)\rangle / \langle w^2\rangle$")
            a2.set_xlim(0, 0.05)
            ins.set_yscale("log")
            ins.set_xlim(0, 0.03)
            ins.set_ylim(1e-3, 1.2)
            ins.tick_params(labelsize=6)
            for a in (a1, a2):
                if a.get_legend_handles_labels()[0]:
                    a.legend(fontsize=7, loc="lower right" if a is a1 else "lower left")
            a1.set_title("Fig. S3a: MSD along z", fontsize=9)
            a2.set_title("Fig. S3b: VACF of w (inset log-lin)", fontsize=9)
            save(fig, "figS3_msd_vacf")
            write_csv(out / "figS3_msd_vacf.csv", ["name", "theta_deg", "quantity", "t_s", "value"], rows_s3)

    # --- scaling-model check with the frictionless exponents (the model's domain) --------------
    alpha = pv(fits_1d.get("frictionless"), "exponent")
    gamma = pv(fits_1c.get("frictionless"), "exponent")
    beta = pv(f_pow, "exponent")
    fit.scaling("scaling_check_frictionless", alpha, beta, gamma)
    # "figures": each figure drawn with its legend entries (the paper's marks among them), and the failed ones
    (out / "fits.json").write_text(json.dumps({"note": msg, "fits": fit.fits, "figures": {"drawn": drawn, "failed": failed}},
                                              indent=1, default=str) + "\n")
    print(f"figures: {len(drawn)} figures (PNG + PDF) in {out}: {' '.join(drawn)}; fits in {out / 'fits.json'}")
    for k, v in fit.fits.items():
        if k.startswith("scaling"):
            continue
        ps = ", ".join(f"{n} = {pmg(v, n)}" for n in (v.get("params") or {})) if v.get("ok") else v.get("error", "failed")
        print(f"figures: fit {k} ({v.get('points')} points): {ps}")
    if failed:
        print(f"figures: {len(failed)} figures failed: {', '.join(failed)} (the reasons above)", file=sys.stderr)
        return 1
    return 0
