"""Job lists for GNU parallel and SLURM job arrays, shared by sweep.py and hstop.py: DIR/jobs.txt
holds one POSIX-shell line per job, DIR/slurm_array.sh runs line i as array task i.

The numbering is append-only: a list written again keeps its lines at their numbers (a running
SLURM array goes on reading the same line for the same task), a job no longer wanted becomes a
no-op line, and new jobs are appended. The job names of the lines are kept in DIR/jobs.names."""
from __future__ import annotations

import os
import shlex
from pathlib import Path


def write_atomic(path: Path, text: str):
    """Writes through a temporary file and a rename: a kill mid-write never leaves half a file."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def numbered_jobs(d: Path, named_lines):
    """The (name, line) pairs of DIR's job list after adding named_lines, append-only."""
    jobs, names = d / "jobs.txt", d / "jobs.names"
    try:
        old_lines = jobs.read_text().splitlines()
        old_names = names.read_text().splitlines()
    except OSError:
        old_lines, old_names = [], []
    if len(old_lines) != len(old_names):
        old_lines, old_names = [], []  # not a list written with its names: numbered anew
    new = dict(named_lines)
    out = [(n, ln if n in new else f": {n} is no longer in the list") for n, ln in zip(old_names, old_lines)]
    seen = set(old_names)
    out += [(n, ln) for n, ln in named_lines if n not in seen]
    return out


def write_job_list(d: Path, named_lines, time_limit_s: int, job_name: str, what: str):
    """Writes DIR/jobs.txt, DIR/jobs.names and DIR/slurm_array.sh; returns (jobs.txt, slurm_array.sh, lines).
    what: one job, in words (for the script's comment), e.g. 'one incline run'."""
    named = numbered_jobs(d, named_lines)
    (d / "logs").mkdir(parents=True, exist_ok=True)
    jobs = d / "jobs.txt"
    write_atomic(jobs, "\n".join(ln for _, ln in named) + "\n")
    write_atomic(d / "jobs.names", "\n".join(n for n, _ in named) + "\n")
    t = max(600, int(time_limit_s))
    slurm = d / "slurm_array.sh"
    write_atomic(slurm, f"""#!/bin/bash
# SLURM job array for {d}: task i runs line i of jobs.txt ({what}).
# Submit: sbatch {slurm}          (resubmitting continues interrupted jobs from their checkpoints)
#SBATCH --job-name={job_name}
#SBATCH --array=1-{len(named)}
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time={t // 3600:02d}:{(t % 3600) // 60:02d}:{t % 60:02d}
#SBATCH --signal=B:TERM@120
#SBATCH --output={d}/logs/slurm-%A_%a.out
line=$(sed -n "${{SLURM_ARRAY_TASK_ID}}p" {shlex.quote(str(jobs))})
[ -n "$line" ] || {{ echo "no line $SLURM_ARRAY_TASK_ID in jobs.txt"; exit 1; }}
# 120 s before the time limit SLURM sends TERM to this shell: pass it on, so the runs checkpoint.
bash -c "$line" &
child=$!
trap 'pkill -TERM -P $child; kill -TERM $child 2>/dev/null' TERM
wait $child
rc=$?
if kill -0 $child 2>/dev/null; then wait $child; rc=$?; fi
exit $rc
""")
    slurm.chmod(0o755)
    return jobs, slurm, len(named)


def print_how_to_run(d: Path, jobs: Path, slurm: Path, exe: Path):
    q = shlex.quote
    log = q(str(d / "parallel.joblog"))
    print("run the job list with GNU parallel (each line skips finished work and continues from a checkpoint):")
    print(f"  local:   nice parallel --jobs {os.cpu_count() or 1} --eta --joblog {log} < {q(str(jobs))}")
    print(f"  hosts:   parallel --sshlogin 8/host1,8/host2,: --eta --joblog {log} < {q(str(jobs))}")
    print(f"           (or --sshloginfile hosts.txt; needs {d} and {exe} at the same paths on every host, "
          "e.g. a shared file system)")
    print(f"  SLURM:   sbatch {q(str(slurm))}")
