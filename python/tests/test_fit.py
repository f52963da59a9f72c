"""Fits, cluster length and the scaling model: the C++ results bit for bit, analytic answers, errors."""
import math

import numpy as np
import pytest

import rheodem
from helpers import assert_same, reference


def est(e):
    return [e.value, e.error]


def test_fits_match_cpp_bit_for_bit():
    ref = reference()
    x, s = ref["fit.x"], ref["fit.sigma"]
    y = ref["fit.y_lin"]
    for name, f in (("linear", rheodem.fit_linear(x, y)),
                    ("linear_w", rheodem.fit_linear(x, y, s, rheodem.FitOptions(absolute_sigma=True)))):
        assert_same(est(f.intercept) + est(f.slope) + [f.covariance, f.chi2_reduced], ref["fit." + name], name)
    p = rheodem.fit_proportional(x, y)
    assert_same(est(p.slope) + [p.chi2_reduced], ref["fit.proportional"], "proportional")
    pw = rheodem.fit_power_law(x, ref["fit.y_pow"])
    assert_same(est(pw.prefactor) + est(pw.exponent) + [pw.chi2_reduced], ref["fit.power"], "power law")
    for tag, fit in (("above", rheodem.fit_power_law_above_threshold), ("below", rheodem.fit_power_law_below_threshold)):
        f = fit(x, ref["fit.y_" + tag])
        assert_same(est(f.threshold) + est(f.amplitude) + est(f.exponent) + [f.chi2_reduced, f.converged],
                    ref["fit." + tag], tag)
    e = rheodem.fit_exponential(x, ref["fit.y_exp"])
    assert_same(est(e.amplitude) + est(e.decay_time) + [e.chi2_reduced], ref["fit.exponential"], "exponential")
    c = rheodem.fit_crossover(x, ref["fit.y_cross"])
    assert_same(est(c.a) + est(c.b) + est(c.beta) + [c.chi2_reduced], ref["fit.crossover"], "crossover")


def test_cluster_length_matches_cpp_and_its_definition():
    ref = reference()
    snap_dvx2, snap_gd = ref["profile.exact.dvx2"], ref["profile.exact.gammadot"]
    p = rheodem.cluster_length(snap_dvx2, snap_gd, 1e-3, first=2, last=15)
    assert_same(p.lc_over_d, ref["cluster.lc_over_d"], "l_c / d")
    assert_same([p.ratio_of_averages, p.average_of_ratios, p.slabs_used], ref["cluster.scalars"], "averages")
    ok = np.isfinite(p.lc_over_d)
    np.testing.assert_allclose(p.lc_over_d[ok], np.sqrt(snap_dvx2[ok]) / (np.abs(snap_gd[ok]) * 1e-3), rtol=1e-15)


def test_scaling_model_matches_cpp():
    ref = reference()
    sc = rheodem.check_scaling_exponents((0.95, 0.03), rheodem.Estimate(0.52, 0.01), (0.45, 0.05))
    got = []
    for ec in sc.exponents:
        got += [ec.predicted_lo, ec.predicted_hi, ec.agrees, ec.nu_lo, ec.nu_hi]
    assert_same(got + [sc.nu_lo, sc.nu_hi, sc.consistent], ref["scaling.check"], "scaling check")
    assert [e.name for e in sc.exponents] == ["alpha", "beta", "gamma"]
    assert_same([rheodem.hard_sphere_pressure(0.55, 0.64, 1e-9, 1e-3), rheodem.predicted_correlation_time(3.0, 20.0),
                 rheodem.predicted_shear_rate(9.81, 0.58, 5e-3, 1e-3, 0.42, 0.36, 0.52),
                 rheodem.driving_power(2500, 0.58, 9.81, 5e-3, 1e-3, 0.42, 0.36, 20.0),
                 rheodem.collisional_power(1e-6, 1e-4, 0.01)], ref["scaling.values"], "scaling values")


def test_analytic_answers():
    x = np.linspace(0.0, 1.0, 11)
    f = rheodem.fit_linear(x, 2.0 + 3.0 * x)
    assert f.slope.value == pytest.approx(3.0, abs=1e-12) and f.intercept.value == pytest.approx(2.0, abs=1e-12)
    assert f.slope.error < 1e-12 and f.points == 11
    xp = np.geomspace(1e-3, 1.0, 12)
    pw = rheodem.fit_power_law(xp, 0.7 * xp**-0.5)
    assert pw.exponent.value == pytest.approx(0.5, abs=1e-12) and pw.prefactor.value == pytest.approx(0.7, rel=1e-12)
    t = rheodem.fit_power_law_above_threshold(xp, 0.38 + 0.6 * xp**0.45)
    assert t.converged and t.exponent.value == pytest.approx(0.45, rel=1e-6) and t.threshold.value == pytest.approx(0.38, rel=1e-6)
    e = rheodem.fit_exponential(xp, 1.2 * np.exp(-xp / 0.05))
    assert e.decay_time.value == pytest.approx(0.05, rel=1e-8)
    # the model's exponents at nu = 0.5 (alpha, beta, gamma) = (1, 1/2, 1/2)
    assert (rheodem.alpha_of_nu(0.5), rheodem.beta_of_nu(0.5), rheodem.gamma_of_nu(0.5)) == (1.0, 0.5, 0.5)
    assert rheodem.nu_of_beta(rheodem.beta_of_nu(0.6)) == pytest.approx(0.6, rel=1e-15)
    assert rheodem.hard_sphere_reduced_pressure(0.32, 0.64) == pytest.approx(2.0, rel=1e-15)
    assert rheodem.check_scaling_exponents((1.0, 0.0), (0.5, 0.0), (0.5, 0.0)).consistent
    assert not rheodem.check_scaling_exponents((0.5, 0.01), (0.5, 0.01), (math.nan, math.nan)).consistent


def test_bad_arguments_raise():
    x = np.linspace(1.0, 2.0, 5)
    with pytest.raises(rheodem.ParameterError, match="linear fit points = 2"):
        rheodem.fit_linear(x[:2], x[:2])
    with pytest.raises(rheodem.ParameterError, match="sigma length"):
        rheodem.fit_linear(x, x, np.ones(3))
    with pytest.raises(rheodem.ParameterError, match="y size"):
        rheodem.fit_power_law(x, x[:4])
    with pytest.raises(rheodem.ParameterError, match="power-law fit x = -1"):
        rheodem.fit_power_law(-x, x)
    with pytest.raises(rheodem.ParameterError, match="non-finite"):
        rheodem.fit_linear(x, np.array([1, 2, np.nan, 4, 5.0]))
    with pytest.raises(rheodem.ParameterError, match="hard-sphere EOS phi"):
        rheodem.hard_sphere_reduced_pressure(0.7, 0.64)
    with pytest.raises(rheodem.ParameterError, match="cluster length d"):
        rheodem.cluster_length(np.ones(3), np.ones(3), 0.0)
    with pytest.raises(rheodem.ParameterError, match="Estimate tuple length"):
        rheodem.Estimate((1.0,))
    with pytest.raises(TypeError):  # the same tuple where an Estimate is expected
        rheodem.check_scaling_exponents((1.0,), (0.5, 0.0), (0.5, 0.0))
    with pytest.raises(TypeError):
        rheodem.fit_linear("not an array", x)
