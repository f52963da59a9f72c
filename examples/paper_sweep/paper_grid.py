"""The paper-scale grid (sweep.py --full): base 20 d x 20 d, H_i = 10, 20, 30, 40 and 60 d, placed
adaptively (docs/sweep.md).

Each family (grain kind x H_i) is scanned in stages; a stage's runs are known only once the
previous stage of that family has finished, so the grid grows as results come in, the same way on
every machine (it depends on the finished runs' states alone):
  1. coarse: every 4 deg over the family's range (6 deg for the friction series);
  2. fill:   every 1 deg over the arrest side (from the highest non-flowing coarse angle below the
             band to 4 deg above the band's lowest steady angle), every 2 deg over the rest of
             the band, and 2 deg above its highest steady coarse angle; for the thick layers
             (H_i >= 30 d) and the friction series every 2 deg on the arrest side and every 4 deg
             over the band (which adds no angle to a 4 deg coarse scan), and the upper edge;
  3. seeds:  seeds 2 at the two lowest and the highest steady angles (within 1 deg of the band's
             edges) and at every steady angle with I < 0.1 (the points the low-I exponents use).
A run of the main frictional series that the overlap limit stopped is run again with
--max-overlap OVERLAP_PROBE: soft grains in a fast flow overlap beyond the default 0.3 at any time
step (docs/incline.md), and the paper's band reaches 40 deg. A steady rerun counts in stage 3 as
a steady angle (its second seed has the same limit); a second seed the limit stops is not rerun.
"""
from __future__ import annotations

import json
from pathlib import Path

from collect import FAILED, overlap_limit

# family key -> (kind, H_i, coarse angles, fill steps). The frictional range is the paper's,
# 20-40 deg, with 16 deg for the thick layers' arrest side; their upper angles are cut where flows
# accelerate (an accelerating run costs the whole max transient: 54 min of CPU at H_i = 60 d).
# The frictionless ranges are where tan(theta) meets their mu(I) (quick sweep: steady at 11-18 deg,
# 5 % polydisperse, H_i = 8 d).
FRICTIONAL_COARSE = {10: range(20, 41, 4), 20: range(20, 41, 4), 30: range(16, 37, 4), 40: range(16, 33, 4),
                     60: range(16, 29, 4)}
FRICTIONLESS_H = (10, 20, 30)  # 30 d: where the frictionless gamma, about 0.54 at 10 d and 0.47 at 20 d, goes
MU_S_SERIES = (0.3, 0.7, 1.0)  # at H_i = 20 d (the paper's Fig. S1); mu_s = 0.5 is the main series
# ... and 5 % polydisperse where the monodisperse layers crystallise (mu_s = 0.3: crystal fraction
# 0.95-0.99 at 16-22 deg, H_i = 20 d)
MU_S_POLY_SERIES = (0.3,)
OVERLAP_PROBE = 0.6  # --max-overlap of the main series' reruns (a head-on impact on a glued grain at 4 m/s: 0.55)

GEOMETRY = dict(lx=20, ly=20, measure=2.0, max_transient=20.0, blocks=8)
FINE = (1, 2)    # fill steps (deg): arrest side, rest of the band
COARSER = (2, 4)  # for the thick layers and the friction series, whose runs cost 2-6 times more


def families():
    """(key, Run keyword arguments without theta/seed, coarse angles, series tag, fill steps)."""
    out = []
    for H, coarse in FRICTIONAL_COARSE.items():
        out.append((f"fr_H{H}", dict(friction="frictional", mu_s=0.5, mu_r=0.01, H=H), list(coarse), "main",
                    FINE if H <= 20 else COARSER))
    for H in FRICTIONLESS_H:
        steps = FINE if H <= 20 else COARSER
        out.append((f"flp5_H{H}", dict(friction="frictionless", mu_s=0.0, mu_r=0.0, H=H, poly=0.05),
                    list(range(8, 25, 4)), "frictionless_poly", steps))
        # monodisperse frictionless layers, where they do not order (the structure rule flags those)
        out.append((f"fl_H{H}", dict(friction="frictionless", mu_s=0.0, mu_r=0.0, H=H),
                    [12, 16, 20], "frictionless", steps))
    for mus in MU_S_SERIES:
        out.append((f"fr_mus{mus:g}_H20", dict(friction="frictional", mu_s=mus, mu_r=0.01, H=20),
                    list(range(16, 41, 6)), "mu_s", COARSER))
    for mus in MU_S_POLY_SERIES:
        out.append((f"frp5_mus{mus:g}_H20", dict(friction="frictional", mu_s=mus, mu_r=0.01, H=20, poly=0.05),
                    list(range(16, 41, 6)), "mu_s", COARSER))
    return out


def overlap_stopped(runs_dir: Path, name: str) -> bool:
    """Whether a failed run was stopped by the overlap limit (its sweep_failed.txt holds the message)."""
    try:
        return overlap_limit((runs_dir / name / FAILED).read_text()) is not None
    except OSError:
        return False


def state_of(runs_dir: Path, name: str):
    """The finished run's flow state, 'failed' for a run that stopped on an error, None while it is
    not finished."""
    rd = runs_dir / name
    if (rd / "sweep_failed.txt").is_file():
        return "failed"
    try:
        js = json.loads((rd / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    if js.get("protocol", {}).get("interrupted", True):
        return None
    return js["protocol"].get("state")


def inertial_number(runs_dir: Path, name: str):
    try:
        v = json.loads((runs_dir / name / "summary.json").read_text())["results"].get("I_bulk")
    except (OSError, ValueError, KeyError):
        return None
    return v if isinstance(v, (int, float)) and v == v else None


def fill_angles(coarse, states, steps=FINE):
    """Stage 2 angles from the coarse angles' states (all known): the arrest side every steps[0]
    deg, the rest of the steady band every steps[1] deg."""
    arrest_step, band_step = steps
    steady = [a for a in coarse if states[a] == "steady"]
    if not steady:
        # no steady coarse angle: look between the highest arrested and the lowest other angle
        below = [a for a in coarse if states[a] == "arrested"]
        above = [a for a in coarse if states[a] not in ("arrested",)]
        if not below or not above or min(above) < max(below):
            return []
        return list(range(max(below) + arrest_step, min(above), arrest_step))
    lo, hi = min(steady), max(steady)
    below = [a for a in coarse if a < lo]
    start = max(below) + arrest_step if below else lo
    fill = set(range(start, min(lo + 4, hi + 2) + 1, arrest_step))
    fill |= set(range(lo + 4, hi + 3, band_step)) | {hi + 2}  # and the band's upper edge
    return sorted(a for a in fill if a not in coarse)


LOW_I = 0.1  # the low-I fits: the frictional gamma (I < 0.1) and beta (I < 0.07)


def seed_angles(steady_with_i):
    """Stage 3 angles: (theta, I) of the steady runs -> the two lowest angles (the band's arrest
    edge), the highest, and every angle whose flow has I < LOW_I (the points of the low-I fits)."""
    th = sorted(a for a, _ in steady_with_i)
    if not th:
        return []
    low = [a for a, i in steady_with_i if i is not None and i < LOW_I]
    return sorted(set(th[:2] + th[-1:] + low))


def build(add, runs_dir: Path, name_of):
    """Adds the grid's runs known so far; add(series, **Run keywords), name_of(**Run keywords) -> name."""
    for key, kind, coarse, series, steps in families():
        def run(theta, seed=1, options=None):
            kw = dict(kind, theta=theta, seed=seed, **GEOMETRY, **({"options": options} if options else {}))
            add(series, **kw)
            return name_of(**kw)
        names = {a: run(a) for a in coarse}
        states = {a: state_of(runs_dir, n) for a, n in names.items()}
        if any(s is None for s in states.values()):
            continue  # stage 1 of this family is still running
        fills = fill_angles(coarse, states, steps)
        names.update({a: run(a) for a in fills})
        states.update({a: state_of(runs_dir, names[a]) for a in fills})
        if any(s is None for s in states.values()):
            continue
        probe = {"max_overlap": OVERLAP_PROBE}
        probes = {}  # angle -> the rerun of a run the overlap limit stopped
        if series == "main":
            for a in sorted(a for a in names if states[a] == "failed" and overlap_stopped(runs_dir, names[a])):
                probes[a] = run(a, options=probe)
        steady = [(a, inertial_number(runs_dir, names[a])) for a in names if states[a] == "steady"]
        # a steady rerun is a point of the band too; the seeds of both sets, so that a rerun's
        # result adds seeds (at its own limit) and takes none away
        probed = {a: inertial_number(runs_dir, n) for a, n in probes.items() if state_of(runs_dir, n) == "steady"}
        for a in sorted(set(seed_angles(steady)) | set(seed_angles(steady + list(probed.items())))):
            run(a, seed=2, options=probe if a in probed else None)  # (a probed angle has no steady run of its own)
