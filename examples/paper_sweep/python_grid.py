"""A sweep's grid given from Python as a list: sweep.run_grid(runs, dir, jobs=1, engine="subprocess").

    import sys; sys.path.insert(0, "examples/paper_sweep"); import sweep
    summaries = sweep.run_grid([{"friction": "frictional", "H": 20, "theta": t} for t in (22, 24, 26)],
                               "out/my_sweep", jobs=2, engine="module")

Each run object is what a grid file's runs hold (user_grid.py): friction, H and theta, the other
keys of sweep.Run, and any incline flag as a keyword. The list is checked as a grid file is, before
anything runs. With engine="module" each run is rheodem.incline.run in a worker process
(engines.py); the script calling run_grid must then guard its top level with
`if __name__ == "__main__":`, as every user of a process pool does (the workers import it).
"""
from __future__ import annotations

import argparse
import json

import sweep
import user_grid

GridError = user_grid.GridError


def run_grid(runs: list, dir, jobs: int = 1, engine: str = "subprocess", incline=None, checkpoint_every: float = 120.0,
             description: str = "a grid from Python", stop_at_step: int = 0) -> dict:
    """Runs the runs in the sweep directory dir as `sweep.py run --grid FILE --dir DIR -j JOBS
    --engine ENGINE` runs those of FILE: finished runs are not run again, interrupted ones continue
    from their checkpoints (a stop with Ctrl-C or SIGTERM leaves checkpoints; call again to go on).

    runs: a non-empty list of dicts, e.g. {"friction": "frictional", "H": 20, "theta": 24,
    "restitution": 0.6}. A bad one raises GridError naming it (runs[k]) and its key or value.
    engine: "subprocess" (the incline program: incline=PATH, else found as `sweep.py run` finds it)
    or "module" (rheodem.incline.run in a worker process per run, jobs at a time).
    checkpoint_every: s of wall time between checkpoints; stop_at_step: stop every run at that step
    (with a checkpoint), for tests.

    Returns {name: the run's summary.json as a dict, or None where it has none}, in the grid's
    order; a finished run's summary has "interrupted": false under "protocol". The grid is stored
    in dir (sweep.json): `sweep.py collect --dir DIR` and `figures` work on it afterwards."""
    if engine not in ("subprocess", "module"):
        raise ValueError(f"run_grid: engine = {engine!r}; allowed: 'subprocess', 'module'")
    if not isinstance(runs, list) or not runs:
        raise GridError("run_grid: runs: expected a non-empty list of run objects (dicts)")
    args = argparse.Namespace(dir=str(dir), grid=None, scale=None, incline=incline and str(incline), jobs=jobs,
                              engine=engine, checkpoint_every=checkpoint_every, stop_at_step=stop_at_step, only=None,
                              retry_failed=False, keep=None)
    g = {"scale": "grid", "description": description,
         "runs": user_grid.runs_of(runs, lambda k: f"runs[{k}]", sweep.grid_checks(args), sweep.Run)}
    d = sweep.sweep_dir(args)
    sweep.store_grid(d, g)
    for sub in ("runs", "logs"):
        (d / sub).mkdir(parents=True, exist_ok=True)
    sweep.run_batch(args, d, g, sweep.make_engine(args))
    summaries = {}
    for r in g["runs"]:
        f = d / "runs" / r.name / "summary.json"
        summaries[r.name] = json.loads(f.read_text()) if f.is_file() else None
    return summaries
