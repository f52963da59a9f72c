#!/usr/bin/python3
"""Plots of an incline run (the paper's Fig. 1a snapshot and Fig. S2 profiles).

usage: /usr/bin/python3 scripts/plot_incline.py OUTDIR
Reads OUTDIR/profiles.csv, summary.json, dump.lammpstrj (last frame) and timeseries.csv;
writes snapshot, profiles and timeseries, each as NAME.png (raster) and NAME.pdf (vector), into
OUTDIR. For rheodem-analyse's outputs (no dump or time series beside them) only profiles and
msd_vacf, with I from the hydrostatic pressure where the stress-based I is not known.
A quantity the summary leaves undefined (null, NaN; -1 for protocol.steady_since_s) is left out
of its figure; a figure that cannot be drawn at all is named with the reason. A file that cannot
be read or parsed is an error on stderr naming the figure and the file; the other figures are
still drawn, and the exit status is 1.
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PAPER = "Dumont et al."  # the published values marked below are theirs (docs/reproduction.md)
PAPER_PHI_C = {"frictional": 0.6, "frictionless": 0.64}


class Skip(Exception):
    """A figure that the run's numbers cannot give (not an error)."""


def num(x):
    """A summary value as a float; nan where it is undefined (null, NaN, missing, not a number)."""
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return math.nan
    return float(x)


def pm(v, e, fmt="%.3g"):
    """'v ± e', or 'v' alone when the error is undefined."""
    return (fmt % v) + ((" ± " + fmt % e) if math.isfinite(e) else "")


def read_csv(path):
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#")]
    if not lines:
        raise ValueError("%s is empty" % path)
    names = lines[0].strip().split(",")
    if len(lines) < 2:  # a header alone
        return {n: np.array([]) for n in names}
    data = np.atleast_2d(np.genfromtxt(lines[1:], delimiter=",", dtype=float))
    if data.shape[1] != len(names):
        raise ValueError("%s: %d columns in the header, %d in the rows" % (path, len(names), data.shape[1]))
    return {n: data[:, k] for k, n in enumerate(names)}


def column(table, name, path):
    if name not in table:
        raise ValueError("%s has no column %s" % (path, name))
    return table[name]


def last_dump_frame(path):
    """The last frame of a LAMMPS text dump as a dict of columns."""
    with open(path) as f:
        lines = f.read().splitlines()
    starts = [k for k, l in enumerate(lines) if l.startswith("ITEM: TIMESTEP")]
    if not starts:
        raise ValueError("%s has no frame" % path)
    k = starts[-1]
    n = int(lines[k + 3])
    cols = lines[k + 8].split()[2:]
    rows = np.array([list(map(float, l.split())) for l in lines[k + 9:k + 9 + n]])
    return {c: rows[:, j] for j, c in enumerate(cols)}


def save(fig, out, name):
    """NAME.png for viewing and NAME.pdf (vector, no creation date: the same run gives the same file)."""
    fig.savefig(os.path.join(out, name + ".png"), dpi=150)
    fig.savefig(os.path.join(out, name + ".pdf"), metadata={"CreationDate": None})
    legend = [t.get_text() for a in fig.axes if a.get_legend() for t in a.get_legend().get_texts()]
    plt.close(fig)
    return legend


def draw(out):
    """Draws every figure the directory can give. Returns {"drawn": {name: legend texts},
    "skipped": {name: why}, "errors": {name: message}}."""
    report = {"drawn": {}, "skipped": {}, "errors": {}}
    spath = os.path.join(out, "summary.json")
    try:
        with open(spath) as f:
            summary = json.load(f)
        if not isinstance(summary, dict):
            raise ValueError("not a JSON object")
    except (OSError, ValueError) as e:
        report["errors"]["all"] = "cannot read %s: %s" % (spath, e)
        return report
    par, res = summary.get("parameters") or {}, summary.get("results") or {}
    d = num(par.get("diameter_m"))
    if "H_i_requested_d" in par:
        title = r"$\theta$ = %g°, $H_i$ = %g d, %s, %s" % (num(par.get("theta_deg")), num(par["H_i_requested_d"]),
                                                         par.get("friction"), (summary.get("protocol") or {}).get("state"))
    else:
        title = r"$\theta$ = %g°, $H$ = %.3g d, %s dump frames" % (num(par.get("theta_deg")), num(res.get("H_d")),
                                                                 (summary.get("input") or {}).get("frames"))
    figures = [("profiles", lambda: profiles(out, d, title, par, res))]
    if os.path.exists(os.path.join(out, "dump.lammpstrj")):
        figures.insert(0, ("snapshot", lambda: snapshot(out, d, title)))
    if os.path.exists(os.path.join(out, "timeseries.csv")):
        figures.append(("timeseries", lambda: timeseries(out, title, summary)))
    if os.path.exists(os.path.join(out, "msd.csv")):
        figures.append(("msd_vacf", lambda: msd_vacf(out, d, title, summary)))
    for name, fn in figures:
        try:
            if name != "timeseries" and not (math.isfinite(d) and d > 0):  # lengths are in grain diameters
                raise Skip("parameters.diameter_m is undefined")
            report["drawn"][name] = save(fn(), out, name)
        except Skip as e:
            report["skipped"][name] = str(e)
        except (OSError, ValueError, KeyError, IndexError, TypeError) as e:
            report["errors"][name] = "%s: %s" % (type(e).__name__, e)
        finally:
            plt.close("all")
    return report


def snapshot(out, d, title):
    """Fig. 1a: side view coloured by velocity."""
    path = os.path.join(out, "dump.lammpstrj")
    fr = last_dump_frame(path)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    mob = column(fr, "mobile", path) > 0
    sc = ax.scatter(fr["x"][mob] / d, fr["z"][mob] / d, c=fr["vx"][mob], s=14, cmap="viridis")
    ax.scatter(fr["x"][~mob] / d, fr["z"][~mob] / d, c="0.4", s=14, label="glued base")
    fig.colorbar(sc, ax=ax, label=r"$v_x$ (m/s)")
    ax.set_xlabel("$x/d$")
    ax.set_ylabel("$z/d$")
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def bulk_line(ax, value, error, label):
    """A bulk value as a dashed line, its block standard error as a band."""
    if not math.isfinite(value):
        return
    ax.axvline(value, color="0.5", ls="--", lw=1, label=label + " = " + pm(value, error))
    if math.isfinite(error):
        ax.axvspan(value - error, value + error, color="0.5", alpha=0.25, lw=0)


def profiles(out, d, title, par, res):
    """Fig. S2: velocity with Bagnold fit, phi, I; bulk values with their block standard errors."""
    path = os.path.join(out, "profiles.csv")
    p = read_csv(path)
    zb = column(p, "z_over_d_from_base", path)
    H = num(res.get("H_d"))
    fig, axs = plt.subplots(1, 3, figsize=(11, 4), sharey=True)
    axs[0].plot(column(p, "vx_m_per_s", path), zb, "o", ms=3, label="measured")
    bag = res.get("bagnold") or {}
    A, A_err, v0 = num(bag.get("A_per_sqrt_m_s")), num(bag.get("A_error")), num(bag.get("v0_m_per_s"))
    if bag.get("ok") and math.isfinite(A) and math.isfinite(v0) and math.isfinite(H):
        zz = np.linspace(0, H, 100)
        Hm = H * d
        v = v0 + A * (Hm ** 1.5 - (Hm - zz * d) ** 1.5)
        axs[0].plot(v, zz, "-", label=r"Bagnold fit, $A$ = %s m$^{-1/2}$s$^{-1}$" % pm(A, A_err))
    axs[0].set_xlabel(r"$v_x$ (m/s)")
    axs[0].set_ylabel("$z/d$ (from the base)")
    axs[1].plot(column(p, "phi", path), zb, "o-", ms=3)
    bulk_line(axs[1], num(res.get("phi_bulk")), num(res.get("phi_bulk_error")), r"bulk $\phi$")
    phi_c = PAPER_PHI_C.get(par.get("friction"))
    if phi_c:
        axs[1].axvline(phi_c, color="C3", ls=":", lw=1.2, label=r"$\phi_c \approx$ %g (%s)" % (phi_c, PAPER))
    axs[1].set_xlabel(r"$\phi$")
    i_col, i_bulk, i_err, i_label = column(p, "I", path), num(res.get("I_bulk")), num(res.get("I_bulk_error")), "$I$"
    if not np.isfinite(i_col).any() and "I_hydrostatic" in p:  # no contact stress: I from the weight above
        i_col, i_bulk, i_err = p["I_hydrostatic"], num(res.get("I_bulk_hydrostatic")), math.nan
        i_label = "$I$ (hydrostatic $P$)"
    axs[2].plot(i_col, zb, "o-", ms=3)
    bulk_line(axs[2], i_bulk, i_err, "bulk $I$")
    axs[2].set_xlabel(i_label)
    if math.isfinite(i_bulk) and i_bulk > 0:
        axs[2].set_xlim(0, 3 * i_bulk)
    top = H if math.isfinite(H) else (np.nanmax(zb) if len(zb) else 1.0)
    for a in axs:
        if math.isfinite(H):
            a.axhline(H, color="0.7", lw=1)
        a.set_ylim(-1, top + 3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=7)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig


def timeseries(out, title, summary):
    """The transient: mean velocity against time."""
    path = os.path.join(out, "timeseries.csv")
    t = read_csv(path)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(column(t, "t_s", path), column(t, "mean_vx_m_per_s", path), "-")
    prot = summary.get("protocol") or {}
    steady = num(prot.get("steady_since_s"))  # -1: never steady (older summaries), like null
    if math.isfinite(steady) and steady > 0:
        ax.axvline(steady, color="g", ls="--", label="steady from")
    start = num(prot.get("measure_start_s"))
    if math.isfinite(start):
        ax.axvline(start, color="r", ls=":", label="measurement")
    ax.set_xlabel("$t$ (s)")
    ax.set_ylabel(r"$\langle v_x \rangle$ (m/s)")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return fig


def msd_vacf(out, d, title, summary):
    """Fig. S3: MSD along z and the normal-velocity autocorrelation."""
    mp, cp = os.path.join(out, "msd.csv"), os.path.join(out, "vacf.csv")
    m, c = read_csv(mp), read_csv(cp)
    mt, msd, ct, C = column(m, "t_s", mp), column(m, "msd_z_m2", mp), column(c, "t_s", cp), column(c, "C", cp)
    if len(mt) == 0 or len(ct) == 0:
        raise Skip("no correlations (too few frames)")
    mic = summary.get("microscopic") or {}
    fig, axs = plt.subplots(1, 2, figsize=(10, 4))
    ok = msd > 0
    axs[0].loglog(mt[ok], msd[ok] / d ** 2, "o-", ms=3, label=r"$\Delta_z/d^2$")
    D, D_err = num(mic.get("D_z_msd_m2_per_s")), num(mic.get("D_z_msd_error"))
    t_lo, t_hi = num(mic.get("D_z_fit_t_lo_s")), num(mic.get("D_z_fit_t_hi_s"))
    if math.isfinite(D) and D > 0 and math.isfinite(t_lo) and math.isfinite(t_hi):
        tt = np.array([t_lo, t_hi])
        axs[0].loglog(tt, 2 * D * tt / d ** 2, "r-", lw=2, label=r"$2 D_z t$, $D_z$ = %s m$^2$/s" % pm(D, D_err))
    axs[0].set_xlabel("$t$ (s)")
    axs[0].set_ylabel(r"MSD along $z$, $\Delta_z/d^2$")
    axs[0].legend(fontsize=8)
    axs[1].plot(ct, C, "o-", ms=3, label="$C(t)$")
    tau, tau_err = num(mic.get("tau_exp_s")), num(mic.get("tau_exp_error"))
    tau_paper = num(mic.get("tau_predicted_0.26_d_over_lc_gammadot_s"))
    span = [v for v in (tau, tau_paper) if math.isfinite(v) and v > 0]
    if math.isfinite(tau) and tau > 0:
        tt = np.linspace(0, 5 * tau, 100)
        axs[1].plot(tt, np.exp(-tt / tau), "r-", label=r"$e^{-t/\tau}$, $\tau$ = %s s" % pm(tau, tau_err))
    if math.isfinite(tau_paper) and tau_paper > 0:  # the paper's law with this run's l_c and shear rate
        tt = np.linspace(0, 5 * tau_paper, 100)
        axs[1].plot(tt, np.exp(-tt / tau_paper), ":", color="k",
                    label=r"%s: $\tau = 0.26\,d/(l_c\dot\gamma)$ = %.3g s" % (PAPER, tau_paper))
    if span:
        axs[1].set_xlim(0, 8 * min(span))
    axs[1].axhline(0, color="0.7", lw=1)
    axs[1].set_xlabel("$t$ (s)")
    axs[1].set_ylabel(r"$\langle w(0)\,w(t)\rangle / \langle w^2\rangle$")
    axs[1].legend(fontsize=7, loc="lower left")
    ins = axs[1].inset_axes([0.55, 0.45, 0.4, 0.3])
    pos = C > 0
    ins.semilogy(ct[pos], C[pos], ".", ms=2)
    if span:
        ins.set_xlim(0, 8 * min(span))
    ins.set_title("log-lin", fontsize=7)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig


def main(out):
    report = draw(out)
    for name, why in report["skipped"].items():
        print("plot_incline.py: skipped %s: %s" % (name, why), file=sys.stderr)
    for name, msg in report["errors"].items():
        print("plot_incline.py: error: %s: %s" % (name, msg), file=sys.stderr)
    if report["drawn"]:
        print("plots in %s: %s" % (out, " ".join(n + ext for n in report["drawn"] for ext in (".png", ".pdf"))))
    return 1 if report["errors"] else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1]))
