#!/usr/bin/python3
"""shear_sweep.py on a stand-in for plane_shear with a known friction law: every run once, a
second sweep reruns nothing, an interrupted run (a directory without summary.json) is run again,
a directory holding a run of other parameters is refused, the CSV holds the runs' values, the fits
give back the law's parameters, the figure is written (PNG and PDF), a run not sheared and the
monodisperse frictionless series are left out of the fits, and a failed run is reported and left
out while the others run."""
import argparse
import csv
import json
import os
import stat
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ap = argparse.ArgumentParser()
ap.add_argument("--fit-tool", required=True)
a = ap.parse_args()

# The stand-in: I = 0.1 V, mu = 0.3 + 0.2 / (1 + 0.25 / I) (frictional) or 0.1 + ... (frictionless),
# phi = 0.6 - 0.2 I; one line appended to calls.txt per run.
STUB = r'''#!/usr/bin/python3
import json, os, sys
a = {}
args = sys.argv[1:]
k = 0
while k < len(args):
    if args[k] in ("--quiet", "--overwrite"):
        k += 1
        continue
    a[args[k]] = args[k + 1]
    k += 2
out = a["--out"]
os.makedirs(out, exist_ok=True)
with open(os.path.join(os.path.dirname(os.path.dirname(out)), "calls.txt"), "a") as f:
    f.write(out + "\n")
v, mu_s = float(a["--V"]), float(a["--mu-s"])
if v == 10 and mu_s == 0 and os.environ.get("STUB_FAIL"):
    sys.exit("plane_shear: run stopped: overlap")  # exit 1, as a run that stops
i = 0.1 * v
mu = (0.3 if mu_s > 0 else 0.1) + 0.2 / (1 + 0.25 / i)
res = {"mu": mu, "mu_error": 1e-3, "phi": 0.6 - 0.2 * i, "phi_error": 1e-3, "I": i, "I_error": 1e-3 * i,
       "wall_mu": mu, "wall_mu_error": 1e-3, "gammadot_per_s": 60 * v, "P_bulk_Pa": float(a["--P"]), "gap_d": 9.9,
       "slip_bottom_over_V": 0.5 if v == 0.01 else 0.1, "slip_top_over_V": 0.45 if v == 0.01 else 0.12,
       "wall_force_over_PA": 1.0}
par = {"pressure_Pa": float(a["--P"]), "velocity_m_per_s": v, "lx_d": float(a["--lx"]), "ly_d": float(a["--ly"]),
       "H_d": float(a["--H"]), "transient_strain": float(a["--transient-strain"]), "ramp_strain": float(a["--ramp-strain"]),
       "measure_strain": float(a["--measure-strain"]), "blocks": int(a["--blocks"]), "mu_s": mu_s,
       "mu_r": float(a["--mu-r"]), "polydispersity": float(a["--polydispersity"]), "seed": int(a["--seed"])}
json.dump({"parameters": par, "system": {"mobile_grains": 100}, "results": res, "run": {"steps": 1000, "wall_s": 0.01}},
          open(os.path.join(out, "summary.json"), "w"))
'''

failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


with tempfile.TemporaryDirectory() as t:
    t = Path(t)
    stub = t / "plane_shear_stub"
    stub.write_text(STUB)
    stub.chmod(stub.stat().st_mode | stat.S_IXUSR)
    out = t / "sweep"
    V = ["0.05", "0.1", "0.3", "1", "3", "10"]
    base = [sys.executable, str(HERE / "shear_sweep.py"), "--exe", str(stub), "--fit-tool", a.fit_tool, "--out", str(out),
            "--nice", "0", "--series", "frictional", "frictionless_p5", "--V", *V]

    def sweep(*extra):
        p = subprocess.run(base + list(extra), capture_output=True, text=True)
        return p.returncode, p.stdout + p.stderr

    def calls():
        f = out / "calls.txt"
        return f.read_text().splitlines() if f.is_file() else []

    rc, log = sweep()
    check(rc == 0, "the sweep runs" + ("" if rc == 0 else ": " + log[-400:]))
    check(len(calls()) == 12 and len(set(calls())) == 12, f"each of 6 V x 2 series run once ({len(calls())} runs)")
    check((out / "runs" / "fl_p5_V0.3" / "summary.json").is_file(), "the polydisperse series' runs are named fl_p5_V...")
    rows = list(csv.DictReader(open(out / "results.csv")))
    check(len(rows) == 12, "results.csv has one row per run")
    r = next(r for r in rows if r["name"] == "fr_V1")
    check(abs(float(r["I"]) - 0.1) < 1e-12 and abs(float(r["mu"]) - (0.3 + 0.2 / 3.5)) < 1e-12, "fr_V1: the run's I and mu")
    check(r["series"] == "frictional" and float(r["mu_s"]) == 0.5, "fr_V1: its series and mu_s")
    fits = json.load(open(out / "fits.json"))["fits"]
    for series, mu_s in (("frictional", 0.3), ("frictionless_p5", 0.1)):
        f = fits[f"mu_{series}_jop"]
        p = {k: v["value"] for k, v in f["params"].items()}
        check(f["ok"] and abs(p["mu_s"] - mu_s) < 1e-4 and abs(p["mu_2"] - mu_s - 0.2) < 1e-4 and abs(p["I0"] - 0.25) < 1e-3,
              f"{series}: mu_s + (mu_2 - mu_s) / (1 + I0 / I) gives back {mu_s}, {mu_s + 0.2}, 0.25 ({p})")
        f = fits[f"phi_{series}_linear"]
        check(f.get("ok") and abs(f["params"]["slope"]["value"] + 0.2) < 1e-6, f"{series}: phi linear, slope -0.2")
        check(fits[f"mu_{series}_above"].get("ok") is True, f"{series}: mu_c + A I^gamma fitted")
    check((out / "mu_phi_I.png").stat().st_size > 1000 and (out / "mu_phi_I.pdf").stat().st_size > 1000, "PNG and PDF written")

    n = len(calls())
    rc, log = sweep()
    check(rc == 0 and len(calls()) == n and log.count("done before, kept") == 12, "a second sweep reruns nothing")
    os.remove(out / "runs" / "fl_p5_V0.3" / "summary.json")  # as a run killed before its end leaves it
    rc, log = sweep()
    check(rc == 0 and calls()[n:] == [str(out / "runs" / "fl_p5_V0.3")], "an interrupted run is run again, and only it")
    # a run that fails is reported, left out of the CSV, and the others are still run
    fresh = base[:base.index("--out") + 1] + [str(t / "failing")] + base[base.index("--out") + 2:]
    p = subprocess.run(fresh, capture_output=True, text=True, env={**os.environ, "STUB_FAIL": "1"})
    names = [r["name"] for r in csv.DictReader(open(t / "failing" / "results.csv"))]
    check(p.returncode == 1 and "fl_p5_V10" in p.stderr and len(names) == 11 and "fl_p5_V10" not in names,
          "a failed run: exit 1 naming it, the 11 others in results.csv")
    # a layer sliding as a block on the walls (bulk share of V 0.05) and the monodisperse
    # frictionless series (it orders) are merged but left out of the fits
    mono = t / "mono"
    p = subprocess.run(base[:base.index("--out") + 1] + [str(mono), "--nice", "0", "--series", "frictional", "frictionless",
                        "--V", "0.01", "0.1", "1", "3", "10"], capture_output=True, text=True)
    rows = {r["name"]: r for r in csv.DictReader(open(mono / "results.csv"))}
    check(p.returncode == 0 and rows["fr_V0.01"]["in_fits"] == "False" and "not sheared" in rows["fr_V0.01"]["excluded"]
          and rows["fr_V1"]["in_fits"] == "True", "a run whose bulk is not sheared is left out of the fits, with its reason")
    fits = json.load(open(mono / "fits.json"))["fits"]
    check(all(r["in_fits"] == "False" for n, r in rows.items() if n.startswith("fl_")) and "orders" in rows["fl_V1"]["excluded"]
          and "mu_frictionless_jop" not in fits and fits["mu_frictional_jop"]["points"] == 4,
          "the monodisperse frictionless series is not fitted; the frictional fit has its 4 sheared runs")
    rc, log = sweep("--P", "2000")
    check(rc != 0 and "other parameters" in log and len(calls()) == n + 1,
          "a directory holding runs of another P is refused, nothing run")
    rc, log = sweep("--V", "0")
    check(rc != 0 and "--V" in log, "a wall velocity of 0 is refused")

if failures:
    sys.exit("%d check(s) failed" % len(failures))
