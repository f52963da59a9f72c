"""The sweep's results from its runs' directories: each run's status (run_status), and `collect`,
which merges the summaries into DIR/results.csv (a row per run, whether it enters the fits and
why not) and DIR/steady_ranges.csv (the steady angles per family and H_i). See docs/sweep.md."""
from __future__ import annotations

import csv
import json
import math
import re
from pathlib import Path

FAILED = "sweep_failed.txt"  # written in a run's directory when incline stopped on an error (not an interruption)


def run_status(rd: Path) -> str:
    """done | failed | checkpoint | partial (interrupted summary, no checkpoint) | missing"""
    s = rd / "summary.json"
    if s.is_file():
        try:
            if not json.loads(s.read_text())["protocol"]["interrupted"]:
                return "done"
        except (ValueError, KeyError):
            pass
    if (rd / FAILED).is_file():
        return "failed"
    if (rd / "checkpoint.ckpt").is_file():
        return "checkpoint"
    return "partial" if s.is_file() else "missing"


COLUMNS = [
    "name", "series", "friction", "mu_s", "mu_r", "H_i_d", "theta_deg", "lx_d", "ly_d", "measure_s", "max_transient_s",
    "seed", "polydispersity", "max_overlap_fraction", "status", "state", "interrupted", "in_fits", "mobile_grains", "H_i_settled_d", "H_d", "phi_bulk", "I_bulk",
    "mu_bulk", "tan_theta", "gammadot_bulk_per_s", "dvx2_bulk_m2_per_s2", "v_surface_m_per_s", "bagnold_A_dimensionless",
    "bagnold_relative_residual", "lc_over_d", "dv_bulk_m_per_s", "D_z_msd_m2_per_s", "D_z_msd_error", "D_z_msd_diffusive",
    "D_z_kubo_m2_per_s", "D_z_kubo_error", "tau_exp_s", "tau_exp_error", "tau_integral_s",
    "tau_predicted_0.26_d_over_lc_gammadot_s", "q6_mean", "layering_above_5d", "crystal_fraction_above_5d",
    "ordered", "measure_accel_over_g_sin_theta", "steady_since_s", "end_s", "restarts", "steps", "wall_time_s",
    "mobile_particle_steps_per_s", "diameter_m", "density_kg_per_m3", "note",
]


def restarts(protocol: dict):
    """How often the run was continued from a checkpoint; an older binary's summary has instead
    the count of the processes that ran it (restarts + 1)."""
    if "restarts" in protocol:
        return protocol["restarts"]
    return protocol["sessions"] - 1 if isinstance(protocol.get("sessions"), int) else None


def row_from_summary(s: dict) -> dict:
    p, sy, pr, re, mi, pe, st = (s.get(k, {}) for k in ("parameters", "system", "protocol", "results", "microscopic",
                                                         "performance", "structure"))
    bag = re.get("bagnold", {})
    steady = pr.get("steady_since_s")  # null when never steady (-1 in summaries before schema_version)
    return {
        "friction": p.get("friction"), "mu_s": p.get("mu_s"), "mu_r": p.get("mu_r"), "H_i_d": p.get("H_i_requested_d"),
        "theta_deg": p.get("theta_deg"), "lx_d": p.get("lx_d"), "ly_d": p.get("ly_d"), "measure_s": p.get("measure_s"),
        "max_transient_s": p.get("max_transient_s"), "seed": p.get("seed"), "polydispersity": p.get("polydispersity"),
        "diameter_m": p.get("diameter_m"), "density_kg_per_m3": p.get("density_kg_per_m3"),
        # (a summary without the field: 0.3, the program's default and its only value there)
        "max_overlap_fraction": p.get("max_overlap_fraction", 0.3) if p else None,
        "state": pr.get("state"), "interrupted": pr.get("interrupted"), "steady_since_s": steady if steady is None or steady >= 0 else None,
        "end_s": pr.get("end_s"), "restarts": restarts(pr), "mobile_grains": sy.get("mobile_grains"), "H_i_settled_d": sy.get("H_i_settled_d"),
        **{k: re.get(k) for k in ("H_d", "phi_bulk", "I_bulk", "mu_bulk", "tan_theta", "gammadot_bulk_per_s",
                                  "dvx2_bulk_m2_per_s2", "v_surface_m_per_s")},
        "bagnold_A_dimensionless": bag.get("A_dimensionless"), "bagnold_relative_residual": bag.get("relative_residual"),
        **{k: mi.get(k) for k in ("lc_over_d", "dv_bulk_m_per_s", "D_z_msd_m2_per_s", "D_z_msd_error",
                                  "D_z_msd_diffusive", "D_z_kubo_m2_per_s", "D_z_kubo_error", "tau_exp_s",
                                  "tau_exp_error", "tau_integral_s", "tau_predicted_0.26_d_over_lc_gammadot_s")},
        **{k: pe.get(k) for k in ("steps", "wall_time_s", "mobile_particle_steps_per_s")},
        **{k: st.get(k) for k in ("q6_mean", "layering_above_5d", "crystal_fraction_above_5d", "ordered")},
    }


def overlap_limit(message: str):
    """The overlap limit (a fraction of the radius) that stopped a run, from its fault message
    (sweep_failed.txt: "... above the limit of 30 %: ..."), or None for another fault."""
    m = re.search(r"above the limit of ([0-9.]+) %", message)
    return float(m.group(1)) / 100 if m else None


G = 9.81  # m/s^2, the incline's gravity (setup::standard_gravity)


def measure_acceleration(ts_csv: Path):
    """The mean acceleration of the layer over the measurement, m/s^2: the least-squares slope of
    <v_x>(t) over the measure phase (0 for a steady flow). Over g sin(theta) it is the part of the
    driving that still accelerates the layer, and mu_bulk / tan(theta) falls below 1 by about that
    much. None without a measure phase of at least 3 samples."""
    try:
        with open(ts_csv) as f:
            pts = [(float(r["t_s"]), float(r["mean_vx_m_per_s"])) for r in csv.DictReader(f) if r.get("phase") == "measure"]
    except (OSError, KeyError, ValueError):
        return None
    if len(pts) < 3:
        return None
    tm = sum(t for t, _ in pts) / len(pts)
    vm = sum(v for _, v in pts) / len(pts)
    stt = sum((t - tm) ** 2 for t, _ in pts)
    if stt <= 0:
        return None
    return sum((t - tm) * (v - vm) for t, v in pts) / stt


def fnum(x):
    try:
        v = float(x)
    except (TypeError, ValueError):
        return float("nan")
    return v


def why_excluded(r: dict) -> str:
    """Why a finished run is not in the fits: its flow state, or 'ordered' for a steady layered flow."""
    if r["status"] != "done":
        return r["status"]
    return "ordered" if r["state"] == "steady" and r["ordered"] is True else r["state"]


def collect(d: Path, g: dict, quiet=False) -> list:
    rows, seen = [], set()
    grid = {r.name: r for r in g["runs"]}
    names = [r.name for r in g["runs"]]
    runs_dir = d / "runs"
    if runs_dir.is_dir():  # results of runs outside the current grid (another scale, another host) are merged too
        names += sorted(p.name for p in runs_dir.iterdir() if p.is_dir() and p.name not in grid)
    for name in names:
        if name in seen:
            continue
        seen.add(name)
        rd = runs_dir / name
        st = run_status(rd)
        row = {k: "" for k in COLUMNS}
        row["name"], row["status"] = name, st
        r = grid.get(name)
        if r:
            row.update({"series": "+".join(r.series), "friction": r.friction, "mu_s": r.mu_s, "mu_r": r.mu_r,
                        "H_i_d": r.H, "theta_deg": r.theta, "lx_d": r.lx, "ly_d": r.ly, "measure_s": r.measure,
                        "max_transient_s": r.max_transient, "seed": r.seed, "polydispersity": r.poly})
        else:
            row["series"] = "extra"
        sf = rd / "summary.json"
        if sf.is_file():
            try:
                s = json.loads(sf.read_text())
                row.update({k: v for k, v in row_from_summary(s).items() if v is not None})
            except (ValueError, OSError) as e:
                row["note"] = f"summary.json unreadable ({e})"
        elif not r:
            continue
        a, th = measure_acceleration(rd / "timeseries.csv"), fnum(row["theta_deg"])
        if st == "done" and a is not None and math.isfinite(th) and th > 0:
            row["measure_accel_over_g_sin_theta"] = a / (G * math.sin(math.radians(th)))
        if st == "failed":
            row["state"] = "failed"
            row["note"] = " ".join((rd / FAILED).read_text(errors="replace").split())
        elif st == "done" and row["interrupted"] is False and row["state"] != "steady":
            row["note"] = "not steady: excluded from the fits"
        elif st == "done" and row["ordered"] is True:
            # a layered/crystalline flow is not the amorphous flow the mu(I) laws describe (docs/structure.md)
            row["note"] = "ordered (layered, crystal-like): excluded from the fits"
        elif st in ("checkpoint", "partial"):
            row["interrupted"] = True
            row["note"] = (row["note"] + "; " if row["note"] else "") + "interrupted: continue with sweep.py run (or the job list)"
        ok = (st == "done" and row["state"] == "steady" and row["interrupted"] is False and row["ordered"] is not True and
              all(math.isfinite(fnum(row[k])) for k in ("I_bulk", "mu_bulk", "phi_bulk")) and fnum(row["I_bulk"]) > 0)
        row["in_fits"] = ok
        rows.append(row)
    with open(d / "results.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for row in rows:
            w.writerow({k: ("" if v is None else v) for k, v in row.items()})
    # Steady ranges: per family (friction, mu_s) and H_i, the angles that gave steady flows.
    fam = {}
    for row in rows:
        if row["status"] not in ("done", "failed"):
            continue
        poly = fnum(row["polydispersity"])
        key = (row["friction"], fnum(row["mu_s"]), fnum(row["H_i_d"]), poly if math.isfinite(poly) else 0.0)
        ov = fnum(row["max_overlap_fraction"])  # a rerun at a raised overlap limit is marked: 32:steady(overlap 0.6)
        fam.setdefault(key, []).append((fnum(row["theta_deg"]), row["state"] + (f"(overlap {ov:g})" if ov > 0.3 else "")))
    with open(d / "steady_ranges.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["friction", "mu_s", "H_i_d", "polydispersity", "theta_steady_min", "theta_steady_max",
                    "states_by_theta"])
        ranges = []
        for key in sorted(fam):
            pts = sorted(fam[key])
            steady = [t for t, s in pts if s.split("(")[0] == "steady"]
            states = " ".join(f"{t:g}:{s}" for t, s in pts)
            lo, hi = (min(steady), max(steady)) if steady else ("", "")
            w.writerow([key[0], f"{key[1]:g}", f"{key[2]:g}", f"{key[3]:g}", lo, hi, states])
            ranges.append((key, lo, hi, states))
    if not quiet:
        counts = {}
        for row in rows:
            k = row["state"] if row["status"] in ("done", "failed") else row["status"]
            counts[k or row["status"]] = counts.get(k or row["status"], 0) + 1
        used = [r for r in rows if r["in_fits"]]
        print(f"collect: {d / 'results.csv'}: {len(rows)} runs ({', '.join(f'{k} {v}' for k, v in sorted(counts.items()))})")
        print(f"collect: the fits use the {len(used)} finished steady runs; excluded: "
              + (", ".join(f"{r['name']} ({why_excluded(r)})"
                           for r in rows if not r["in_fits"]) or "none"))
        for key, lo, hi, states in ranges:
            label = "frictionless" if key[0] == "frictionless" else f"frictional mu_s={key[1]:g}"
            if key[3] > 0:
                label += f", {100 * key[3]:g} % polydisperse"
            rng = f"steady for theta in [{lo:g}, {hi:g}] deg" if lo != "" else "no steady flow"
            print(f"collect: {label}, H_i = {key[2]:g} d: {rng} ({states})")
    return rows
