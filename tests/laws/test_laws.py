"""Constitutive laws: derivatives vs finite differences, limits, monotonicity, the fiber fit."""

import numpy as np
import pytest

from mol_paper import presets as P
from mol_paper.laws import capillarity, fibers
from mol_paper.laws.linear import LinearRetention
from mol_paper.laws.regularisation import RegularisedLaw

LAW = LinearRetention.of(P.MONDI_CF, P.DW)


def fd(f, x, h):
    return (f(x + h) - f(x - h)) / (2 * h)


def test_young_laplace_pressure_range():
    # p_c,min = 2γcosθ/r_max (eq. 2.6)
    c = 2 * 0.072 * np.cos(np.radians(65))
    assert LAW.pc_min == pytest.approx(c / 2.05e-6)
    assert LAW.pc_max == pytest.approx(c / 0.05e-6)
    r = capillarity.young_laplace_radius(LAW.pc_min, 0.072, 65.0)
    assert r == pytest.approx(2.05e-6)


def test_retention_limits_and_monotonicity():
    p = np.geomspace(LAW.pc_min / 10, LAW.pc_max * 10, 2001)
    s = LAW.saturation(p)
    assert s[0] == 1.0 and s[-1] == 0.0
    assert np.all(np.diff(s) <= 0)
    assert LAW.saturation(LAW.pc_min) == pytest.approx(1.0)
    assert LAW.saturation(LAW.pc_max) == pytest.approx(0.0)


def test_eq_2_9_is_eq_2_8_through_young_laplace():
    # S_p(p_c(r)) == (r − r_min)/(r_max − r_min)
    r = np.linspace(0.05e-6, 2.05e-6, 50)
    p = capillarity.young_laplace_pressure(r, 0.072, 65.0)
    np.testing.assert_allclose(LAW.saturation(p), (r - 0.05e-6) / 2e-6, atol=1e-12)
    np.testing.assert_allclose(LAW.pressure(LAW.saturation(p)), p, rtol=1e-12)


def test_permeability_limits():
    assert LAW.permeability(0.0) == 0.0
    k_sat = 0.4518 / (24 * 600) * ((2.05e-6) ** 3 - (0.05e-6) ** 3) / 2e-6   # eq. D.12
    assert LAW.permeability(1.0) == pytest.approx(k_sat, rel=1e-12)
    assert LAW.k_sat == pytest.approx(k_sat, rel=1e-12)
    s = np.linspace(0, 1, 101)
    assert np.all(np.diff(LAW.permeability(s)) > 0)


@pytest.mark.parametrize("name", ["saturation", "pressure", "permeability", "kirchhoff"])
def test_derivatives_against_finite_differences(name):
    if name in ("saturation", "kirchhoff"):
        x = np.geomspace(LAW.pc_min * 1.01, LAW.pc_max * 0.99, 40)
        h = x * 1e-6
    else:
        x = np.linspace(0.01, 0.99, 40)
        h = 1e-6
    f = getattr(LAW, name)
    d = getattr(LAW, name + "_derivative") if name != "kirchhoff" else LAW.kirchhoff_derivative
    np.testing.assert_allclose(d(x), fd(f, x, h), rtol=1e-6)


def test_kirchhoff_saturated_and_dry_branches():
    assert LAW.kirchhoff(LAW.pc_min) == pytest.approx(0.0, abs=1e-30)
    assert LAW.kirchhoff(0.0) == pytest.approx(-LAW.k_sat * LAW.pc_min)
    assert LAW.kirchhoff(LAW.pc_max * 3) == pytest.approx(LAW.kirchhoff(LAW.pc_max))


def test_regularised_retention_is_monotone_and_continuous():
    reg = RegularisedLaw(LAW, storage=1e-4, smoothing=0.02)
    u = np.linspace(-0.1, reg.u_wet + 0.1, 20001)
    p, dp = reg.pressure(u)
    s, ds = reg.saturation(u)
    assert np.all(np.diff(p) < 0) and np.all(dp < 0)
    k1 = 1 - LAW.pc_min / LAW.pc_max
    assert np.all(np.diff(s) > 0) and np.all(ds >= 1e-4 * k1 * 0.999)
    # the pseudo-compressible excess at p_c = 0 is the storage, whatever the pore spread
    assert reg.saturation(reg.u_wet)[0] == pytest.approx(1 + 1e-4, rel=1e-12)
    assert reg.pressure(reg.u_wet)[0] == pytest.approx(0.0, abs=1e-6)
    np.testing.assert_allclose(reg.inverse_saturation(s), u, atol=1e-9)
    np.testing.assert_allclose(ds[1:-1], fd(lambda x: reg.saturation(x)[0], u[1:-1], 1e-7),
                               rtol=1e-4, atol=1e-6)


def test_wetted_area_ratio_limits_and_derivative():
    args = (0.05e-6, 2.05e-6, 5e-6)
    assert fibers.wetted_area_ratio(0.0, *args) == 0.0
    assert fibers.wetted_area_ratio(1.0, *args) == pytest.approx(1 / 5e-6)
    s = np.linspace(0.01, 0.99, 30)
    np.testing.assert_allclose(fibers.wetted_area_ratio_derivative(s, *args),
                               fd(lambda x: fibers.wetted_area_ratio(x, *args), s, 1e-7),
                               rtol=1e-6)


def test_fiber_inflow_regular_form():
    s = np.linspace(0.01, 0.99, 50)
    q = fibers.fiber_inflow(s, 0.4e-11, 5e-6)
    np.testing.assert_allclose(2 * s * q * 5e-6 / 0.4e-11, fibers.fiber_uptake_rate(s),
                               rtol=1e-12)
    assert fibers.fiber_uptake_rate(0.0) == pytest.approx(2 * 0.6)   # finite at S_f = 0
    assert fibers.fiber_uptake_rate(1.0) == 0.0


def test_fitted_inflow_against_fourier_series():
    """Eq. 2.18 vs the series solution it was fitted to (eq. 2.15–2.17).

    Measured: the fit's inflow deviates from the series by at most 14.2 % for
    0.05 ≤ s_f ≤ 0.9 (a two-parameter fit of a curve with a 1/s_f singularity and
    an exponential tail); the bound below pins that figure.
    """
    D, d, phi = 0.4e-11, 5e-6, 0.164
    t = np.geomspace(1e-4, 3.0, 400)
    s_f, q = fibers.fourier_fiber_uptake(t, D, d, phi)
    assert np.all(np.diff(s_f) > 0) and s_f[0] > 0 and s_f[-1] < 1
    sel = (s_f > 0.05) & (s_f < 0.9)
    rel = np.abs(fibers.fiber_inflow(s_f[sel], D, d) / q[sel] - 1)
    assert rel.max() < 0.145
    # early times: s_f ~ sqrt(t), q ~ 1/sqrt(t): the fit keeps the singular shape
    assert fibers.fiber_inflow(s_f[0], D, d) / q[0] == pytest.approx(1.0, abs=0.1)


def test_closed_form_uptake_time_solves_the_ode():
    D, d, phi, area = 0.4e-11, 5e-6, 0.164, 1 / 5e-6
    s = np.linspace(0.05, 0.95, 19)
    t = fibers.time_to_fiber_saturation(s, area, D, d, phi)
    dsdt = 1 / fd(lambda x: fibers.time_to_fiber_saturation(x, area, D, d, phi), s, 1e-6)
    np.testing.assert_allclose(phi * dsdt, area * fibers.fiber_inflow(s, D, d), rtol=1e-6)
    assert np.all(np.diff(t) > 0)


def test_wetted_area_ratio_is_continued_smoothly_and_steeply_below_dry():
    """Below S_p = 0 (time-discretisation undershoot) the area turns negative, so that
    fibers hand overdrawn liquid back: C² at S_p = 0 (value, slope and curvature of
    eq. 2.21's ln(1 + k S_p)), and steeper than linear (4× the slope at 0 at
    S_p = −s_r, 301× at −10 s_r), so an overdraw is refilled faster than the fibers
    drain. For S_p ≥ 0 eq. 2.21 unchanged."""
    r_min, r_max, d = 0.05e-6, 2.05e-6, 5e-6
    args = (r_min, r_max, d)
    k, c = fibers.wetted_area_constants(*args)
    s_r = fibers.DRY_RESTORE_SCALE
    s = np.linspace(0.0, 1.0, 1001)
    # (compiled, log1p may differ from numpy's in the last bit)
    np.testing.assert_allclose(fibers.wetted_area_shape(s, k), np.log1p(s * k), rtol=1e-15)
    np.testing.assert_allclose(fibers.wetted_area_ratio_derivative(s, *args),
                               c * k / (1.0 + s * k), rtol=1e-15)
    slope0 = fibers.wetted_area_ratio_derivative(0.0, *args)
    assert slope0 == pytest.approx(c * k, rel=1e-14)
    # second order at 0: the slope's one-sided differences agree (the cubic adds
    # 3 k h/s_r² = 1.2 to the −k² = −1600 at h = 1e-10)
    h = 1e-10
    slope = fibers.wetted_area_ratio_derivative(np.array([-h, 0.0, h]), *args)
    assert (slope[1] - slope[0]) / h == pytest.approx(-c * k * k, rel=2e-3)
    assert (slope[2] - slope[1]) / h == pytest.approx(-c * k * k, rel=2e-3)
    neg = np.array([-1e-2, -1e-3, -1e-4, -1e-6, -1e-12])
    np.testing.assert_allclose(fibers.wetted_area_ratio(neg, *args),
                               c * (k * neg - 0.5 * k * k * neg ** 2 + k * neg ** 3 / s_r ** 2),
                               rtol=1e-12)
    np.testing.assert_allclose(fibers.wetted_area_ratio_derivative(neg, *args),
                               fd(lambda x: fibers.wetted_area_ratio(x, *args), neg,
                                  1e-9 * np.abs(neg)),
                               rtol=1e-6)
    ratio = fibers.wetted_area_ratio_derivative(np.array([-s_r, -10 * s_r]), *args) / slope0
    np.testing.assert_allclose(ratio, [4.0 + k * s_r, 301.0 + 10 * k * s_r], rtol=1e-12)
    assert np.all(np.diff(fibers.wetted_area_ratio(np.linspace(-0.1, 1.0, 2001), *args)) > 0)
    assert fibers.wetted_area_ratio(1.5, *args) == fibers.wetted_area_ratio(1.0, *args)
    assert fibers.wetted_area_ratio_derivative(1.5, *args) == 0.0
