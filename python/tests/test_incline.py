"""rheodem.incline.run: the incline program in-process gives the program's own summary; bad
keywords raise naming the keyword and its range, before anything is written."""
import json
import os
import subprocess

import pytest

import rheodem

SMALL = dict(lx=6, ly=6, H=6, tilt_duration=0.1, max_transient=0.3, measure=0.1, quiet=True, plots=False)
FLAGS = ["--lx", "6", "--ly", "6", "--H", "6", "--tilt-duration", "0.1", "--max-transient", "0.3", "--measure", "0.1",
         "--quiet", "--no-plots"]


def without_timing(summary):
    s = json.loads(json.dumps(summary))
    for k in ("wall_time_s", "mobile_particle_steps_per_s"):  # the machine's speed, not the run's
        s["performance"].pop(k)
    return s


@pytest.mark.skipif("RHEODEM_INCLINE_EXE" not in os.environ, reason="the incline program is not built")
def test_run_equals_the_program(tmp_path):
    summary = rheodem.incline.run(theta=24, out=tmp_path / "module", **SMALL)
    summary.pop("profiles")  # the arrays of profiles.csv (test_incline_profiles.py); the rest is summary.json
    assert summary["parameters"]["theta_deg"] == 24 and summary["parameters"]["lx_d"] == 6
    assert summary["results"]["H_d"] > 5 and 0.5 < summary["results"]["phi_bulk"] < 0.65
    # argument vector, no shell
    subprocess.run([os.environ["RHEODEM_INCLINE_EXE"], "--theta", "24", *FLAGS, "--out", str(tmp_path / "program")],
                   check=True)
    with open(tmp_path / "program" / "summary.json") as f:
        program = json.load(f)
    assert without_timing(summary) == without_timing(program)  # the same run, to the last bit
    with open(tmp_path / "module" / "summary.json") as f:
        assert json.load(f) == summary
    assert (tmp_path / "module" / "profiles.csv").read_text() == (tmp_path / "program" / "profiles.csv").read_text()


def test_options_are_the_program_flags():
    values, switches = rheodem.incline.keywords
    usage = rheodem.incline.usage()
    flags = {w.split()[0].rstrip(",") for w in usage.split("--")[1:]}
    documented = {f.replace("-", "_") for f in flags} - {"help", "no_plots", "config", "version"}
    assert documented == set(values) | set(switches) - {"plots"}


def test_bad_values_raise_naming_the_keyword(tmp_path):
    out = tmp_path / "bad"
    with pytest.raises(rheodem.ParameterError) as e:
        rheodem.incline.run(theta=95, out=out, **SMALL)
    assert e.value.parameter == "theta" and e.value.value == "95 deg" and e.value.allowed == "[0, 90) deg"
    with pytest.raises(rheodem.ParameterError) as e:
        rheodem.incline.run(blocks=1, out=out, **SMALL)
    assert e.value.parameter == "blocks" and e.value.allowed == "[2, 100]"
    with pytest.raises(rheodem.ParameterError, match="mu_s/mu_r"):
        rheodem.incline.run(friction="frictionless", mu_s=0.3, out=out, **SMALL)
    with pytest.raises(rheodem.ParameterError, match="friction = 'wet'"):
        rheodem.incline.run(friction="wet", out=out, **SMALL)
    with pytest.raises(rheodem.ParameterError, match="lx = True"):
        rheodem.incline.run(**{**SMALL, "lx": True}, out=out)
    with pytest.raises(rheodem.ParameterError, match="quiet = 'yes'"):
        rheodem.incline.run(**{**SMALL, "quiet": "yes"}, out=out)
    with pytest.raises(TypeError, match="unknown keyword 'angle'"):
        rheodem.incline.run(angle=24, out=out, **SMALL)
    # check(): the same checks, running nothing
    with pytest.raises(rheodem.ParameterError) as e:
        rheodem.incline.check(theta=95, out=out, **SMALL)
    assert e.value.parameter == "theta" and e.value.allowed == "[0, 90) deg"
    with pytest.raises(TypeError, match="unknown keyword 'angle'"):
        rheodem.incline.check(angle=24, out=out, **SMALL)
    assert rheodem.incline.check(theta=24, out=out, **SMALL) is None
    assert not out.exists()  # refused before anything is written


def test_a_failed_run_raises_with_the_program_message(tmp_path):
    rheodem.incline.run(theta=20, out=tmp_path, measure=0.05, **{k: v for k, v in SMALL.items() if k != "measure"})
    with pytest.raises(rheodem.incline.RunError, match="already holds results"):
        rheodem.incline.run(theta=20, out=tmp_path, **SMALL)
