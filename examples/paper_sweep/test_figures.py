#!/usr/bin/python3
"""Test of `sweep.py figures` on a synthetic sweep (no simulation; a few seconds).

    test_figures.py [--fit-tool PATH]

The runs' summaries follow known laws: mu = mu_c + A I^gamma, phi = phi_c - B I^alpha, for a
frictional and a (5 % polydisperse) frictionless family of 6 steady runs each.
1. every figure as PNG and PDF (a document with a page); the fits recover the laws' exponents;
   the paper's values marked in the legends, naming the source (fits.json "figures");
2. one run whose summary has every result null, and profiles.csv files without their columns:
   the run of nulls is left out of the fits and drawn where it can be; the broken files give
   exit 1 with the error naming the figure and the file on stderr; the other figures are drawn.
Exit 0: pass; 1: failure; 77: skipped (paper_sweep_fit not built, or no matplotlib).
"""
import argparse
import importlib.util
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
SWEEP = HERE / "sweep.py"
FIGURES = ["fig1b_mu_I", "fig1c_mu_minus_muc", "fig1d_phi_over_phic", "fig2a_dv_over_gammadot_d", "fig2b_dv2_profiles",
           "fig2c_Dz_vs_dv", "fig2d_tau_vs_I", "figS1_friction_series", "figS2_profiles", "figS3_msd_vacf"]
LAWS = {"frictional": dict(mu_c=0.3, A=0.4, gamma=0.6, phi_c=0.59, B=0.1, alpha=1.0),
        "frictionless": dict(mu_c=0.1, A=0.5, gamma=0.45, phi_c=0.63, B=0.12, alpha=0.8)}
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        failures.append(what)
    return cond


def write_run(runs: Path, friction: str, k: int, law=None, lc_law=(0.3, 1.0, 0.5), tau_c=0.08, I0=0.05):
    """A steady run at I = I0 1.5^k following `law` (default LAWS[friction]), l_c/d = a (1 + b / I^beta)
    from lc_law = (a, b, beta), and tau = tau_c d / (l_c gammadot)."""
    law = law or LAWS[friction]
    I = I0 * 1.5 ** k
    mu, phi = law["mu_c"] + law["A"] * I ** law["gamma"], law["phi_c"] - law["B"] * I ** law["alpha"]
    theta = math.degrees(math.atan(mu))
    name = f"{'fr_mus0.5_mur0.01' if friction == 'frictional' else 'fl_p5'}_H10_th{theta:.2f}"
    rd = runs / name
    rd.mkdir(parents=True)
    gd, lc = 40.0 * (1 + k), lc_law[0] * (1 + lc_law[1] / I ** lc_law[2])
    dv = lc * gd * 1e-3
    tau = tau_c / (lc * gd)
    summary = {
        "parameters": {"friction": friction, "mu_s": 0.5 if friction == "frictional" else 0, "mu_r": 0.01 if friction ==
                       "frictional" else 0, "H_i_requested_d": 10, "theta_deg": theta, "polydispersity":
                       0 if friction == "frictional" else 0.05, "diameter_m": 1e-3},
        "protocol": {"state": "steady", "interrupted": False, "steady_since_s": 1.0},
        "structure": {"ordered": False},
        "results": {"H_d": 10.0, "phi_bulk": phi, "phi_bulk_error": 0.002, "I_bulk": I, "I_bulk_error": 0.02 * I,
                    "mu_bulk": mu, "mu_bulk_error": 0.005, "tan_theta": mu, "gammadot_bulk_per_s": gd,
                    "bagnold": {"ok": True, "A_per_sqrt_m_s": 100.0 * (1 + k), "v0_m_per_s": 0.01}},
        "microscopic": {"lc_over_d": lc, "lc_over_d_error": 0.02, "dv_bulk_m_per_s": dv, "dv_bulk_m_per_s_error": 0.01 * dv,
                        "D_z_msd_m2_per_s": 0.07e-3 * dv, "D_z_msd_error": 1e-8, "tau_exp_s": tau, "tau_exp_error": 0.03 * tau,
                        "tau_predicted_0.26_d_over_lc_gammadot_s": 0.26 / (lc * gd)},
    }
    (rd / "summary.json").write_text(json.dumps(summary))
    z = [j + 0.5 for j in range(12)]
    (rd / "profiles.csv").write_text("# synthetic\nz_over_d_from_base,phi,vx_m_per_s,dvx2_m2_per_s2,I\n" + "".join(
        f"{x},{phi if x < 10 else 0},{0.01 + 1e-3 * x * (1 + k)},{dv ** 2 * (1 - 0.02 * x)},{I if x < 10 else 'nan'}\n"
        for x in z))
    t = [0.0005 * j for j in range(1, 80)]
    (rd / "msd.csv").write_text("t_s,msd_z_m2\n" + "".join(f"{x},{2 * 0.07e-3 * dv * x}\n" for x in t))
    (rd / "vacf.csv").write_text("t_s,C\n" + "".join(f"{x},{math.exp(-x / tau)}\n" for x in [0.0] + t))
    return name


def figures(d, tool):
    p = subprocess.run(["/usr/bin/python3", str(SWEEP), "figures", "--dir", str(d), "--fit-tool", tool],
                       capture_output=True, text=True)
    print(f"$ sweep.py figures --dir {d.name} -> {p.returncode}\n{p.stderr}", end="", flush=True)
    js = d / "figures" / "fits.json"
    return p, (json.loads(js.read_text()) if js.is_file() else {})


def is_pdf(path: Path):
    b = path.read_bytes() if path.is_file() else b""
    return b.startswith(b"%PDF") and b"/Type /Page" in b and b.rstrip().endswith(b"%%EOF")


def is_png(path: Path):
    b = path.read_bytes() if path.is_file() else b""
    return b.startswith(b"\x89PNG\r\n\x1a\n") and len(b) > 5000


def exponent(fits, key):
    f = fits.get("fits", {}).get(key, {})
    return (f.get("params") or {}).get("exponent", {}).get("value", math.nan) if f.get("ok") else math.nan


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fit-tool", default=os.environ.get("RHEODEM_SWEEP_FIT",
                                                          str(REPO / "build/examples/paper_sweep/paper_sweep_fit")))
    a = ap.parse_args()
    if not Path(a.fit_tool).is_file():
        print(f"skipped: {a.fit_tool} not built")
        return 77
    if importlib.util.find_spec("matplotlib") is None or importlib.util.find_spec("numpy") is None:
        print("skipped: /usr/bin/python3 has no matplotlib/numpy")
        return 77
    work = Path(tempfile.mkdtemp(prefix="rheodem_figures_test_"))
    try:
        d = work / "sweep"
        d.mkdir()
        (d / "sweep.json").write_text(json.dumps({"scale": "grid", "description": "synthetic", "runs": {}}))
        names = {f: [write_run(d / "runs", f, k) for k in range(6)] for f in LAWS}

        # 1. every figure, the laws' exponents, the paper's marks
        p, fits = figures(d, a.fit_tool)
        check(p.returncode == 0 and "error" not in p.stderr, "figures: exit 0, no error")
        for f in FIGURES:
            check(is_png(d / "figures" / f"{f}.png") and is_pdf(d / "figures" / f"{f}.pdf"), f"{f}: PNG and PDF")
        for fam, law in LAWS.items():
            g, al = exponent(fits, f"fig1c_{fam}"), exponent(fits, f"fig1d_{fam}")
            check(abs(g - law["gamma"]) < 0.01 and abs(al - law["alpha"]) < 0.01,
                  f"{fam}: the fits give gamma {g:.4f} (law {law['gamma']}), alpha {al:.4f} (law {law['alpha']})")
        drawn = fits.get("figures", {}).get("drawn", {})
        check(sorted(drawn) == sorted(FIGURES), "fits.json lists the 10 figures drawn")
        for fig, marks in (("fig1b_mu_I", [r"\mu_c \approx$ 0.1"]), ("fig1c_mu_minus_muc", ["gamma$ = 0.95", "gamma$ = 0.4 "]),
                           ("fig1d_phi_over_phic", [r"\phi_c \approx$ 0.6 ", r"\phi_c \approx$ 0.64", "alpha$ = 0.89",
                                                    "alpha$ = 0.73"]),
                           ("fig2a_dv_over_gammadot_d", ["0.25 (1 + 1.5/$I^{0.52}$)"]), ("fig2d_tau_vs_I", ["0.26 d/"])):
            legend = drawn.get(fig, [])
            check(all(any(m in t and "Dumont et al." in t for t in legend) for m in marks),
                  f"{fig}: the paper's {', '.join(marks)} in the legend, naming Dumont et al.")

        # 2. a frictionless run of nulls, and broken profiles.csv of the frictional runs (Fig. S2 draws those)
        db = work / "broken"
        shutil.copytree(d, db, ignore=shutil.ignore_patterns("figures"))
        sf = db / "runs" / names["frictionless"][2] / "summary.json"
        s = json.loads(sf.read_text())
        for part in ("results", "microscopic"):
            s[part] = {k: (None if isinstance(v, (int, float)) else v) for k, v in s[part].items()}
        s["results"]["bagnold"] = {"ok": False, "A_per_sqrt_m_s": None}
        s["protocol"]["steady_since_s"] = -1
        sf.write_text(json.dumps(s))
        for n in names["frictional"]:
            (db / "runs" / n / "profiles.csv").write_text("not,a,profile\n1,2,3\n")
        p, fits = figures(db, a.fit_tool)
        pts = fits.get("fits", {}).get("fig1c_frictionless", {}).get("points")
        check(pts == 5, f"a run of nulls is left out of the fits (fig1c frictionless over {pts} runs, not 6)")
        check(p.returncode == 1 and "figures: error: figS2_profiles:" in p.stderr and "profiles.csv has no column" in p.stderr
              and "matplotlib" not in p.stderr.lower(), "a broken profiles.csv: exit 1, the error naming the figure and the file")
        check(all(is_pdf(db / "figures" / f"{f}.pdf") for f in FIGURES if f != "figS2_profiles") and
              fits.get("figures", {}).get("failed", {}).keys() == {"figS2_profiles"},
              "  every other figure is still drawn, the run of nulls among them")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"{len(failures)} failures" + (": " + "; ".join(failures) if failures else ""))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
