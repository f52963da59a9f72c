"""A user-written grid for sweep.py (--grid FILE): a JSON file

    {"description": "what the grid is for",
     "runs": [{"friction": "frictional", "H": 20, "theta": 24},
              {"friction": "frictionless", "H": 20, "theta": 16, "poly": 0.05, "dt": 1e-5, "contact": "consistent"}]}

Each run takes the keys of sweep.Run (friction, H and theta required; mu_s, mu_r, lx, ly, measure,
max_transient, tilt_duration, seed, series, poly optional, with the defaults below) and any other
incline flag, written as its keyword (the flag without "--", '-' as '_': "dt", "restitution",
"polydispersity_shape", "contact", "corr_every", "blocks", ...), passed on as --flag VALUE; true
gives a flag that takes no value. Unknown keys, flags the sweep sets itself, values the incline
refuses (checked by its own parser) and runs of the same name are refused before anything runs,
naming the run and the key. The same list of run objects can be given from Python
(sweep.run_grid), and is checked the same way.
"""
from __future__ import annotations

import hashlib
import json
import subprocess
from pathlib import Path

# the sweep's defaults where a user grid is silent
DEFAULTS = {"lx": 20.0, "ly": 20.0, "measure": 1.0, "max_transient": 20.0, "tilt_duration": 0.3, "seed": 1,
            "series": ["main"], "poly": 0.0}
RUN_KEYS = {"friction", "mu_s", "mu_r", "H", "theta", "lx", "ly", "measure", "max_transient", "tilt_duration", "seed",
            "series", "poly"}
# set by the sweep for every run (or the run's own identity): not for a grid to give
SWEEP_FLAGS = {"out", "restart", "continue_from", "quiet", "no_plots", "threads", "checkpoint_every", "overwrite",
               "stop_at_step", "help", "keep_state", "export_liggghts", "export_lammps"}
# the sweep's own keys stand for these flags
RUN_FLAGS = {"friction", "mu_s", "mu_r", "H", "theta", "lx", "ly", "measure", "max_transient", "tilt_duration", "seed",
             "polydispersity"}


class GridError(Exception):
    pass


class ProgramChecks:
    """The incline program's own checks of a grid: its flags (`incline --help`) and its parser."""

    def __init__(self, exe: Path):
        self.exe = exe

    def keywords(self) -> set:
        """The flags `incline --help` lists, as keywords."""
        text = subprocess.run([str(self.exe), "--help"], capture_output=True, text=True, check=True).stdout
        flags = {w.split()[0].rstrip(",") for w in text.split("--")[1:] if w.split()}
        return {f.replace("-", "_") for f in flags if f and f[0].isalpha()}

    def refusal(self, args: list) -> str:
        """Why the program refuses these arguments ('' if it takes them): it parses, then stops at --help."""
        p = subprocess.run([str(self.exe), *args, "--help"], capture_output=True, text=True)
        return "" if p.returncode == 0 else (p.stderr.strip().splitlines() or ["refused by incline"])[0]


def option_args(options: dict) -> list:
    """--flag VALUE for each extra option, in key order (true: the flag alone)."""
    out = []
    for k in sorted(options):
        v = options[k]
        flag = "--" + k.replace("_", "-")
        if v is True:
            out.append(flag)
        else:
            out += [flag, repr(v) if isinstance(v, float) else str(v)]  # (repr: the shortest exact form)
    return out


def options_tag(options: dict) -> str:
    """A short, stable tag of the extra options for the run's name ('' without any)."""
    if not options:
        return ""
    return "_o" + hashlib.sha1(json.dumps(options, sort_keys=True).encode()).hexdigest()[:8]


def load(path: Path, checks, run_type) -> dict:
    """The grid in path as sweep.py's grids are: {"scale", "description", "runs"} (checks:
    ProgramChecks or the module engine's; run_type: sweep.Run)."""
    try:
        js = json.loads(Path(path).read_text())
    except (OSError, ValueError) as e:
        raise GridError(f"--grid {path}: {e}")
    if not isinstance(js, dict) or not isinstance(js.get("runs"), list) or not js["runs"]:
        raise GridError(f"--grid {path}: expected an object with a non-empty list \"runs\"")
    runs = runs_of(js["runs"], lambda k: f"--grid {path}: run {k}", checks, run_type)
    return {"scale": "grid", "description": str(js.get("description", f"user grid {path}")), "runs": runs}


def runs_of(specs: list, where, checks, run_type) -> list:
    """The runs of a grid's list of run objects, each checked before anything runs; where(k) names
    run k in an error."""
    allowed = checks.keywords() - SWEEP_FLAGS - {"no_plots", "config", "version"}
    runs, names = [], {}
    for k, spec in enumerate(specs):
        where_k = where(k)
        if not isinstance(spec, dict):
            raise GridError(f"{where_k}: expected an object of keys and values")
        for req in ("friction", "H", "theta"):
            if req not in spec:
                raise GridError(f"{where_k}: missing \"{req}\"")
        kw = dict(DEFAULTS)
        frictional = spec["friction"] == "frictional"
        kw.update({"mu_s": 0.5 if frictional else 0.0, "mu_r": 0.01 if frictional else 0.0})
        options = {}
        for key, value in spec.items():
            if key in RUN_KEYS:
                kw[key] = value
            elif key in SWEEP_FLAGS:
                raise GridError(f"{where_k}: \"{key}\" is set by the sweep itself, not by a grid")
            elif key in RUN_FLAGS or key not in allowed:
                raise GridError(f"{where_k}: unknown key \"{key}\" (the run keys {', '.join(sorted(RUN_KEYS))}, or an "
                                f"incline flag as a keyword: {', '.join(sorted(allowed - RUN_FLAGS))})")
            elif isinstance(value, bool) and not value:
                continue  # a flag switched off: not given
            elif not isinstance(value, (int, float, str, bool)):
                raise GridError(f"{where_k}: \"{key}\" must be a number, a string or true")
            else:
                options[key] = value
        kw["options"] = options
        try:
            r = run_type(**kw)
        except TypeError as e:
            raise GridError(f"{where_k}: {e}")
        # the program's own checks of every value, before anything runs
        why = checks.refusal(r.incline_args())
        if why:
            raise GridError(f"{where_k}: {why}")
        if r.name in names:
            raise GridError(f"{where_k}: the same run as run {names[r.name]} ({r.name})")
        names[r.name] = k
        runs.append(r)
    return runs
