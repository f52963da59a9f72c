#!/usr/bin/python3
"""Test of plot_incline.py on synthetic run outputs (no simulation; a few seconds).

1. a complete run: every figure as PNG (its size in pixels) and PDF (a document with a page);
   the paper's values (phi_c, tau = 0.26 d/(l_c gammadot)) in the legends, naming the source;
   the bulk values drawn with their block standard errors;
2. a summary whose every number is null (steady_since_s -1): the figures are still drawn,
   without the undefined values; with no diameter every figure is skipped, named, with the reason;
3. a broken profiles.csv: exit 1, the script's own error naming the figure and the file on
   stderr (not a matplotlib message), the other figures still drawn.
Exit 0: pass; 1: failure; 77: skipped (no matplotlib).
"""
import importlib.util
import json
import math
import shutil
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
SCRIPT = HERE / "plot_incline.py"
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        failures.append(what)
    return cond


def png_size(path):
    b = path.read_bytes()[:24] if path.is_file() else b""
    if b[:8] != b"\x89PNG\r\n\x1a\n":
        return None
    return struct.unpack(">II", b[16:24])


def pdf_pages(path):
    b = path.read_bytes() if path.is_file() else b""
    return b.count(b"/Type /Page\n") + b.count(b"/Type /Page ") + b.count(b"/Type /Page>") if b.startswith(b"%PDF") \
        and b.rstrip().endswith(b"%%EOF") else 0


def write_run(d: Path):
    """A steady run: Bagnold profile v = v0 + A (H^1.5 - (H - z)^1.5), phi and I constant in the bulk,
    an exponential VACF and a diffusive MSD."""
    dm, H, A, v0 = 1e-3, 10.0, 300.0, 0.01
    rows = []
    for k in range(14):
        z = k + 0.5
        inside = z < H
        v = v0 + A * ((H * dm) ** 1.5 - (max(H - z, 0) * dm) ** 1.5)
        rows.append(f"{z},{0.58 if inside else 0.0},{v},{0.2 if inside else 'nan'}")
    (d / "profiles.csv").write_text("# synthetic\nz_over_d_from_base,phi,vx_m_per_s,I\n" + "\n".join(rows) + "\n")
    t = [0.0005 * k for k in range(1, 60)]
    (d / "msd.csv").write_text("t_s,msd_z_m2\n" + "".join(f"{x},{2e-6 * x}\n" for x in t))
    (d / "vacf.csv").write_text("t_s,C\n" + "".join(f"{x},{math.exp(-x / 0.003)}\n" for x in [0.0] + t))
    (d / "timeseries.csv").write_text("t_s,mean_vx_m_per_s\n" + "".join(f"{0.1 * k},{0.01 * k}\n" for k in range(40)))
    summary = {
        "parameters": {"theta_deg": 24, "H_i_requested_d": 10, "friction": "frictional", "diameter_m": dm},
        "protocol": {"state": "steady", "steady_since_s": 1.5, "measure_start_s": 2.5},
        "results": {"H_d": H, "phi_bulk": 0.58, "phi_bulk_error": 0.004, "I_bulk": 0.2, "I_bulk_error": 0.01,
                    "bagnold": {"ok": True, "A_per_sqrt_m_s": A, "A_error": 5.0, "v0_m_per_s": v0}},
        "microscopic": {"D_z_msd_m2_per_s": 1e-6, "D_z_msd_error": 1e-8, "D_z_fit_t_lo_s": 0.005, "D_z_fit_t_hi_s": 0.025,
                        "tau_exp_s": 0.003, "tau_exp_error": 1e-4, "tau_predicted_0.26_d_over_lc_gammadot_s": 0.012},
    }
    (d / "summary.json").write_text(json.dumps(summary))
    return summary


def nulled(x):
    """Every number of a summary replaced by null (booleans and strings kept)."""
    if isinstance(x, dict):
        return {k: nulled(v) for k, v in x.items()}
    return None if isinstance(x, (int, float)) and not isinstance(x, bool) else x


def run(d):
    p = subprocess.run(["/usr/bin/python3", str(SCRIPT), str(d)], capture_output=True, text=True)
    print(f"$ plot_incline.py {d.name} -> {p.returncode}\n{p.stderr}", end="", flush=True)
    return p


def main():
    if importlib.util.find_spec("matplotlib") is None or importlib.util.find_spec("numpy") is None:
        print("skipped: /usr/bin/python3 has no matplotlib/numpy")
        return 77
    spec = importlib.util.spec_from_file_location("plot_incline", SCRIPT)
    plot = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(plot)
    work = Path(tempfile.mkdtemp(prefix="rheodem_plot_test_"))
    try:
        # 1. a complete run
        full = work / "full"
        full.mkdir()
        write_run(full)
        p = run(full)
        check(p.returncode == 0 and p.stderr == "", "a complete run: exit 0, nothing on stderr")
        for name, px in (("profiles", (1650, 600)), ("timeseries", (900, 525)), ("msd_vacf", (1500, 600))):
            check(png_size(full / f"{name}.png") == px, f"{name}.png is a PNG of {px[0]} x {px[1]} pixels")
            check(pdf_pages(full / f"{name}.pdf") == 1, f"{name}.pdf is a PDF of one page")
        rep = plot.draw(str(full))
        legend = rep["drawn"].get("profiles", []) + rep["drawn"].get("msd_vacf", [])
        check(any("Dumont et al." in t and "phi_c" in t for t in legend), "profiles: the paper's phi_c, named, in the legend")
        check(any("Dumont et al." in t and "0.26" in t for t in rep["drawn"].get("msd_vacf", [])),
              "msd_vacf: the paper's tau = 0.26 d/(l_c gammadot), named, in the legend")
        check(any("0.58 ± 0.004" in t for t in legend) and any("0.00300 ± 0.000100" in t or "0.003 ± 0.0001" in t
                                                               for t in legend),
              "bulk phi and tau drawn with their errors")

        # 2. every number null
        nul = work / "nulls"
        shutil.copytree(full, nul)
        s = nulled(json.loads((full / "summary.json").read_text()))
        s["parameters"]["diameter_m"] = 1e-3
        s["protocol"]["steady_since_s"] = -1
        (nul / "summary.json").write_text(json.dumps(s))
        p = run(nul)
        rep = plot.draw(str(nul))
        check(p.returncode == 0 and "error" not in p.stderr and set(rep["drawn"]) == {"profiles", "timeseries", "msd_vacf"},
              "a summary of nulls: exit 0, every figure drawn")
        texts = [t for v in rep["drawn"].values() for t in v]
        check(not any("nan" in t or "bulk" in t or "steady" in t for t in texts),
              f"  without the undefined values (no bulk line, no 'steady from', no nan): {texts}")
        s["parameters"]["diameter_m"] = None
        (nul / "summary.json").write_text(json.dumps(s))
        p = run(nul)
        check(p.returncode == 0 and all(f"skipped {n}: parameters.diameter_m is undefined" in p.stderr
                                        for n in ("profiles", "msd_vacf")) and "timeseries" not in p.stderr,
              "no diameter: the figures in units of d named as skipped, with the reason; the time series drawn")

        # 3. a broken profiles.csv
        bad = work / "broken"
        shutil.copytree(full, bad)
        for f in bad.glob("*.p*"):
            f.unlink()
        (bad / "profiles.csv").write_text("z_over_d_from_base,phi,vx_m_per_s,I\n0.5,0.5\n1.5,0.5\n")
        p = run(bad)
        check(p.returncode == 1 and "plot_incline.py: error: profiles:" in p.stderr and "profiles.csv" in p.stderr
              and "columns" in p.stderr and "matplotlib" not in p.stderr.lower(),
              "broken profiles.csv: exit 1, the script's error naming the figure and the file")
        check((bad / "timeseries.pdf").is_file() and (bad / "msd_vacf.pdf").is_file() and not (bad / "profiles.png").exists(),
              "  the other figures are still drawn")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"{len(failures)} failures" + (": " + "; ".join(failures) if failures else ""))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
