"""Job lists for GNU parallel and SLURM job arrays, shared by sweep.py and hstop.py: DIR/jobs.txt
holds one POSIX-shell line per job, DIR/slurm_array.sh runs line i as array task i.

The numbering is append-only: a list written again keeps every job at its line number (a running
SLURM array goes on reading the same job for the same task), with the line's command as it is now
written; a job no longer wanted becomes a no-op line, and new jobs are appended. Each line starts
with `: NAME;` (a shell no-op naming its job), from which the next writing reads the numbers."""
from __future__ import annotations

import os
import re
import shlex
from pathlib import Path


def write_atomic(path: Path, text: str):
    """Writes through a temporary file and a rename: a kill mid-write never leaves half a file."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def job_names(lines):
    """The job name of each line (None for a line without the `: NAME;` prefix)."""
    out = []
    for ln in lines:
        head = ln.split(";", 1)[0]
        out.append(head[2:] if head.startswith(": ") and " " not in head[2:] and ";" in ln else None)
    return out


def numbered_jobs(d: Path, named_lines):
    """The (name, line) pairs of DIR's job list after adding named_lines, append-only."""
    try:
        old = job_names((d / "jobs.txt").read_text().splitlines())
    except OSError:
        old = []
    if None in old:  # a list without names (written by hand, or by an older version): numbered anew
        print(f"note: {d / 'jobs.txt'} has lines without a job name: the list is numbered anew")
        old = []
    new = dict(named_lines)
    out = [(n, new[n] if n in new else f"true  # {n} is no longer in the list") for n in old]
    seen = set(old)
    out += [(n, ln) for n, ln in named_lines if n not in seen]
    return out


def write_job_list(d: Path, named_lines, time_limit_s: int, job_name: str, what: str):
    """Writes DIR/jobs.txt and DIR/slurm_array.sh; returns (jobs.txt, slurm_array.sh, lines).
    what: one job, in words (for the script's comment), e.g. 'one incline run'."""
    for n, _ in named_lines:
        if not re.fullmatch(r"[A-Za-z0-9_.+-]+", n):
            raise ValueError(f"job name {n!r}: letters, digits and _ . + - only (it is written into a shell line)")
    named = numbered_jobs(d, named_lines)
    (d / "logs").mkdir(parents=True, exist_ok=True)
    jobs = d / "jobs.txt"
    write_atomic(jobs, "".join(f": {n}; {ln}\n" for n, ln in named))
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
