#!/usr/bin/python3
"""Parameter sweep of Dumont et al. (the mu(I) study) with examples/incline, and its figures.

    sweep.py plan     [--quick|--full|--tiny] [--dir DIR]      print the grid and its estimated cost
    sweep.py run      [--quick|--full|--tiny] [--dir DIR] [-j N] run the missing runs, N at a time
    sweep.py joblist  [--quick|--full|--tiny] [--dir DIR]      jobs.txt + SLURM array script + GNU parallel lines
    (--grid FILE instead of a scale: a grid of one's own, any incline flag per run: user_grid.py;
     run --engine module: each run through rheodem.incline.run in a worker process: engines.py;
     from Python: sweep.run_grid(runs, dir, jobs=..., engine=...), runs a list of a grid's run objects)
    sweep.py collect  [--dir DIR]                               merge the summaries into DIR/results.csv
    sweep.py figures  [--dir DIR]                               Fig. 1b-d, 2a-d, S1-S3 (PNG + CSV) in DIR/figures

Every run is one `incline` invocation (or rheodem.incline.run call) writing DIR/runs/NAME/
(summary.json, profiles.csv, msd.csv, vacf.csv, ...). A run whose summary.json says
"interrupted": false is finished and never recomputed; one with DIR/runs/NAME/checkpoint.ckpt
continues from it (`incline --restart`); anything else starts afresh. See docs/sweep.md. Python standard library, plus numpy and matplotlib for `figures`.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import shlex
import signal
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from background import yield_to_foreground  # noqa: E402
from collect import (COLUMNS, FAILED, collect, fnum, restarts, row_from_summary, run_status,  # noqa: E402,F401
                     why_excluded)  # (sweep.collect, sweep.fnum, ...: the names the other scripts and users import)
import engines  # noqa: E402
import job_list  # noqa: E402
from keep import keep_outputs, sync_kept  # noqa: E402
from job_list import write_atomic  # noqa: E402
import paper_grid  # noqa: E402
from progress import Progress, fmt_s, measured_cost  # noqa: E402
import user_grid  # noqa: E402

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]

# ---------------------------------------------------------------------------------------------
# Cost model (measured, see docs/sweep.md): a frictional run costs about 1 / RATE CPU seconds per
# mobile-grain time step, on one core; dt = 1.368e-5 s (10 % of T_R, the default) for the paper's grains. Used for `plan` and
# for the ETA before the first run of an invocation finishes.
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
    blocks: int = 0        # --blocks for the error bars (0: the program's default)

    @property
    def name(self) -> str:
        s = f"_s{self.seed}" if self.seed != 1 else ""  # a grid's further seeds (seed 1 keeps the plain name)
        if self.friction == "frictionless":
            p = f"_p{100 * self.poly:g}" if self.poly > 0 else ""
            return f"fl{p}_H{self.H:g}_th{self.theta:g}{s}{user_grid.options_tag(self.options)}"
        p = f"_p{100 * self.poly:g}" if self.poly > 0 else ""
        return f"fr{p}_mus{self.mu_s:g}_mur{self.mu_r:g}_H{self.H:g}_th{self.theta:g}{s}{user_grid.options_tag(self.options)}"

    def incline_args(self) -> list:
        a = ["--theta", f"{self.theta:g}", "--H", f"{self.H:g}", "--lx", f"{self.lx:g}", "--ly", f"{self.ly:g}",
             "--friction", self.friction]
        if self.friction == "frictional":
            a += ["--mu-s", f"{self.mu_s:g}", "--mu-r", f"{self.mu_r:g}"]
        a += ["--measure", f"{self.measure:g}", "--max-transient", f"{self.max_transient:g}",
              "--tilt-duration", f"{self.tilt_duration:g}", "--seed", str(self.seed)]
        if self.blocks:
            a += ["--blocks", str(self.blocks)]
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
                                               "max_transient", "tilt_duration", "seed", "series", "poly", "options",
                                               "blocks")}


def frange(lo, hi, step):
    out, k = [], 0
    while lo + k * step <= hi + 1e-9:
        out.append(round(lo + k * step, 6))
        k += 1
    return out


# ---------------------------------------------------------------------------------------------
# The grids. Runs with identical parameters (the mu_s = 0.5 member of the friction series and the
# main grid) are one run carrying both series tags.
def make_grid(scale: str, d: Path = None) -> dict:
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
        # The paper's scale, placed adaptively (paper_grid.py): coarse scans per family, then
        # fills and second seeds as the finished runs' states say where the steady band is.
        paper_grid.build(add, (d or Path(".")) / "runs", lambda **kw: Run(**kw).name)
        desc = ("paper scale: base 20 d x 20 d, H_i = 10-60 d, measure 2 s in 8 blocks, max transient 20 s; "
                "adaptive (the grid grows as its stages finish)")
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
            g = user_grid.load(Path(args.grid), grid_checks(args), Run)
        except user_grid.GridError as e:
            print(f"sweep: error: {e}", file=sys.stderr)
            raise SystemExit(2)
        if write:
            store_grid(d, g)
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
    g = make_grid(scale, d)
    if write:
        store_grid(d, g)
    return g


def store_grid(d: Path, g: dict):
    """DIR/sweep.json: the grid, so that later commands need no grid option."""
    d.mkdir(parents=True, exist_ok=True)
    write_atomic(d / "sweep.json", json.dumps({"scale": g["scale"], "description": g["description"],
                                               "runs": {r.name: r.to_json() for r in g["runs"]}}, indent=1) + "\n")




def command_for(exe: Path, run: Run, rd: Path, status: str, checkpoint_every: float, extra=()) -> list:
    return [str(exe), *engines.run_args(run, rd, status, checkpoint_every, extra)]


def grid_checks(args):
    """What checks a grid's runs: the module (--engine module), else the incline program."""
    return engines.checks(getattr(args, "engine", "subprocess"), lambda: find_incline(args))


def make_engine(args):
    extra = ["--stop-at-step", str(args.stop_at_step)] if getattr(args, "stop_at_step", 0) else []
    return engines.make(args.engine, lambda: find_incline(args), args.checkpoint_every, extra)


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


# ---------------------------------------------------------------------------------------------
def wall_time(rd: Path):
    """A finished run's wall time from its summary (all its processes together), or None."""
    try:
        w = json.loads((rd / "summary.json").read_text())["performance"]["wall_time_s"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return w if isinstance(w, (int, float)) else None


def history(d: Path, runs: list):
    """(wall s, estimated CPU s) summed over the grid's finished runs: how the cost model fares."""
    return measured_cost([(wall_time(d / "runs" / r.name), r.est_cpu_s()) for r in runs
                          if run_status(d / "runs" / r.name) == "done"])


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
        extra = " ".join(user_grid.option_args(r.options))  # (a run's further flags, e.g. --max-overlap 0.6)
        print(f"{r.name:34s} {','.join(r.series):18s} {r.friction:12s} {r.mu_s:5g} {r.H:5g} {r.theta:5g} "
              f"{r.mobile_grains():6.0f} {fmt_s(c):>8s} {st}" + (f"  {extra}" if extra else ""))
    jobs = args.jobs or os.cpu_count() or 1
    by = {}
    for r in runs:
        for s in r.series:
            by[s] = by.get(s, 0) + 1
    print(f"# {len(runs)} runs ({', '.join(f'{k}: {v}' for k, v in by.items())}); estimated {fmt_s(total)} CPU in all, "
          f"{fmt_s(todo)} left: about {fmt_s(todo / jobs)} on {jobs} cores (estimate: steady flows; arrested runs are "
          f"cheaper, accelerating ones run to the max transient)")
    wall, est = history(d, runs)
    if est > 0:
        print(f"# the finished runs took {wall / est:.2f} times their estimate ({fmt_s(wall)} of wall time against "
              f"{fmt_s(est)}): at that rate the runs left take about {fmt_s(todo * wall / est / jobs)} on {jobs} cores")


def prepare(args):
    """The sweep directory with its runs/ and logs/, and the grid (saved)."""
    d = sweep_dir(args)
    g = load_grid(args, d, write=True)
    (d / "runs").mkdir(parents=True, exist_ok=True)
    (d / "logs").mkdir(parents=True, exist_ok=True)
    return d, g


def cmd_run(args):
    if args.keep:
        sync_kept(sweep_dir(args), Path(args.keep))
    d, g = prepare(args)
    engine = make_engine(args)
    if args.idle:
        print("run: low priority: %s" % (", ".join(yield_to_foreground()) or "not available"), flush=True)
    while True:
        rc = run_batch(args, d, g, engine)
        # an adaptive grid (--full) grows when a stage finishes: run its new runs too
        before = {r.name for r in g["runs"]}
        g = load_grid(args, d, write=True)
        if rc != 0 and rc != 3 or {r.name for r in g["runs"]} == before:
            return rc


def run_grid(runs: list, dir, **options) -> dict:
    """A grid given as a list of run objects, run in the sweep directory dir: python_grid.run_grid."""
    import python_grid
    return python_grid.run_grid(runs, dir, **options)


def queue_order(item) -> tuple:
    """The adaptive grid's order: every first seed before any second one (the grid's shape, the
    steady bands, comes first); within each, the main frictional series before the other families
    (its thick layers hold the paper's central claims: gamma at I < 0.1, Fig. 2b at 60 d), and
    cheapest first (a family's cheap coarse stage finishes early and its next stage starts)."""
    r = item[0]
    return (r.seed > 1, "main" not in r.series, r.est_cpu_s())


def run_batch(args, d: Path, g: dict, engine) -> int:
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
          f"({sum(1 for _, s in todo if s == 'checkpoint')} from a checkpoint) on {jobs} workers; {engine.describe()}",
          file=sys.stderr)
    if failed_before:
        print(f"sweep: {len(failed_before)} runs failed before and are skipped (--retry-failed reruns them): "
              + ", ".join(failed_before), file=sys.stderr)
    if not todo:
        return 0
    prog = Progress(len(runs) - len(failed_before), done_before, sum(r.est_cpu_s() for r, _ in todo), history(d, runs))
    running = {}  # engine job -> (run, status at its start)
    queue = list(todo)
    adaptive = g["scale"] == "full"
    if adaptive:
        queue.sort(key=queue_order)
    stop = {"flag": False}

    def on_signal(signum, frame):
        stop["flag"] = True
        for job in list(running):
            engine.interrupt(job)  # the run writes a checkpoint and exits

    # (from Python, run_grid: only in the main thread, and the caller's handlers back at the end)
    main_thread = threading.current_thread() is threading.main_thread()
    handlers = {n: signal.signal(n, on_signal) for n in (signal.SIGINT, signal.SIGTERM)} if main_thread else {}
    try:
        results = run_queue(args, d, g, engine, queue, running, stop, prog, jobs, adaptive)
    finally:
        for n, h in handlers.items():
            signal.signal(n, h)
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


def grow(args, d: Path, g: dict, queue: list, prog, cost_left: float, adaptive: bool):
    """After a run ended: an adaptive grid's next stage of its family, if now known, joins the queue."""
    if not adaptive or args.only:
        return g, queue, cost_left
    known = {q.name for q in g["runs"]}
    g = load_grid(args, d, write=True)
    new = [(q, run_status(d / "runs" / q.name)) for q in g["runs"] if q.name not in known]
    if new:
        queue = sorted(queue + new, key=queue_order)
        prog.total += len(new)
        cost_left += sum(q.est_cpu_s() for q, _ in new)
    return g, queue, cost_left


def run_queue(args, d: Path, g: dict, engine, queue, running, stop, prog, jobs, adaptive) -> list:
    """Runs the queue, jobs at a time, until it is empty or a stop is asked; (name, outcome) of each run."""
    results = []
    cost_left = prog.cost_left0
    while (queue and not stop["flag"]) or running:
        while queue and len(running) < jobs and not stop["flag"]:
            r, st = queue.pop(0)
            rd = d / "runs" / r.name
            st = run_status(rd)  # another worker (a second host) may have finished it meanwhile
            if st in ("done", "failed"):
                prog.done_before += st == "done"
                cost_left -= r.est_cpu_s()
                continue
            running[engine.start(r, rd, st, d / "logs" / f"{r.name}.log")] = (r, st)
            prog.running = len(running)
        time.sleep(0.5)
        for job in list(running):
            rc = engine.poll(job)
            if rc is None:
                continue
            r, st = running.pop(job)
            final = run_status(d / "runs" / r.name)
            why = last_error(d / "logs" / f"{r.name}.log")
            ck = d / "runs" / r.name / "checkpoint.ckpt"
            if rc == 0 and final == "done":
                prog.finished += 1
                prog.measured(wall_time(d / "runs" / r.name), r.est_cpu_s())
                cost_left -= r.est_cpu_s()
                results.append((r.name, "finished"))
                if args.keep:
                    keep_outputs(d, Path(args.keep), r.name)
                g, queue, cost_left = grow(args, d, g, queue, prog, cost_left, adaptive)
            elif rc == 130 or (rc != 3 and ck.is_file() and "run stopped:" not in why):
                # 130: interrupted, checkpoint written. Another error with a checkpoint and no
                # simulation fault (e.g. writing the partial outputs failed) is resumable too.
                results.append((r.name, f"interrupted (exit {rc}, checkpoint kept{': ' + why if rc != 130 else ''})"))
            else:
                prog.failed += 1
                (d / "runs" / r.name).mkdir(parents=True, exist_ok=True)
                (d / "runs" / r.name / FAILED).write_text(f"exit {rc}\n{why}\n")
                results.append((r.name, f"failed (exit {rc}: {why}; see logs/{r.name}.log)"))
                if args.keep:
                    keep_outputs(d, Path(args.keep), r.name)
                g, queue, cost_left = grow(args, d, g, queue, prog, cost_left, adaptive)  # (a fault ends a stage too)
            prog.running = len(running)
        prog.show(cost_left, jobs)
    prog.show(cost_left, jobs, force=True)
    engine.close()
    return results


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
            f"case $rc in 0|130) ;; 3) {{ echo \"exit $rc\"; grep -h 'run stopped:' {lg} | tail -n 1; }} > {fl};; "
            f"*) if [ -f {ck} ] && ! tail -n 3 {lg} | grep -q 'run stopped:'; then :; else "
            f"{{ echo \"exit $rc\"; grep -h 'run stopped:\\|error:' {lg} | tail -n 1; }} > {fl}; fi;; "
            f"esac; exit $rc; fi")


def cmd_joblist(args):
    d, g = prepare(args)
    exe = find_incline(args)
    runs = g["runs"]
    named = [(r.name, job_line(exe, r, d / "runs" / r.name, d / "logs" / f"{r.name}.log", args.checkpoint_every))
             for r in runs]
    longest = max(r.est_cpu_s() for r in runs)
    # 3x the estimate; an overrun resumes from its checkpoint on resubmission
    jobs, slurm, n = job_list.write_job_list(d, named, 3 * longest, "rheodem-sweep", "one incline run")
    print(f"wrote {jobs} ({n} runs, one incline invocation per line) and {slurm}")
    job_list.print_how_to_run(d, jobs, slurm, exe)
    q = shlex.quote
    me = f"/usr/bin/python3 {q(str(Path(__file__).resolve()))}"
    print(f"then:      {me} collect --dir {q(str(d))} && {me} figures --dir {q(str(d))}")


# ---------------------------------------------------------------------------------------------
def cmd_collect(args):
    d = sweep_dir(args)
    g = load_grid(args, d, write=False)
    collect(d, g)


# ---------------------------------------------------------------------------------------------
# Figures (figures.py)
def cmd_figures(args):
    sys.modules.setdefault("sweep", sys.modules[__name__])  # run as a script: figures.py imports this module
    from figures import cmd_figures as draw
    return draw(args)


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
    pl = sub.add_parser("plan", parents=[common], help="print the grid and its estimated cost")
    pr = sub.add_parser("run", parents=[common], help="run the missing runs (resumable)")
    pr.add_argument("--only", nargs="+", help="only runs whose name contains one of these strings")
    pr.add_argument("--retry-failed", action="store_true", help="rerun the runs that stopped on an error")
    pr.add_argument("--keep", metavar="KEEP", help="copy each finished run's small outputs (summary, profiles, "
                                                   "microscopic CSVs; no dumps, no checkpoints) to KEEP/runs/NAME/, "
                                                   "for committing; collect and figures work on --dir KEEP")
    pr.add_argument("--idle", action="store_true",
                    help="run at the lowest priority (SCHED_IDLE; started under setsid, also the session's autogroup at "
                         "nice 19), so that builds and timings beside it are not slowed")
    for p in (pl, pr):  # (plan: which checks a --grid)
        p.add_argument("--engine", choices=("subprocess", "module"), default="subprocess",
                       help="how each run is run: a process of the incline program (default), or rheodem.incline.run "
                            "in a worker process (the Python module; engines.py)")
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
