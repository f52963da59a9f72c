"""The dump reader: frames as numpy arrays equal to the C++ reader's, errors as rheodem.DumpError."""
import numpy as np
import pytest

import rheodem
from helpers import assert_same, reference, vec3


def test_frames_match_cpp_bit_for_bit():
    ref = reference()
    frames = list(rheodem.DumpReader(ref["dump.path"]))
    assert len(frames) == 3
    for k, f in enumerate(frames):
        key = f"dump.frame{k}"
        assert_same([f.timestep, f.time, *f.lo, *f.hi], ref[key + ".header"], "header")
        assert_same(f.positions(), vec3(ref[key + ".positions"]), "unwrapped")
        assert_same(f.positions(unwrapped=False), vec3(ref[key + ".wrapped"]), "wrapped")
        assert_same(f.vectors("vx", "vy", "vz"), vec3(ref[key + ".v"]), "velocities")
        assert_same(f.radii(), ref[key + ".radii"], "radii")
        assert_same(f["zu"], ref[key + ".zu"], "zu column")
        assert f.periodic == (True, True, False) and f.atoms == 5
        assert f.columns == ["id", "type", "xs", "ys", "zu", "vx", "vy", "vz", "diameter"]
        # scaled coordinates: x = lo + xs (hi - lo)
        np.testing.assert_allclose(f.positions()[:, 0], f.lo[0] + f["xs"] * (f.hi[0] - f.lo[0]), rtol=1e-15)
        assert set(f.arrays()) == set(f.columns) and "vx" in f and "q" not in f


def test_read_dump_and_text():
    ref = reference()
    frames = rheodem.read_dump(ref["dump.path"])
    with open(ref["dump.path"]) as fh:
        again = list(rheodem.DumpReader.from_text(fh.read(), "memory"))
    assert [f.timestep for f in frames] == [f.timestep for f in again] == [0, 1000, 2000]
    assert_same(frames[2]["vz"], again[2]["vz"], "same text, same values")


def test_truncated_dump_gives_the_cpp_message_after_the_good_frames():
    ref = reference()
    reader = rheodem.DumpReader(ref["dump.truncated_path"])
    good = [next(reader), next(reader)]
    with pytest.raises(rheodem.DumpError) as e:
        next(reader)
    assert str(e.value) == ref["dump.truncated_error"]
    assert isinstance(e.value, RuntimeError)
    assert [f.timestep for f in good] == [0, 1000] and good[1].atoms == 5
    with pytest.raises(rheodem.DumpError, match="frame 3"):
        rheodem.read_dump(ref["dump.truncated_path"])


def test_bad_input_raises(tmp_path):
    with pytest.raises(rheodem.DumpError, match="not a regular file"):
        rheodem.DumpReader(str(tmp_path / "missing.lammpstrj"))
    with pytest.raises(rheodem.DumpError, match="expected ITEM: TIMESTEP"):
        next(rheodem.DumpReader.from_text("hello\n"))
    f = next(rheodem.DumpReader(reference()["dump.path"]))
    with pytest.raises(KeyError, match="no column 'q'"):
        f["q"]
    with pytest.raises(KeyError, match="no column 'wz'"):
        f.vectors("vx", "vy", "wz")
