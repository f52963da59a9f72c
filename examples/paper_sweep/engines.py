"""How sweep.py runs one grid point: the engines.

    SubprocessEngine  a process of the incline program (`incline ARGS --out DIR`)
    ModuleEngine      rheodem.incline.run(**keywords) in a worker process of its own (a
                      concurrent.futures.ProcessPoolExecutor of one worker per run)

Both give the program the same arguments (the module engine as keywords: flag --x-y is x_y), so
they write the same run directory (summary.json, profiles.csv, checkpoint.ckpt, ...) and a log
of the same lines (what was started, the program's error lines, the exit status), continue a run from its checkpoint
the same way (--restart, restart=), and report the program's exit status: 0 finished, 130
interrupted with a checkpoint, 2 bad input, 3 the simulation stopped, other values an error.
A run that crashes its process (a fault in C++) ends only that process: the driver reads it as
a failed or a resumable run, as it reads a killed incline.

Each module run has a pool of its own because a worker that dies breaks its whole pool: every
run in it would end with BrokenProcessPool, and none could tell whose run it was.
"""
from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
import re
import shlex
import signal
import subprocess
import sys
import time
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

import user_grid

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]


def common_args(checkpoint_every: float, extra=()) -> list:
    """The arguments the sweep gives every run."""
    return ["--quiet", "--no-plots", "--threads", "1", "--checkpoint-every", f"{checkpoint_every:g}", *extra]


def run_args(run, rd: Path, status: str, checkpoint_every: float, extra=()) -> list:
    """The program's arguments for a run in rd: a restart from its checkpoint, or a fresh run."""
    if status == "checkpoint":
        return ["--restart", str(rd / "checkpoint.ckpt"), *common_args(checkpoint_every, extra)]
    return [*run.incline_args(), "--out", str(rd), "--overwrite", *common_args(checkpoint_every, extra)]


class Job:
    """One run under way: its log (an open file) and what the engine needs to follow it."""

    def __init__(self, log: Path, header: str):
        self.log = open(log, "a")
        self.log.write(header + "\n")
        self.log.flush()
        self.t0 = time.time()

    def end(self, rc: int) -> int:
        self.log.write(f"# exit status {rc} after {time.time() - self.t0:.1f} s\n")
        self.log.close()
        return rc


def header(status: str, command: str) -> str:
    """The log line that opens an attempt (sweep.last_error reads a log from the last one)."""
    what = "restart from checkpoint" if status == "checkpoint" else "start"
    return f"# {time.strftime('%Y-%m-%d %H:%M:%S')} {what} ({status}): {command}"


class SubprocessEngine:
    name = "subprocess"

    def __init__(self, exe: Path, checkpoint_every: float, extra=()):
        self.exe, self.checkpoint_every, self.extra = exe, checkpoint_every, list(extra)

    def describe(self) -> str:
        return f"incline {self.exe}"

    def command(self, run, rd: Path, status: str) -> list:
        return [str(self.exe), *run_args(run, rd, status, self.checkpoint_every, self.extra)]

    def start(self, run, rd: Path, status: str, log: Path) -> Job:
        cmd = self.command(run, rd, status)
        job = Job(log, header(status, shlex.join(cmd)))
        # its own process group, so that a Ctrl-C in the terminal reaches the driver alone, which
        # passes it on; not a setsid of its own, whose new autogroup would run at nice 0 and take a
        # full share of the cores from a background driver (sweep.py run --idle)
        job.process = subprocess.Popen(cmd, stdout=job.log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                       process_group=0)
        return job

    def poll(self, job: Job):
        rc = job.process.poll()
        return None if rc is None else job.end(rc)

    def interrupt(self, job: Job):
        """Asks the run to stop: incline writes a checkpoint and exits with 130."""
        try:
            job.process.send_signal(signal.SIGTERM)
        except ProcessLookupError:
            pass

    def close(self):
        pass


# ---------------------------------------------------------------------------------------------
def import_rheodem():
    """The rheodem module: from the Python path, else the build tree's (build/python/rheodem_module)."""
    try:
        import rheodem
    except ImportError:
        built = REPO / "build" / "python" / "rheodem_module"
        if not built.is_dir():
            raise
        sys.path.insert(0, str(built))  # (spawned workers get the driver's sys.path)
        import rheodem
    return rheodem


def keywords_of(args: list, switches) -> dict:
    """The program's arguments as rheodem.incline.run's keywords, in their order (--no-plots is
    plots=False, another switch True, every value a string as on a command line)."""
    kw, k = {}, 0
    while k < len(args):
        key = args[k][2:].replace("-", "_")
        if key == "no_plots":
            kw["plots"] = False
            k += 1
        elif key in switches:
            kw[key] = True
            k += 1
        else:
            kw[key] = args[k + 1]
            k += 2
    return kw


class ModuleChecks:
    """rheodem.incline's checks of a grid (user_grid.runs_of): its keywords and its parser."""

    def __init__(self):
        self.rheodem = import_rheodem()
        self.values, self.switches = self.rheodem.incline.keywords

    def keywords(self) -> set:
        return (set(self.values) | set(self.switches) | {"no_plots"}) - {"plots"}

    def refusal(self, args: list) -> str:
        try:
            self.rheodem.incline.check(**keywords_of(args, self.switches))
        except (self.rheodem.ParameterError, TypeError) as e:
            return str(e)
        return ""


class ModuleEngine:
    name = "module"

    def __init__(self, checkpoint_every: float, extra=()):
        self.checkpoint_every, self.extra = checkpoint_every, list(extra)
        self.rheodem = import_rheodem()
        self.switches = self.rheodem.incline.keywords[1]
        self.context = multiprocessing.get_context("spawn")  # a fresh interpreter: no threads forked
        self.pids = self.context.SimpleQueue()  # (log path, pid) from each worker as it starts
        self.jobs = {}  # log path -> Job

    def describe(self) -> str:
        return f"rheodem.incline.run ({self.rheodem.__file__}) in worker processes"

    def keywords(self, run, rd: Path, status: str) -> dict:
        return keywords_of(run_args(run, rd, status, self.checkpoint_every, self.extra), self.switches)

    def start(self, run, rd: Path, status: str, log: Path) -> Job:
        kw = self.keywords(run, rd, status)
        job = Job(log, header(status, "rheodem.incline.run(" + ", ".join(f"{k}={v!r}" for k, v in kw.items()) + ")"))
        job.key, job.pid, job.stop = str(log), None, False
        job.pool = concurrent.futures.ProcessPoolExecutor(max_workers=1, mp_context=self.context,
                                                          initializer=_worker_start, initargs=(self.pids, job.key))
        job.future = job.pool.submit(_worker_run, kw)
        self.jobs[job.key] = job
        return job

    def _take_pids(self):
        while not self.pids.empty():
            key, pid = self.pids.get()
            job = self.jobs.get(key)
            if job:
                job.pid = pid
                if job.stop:  # asked to stop before its worker was known
                    self._signal(job)

    def poll(self, job: Job):
        self._take_pids()
        if not job.future.done():
            return None
        try:
            rc = job.future.result()
        except BrokenProcessPool as e:
            # the worker died (a crash in C++, a kill): what it left on disk says the rest
            rc = 130 if job.stop else 1
            job.log.write(f"incline: error: the worker process of rheodem.incline.run died ({e})\n")
        job.pool.shutdown(wait=True)
        del self.jobs[job.key]
        return job.end(rc)

    def _signal(self, job: Job):
        try:
            os.kill(job.pid, signal.SIGTERM)
        except ProcessLookupError:
            pass

    def interrupt(self, job: Job):
        """Asks the run to stop (called from a signal handler: no locks taken here). The worker's
        run writes a checkpoint and returns 130; a worker not started yet does not start the run."""
        job.stop = True
        if job.pid is not None:
            self._signal(job)

    def close(self):
        for job in list(self.jobs.values()):
            job.pool.shutdown(wait=True)


def _module_needed(e: ImportError):
    return SystemExit(f"sweep: engine module: {e} (build it: cmake --build build --target rheodem_python; "
                      "or put its directory on PYTHONPATH)")


def checks(engine: str, find_exe):
    """What checks a grid's runs (user_grid.runs_of): the module for engine "module", else the
    program (find_exe() finds it)."""
    if engine == "module":
        try:
            return ModuleChecks()
        except ImportError as e:
            raise _module_needed(e)
    return user_grid.ProgramChecks(find_exe())


def make(engine: str, find_exe, checkpoint_every: float, extra=()):
    """The engine of that name ("subprocess" or "module")."""
    if engine == "module":
        try:
            return ModuleEngine(checkpoint_every, extra)
        except ImportError as e:
            raise _module_needed(e)
    return SubprocessEngine(find_exe(), checkpoint_every, extra)


# ---------------------------------------------------------------------------------------------
# In the worker process
_stop = {"requested": False}


def _worker_start(pids, key: str):
    """The worker's output goes to the run's log, as a subprocess's does; Ctrl-C in the terminal is
    left to the driver (which passes it on as SIGTERM); a SIGTERM before the run starts keeps it
    from starting, one during the run makes it write its checkpoint (the program's own handler)."""
    log = os.open(key, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    os.dup2(log, 1)
    os.dup2(log, 2)
    os.close(log)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, lambda *_: _stop.update(requested=True))
    pids.put((key, os.getpid()))


def _worker_run(kw: dict) -> int:
    """One rheodem.incline.run; the program's exit status."""
    if _stop["requested"]:
        print("incline: interrupted before the run started", file=sys.stderr, flush=True)
        return 130
    rheodem = import_rheodem()
    try:
        rheodem.incline.run(**kw)
        return 0
    except KeyboardInterrupt:  # stopped with a checkpoint (the program printed where)
        return 130
    except rheodem.incline.RunError as e:  # the program printed its error lines
        m = re.match(r"incline exited with status (-?\d+)", str(e))
        return int(m.group(1)) if m else 1
    except (rheodem.ParameterError, TypeError) as e:
        print(f"incline: error: {e}", file=sys.stderr, flush=True)
        return 2
    except Exception as e:  # noqa: BLE001 (any other error is the run's, never the driver's)
        print(f"incline: error: {type(e).__name__}: {e}", file=sys.stderr, flush=True)
        return 1
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
