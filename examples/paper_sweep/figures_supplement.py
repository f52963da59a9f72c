"""Figs. S1-S3 of the paper's supplement: the mu_s series, the profiles at one thickness, and the
MSD and velocity autocorrelation of the same runs."""
from __future__ import annotations

import math

from figure_kit import FigureKit, col, friction_series_runs, pm, pv, read_table, write_csv
from collect import fnum, why_excluded


def figS1(kit: FigureKit):
    """Fig. S1: mu - mu_c and phi_c - phi for the mu_s series (figure_kit.friction_series_runs),
    monodisperse and polydisperse grains apart, linear fits at small I."""
    plt, np, out, fit, msg, steady = kit.plt, kit.np, kit.out, kit.fit, kit.msg, kit.steady
    in_fits = {r["name"] for r in steady}
    ser = [r for r in friction_series_runs(kit.rows) if r["name"] in in_fits]  # (the thickness: of all the series' runs)
    groups = {}  # (mu_s, polydispersity) -> runs
    for r in ser:
        poly = fnum(r["polydispersity"])
        groups.setdefault((fnum(r["mu_s"]), poly if math.isfinite(poly) else 0.0), []).append(r)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 4))
    rows_s1, fits_s1 = [], {}
    for k, ((mus, poly), rs) in enumerate(sorted(groups.items())):
        c = f"C{k % 10}"
        tag = f"{mus:g}" + (f"_p{100 * poly:g}" if poly > 0 else "")  # the fits' keys: figS1_mu_linear_mus0.3_p5, ...
        lab = f"$\\mu_s$ = {mus:g}" + (f", {100 * poly:g} % polydisperse" if poly > 0 else "")
        I = col(rs, "I_bulk")
        small = [r for r in rs if fnum(r["I_bulk"]) < 0.1]
        base = small if len(small) >= 3 else rs
        if len(base) < 3:
            for r in rs:
                rows_s1.append([r["name"], mus, poly, r["theta_deg"], fnum(r["I_bulk"]), kit.mu_of(r), "", fnum(r["phi_bulk"]), ""])
            a1.plot(I, [kit.mu_of(r) for r in rs], "o", color=c, label=f"{lab}: $\\mu$ itself (too few runs to fit $\\mu_c$)")
            continue
        fm = fit(f"figS1_mu_linear_mus{tag}", "linear", col(base, "I_bulk"), [kit.mu_of(r) for r in base])
        fp = fit(f"figS1_phi_linear_mus{tag}", "linear", col(base, "I_bulk"), col(base, "phi_bulk"))
        fits_s1[lab.replace("$\\mu_s$", "mu_s")] = (fm, fp)
        if len(rs) >= 4:
            fits_s1[lab.replace("$\\mu_s$", "mu_s")] += (fit(f"figS1_mu_power_mus{tag}", "above", I, [kit.mu_of(r) for r in rs]),
                             fit(f"figS1_phi_power_mus{tag}", "below", I, col(rs, "phi_bulk")))
        muc, _ = pv(fm, "intercept")
        phic, _ = pv(fp, "intercept")
        kit.points(a1, rs, "I_bulk", [kit.mu_of(r) - muc for r in rs], [kit.mu_err(r) for r in rs], fmt="o", color=c,
                   label=f"{lab}: $\\mu_c$ = {muc:.3f}, slope {pm(fm, 'slope')}")
        kit.points(a2, rs, "I_bulk", [phic - fnum(r["phi_bulk"]) for r in rs], [kit.err(r, "phi_bulk_error") for r in rs], fmt="o",
                   color=c, label=f"{lab}: $\\phi_c$ = {phic:.3f}, slope {pm(fp, 'slope')}")
        xs = np.linspace(0, max(I) * 1.1, 10)
        s1, _ = pv(fm, "slope")
        s2, _ = pv(fp, "slope")
        a1.plot(xs, s1 * xs, "-", color=c, lw=0.8)
        a2.plot(xs, -s2 * xs, "-", color=c, lw=0.8)
        for r in rs:
            rows_s1.append([r["name"], mus, poly, r["theta_deg"], fnum(r["I_bulk"]), kit.mu_of(r), kit.mu_of(r) - muc,
                            fnum(r["phi_bulk"]), phic - fnum(r["phi_bulk"])])
    a1.set_xlabel("$I$")
    a1.set_ylabel(r"$\mu - \mu_c$")
    a2.set_xlabel("$I$")
    a2.set_ylabel(r"$\phi_c - \phi$")
    for a in (a1, a2):
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=7)
    Hs = sorted({fnum(r["H_i_d"]) for r in ser})
    a1.set_title("Fig. S1a: friction series" + (f" at $H_i$ = {', '.join(f'{h:g}' for h in Hs)} d" if Hs else "") +
                 ", linear fits at small I", fontsize=9)
    a2.set_title("Fig. S1b", fontsize=9)
    kit.save(fig, "figS1_friction_series")
    write_csv(out / "figS1_friction_series.csv", ["name", "mu_s", "polydispersity", "theta_deg", "I", "mu", "mu_minus_mu_c", "phi",
                                                 "phi_c_minus_phi"],
              rows_s1, notes=[f"{m}: mu = mu_c + b I: mu_c = {pm(v[0], 'intercept', 4)}, b = {pm(v[0], 'slope', 3)}; "
                              f"phi = phi_c - b' I: phi_c = {pm(v[1], 'intercept', 4)}, slope {pm(v[1], 'slope', 3)}"
                              + (f"; power laws: gamma = {pm(v[2], 'exponent', 3)}, alpha = {pm(v[3], 'exponent', 3)}"
                                 if len(v) > 2 else "") for m, v in sorted(fits_s1.items())] + [msg])


def pick_si_runs(kit: FigureKit) -> list:
    """The runs of Figs. S2 and S3: the paper's H_i = 30 d, else the main-series thickness closest to
    it; at most 6 angles, spread over the range."""
    if not kit.Hs:
        return []
    h = min(kit.Hs, key=lambda x: abs(x - 30))
    pick = sorted([r for r in kit.fr_done if fnum(r["H_i_d"]) == h], key=lambda r: fnum(r["theta_deg"]))
    if len(pick) > 6:
        idx = sorted({round(k * (len(pick) - 1) / 5) for k in range(6)})
        pick = [pick[k] for k in idx]
    return pick


def figS2(kit: FigureKit):
    """Fig. S2: v_x, phi and I profiles at several angles (pick_si_runs)."""
    plt, np, out, d = kit.plt, kit.np, kit.out, kit.d
    pick = pick_si_runs(kit)
    fig, axs = plt.subplots(1, 3, figsize=(12, 4))
    rows_s2 = []
    g_ = 9.81
    for k, r in enumerate(pick):
        pf = d / "runs" / r["name"] / "profiles.csv"
        if not pf.is_file():
            continue
        p = read_table(pf)
        missing = [k for k in ("z_over_d_from_base", "vx_m_per_s", "phi", "I") if k not in p]
        if missing:
            raise ValueError(f"{pf} has no column {', '.join(missing)}")
        dm = fnum(r["diameter_m"]) if math.isfinite(fnum(r["diameter_m"])) else 1e-3
        z = np.array(p["z_over_d_from_base"])
        vx, phi, I = np.array(p["vx_m_per_s"]), np.array(p["phi"]), np.array(p["I"])
        c = f"C{k % 10}"
        lab = f"$\\theta$ = {fnum(r['theta_deg']):g}°" + ("" if r["in_fits"] else f" ({why_excluded(r)})")
        vs = vx / math.sqrt(g_ * dm)
        axs[0].plot(z, vs, "o", ms=3, color=c, label=kit.disp(lab))
        bag = (kit.summary_of(r).get("results") or {}).get("bagnold") or {}
        H, v0, A = fnum(r["H_d"]), fnum(bag.get("v0_m_per_s")), fnum(bag.get("A_per_sqrt_m_s"))
        if bag.get("ok") and math.isfinite(H) and math.isfinite(v0) and math.isfinite(A):
            zz = np.linspace(0, H, 60)
            Hm, zm = H * dm, zz * dm
            vfit = v0 + A * (Hm ** 1.5 - (Hm - zm) ** 1.5)
            axs[0].plot(zz, vfit / math.sqrt(g_ * dm), "-", color=c, lw=0.8)
        axs[1].plot(z, phi, "-o", ms=2, color=c, label=kit.disp(lab))
        axs[2].plot(z, I, "-o", ms=2, color=c, label=kit.disp(lab))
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
    kit.save(fig, "figS2_profiles")
    write_csv(out / "figS2_profiles.csv", ["name", "theta_deg", "state", "z_over_d", "vx_over_sqrt_gd", "phi", "I"], rows_s2)


def figS3(kit: FigureKit):
    """Fig. S3: MSD along z and VACF of w for the runs of Fig. S2."""
    plt, np, out, d = kit.plt, kit.np, kit.out, kit.d
    pick = pick_si_runs(kit)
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
            a1.plot(t[ok], mz[ok], "-", color=c, label=kit.disp(lab))
            D = fnum(r["D_z_msd_m2_per_s"])
            if math.isfinite(D):
                a1.plot(t[ok], 2 * D * t[ok], ":", color=c, lw=0.8)
            for q in np.nonzero(ok)[0]:
                rows_s3.append([r["name"], r["theta_deg"], "msd_z_m2", t[q], mz[q]])
        if (rd / "vacf.csv").is_file():
            v = read_table(rd / "vacf.csv")
            t, C = np.array(v["t_s"]), np.array(v["C"])
            a2.plot(t, C, "-", color=c, label=kit.disp(lab))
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
    kit.save(fig, "figS3_msd_vacf")
    write_csv(out / "figS3_msd_vacf.csv", ["name", "theta_deg", "quantity", "t_s", "value"], rows_s3)
