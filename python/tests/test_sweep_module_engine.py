"""examples/paper_sweep: a grid given from Python as a list (sweep.run_grid), run through the module
engine (rheodem.incline.run in worker processes), gives the subprocess engine's run directories
and summaries to the last bit; it resumes interrupted runs from their checkpoints and recomputes
no finished run; a bad run in the list is refused, naming it and its key, before anything runs."""
import json
import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples" / "paper_sweep"))
import sweep  # noqa: E402

# the sizes of the sweep's own test grids: base 6 d x 6 d, H_i 6 d, a few tenths of a second
SMALL = {"friction": "frictional", "H": 6, "theta": 24, "lx": 6, "ly": 6, "measure": 0.1, "max_transient": 0.3,
         "tilt_duration": 0.1}
RUNS = [SMALL, dict(SMALL, friction="frictionless", theta=12, restitution=0.6)]
EXE = os.environ.get("RHEODEM_INCLINE_EXE")


def without_wall_times(summary):
    s = json.loads(json.dumps(summary))
    for k in ("wall_time_s", "mobile_particle_steps_per_s"):  # the machine's speed, not the run's
        s["performance"].pop(k)
    return s


def contents(run_dir):
    return sorted(str(p.relative_to(run_dir)) for p in run_dir.rglob("*"))


@pytest.fixture(scope="module")
def by_subprocess(tmp_path_factory):
    if not EXE:
        pytest.skip("the incline program is not built")
    d = tmp_path_factory.mktemp("subprocess")
    return d, sweep.run_grid(RUNS, d, jobs=2, engine="subprocess", incline=EXE)


def test_module_engine_equals_subprocess_engine(tmp_path, by_subprocess):
    d_sub, expected = by_subprocess
    got = sweep.run_grid(RUNS, tmp_path, jobs=2, engine="module")
    assert list(got) == list(expected) and len(got) == 2
    for name in got:
        assert got[name] is not None and not got[name]["protocol"]["interrupted"], name
        assert without_wall_times(got[name]) == without_wall_times(expected[name]), name
        assert contents(tmp_path / "runs" / name) == contents(d_sub / "runs" / name)
        assert (tmp_path / "runs" / name / "profiles.csv").read_text() == \
            (d_sub / "runs" / name / "profiles.csv").read_text()
    plain, other = got.values()
    assert other["parameters"]["restitution"] == 0.6 != plain["parameters"]["restitution"]  # the extra flag arrived
    log = (tmp_path / "logs" / f"{next(iter(got))}.log").read_text()
    assert "rheodem.incline.run(" in log and "# exit status 0" in log


def test_module_engine_resumes_and_keeps_finished_runs(tmp_path, by_subprocess):
    _, expected = by_subprocess
    runs = RUNS[:1]
    name = next(iter(expected))
    first = sweep.run_grid(runs, tmp_path, engine="module", stop_at_step=20000)  # every run interrupted
    assert first[name]["protocol"]["interrupted"] and (tmp_path / "runs" / name / "checkpoint.ckpt").is_file()
    resumed = sweep.run_grid(runs, tmp_path, engine="module")
    assert resumed[name]["protocol"]["restarts"] == 1 and not (tmp_path / "runs" / name / "checkpoint.ckpt").exists()
    # a run continued from its checkpoint is the run that never stopped, to the last bit
    for part in ("results", "microscopic", "structure", "system"):
        assert resumed[name][part] == expected[name][part], part
    assert "restart from checkpoint" in (tmp_path / "logs" / f"{name}.log").read_text()
    summary = tmp_path / "runs" / name / "summary.json"
    before = summary.stat().st_mtime_ns
    assert sweep.run_grid(runs, tmp_path, engine="module") == resumed and summary.stat().st_mtime_ns == before


@pytest.mark.parametrize("engine", ["module", "subprocess"])
def test_a_bad_run_is_refused_naming_it(tmp_path, engine):
    if engine == "subprocess" and not EXE:
        pytest.skip("the incline program is not built")
    out = tmp_path / "refused"
    for bad, named in (({"bogus": 1}, '"bogus"'), ({"out": "x"}, '"out"'), ({"restitution": 2}, "restitution")):
        with pytest.raises(sweep.user_grid.GridError) as e:
            sweep.run_grid([SMALL, dict(SMALL, **bad)], out, engine=engine, incline=EXE)
        assert str(e.value).startswith("runs[1]: ") and named in str(e.value), str(e.value)
    assert not out.exists()  # refused before anything is written
    with pytest.raises(ValueError, match="engine"):
        sweep.run_grid([SMALL], out, engine="threads")
