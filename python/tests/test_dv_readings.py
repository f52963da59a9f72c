"""examples/paper_sweep/dv_readings.py: the readings of delta v^2 on synthetic profiles with known
l_c, and the x reading of a committed run against the incline's own (C++) value."""
import importlib.util
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("dv_readings", REPO / "examples" / "paper_sweep" / "dv_readings.py")
dvr = importlib.util.module_from_spec(spec)
sys.modules["dv_readings"] = dvr
spec.loader.exec_module(dvr)

D = 1e-3
A, B, BETA = 0.25, 1.5, 0.52  # a known crossover law for the synthetic runs


def write_run(top, name, inertial, h_d=20.0, tau=2e-3, gammadot=50.0, ky=0.5, kz=0.3):
    """A steady run whose bulk x reading is l_c/d = A (1 + B / I^BETA), uniform over depth; dvy2 and
    dvz2 are ky and kz times dvx2, so the full reading is sqrt(1 + ky + kz) times it. The slabs
    within 2 d of the base and the surface carry a different dvx2, so the ranges differ."""
    rd = top / "runs" / name
    rd.mkdir(parents=True)
    lc = A * (1 + B / inertial ** BETA)
    c = np.arange(0.5, h_d + 2.5, 1.0)  # slab centres in d from the base top
    dvx2 = np.full(c.size, (lc * gammadot * D) ** 2)
    edge = (c < 2.0) | (c > h_d - 2.0)
    dvx2[edge] *= 4.0
    cols = {"z_m": c * D, "dvx2_m2_per_s2": dvx2, "dvx2_local_m2_per_s2": 0.81 * dvx2,
            "dvz2_m2_per_s2": kz * dvx2, "gammadot_per_s": np.full(c.size, gammadot),
            "dvy2_m2_per_s2": ky * dvx2, "z_over_d_from_base": c}
    names = list(cols)
    with open(rd / "profiles.csv", "w") as f:
        f.write("# synthetic\n" + ",".join(names) + "\n")
        for k in range(c.size):
            f.write(",".join(repr(float(cols[n][k])) for n in names) + "\n")
    (rd / "summary.json").write_text(json.dumps({
        "parameters": {"friction": "frictional", "polydispersity": 0, "diameter_m": D},
        "protocol": {"interrupted": False, "state": "steady"},
        "results": {"H_d": h_d, "I_bulk": inertial, "gammadot_bulk_per_s": gammadot},
        "microscopic": {"tau_exp_s": tau, "lc_over_d": lc}, "structure": {"ordered": False}}))
    return lc


def test_readings_and_ranges_on_known_profiles(tmp_path):
    inertials = [0.02, 0.05, 0.1, 0.2, 0.4]
    lcs = [write_run(tmp_path, f"r{k}", i) for k, i in enumerate(inertials)]
    # an ordered run is left out
    write_run(tmp_path, "z_ordered", 0.3)
    s = json.loads((tmp_path / "runs" / "z_ordered" / "summary.json").read_text())
    s["structure"]["ordered"] = True
    (tmp_path / "runs" / "z_ordered" / "summary.json").write_text(json.dumps(s))
    rows = sorted(dvr.analyse(tmp_path), key=lambda r: r["I"])
    assert [r["name"] for r in rows] == [f"r{k}" for k in range(5)]
    for r, lc in zip(rows, lcs):
        assert r["lc_x_bulk"] == pytest.approx(lc, rel=1e-12)
        assert r["lc_x_middle"] == pytest.approx(lc, rel=1e-12)
        assert r["lc_x_local_bulk"] == pytest.approx(0.9 * lc, rel=1e-12)
        assert r["lc_full_bulk"] == pytest.approx(math.sqrt(1.8) * lc, rel=1e-12)
        # the whole layer [0, 20 d] takes in the 4 edge slabs (2 at each end), where delta v is doubled
        assert r["lc_x_layer"] == pytest.approx(lc * (16 + 4 * 2) / 20, rel=1e-12)
        assert r["c_x_bulk"] == pytest.approx(2e-3 * 50.0 * lc, rel=1e-12)
    f = dvr.fit_family(rows, "lc_x_bulk")
    assert f["points"] == 5
    assert f["a"][0] == pytest.approx(A, rel=1e-4)
    assert f["b"][0] == pytest.approx(B, rel=1e-4)
    assert f["beta"][0] == pytest.approx(BETA, rel=1e-4)
    assert "| frictional | full | bulk | 5 |" in dvr.table(rows)


def test_without_dvy2_the_full_reading_is_not_available(tmp_path):
    write_run(tmp_path, "r", 0.1)
    p = tmp_path / "runs" / "r" / "profiles.csv"
    lines = p.read_text().splitlines()
    header = lines[1].split(",")
    k = header.index("dvy2_m2_per_s2")
    p.write_text("\n".join([lines[0]] + [",".join(v for j, v in enumerate(ln.split(",")) if j != k) for ln in lines[1:]]) + "\n")
    (row,) = dvr.analyse(tmp_path)
    assert math.isnan(row["lc_full_bulk"]) and math.isfinite(row["lc_x_bulk"])
    assert "| frictional | full | bulk | 0 | n/a |" in dvr.table([row])


def test_x_reading_equals_the_incline_own_value():
    # a committed paper-grain run (docs/reproduction/dt_study): the incline computed lc_over_d in C++
    run = REPO / "docs" / "reproduction" / "dt_study" / "fric_t24_dt10_s1"
    js = json.loads((run / "summary.json").read_text())
    cols = dvr.read_profiles(run / "profiles.csv")
    lc = dvr.lc_over_d(cols, js["parameters"]["diameter_m"], js["results"]["H_d"], "x", "bulk")
    assert lc == pytest.approx(js["microscopic"]["lc_over_d"], rel=1e-8)
