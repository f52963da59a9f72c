"""rheodem.incline.run returns the run's profiles as numpy arrays: the columns of its profiles.csv,
in the file's order, at full precision (the file has 10 significant digits)."""
import json

import numpy as np
import pytest

import rheodem

SMALL = dict(lx=6, ly=6, H=6, tilt_duration=0.1, max_transient=0.3, measure=0.1, quiet=True, plots=False)


def read_csv(path):
    """The header's column names and the values, one row per slab (line 1 is a comment)."""
    with open(path) as f:
        comment, header = f.readline(), f.readline()
    assert comment.startswith("#")
    return header.strip().split(","), np.loadtxt(path, delimiter=",", skiprows=2, ndmin=2)


def assert_profiles_are_the_csv(profiles, path):
    names, table = read_csv(path)
    assert list(profiles) == names  # the same columns, in the file's order
    rounded_away = 0
    for j, name in enumerate(names):
        a = profiles[name]
        assert isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == (table.shape[0],), name
        column = table[:, j]
        assert np.array_equal(np.isnan(a), np.isnan(column)), f"{name}: NaN at other slabs"
        finite = ~np.isnan(a)
        # the file prints each value as C++ does at precision 10 (printf %.10g): read back, the
        # array's value printed so is the file's value, to the last bit
        printed = np.array([float("%.10g" % x) for x in a[finite]])
        assert np.array_equal(printed, column[finite]), f"{name}: differs from profiles.csv beyond its 10 digits"
        rounded_away += np.count_nonzero(a[finite] != column[finite])
    # the file is not round-trip precise: the arrays carry the digits it rounds away
    assert rounded_away > 0


def test_profiles_are_the_csv_columns(tmp_path):
    summary = rheodem.incline.run(theta=24, out=tmp_path, **SMALL)
    profiles = summary["profiles"]
    assert_profiles_are_the_csv(profiles, tmp_path / "profiles.csv")
    # slabs cover the layer: z ascends by one bin width, phi is that of a dense layer somewhere
    assert np.all(np.diff(profiles["z_m"]) > 0) and 0.5 < np.nanmax(profiles["phi"]) < 0.75
    # the summary's other keys are summary.json's
    with open(tmp_path / "summary.json") as f:
        assert json.load(f) == {k: v for k, v in summary.items() if k != "profiles"}


def test_a_restarted_run_returns_its_profiles(tmp_path):
    with pytest.raises(KeyboardInterrupt):
        rheodem.incline.run(theta=24, out=tmp_path, stop_at_step=20000, **SMALL)
    summary = rheodem.incline.run(restart=tmp_path / "checkpoint.ckpt", quiet=True, plots=False)
    assert summary["protocol"]["restarts"] == 1 and not summary["protocol"]["interrupted"]
    assert_profiles_are_the_csv(summary["profiles"], tmp_path / "profiles.csv")
