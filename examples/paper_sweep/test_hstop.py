"""hstop.py: the bisection brackets a synthetic threshold, and the whole protocol (with a stand-in
for the incline program that stops below a known Pouliquen law) finds that law and the flow rule."""
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import hstop  # noqa: E402

A, TH1, TH2, BETA = 6.0, 20.0, 30.0, 0.136  # the stand-in's law


@pytest.mark.parametrize("threshold", [21.3, 24.0, 27.77, 29.9])
def test_bisection_brackets_the_threshold(threshold):
    history = {}
    for _ in range(40):
        st = hstop.next_step(history, 30.5, 2.0, 0.1)
        if st[0] != "run":
            break
        assert st[2] is None or history[st[2]]  # continued from a flowing state
        history[st[1]] = st[1] >= threshold
    assert st[0] == "done"
    assert st[1] - st[2] < threshold <= st[1] + st[2] + 1e-9
    assert 2 * st[2] <= 0.1 + 1e-9
    assert len(history) < 12  # a descent and a bisection, not a scan


def test_no_flow_at_the_start_is_an_error():
    assert hstop.next_step({30.0: False}, 30.0, 2.0, 0.1)[0] == "error"


STAND_IN = r'''
import json, math, os, sys
A, TH1, TH2, BETA = %r
a = sys.argv[1:]
v = lambda f: a[a.index(f) + 1]
theta, H, out = float(v("--theta")), float(v("--H")), v("--out")
if "--continue-from" in a and not os.path.isfile(v("--continue-from")):
    sys.exit(2)
t, t1, t2 = (math.tan(math.radians(x)) for x in (theta, TH1, TH2))
# stops where H < h_stop(theta) = A (t2 - t) / (t - t1)
flowing = t >= t2 or (t > t1 and H >= A * (t2 - t) / (t - t1))
# seed 2 at H = 10: the layer crystallises below the law's threshold and flows on, ordered, to 21 deg
ordered = v("--seed") == "2" and H == 10 and not flowing and theta >= 21.0
flowing = flowing or ordered
os.makedirs(out, exist_ok=True)
hs = A * (t2 - t) / (t - t1) if t1 < t < t2 else float("nan")
u = BETA * math.sqrt(9.81 * H * 1e-3) * H / hs if flowing and hs == hs else 0.0
u = 0.01 if ordered else u  # off the flow rule: a fit that took it in would miss BETA
with open(os.path.join(out, "profiles.csv"), "w") as f:
    f.write("# stand-in\nz_over_d_from_base,phi,vx_m_per_s\n-0.5,0.6,0\n")
    for k in range(int(H)):
        f.write("%%g,0.6,%%r\n" %% (k + 0.5, u))
with open(os.path.join(out, "state.ckpt"), "w") as f:
    f.write("state")
json.dump({"parameters": {"theta_deg": theta, "diameter_m": 1e-3},
           "protocol": {"interrupted": False, "state": "steady" if flowing else "arrested"},
           "results": {"H_d": H}, "structure": {"ordered": ordered}}, open(os.path.join(out, "summary.json"), "w"))
''' % ((A, TH1, TH2, BETA),)


def test_protocol_finds_the_law_and_the_flow_rule(tmp_path):
    exe = tmp_path / "incline_stand_in"
    exe.write_text("#!/usr/bin/python3\n" + STAND_IN)
    exe.chmod(0o755)
    out = tmp_path / "hstop"
    args = ["run", "--incline", str(exe), "--out", str(out), "--H", "4", "6", "10", "20", "--theta-start", "28",
            "--precision", "0.02", "-j", "2", "--seeds", "1", "2"]
    p = subprocess.run([sys.executable, str(HERE / "hstop.py"), *args], capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
    for H in (4, 6, 10, 20):
        r = json.loads((out / f"H{H}_s1" / "result.json").read_text())
        true = float(hstop.pouliquen_theta(H, A, TH1, TH2))
        assert r["status"] == "done" and abs(r["theta_stop_deg"] - true) <= r["half_width_deg"] + 1e-9
    r = json.loads((out / "H10_s2" / "result.json").read_text())
    assert abs(r["theta_stop_deg"] - 21.0) <= r["half_width_deg"] + 1e-9  # the ordered layer's own threshold
    # resumable: run again, nothing is run
    logs = {c: c.read_text() for c in out.glob("*/chain.log")}
    p = subprocess.run([sys.executable, str(HERE / "hstop.py"), *args], capture_output=True, text=True)
    assert p.returncode == 0 and {c: c.read_text() for c in out.glob("*/chain.log")} == logs
    p = subprocess.run([sys.executable, str(HERE / "hstop.py"), "fit", "--out", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    fits = json.loads((out / "fits.json").read_text())
    assert fits["ordered_left_out"] == ["H10_s2"] and fits["points"] == 7 and fits["structure_unknown"] == []
    flow_runs = [ln.split(",")[0] for ln in (out / "flow_rule.csv").read_text().splitlines()[1:]]
    th10 = float(hstop.pouliquen_theta(10, A, TH1, TH2))
    ordered_runs = [p.parent.name for p in (out / "H10_s2").glob("th*/summary.json")
                    if float(p.parent.name[2:]) < th10]
    assert ordered_runs and not any(f"H10_s2/{r}" in flow_runs for r in ordered_runs)  # the ordered flow is left out
    assert any(r.startswith("H10_s2/") for r in flow_runs)  # its disordered runs above the threshold stay
    table = (out / "hstop.csv").read_text().splitlines()
    assert table[0].endswith(",ordered") and sum(ln.startswith("10,2,") and ln.endswith(",1") for ln in table) == 1
    po = fits["pouliquen"]
    assert po["A"][0] == pytest.approx(A, rel=0.05)
    assert po["theta1_deg"][0] == pytest.approx(TH1, abs=0.2)
    assert po["theta2_deg"][0] == pytest.approx(TH2, abs=0.2)
    fr = fits["flow_rule"]
    assert fr["beta"][0] == pytest.approx(BETA, rel=0.05) and abs(fr["c"][0]) < 0.02
    assert (out / "hstop.png").stat().st_size > 1000 and (out / "hstop.pdf").read_bytes()[:4] == b"%PDF"


@pytest.mark.parametrize("flags", [["--theta", "3"], ["--theta=3"], ["--config", "run.toml"]])
def test_flags_that_the_protocol_sets_are_refused(tmp_path, flags):
    p = subprocess.run([sys.executable, str(HERE / "hstop.py"), "run", "--incline", "/bin/true", "--out",
                        str(tmp_path / "x"), "--", *flags], capture_output=True, text=True)
    assert p.returncode == 2 and flags[0].split("=")[0] in p.stderr and not (tmp_path / "x").exists()


def test_joblist_runs_each_chain_and_resumes(tmp_path):
    exe = tmp_path / "incline_stand_in"
    exe.write_text("#!/usr/bin/python3\n" + STAND_IN)
    exe.chmod(0o755)
    out = tmp_path / "hstop"
    common = ["--incline", str(exe), "--out", str(out), "--H", "4", "10", "--seeds", "1", "3", "--theta-start", "28",
              "--precision", "0.05"]
    p = subprocess.run([sys.executable, str(HERE / "hstop.py"), "joblist", *common, "--", "--lx", "7"],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    lines = (out / "jobs.txt").read_text().splitlines()
    assert [ln.split(";")[0] for ln in lines] == [": H4_s1", ": H4_s3", ": H10_s1", ": H10_s3"]
    assert "#SBATCH --array=1-4" in (out / "slurm_array.sh").read_text()
    for ln in lines:  # as GNU parallel or a SLURM task would: each line alone, through a shell
        assert subprocess.run(["bash", "-c", ln]).returncode == 0
    for H in (4, 10):
        true = float(hstop.pouliquen_theta(H, A, TH1, TH2))
        for seed in (1, 3):
            r = json.loads((out / f"H{H}_s{seed}" / "result.json").read_text())
            assert r["status"] == "done" and abs(r["theta_stop_deg"] - true) <= r["half_width_deg"] + 1e-9
    log = (out / "H10_s3" / "chain.log").read_text()
    assert "--lx 7" in log and "--seed 3" in log  # the flags after -- reach every run
    # a line run again finds its chain finished and starts nothing; the task script runs its line
    env = dict(os.environ, SLURM_ARRAY_TASK_ID="4")  # line 4: H10_s3
    assert subprocess.run(["bash", str(out / "slurm_array.sh")], env=env, capture_output=True).returncode == 0
    assert (out / "H10_s3" / "chain.log").read_text() == log
