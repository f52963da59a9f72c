"""Shared by the Python tests: the C++ reference results and bit-for-bit comparison."""
import os
import subprocess

import numpy as np

_cache = {}


def reference():
    """Runs python_reference once and parses its output: name -> float64 array, or str."""
    if "ref" not in _cache:
        work = os.environ.get("RHEODEM_PYTHON_WORK", "python_work")
        os.makedirs(work, exist_ok=True)
        out = os.path.join(work, "reference.txt")
        # argument vector, no shell: the paths are passed as they are
        subprocess.run([os.environ["RHEODEM_PYTHON_REFERENCE"], out, os.path.join(work, "dumps")], check=True)
        ref = {}
        with open(out) as f:
            for line in f:
                name, count, rest = (line.rstrip("\n").split(" ", 2) + [""])[:3]
                if count == "s":
                    ref[name] = rest
                else:
                    values = [float.fromhex(v) for v in rest.split()]
                    assert len(values) == int(count), name
                    ref[name] = np.array(values, dtype=np.float64)
        _cache["ref"] = ref
    return _cache["ref"]


def vec3(a):
    return np.asarray(a).reshape(-1, 3)


def assert_same(actual, expected, what=""):
    """Bit for bit: same shape, NaN at the same places, every other value identical (sign of zero too)."""
    a = np.asarray(actual, dtype=np.float64).ravel()
    e = np.asarray(expected, dtype=np.float64).ravel()
    assert a.shape == e.shape, f"{what}: {a.shape} != {e.shape}"
    nan_a, nan_e = np.isnan(a), np.isnan(e)
    assert np.array_equal(nan_a, nan_e), f"{what}: NaN at different places"
    ok = (a[~nan_a] == e[~nan_e]) & (np.signbit(a[~nan_a]) == np.signbit(e[~nan_e]))
    assert ok.all(), f"{what}: {np.count_nonzero(~ok)} of {ok.size} values differ, first at {np.flatnonzero(~ok)[0]}"
