"""Fig. 1b-d of the paper: the friction law mu(I), mu - mu_c = A I^gamma and phi/phi_c = 1 - a I^alpha,
with their fits (figure_kit.FigureKit: the runs and the helpers)."""
from __future__ import annotations

import math

from figure_kit import (FL, FR, PAPER, PAPER_ALPHA, PAPER_GAMMA, PAPER_GAMMA_I_SPLIT, PAPER_MU_C_FRICTIONLESS,
                        PAPER_PHI_C, FigureKit, by_H, col, pm, pv, write_csv)
from collect import fnum


def fig1b(kit: FigureKit):
    """Fig. 1b: mu(I) of every steady run, by family and H_i."""
    plt, out, msg, fr, fl, excluded = kit.plt, kit.out, kit.msg, kit.fr, kit.fl, kit.excluded
    fig, ax = plt.subplots(figsize=(5, 4))
    rows_1b = []
    for H, rs in by_H(fr).items():
        kit.points(ax, rs, "I_bulk", [kit.mu_of(r) for r in rs], [kit.mu_err(r) for r in rs], label=f"frictional, $H_i$ = {H:g} d",
               **{**FR, "color": None, "mfc": None})
    if fl:
        kit.points(ax, fl, "I_bulk", [kit.mu_of(r) for r in fl], [kit.mu_err(r) for r in fl], label=kit.fl_label, **FL)
        ax.axhline(PAPER_MU_C_FRICTIONLESS, color="C3", ls=":", lw=1,
                   label=f"frictionless $\\mu_c \\approx$ {PAPER_MU_C_FRICTIONLESS:g} ({PAPER})")
    kit.scatter_excluded(ax, "I_bulk", kit.mu_of)
    for r in fr + fl + excluded:
        rows_1b.append([r["name"], r["friction"], r["mu_s"], r["H_i_d"], r["theta_deg"], r["state"], r["in_fits"],
                        fnum(r["I_bulk"]), kit.mu_of(r), fnum(r["tan_theta"])])
    ax.set_xscale("log")
    ax.set_xlabel("$I$")
    ax.set_ylabel(r"$\mu$")
    kit.finish(fig, ax, "fig1b_mu_I", "Fig. 1b: friction law (circles frictional, diamonds frictionless)")
    write_csv(out / "fig1b_mu_I.csv", ["name", "friction", "mu_s", "H_i_d", "theta_deg", "state", "in_fits", "I", "mu",
                                       "tan_theta"], rows_1b, notes=["mu = -sigma_xz/sigma_zz in the bulk (mu_bulk)", msg])


def fig1c(kit: FigureKit, fits: dict):
    """Fig. 1c: mu - mu_c = A I^gamma per family, per H_i and either side of the paper's I split; the
    fits go into fits (the scaling check reads fits["frictionless"])."""
    plt, out, fit, msg, fr, fl = kit.plt, kit.out, kit.fit, kit.msg, kit.fr, kit.fl
    fits_1c = fits
    for lab, rs in (("frictional", fr), ("frictionless", fl)):
        if len(rs) >= 4:
            fits_1c[lab] = fit(f"fig1c_{lab}", "above", col(rs, "I_bulk"), [kit.mu_of(r) for r in rs])
        per_h = by_H(rs)
        for H, rh in per_h.items():  # per thickness too: a local mu(I) would not depend on H_i
            if len(per_h) > 1 and len(rh) >= 4:
                fit(f"fig1c_{lab}_H{H:g}", "above", col(rh, "I_bulk"), [kit.mu_of(r) for r in rh])
        small = [r for r in rs if fnum(r["I_bulk"]) < PAPER_GAMMA_I_SPLIT]
        large = [r for r in rs if fnum(r["I_bulk"]) >= PAPER_GAMMA_I_SPLIT]
        # the paper's change of exponent (frictional grains); the frictionless split for comparison
        for part, op, sel in (("lt", "<", small), ("ge", ">=", large)):  # fits.json: fig1c_FAMILY_I_lt_0.1, ...
            if len(sel) >= 4 and len(sel) < len(rs):
                cut = f"{PAPER_GAMMA_I_SPLIT:g}"
                fits_1c[f"{lab}_I{op}{cut}"] = fit(f"fig1c_{lab}_I_{part}_{cut}", "above", col(sel, "I_bulk"),
                                                   [kit.mu_of(r) for r in sel])
    fig, ax = plt.subplots(figsize=(5, 4))
    rows_1c = []
    for lab, rs, sty, ls in (("frictional", fr, FR, "-"), ("frictionless", fl, FL, "--")):
        f = fits_1c.get(lab)
        muc, _ = pv(f, "threshold")
        if not rs:
            continue
        shown = f"$\\mu_c$ = {muc:.3f}"
        if not math.isfinite(muc):  # too few steady runs to fit: shift by the smallest value, for display only
            muc = min(kit.mu_of(r) for r in rs) - 1e-3
            shown = f"no fit ({len(rs)} runs), shifted by {muc:.3f}"
        ys = [kit.mu_of(r) - muc for r in rs]
        kit.points(ax, rs, "I_bulk", ys, [kit.mu_err(r) for r in rs], label=f"{kit.disp(lab)} ({shown})", **sty)
        kit.paper_slope(ax, rs, ys, lambda k, i, y, g_=PAPER_GAMMA[lab]: y / i ** g_ if k is None else k * i ** g_,
                    f"{lab}: $\\gamma$ = {PAPER_GAMMA[lab]:g}" + (" ($I$ < 0.1)" if lab == "frictional" else "") + f" ({PAPER})",
                    sty["color"])
        for r, y in zip(rs, ys):
            rows_1c.append([r["name"], lab, r["H_i_d"], r["theta_deg"], fnum(r["I_bulk"]), kit.mu_of(r), muc, y])
        if f and f.get("ok"):
            A, _ = pv(f, "amplitude")
            gam, _ = pv(f, "exponent")
            xs = kit.Ispan(rs)
            ax.plot(xs, A * xs ** gam, ls, color=sty["color"], label=f"fit: $\\gamma$ = {pm(f, 'exponent')}")
    f = fits_1c.get(f"frictional_I<{PAPER_GAMMA_I_SPLIT:g}")
    if f and f.get("ok"):
        muc, _ = pv(f, "threshold")
        A, _ = pv(f, "amplitude")
        gam, _ = pv(f, "exponent")
        xs = kit.Ispan([r for r in fr if fnum(r["I_bulk"]) < PAPER_GAMMA_I_SPLIT])
        ax.plot(xs, A * xs ** gam, ":", color="C0",
                label=f"frictional, $I$ < {PAPER_GAMMA_I_SPLIT:g}: $\\gamma$ = {pm(f, 'exponent')}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("$I$")
    ax.set_ylabel(r"$\mu - \mu_c$")
    kit.finish(fig, ax, "fig1c_mu_minus_muc", r"Fig. 1c: $\mu - \mu_c = A I^\gamma$ (dash-dot: the paper's $\gamma$)")
    write_csv(out / "fig1c_mu_minus_muc.csv", ["name", "friction", "H_i_d", "theta_deg", "I", "mu", "mu_c", "mu_minus_mu_c"],
              rows_1c, notes=[f"fit {k}: mu_c = {pm(v, 'threshold', 4)}, A = {pm(v, 'amplitude', 3)}, "
                              f"gamma = {pm(v, 'exponent', 3)}" for k, v in fits_1c.items()] + [msg])


def fig1d(kit: FigureKit, fits: dict):
    """Fig. 1d: phi_c - phi = B I^alpha per family; the fits go into fits."""
    plt, out, fit, msg, fr, fl = kit.plt, kit.out, kit.fit, kit.msg, kit.fr, kit.fl
    fits_1d = fits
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
        kit.points(ax, rs, "I_bulk", ys, [kit.err(r, "phi_bulk_error") / phic for r in rs], label=f"{kit.disp(lab)} ({shown})", **sty)
        ax.axhline(PAPER_PHI_C[lab] / phic, color=sty["color"], ls=":", lw=1,
                   label=f"{lab}: $\\phi_c \\approx$ {PAPER_PHI_C[lab]:g} ({PAPER})")
        kit.paper_slope(ax, rs, ys,
                    lambda k, i, y, a_=PAPER_ALPHA[lab]: (1 - y) / i ** a_ if k is None else 1 - k * i ** a_,
                    f"{lab}: $\\alpha$ = {PAPER_ALPHA[lab]:g} ({PAPER})", sty["color"])
        for r, y in zip(rs, ys):
            rows_1d.append([r["name"], lab, r["H_i_d"], r["theta_deg"], fnum(r["I_bulk"]), fnum(r["phi_bulk"]), phic, y])
        if f and f.get("ok"):
            B, _ = pv(f, "amplitude")
            al, _ = pv(f, "exponent")
            xs = kit.Ispan(rs)
            ax.plot(xs, 1 - B / phic * xs ** al, ls, color=sty["color"], label=f"fit: $\\alpha$ = {pm(f, 'exponent')}")
    kit.scatter_excluded(ax, "I_bulk", lambda r: fnum(r["phi_bulk"]) / 0.6)
    ax.set_xscale("log")
    ax.set_xlabel("$I$")
    ax.set_ylabel(r"$\phi/\phi_c$")
    kit.finish(fig, ax, "fig1d_phi_over_phic", r"Fig. 1d: $\phi/\phi_c = 1 - a I^\alpha$ (dash-dot: the paper's $\alpha$)")
    write_csv(out / "fig1d_phi_over_phic.csv", ["name", "friction", "H_i_d", "theta_deg", "I", "phi", "phi_c", "phi_over_phi_c"],
              rows_1d, notes=[f"fit {k}: phi_c = {pm(v, 'threshold', 4)}, B = {pm(v, 'amplitude', 3)}, "
                              f"alpha = {pm(v, 'exponent', 3)}" for k, v in fits_1d.items()] + [msg])
