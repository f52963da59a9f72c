#!/usr/bin/python3
"""The time-step study (docs/timestep.md): incline runs at dt = 5, 10 and 15 % of the Rayleigh
time, H_i = 20 d on a 20 d x 20 d base, frictional grains at 24 deg and frictionless grains at
16 deg, seed 1 first, then seeds 2 and 3. One run at a time.

Resumable: a finished run (summary.json without a checkpoint, in --out or already copied to
--docs, so that a fresh clone continues from what is committed) is skipped, an interrupted one
continues from DIR/checkpoint.ckpt. A monodisperse frictionless run that orders
(structure.ordered) switches the frictionless family to --polydispersity 0.05 for the runs
still to do. Each finished run's small outputs are copied to --docs/<name>/.

usage: dt_study.py --incline build/examples/incline [--out out/dt_study] [--docs docs/reproduction/dt_study]
                   [--seeds 1 2 3] [--dry-run]
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from background import yield_to_foreground  # noqa: E402

SMALL_OUTPUTS = ["summary.json", "profiles.csv", "slabs_microscopic.csv", "timeseries.csv"]
FRACTIONS = [0.05, 0.10, 0.15]  # of the Rayleigh time
COMMON = ["--H", "20", "--lx", "20", "--ly", "20", "--measure", "2", "--blocks", "8", "--max-transient", "10",
          "--no-plots", "--quiet", "--threads", "1", "--checkpoint-every", "120"]


def rayleigh_time(polydispersity=0.0, d=1e-3, e=1e6, nu=0.3, rho=2500.0):
    """As the incline computes it for its default grains: rheodem::rayleigh_time of the smallest
    grain, radius (1 - polydispersity) d / 2 for a uniform spread (setup::time_step_limit)."""
    g = e / (2 * (1 + nu))
    return math.pi * 0.5 * d * (1 - polydispersity) * math.sqrt(rho / g) / (0.1631 * nu + 0.8766)


def dt_args(fraction, polydispersity=0.0):
    """The --dt flag for a fraction of the Rayleigh time. Every study passes it, the 5 % runs
    included, so that its runs do not depend on the program's default."""
    return ["--dt", "%.6e" % (fraction * rayleigh_time(polydispersity))]


def log(msg):
    print(time.strftime("%Y-%m-%d %H:%M:%S ") + msg, flush=True)


def sampled_interval_ok(js):
    """Whether the run's MSD and correlation lags are in the interval it sampled at: --corr-every
    in whole steps of dt. Summaries of older binaries give the requested interval instead (their
    D_z and tau are off by the rounding, up to 1.4 %): such runs are done again."""
    p, m = js["parameters"], js.get("microscopic", {})
    requested, dt, got = p.get("corr_every_s"), p.get("dt_s"), m.get("sample_every_s")
    if not all(isinstance(v, (int, float)) for v in (requested, dt, got)):
        return False
    return abs(got - max(1, math.floor(requested / dt + 0.5)) * dt) <= 1e-9 * got


def finished(run_dir, any_binary=False):
    """The summary of a finished run in run_dir, or None; any_binary: also one whose correlation
    lags are in the requested interval (its structure and bulk values are valid)."""
    s = os.path.join(run_dir, "summary.json")
    if not os.path.exists(s) or os.path.exists(os.path.join(run_dir, "checkpoint.ckpt")):
        return None
    with open(s) as f:
        js = json.load(f)
    if js["protocol"]["interrupted"] or not (any_binary or sampled_interval_ok(js)):
        return None
    return js


def family_runs(family, seed, polydisperse):
    """(name, arguments) of one family's runs for one seed."""
    runs = []
    pd = 0.05 if family == "frictionless" and polydisperse else 0.0
    for f in FRACTIONS:
        pct = int(round(100 * f))
        dt = dt_args(f, pd)
        if family == "frictional":
            name, args = "fric_t24_dt%02d_s%d" % (pct, seed), ["--theta", "24"]
        elif polydisperse:
            name, args = "fless_pd05_t16_dt%02d_s%d" % (pct, seed), ["--theta", "16", "--friction", "frictionless",
                                                                     "--polydispersity", "0.05"]
        else:
            name, args = "fless_t16_dt%02d_s%d" % (pct, seed), ["--theta", "16", "--friction", "frictionless"]
        runs.append((name, args + dt + ["--seed", str(seed)]))
    return runs


def frictionless_ordered(out, docs):
    """Whether a finished monodisperse frictionless run has ordered."""
    for top in (out, docs):
        if not top or not os.path.isdir(top):
            continue
        for name in sorted(os.listdir(top)):
            if name.startswith("fless_t16_"):
                js = finished(os.path.join(top, name), any_binary=True)
                if js and js["structure"]["ordered"]:
                    return True
    return False


def begin_study(label, incline, out):
    """What every study does first: check the program, make OUT, and drop to idle priority."""
    if not incline or not os.access(incline, os.X_OK):
        sys.exit("%s: --incline %s is not an executable" % (label, incline))
    os.makedirs(out, exist_ok=True)
    log("%s at low priority: %s" % (label, ", ".join(yield_to_foreground()) or "not available"))


def run_one(incline, out, docs, name, args, dry_run):
    run_dir = os.path.join(out, name)
    if finished(run_dir):
        log("%s: finished, skipped" % name)
        copy_small(run_dir, docs, name)
        return
    if docs and finished(os.path.join(docs, name)):
        log("%s: finished (its outputs are in %s), skipped" % (name, docs))
        return
    if os.path.exists(os.path.join(run_dir, "FAILED")):
        log("%s: failed before (see %s/FAILED), skipped" % (name, run_dir))
        return
    ckpt = os.path.join(run_dir, "checkpoint.ckpt")
    if os.path.exists(ckpt):
        cmd = [incline, "--restart", ckpt, "--quiet", "--no-plots", "--threads", "1", "--checkpoint-every", "120"]
    else:
        cmd = [incline] + COMMON + args + ["--out", run_dir, "--overwrite"]
    log("%s: %s" % (name, " ".join(cmd)))
    if dry_run:
        return
    t0 = time.time()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    log("%s: exit %d after %.0f s\n%s" % (name, p.returncode, time.time() - t0, p.stdout.strip()))
    if p.returncode == 130:  # interrupted (SIGINT/SIGTERM): its checkpoint is kept; stop the study
        sys.exit("%s: interrupted; run dt_study.py again to continue from its checkpoint" % name)
    if p.returncode != 0:
        os.makedirs(run_dir, exist_ok=True)
        with open(os.path.join(run_dir, "FAILED"), "w") as f:
            f.write("exit %d\n%s\n" % (p.returncode, p.stdout))
        return
    copy_small(run_dir, docs, name)


def copy_small(run_dir, docs, name):
    if not docs:
        return
    dest = os.path.join(docs, name)
    os.makedirs(dest, exist_ok=True)
    for f in SMALL_OUTPUTS:
        src = os.path.join(run_dir, f)
        if os.path.exists(src):
            shutil.copyfile(src, os.path.join(dest, f))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--incline", required=True)
    ap.add_argument("--out", default="out/dt_study")
    ap.add_argument("--docs", default="docs/reproduction/dt_study")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--dry-run", action="store_true")
    a = ap.parse_args()
    begin_study("dt study", a.incline, a.out)
    log("dt study: T_R = %.6g s, dt = %s s" % (rayleigh_time(), ", ".join("%.4g" % (f * rayleigh_time()) for f in FRACTIONS)))
    for seed in a.seeds:
        for name, args in family_runs("frictional", seed, False):
            run_one(a.incline, a.out, a.docs, name, args, a.dry_run)
        # monodisperse until one of them orders; then the whole family, 5 % included, polydisperse
        for name, args in family_runs("frictionless", seed, False):
            if frictionless_ordered(a.out, a.docs):
                break
            run_one(a.incline, a.out, a.docs, name, args, a.dry_run)
        if frictionless_ordered(a.out, a.docs):
            for name, args in family_runs("frictionless", seed, True):
                run_one(a.incline, a.out, a.docs, name, args, a.dry_run)
    log("dt study: all runs done")


if __name__ == "__main__":
    main()
