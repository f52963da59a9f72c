#!/usr/bin/python3
"""Parameter sweep of Dumont et al. (the mu(I) study) with examples/incline, and its figures.

    sweep.py plan     [--quick|--full|--tiny] [--dir DIR]      print the grid and its estimated cost
    sweep.py run      [--quick|--full|--tiny] [--dir DIR] [-j N] run the missing runs, N at a time
    sweep.py joblist  [--quick|--full|--tiny] [--dir DIR]      jobs.txt + SLURM array script + GNU parallel lines
    (--grid FILE instead of a scale: a grid of one's own, any incline flag per run: user_grid.py)
    sweep.py collect  [--dir DIR]                               merge the summaries into DIR/results.csv
    sweep.py figures  [--dir DIR]                               Fig. 1b-d, 2a-d, S1-S3 (PNG + CSV) in DIR/figures

Every run is one `incline` invocation writing DIR/runs/NAME/ (summary.json, profiles.csv, msd.csv,
vacf.csv, ...). A run whose summary.json says "interrupted": false is finished and never recomputed;
one with DIR/runs/NAME/checkpoint.ckpt continues from it (`incline --restart`); anything else starts
afresh. See docs/sweep.md. Python standard library, plus numpy and matplotlib for `figures`.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import os
import shlex
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from background import yield_to_foreground  # noqa: E402
import user_grid  # noqa: E402

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]

# ---------------------------------------------------------------------------------------------
# Cost model (measured, see docs/sweep.md): a frictional run costs about 1 / RATE CPU seconds per
# mobile-grain time step, on one core; dt = 1.368e-5 s (10 % of T_R, the default) for the paper's grains. Used for `plan` and
# for the ETA before the first run of a session finishes.
DT_S = 1.368314896e-5
# The rates were measured at dt = 5 % of T_R; at the default 10 % a step rebuilds the neighbour list
# about twice as often and the rate is 0.90 of that (docs/sweep.md), applied to both families.
RATE_AT_10_PERCENT = 0.90
RATE_FRICTIONAL = 14.0e6 * RATE_AT_10_PERCENT   # mobile particle-steps per CPU second (10 d x 10 d quick sweep, median, 2 runs on 2 cores)
RATE_FRICTIONLESS = 16.5e6 * RATE_AT_10_PERCENT  # no tangential history, no rolling resistance (same sweep, median)
SETTLE_S = {"frictional": 0.15, "frictionless": 0.7}  # settling under gravity before the tilt (measured)
TRANSIENT_S = {"frictional": 5.0, "frictionless": 3.2}  # tilt end -> measurement start, steady flows (measured)


@dataclass
class Run:
    friction: str          # frictional | frictionless
    mu_s: float
    mu_r: float
    H: float               # H_i, d
    theta: float           # deg
    lx: float
    ly: float
    measure: float
    max_transient: float
    tilt_duration: float = 0.3
    seed: int = 1
    series: list = field(default_factory=list)  # main | frictionless | frictionless_poly | mu_s
    poly: float = 0.0      # polydispersity (relative half-width of the uniform diameter spread)
    options: dict = field(default_factory=dict)  # further incline flags, by keyword (a user grid: user_grid.py)

    @property
    def name(self) -> str:
        if self.friction == "frictionless":
            p = f"_p{100 * self.poly:g}" if self.poly > 0 else ""
            return f"fl{p}_H{self.H:g}_th{self.theta:g}{user_grid.options_tag(self.options)}"
        return f"fr_mus{self.mu_s:g}_mur{self.mu_r:g}_H{self.H:g}_th{self.theta:g}{user_grid.options_tag(self.options)}"

    def incline_args(self) -> list:
        a = ["--theta", f"{self.theta:g}", "--H", f"{self.H:g}", "--lx", f"{self.lx:g}", "--ly", f"{self.ly:g}",
             "--friction", self.friction]
        if self.friction == "frictional":
            a += ["--mu-s", f"{self.mu_s:g}", "--mu-r", f"{self.mu_r:g}"]
        a += ["--measure", f"{self.measure:g}", "--max-transient", f"{self.max_transient:g}",
              "--tilt-duration", f"{self.tilt_duration:g}", "--seed", str(self.seed)]
        if self.poly > 0:
            a += ["--polydispersity", f"{self.poly:g}"]
        return a + user_grid.option_args(self.options)

    def mobile_grains(self) -> float:
        return 0.6 * self.lx * self.ly * self.H / (math.pi / 6)

    def est_cpu_s(self) -> float:
        t = (SETTLE_S[self.friction] + self.tilt_duration + min(self.max_transient, TRANSIENT_S[self.friction]) +
             self.measure)
        rate = RATE_FRICTIONLESS if self.friction == "frictionless" else RATE_FRICTIONAL
        return self.mobile_grains() * t / DT_S / rate

    def to_json(self) -> dict:
        return {k: getattr(self, k) for k in ("friction", "mu_s", "mu_r", "H", "theta", "lx", "ly", "measure",
                                               "max_transient", "tilt_duration", "seed", "series", "poly", "options")}


def frange(lo, hi, step):
    out, k = [], 0
    while lo + k * step <= hi + 1e-9:
        out.append(round(lo + k * step, 6))
        k += 1
    return out


# ---------------------------------------------------------------------------------------------
# The grids. Runs with identical parameters (the mu_s = 0.5 member of the friction series and the
# main grid) are one run carrying both series tags.
def make_grid(scale: str) -> dict:
    runs = []

    def add(series, **kw):
        r = Run(**kw)
        for q in runs:
            if q.name == r.name:
                if series not in q.series:
                    q.series.append(series)
                return
        r.series = [series]
        runs.append(r)

    if scale == "full":
        # The paper: base 20 d x 20 d; frictional theta from 20 deg (arrest, for thick layers) to
        # 40 deg every 2 deg at H_i = 10, 20, 30 d, and 60 d at five angles (Fig. 2b); frictionless
        # grains every degree over 4..16 deg (the steady range is found by `collect`); the
        # supplement's friction series at H_i = 20 d.
        geo = dict(lx=20, ly=20, measure=2.0, max_transient=20.0)
        for H in (10, 20, 30):
            for th in frange(20, 40, 2):
                add("main", friction="frictional", mu_s=0.5, mu_r=0.01, H=H, theta=th, **geo)
        for th in (22, 24, 26, 28, 32):
            add("main", friction="frictional", mu_s=0.5, mu_r=0.01, H=60, theta=th, **geo)
        for H in (10, 20):
            for th in frange(4, 16, 1):
                add("frictionless", friction="frictionless", mu_s=0.0, mu_r=0.0, H=H, theta=th, **geo)
        # Monodisperse frictionless layers crystallise (docs/structure.md); 5 % polydispersity keeps
        # them amorphous, the series the frictionless fits use (docs/reproduction.md).
        for H in (10, 20):
            for th in frange(10, 20, 1):
                add("frictionless_poly", friction="frictionless", mu_s=0.0, mu_r=0.0, H=H, theta=th, poly=0.05, **geo)
        for mus in (0.3, 0.5, 0.7, 1.0):
            for th in frange(16, 36, 2):
                add("mu_s", friction="frictional", mu_s=mus, mu_r=0.01, H=20, theta=th, **geo)
        desc = "paper scale: base 20 d x 20 d, measure 2 s, max transient 20 s"
    elif scale == "quick":
        # Sized to finish in < 45 min on 2 cores (docs/sweep.md: measured costs).
        geo = dict(lx=10, ly=10, measure=1.0, max_transient=6.0)
        # Measured: theta = 36 deg at H_i = 8 d accelerates until an overlap fault (t = 4.2 s).
        for th in frange(20, 34, 2):
            add("main", friction="frictional", mu_s=0.5, mu_r=0.01, H=8, theta=th, **geo)
        for th in frange(22, 32, 2):
            add("main", friction="frictional", mu_s=0.5, mu_r=0.01, H=12, theta=th, **geo)
        # Monodisperse frictionless grains order in 8 d layers at every steady angle (11-13 deg
        # measured): 4 angles show it; the fits use the 5 % polydisperse series (steady 12-16 deg
        # measured, 9-11 deg creep intermittently), at least 4 steady angles for the mu - mu_c fit.
        for th in frange(10, 13, 1):
            add("frictionless", friction="frictionless", mu_s=0.0, mu_r=0.0, H=8, theta=th, **geo)
        for th in frange(11, 18, 1):
            add("frictionless_poly", friction="frictionless", mu_s=0.0, mu_r=0.0, H=8, theta=th, poly=0.05, **geo)
        for mus in (0.3, 0.5, 0.7, 1.0):
            for th in (20, 24, 28):
                add("mu_s", friction="frictional", mu_s=mus, mu_r=0.01, H=8, theta=th, **geo)
        desc = "quick scale: base 10 d x 10 d, measure 1 s, max transient 6 s"
    elif scale == "tiny":
        # For tests: 3 runs of ~20-40 s each; steady states are not expected this short.
        geo = dict(lx=6, ly=6, measure=0.3, max_transient=2.0, tilt_duration=0.1)
        add("main", friction="frictional", mu_s=0.5, mu_r=0.01, H=6, theta=24, **geo)
        add("main", friction="frictional", mu_s=0.5, mu_r=0.01, H=6, theta=28, **geo)
        add("frictionless", friction="frictionless", mu_s=0.0, mu_r=0.0, H=6, theta=10, **geo)
        desc = "test scale: base 6 d x 6 d, H_i = 6 d, measure 0.3 s, max transient 2 s"
    else:
        raise SystemExit(f"unknown scale {scale}")
    return {"scale": scale, "description": desc, "runs": runs}


# ---------------------------------------------------------------------------------------------
def find_incline(args) -> Path:
    for c in (getattr(args, "incline", None), os.environ.get("RHEODEM_INCLINE"), REPO / "build" / "examples" / "incline"):
        if c and Path(c).is_file():
            return Path(c).resolve()
    raise SystemExit("sweep: incline not found; build it (cmake --build build --target incline) or pass --incline PATH")


def find_fit_tool(args) -> Path:
    for c in (getattr(args, "fit_tool", None), os.environ.get("RHEODEM_SWEEP_FIT"),
              REPO / "build" / "examples" / "paper_sweep" / "paper_sweep_fit"):
        if c and Path(c).is_file():
            return Path(c).resolve()
    raise SystemExit("sweep: paper_sweep_fit not found; build it (cmake --build build --target paper_sweep_fit, with "
                     "add_subdirectory(paper_sweep) in examples/CMakeLists.txt) or pass --fit-tool PATH")


def sweep_dir(args) -> Path:
    if args.dir:
        return Path(args.dir).resolve()
    if getattr(args, "grid", None):
        return (REPO / "out" / f"sweep_grid_{Path(args.grid).stem}").resolve()
    return (REPO / "out" / f"sweep_{args.scale or 'quick'}").resolve()


def load_grid(args, d: Path, write: bool) -> dict:
    """The grid of the sweep in d: the one named on the command line, else the one stored there."""
    stored = d / "sweep.json"
    if getattr(args, "grid", None):  # a user-written grid (user_grid.py)
        try:
            g = user_grid.load(Path(args.grid), find_incline(args), Run)
        except user_grid.GridError as e:
            print(f"sweep: error: {e}", file=sys.stderr)
            raise SystemExit(2)
        if write:
            d.mkdir(parents=True, exist_ok=True)
            stored.write_text(json.dumps({"scale": "grid", "description": g["description"],
                                          "runs": {r.name: r.to_json() for r in g["runs"]}}, indent=1) + "\n")
        return g
    if stored.is_file() and json.loads(stored.read_text())["scale"] == "grid" and args.scale is None:
        js = json.loads(stored.read_text())  # a user grid planned before: its runs as stored
        return {"scale": "grid", "description": js["description"], "runs": [Run(**v) for v in js["runs"].values()]}
    scale = args.scale
    if scale is None:
        if stored.is_file():
            scale = json.loads(stored.read_text())["scale"]
        else:
            scale = "quick"
    elif stored.is_file():
        old = json.loads(stored.read_text())["scale"]
        if old != scale:
            print(f"sweep: note: {d} was planned as --{old}; using --{scale} (finished runs are kept)", file=sys.stderr)
    g = make_grid(scale)
    if write:
        d.mkdir(parents=True, exist_ok=True)
        stored.write_text(json.dumps({"scale": scale, "description": g["description"],
                                      "runs": {r.name: r.to_json() for r in g["runs"]}}, indent=1) + "\n")
    return g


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


def command_for(exe: Path, run: Run, rd: Path, status: str, checkpoint_every: float, extra=()) -> list:
    common = ["--quiet", "--no-plots", "--threads", "1", "--checkpoint-every", f"{checkpoint_every:g}", *extra]
    if status == "checkpoint":
        return [str(exe), "--restart", str(rd / "checkpoint.ckpt"), *common]
    return [str(exe), *run.incline_args(), "--out", str(rd), "--overwrite", *common]


def last_error(log: Path) -> str:
    """The last error line incline wrote into a log, in its last attempt."""
    why = ""
    try:
        for line in log.read_text(errors="replace").splitlines():
            if line.startswith("# ") and (" start (" in line or " restart from checkpoint (" in line):
                why = ""
            elif "run stopped:" in line or "error:" in line:
                why = line.strip()
    except OSError:
        pass
    return why


def fmt_s(s: float) -> str:
    if s is None or not math.isfinite(s):
        return "?"
    s = int(round(s))
    if s >= 3600:
        return f"{s // 3600}h{(s % 3600) // 60:02d}m"
    if s >= 60:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s}s"


# ---------------------------------------------------------------------------------------------
def cmd_plan(args):
    d = sweep_dir(args)
    g = load_grid(args, d, write=False)
    runs = g["runs"]
    print(f"# {g['description']}; sweep dir {d}")
    print(f"{'name':34s} {'series':18s} {'friction':12s} {'mu_s':>5s} {'H_i/d':>5s} {'theta':>5s} {'grains':>6s} "
          f"{'est_cpu':>8s} status")
    total = todo = 0.0
    for r in runs:
        st = run_status(d / "runs" / r.name)
        c = r.est_cpu_s()
        total += c
        if st != "done":
            todo += c
        print(f"{r.name:34s} {','.join(r.series):18s} {r.friction:12s} {r.mu_s:5g} {r.H:5g} {r.theta:5g} "
              f"{r.mobile_grains():6.0f} {fmt_s(c):>8s} {st}")
    jobs = args.jobs or os.cpu_count() or 1
    by = {}
    for r in runs:
        for s in r.series:
            by[s] = by.get(s, 0) + 1
    print(f"# {len(runs)} runs ({', '.join(f'{k}: {v}' for k, v in by.items())}); estimated {fmt_s(total)} CPU in all, "
          f"{fmt_s(todo)} left: about {fmt_s(todo / jobs)} on {jobs} cores (estimate: steady flows; arrested runs are "
          f"cheaper, accelerating ones run to the max transient)")


# ---------------------------------------------------------------------------------------------
class Progress:
    def __init__(self, total_runs, done_before, cost_left):
        self.t0 = time.time()
        self.total, self.done_before = total_runs, done_before
        self.cost_left0 = cost_left  # estimated CPU s of the runs to do
        self.cost_done = 0.0
        self.finished = self.failed = self.running = 0
        self.last = 0.0
        self.tty = sys.stderr.isatty()

    def eta(self, cost_left_now, workers):
        el = time.time() - self.t0
        if self.cost_done > 0 and el > 0:
            return cost_left_now * el / self.cost_done  # measured wall per estimated CPU s, this session
        return cost_left_now / max(1, workers)

    def show(self, cost_left_now, workers, force=False):
        now = time.time()
        if not force and now - self.last < (1.0 if self.tty else 30.0):
            return
        self.last = now
        line = (f"[sweep] {self.done_before + self.finished}/{self.total} runs done ({self.running} running, "
                f"{self.failed} failed) elapsed {fmt_s(now - self.t0)} ETA {fmt_s(self.eta(cost_left_now, workers))}")
        if self.tty:
            sys.stderr.write("\r" + line.ljust(100))
            if force:
                sys.stderr.write("\n")
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()


def prepare(args):
    """The sweep directory with its runs/ and logs/, the grid (saved), and the incline executable."""
    d = sweep_dir(args)
    g = load_grid(args, d, write=True)
    exe = find_incline(args)
    (d / "runs").mkdir(parents=True, exist_ok=True)
    (d / "logs").mkdir(parents=True, exist_ok=True)
    return d, g, exe


def cmd_run(args):
    d, g, exe = prepare(args)
    if args.idle:
        print("run: low priority: %s" % (", ".join(yield_to_foreground()) or "not available"), flush=True)
    runs = g["runs"]
    if args.only:
        runs = [r for r in runs if any(o in r.name for o in args.only)]
    if args.retry_failed:
        for r in runs:
            (d / "runs" / r.name / FAILED).unlink(missing_ok=True)
    todo = [(r, run_status(d / "runs" / r.name)) for r in runs]
    done_before = sum(1 for _, s in todo if s == "done")
    failed_before = [r.name for r, s in todo if s == "failed"]
    todo = [(r, s) for r, s in todo if s not in ("done", "failed")]
    jobs = max(1, args.jobs or os.cpu_count() or 1)
    print(f"sweep: {d}: {len(runs)} runs, {done_before} already finished, {len(todo)} to run "
          f"({sum(1 for _, s in todo if s == 'checkpoint')} from a checkpoint) on {jobs} workers; incline {exe}",
          file=sys.stderr)
    if failed_before:
        print(f"sweep: {len(failed_before)} runs failed before and are skipped (--retry-failed reruns them): "
              + ", ".join(failed_before), file=sys.stderr)
    if not todo:
        return 0
    prog = Progress(len(runs) - len(failed_before), done_before, sum(r.est_cpu_s() for r, _ in todo))
    extra = ["--stop-at-step", str(args.stop_at_step)] if args.stop_at_step else []
    running = {}  # Popen -> (run, log file, start time)
    queue = list(todo)
    stop = {"flag": False}
    results = []

    def on_signal(signum, frame):
        stop["flag"] = True
        for p in running:
            try:
                p.send_signal(signal.SIGTERM)  # incline writes a checkpoint and exits
            except ProcessLookupError:
                pass

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    cost_left = prog.cost_left0
    while queue or running:
        while queue and len(running) < jobs and not stop["flag"]:
            r, st = queue.pop(0)
            rd = d / "runs" / r.name
            st = run_status(rd)  # another worker (a second host) may have finished it meanwhile
            if st in ("done", "failed"):
                prog.done_before += st == "done"
                cost_left -= r.est_cpu_s()
                continue
            cmd = command_for(exe, r, rd, st, args.checkpoint_every, extra)
            log = open(d / "logs" / f"{r.name}.log", "a")
            log.write(f"# {time.strftime('%Y-%m-%d %H:%M:%S')} {'restart from checkpoint' if st == 'checkpoint' else 'start'}"
                      f" ({st}): {shlex.join(cmd)}\n")
            log.flush()
            p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                 start_new_session=True)
            running[p] = (r, log, time.time(), st)
            prog.running = len(running)
        time.sleep(0.5)
        for p in list(running):
            rc = p.poll()
            if rc is None:
                continue
            r, log, t_start, st = running.pop(p)
            log.write(f"# exit status {rc} after {time.time() - t_start:.1f} s\n")
            log.close()
            final = run_status(d / "runs" / r.name)
            why = last_error(d / "logs" / f"{r.name}.log")
            ck = d / "runs" / r.name / "checkpoint.ckpt"
            if rc == 0 and final == "done":
                prog.finished += 1
                prog.cost_done += r.est_cpu_s()
                cost_left -= r.est_cpu_s()
                results.append((r.name, "finished"))
            elif rc == 130 or (ck.is_file() and "run stopped:" not in why):
                # 130: interrupted, checkpoint written. Another error with a checkpoint and no
                # simulation fault (e.g. writing the partial outputs failed) is resumable too.
                results.append((r.name, f"interrupted (exit {rc}, checkpoint kept{': ' + why if rc != 130 else ''})"))
            else:
                prog.failed += 1
                (d / "runs" / r.name).mkdir(parents=True, exist_ok=True)
                (d / "runs" / r.name / FAILED).write_text(f"exit {rc}\n{why}\n")
                results.append((r.name, f"failed (exit {rc}: {why}; see logs/{r.name}.log)"))
            prog.running = len(running)
        prog.show(cost_left, jobs)
    prog.show(cost_left, jobs, force=True)
    bad = [x for x in results if x[1] != "finished"]
    for name, what in bad:
        print(f"sweep: {name}: {what}", file=sys.stderr)
    if stop["flag"]:
        print("sweep: stopped; `sweep.py run` again continues from the checkpoints", file=sys.stderr)
        return 130
    # 3: every run ended, some with a simulation fault (a result: collect reports it as failed);
    # 130: some were interrupted (run again to continue)
    if any(not w.startswith("failed") for _, w in bad):
        return 130
    return 3 if bad else 0


# ---------------------------------------------------------------------------------------------
def job_line(exe: Path, r: Run, rd: Path, log: Path, checkpoint_every: float) -> str:
    """One POSIX shell line, one incline invocation: nothing for a finished (or failed) run, a restart
    from the checkpoint when there is one, else a fresh run; an error exit leaves sweep_failed.txt."""
    q = shlex.quote
    fresh = shlex.join(command_for(exe, r, rd, "missing", checkpoint_every))
    restart = shlex.join(command_for(exe, r, rd, "checkpoint", checkpoint_every))
    lg, fl, ck = q(str(log)), q(str(rd / FAILED)), q(str(rd / "checkpoint.ckpt"))
    return (f"if grep -qs '\"interrupted\": false' {q(str(rd / 'summary.json'))} || [ -f {fl} ]; then :; else "
            f"if [ -f {q(str(rd / 'checkpoint.ckpt'))} ]; then {restart}; else {fresh}; fi >> {lg} 2>&1; rc=$?; "
            f"case $rc in 0|130) ;; *) if [ -f {ck} ] && ! tail -n 3 {lg} | grep -q 'run stopped:'; then :; else "
            f"{{ echo \"exit $rc\"; grep -h 'run stopped:\\|error:' {lg} | tail -n 1; }} > {fl}; fi;; "
            f"esac; exit $rc; fi")


def cmd_joblist(args):
    d, g, exe = prepare(args)
    runs = g["runs"]
    lines = [job_line(exe, r, d / "runs" / r.name, d / "logs" / f"{r.name}.log", args.checkpoint_every) for r in runs]
    jobs = d / "jobs.txt"
    jobs.write_text("\n".join(lines) + "\n")
    longest = max(r.est_cpu_s() for r in runs)
    limit = max(600, int(3 * longest))  # 3x the estimate; an overrun resumes from its checkpoint on resubmission
    slurm = d / "slurm_array.sh"
    slurm.write_text(f"""#!/bin/bash
# SLURM job array for the sweep in {d}: task i runs line i of jobs.txt (one incline run).
# Submit: sbatch {slurm}          (resubmitting continues interrupted runs from their checkpoints)
#SBATCH --job-name=rheodem-sweep
#SBATCH --array=1-{len(lines)}
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time={limit // 3600:02d}:{(limit % 3600) // 60:02d}:{limit % 60:02d}
#SBATCH --signal=B:TERM@120
#SBATCH --output={d}/logs/slurm-%A_%a.out
line=$(sed -n "${{SLURM_ARRAY_TASK_ID}}p" {shlex.quote(str(jobs))})
[ -n "$line" ] || {{ echo "no line $SLURM_ARRAY_TASK_ID in jobs.txt"; exit 1; }}
# 120 s before the time limit SLURM sends TERM to this shell: pass it on, so incline checkpoints.
bash -c "$line" &
child=$!
trap 'pkill -TERM -P $child; kill -TERM $child 2>/dev/null' TERM
wait $child
rc=$?
if kill -0 $child 2>/dev/null; then wait $child; rc=$?; fi
exit $rc
""")
    slurm.chmod(0o755)
    q = shlex.quote
    print(f"wrote {jobs} ({len(lines)} runs, one incline invocation per line) and {slurm}")
    print("run the job list with GNU parallel (each line skips a finished run and continues from a checkpoint):")
    print(f"  local:   nice parallel --jobs {os.cpu_count() or 1} --eta --joblog {q(str(d / 'parallel.joblog'))} "
          f"< {q(str(jobs))}")
    print(f"  hosts:   parallel --sshlogin 8/host1,8/host2,: --eta --joblog {q(str(d / 'parallel.joblog'))} "
          f"< {q(str(jobs))}")
    print(f"           (or --sshloginfile hosts.txt; needs {d} and {exe} at the same paths on every host, "
          "e.g. a shared file system)")
    print(f"  SLURM:   sbatch {q(str(slurm))}")
    me = f"/usr/bin/python3 {q(str(Path(__file__).resolve()))}"
    print(f"then:      {me} collect --dir {q(str(d))} && {me} figures --dir {q(str(d))}")


# ---------------------------------------------------------------------------------------------
COLUMNS = [
    "name", "series", "friction", "mu_s", "mu_r", "H_i_d", "theta_deg", "lx_d", "ly_d", "measure_s", "max_transient_s",
    "seed", "polydispersity", "status", "state", "interrupted", "in_fits", "mobile_grains", "H_i_settled_d", "H_d", "phi_bulk", "I_bulk",
    "mu_bulk", "tan_theta", "gammadot_bulk_per_s", "dvx2_bulk_m2_per_s2", "v_surface_m_per_s", "bagnold_A_dimensionless",
    "bagnold_relative_residual", "lc_over_d", "dv_bulk_m_per_s", "D_z_msd_m2_per_s", "D_z_msd_error", "D_z_msd_diffusive",
    "D_z_kubo_m2_per_s", "D_z_kubo_error", "tau_exp_s", "tau_exp_error", "tau_integral_s",
    "tau_predicted_0.26_d_over_lc_gammadot_s", "q6_mean", "layering_above_5d", "crystal_fraction_above_5d",
    "ordered", "steady_since_s", "end_s", "restarts", "steps", "wall_time_s",
    "mobile_particle_steps_per_s", "diameter_m", "density_kg_per_m3", "note",
]


def restarts(protocol: dict):
    """How often the run was continued from a checkpoint; summaries of older binaries count the
    processes that ran it instead ("sessions" = restarts + 1)."""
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
        fam.setdefault(key, []).append((fnum(row["theta_deg"]), row["state"]))
    with open(d / "steady_ranges.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["friction", "mu_s", "H_i_d", "polydispersity", "theta_steady_min", "theta_steady_max",
                    "states_by_theta"])
        ranges = []
        for key in sorted(fam):
            pts = sorted(fam[key])
            steady = [t for t, s in pts if s == "steady"]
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


def cmd_collect(args):
    d = sweep_dir(args)
    g = load_grid(args, d, write=False)
    collect(d, g)


# ---------------------------------------------------------------------------------------------
# Figures
class Fitter:
    def __init__(self, tool: Path, work: Path):
        self.tool, self.work, self.fits = tool, work, {}
        work.mkdir(parents=True, exist_ok=True)

    def __call__(self, key: str, model: str, x, y, sigma=None) -> dict:
        f = self.work / f"{key}.csv"
        with open(f, "w") as o:
            o.write("x,y,sigma\n" if sigma is not None else "x,y\n")
            for k in range(len(x)):
                o.write(f"{x[k]!r},{y[k]!r}" + (f",{sigma[k]!r}" if sigma is not None else "") + "\n")
        p = subprocess.run([str(self.tool), model, str(f)], capture_output=True, text=True)
        try:
            res = json.loads(p.stdout)
        except ValueError:
            res = {"ok": False, "error": (p.stderr or p.stdout).strip()}
        res["points"] = res.get("points", len(x))
        self.fits[key] = res
        return res

    def scaling(self, key, alpha, beta, gamma):
        a = [str(v) for e in (alpha, beta, gamma) for v in e]
        p = subprocess.run([str(self.tool), "scaling", *a], capture_output=True, text=True)
        try:
            self.fits[key] = json.loads(p.stdout)
        except ValueError:
            self.fits[key] = {"ok": False, "error": p.stderr.strip()}


def pv(fit, name):
    """(value, error) of a parameter, or (nan, nan)."""
    if not fit or not fit.get("ok"):
        return float("nan"), float("nan")
    q = fit["params"].get(name, {})
    v, e = q.get("value"), q.get("error")
    return (float("nan") if v is None else v), (float("nan") if e is None else e)


def pm(fit, name, digits=2):
    v, e = pv(fit, name)
    if not math.isfinite(v):
        return "n/a"
    return f"{v:.{digits}f}" + (f" ± {e:.{digits}f}" if math.isfinite(e) else "")


def pmg(fit, name):
    v, e = pv(fit, name)
    return "n/a" if not math.isfinite(v) else f"{v:.4g} ± {e:.2g}"


def write_csv(path: Path, header: list, rows: list, notes=()):
    with open(path, "w", newline="") as f:
        for n in notes:
            f.write(f"# {n}\n")
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow(["" if (isinstance(v, float) and not math.isfinite(v)) else v for v in r])


def read_profiles(path: Path):
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#")]
    rd = csv.DictReader(lines)
    cols = {}
    for row in rd:
        for k, v in row.items():
            cols.setdefault(k, []).append(fnum(v))
    return cols


def read_table(path: Path):
    return read_profiles(path)


def cmd_figures(args):
    import numpy as np  # noqa: F401  (matplotlib needs it)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = sweep_dir(args)
    g = load_grid(args, d, write=False)
    rows = collect(d, g, quiet=True)
    tool = find_fit_tool(args)
    out = d / "figures"
    out.mkdir(parents=True, exist_ok=True)
    fit = Fitter(tool, out / "fit_inputs")
    notes = []

    done = [r for r in rows if r["status"] == "done" and math.isfinite(fnum(r["I_bulk"])) and fnum(r["I_bulk"]) > 0]
    steady = [r for r in done if r["in_fits"]]
    excluded = [r for r in done if not r["in_fits"]]
    msg = (f"fits use the {len(steady)} finished steady runs; {len(excluded)} finished non-steady runs are drawn as open "
           f"grey markers and excluded from every fit" + (": " + ", ".join(f"{r['name']} ({why_excluded(r)})" for r in excluded)
                                                          if excluded else ""))
    notes.append(msg)
    print("figures: " + msg)

    def is_fl(r):
        return r["friction"] == "frictionless"

    def main_fr(r):
        return r["friction"] == "frictional" and abs(fnum(r["mu_s"]) - 0.5) < 1e-9 and abs(fnum(r["mu_r"]) - 0.01) < 1e-9

    FR = dict(marker="o", color="C0", ls="none", mfc="C0", ms=6)
    FL = dict(marker="D", color="C3", ls="none", mfc="C3", ms=6)
    EXC = dict(ls="none", mfc="none", color="0.6", ms=6)

    def col(rs, k):
        return [fnum(r[k]) for r in rs]

    fr = [r for r in steady if main_fr(r)]
    fl = [r for r in steady if is_fl(r)]
    # One frictionless family in the fits: the polydisperse one where it has steady runs (the
    # monodisperse runs order, and are excluded anyway), never the two mixed.
    fl_poly = [r for r in fl if fnum(r["polydispersity"]) > 0]
    if fl_poly and len(fl_poly) != len(fl):
        dropped = [r["name"] for r in fl if fnum(r["polydispersity"]) <= 0 or not math.isfinite(fnum(r["polydispersity"]))]
        notes.append("frictionless fits use the polydisperse series only; monodisperse steady runs not fitted: " +
                     ", ".join(dropped))
    if fl_poly:
        fl = fl_poly
        steady = [r for r in steady if not is_fl(r) or r in fl]
    FL_LAB = "frictionless, 5 % polydisperse" if fl_poly else "frictionless"

    def disp(lab):  # legend text of a family key
        return FL_LAB if lab == "frictionless" else lab

    def mu_of(r):
        m = fnum(r["mu_bulk"])
        return m if math.isfinite(m) else fnum(r["tan_theta"])

    def scatter_excluded(ax, xk, yfun):
        ex_fr = [r for r in excluded if not is_fl(r)]
        ex_fl = [r for r in excluded if is_fl(r)]
        for grp, m, lab in ((ex_fr, "o", "frictional, not steady or ordered (excluded)"),
                            (ex_fl, "D", "frictionless, not steady or ordered (excluded)")):
            xs = [fnum(r[xk]) for r in grp]
            ys = [yfun(r) for r in grp]
            # arrested runs (I ~ 1e-7: creep) would stretch the I axis over decades: left out of the plot
            lo = 1e-4 if xk == "I_bulk" else 0.0
            pts = [(a, b) for a, b in zip(xs, ys) if math.isfinite(a) and math.isfinite(b) and a > lo and b > 0]
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=m, label=disp(lab), **EXC)

    def by_H(rs):
        out_ = {}
        for r in rs:
            out_.setdefault(fnum(r["H_i_d"]), []).append(r)
        return dict(sorted(out_.items()))

    def finish(fig, ax, name, title):
        ax.set_title(title, fontsize=9)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out / f"{name}.png", dpi=130)
        plt.close(fig)

    def Ispan(rs, lo=None, hi=None):
        xs = [fnum(r["I_bulk"]) for r in rs]
        a, b = (min(xs), max(xs)) if xs else (1e-3, 1)
        return np.geomspace(lo or a * 0.8, hi or b * 1.2, 100)

    # --- Fig. 1b: mu(I) ---------------------------------------------------------------------
    fig, ax = plt.subplots(figsize=(5, 4))
    rows_1b = []
    for H, rs in by_H(fr).items():
        ax.plot(col(rs, "I_bulk"), [mu_of(r) for r in rs], label=f"frictional, $H_i$ = {H:g} d", **{**FR, "color": None,
                                                                                                 "mfc": None})
    if fl:
        ax.plot(col(fl, "I_bulk"), [mu_of(r) for r in fl], label=FL_LAB, **FL)
    scatter_excluded(ax, "I_bulk", mu_of)
    for r in fr + fl + excluded:
        rows_1b.append([r["name"], r["friction"], r["mu_s"], r["H_i_d"], r["theta_deg"], r["state"], r["in_fits"],
                        fnum(r["I_bulk"]), mu_of(r), fnum(r["tan_theta"])])
    ax.set_xscale("log")
    ax.set_xlabel("$I$")
    ax.set_ylabel(r"$\mu$")
    finish(fig, ax, "fig1b_mu_I", "Fig. 1b: friction law (circles frictional, diamonds frictionless)")
    write_csv(out / "fig1b_mu_I.csv", ["name", "friction", "mu_s", "H_i_d", "theta_deg", "state", "in_fits", "I", "mu",
                                       "tan_theta"], rows_1b, notes=["mu = -sigma_xz/sigma_zz in the bulk (mu_bulk)", msg])

    # --- Fig. 1c: mu - mu_c vs I, fits mu - mu_c = A I^gamma ----------------------------------
    fits_1c = {}
    for lab, rs in (("frictional", fr), ("frictionless", fl)):
        if len(rs) >= 4:
            fits_1c[lab] = fit(f"fig1c_{lab}", "above", col(rs, "I_bulk"), [mu_of(r) for r in rs])
        small = [r for r in rs if fnum(r["I_bulk"]) < 0.1]
        if lab == "frictional" and len(small) >= 4 and len(small) < len(rs):
            fits_1c["frictional_I<0.1"] = fit("fig1c_frictional_I_lt_0.1", "above", col(small, "I_bulk"),
                                              [mu_of(r) for r in small])
    fig, ax = plt.subplots(figsize=(5, 4))
    rows_1c = []
    for lab, rs, sty, ls in (("frictional", fr, FR, "-"), ("frictionless", fl, FL, "--")):
        f = fits_1c.get(lab)
        muc, _ = pv(f, "threshold")
        if not rs:
            continue
        shown = f"$\\mu_c$ = {muc:.3f}"
        if not math.isfinite(muc):  # too few steady runs to fit: shift by the smallest value, for display only
            muc = min(mu_of(r) for r in rs) - 1e-3
            shown = f"no fit ({len(rs)} runs), shifted by {muc:.3f}"
        ys = [mu_of(r) - muc for r in rs]
        ax.plot(col(rs, "I_bulk"), ys, label=f"{disp(lab)} ({shown})", **sty)
        for r, y in zip(rs, ys):
            rows_1c.append([r["name"], lab, r["H_i_d"], r["theta_deg"], fnum(r["I_bulk"]), mu_of(r), muc, y])
        if f and f.get("ok"):
            A, _ = pv(f, "amplitude")
            gam, _ = pv(f, "exponent")
            xs = Ispan(rs)
            ax.plot(xs, A * xs ** gam, ls, color=sty["color"], label=f"fit: $\\gamma$ = {pm(f, 'exponent')}")
    f = fits_1c.get("frictional_I<0.1")
    if f and f.get("ok"):
        muc, _ = pv(f, "threshold")
        A, _ = pv(f, "amplitude")
        gam, _ = pv(f, "exponent")
        xs = Ispan([r for r in fr if fnum(r["I_bulk"]) < 0.1])
        ax.plot(xs, A * xs ** gam, ":", color="C0", label=f"frictional, $I$ < 0.1: $\\gamma$ = {pm(f, 'exponent')}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("$I$")
    ax.set_ylabel(r"$\mu - \mu_c$")
    finish(fig, ax, "fig1c_mu_minus_muc", r"Fig. 1c: $\mu - \mu_c = A I^\gamma$ (paper: $\gamma$ = 0.95 fr., 0.40 frl.)")
    write_csv(out / "fig1c_mu_minus_muc.csv", ["name", "friction", "H_i_d", "theta_deg", "I", "mu", "mu_c", "mu_minus_mu_c"],
              rows_1c, notes=[f"fit {k}: mu_c = {pm(v, 'threshold', 4)}, A = {pm(v, 'amplitude', 3)}, "
                              f"gamma = {pm(v, 'exponent', 3)}" for k, v in fits_1c.items()] + [msg])

    # --- Fig. 1d: phi/phi_c vs I, fits phi_c - phi = B I^alpha --------------------------------
    fits_1d = {}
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
            phic = 0.6 if lab == "frictional" else 0.64  # the paper's values, for display only
            shown = f"no fit ({len(rs)} runs), paper's $\\phi_c$ = {phic:g}"
        ys = [fnum(r["phi_bulk"]) / phic for r in rs]
        ax.plot(col(rs, "I_bulk"), ys, label=f"{disp(lab)} ({shown})", **sty)
        for r, y in zip(rs, ys):
            rows_1d.append([r["name"], lab, r["H_i_d"], r["theta_deg"], fnum(r["I_bulk"]), fnum(r["phi_bulk"]), phic, y])
        if f and f.get("ok"):
            B, _ = pv(f, "amplitude")
            al, _ = pv(f, "exponent")
            xs = Ispan(rs)
            ax.plot(xs, 1 - B / phic * xs ** al, ls, color=sty["color"], label=f"fit: $\\alpha$ = {pm(f, 'exponent')}")
    scatter_excluded(ax, "I_bulk", lambda r: fnum(r["phi_bulk"]) / 0.6)
    ax.set_xscale("log")
    ax.set_xlabel("$I$")
    ax.set_ylabel(r"$\phi/\phi_c$")
    finish(fig, ax, "fig1d_phi_over_phic", r"Fig. 1d: $\phi/\phi_c = 1 - a I^\alpha$ (paper: $\alpha$ = 0.89 fr., 0.73 frl.)")
    write_csv(out / "fig1d_phi_over_phic.csv", ["name", "friction", "H_i_d", "theta_deg", "I", "phi", "phi_c", "phi_over_phi_c"],
              rows_1d, notes=[f"fit {k}: phi_c = {pm(v, 'threshold', 4)}, B = {pm(v, 'amplitude', 3)}, "
                              f"alpha = {pm(v, 'exponent', 3)}" for k, v in fits_1d.items()] + [msg])

    # --- Fig. 2a: delta v / (gammadot d) vs I: I^-beta at small I, crossover a (1 + b / I^beta) ---
    both = [r for r in fr + fl if math.isfinite(fnum(r["lc_over_d"])) and fnum(r["lc_over_d"]) > 0]
    low = [r for r in both if fnum(r["I_bulk"]) < 0.05]
    low_label = "I < 0.05"
    if len(low) < 3:  # the paper's range holds too few runs: the smallest I values instead
        low = sorted(both, key=lambda r: fnum(r["I_bulk"]))[:max(3, len(both) // 2)]
        low_label = f"the {len(low)} smallest I (too few runs with I < 0.05)"
    f_pow = fit("fig2a_power_low_I", "power", col(low, "I_bulk"), col(low, "lc_over_d")) if len(low) >= 3 else None
    f_cross = fit("fig2a_crossover", "crossover", col(both, "I_bulk"), col(both, "lc_over_d")) if len(both) >= 4 else None
    fig, ax = plt.subplots(figsize=(5, 4))
    for lab, rs, sty in (("frictional", [r for r in both if not is_fl(r)], FR), ("frictionless", [r for r in both if is_fl(r)], FL)):
        if rs:
            ax.plot(col(rs, "I_bulk"), col(rs, "lc_over_d"), label=disp(lab), **sty)
    scatter_excluded(ax, "I_bulk", lambda r: fnum(r["lc_over_d"]))
    xs = Ispan(both or done, 3e-3, 1.0)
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
    ax.plot(xs, 0.25 * (1 + 1.5 * xs ** -0.52), ":", color="0.4", label="paper: 0.25 (1 + 1.5/$I^{0.52}$)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("$I$")
    ax.set_ylabel(r"$\overline{\delta v}/(\overline{\dot\gamma} d)$")
    finish(fig, ax, "fig2a_dv_over_gammadot_d", "Fig. 2a: cluster length $l_c/d$")
    write_csv(out / "fig2a_dv_over_gammadot_d.csv", ["name", "friction", "mu_s", "H_i_d", "theta_deg", "I", "dv_over_gammadot_d"],
              [[r["name"], r["friction"], r["mu_s"], r["H_i_d"], r["theta_deg"], fnum(r["I_bulk"]), fnum(r["lc_over_d"])]
               for r in both],
              notes=[f"power fit c I^-beta over {low_label}: c = {pm(f_pow, 'prefactor', 3)}, beta = {pm(f_pow, 'exponent', 3)}",
                     f"crossover fit: a = {pm(f_cross, 'a', 3)}, b = {pm(f_cross, 'b', 3)}, beta = {pm(f_cross, 'beta', 3)}", msg])

    # --- Fig. 2b: delta v^2(z) for several theta, thickest main-series layer -------------------
    fr_done = [r for r in done if main_fr(r)]
    Hs = sorted({fnum(r["H_i_d"]) for r in fr_done})
    fig, ax = plt.subplots(figsize=(5, 4))
    rows_2b, fits_2b = [], {}
    if Hs:
        Hmax = Hs[-1]
        sel = sorted([r for r in fr_done if fnum(r["H_i_d"]) == Hmax], key=lambda r: fnum(r["theta_deg"]))
        for k, r in enumerate(sel):
            pf = d / "runs" / r["name"] / "profiles.csv"
            if not pf.is_file():
                continue
            p = read_profiles(pf)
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
        ax.set_title(f"H_i = {Hmax:g} d", fontsize=8)
    ax.set_xlabel("$z/d$")
    ax.set_ylabel(r"$\delta v^2$ (m$^2$/s$^2$)")
    finish(fig, ax, "fig2b_dv2_profiles", "Fig. 2b: $\\delta v^2(z)$, affine guides fitted over the bulk")
    write_csv(out / "fig2b_dv2_profiles.csv", ["name", "theta_deg", "state", "z_over_d", "dvx2_m2_per_s2"], rows_2b,
              notes=[f"linear fit {k}: intercept {pmg(v, 'intercept')} m2/s2, slope {pmg(v, 'slope')} m2/s2 per d" for k, v in
                     fits_2b.items()])

    # --- Fig. 2c: D_z vs delta v ---------------------------------------------------------------
    dz = [r for r in fr + fl if math.isfinite(fnum(r["D_z_msd_m2_per_s"])) and math.isfinite(fnum(r["dv_bulk_m_per_s"]))]
    dz_fr = [r for r in dz if not is_fl(r)]
    f_2c = fit("fig2c_linear_frictional", "linear", col(dz_fr, "dv_bulk_m_per_s"), col(dz_fr, "D_z_msd_m2_per_s")) \
        if len(dz_fr) >= 3 else None
    fig, ax = plt.subplots(figsize=(5, 4))
    for lab, rs, sty in (("frictional", dz_fr, FR), ("frictionless", [r for r in dz if is_fl(r)], FL)):
        if rs:
            ax.plot(col(rs, "dv_bulk_m_per_s"), col(rs, "D_z_msd_m2_per_s"), label=f"{disp(lab)}, MSD", **sty)
            kub = [(fnum(r["dv_bulk_m_per_s"]), fnum(r["D_z_kubo_m2_per_s"])) for r in rs]
            kub = [q for q in kub if math.isfinite(q[1])]
            if kub:
                ax.plot([q[0] for q in kub], [q[1] for q in kub], marker=sty["marker"], ls="none", mfc="none",
                        color=sty["color"], ms=8, label=f"{disp(lab)}, Kubo")
    if f_2c and f_2c.get("ok"):
        i0, _ = pv(f_2c, "intercept")
        s1, _ = pv(f_2c, "slope")
        xs = np.linspace(0, max(col(dz_fr, "dv_bulk_m_per_s")) * 1.1, 20)
        ax.plot(xs, i0 + s1 * xs, "k-", label=f"$D_z$ = {i0:.2e} + ({s1:.2e} m) $\\delta v$")
    ax.set_xlabel(r"$\overline{\delta v}$ (m/s)")
    ax.set_ylabel(r"$\overline{D_z}$ (m$^2$/s)")
    finish(fig, ax, "fig2c_Dz_vs_dv", "Fig. 2c: diffusion vs velocity fluctuations")
    write_csv(out / "fig2c_Dz_vs_dv.csv", ["name", "friction", "H_i_d", "theta_deg", "dv_m_per_s", "D_z_msd_m2_per_s",
                                          "D_z_msd_error", "D_z_kubo_m2_per_s", "D_z_kubo_error"],
              [[r["name"], r["friction"], r["H_i_d"], r["theta_deg"], fnum(r["dv_bulk_m_per_s"]), fnum(r["D_z_msd_m2_per_s"]),
                fnum(r["D_z_msd_error"]), fnum(r["D_z_kubo_m2_per_s"]), fnum(r["D_z_kubo_error"])] for r in dz],
              notes=[f"linear fit (frictional, MSD): intercept {pmg(f_2c, 'intercept')} m2/s, slope {pmg(f_2c, 'slope')} m"])

    # --- Fig. 2d: tau vs I with 0.26 d / (l_c gammadot) -----------------------------------------
    ta = [r for r in fr + fl if math.isfinite(fnum(r["tau_exp_s"])) and fnum(r["tau_exp_s"]) > 0]
    fig, ax = plt.subplots(figsize=(5, 4))
    rows_2d = []
    for lab, rs, sty in (("frictional", [r for r in ta if not is_fl(r)], FR), ("frictionless", [r for r in ta if is_fl(r)], FL)):
        if not rs:
            continue
        ax.plot(col(rs, "I_bulk"), col(rs, "tau_exp_s"), label=f"{disp(lab)}: $\\tau$ (exponential fit)", **sty)
        rs = sorted(rs, key=lambda r: fnum(r["I_bulk"]))
        I = np.array(col(rs, "I_bulk"))
        gd = np.abs(np.array(col(rs, "gammadot_bulk_per_s")))
        lc_paper = 0.25 * (1 + 1.5 * I ** -0.52)
        pred = 0.26 / (lc_paper * gd)
        # markers, not a line: each run has its own shear rate (it depends on H as well as on I)
        ax.plot(I, pred, "s", mfc="none", ls="none", color="k" if lab == "frictional" else "0.4",
                label=f"{disp(lab)}: 0.26 d/($l_c\\dot\\gamma$), $l_c/d$ = 0.25(1 + 1.5/$I^{{0.52}}$)")
        ax.plot(I, col(rs, "tau_predicted_0.26_d_over_lc_gammadot_s"), "x", color=sty["color"],
                label=f"{disp(lab)}: 0.26 d/($l_c\\dot\\gamma$), measured $l_c$")
        for r, p_ in zip(rs, pred):
            rows_2d.append([r["name"], lab, r["H_i_d"], r["theta_deg"], fnum(r["I_bulk"]), fnum(r["tau_exp_s"]),
                            fnum(r["tau_exp_error"]), fnum(r["gammadot_bulk_per_s"]), p_,
                            fnum(r["tau_predicted_0.26_d_over_lc_gammadot_s"])])
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("$I$")
    ax.set_ylabel(r"$\overline{\tau}$ (s)")
    finish(fig, ax, "fig2d_tau_vs_I", "Fig. 2d: correlation time")
    write_csv(out / "fig2d_tau_vs_I.csv", ["name", "friction", "H_i_d", "theta_deg", "I", "tau_exp_s", "tau_exp_error",
                                          "gammadot_per_s", "tau_model_paper_lc_s", "tau_model_measured_lc_s"], rows_2d,
              notes=["tau_model = 0.26 d / (l_c gammadot), d = 1 grain diameter (in l_c/d)"])

    # --- Fig. S1: mu - mu_c and phi_c - phi for the mu_s series --------------------------------
    ser = [r for r in steady if "mu_s" in str(r["series"]).split("+") or (r["series"] == "extra" and r["friction"] == "frictional")]
    by_mus = {}
    for r in ser:
        by_mus.setdefault(fnum(r["mu_s"]), []).append(r)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 4))
    rows_s1, fits_s1 = [], {}
    for k, (mus, rs) in enumerate(sorted(by_mus.items())):
        c = f"C{k % 10}"
        I = col(rs, "I_bulk")
        small = [r for r in rs if fnum(r["I_bulk"]) < 0.1]
        base = small if len(small) >= 3 else rs
        if len(base) < 3:
            for r in rs:
                rows_s1.append([r["name"], mus, r["theta_deg"], fnum(r["I_bulk"]), mu_of(r), "", fnum(r["phi_bulk"]), ""])
            a1.plot(I, [mu_of(r) for r in rs], "o", color=c, label=f"$\\mu_s$ = {mus:g} (too few runs to fit)")
            continue
        fm = fit(f"figS1_mu_linear_mus{mus:g}", "linear", col(base, "I_bulk"), [mu_of(r) for r in base])
        fp = fit(f"figS1_phi_linear_mus{mus:g}", "linear", col(base, "I_bulk"), col(base, "phi_bulk"))
        fits_s1[mus] = (fm, fp)
        if len(rs) >= 4:
            fits_s1[mus] += (fit(f"figS1_mu_power_mus{mus:g}", "above", I, [mu_of(r) for r in rs]),
                             fit(f"figS1_phi_power_mus{mus:g}", "below", I, col(rs, "phi_bulk")))
        muc, _ = pv(fm, "intercept")
        phic, _ = pv(fp, "intercept")
        a1.plot(I, [mu_of(r) - muc for r in rs], "o", color=c,
                label=f"$\\mu_s$ = {mus:g}: $\\mu_c$ = {muc:.3f}, slope {pm(fm, 'slope')}")
        a2.plot(I, [phic - fnum(r["phi_bulk"]) for r in rs], "o", color=c,
                label=f"$\\mu_s$ = {mus:g}: $\\phi_c$ = {phic:.3f}, slope {pm(fp, 'slope')}")
        xs = np.linspace(0, max(I) * 1.1, 10)
        s1, _ = pv(fm, "slope")
        s2, _ = pv(fp, "slope")
        a1.plot(xs, s1 * xs, "-", color=c, lw=0.8)
        a2.plot(xs, -s2 * xs, "-", color=c, lw=0.8)
        for r in rs:
            rows_s1.append([r["name"], mus, r["theta_deg"], fnum(r["I_bulk"]), mu_of(r), mu_of(r) - muc, fnum(r["phi_bulk"]),
                            phic - fnum(r["phi_bulk"])])
    a1.set_xlabel("$I$")
    a1.set_ylabel(r"$\mu - \mu_c$")
    a2.set_xlabel("$I$")
    a2.set_ylabel(r"$\phi_c - \phi$")
    for a in (a1, a2):
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=7)
    a1.set_title("Fig. S1a: friction series, linear fits at small I", fontsize=9)
    a2.set_title("Fig. S1b", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "figS1_friction_series.png", dpi=130)
    plt.close(fig)
    write_csv(out / "figS1_friction_series.csv", ["name", "mu_s", "theta_deg", "I", "mu", "mu_minus_mu_c", "phi", "phi_c_minus_phi"],
              rows_s1, notes=[f"mu_s = {m:g}: mu = mu_c + b I: mu_c = {pm(v[0], 'intercept', 4)}, b = {pm(v[0], 'slope', 3)}; "
                              f"phi = phi_c - b' I: phi_c = {pm(v[1], 'intercept', 4)}, slope {pm(v[1], 'slope', 3)}"
                              + (f"; power laws: gamma = {pm(v[2], 'exponent', 3)}, alpha = {pm(v[3], 'exponent', 3)}"
                                 if len(v) > 2 else "") for m, v in sorted(fits_s1.items())] + [msg])

    # --- Fig. S2 and S3: profiles, MSD and VACF for several theta at one thickness -------------
    # The paper uses H_i = 30 d; otherwise the main-series thickness closest to it.
    pick = []
    if Hs:
        Hs2 = min(Hs, key=lambda h: abs(h - 30))
        pick = sorted([r for r in fr_done if fnum(r["H_i_d"]) == Hs2], key=lambda r: fnum(r["theta_deg"]))
        if len(pick) > 6:  # at most 6 curves, spread over the angles
            idx = sorted({round(k * (len(pick) - 1) / 5) for k in range(6)})
            pick = [pick[k] for k in idx]
    fig, axs = plt.subplots(1, 3, figsize=(12, 4))
    rows_s2 = []
    g_ = 9.81
    for k, r in enumerate(pick):
        pf = d / "runs" / r["name"] / "profiles.csv"
        if not pf.is_file():
            continue
        p = read_profiles(pf)
        dm = fnum(r["diameter_m"]) if math.isfinite(fnum(r["diameter_m"])) else 1e-3
        z = np.array(p["z_over_d_from_base"])
        vx, phi, I = np.array(p["vx_m_per_s"]), np.array(p["phi"]), np.array(p["I"])
        c = f"C{k % 10}"
        lab = f"$\\theta$ = {fnum(r['theta_deg']):g}°" + ("" if r["in_fits"] else f" ({why_excluded(r)})")
        vs = vx / math.sqrt(g_ * dm)
        axs[0].plot(z, vs, "o", ms=3, color=c, label=disp(lab))
        s = json.loads((d / "runs" / r["name"] / "summary.json").read_text())
        bag = s.get("results", {}).get("bagnold", {})
        H = fnum(r["H_d"])
        if bag.get("ok") and math.isfinite(H):
            zz = np.linspace(0, H, 60)
            Hm, zm = H * dm, zz * dm
            vfit = bag["v0_m_per_s"] + bag["A_per_sqrt_m_s"] * (Hm ** 1.5 - (Hm - zm) ** 1.5)
            axs[0].plot(zz, vfit / math.sqrt(g_ * dm), "-", color=c, lw=0.8)
        axs[1].plot(z, phi, "-o", ms=2, color=c, label=disp(lab))
        axs[2].plot(z, I, "-o", ms=2, color=c, label=disp(lab))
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
    axs[0].set_title("Fig. S2" + (f": H_i = {fnum(pick[0]['H_i_d']):g} d" if pick else ""), fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "figS2_profiles.png", dpi=130)
    plt.close(fig)
    write_csv(out / "figS2_profiles.csv", ["name", "theta_deg", "state", "z_over_d", "vx_over_sqrt_gd", "phi", "I"], rows_s2)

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
            a1.plot(t[ok], mz[ok], "-", color=c, label=disp(lab))
            D = fnum(r["D_z_msd_m2_per_s"])
            if math.isfinite(D):
                a1.plot(t[ok], 2 * D * t[ok], ":", color=c, lw=0.8)
            for q in np.nonzero(ok)[0]:
                rows_s3.append([r["name"], r["theta_deg"], "msd_z_m2", t[q], mz[q]])
        if (rd / "vacf.csv").is_file():
            v = read_table(rd / "vacf.csv")
            t, C = np.array(v["t_s"]), np.array(v["C"])
            a2.plot(t, C, "-", color=c, label=disp(lab))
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
    fig.tight_layout()
    fig.savefig(out / "figS3_msd_vacf.png", dpi=130)
    plt.close(fig)
    write_csv(out / "figS3_msd_vacf.csv", ["name", "theta_deg", "quantity", "t_s", "value"], rows_s3)

    # --- scaling-model check with the frictionless exponents (the model's domain) --------------
    alpha = pv(fits_1d.get("frictionless"), "exponent")
    gamma = pv(fits_1c.get("frictionless"), "exponent")
    beta = pv(f_pow, "exponent")
    fit.scaling("scaling_check_frictionless", alpha, beta, gamma)
    (out / "fits.json").write_text(json.dumps({"note": msg, "fits": fit.fits}, indent=1, default=str) + "\n")
    pngs = sorted(p.name for p in out.glob("*.png"))
    print(f"figures: {len(pngs)} figures in {out}: {' '.join(pngs)}; fits in {out / 'fits.json'}")
    for k, v in fit.fits.items():
        if k.startswith("scaling"):
            continue
        ps = ", ".join(f"{n} = {pmg(v, n)}" for n in (v.get("params") or {})) if v.get("ok") else v.get("error", "failed")
        print(f"figures: fit {k} ({v.get('points')} points): {ps}")


# ---------------------------------------------------------------------------------------------
def main(argv=None):
    common = argparse.ArgumentParser(add_help=False)
    sc = common.add_mutually_exclusive_group()
    sc.add_argument("--quick", dest="scale", action="store_const", const="quick",
                    help="quick scale: 10 d x 10 d, H_i 8 and 12 d, measure 1 s (< 45 min on 2 cores)")
    sc.add_argument("--full", dest="scale", action="store_const", const="full", help="the paper's grid (20 d x 20 d)")
    sc.add_argument("--tiny", dest="scale", action="store_const", const="tiny", help="3 short runs, for tests")
    sc.add_argument("--grid", metavar="FILE", help="a grid of one's own (JSON; examples/paper_sweep/user_grid.py): any "
                                                  "incline flag per run")
    common.add_argument("--dir", help="sweep directory (default out/sweep_SCALE in the repository)")
    common.add_argument("--incline", help="incline executable (default build/examples/incline; env RHEODEM_INCLINE)")
    common.add_argument("--fit-tool", help="paper_sweep_fit executable (default build/examples/paper_sweep/paper_sweep_fit;"
                                           " env RHEODEM_SWEEP_FIT)")
    common.add_argument("-j", "--jobs", type=int, default=0, help="concurrent runs (default: the number of cores)")
    common.add_argument("--checkpoint-every", type=float, default=120.0, help="incline checkpoint interval, s of wall time")
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("plan", parents=[common], help="print the grid and its estimated cost")
    pr = sub.add_parser("run", parents=[common], help="run the missing runs (resumable)")
    pr.add_argument("--only", nargs="+", help="only runs whose name contains one of these strings")
    pr.add_argument("--retry-failed", action="store_true", help="rerun the runs that stopped on an error")
    pr.add_argument("--idle", action="store_true",
                    help="run at the lowest priority (SCHED_IDLE; started under setsid, also the session's autogroup at "
                         "nice 19), so that builds and timings beside it are not slowed")
    pr.add_argument("--stop-at-step", type=int, default=0, help=argparse.SUPPRESS)  # tests: interrupt every run
    sub.add_parser("joblist", parents=[common], help="write jobs.txt and a SLURM array script")
    sub.add_parser("collect", parents=[common], help="merge the summaries into results.csv")
    sub.add_parser("figures", parents=[common], help="figures (PNG + CSV) and fits")
    args = ap.parse_args(argv)
    rc = {"plan": cmd_plan, "run": cmd_run, "joblist": cmd_joblist, "collect": cmd_collect,
          "figures": cmd_figures}[args.cmd](args)
    return rc or 0


if __name__ == "__main__":
    sys.exit(main())
