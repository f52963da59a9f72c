"""MSD, the multiple-tau correlator and the Kubo analysis: the C++ results bit for bit,
brute-force numpy references at the lags computed without block averages, analytic answers."""
import numpy as np
import pytest

import rheodem
from helpers import assert_same, reference

N_MSD, N_CORR = 40, 30


def msd_result():
    pos = reference()["msd.positions"].reshape(-1, N_MSD, 3)
    acc = rheodem.MsdAccumulator(N_MSD, 0.01, rheodem.MultipleTauParams(buffer=8, block=2, levels=7), groups=4,
                                 slab_z_lo=0.0, slab_width=2e-3, slab_count=3)
    for x in pos:
        acc.add(x)
    assert acc.samples == len(pos)
    return acc.result(), pos


def correlator_result():
    ref = reference()
    w, z = ref["corr.w"].reshape(-1, N_CORR), ref["corr.z"].reshape(-1, N_CORR)
    c = rheodem.MultipleTauCorrelator(N_CORR, 0.01, rheodem.MultipleTauParams(buffer=16, block=2, levels=8), groups=4,
                                      slab_z_lo=0.0, slab_width=0.5, slab_count=2)
    for ws, zs in zip(w, z):
        c.add(ws, zs)
    return c.result(), w


def test_msd_matches_cpp_bit_for_bit():
    ref = reference()
    r, _ = msd_result()
    for name, got in (("t", r.t), ("total.x", r.total.x), ("total.y", r.total.y), ("total.z", r.total.z),
                      ("total.pairs", r.total.pairs), ("group1.z", r.groups[1].z), ("slab2.z", r.slabs[2].z)):
        assert_same(got, ref["msd." + name], name)
    f = rheodem.fit_diffusion(r, "z")
    assert_same(tuple(f.diffusion), ref["msd.fit.diffusion"], "D")
    assert_same([f.diffusive, f.fit_error, f.group_error, f.intercept, f.t_lo, f.t_hi, f.points],
                ref["msd.fit.scalars"], "fit scalars")
    assert_same(f.local_slope, ref["msd.fit.local_slope"], "local slope")
    rule = rheodem.DiffusionRule(slope_tolerance=0.2, slope_window=2.0, max_lag_fraction=0.5, min_span=3.0, min_points=3)
    assert_same(tuple(rheodem.fit_diffusion(r.t, r.total.x, rule).diffusion), ref["msd.fit_x.diffusion"], "D_x")


def test_msd_against_brute_force_and_random_walk():
    r, pos = msd_result()
    lags = [int(g) for g in rheodem.multiple_tau_lags(rheodem.MultipleTauParams(buffer=8, block=2, levels=7))[1:]]
    assert lags[:11] == [1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 14]
    # level 0 (lags 1..7): every origin; level 1 (8..14): the even origins, exact displacements
    for k, lag in enumerate(lags[:11]):
        origins = np.arange(0, len(pos) - lag, 1 if lag < 8 else 2)
        d = pos[origins + lag] - pos[origins]
        np.testing.assert_allclose(r.total.z[k], np.mean(d[:, :, 2] ** 2), rtol=1e-12)
        np.testing.assert_allclose(r.total.x[k], np.mean(d[:, :, 0] ** 2), rtol=1e-12)
    # steps uniform in [-1e-4, 1e-4] per axis and sample: D = (1e-4)^2 / 3 / (2 dt)
    f = rheodem.fit_diffusion(r, "z")
    assert f.diffusive
    assert f.diffusion.value == pytest.approx(1e-8 / 3 / 0.02, rel=0.15)


def test_correlator_and_kubo_match_cpp_bit_for_bit():
    ref = reference()
    r, _ = correlator_result()
    assert_same(r.t, ref["corr.t"], "t")
    assert_same(r.total.c, ref["corr.total.c"], "C")
    assert_same(r.total.covariance, ref["corr.total.covariance"], "covariance")
    assert_same(r.total.pairs, ref["corr.total.pairs"], "pairs")
    assert_same([r.total.variance, r.total.mean], ref["corr.total.stats"], "stats")
    assert_same(r.groups[0].c, ref["corr.group0.c"], "group 0")
    assert_same(r.slabs[1].c, ref["corr.slab1.c"], "slab 1")
    k = rheodem.kubo_analysis(r)
    for name, est in (("tau", k.exponential.tau), ("amplitude", k.exponential.amplitude),
                      ("tau_integral", k.tau_integral), ("diffusion", k.diffusion), ("variance", k.variance)):
        assert_same(tuple(est), ref["kubo." + name], name)
    assert_same([k.t_cut, k.truncated, k.exponential.t_hi], ref["kubo.scalars"], "kubo scalars")
    assert_same(k.running_diffusion, ref["kubo.running_diffusion"], "running D")
    i = rheodem.integrate_correlation(r.t, r.total.c, 0.37)
    assert_same([i.value, i.t_end, i.truncated], ref["kubo.integral"], "integral")
    assert_same(i.running, ref["kubo.integral.running"], "running integral")
    c = rheodem.compare_kubo_msd(k.diffusion, (1.1 * k.diffusion.value, 0.05 * k.diffusion.value))
    assert_same([c.ratio, c.difference, c.combined_error, c.pull, c.agree], ref["kubo.compare"], "comparison")


def test_correlator_against_brute_force_and_ar1():
    r, w = correlator_result()
    mean, var = w.mean(), np.mean(w * w) - w.mean() ** 2
    assert r.total.mean == pytest.approx(mean, rel=1e-10) and r.total.variance == pytest.approx(var, rel=1e-10)
    for lag in range(16):  # level 0: raw samples, every origin
        a, b = w[: len(w) - lag], w[lag:]
        cov = np.mean(a * b) - a.mean() * b.mean()
        assert r.total.c[lag] == pytest.approx(cov / var, rel=1e-9, abs=1e-12)
    # AR(1) with C(t) = exp(-t / 0.1) and variance 1/3
    k = rheodem.kubo_analysis(r)
    assert k.exponential.ok
    assert k.exponential.tau.value == pytest.approx(0.1, rel=0.15)
    assert k.variance.value == pytest.approx(1 / 3, rel=0.05)
    assert k.tau_integral.value == pytest.approx(0.1, rel=0.2)


def test_bad_arguments_raise():
    acc = rheodem.MsdAccumulator(4, 0.01)
    with pytest.raises(rheodem.ParameterError, match="msd sample size = 3"):
        acc.add(np.zeros((3, 3)))
    with pytest.raises(rheodem.ParameterError, match="shape"):
        acc.add(np.zeros(12))
    with pytest.raises(rheodem.ParameterError) as e:
        rheodem.MsdAccumulator(4, -0.01)
    assert e.value.parameter == "msd sample dt"
    with pytest.raises(rheodem.ParameterError, match="a multiple of block"):
        rheodem.MultipleTauCorrelator(4, 0.01, rheodem.MultipleTauParams(buffer=15, block=2))
    c = rheodem.MultipleTauCorrelator(4, 0.01, slab_width=0.5, slab_count=2)
    with pytest.raises(rheodem.ParameterError, match="heights size"):
        c.add(np.zeros(4))
    with pytest.raises(rheodem.ParameterError, match="axis"):
        rheodem.fit_diffusion(msd_result()[0], "w")
    with pytest.raises(rheodem.ParameterError, match="msd length"):
        rheodem.fit_diffusion(np.arange(5.0), np.arange(4.0))
    with pytest.raises(rheodem.ParameterError, match="kubo fit_threshold"):
        rheodem.fit_correlation_time(np.arange(5.0), np.ones(5), rheodem.KuboParams(fit_threshold=1.5))
