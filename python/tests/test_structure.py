"""Layering and local structure: the C++ results bit for bit, textbook values of perfect lattices, errors."""
import numpy as np
import pytest

import rheodem
from helpers import assert_same, reference, vec3

D = 1e-3
A = np.sqrt(2.0) * D  # FCC cubic cell whose nearest neighbours are at d


def params():
    return rheodem.StructureParams(d=D, lx=4 * A, ly=4 * A)


def layering_params():
    return rheodem.LayeringParams(d=D, lx=4 * A, ly=4 * A, z_lo=-0.5 * D, z_hi=6 * A)


def fcc(cells_xy, cells_z):
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    ijk = np.array([[i, j, k] for i in range(cells_xy) for j in range(cells_xy) for k in range(cells_z)], float)
    return (A * (ijk[:, None, :] + basis[None, :, :])).reshape(-1, 3)


def test_local_structure_matches_cpp_bit_for_bit():
    ref = reference()
    x = vec3(ref["structure.x"])
    s = rheodem.local_structure(x, params=params())
    assert len(s) == len(x) and len(s.neighbors) == len(x)
    assert_same(s.neighbors.index, ref["structure.neighbors"], "neighbours")
    assert_same(s.q4.q, ref["structure.q4"], "q4")
    assert_same(s.q6.q, ref["structure.q6"], "q6")
    assert_same(s.q6.qbar, ref["structure.qbar6"], "qbar6")
    assert_same(s.solid_bonds, ref["structure.solid_bonds"], "solid bonds")
    assert_same(s.crystal, ref["structure.crystal"], "crystal")
    assert s.crystal.dtype == bool and s.q6.qlm.shape == (len(x), 7)
    m = rheodem.structure_summary(x, params=params())
    assert_same([m.q4, m.q6, m.qbar4, m.qbar6, m.crystal_fraction, len(m.slabs)], ref["structure.summary"], "summary")


def test_layering_and_order_match_cpp_bit_for_bit():
    ref = reference()
    x = vec3(ref["structure.x"])
    lay = rheodem.layering_profile(x, params=layering_params())
    for name in ("phi", "amplitude", "wavelength", "window_phi"):
        assert_same(getattr(lay, name), ref["layering." + name], name)
    assert_same(rheodem.fine_phi_profile(x, params=layering_params()), ref["layering.phi"], "fine phi")
    assert_same(rheodem.layering_from_phi(lay.phi, layering_params()).amplitude, ref["layering.amplitude"], "from phi")
    v = rheodem.classify_order(x, structure_params=params(), layering_params=layering_params(),
                               rule=rheodem.OrderedFlowRule(z_base=-0.5 * D, min_height=0.0, z_top=6 * A))
    assert_same([v.ordered, v.layering, v.crystal_fraction, v.windows, v.grains, v.from_z, v.to_z, v.thin_layer],
                ref["layering.verdict"], "verdict")


def test_textbook_values_of_fcc():
    x = fcc(4, 4)
    s = rheodem.local_structure(x, params=rheodem.StructureParams(d=D, lx=4 * A, ly=4 * A))
    # grains away from the open z faces have the 12 FCC neighbours
    inner = (x[:, 2] > 0.9 * A) & (x[:, 2] < 2.6 * A)
    counts = np.diff(s.neighbors.offset)
    assert (counts[inner] == 12).all()
    np.testing.assert_allclose(s.q4.q[inner], 0.19094, atol=5e-5)
    np.testing.assert_allclose(s.q6.q[inner], 0.57452, atol=5e-5)
    assert s.crystal[inner].all()


def test_layering_of_stacked_planes_against_numpy():
    # close-packed-like planes at 0.9 d: the layering picks that wavelength
    z = np.repeat(np.arange(10) * 0.9 * D, 50)
    rng = np.random.default_rng(7)
    x = np.column_stack([rng.uniform(0, 10 * D, z.size), rng.uniform(0, 10 * D, z.size), z])
    p = rheodem.LayeringParams(d=D, lx=10 * D, ly=10 * D, z_lo=-D, z_hi=10 * D)
    lay = rheodem.layering_profile(x, params=p)
    # phi integrates to the grains' volume over the box area
    total = np.sum(lay.phi) * (D / 20) * (10 * D) ** 2
    assert total == pytest.approx(z.size * np.pi / 6 * D**3, rel=1e-12)
    inside, used = lay.average(1.0 * D, 7.0 * D)
    assert used > 0 and inside > 0.3
    assert np.nanmedian(lay.wavelength) == pytest.approx(0.9 * D, rel=0.03)


def test_bad_arguments_raise():
    x = fcc(2, 2)
    with pytest.raises(rheodem.ParameterError, match="radius length"):
        rheodem.local_structure(x, np.ones(3), params())
    with pytest.raises(rheodem.ParameterError, match=r"x shape = \(32,\)"):
        rheodem.local_structure(x[:, 0], params=params())
    with pytest.raises(rheodem.ParameterError, match="bond_threshold"):
        rheodem.local_structure(x, params=rheodem.StructureParams(d=D, bond_threshold=2.0))
    with pytest.raises(rheodem.ParameterError, match="LayeringParams.lx"):
        rheodem.layering_profile(x, params=rheodem.LayeringParams(d=D, z_hi=D))
    with pytest.raises(TypeError, match="unknown keyword"):
        rheodem.OrderedFlowRule(z_bottom=0.0)
