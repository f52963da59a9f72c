"""examples/python/angle_scan.py: a study as a Python loop (a process pool of rheodem.incline.run
calls) runs, keeps the first angle's state and starts the others from it."""
import json
import os
import subprocess
import sys
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "python" / "angle_scan.py"


def test_angle_scan_small(tmp_path):
    out = tmp_path / "scan"
    p = subprocess.run([sys.executable, str(EXAMPLE), "--small", "--out", str(out), "--angles", "22", "26"],
                       capture_output=True, text=True, env=dict(os.environ))
    assert p.returncode == 0, p.stderr
    rows = [line.split() for line in p.stdout.splitlines()[1:]]
    assert [float(r[0]) for r in rows] == [22, 24, 26]
    state = str(out / "theta_24" / "state.ckpt")
    steps = {}
    for t in (22, 24, 26):
        s = json.loads((out / ("theta_%d" % t) / "summary.json").read_text())
        assert s["parameters"]["theta_deg"] == t
        steps[t] = s["performance"]["steps"]
        assert s["protocol"]["continued_from"] == (None if t == 24 else os.path.abspath(state))
    assert steps[22] < steps[24] and steps[26] < steps[24]  # no fill, settling or tilt of their own
