#!/usr/bin/python3
"""Profiles of a plane_shear run across the gap.

usage: /usr/bin/python3 scripts/plot_plane_shear.py OUTDIR
Reads OUTDIR/profiles.csv and summary.json; writes profiles.png (raster) and profiles.pdf
(vector) into OUTDIR: v_x(z) with the bulk's linear fit (through the slip the summary gives at
each wall) and the two walls' velocities, phi(z), and mu(z) with I(z), each against the height
above the bottom wall's surface in grain diameters, the bulk (2 d clear of both walls) shaded.
A file that cannot be read or parsed is an error on stderr naming it, and the exit status is 1.
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_incline import column, read_csv  # noqa: E402  (the same profiles.csv layout)

MARGIN_D = 2.0  # the bulk: slabs this many d clear of both walls' surfaces (as plane_shear)


def num(x):
    """A summary value as a float; nan where it is undefined (null, missing, not a number)."""
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return math.nan
    return float(x)


def draw(out):
    spath, ppath = os.path.join(out, "summary.json"), os.path.join(out, "profiles.csv")
    with open(spath) as f:
        summary = json.load(f)
    if not isinstance(summary, dict):
        raise ValueError("%s: not a JSON object" % spath)
    prof = read_csv(ppath)
    par, res = summary.get("parameters", {}), summary.get("results", {})
    V = num(par.get("velocity_m_per_s"))
    gap = num(res.get("gap_d"))
    z = column(prof, "z_over_d_from_bottom_wall", ppath)
    vx, phi = column(prof, "vx_m_per_s", ppath), column(prof, "phi", ppath)
    mu, inertial = column(prof, "mu", ppath), column(prof, "I", ppath)
    inside = (z >= 0) & (z <= gap) if math.isfinite(gap) else np.isfinite(z)

    fig, axs = plt.subplots(1, 3, figsize=(11, 4.2), sharey=True)
    for ax in axs:
        if math.isfinite(gap):
            ax.axhspan(MARGIN_D, gap - MARGIN_D, color="0.93", zorder=0)
            for zw in (0.0, gap):
                ax.axhline(zw, color="0.5", lw=0.8, ls="--")
    ax = axs[0]
    ax.plot(vx[inside], z[inside], "o", ms=4, label="$v_x$ (slabs)")
    s_bot, s_top = num(res.get("slip_bottom_m_per_s")), num(res.get("slip_top_m_per_s"))
    if all(math.isfinite(v) for v in (s_bot, s_top, gap, V)):
        # the program's least-squares line through the bulk slabs: s_bot at the bottom wall's
        # surface, V - s_top at the top wall's
        ax.plot([s_bot, V - s_top], [0.0, gap], "r-", label="bulk fit")
    if math.isfinite(gap) and math.isfinite(V):
        ax.plot([0.0, V], [0.0, gap], "ks", ms=7, mfc="none", label="walls: 0 and $V$")
    ax.set_xlabel("$v_x$ (m/s)")
    ax.set_ylabel(r"$z/d$ above the bottom wall")
    ax.legend(fontsize=8, loc="upper left")
    ax = axs[1]
    ax.plot(phi[inside], z[inside], "o-", ms=3)
    phi_b = num(res.get("phi"))
    if math.isfinite(phi_b):
        ax.axvline(phi_b, color="r", lw=1, label=r"bulk $\phi$ = %.3f" % phi_b)
        ax.legend(fontsize=8, loc="upper left")
    ax.set_xlabel(r"$\phi$")
    ax = axs[2]
    ok = inside & np.isfinite(mu)
    ax.plot(mu[ok], z[ok], "o-", ms=3, color="C0", label=r"$\mu = \tau/P$")
    mu_b = num(res.get("mu"))
    if math.isfinite(mu_b):
        ax.axvline(mu_b, color="C0", lw=1, ls=":", label=r"bulk $\mu$ = %.3f" % mu_b)
    ax.set_xlabel(r"$\mu$", color="C0")
    ax2 = ax.twiny()
    ok = inside & np.isfinite(inertial)
    ax2.plot(inertial[ok], z[ok], "^-", ms=3, color="C1", label="$I$")
    i_b = num(res.get("I"))
    if math.isfinite(i_b):
        ax2.axvline(i_b, color="C1", lw=1, ls=":", label="bulk $I$ = %.3g" % i_b)
    ax2.set_xlabel("$I$", color="C1")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=8, loc="best")
    fig.suptitle("plane shear: P = %g Pa, V = %g m/s, gap %.2f d" % (num(par.get("pressure_Pa")), V, gap), fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "profiles.png"), dpi=150)
    fig.savefig(os.path.join(out, "profiles.pdf"), metadata={"CreationDate": None})
    plt.close(fig)


def main(out):
    try:
        draw(out)
    except (OSError, ValueError, KeyError, TypeError) as e:
        print("plot_plane_shear.py: error: profiles: %s" % e, file=sys.stderr)
        return 1
    print("plots in %s: profiles.png profiles.pdf" % out)
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1]))
