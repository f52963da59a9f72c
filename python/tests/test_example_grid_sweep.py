"""examples/python/grid_sweep.py: a grid written as a Python list runs through the sweep driver's
module engine, prints each run, and run again recomputes nothing."""
import json
import os
import subprocess
import sys
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "python" / "grid_sweep.py"


def test_grid_sweep_small(tmp_path):
    d = tmp_path / "grid"
    cmd = [sys.executable, str(EXAMPLE), "--small", "--dir", str(d), "--angles", "22", "26", "--restitution", "0.7"]
    p = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ))
    assert p.returncode == 0, p.stderr
    rows = {r[0]: r for r in (line.split() for line in p.stdout.splitlines()[1:])}
    assert len(rows) == 2
    for name, row in rows.items():
        s = json.loads((d / "runs" / name / "summary.json").read_text())
        assert not s["protocol"]["interrupted"] and s["parameters"]["restitution"] == 0.7  # the extra flag arrived
        assert row[1] == s["protocol"]["state"] and f"_th{s['parameters']['theta_deg']:g}_" in name
    assert sorted(json.loads(f.read_text())["parameters"]["theta_deg"] for f in (d / "runs").glob("*/summary.json")) \
        == [22, 26]
    summaries = sorted((d / "runs").glob("*/summary.json"))
    before = {f: f.stat().st_mtime_ns for f in summaries}
    p = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ))
    assert p.returncode == 0 and "2 already finished, 0 to run" in p.stderr, p.stderr
    assert {f: f.stat().st_mtime_ns for f in summaries} == before
