"""ProfileBinner and its snapshot: the C++ results bit for bit, a brute-force numpy reference, errors."""
import numpy as np
import pytest

import rheodem
from helpers import assert_same, reference, vec3

D = 1e-3
COLUMNS = ["z", "phi", "vx", "vy", "vz", "dvx2", "dvx2_local", "dvy2", "dvz2", "gammadot", "rho_p", "sigma",
           "sigma_kinetic", "pressure", "mu", "inertial"]


def params():
    return rheodem.ProfileParams(z_lo=0.0, z_hi=12 * D, lx=10 * D, ly=10 * D, d=D, z_base=0.5 * D)


def fed_binners():
    ref = reference()
    exact, centre = rheodem.ProfileBinner(params()), rheodem.ProfileBinner(params(), weight="centre")
    r, m = ref["profile.radius"], ref["profile.mass"]
    for s in range(3):
        k = f"profile.sample{s}"
        x, v = vec3(ref[k + ".x"]), vec3(ref[k + ".v"])
        exact.add_sample(x, v, r, m, contact_i=ref[k + ".contact_i"].astype(np.int64),
                         contact_branch=vec3(ref[k + ".branch"]), contact_force=vec3(ref[k + ".force"]))
        centre.add_sample(x, v, r, m)
    return exact, centre


def test_snapshot_matches_cpp_bit_for_bit():
    ref = reference()
    exact, centre = fed_binners()
    assert exact.samples == 3 and exact.contact_samples == 3 and centre.contact_samples == 0
    for tag, binner in (("exact", exact), ("centre", centre)):
        snap = binner.snapshot()
        for c in COLUMNS:
            assert_same(getattr(snap, c), ref[f"profile.{tag}.{c}"], f"{tag}.{c}")
        zh = snap.free_surface()
        assert_same(zh, ref[f"profile.{tag}.free_surface"], "free surface")
        assert_same(snap.bulk_average(snap.phi, zh, 1e-3), ref[f"profile.{tag}.bulk_phi"], "bulk phi")


def test_centre_count_against_numpy_brute_force():
    ref = reference()
    _, centre = fed_binners()
    snap = centre.snapshot()
    r, m = ref["profile.radius"], ref["profile.mass"]
    vol = 10 * D * 10 * D * D
    phi = np.zeros(12)
    mass, mom = np.zeros(12), np.zeros(12)
    for s in range(3):
        x, v = vec3(ref[f"profile.sample{s}.x"]), vec3(ref[f"profile.sample{s}.v"])
        k = np.floor(x[:, 2] / D).astype(int)
        np.add.at(phi, k, 4 / 3 * np.pi * r**3 / vol / 3)
        np.add.at(mass, k, m)
        np.add.at(mom, k, m * v[:, 0])
    np.testing.assert_allclose(snap.phi, phi, rtol=1e-12)
    occupied = mass > 0
    np.testing.assert_allclose(snap.vx[occupied], mom[occupied] / mass[occupied], rtol=1e-12)
    assert np.isnan(snap.vx[~occupied]).all()
    # the layer fills z < 10 d: the free surface lies near 10 d, not at the top of the binned range
    assert 9 * D < snap.free_surface() < 10.5 * D


def test_columns_are_read_only_views():
    exact, _ = fed_binners()
    snap = exact.snapshot()
    assert snap.sigma.shape == (12, 3, 3) and len(snap) == 12
    assert not snap.phi.flags.writeable
    assert snap.phi.base is not None  # a view of the C++ result, not a copy
    with pytest.raises(ValueError):
        snap.phi[0] = 1.0


def test_merge_equals_one_binner_fed_twice():
    ref = reference()
    a, b, both = (rheodem.ProfileBinner(params()) for _ in range(3))
    r, m = ref["profile.radius"], ref["profile.mass"]
    for s, target in ((0, a), (1, b)):
        x, v = vec3(ref[f"profile.sample{s}.x"]), vec3(ref[f"profile.sample{s}.v"])
        target.add_sample(x, v, r, m)
        both.add_sample(x, v, r, m)
    a.merge(b)
    assert a.samples == 2
    # the same sums added in another order: equal to rounding (a variance <vv> - <v>^2 loses digits)
    np.testing.assert_allclose(a.snapshot().dvx2, both.snapshot().dvx2, rtol=1e-9)
    np.testing.assert_allclose(a.snapshot().phi, both.snapshot().phi, rtol=1e-12)


def test_bad_arguments_raise():
    ref = reference()
    x, v = vec3(ref["profile.sample0.x"]), vec3(ref["profile.sample0.v"])
    r, m = ref["profile.radius"], ref["profile.mass"]
    b = rheodem.ProfileBinner(params())
    with pytest.raises(rheodem.ParameterError, match=r"x shape = \(300, 2\)"):
        b.add_sample(x[:, :2], v, r, m)
    with pytest.raises(rheodem.ParameterError) as e:
        b.add_sample(x, v, r[:-1], m)
    assert e.value.parameter == "span sizes (x, v, radius, mass)" and e.value.allowed == "all equal"
    with pytest.raises(rheodem.ParameterError, match="contact index i = 300"):
        b.add_sample(x, v, r, m, contact_i=[300], contact_branch=[[0, 0, D]], contact_force=[[0, 0, 1]])
    with pytest.raises(rheodem.ParameterError, match="all three or none"):
        b.add_sample(x, v, r, m, contact_i=[0])
    with pytest.raises(rheodem.ParameterError) as e:
        rheodem.ProfileBinner(z_lo=0.0, z_hi=1e-2, lx=-1.0, ly=1e-2)
    assert e.value.parameter == "ProfileParams.lx" and e.value.value == "-1 m" and e.value.allowed == "(0, inf) m"
    assert isinstance(e.value, ValueError)
    skewed = np.zeros(x.size * 8 + 1, np.uint8)[1:].view(np.float64).reshape(x.shape)  # misaligned by 1 byte
    assert not skewed.flags.aligned
    with pytest.raises(rheodem.ParameterError, match="x buffer = not aligned for float64"):
        b.add_sample(skewed, v, r, m)
    with pytest.raises(rheodem.ParameterError, match="weight"):
        rheodem.ProfileBinner(params(), weight="gaussian")
    with pytest.raises(TypeError, match="unknown keyword 'widht'"):
        rheodem.ProfileParams(widht=1e-3)
    with pytest.raises(rheodem.ParameterError, match="column length"):
        b.snapshot().bulk_average(np.zeros(3), 1e-2)
