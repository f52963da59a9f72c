#!/usr/bin/python3
"""Plots of an incline run (the paper's Fig. 1a snapshot and Fig. S2 profiles).

usage: /usr/bin/python3 scripts/plot_incline.py OUTDIR
Reads OUTDIR/profiles.csv, summary.json, dump.lammpstrj (last frame) and timeseries.csv;
writes snapshot.png, profiles.png and timeseries.png into OUTDIR. For rheodem-analyse's outputs
(no dump or time series beside them) only profiles.png and msd_vacf.png, with I from the
hydrostatic pressure where the stress-based I is not known.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#")]
    names = lines[0].strip().split(",")
    if len(lines) < 2:  # a header alone
        return {n: np.array([]) for n in names}
    data = np.genfromtxt(lines[1:], delimiter=",", dtype=float)
    data = np.atleast_2d(data)
    return {n: data[:, k] for k, n in enumerate(names)}


def last_dump_frame(path):
    """The last frame of a LAMMPS text dump as a dict of columns."""
    with open(path) as f:
        lines = f.read().splitlines()
    starts = [k for k, l in enumerate(lines) if l.startswith("ITEM: TIMESTEP")]
    k = starts[-1]
    n = int(lines[k + 3])
    cols = lines[k + 8].split()[2:]
    rows = np.array([list(map(float, l.split())) for l in lines[k + 9:k + 9 + n]])
    return {c: rows[:, j] for j, c in enumerate(cols)}


def main(out):
    summary = json.load(open(os.path.join(out, "summary.json")))
    par, res = summary["parameters"], summary["results"]
    d = par["diameter_m"]
    if "H_i_requested_d" in par:
        title = "theta = %g deg, H_i = %g d, %s, %s" % (par["theta_deg"], par["H_i_requested_d"], par["friction"],
                                                        summary["protocol"]["state"])
    else:
        title = "theta = %g deg, H = %.3g d, %d dump frames" % (par["theta_deg"], res["H_d"], summary["input"]["frames"])
    names = []
    if os.path.exists(os.path.join(out, "dump.lammpstrj")):
        snapshot(out, d, title)
        names.append("snapshot.png")
    profiles(out, d, title, res)
    names.append("profiles.png")
    if os.path.exists(os.path.join(out, "timeseries.csv")):
        timeseries(out, title, summary)
        names.append("timeseries.png")
    if os.path.exists(os.path.join(out, "msd.csv")):
        if msd_vacf(out, d, title, summary):
            names.append("msd_vacf.png")
    print("plots in %s: %s" % (out, " ".join(names)))


def snapshot(out, d, title):
    """Fig. 1a: side view coloured by velocity."""
    fr = last_dump_frame(os.path.join(out, "dump.lammpstrj"))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    mob = fr["mobile"] > 0
    sc = ax.scatter(fr["x"][mob] / d, fr["z"][mob] / d, c=fr["vx"][mob], s=14, cmap="viridis")
    ax.scatter(fr["x"][~mob] / d, fr["z"][~mob] / d, c="0.4", s=14, label="glued base")
    fig.colorbar(sc, ax=ax, label="v_x (m/s)")
    ax.set_xlabel("x / d")
    ax.set_ylabel("z / d")
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "snapshot.png"), dpi=120)
    plt.close(fig)


def profiles(out, d, title, res):
    """Fig. S2: velocity with Bagnold fit, phi, I."""
    p = read_csv(os.path.join(out, "profiles.csv"))
    zb = p["z_over_d_from_base"]
    H = res["H_d"]
    fig, axs = plt.subplots(1, 3, figsize=(11, 4), sharey=True)
    axs[0].plot(p["vx_m_per_s"], zb, "o", ms=3, label="measured")
    bag = res["bagnold"]
    if bag.get("ok"):
        zz = np.linspace(0, H, 100)
        A = bag["A_per_sqrt_m_s"]
        Hm = H * d
        v = bag["v0_m_per_s"] + A * (Hm ** 1.5 - (Hm - zz * d) ** 1.5)
        axs[0].plot(v, zz, "-", label="Bagnold fit (rel. residual %.3f)" % bag["relative_residual"])
    axs[0].set_xlabel("v_x (m/s)")
    axs[0].set_ylabel("z / d (from the base)")
    axs[0].legend(fontsize=8)
    axs[1].plot(p["phi"], zb, "o-", ms=3)
    if res["phi_bulk"] is not None:  # null: not computed
        axs[1].axvline(res["phi_bulk"], color="0.5", ls="--", lw=1)
    axs[1].set_xlabel("phi")
    i_col, i_bulk, i_label = p["I"], res["I_bulk"], "I"
    if not np.isfinite(i_col).any() and "I_hydrostatic" in p:  # no contact stress: I from the weight above
        i_col, i_bulk, i_label = p["I_hydrostatic"], res.get("I_bulk_hydrostatic"), "I (hydrostatic P)"
    axs[2].plot(i_col, zb, "o-", ms=3)
    axs[2].set_xlabel(i_label)
    if np.isfinite(i_bulk or np.nan):
        axs[2].set_xlim(0, 3 * i_bulk)
    for a in axs:
        a.axhline(H, color="0.7", lw=1)
        a.set_ylim(-1, H + 3)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "profiles.png"), dpi=120)
    plt.close(fig)


def timeseries(out, title, summary):
    """The transient: mean velocity against time."""
    t = read_csv(os.path.join(out, "timeseries.csv"))
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(t["t_s"], t["mean_vx_m_per_s"], "-")
    steady = summary["protocol"]["steady_since_s"]
    if steady is not None and steady > 0:
        ax.axvline(steady, color="g", ls="--", label="steady from")
    if summary["protocol"]["measure_start_s"] is not None:  # null: stopped before the measurement
        ax.axvline(summary["protocol"]["measure_start_s"], color="r", ls=":", label="measurement")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("<v_x> (m/s)")
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "timeseries.png"), dpi=120)
    plt.close(fig)


def msd_vacf(out, d, title, summary):
    """Fig. S3: MSD along z and the normal-velocity autocorrelation."""
    m = read_csv(os.path.join(out, "msd.csv"))
    c = read_csv(os.path.join(out, "vacf.csv"))
    if len(m["t_s"]) == 0 or len(c["t_s"]) == 0:  # no correlations (too few frames)
        return False
    mic = summary.get("microscopic", {})
    fig, axs = plt.subplots(1, 2, figsize=(10, 4))
    ok = m["msd_z_m2"] > 0
    axs[0].loglog(m["t_s"][ok], m["msd_z_m2"][ok] / d ** 2, "o-", ms=3, label="Delta_z / d^2")
    D = mic.get("D_z_msd_m2_per_s")
    if D:
        tt = np.array([mic["D_z_fit_t_lo_s"], mic["D_z_fit_t_hi_s"]])
        axs[0].loglog(tt, 2 * D * tt / d ** 2, "r-", lw=2, label="2 D_z t, D_z = %.3g m^2/s" % D)
    axs[0].set_xlabel("t (s)")
    axs[0].set_ylabel("MSD along z / d^2")
    axs[0].legend(fontsize=8)
    axs[1].plot(c["t_s"], c["C"], "o-", ms=3, label="C(t)")
    tau = mic.get("tau_exp_s")
    if tau:
        tt = np.linspace(0, 5 * tau, 100)
        axs[1].plot(tt, np.exp(-tt / tau), "r-", label="exp(-t/tau), tau = %.3g s" % tau)
        axs[1].set_xlim(0, 8 * tau)
    axs[1].axhline(0, color="0.7", lw=1)
    axs[1].set_xlabel("t (s)")
    axs[1].set_ylabel("<w(0) w(t)> / <w^2>")
    axs[1].legend(fontsize=8)
    ins = axs[1].inset_axes([0.55, 0.45, 0.4, 0.3])
    pos = c["C"] > 0
    ins.semilogy(c["t_s"][pos], c["C"][pos], ".", ms=2)
    if tau:
        ins.set_xlim(0, 8 * tau)
    ins.set_title("log-lin", fontsize=7)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "msd_vacf.png"), dpi=120)
    plt.close(fig)

    return True

if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
