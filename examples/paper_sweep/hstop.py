#!/usr/bin/python3
"""The stop angle h_stop(theta) and Pouliquen's flow rule with examples/incline (docs/hstop.md).

    hstop.py run --incline PATH --out DIR [--H 6 8 10] [--seeds 1 2] [--theta-start 30] [--step 2]
                 [--precision 0.25] [-j N] [--idle] [-- further incline flags, e.g. --lx 10 --ly 10]
    hstop.py fit --out DIR        DIR/hstop.csv, DIR/flow_rule.csv, DIR/fits.json, plots
    hstop.py joblist (the flags of run) [--time-limit-h 12]
                                  DIR/jobs.txt (one chain per line, for GNU parallel) and
                                  DIR/slurm_array.sh (one chain per task), as sweep.py joblist

For each layer thickness H_i and seed, a chain of runs: a fresh flow at --theta-start (its state
kept), then lower angles, each continued from the state of the lowest angle that still flowed
(`incline --continue-from`): first down in --step until the layer stops, then by bisection
between the lowest flowing and the highest stopped angle until they are --precision apart.
A run counts as stopped when the incline calls it arrested; steady, accelerating and
undetermined (still slowing down at the maximum transient) count as flowing.

Resumable: the next angle of a chain depends only on its finished runs, so a second invocation
continues where the first stopped (interrupted runs from their checkpoints). Chains run -j at a
time. `fit` fits Pouliquen's h_stop = A d (tan th2 - tan th) / (tan th - tan th1) to the thresholds
and the flow rule u / sqrt(g h) = beta h / h_stop(theta) + c to the steady runs (Pouliquen 1999
found beta = 0.136, c ~ 0 for glass beads).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import shlex
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from background import yield_to_foreground  # noqa: E402
import job_list  # noqa: E402

G = 9.81
POULIQUEN_BETA = 0.136  # Pouliquen (1999), Phys. Fluids 11, 542: glass beads, u/sqrt(gh) = beta h/h_stop
RUN_FLAGS = ["--quiet", "--no-plots", "--threads", "1", "--checkpoint-every", "120"]


def log(msg):
    print(time.strftime("%Y-%m-%d %H:%M:%S ") + msg, flush=True)


# ---------------------------------------------------------------------------------------------
def next_step(history, start, step, precision):
    """The chain's next run from its finished runs, history = {theta: flowing}:
    ("run", theta, parent theta or None), ("done", theta_stop, half width) or ("error", why)."""
    if not history:
        return ("run", start, None)
    flowing = [t for t, f in history.items() if f]
    stopped = [t for t, f in history.items() if not f]
    if not flowing:
        return ("error", f"the layer does not flow at the start angle {start:g} deg (raise --theta-start)")
    low = min(flowing)
    below = [t for t in stopped if t < low]
    if not below:
        nxt = round(low - step, 6)
        if nxt <= 0:
            return ("error", f"the layer still flows at {low:g} deg")
        return ("run", nxt, low)
    high = max(below)
    if low - high <= precision + 1e-9:
        return ("done", (low + high) / 2, (low - high) / 2)
    return ("run", round((low + high) / 2, 6), low)


def run_dir(out: Path, H, seed, theta) -> Path:
    return out / f"H{H:g}_s{seed}" / f"th{theta:g}"


def finished_state(rd: Path):
    """'flowing', 'stopped', 'failed' or None (not finished) of one run directory."""
    if (rd / "FAILED").is_file():
        return "failed"
    try:
        js = json.loads((rd / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    if js.get("protocol", {}).get("interrupted", True):
        return None
    return "stopped" if js["protocol"].get("state") == "arrested" else "flowing"


def history_of(chain: Path):
    h = {}
    if chain.is_dir():
        for rd in chain.iterdir():
            if rd.name.startswith("th"):
                s = finished_state(rd)
                if s in ("flowing", "stopped"):
                    h[float(rd.name[2:])] = s == "flowing"
    return h


class Chains:
    """Runs chains of incline invocations; SIGTERM/SIGINT stop them with checkpoints."""

    def __init__(self, a):
        self.a = a
        self.stop = threading.Event()
        self.procs = set()
        self.lock = threading.Lock()

    def terminate(self, *_):
        self.stop.set()
        with self.lock:
            for p in self.procs:
                try:
                    p.send_signal(signal.SIGTERM)  # incline writes a checkpoint and exits with 130
                except ProcessLookupError:
                    pass

    def invoke(self, cmd, rd: Path) -> int:
        rd.mkdir(parents=True, exist_ok=True)
        with open(rd.parent / "chain.log", "a") as lg:
            lg.write(f"# {time.strftime('%Y-%m-%d %H:%M:%S')} {' '.join(cmd)}\n")
            lg.flush()
            with self.lock:
                if self.stop.is_set():
                    return 130
                # a process group of its own, not a setsid: that would be a new autogroup at nice 0,
                # outside the --idle driver's (background.py)
                p = subprocess.Popen(cmd, stdout=lg, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                     process_group=0)
                self.procs.add(p)
            rc = p.wait()
            with self.lock:
                self.procs.discard(p)
        return rc

    def chain(self, H, seed):
        a = self.a
        chain = a.out / f"H{H:g}_s{seed}"
        while not self.stop.is_set():
            st = next_step(history_of(chain), a.theta_start, a.step, a.precision)
            if st[0] != "run":
                (chain / "result.json").parent.mkdir(parents=True, exist_ok=True)
                res = {"H_i_d": H, "seed": seed, "status": st[0]}
                if st[0] == "done":
                    res.update(theta_stop_deg=st[1], half_width_deg=st[2])
                else:
                    res.update(error=st[1])
                (chain / "result.json").write_text(json.dumps(res, indent=1) + "\n")
                log(f"H{H:g}_s{seed}: " + (f"theta_stop = {st[1]:g} +- {st[2]:g} deg" if st[0] == "done" else st[1]))
                return res
            theta, parent = st[1], st[2]
            rd = run_dir(a.out, H, seed, theta)
            if (rd / "FAILED").is_file():  # the chain cannot go on without this run's answer
                log(f"H{H:g}_s{seed}: theta = {theta:g} deg failed before ({rd / 'FAILED'}); remove it to retry")
                return {"H_i_d": H, "seed": seed, "status": "failed", "theta_deg": theta}
            if (rd / "checkpoint.ckpt").is_file():
                cmd = [str(a.incline), "--restart", str(rd / "checkpoint.ckpt"), *RUN_FLAGS]
            else:
                cmd = [str(a.incline), *a.incline_flags, "--H", f"{H:g}", "--seed", str(seed), "--theta", f"{theta:g}",
                       "--keep-state", "--out", str(rd), "--overwrite", *RUN_FLAGS]
                if parent is not None:
                    cmd += ["--continue-from", str(run_dir(a.out, H, seed, parent) / "state.ckpt")]
            log(f"H{H:g}_s{seed}: theta = {theta:g} deg" + (f" from {parent:g} deg" if parent is not None else " (fresh)"))
            rc = self.invoke(cmd, rd)
            if rc == 130:
                return {"H_i_d": H, "seed": seed, "status": "interrupted"}
            if rc != 0 or finished_state(rd) is None:
                (rd / "FAILED").write_text(f"exit {rc}\n")
                log(f"H{H:g}_s{seed}: theta = {theta:g} deg failed (exit {rc}; see {chain / 'chain.log'})")
                return {"H_i_d": H, "seed": seed, "status": "failed", "theta_deg": theta}
        return {"H_i_d": H, "seed": seed, "status": "interrupted"}


def cmd_run(a):
    if not os.access(a.incline, os.X_OK):
        sys.exit(f"hstop: --incline {a.incline} is not an executable")
    if a.idle:
        log("low priority: " + (", ".join(yield_to_foreground()) or "not available"))
    a.out.mkdir(parents=True, exist_ok=True)
    runner = Chains(a)
    signal.signal(signal.SIGTERM, runner.terminate)
    signal.signal(signal.SIGINT, runner.terminate)
    jobs = [(H, s) for H in a.H for s in a.seeds]
    with ThreadPoolExecutor(max_workers=max(1, a.jobs)) as pool:
        results = list(pool.map(lambda hs: runner.chain(*hs), jobs))
    if any(r["status"] == "interrupted" for r in results):
        log("interrupted: run hstop.py run again to continue")
        return 130
    return 3 if any(r["status"] in ("failed", "error") for r in results) else 0


def cmd_joblist(a):
    """One line per chain: this script's `run` for one H_i and one seed, which continues the chain
    where it stopped, so a line can run again at any time; its output goes to DIR/logs/."""
    if not os.access(a.incline, os.X_OK):
        sys.exit(f"hstop: --incline {a.incline} is not an executable")
    a.out.mkdir(parents=True, exist_ok=True)
    me, q = Path(__file__).resolve(), shlex.quote
    named = []
    for H in a.H:
        for seed in a.seeds:
            name = f"H{H:g}_s{seed}"
            cmd = ["/usr/bin/python3", str(me), "run", "--incline", str(a.incline.resolve()), "--out", str(a.out.resolve()),
                   "--H", f"{H:g}", "--seeds", str(seed), "--theta-start", f"{a.theta_start:g}", "--step", f"{a.step:g}",
                   "--precision", f"{a.precision:g}"] + (["--idle"] if a.idle else []) + (["--", *a.incline_flags]
                                                                                        if a.incline_flags else [])
            named.append((name, f"{shlex.join(cmd)} >> {q(str(a.out.resolve() / 'logs' / (name + '.log')))} 2>&1"))
    jobs, slurm, n = job_list.write_job_list(a.out, named, a.time_limit_h * 3600, "rheodem-hstop",
                                             "one h_stop chain: one layer thickness, one seed")
    print(f"wrote {jobs} ({n} chains, one per line) and {slurm}")
    job_list.print_how_to_run(a.out, jobs, slurm, a.incline)
    print(f"then:      /usr/bin/python3 {q(str(me))} fit --out {q(str(a.out))}")
    return 0


# ---------------------------------------------------------------------------------------------
def pouliquen_theta(h_d, A, th1, th2):
    """The angle at which a layer of h_d grain diameters stops, from h_stop = A d (t2 - t)/(t - t1)."""
    import numpy as np
    t1, t2 = np.tan(np.radians(th1)), np.tan(np.radians(th2))
    return np.degrees(np.arctan((A * t2 + h_d * t1) / (A + h_d)))


def h_stop_d(theta, A, th1, th2):
    t, t1, t2 = math.tan(math.radians(theta)), math.tan(math.radians(th1)), math.tan(math.radians(th2))
    return A * (t2 - t) / (t - t1) if th1 < theta < th2 else math.nan


def depth_averaged_velocity(profiles: Path) -> float:
    """u = sum(phi v_x) / sum(phi) over the slabs above the base (z_over_d_from_base >= 0)."""
    with open(profiles) as f:
        lines = [ln for ln in f if not ln.startswith("#")]
    names = lines[0].strip().split(",")
    iz, iphi, ivx = names.index("z_over_d_from_base"), names.index("phi"), names.index("vx_m_per_s")
    num = den = 0.0
    for ln in lines[1:]:
        v = [float(x) for x in ln.split(",")]
        if v[iz] >= 0 and math.isfinite(v[iphi]) and math.isfinite(v[ivx]):
            num += v[iphi] * v[ivx]
            den += v[iphi]
    return num / den if den > 0 else math.nan


def is_ordered(summary: dict):
    """Whether the incline's structure rule called the run's layer ordered (docs/structure.md):
    True, False, or None where the summary does not say (missing, or written without a structure)."""
    st = summary.get("structure")
    o = st.get("ordered") if isinstance(st, dict) else None
    return o if isinstance(o, bool) else None


def cmd_fit(a):
    import numpy as np
    from scipy.optimize import curve_fit
    rows = []
    for res in sorted(a.out.glob("H*_s*/result.json")):
        r = json.loads(res.read_text())
        if r["status"] != "done":
            continue
        # h: the measured thickness of the lowest flowing run (the layer that stops)
        low = res.parent / f"th{r['theta_stop_deg'] + r['half_width_deg']:g}"
        try:
            js = json.loads((low / "summary.json").read_text())
        except (OSError, ValueError):
            js = {}
        h = js.get("results", {}).get("H_d")
        r["h_d"] = h if isinstance(h, (int, float)) and math.isfinite(h) else r["H_i_d"]
        # A layer that crystallised on the way down flows as an ordered block and stops at another
        # angle than the disordered flow the law describes: kept in the table, left out of the fits.
        r["ordered"] = is_ordered(js)
        if r["ordered"] is None:
            print(f"hstop: {low / 'summary.json'}: no structure verdict; the threshold is fitted as a "
                  "disordered layer's", file=sys.stderr)
        rows.append(r)
    with open(a.out / "hstop.csv", "w") as f:
        f.write("H_i_d,seed,h_d,theta_stop_deg,half_width_deg,ordered\n")
        for r in rows:
            f.write(f"{r['H_i_d']:g},{r['seed']},{r['h_d']:.6g},{r['theta_stop_deg']:.6g},{r['half_width_deg']:.6g},"
                    f"{'' if r['ordered'] is None else int(r['ordered'])}\n")
    fitted = [r for r in rows if r["ordered"] is not True]
    fits = {"points": len(fitted), "ordered_left_out": [f"H{r['H_i_d']:g}_s{r['seed']}" for r in rows if r["ordered"]],
            "structure_unknown": [f"H{r['H_i_d']:g}_s{r['seed']}" for r in rows if r["ordered"] is None]}
    if len({r["H_i_d"] for r in fitted}) >= 3:
        h = np.array([r["h_d"] for r in fitted])
        th = np.array([r["theta_stop_deg"] for r in fitted])
        sig = np.array([max(r["half_width_deg"], 1e-3) / math.sqrt(3) for r in fitted])  # uniform in the bracket
        p0 = (max(1.0, float(np.median(h))), float(th.min()) - 2.0, float(th.max()) + 5.0)
        try:
            p, cov = curve_fit(pouliquen_theta, h, th, p0=p0, sigma=sig, absolute_sigma=True, maxfev=20000,
                               bounds=([0.0, 0.0, float(th.max())], [1e4, float(th.min()), 89.0]))
            chi2 = float((((th - pouliquen_theta(h, *p)) / sig) ** 2).sum())
            dof = len(th) - 3
            # The seeds of one thickness scatter by more than a bracket: where chi2 says so, the
            # errors are scaled by sqrt(chi2/dof), so that they include that scatter.
            scale = math.sqrt(chi2 / dof) if dof > 0 and chi2 > dof else 1.0
            err = np.sqrt(np.diag(cov)) * scale
            fits["pouliquen"] = {"A": [p[0], err[0]], "theta1_deg": [p[1], err[1]], "theta2_deg": [p[2], err[2]],
                                 "chi2": chi2, "dof": dof, "error_scale": scale}
        except (RuntimeError, ValueError) as e:
            fits["pouliquen"] = {"error": str(e)}
    else:
        fits["pouliquen"] = {"error": "fewer than 3 layer thicknesses with a threshold"}
    # the flow rule, from every steady run of every chain
    flow = []
    po = fits["pouliquen"]
    if "A" in po:
        for s in sorted(a.out.glob("H*_s*/th*/summary.json")):
            js = json.loads(s.read_text())
            if js.get("protocol", {}).get("interrupted", True) or js["protocol"].get("state") != "steady":
                continue
            if is_ordered(js):
                continue  # an ordered layer: not the flow the rule describes
            if not (s.parent / "profiles.csv").is_file():
                print(f"hstop: {s.parent}: no profiles.csv, left out of the flow rule", file=sys.stderr)
                continue
            theta, hd, d = js["parameters"]["theta_deg"], js["results"].get("H_d"), js["parameters"]["diameter_m"]
            if not isinstance(hd, (int, float)) or not math.isfinite(hd) or hd <= 0:
                continue  # no measured thickness (null)
            hs = h_stop_d(theta, po["A"][0], po["theta1_deg"][0], po["theta2_deg"][0])
            u = depth_averaged_velocity(s.parent / "profiles.csv")
            if math.isfinite(hs) and hs > 0 and math.isfinite(u):
                flow.append((s.parent.parent.name + "/" + s.parent.name, theta, hd, hs, u / math.sqrt(G * hd * d)))
        with open(a.out / "flow_rule.csv", "w") as f:
            f.write("run,theta_deg,h_d,h_stop_d,u_over_sqrt_gh\n")
            for r in flow:
                f.write("%s,%g,%.6g,%.6g,%.6g\n" % r)
        if len(flow) >= 3:
            x = np.array([r[2] / r[3] for r in flow])
            y = np.array([r[4] for r in flow])
            (beta, c), cov = np.polyfit(x, y, 1, cov=True)
            fits["flow_rule"] = {"beta": [beta, math.sqrt(cov[0, 0])], "c": [c, math.sqrt(cov[1, 1])], "runs": len(flow),
                                 "pouliquen_1999_beta": POULIQUEN_BETA}
    (a.out / "fits.json").write_text(json.dumps(fits, indent=1) + "\n")
    plots(a.out, rows, fits, flow)
    print(json.dumps(fits, indent=1))
    return 0


def plots(out: Path, rows, fits, flow):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np
    except ImportError as e:
        print(f"hstop: no plots ({e})", file=sys.stderr)
        return
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for ordered, fmt, label in ((False, "o", "stop angle (bisection bracket)"),
                                (True, "s", "ordered layer (not fitted)")):
        sel = [r for r in rows if (r["ordered"] is True) == ordered]
        if sel:
            ax[0].errorbar([r["theta_stop_deg"] for r in sel], [r["h_d"] for r in sel],
                           xerr=[r["half_width_deg"] for r in sel], fmt=fmt, mfc="none" if ordered else None,
                           label=label)
    po = fits.get("pouliquen", {})
    if "A" in po:
        th = np.linspace(po["theta1_deg"][0] + 0.05, po["theta2_deg"][0] - 0.05, 200)
        ax[0].plot(th, [h_stop_d(t, po["A"][0], po["theta1_deg"][0], po["theta2_deg"][0]) for t in th], "-",
                   label=r"$A\,(\tan\theta_2-\tan\theta)/(\tan\theta-\tan\theta_1)$")
    if rows:  # the data's range: the fitted law diverges at theta1, which may lie far below it
        ths, hs = [r["theta_stop_deg"] for r in rows], [r["h_d"] for r in rows]
        ax[0].set_xlim(min(ths) - 3, max(ths) + 3)
        ax[0].set_ylim(0, 2 * max(hs))
    ax[0].set_xlabel(r"$\theta$ (deg)")
    ax[0].set_ylabel(r"$h_\mathrm{stop}/d$")
    ax[0].legend(fontsize=8)
    if flow:
        x = [r[2] / r[3] for r in flow]
        ax[1].plot(x, [r[4] for r in flow], "o", label="steady runs")
        xs = np.linspace(0, max(x) * 1.05, 2)
        ax[1].plot(xs, POULIQUEN_BETA * xs, ":", label=r"Pouliquen (1999), $\beta$ = 0.136")
        fr = fits.get("flow_rule")
        if fr:
            ax[1].plot(xs, fr["beta"][0] * xs + fr["c"][0], "-", label=r"fit, $\beta$ = %.3f" % fr["beta"][0])
        ax[1].legend(fontsize=8)
    ax[1].set_xlabel(r"$h/h_\mathrm{stop}(\theta)$")
    ax[1].set_ylabel(r"$u/\sqrt{g h}$")
    fig.tight_layout()
    for ext in ("png", "pdf"):
        fig.savefig(out / f"hstop.{ext}", dpi=120)
    plt.close(fig)


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    extra = []
    if "--" in argv:
        k = argv.index("--")
        argv, extra = argv[:k], argv[k + 1:]
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    for cmd in ("run", "joblist"):
        r = sub.add_parser(cmd)
        r.add_argument("--incline", required=True, type=Path)
        r.add_argument("--out", required=True, type=Path)
        r.add_argument("--H", nargs="+", type=float, default=[6, 8, 10, 12])
        r.add_argument("--seeds", nargs="+", type=int, default=[1])
        r.add_argument("--theta-start", type=float, default=30.0)
        r.add_argument("--step", type=float, default=2.0)
        r.add_argument("--precision", type=float, default=0.25, help="final bracket width, deg")
        r.add_argument("--idle", action="store_true", help="run at the lowest priority (as sweep.py run --idle)")
        if cmd == "run":
            r.add_argument("-j", "--jobs", type=int, default=1)
        else:
            r.add_argument("--time-limit-h", type=float, default=12.0,
                           help="SLURM time limit per chain, h (a chain cut off continues when resubmitted)")
    f = sub.add_parser("fit")
    f.add_argument("--out", required=True, type=Path)
    a = ap.parse_args(argv)
    if a.cmd in ("run", "joblist"):
        for name, v, lo in (("--step", a.step, 0), ("--precision", a.precision, 0), ("--theta-start", a.theta_start, 0)):
            if not v > lo:
                ap.error(f"{name} = {v:g} is out of range; allowed: > {lo:g}")
        if a.theta_start >= 90:
            ap.error(f"--theta-start = {a.theta_start:g} is out of range; allowed: (0, 90) deg")
        bad = [x for x in extra if x.split("=")[0] in ("--theta", "--H", "--seed", "--out", "--keep-state", "--continue-from",
                                                       "--restart", "--config")]
        if bad:
            ap.error(f"the incline flags after -- may not set {', '.join(bad)}: hstop.py sets them (or, for --config, "
                     "they would hide in a file)")
        a.incline_flags = extra
        if a.cmd == "joblist":
            if not a.time_limit_h > 0:
                ap.error(f"--time-limit-h = {a.time_limit_h:g} is out of range; allowed: > 0")
            return cmd_joblist(a)
        return cmd_run(a)
    return cmd_fit(a)


if __name__ == "__main__":
    sys.exit(main())
