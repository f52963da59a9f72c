#!/usr/bin/python3
"""End-to-end test of sweep.py at --tiny scale (3 runs of ~15-30 s each on one core).

    test_sweep.py [--incline PATH] [--fit-tool PATH] [--work DIR] [--keep]

1. `run --stop-at-step`: every run is interrupted and leaves a checkpoint (exit 130);
2. `run`: each run continues from its checkpoint (log says so, summary.json has restarts = 1);
3. `run` again: nothing is recomputed (no summary.json rewritten);
4. `collect`: results.csv has the 3 runs, finished, with their state;
5. `figures`: every figure's PNG, PDF and CSV exist, fits.json too;
6. `joblist` in a second sweep dir: jobs.txt (one incline invocation per line) and the SLURM
   array script; with GNU parallel installed the job list is executed, collected (3 finished runs),
   executed again (nothing recomputed), and one line is run through slurm_array.sh as SLURM would.
Exit 0: pass; 1: failure; 77: skipped (incline or paper_sweep_fit not built).
"""
import argparse
import csv
import importlib.util
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
SWEEP = HERE / "sweep.py"
FIGURES = ["fig1b_mu_I", "fig1c_mu_minus_muc", "fig1d_phi_over_phic", "fig2a_dv_over_gammadot_d", "fig2b_dv2_profiles",
           "fig2c_Dz_vs_dv", "fig2d_tau_vs_I", "figS1_friction_series", "figS2_profiles", "figS3_msd_vacf"]
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        failures.append(what)
    return cond


def sweep(*a, expect=(0,)):
    cmd = ["/usr/bin/python3", str(SWEEP), *a]
    p = subprocess.run(cmd, capture_output=True, text=True)
    print(f"$ {' '.join(cmd[1:])}  -> {p.returncode}", flush=True)
    if p.returncode not in expect:
        print(p.stdout, p.stderr, sep="\n")
    return p


def summaries(d: Path):
    return {p.parent.name: p.stat().st_mtime_ns for p in (d / "runs").glob("*/summary.json")}


def read_results(d: Path):
    with open(d / "results.csv") as f:
        return list(csv.DictReader(f))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--incline", default=os.environ.get("RHEODEM_INCLINE", str(REPO / "build/examples/incline")))
    ap.add_argument("--fit-tool", default=os.environ.get("RHEODEM_SWEEP_FIT",
                                                          str(REPO / "build/examples/paper_sweep/paper_sweep_fit")))
    ap.add_argument("--work", help="work directory (default: a temporary one, removed at the end)")
    ap.add_argument("--keep", action="store_true", help="keep the work directory")
    ap.add_argument("-j", "--jobs", type=int, default=2)
    a = ap.parse_args()
    for exe in (a.incline, a.fit_tool):
        if not Path(exe).is_file():
            print(f"skipped: {exe} not built")
            return 77
    if importlib.util.find_spec("matplotlib") is None or importlib.util.find_spec("numpy") is None:
        print("skipped: /usr/bin/python3 has no matplotlib/numpy")
        return 77
    # Background priority: under setsid the process becomes SCHED_IDLE and its session's autogroup
    # nice 19; in the caller's session only SCHED_IDLE (the caller's autogroup is left alone).
    probe = ("import os, sys; sys.path.insert(0, %r); import background; background.yield_to_foreground(); "
             "ag = (open('/proc/self/autogroup').read().split() or ['-'])[-1] if os.path.exists('/proc/self/autogroup') else '-'; "
             "print(os.sched_getscheduler(0) == os.SCHED_IDLE, ag)" % str(SWEEP.parent))
    autogroup = Path("/proc/self/autogroup")
    mine = autogroup.read_text().split()[-1:] if autogroup.exists() else []
    if not mine:  # no autogroups, or the root group (empty file): nothing to check
        print("skipped the priority check: no autogroup here")
    else:
        led = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, start_new_session=True)
        inner = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
        if led.returncode != 0 or "True" not in led.stdout:  # SCHED_IDLE refused (a sandbox): not ours to test
            print(f"skipped the priority check: SCHED_IDLE not available ({led.stderr.strip()[-200:]})")
        else:
            check(led.stdout.split() == ["True", "19"], f"in a session of its own: SCHED_IDLE, autogroup nice 19 ({led.stdout!r})")
            check(inner.stdout.split() == ["True", mine[0]] and autogroup.read_text().split()[-1] == mine[0],
                  f"in the caller's session: SCHED_IDLE, its autogroup unchanged ({inner.stdout!r})")
            # a run the engine starts stays in the background driver's autogroup (nice 19), not one of its own
            with tempfile.TemporaryDirectory() as tmp:
                stand_in = Path(tmp) / "incline"
                stand_in.write_text("#!/bin/sh\ncat /proc/self/autogroup\n")
                stand_in.chmod(0o755)
                driver = ("import os, sys, time; from pathlib import Path; sys.path.insert(0, %r); import background, engines; "
                          "background.yield_to_foreground(); "
                          "R = type('R', (), {'incline_args': lambda self: []}); "
                          "e = engines.SubprocessEngine(Path(%r), 120.0); j = e.start(R(), Path(%r), 'missing', Path(%r))\n"
                          "rc = None\nwhile rc is None: time.sleep(0.05); rc = e.poll(j)\n"
                          "print(open('/proc/self/autogroup').read().strip())"
                          % (str(SWEEP.parent), str(stand_in), tmp, str(Path(tmp) / "run.log")))
                dr = subprocess.run([sys.executable, "-c", driver], capture_output=True, text=True, start_new_session=True)
                log = (Path(tmp) / "run.log").read_text() if (Path(tmp) / "run.log").is_file() else ""
                child = [ln.strip() for ln in log.splitlines() if ln.startswith("/autogroup")]
                check(dr.returncode == 0 and dr.stdout.strip().endswith("nice 19") and child == [dr.stdout.strip()],
                      f"a run started by the engine stays in the driver's autogroup at nice 19 ({child} against "
                      f"{dr.stdout.strip()!r}; {dr.stderr[-200:]!r})")
    # The grids: the polydisperse frictionless series is named apart and passes --polydispersity.
    spec = importlib.util.spec_from_file_location("sweep", SWEEP)
    sw = importlib.util.module_from_spec(spec)
    sys.modules["sweep"] = sw  # dataclasses look their module up
    spec.loader.exec_module(sw)
    for scale in ("quick", "full"):
        runs = sw.make_grid(scale)["runs"]
        poly = [r for r in runs if r.poly > 0 and r.friction == "frictionless"]
        mono_fl = [r for r in runs if r.friction == "frictionless" and r.poly == 0]
        check(len(poly) >= 5 and all(r.name.startswith("fl_p5_") and "--polydispersity" in r.incline_args() and
                                     r.incline_args()[r.incline_args().index("--polydispersity") + 1] == "0.05"
                                     for r in poly), f"{scale} grid: polydisperse frictionless series fl_p5_* with 5 %")
        check(mono_fl and all("--polydispersity" not in r.incline_args() for r in mono_fl) and
              not {r.name for r in poly} & {r.name for r in mono_fl}, f"{scale} grid: monodisperse runs kept apart")
    # The adaptive paper grid on synthetic states: the fills cover the arrest side every 1 deg and
    # the band every 2 deg, the second seeds go to the band's edges, and nothing is added while a
    # stage is unfinished.
    with tempfile.TemporaryDirectory() as tmp:
        rd = Path(tmp) / "runs"

        def finish(theta, state, I=0.1):
            n = sw.Run(friction="frictional", mu_s=0.5, mu_r=0.01, H=10, theta=theta, **sw.paper_grid.GEOMETRY).name
            (rd / n).mkdir(parents=True, exist_ok=True)
            (rd / n / "summary.json").write_text(json.dumps({"protocol": {"interrupted": False, "state": state},
                                                             "results": {"I_bulk": I}}))

        def h10_angles():
            rs = [r for r in sw.make_grid("full", Path(tmp))["runs"] if r.H == 10 and r.friction == "frictional"]
            return sorted(r.theta for r in rs if r.seed == 1), sorted(r.theta for r in rs if r.seed == 2)

        check(h10_angles() == ([20, 24, 28, 32, 36, 40], []), "paper grid: stage 1 alone while it runs")
        for th, st in ((20, "arrested"), (24, "steady"), (28, "steady"), (32, "steady"), (36, "accelerating")):
            finish(th, st)
        check(h10_angles() == ([20, 24, 28, 32, 36, 40], []), "paper grid: no fill while a coarse run is unfinished")
        finish(40, "accelerating")
        fills = [21, 22, 23, 25, 26, 27, 30, 34]
        check(h10_angles() == (sorted([20, 24, 28, 32, 36, 40] + fills), []),
              f"paper grid: fills every 1 deg above the last arrested angle, every 2 deg in the band ({h10_angles()})")
        for th in fills:
            finish(th, "arrested" if th <= 22 else "steady")
        check(h10_angles()[1] == [23, 24, 34], f"paper grid: second seeds at the band's edges ({h10_angles()[1]})")
        finish(26, "steady", I=0.08)  # a point of the low-I fits gets its second seed too
        check(h10_angles()[1] == [23, 24, 26, 34], f"paper grid: a second seed at every I < 0.1 ({h10_angles()[1]})")
        check(any(r.name == "fr_mus0.5_mur0.01_H10_th23_s2" and "--seed" in r.incline_args() and
                  r.incline_args()[r.incline_args().index("--seed") + 1] == "2" and
                  r.incline_args()[r.incline_args().index("--blocks") + 1] == "8"
                  for r in sw.make_grid("full", Path(tmp))["runs"]), "paper grid: a second seed is named _s2, 8 blocks")

    # A main-series run stopped by the overlap limit is run again with the raised limit (one stopped
    # otherwise is not); the polydisperse mu_s series is named and run apart from the monodisperse one.
    with tempfile.TemporaryDirectory() as tmp:
        rd = Path(tmp) / "runs"

        def put(theta, state=None, failed=None):
            n = sw.Run(friction="frictional", mu_s=0.5, mu_r=0.01, H=10, theta=theta, **sw.paper_grid.GEOMETRY).name
            (rd / n).mkdir(parents=True, exist_ok=True)
            if failed:
                (rd / n / "sweep_failed.txt").write_text(f"exit 3\nincline: run stopped: {failed}\n")
            else:
                (rd / n / "summary.json").write_text(json.dumps({"protocol": {"interrupted": False, "state": state},
                                                                 "results": {"I_bulk": 0.2}}))
        for th in (20, 21, 22):
            put(th, "arrested")
        for th in (23, 24, 25, 26, 27, 28, 30, 32, 34):
            put(th, "steady")
        put(36, failed="overlap of grains 1 and 2 reached 30.1 % of the smaller radius at step 9 (t = 1 s), above the limit of 30 %: ...")
        put(40, failed="grain 7 has a non-finite position at step 9 (t = 1 s): ...")
        probes = [r for r in sw.make_grid("full", Path(tmp))["runs"] if r.H == 10 and r.options]
        args = probes[0].incline_args() if probes else []
        check([r.theta for r in probes] == [36] and args[args.index("--max-overlap") + 1] == "0.6" and
              probes[0].name != sw.Run(friction="frictional", mu_s=0.5, mu_r=0.01, H=10, theta=36, **sw.paper_grid.GEOMETRY).name,
              f"paper grid: the overlap-stopped run alone is run again with --max-overlap 0.6 ({[r.name for r in probes]})")
        # a steady rerun at the band's top: its second seed, at the same limit, joins the seeds already there
        seeds_before = {r.name for r in sw.make_grid("full", Path(tmp))["runs"] if r.H == 10 and r.seed == 2}
        pn = probes[0].name
        (rd / pn).mkdir(parents=True, exist_ok=True)
        (rd / pn / "summary.json").write_text(json.dumps({"protocol": {"interrupted": False, "state": "steady"},
                                                          "results": {"I_bulk": 0.6}}))
        after = [r for r in sw.make_grid("full", Path(tmp))["runs"] if r.H == 10 and r.seed == 2]
        new = [r for r in after if r.name not in seeds_before]
        check(seeds_before <= {r.name for r in after} and [(r.theta, r.options) for r in new] == [(36, {"max_overlap": 0.6})],
              f"paper grid: a steady rerun gets its second seed at its limit, no seed is dropped ({[r.name for r in new]})")
        ser = [r for r in sw.make_grid("full", Path(tmp))["runs"] if "mu_s" in r.series and r.mu_s == 0.3]
        poly, mono = [r for r in ser if r.poly > 0], [r for r in ser if r.poly == 0]
        check(poly and mono and all(r.name.startswith("fr_p5_mus0.3_") and "--polydispersity" in r.incline_args() for r in poly)
              and not {r.name for r in poly} & {r.name for r in mono},
              f"paper grid: the polydisperse mu_s = 0.3 series fr_p5_* beside the monodisperse one ({[r.name for r in poly][:2]})")

    # The run order: first seeds before second ones, the main series first, cheapest first within each
    runs = [sw.Run(friction="frictional", mu_s=0.5, mu_r=0.01, H=H, theta=24, seed=sd, series=["main"], **sw.paper_grid.GEOMETRY)
            for H, sd in ((60, 1), (10, 2), (20, 1), (10, 1))]
    runs.append(sw.Run(friction="frictional", mu_s=0.3, mu_r=0.01, H=20, theta=24, series=["mu_s"], **sw.paper_grid.GEOMETRY))
    got = [(r.H, r.seed, r.mu_s) for r, _ in sorted([(r, None) for r in runs], key=sw.queue_order)]
    check(got == [(10, 1, 0.5), (20, 1, 0.5), (60, 1, 0.5), (20, 1, 0.3), (10, 2, 0.5)],
          f"run order: first seeds, the main series first, by cost, then second seeds ({got})")

    # The ETA: the cost left times the finished runs' wall time per estimated CPU second, over the workers
    import progress
    pr = progress.Progress(10, 0, 1000.0, progress.measured_cost([(300.0, 100.0), (None, 50.0), (100.0, 100.0)]))
    check(abs(pr.eta(1000.0, 2) - 1000.0) < 1e-9, f"ETA from the finished runs' measured cost ({pr.eta(1000.0, 2)} s)")
    pr.measured(600.0, 100.0)  # a run this invocation finished: 1000 s of wall per 300 s of estimate now
    check(abs(pr.eta(300.0, 2) - 500.0) < 1e-9 and abs(progress.Progress(1, 0, 10.0).eta(10.0, 2) - 5.0) < 1e-9,
          "ETA follows the runs that finish; without any, the cost model over the workers")

    # The coarser fill of the thick layers and the friction series: every 2 deg on the arrest side,
    # every 4 deg over the rest of the band (nothing new on a 4 deg scan), 2 deg above the band.
    st = {16: "arrested", 20: "steady", 24: "steady", 28: "steady", 32: "accelerating"}
    got = sw.paper_grid.fill_angles([16, 20, 24, 28, 32], st, sw.paper_grid.COARSER)
    check(got == [18, 22, 30], f"paper grid: coarser fill steps ({got})")
    # the friction series' 6 deg scan: the band's 4 deg steps fall between its coarse angles
    st6 = {16: "arrested", 22: "steady", 28: "steady", 34: "steady", 40: "accelerating"}
    got = sw.paper_grid.fill_angles([16, 22, 28, 34, 40], st6, sw.paper_grid.COARSER)
    check(got == [18, 20, 24, 26, 30, 36], f"paper grid: coarser fill on a 6 deg scan ({got})")
    check(sw.paper_grid.fill_angles([16, 20, 24, 28, 32], st) == [17, 18, 19, 21, 22, 23, 26, 30],
          "paper grid: fine fill steps by default")

    # A flow never steady: steady_since_s null in a summary, -1 in one before schema_version; both
    # read as no value, a real time as itself.
    sys.path.insert(0, str(Path(SWEEP).parent))
    import continuation_study
    for old, want in ((-1, None), (None, None), (3.5, 3.5)):
        pr = {"steady_since_s": old, "tilt_end_s": 0.5}
        check(sw.row_from_summary({"protocol": pr})["steady_since_s"] == want and
              continuation_study.transient_s({"protocol": pr}) == (None if want is None else want - 0.5),
              f"steady_since_s {old!r} reads as {want!r}")
    work = Path(a.work) if a.work else Path(tempfile.mkdtemp(prefix="rheodem_sweep_test_"))
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    tools = ["--incline", a.incline, "--fit-tool", a.fit_tool, "-j", str(a.jobs)]
    d = work / "sweep"
    try:
        p = sweep("plan", "--tiny", "--dir", str(d), *tools)
        check(p.returncode == 0 and p.stdout.count(" missing") == 3, "plan lists the 3 tiny runs")

        # 0. runs that end in a simulation fault: exit 3 (all ended), recorded as failed results
        fake = work / "faulting_incline.sh"
        fake.write_text("#!/bin/sh\necho 'incline: run stopped: overlap of grains 1 and 2 reached 31 % "
                        "of the smaller radius' >&2\nexit 3\n")
        fake.chmod(0o755)
        df = work / "sweep_faults"
        kf = work / "kept_faults"
        p = sweep("run", "--tiny", "--dir", str(df), "--incline", str(fake), "--fit-tool", a.fit_tool,
                  "--keep", str(kf), expect=(3,))
        check(p.returncode == 3, f"run whose runs all end in a fault: exit 3 (got {p.returncode})")
        kept_failed = sorted(f.parent.name for f in kf.glob("runs/*/sweep_failed.txt"))
        check(len(kept_failed) == 3, f"run --keep keeps the failed runs' messages ({kept_failed})")
        p = sweep("run", "--tiny", "--dir", str(work / "sweep_faults_fresh"), "--incline", str(fake), "--fit-tool",
                  a.fit_tool, "--keep", str(kf), expect=(0, 3))
        check(not (work / "sweep_faults_fresh" / "logs").is_dir() or not any((work / "sweep_faults_fresh" / "logs").iterdir()),
              "a fresh sweep directory with the same --keep takes the kept faults as failed and reruns none")
        sweep("collect", "--dir", str(df))
        rows = read_results(df)
        check(len(rows) == 3 and all(r["status"] == "failed" and "overlap" in r["note"] for r in rows),
              "collect reports the faulted runs as failed, with the reason")
        # the same through the job list, with a checkpoint left from before the fault and the
        # lines incline writes after its fault message: the line records the failure (a rerun
        # would repeat the fault bit for bit)
        fake2 = work / "faulting_incline_with_outputs.sh"
        fake2.write_text("#!/bin/sh\necho 'incline: run stopped: overlap of grains 1 and 2 reached 31 %' >&2\n"
                         "echo 'the last good checkpoint is kept: x/checkpoint.ckpt' >&2\n"
                         "echo 'partial outputs up to the fault written (summary.json: protocol.fault)' >&2\nexit 3\n")
        fake2.chmod(0o755)
        dj = work / "joblist_faults"
        sweep("joblist", "--tiny", "--dir", str(dj), "--incline", str(fake2), "--fit-tool", a.fit_tool)
        first = (dj / "jobs.txt").read_text().splitlines()[0]
        name = first.split(";", 1)[0][2:]
        (dj / "runs" / name).mkdir(parents=True, exist_ok=True)
        (dj / "runs" / name / "checkpoint.ckpt").write_text("a checkpoint")
        q = subprocess.run(["bash", "-c", first], capture_output=True, text=True)
        failed = dj / "runs" / name / "sweep_failed.txt"
        check(q.returncode == 3 and failed.is_file() and "overlap" in failed.read_text(),
              "a job line whose run faults (exit 3) records it failed, even with a checkpoint there")

        # 1. interrupted runs leave checkpoints
        p = sweep("run", "--tiny", "--dir", str(d), *tools, "--stop-at-step", "120000", expect=(130,))
        check(p.returncode == 130, "run --stop-at-step: exit 130 (interrupted)")
        ck = sorted((d / "runs").glob("*/checkpoint.ckpt"))
        check(len(ck) == 3, f"3 checkpoints after the interruption ({len(ck)})")
        check("[sweep]" in p.stderr and "ETA" in p.stderr, "progress line with ETA on stderr")
        sweep("collect", "--dir", str(d))
        rows = read_results(d)
        check(len(rows) == 3 and all(r["status"] == "checkpoint" and r["interrupted"] == "True" for r in rows),
              "collect marks the interrupted runs (status checkpoint, interrupted True)")

        # 2. continue from the checkpoints, keeping each finished run's small outputs
        keep = work / "kept"
        p = sweep("run", "--dir", str(d), *tools, "--keep", str(keep))
        check(p.returncode == 0, "run continues the 3 runs")
        kept = sorted(f.name for f in (keep / "runs").glob("*/*")) if (keep / "runs").is_dir() else []
        check((keep / "sweep.json").is_file() and kept.count("summary.json") == 3 and kept.count("profiles.csv") == 3
              and not any(f.endswith((".ckpt", ".lammpstrj", ".vtu")) for f in kept),
              f"run --keep copies the small outputs of the 3 finished runs, no dumps or checkpoints ({kept})")
        check("3 to run (3 from a checkpoint)" in p.stderr, "the runs restart from their checkpoints")
        logs = [f.read_text() for f in sorted((d / "logs").glob("*.log"))]
        check(len(logs) == 3 and all("restart from checkpoint" in t and "--restart" in t for t in logs),
              "each log shows the restart with incline --restart")
        check(not list((d / "runs").glob("*/checkpoint.ckpt")), "finished runs removed their checkpoints")
        first = summaries(d)
        check(len(first) == 3, "3 summary.json files")

        # 3. nothing recomputed
        p = sweep("run", "--dir", str(d), *tools)
        check(p.returncode == 0 and "3 already finished, 0 to run" in p.stderr, "a second run recomputes nothing")
        check(summaries(d) == first, "no summary.json rewritten")

        # 3b. a fresh sweep directory (a new machine) with the kept outputs: nothing recomputed
        d_new = work / "sweep_new"
        p = sweep("run", "--tiny", "--dir", str(d_new), *tools, "--keep", str(keep))
        check(p.returncode == 0 and "3 already finished, 0 to run" in p.stderr,
              f"run --keep on a fresh directory takes the kept runs as finished ({p.stderr.strip()[-200:]})")

        # 4. collect
        p = sweep("collect", "--dir", str(d))
        rows = read_results(d)
        check(len(rows) == 3 and {r["name"] for r in rows} == set(first), "results.csv has one row per run")
        check(all(r["status"] == "done" and r["interrupted"] == "False" and r["state"] for r in rows),
              "results.csv: finished runs with their state")
        check(all(r["restarts"] == "1" for r in rows), "the restarted runs report 1 restart")
        check(all(r["in_fits"] == str(r["state"] == "steady") for r in rows), "only steady runs are used in fits")
        check("excluded" in p.stdout, "collect says which runs are excluded from the fits")
        check((d / "steady_ranges.csv").is_file(), "steady_ranges.csv written")

        # 5. figures
        p = sweep("figures", "--dir", str(d), *tools)
        check(p.returncode == 0, "figures runs")
        for f in FIGURES:
            png, pdf, c = (d / "figures" / f"{f}.{ext}" for ext in ("png", "pdf", "csv"))
            check(png.is_file() and png.stat().st_size > 1000 and pdf.is_file() and pdf.read_bytes().startswith(b"%PDF")
                  and c.is_file(), f"figure {f}.png, .pdf and .csv")
        check((d / "figures" / "fits.json").is_file(), "fits.json written")

        # 5b. a steady but ordered (layered) run is kept out of the fits and named as ordered
        victim = sorted(first)[0]
        sf = d / "runs" / victim / "summary.json"
        s = json.loads(sf.read_text())
        s["protocol"]["state"] = "steady"
        s.setdefault("structure", {})["ordered"] = True
        sf.write_text(json.dumps(s))
        p = sweep("collect", "--dir", str(d))
        row = {r["name"]: r for r in read_results(d)}.get(victim, {})
        check(row.get("ordered") == "True" and row.get("in_fits") == "False" and "ordered" in row.get("note", ""),
              "an ordered steady run is excluded from the fits, with the reason in its note")
        check(f"{victim} (ordered)" in p.stdout, "collect names the ordered run as excluded")

        # 5c. SIGTERM to the driver: the running runs write their checkpoints, the queued ones
        # are not started, and the driver exits with 130
        ds = work / "sweep_sigterm"
        drv = subprocess.Popen(["/usr/bin/python3", str(SWEEP), "run", "--tiny", "--dir", str(ds), *tools[:4], "-j", "1"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.time() + 60
        while time.time() < deadline and not list((ds / "logs").glob("*.log")):
            time.sleep(0.2)
        time.sleep(2.0)  # the first run is under way
        drv.send_signal(signal.SIGTERM)
        try:
            out, err = drv.communicate(timeout=60)
            rc = drv.returncode
        except subprocess.TimeoutExpired:
            drv.kill()
            out, err = drv.communicate()
            rc = "hung"
        ck = sorted(p.parent.name for p in (ds / "runs").glob("*/checkpoint.ckpt"))
        check(rc == 130 and len(ck) == 1 and "stopped" in err,
              f"SIGTERM to run: exit 130, the running run checkpointed, the queue left ({rc}, {ck}, {err.strip()[-160:]})")

        # 6. job list
        d2 = work / "joblist"
        p = sweep("joblist", "--tiny", "--dir", str(d2), *tools)
        jobs = (d2 / "jobs.txt").read_text().splitlines() if (d2 / "jobs.txt").is_file() else []
        check(len(jobs) == 3 and all(a.incline in j and f"--out {d2}/runs/" in j for j in jobs),
              "jobs.txt: 3 lines, each an incline invocation with --out under the sweep dir")
        slurm = (d2 / "slurm_array.sh").read_text() if (d2 / "slurm_array.sh").is_file() else ""
        check("#SBATCH --array=1-3" in slurm and "SLURM_ARRAY_TASK_ID" in slurm, "SLURM array script")
        check("parallel" in p.stdout and "--sshlogin" in p.stdout, "joblist prints the GNU parallel command lines")
        # append-only: a list written again keeps every run at its number, with its line as now
        # written, makes a run no longer in the grid a no-op and appends new runs (here a grid
        # that lost a run and gained two, by editing the list: an adaptive grid's stages do so)
        names = [ln.split(";", 1)[0][2:] for ln in jobs]
        check(all(ln.startswith(f": {n}; ") for n, ln in zip(names, jobs)) and len(set(names)) == 3,
              "each job line starts with its run's name")
        (d2 / "jobs.txt").write_text(f": gone_run; echo gone\n: {names[1]}; echo an older line\n")
        sweep("joblist", "--tiny", "--dir", str(d2), *tools)
        again = (d2 / "jobs.txt").read_text().splitlines()
        check(len(again) == 4 and again[0].startswith(": gone_run; true") and again[1] == jobs[1] and
              sorted(again[2:]) == sorted([jobs[0], jobs[2]]) and "#SBATCH --array=1-4" in
              (d2 / "slurm_array.sh").read_text(),
              "joblist again: a kept run keeps its number with its current line, a dropped run is a no-op, "
              "new runs are appended")
        (d2 / "jobs.txt").write_text(f": {names[2]}; true  # {names[2]} is no longer in the list\n")
        sweep("joblist", "--tiny", "--dir", str(d2), *tools)
        again = (d2 / "jobs.txt").read_text().splitlines()
        check(len(again) == 3 and again[0] == jobs[2], "a run back in the grid gets its line back at its number")
        (d2 / "jobs.txt").write_text("echo a line without a name\n")
        sweep("joblist", "--tiny", "--dir", str(d2), *tools)
        jobs = (d2 / "jobs.txt").read_text().splitlines()
        check(len(jobs) == 3, "a list with unnamed lines is numbered anew")
        par = shutil.which("parallel")
        if not par:
            print("note: GNU parallel not installed (apt-get install parallel): job list not executed")
        else:
            q = subprocess.run([par, "--jobs", str(a.jobs), "--joblog", str(d2 / "parallel.joblog")],
                               stdin=open(d2 / "jobs.txt"), capture_output=True, text=True)
            check(q.returncode == 0, f"GNU parallel executes the job list (exit {q.returncode})")
            sweep("collect", "--dir", str(d2))
            rows = read_results(d2)
            check(len(rows) == 3 and all(r["status"] == "done" for r in rows), "collect merges the 3 job-list runs")
            before = summaries(d2)
            q = subprocess.run([par, "--jobs", str(a.jobs)], stdin=open(d2 / "jobs.txt"), capture_output=True, text=True)
            check(q.returncode == 0 and summaries(d2) == before, "the job list run again recomputes nothing")
            env = dict(os.environ, SLURM_ARRAY_TASK_ID="2")
            q = subprocess.run(["bash", str(d2 / "slurm_array.sh")], env=env, capture_output=True, text=True)
            check(q.returncode == 0 and summaries(d2) == before, "slurm_array.sh runs its line (a finished run: no-op)")
            p = sweep("run", "--dir", str(d2), *tools)
            check("3 already finished, 0 to run" in p.stderr, "sweep.py run sees the job-list runs as finished")

        # 7. a grid of one's own: any incline flag per run, passed on; bad keys and values refused
        d3 = work / "usergrid"
        grid = work / "my_grid.json"
        small = {"friction": "frictional", "H": 6, "theta": 24, "lx": 6, "ly": 6, "measure": 0.1, "max_transient": 0.3,
                 "tilt_duration": 0.1}
        grid.write_text(json.dumps({"description": "two runs of one's own",
                                    "runs": [small, dict(small, restitution=0.6, contact="consistent")]}))
        p = sweep("run", "--grid", str(grid), "--dir", str(d3), *tools)
        names = sorted(x.name for x in (d3 / "runs").iterdir()) if (d3 / "runs").is_dir() else []
        check(p.returncode == 0 and len(names) == 2, "a user grid's two runs are run")
        other = [n for n in names if "_o" in n]
        js = json.loads((d3 / "runs" / other[0] / "summary.json").read_text()) if other else {}
        check(js.get("parameters", {}).get("contact") == "consistent" and js["parameters"].get("restitution") == 0.6,
              "the grid's extra flags reach the program (its summary: contact consistent, restitution 0.6)")
        p = sweep("plan", "--dir", str(d3), *tools)
        check(p.returncode == 0 and p.stdout.count(" done") == 2, "the stored user grid is planned again without --grid")
        for bad, why in (({"bogus": 1}, "bogus"), ({"out": "x"}, "out"), ({"restitution": 2}, "--restitution")):
            grid.write_text(json.dumps({"runs": [dict(small, **bad)]}))
            p = sweep("plan", "--grid", str(grid), "--dir", str(work / "refused"), *tools, expect=(2,))
            check(p.returncode == 2 and why in p.stderr and not (work / "refused").exists(),
                  f"a user grid with {bad} is refused, naming {why}, before anything is written")
    finally:
        if not a.keep and not a.work:
            shutil.rmtree(work, ignore_errors=True)
    print(f"{len(failures)} failures" + (": " + "; ".join(failures) if failures else ""))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
