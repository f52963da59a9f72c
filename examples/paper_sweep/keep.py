"""`sweep.py run --keep DIR`: each finished (or failed) run's small outputs copied to DIR, and
copied back to a sweep directory that lacks them, so that committed runs survive a new machine."""
from __future__ import annotations

import os
from pathlib import Path

from collect import FAILED, run_status

KEPT_OUTPUTS = ("summary.json", "profiles.csv", "slabs_microscopic.csv", "msd.csv", "vacf.csv", "layering.csv",
                "timeseries.csv")  # a finished run's small outputs: what `run --keep` copies (no dumps, no checkpoints)


def summary_last():
    """The kept outputs with summary.json last: it is what marks a run finished. A failed run's
    FAILED file (its exit status and message; with the partial outputs a fault writes) is kept too,
    so that a kept grid shows its faults and a fresh machine does not rerun them."""
    return sorted(list(KEPT_OUTPUTS) + [FAILED], key=lambda f: f == "summary.json")


def keep_outputs(d: Path, keep: Path, name: str):
    """Copies a finished run's small outputs and the grid to keep/ (each file through a temporary
    file and a rename, so an interrupted copy never leaves a half file), so that `collect` and
    `figures --dir keep` work from them."""
    for src, dest in [(d / "sweep.json", keep / "sweep.json")] + \
            [(d / "runs" / name / f, keep / "runs" / name / f) for f in summary_last()]:
        if src.is_file():
            dest.parent.mkdir(parents=True, exist_ok=True)
            tmp = dest.with_name(dest.name + ".tmp")
            tmp.write_bytes(src.read_bytes())
            os.replace(tmp, dest)


def sync_kept(d: Path, keep: Path):
    """Before a run: a finished run missing in KEEP is kept now; one kept in KEEP but missing in the
    sweep directory (a new machine, a fresh out/) is copied back, so it counts as finished."""
    names = set()
    for top in (d / "runs", keep / "runs"):
        if top.is_dir():
            names |= {p.name for p in top.iterdir() if p.is_dir()}
    for n in sorted(names):
        here, kept = run_status(d / "runs" / n), run_status(keep / "runs" / n)
        if here in ("done", "failed") and kept != here:
            keep_outputs(d, keep, n)
        elif kept in ("done", "failed") and here not in ("done", "failed", "checkpoint"):
            for f in summary_last():
                if (keep / "runs" / n / f).is_file():
                    (d / "runs" / n).mkdir(parents=True, exist_ok=True)
                    (d / "runs" / n / f).write_bytes((keep / "runs" / n / f).read_bytes())
