"""What the paper sweep's figures share: the paper's published values, the fit helper, and the
runs a figure draws from (FigureKit: the steady runs by family, their errors, the markers, the
PNG + PDF output). The figures themselves are in figures_fig1.py, figures_fig2.py and
figures_supplement.py; figures.py draws them all."""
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

from collect import fnum, why_excluded
from sweep import REPO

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

# markers: frictional circles, frictionless diamonds (as in the paper), excluded runs open grey
FR = dict(marker="o", color="C0", ls="none", mfc="C0", ms=6)
FL = dict(marker="D", color="C3", ls="none", mfc="C3", ms=6)
EXC = dict(ls="none", mfc="none", color="0.6", ms=6)


def find_fit_tool(args) -> Path:
    for c in (getattr(args, "fit_tool", None), os.environ.get("RHEODEM_SWEEP_FIT"),
              REPO / "build" / "examples" / "paper_sweep" / "paper_sweep_fit"):
        if c and Path(c).is_file():
            return Path(c).resolve()
    raise SystemExit("sweep: paper_sweep_fit not found; build it (cmake --build build --target paper_sweep_fit, with "
                     "add_subdirectory(paper_sweep) in examples/CMakeLists.txt) or pass --fit-tool PATH")


class Fitter:
    """Every fit through paper_sweep_fit (the library's tested fits), kept by key for fits.json."""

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


def read_table(path: Path):
    """A CSV with '#' comment lines (profiles.csv, msd.csv, vacf.csv) as columns of numbers."""
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#")]
    cols = {}
    for row in csv.DictReader(lines):
        for k, v in row.items():
            cols.setdefault(k, []).append(fnum(v))
    return cols


def is_fl(r):
    return r["friction"] == "frictionless"


def main_fr(r):
    """A run of the main frictional series (mu_s = 0.5, mu_r = 0.01)."""
    return r["friction"] == "frictional" and abs(fnum(r["mu_s"]) - 0.5) < 1e-9 and abs(fnum(r["mu_r"]) - 0.01) < 1e-9


def friction_series_runs(rows) -> list:
    """The runs of Fig. S1: the frictional runs with mu_r = 0.01 at the thickness of the mu_s
    series (its runs' H_i; the main series' runs there are its mu_s = 0.5)."""
    Hs = {fnum(r["H_i_d"]) for r in rows if "mu_s" in str(r.get("series", "")).split("+")}
    return [r for r in rows if r["friction"] == "frictional" and abs(fnum(r["mu_r"]) - 0.01) < 1e-9 and
            fnum(r["H_i_d"]) in Hs]


def col(rs, k):
    return [fnum(r[k]) for r in rs]


def by_H(rs):
    """Runs grouped by H_i, thinnest first."""
    out_ = {}
    for r in rs:
        out_.setdefault(fnum(r["H_i_d"]), []).append(r)
    return dict(sorted(out_.items()))


class FigureKit:
    """The runs of a sweep as the figures use them, and the helpers that draw and save them.

    done: finished runs with a finite I > 0; steady: those in the fits (the frictionless ones of
    one family only); excluded: the others, drawn as open grey markers; fr, fl: the steady runs of
    the main frictional series and of the frictionless family fitted."""

    def __init__(self, d: Path, rows: list, fit: Fitter, out: Path, plt, np):
        self.d, self.fit, self.out, self.plt, self.np, self.rows = d, fit, out, plt, np, rows
        self.notes = []
        self.drawn, self.failed = {}, {}  # figure -> its legend texts; figure -> why it could not be drawn
        self.summaries = {}
        self.done = [r for r in rows if r["status"] == "done" and math.isfinite(fnum(r["I_bulk"])) and fnum(r["I_bulk"]) > 0]
        steady = [r for r in self.done if r["in_fits"]]
        self.excluded = [r for r in self.done if not r["in_fits"]]
        self.msg = (f"fits use the {len(steady)} finished steady runs; {len(self.excluded)} finished non-steady runs are "
                    f"drawn as open grey markers and excluded from every fit" +
                    (": " + ", ".join(f"{r['name']} ({why_excluded(r)})" for r in self.excluded) if self.excluded else ""))
        self.notes.append(self.msg)
        print("figures: " + self.msg)
        self.fr = [r for r in steady if main_fr(r)]
        fl = [r for r in steady if is_fl(r)]
        # One frictionless family in the fits: the polydisperse one where it has steady runs (the
        # monodisperse runs order, and are excluded anyway), never the two mixed.
        fl_poly = [r for r in fl if fnum(r["polydispersity"]) > 0]
        if fl_poly and len(fl_poly) != len(fl):
            dropped = [r["name"] for r in fl if fnum(r["polydispersity"]) <= 0 or not math.isfinite(fnum(r["polydispersity"]))]
            self.notes.append("frictionless fits use the polydisperse series only; monodisperse steady runs not fitted: " +
                              ", ".join(dropped))
        if fl_poly:
            fl = fl_poly
            steady = [r for r in steady if not is_fl(r) or r in fl]
        self.fl, self.steady = fl, steady
        self.fl_label = "frictionless, 5 % polydisperse" if fl_poly else "frictionless"
        self.fr_done = [r for r in self.done if main_fr(r)]  # the main series, steady or not (the profile figures)
        self.Hs = sorted({fnum(r["H_i_d"]) for r in self.fr_done if math.isfinite(fnum(r["H_i_d"]))})

    @contextlib.contextmanager
    def section(self, name):
        """One figure: whatever stops it (a file that cannot be read, a value that is not a number)
        is reported with the figure's name, and the other figures are still drawn."""
        try:
            yield
        except Exception as e:  # noqa: BLE001  (reported, and the exit status says so)
            where = traceback.extract_tb(e.__traceback__)[-1]
            self.failed[name] = f"{type(e).__name__}: {e} ({Path(where.filename).name} line {where.lineno})"
            print(f"figures: error: {name}: {self.failed[name]}", file=sys.stderr)
        finally:
            self.plt.close("all")

    def summary_of(self, r):
        """A run's summary.json, {} where it cannot be read (collect has said so in results.csv)."""
        if r["name"] not in self.summaries:
            try:
                s = json.loads((self.d / "runs" / r["name"] / "summary.json").read_text())
            except (OSError, ValueError):
                s = {}
            self.summaries[r["name"]] = s if isinstance(s, dict) else {}
        return self.summaries[r["name"]]

    def err(self, r, key):
        """A run's error from its summary.json (the block standard errors of results, the fits' errors
        of microscopic); nan where the summary does not define it."""
        s = self.summary_of(r)
        for part in ("results", "microscopic"):
            v = (s.get(part) or {}).get(key)
            if v is not None:
                return fnum(v)
        return float("nan")

    def disp(self, lab):
        """The legend text of a family key."""
        return self.fl_label if lab == "frictionless" else lab

    @staticmethod
    def mu_of(r):
        m = fnum(r["mu_bulk"])
        return m if math.isfinite(m) else fnum(r["tan_theta"])

    def mu_err(self, r):  # tan(theta), used where mu_bulk is undefined, has no error bar
        return self.err(r, "mu_bulk_error") if math.isfinite(fnum(r["mu_bulk"])) else float("nan")

    def points(self, ax, rs, xk, ys, yerr, xerr_key="I_bulk_error", **sty):
        """Runs as markers with error bars (x: the error named xerr_key, y: yerr, one per run)."""
        xerr = [self.err(r, xerr_key) for r in rs] if xerr_key else None
        ax.errorbar(col(rs, xk), ys, xerr=xerr, yerr=yerr, capsize=2, elinewidth=0.8, **sty)

    def paper_slope(self, ax, rs, ys, form, label, color):
        """The paper's exponent as a guide line through the middle run: form(k, I) = k I^expo."""
        pts = sorted((fnum(r["I_bulk"]), y) for r, y in zip(rs, ys) if math.isfinite(y))
        if not pts:
            return
        i0, y0 = pts[len(pts) // 2]
        k = form(None, i0, y0)
        xs = self.Ispan(rs)
        ax.plot(xs, form(k, xs, None), "-.", color=color, lw=1, alpha=0.7, label=label)

    def scatter_excluded(self, ax, xk, yfun):
        ex_fr = [r for r in self.excluded if not is_fl(r)]
        ex_fl = [r for r in self.excluded if is_fl(r)]
        for grp, m, lab in ((ex_fr, "o", "frictional, not steady or ordered (excluded)"),
                            (ex_fl, "D", "frictionless, not steady or ordered (excluded)")):
            xs = [fnum(r[xk]) for r in grp]
            ys = [yfun(r) for r in grp]
            # arrested runs (I ~ 1e-7: creep) would stretch the I axis over decades: left out of the plot
            lo = 1e-4 if xk == "I_bulk" else 0.0
            pts = [(a, b) for a, b in zip(xs, ys) if math.isfinite(a) and math.isfinite(b) and a > lo and b > 0]
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=m, label=self.disp(lab), **EXC)

    def save(self, fig, name):
        """NAME.png (raster) and NAME.pdf (vector; no creation date, so the same runs give the same file)."""
        fig.tight_layout()
        fig.savefig(self.out / f"{name}.png", dpi=130)
        fig.savefig(self.out / f"{name}.pdf", metadata={"CreationDate": None})
        self.drawn[name] = [t.get_text() for a in fig.axes if a.get_legend() for t in a.get_legend().get_texts()]
        self.plt.close(fig)

    def finish(self, fig, ax, name, title):
        ax.set_title(title, fontsize=9)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
        self.save(fig, name)

    def Ispan(self, rs, lo=None, hi=None):
        xs = [fnum(r["I_bulk"]) for r in rs]
        a, b = (min(xs), max(xs)) if xs else (1e-3, 1)
        return self.np.geomspace(lo or a * 0.8, hi or b * 1.2, 100)
