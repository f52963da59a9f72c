"""paper_table.py on synthetic sweeps of known laws (pytest; needs paper_sweep_fit: RHEODEM_SWEEP_FIT).

A sweep whose runs follow the paper's laws exactly must agree on every claim it tests, and one
whose frictionless gamma is off must be told so; the frictional gamma, one law of exponent 0.95
at every I, agrees below I = 0.1 and differs from the paper's "about 0.4" above. The paper's own
crossover curve 0.25 (1 + 1.5 / I^0.52), fitted by a pure power law over I < 0.07, has an
exponent of 0.47, not 0.52 (the constant a flattens it), and the table says so.
"""
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import paper_table  # noqa: E402
from test_figures import write_run  # noqa: E402

TOOL = os.environ.get("RHEODEM_SWEEP_FIT", str(HERE.parents[1] / "build/examples/paper_sweep/paper_sweep_fit"))
PAPER_FL = dict(mu_c=0.1, A=0.5, gamma=0.40, phi_c=0.64, B=0.12, alpha=0.73)
PAPER_FR = dict(mu_c=0.38, A=0.6, gamma=0.95, phi_c=0.6, B=0.1, alpha=0.89)


def make_sweep(d: Path, fl_law: dict) -> Path:
    d.mkdir()
    (d / "sweep.json").write_text(json.dumps({"scale": "grid", "description": "synthetic", "runs": {}}))
    for k in range(10):  # I = 0.01 ... 0.38
        write_run(d / "runs", "frictionless", k, law=fl_law, lc_law=(0.25, 1.5, 0.52), tau_c=0.26, I0=0.01)
        write_run(d / "runs", "frictional", k, law=PAPER_FR, lc_law=(0.25, 1.5, 0.52), tau_c=0.26, I0=0.01)
    for cmd in ("collect", "figures"):
        p = subprocess.run([sys.executable, str(HERE / "sweep.py"), cmd, "--dir", str(d), "--fit-tool", TOOL],
                           capture_output=True, text=True)
        assert p.returncode == 0, p.stderr
    p = subprocess.run([sys.executable, str(HERE / "paper_table.py"), "--dir", str(d)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return d / "table.md"


def cells(table: Path) -> dict:
    """{quantity: its row's cells} from the claims table."""
    out = {}
    claims = table.read_text().split("## The paper's claims")[1].split("\n## ")[0]
    for line in claims.splitlines():
        c = [x.strip() for x in line.strip("|").split("|")]
        if len(c) == 6 and c[0] not in ("quantity", "---"):
            out[c[0]] = c
    return out


def verdicts(table: Path) -> dict:
    """{quantity: verdict} from the claims table."""
    return {q: c[4] for q, c in cells(table).items()}


needs_tool = pytest.mark.skipif(not Path(TOOL).is_file(), reason="paper_sweep_fit not built")


@needs_tool
def test_a_sweep_on_the_papers_laws_agrees_with_every_claim(tmp_path):
    pytest.importorskip("matplotlib")
    table = make_sweep(tmp_path / "paper", PAPER_FL)
    v = verdicts(table)
    for q in ("frictionless: γ", "frictionless: γ, I < 0.1", "frictionless: γ, I ≥ 0.1", "frictionless: μ_c",
              "frictionless: φ_c", "frictionless: α", "frictional: φ_c",
              "frictional: α", "frictional γ, I < 0.1", "crossover a in a(1 + b/I^β)",
              "crossover b in a(1 + b/I^β)", "crossover β in a(1 + b/I^β)", "frictional: l_c/d over the paper's curve",
              "frictionless: l_c/d over the paper's curve", "frictional: c in τ = c d/(l_c γ̇)",
              "frictionless: c in τ = c d/(l_c γ̇)", "frictional: μ_bulk / tan θ"):
        assert v.get(q, "").startswith("agrees"), (q, v.get(q))
    # one law of exponent 0.95 at every I is not the paper's "about 0.4" above I = 0.1
    assert v["frictional γ, I ≥ 0.1"].startswith("**differs**")
    assert v["Kubo D_z / MSD D_z"] == "not tested"  # the synthetic runs have no Kubo value
    # gamma with the pooled mu_c imposed: the law's own exponent
    section = table.read_text().split("## γ with μ_c imposed")[1].split("\n## ")[0]
    imposed = [ln for ln in section.splitlines() if ln.startswith("| frictionless")]
    assert len(imposed) == 1 and imposed[0].split("|")[5].strip().startswith("0.400"), imposed
    assert imposed[0].split("|")[6].strip().startswith("0.400"), imposed  # one thickness: its own mu_c is the pooled one
    # the crossover curve's local slope over I = 0.01-0.05: 0.475 (a least-squares line in log-log)
    beta_low = float(cells(table)["β, l_c/d ~ I^−β, I < 0.07"][2].split("±")[0])
    assert 0.465 < beta_low < 0.485 and v["β, l_c/d ~ I^−β, I < 0.07"].startswith("**differs**")


@needs_tool
def test_a_sweep_with_another_gamma_is_told_it_differs(tmp_path):
    pytest.importorskip("matplotlib")
    v = verdicts(make_sweep(tmp_path / "off", {**PAPER_FL, "gamma": 0.55}))
    assert v["frictionless: γ"].startswith("**differs**")
    assert v["frictionless: μ_c"].startswith("agrees")


def test_a_line_in_log_log():
    slope, rms = paper_table.loglog_line([0.01, 0.1, 1.0], [0.2, 0.2 * 10 ** 0.4, 0.2 * 100 ** 0.4])
    assert abs(slope - 0.4) < 1e-12 and rms < 1e-12
    assert math.isnan(paper_table.loglog_line([0.01, 0.1, 1.0], [0.1, -0.1, 0.2])[0])  # mu below mu_c: no line


def test_the_verdict_rule():
    assert paper_table.verdict(0.53, 0.01, 0.52, 0.01).startswith("agrees")
    assert paper_table.verdict(0.60, 0.01, 0.52, 0.01) == "**differs** (5.7σ)"
    assert paper_table.verdict(float("nan"), 0.1, 0.52) == "not tested"
    assert paper_table.verdict(0.9998, float("nan"), 1.0) == "not tested (no error bar)"  # one run: no spread
    assert paper_table.verdict(0.009, 50.0, 0.95, 0.01) == "not tested (our error exceeds the value)"  # no information
    assert paper_table.verdict(0.52 + 2.04 * 0.01, 0.01, 0.52) == "**differs** (2.04σ)"  # two digits at the cut
    assert paper_table.rounding("0.64") == 0.005 and paper_table.rounding("0.1") == 0.05


def test_the_arrest_bracket_is_below_the_lowest_steady_angle():
    assert paper_table.arrest_bracket("16:arrested 20:arrested 21:steady 22:steady 30:failed") == "20–21"
    assert paper_table.arrest_bracket("20:steady 24:steady 28:accelerating") == "below 20"
    assert paper_table.arrest_bracket("16:arrested 20:undetermined") == "—"
    assert paper_table.arrest_bracket("21:arrested 21:steady 22:steady") == "at 21 (seeds differ)"
    # a rerun at a raised overlap limit is marked in the list and counts as its state
    assert paper_table.arrest_bracket("20:arrested 21:steady(overlap 0.6) 32:failed") == "20–21"


def test_one_run_missing_rows_and_absent_fits_are_not_tested(tmp_path):
    """A sweep of one finished run and one not yet run, with no fit at all: every claim says 'not
    tested' (one run has no spread, a missing fit no value), nothing is called agreeing or not."""
    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "fits.json").write_text(json.dumps({"fits": {"fig1c_frictionless": {"ok": True}}}))
    cols = ["name", "friction", "mu_s", "mu_r", "polydispersity", "H_i_d", "theta_deg", "status", "state", "in_fits",
            "ordered", "I_bulk", "mu_bulk", "tan_theta", "lc_over_d", "tau_exp_s",
            "tau_predicted_0.26_d_over_lc_gammadot_s", "D_z_msd_diffusive", "D_z_msd_m2_per_s", "D_z_kubo_m2_per_s",
            "bagnold_relative_residual", "wall_time_s"]
    one = ["fr_H20_th24", "frictional", "0.5", "0.01", "0", "20", "24", "done", "steady", "True", "False", "0.2",
           "0.4448", "0.4452", "0.8", "0.002", "0.008", "True", "1.7e-6", "1.8e-6", "0.03", "600"]
    missing = ["fr_H20_th28", "frictional", "0.5", "0.01", "0", "20", "28", "missing"] + [""] * (len(cols) - 8)
    (tmp_path / "results.csv").write_text("\n".join(",".join(r) for r in (cols, one, missing)) + "\n")
    p = subprocess.run([sys.executable, str(HERE / "paper_table.py"), "--dir", str(tmp_path)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    table = tmp_path / "table.md"
    v = verdicts(table)
    assert v and all(x.startswith("not tested") or x == "—" for x in v.values()), v
    assert "not run yet 1" in table.read_text()


def test_the_claims_table_goes_into_a_page_between_its_markers(tmp_path):
    page = tmp_path / "page.md"
    page.write_text(f"before\n{paper_table.DOC_BEGIN}\nold table\n{paper_table.DOC_END}\nafter\n")
    paper_table.replace_in_doc(page, ["| a | b |", "|---|---|"])
    assert page.read_text() == f"before\n{paper_table.DOC_BEGIN}\n| a | b |\n|---|---|\n{paper_table.DOC_END}\nafter\n"
    page.write_text("no markers\n")
    with pytest.raises(SystemExit):
        paper_table.replace_in_doc(page, ["| a |"])
    assert page.read_text() == "no markers\n"


def test_a_sweep_without_collect_is_refused_with_the_command_to_run(tmp_path):
    p = subprocess.run([sys.executable, str(HERE / "paper_table.py"), "--dir", str(tmp_path)], capture_output=True, text=True)
    assert p.returncode != 0 and "sweep.py collect" in p.stderr and not (tmp_path / "table.md").exists()


def test_fault_reading_tells_an_accelerating_flow_from_a_steady_one(tmp_path):
    """A faulted run's time series: the detector's state at the fault and <v_x>'s growth over the
    last second, from the file the run wrote up to the fault."""
    def series(name, v_of_t, state_at_end):
        d = tmp_path / name
        d.mkdir()
        rows = ["t_s,phase,theta_deg,mean_vx_m_per_s,ke_per_grain_J,state"]
        for k in range(301):  # 3 s every 0.01 s
            t = 0.01 * k
            rows.append(f"{t},transient,32,{v_of_t(t)},1e-6,{state_at_end if k == 300 else 'transient'}")
        (d / "timeseries.csv").write_text("\n".join(rows) + "\n")
        return paper_table.fault_reading(d)
    steady = series("steady", lambda t: 2.0, "steady")
    assert "detector: steady" in steady and "2.00 → 2.00 m/s" in steady and "(+0.0 %/s)" in steady
    accel = series("accelerating", lambda t: 1.0 + t, "transient")  # 3 -> 4 m/s in the last second: +25 %/s of 4
    assert "detector: transient" in accel and "3.00 → 4.00 m/s over the last 1.0 s" in accel and "(+25.0 %/s)" in accel
    assert paper_table.fault_reading(tmp_path / "none") == "no time series"


def test_measure_acceleration_is_the_slope_of_vx_over_the_measurement(tmp_path):
    """collect's residual acceleration: the least-squares slope of <v_x>(t) over the measure phase
    alone (the transient before it accelerates much faster), None without a measurement."""
    import collect
    rows = ["t_s,phase,theta_deg,mean_vx_m_per_s,ke_per_grain_J,state"]
    rows += [f"{0.01 * k},transient,30,{2.0 * 0.01 * k},1e-6,transient" for k in range(100)]  # 2 m/s^2
    rows += [f"{1 + 0.01 * k},measure,30,{2.0 + 0.05 * 0.01 * k + (0.001 if k % 2 else -0.001)},1e-6,steady"
             for k in range(200)]  # 0.05 m/s^2 and a little noise
    f = tmp_path / "timeseries.csv"
    f.write_text("\n".join(rows) + "\n")
    assert collect.measure_acceleration(f) == pytest.approx(0.05, rel=0.02)
    f.write_text("\n".join(rows[:101]) + "\n")
    assert collect.measure_acceleration(f) is None
    assert collect.measure_acceleration(tmp_path / "none.csv") is None
