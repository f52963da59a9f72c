"""The figures of the paper sweep (`sweep.py figures`): Fig. 1b-d, 2a-d, S1-S3 (PNG + PDF + CSV) and
the fits (fits.json) in DIR/figures, from the runs that `sweep.py collect` merges. See docs/sweep.md.
The figures are drawn by figures_fig1.py, figures_fig2.py and figures_supplement.py from the runs and
helpers of figure_kit.py."""
from __future__ import annotations

import json
import sys

from figure_kit import FigureKit, Fitter, find_fit_tool, pmg, pv
import figures_fig1
import figures_fig2
import figures_supplement
from collect import collect
from sweep import load_grid, sweep_dir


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
    kit = FigureKit(d, rows, fit, out, plt, np)
    msg, drawn, failed = kit.msg, kit.drawn, kit.failed
    fits_1c, fits_1d, fits_2a = {}, {}, {}  # the fits the scaling check uses, whichever figures fail
    for name, draw in (("fig1b_mu_I", figures_fig1.fig1b),
                       ("fig1c_mu_minus_muc", lambda k: figures_fig1.fig1c(k, fits_1c)),
                       ("fig1d_phi_over_phic", lambda k: figures_fig1.fig1d(k, fits_1d)),
                       ("fig2a_dv_over_gammadot_d", lambda k: figures_fig2.fig2a(k, fits_2a)),
                       ("fig2b_dv2_profiles", figures_fig2.fig2b),
                       ("fig2c_Dz_vs_dv", figures_fig2.fig2c),
                       ("fig2d_tau_vs_I", figures_fig2.fig2d),
                       ("figS1_friction_series", figures_supplement.figS1),
                       ("figS2_profiles", figures_supplement.figS2),
                       ("figS3_msd_vacf", figures_supplement.figS3)):
        with kit.section(name):
            draw(kit)
    f_pow = fits_2a.get("beta")

    # --- scaling-model check with the frictionless exponents (the model's domain) --------------
    alpha = pv(fits_1d.get("frictionless"), "exponent")
    gamma = pv(fits_1c.get("frictionless"), "exponent")
    beta = pv(f_pow, "exponent")
    fit.scaling("scaling_check_frictionless", alpha, beta, gamma)
    # "figures": each figure drawn with its legend entries (the paper's marks among them), and the failed ones
    # "notes": which runs the fits use (the first) and which family stands for the frictionless grains
    (out / "fits.json").write_text(json.dumps({"note": msg, "notes": kit.notes, "fits": fit.fits,
                                               "figures": {"drawn": drawn, "failed": failed}}, indent=1, default=str) + "\n")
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
