"""Fig. 2a-d of the paper: the cluster length l_c/d against I, the profiles of delta v^2, D_z against
delta v and the correlation time tau against I, with their fits."""
from __future__ import annotations

import math

from figure_kit import (FL, FR, PAPER, PAPER_BETA_I_MAX, PAPER_LC, PAPER_TAU, FigureKit, col, is_fl, pm, pmg, pv,
                        read_table, write_csv)
from collect import fnum, why_excluded


def fig2a(kit: FigureKit, fits: dict):
    """Fig. 2a: l_c/d = delta v/(gammadot d) against I: I^-beta at small I, the crossover
    a (1 + b / I^beta) over every I; the power fit goes into fits["beta"]."""
    plt, out, fit, msg, fr, fl, done = kit.plt, kit.out, kit.fit, kit.msg, kit.fr, kit.fl, kit.done
    both = [r for r in fr + fl if math.isfinite(fnum(r["lc_over_d"])) and fnum(r["lc_over_d"]) > 0]
    low = [r for r in both if fnum(r["I_bulk"]) < PAPER_BETA_I_MAX]
    low_label = f"I < {PAPER_BETA_I_MAX:g}"
    if len(low) < 3:  # the paper's range holds too few runs: the smallest I values instead
        low = sorted(both, key=lambda r: fnum(r["I_bulk"]))[:max(3, len(both) // 2)]
        low_label = f"the {len(low)} smallest I (too few runs with I < {PAPER_BETA_I_MAX:g})"
    f_pow = fit("fig2a_power_low_I", "power", col(low, "I_bulk"), col(low, "lc_over_d")) if len(low) >= 3 else None
    fits["beta"] = f_pow
    f_cross = fit("fig2a_crossover", "crossover", col(both, "I_bulk"), col(both, "lc_over_d")) if len(both) >= 4 else None
    fig, ax = plt.subplots(figsize=(5, 4))
    for lab, rs, sty in (("frictional", [r for r in both if not is_fl(r)], FR), ("frictionless", [r for r in both if is_fl(r)], FL)):
        if rs:
            kit.points(ax, rs, "I_bulk", col(rs, "lc_over_d"), [kit.err(r, "lc_over_d_error") for r in rs], label=kit.disp(lab), **sty)
    kit.scatter_excluded(ax, "I_bulk", lambda r: fnum(r["lc_over_d"]))
    xs = kit.Ispan(both or done, 3e-3, 1.0)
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
    kit.finish(fig, ax, "fig2a_dv_over_gammadot_d", "Fig. 2a: cluster length $l_c/d$")
    write_csv(out / "fig2a_dv_over_gammadot_d.csv", ["name", "friction", "mu_s", "H_i_d", "theta_deg", "I", "dv_over_gammadot_d"],
              [[r["name"], r["friction"], r["mu_s"], r["H_i_d"], r["theta_deg"], fnum(r["I_bulk"]), fnum(r["lc_over_d"])]
               for r in both],
              notes=[f"power fit c I^-beta over {low_label}: c = {pm(f_pow, 'prefactor', 3)}, beta = {pm(f_pow, 'exponent', 3)}",
                     f"crossover fit: a = {pm(f_cross, 'a', 3)}, b = {pm(f_cross, 'b', 3)}, beta = {pm(f_cross, 'beta', 3)}", msg])


def fig2b(kit: FigureKit):
    """Fig. 2b: delta v^2(z) at several angles, thickest main-series layer, affine fits over the bulk."""
    plt, np, out, fit, d, fr_done, Hs = kit.plt, kit.np, kit.out, kit.fit, kit.d, kit.fr_done, kit.Hs
    fig, ax = plt.subplots(figsize=(5, 4))
    rows_2b, fits_2b = [], {}
    if Hs:
        Hmax = Hs[-1]
        sel = sorted([r for r in fr_done if fnum(r["H_i_d"]) == Hmax], key=lambda r: fnum(r["theta_deg"]))
        for k, r in enumerate(sel):
            pf = d / "runs" / r["name"] / "profiles.csv"
            if not pf.is_file():
                continue
            p = read_table(pf)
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
    kit.finish(fig, ax, "fig2b_dv2_profiles", "Fig. 2b: $\\delta v^2(z)$, affine guides fitted over the bulk")
    write_csv(out / "fig2b_dv2_profiles.csv", ["name", "theta_deg", "state", "z_over_d", "dvx2_m2_per_s2"], rows_2b,
              notes=[f"linear fit {k}: intercept {pmg(v, 'intercept')} m2/s2, slope {pmg(v, 'slope')} m2/s2 per d" for k, v in
                     fits_2b.items()])


def fig2c(kit: FigureKit):
    """Fig. 2c: D_z (MSD and Kubo) against delta v."""
    plt, np, out, fit, fr, fl = kit.plt, kit.np, kit.out, kit.fit, kit.fr, kit.fl
    dz = [r for r in fr + fl if math.isfinite(fnum(r["D_z_msd_m2_per_s"])) and math.isfinite(fnum(r["dv_bulk_m_per_s"]))]
    dz_fr = [r for r in dz if not is_fl(r)]
    f_2c = fit("fig2c_linear_frictional", "linear", col(dz_fr, "dv_bulk_m_per_s"), col(dz_fr, "D_z_msd_m2_per_s")) \
        if len(dz_fr) >= 3 else None
    fig, ax = plt.subplots(figsize=(5, 4))
    for lab, rs, sty in (("frictional", dz_fr, FR), ("frictionless", [r for r in dz if is_fl(r)], FL)):
        if rs:
            kit.points(ax, rs, "dv_bulk_m_per_s", col(rs, "D_z_msd_m2_per_s"), col(rs, "D_z_msd_error"),
                   xerr_key="dv_bulk_m_per_s_error", label=f"{kit.disp(lab)}, MSD", **sty)
            kub = [(fnum(r["dv_bulk_m_per_s"]), fnum(r["D_z_kubo_m2_per_s"])) for r in rs]
            kub = [q for q in kub if math.isfinite(q[1])]
            if kub:
                ax.plot([q[0] for q in kub], [q[1] for q in kub], marker=sty["marker"], ls="none", mfc="none",
                        color=sty["color"], ms=8, label=f"{kit.disp(lab)}, Kubo")
    if f_2c and f_2c.get("ok"):
        i0, _ = pv(f_2c, "intercept")
        s1, _ = pv(f_2c, "slope")
        xs = np.linspace(0, max(col(dz_fr, "dv_bulk_m_per_s")) * 1.1, 20)
        ax.plot(xs, i0 + s1 * xs, "k-", label=f"$D_z$ = {i0:.2e} + ({s1:.2e} m) $\\delta v$")
    ax.set_xlabel(r"$\overline{\delta v}$ (m/s)")
    ax.set_ylabel(r"$\overline{D_z}$ (m$^2$/s)")
    kit.finish(fig, ax, "fig2c_Dz_vs_dv", "Fig. 2c: diffusion vs velocity fluctuations")
    write_csv(out / "fig2c_Dz_vs_dv.csv", ["name", "friction", "H_i_d", "theta_deg", "dv_m_per_s", "D_z_msd_m2_per_s",
                                          "D_z_msd_error", "D_z_kubo_m2_per_s", "D_z_kubo_error"],
              [[r["name"], r["friction"], r["H_i_d"], r["theta_deg"], fnum(r["dv_bulk_m_per_s"]), fnum(r["D_z_msd_m2_per_s"]),
                fnum(r["D_z_msd_error"]), fnum(r["D_z_kubo_m2_per_s"]), fnum(r["D_z_kubo_error"])] for r in dz],
              notes=[f"linear fit (frictional, MSD): intercept {pmg(f_2c, 'intercept')} m2/s, slope {pmg(f_2c, 'slope')} m"])


def fig2d(kit: FigureKit):
    """Fig. 2d: tau against I, with the paper's 0.26 d / (l_c gammadot)."""
    plt, np, out, fr, fl = kit.plt, kit.np, kit.out, kit.fr, kit.fl
    ta = [r for r in fr + fl if math.isfinite(fnum(r["tau_exp_s"])) and fnum(r["tau_exp_s"]) > 0]
    fig, ax = plt.subplots(figsize=(5, 4))
    rows_2d = []
    for lab, rs, sty in (("frictional", [r for r in ta if not is_fl(r)], FR), ("frictionless", [r for r in ta if is_fl(r)], FL)):
        if not rs:
            continue
        kit.points(ax, rs, "I_bulk", col(rs, "tau_exp_s"), col(rs, "tau_exp_error"), label=f"{kit.disp(lab)}: $\\tau$ (exponential fit)",
               **sty)
        rs = sorted(rs, key=lambda r: fnum(r["I_bulk"]))
        I = np.array(col(rs, "I_bulk"))
        gd = np.abs(np.array(col(rs, "gammadot_bulk_per_s")))
        pa, pb, pbeta = PAPER_LC
        lc_paper = pa * (1 + pb * I ** -pbeta)
        pred = PAPER_TAU / (lc_paper * gd)
        # markers, not a line: each run has its own shear rate (it depends on H as well as on I)
        ax.plot(I, pred, "s", mfc="none", ls="none", color="k" if lab == "frictional" else "0.4",
                label=f"{kit.disp(lab)}: {PAPER}, {PAPER_TAU:g} d/($l_c\\dot\\gamma$), $l_c/d$ = {pa:g}(1 + {pb:g}/$I^{{{pbeta:g}}}$)")
        ax.plot(I, col(rs, "tau_predicted_0.26_d_over_lc_gammadot_s"), "x", color=sty["color"],
                label=f"{kit.disp(lab)}: {PAPER}, {PAPER_TAU:g} d/($l_c\\dot\\gamma$), measured $l_c$")
        for r, p_ in zip(rs, pred):
            rows_2d.append([r["name"], lab, r["H_i_d"], r["theta_deg"], fnum(r["I_bulk"]), fnum(r["tau_exp_s"]),
                            fnum(r["tau_exp_error"]), fnum(r["gammadot_bulk_per_s"]), p_,
                            fnum(r["tau_predicted_0.26_d_over_lc_gammadot_s"])])
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("$I$")
    ax.set_ylabel(r"$\overline{\tau}$ (s)")
    kit.finish(fig, ax, "fig2d_tau_vs_I", "Fig. 2d: correlation time")
    write_csv(out / "fig2d_tau_vs_I.csv", ["name", "friction", "H_i_d", "theta_deg", "I", "tau_exp_s", "tau_exp_error",
                                          "gammadot_per_s", "tau_model_paper_lc_s", "tau_model_measured_lc_s"], rows_2d,
              notes=["tau_model = 0.26 d / (l_c gammadot), d = 1 grain diameter (in l_c/d)"])
