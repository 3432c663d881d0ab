"""Brooks–Corey and van Genuchten laws: derivatives vs finite differences, limits,
monotonicity, cut-offs, the Kirchhoff potential against quadrature, the u-mapping."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import quad

from mol_paper import presets as P
from mol_paper.laws import BrooksCorey, RegularisedLaw, VanGenuchten

BC = BrooksCorey(2.0e-6, 1.1)
BCB = BrooksCorey(2.0e-6, 1.1, permeability="burdine")
VG = VanGenuchten(4.3e-6, 2.15)
VG_SOFT = VanGenuchten(4.3e-6, 1.4)    # n < 2: the Mualem slope at S = 1 would be infinite
# the pressure forms: van Genuchten's α and air entry in Pa with another pore
# connectivity, without an air entry (n ≥ 2), Brooks–Corey's bubbling pressure
VG_P = VanGenuchten(alpha=3e-5, n=1.8, air_entry_pressure=2e3, l=-0.5)
VG_NONE = VanGenuchten(alpha=2e-5, n=3.0, air_entry_pressure=0.0, l=1.0)
BC_P = BrooksCorey(bubbling_pressure=4e4, lambda_=0.8)
PARAMS = [BC, BCB, VG, VG_SOFT, VG_P, VG_NONE, BC_P]
LAWS = [p.law(P.MONDI_CF, P.DW) for p in PARAMS]
IDS = ["bc_mualem", "bc_burdine", "vg", "vg_n1.4", "vg_pressure_n1.8_l-0.5", "vg_no_air_entry",
       "bc_pressure"]


def fd(f, x, h):
    return (f(x + h) - f(x - h)) / (2 * h)


@pytest.mark.parametrize("law", LAWS, ids=IDS)
def test_limits_cutoff_and_monotonicity(law):
    assert 0 < law.pc_min < law.pc_max < 1e30
    p = np.geomspace(law.pc_min / 10, law.pc_max * 10, 4001)
    s = law.saturation(p)
    assert s[0] == 1.0 and s[-1] == 0.0
    assert np.all(np.diff(s) <= 0)
    assert law.saturation(law.pc_min) == pytest.approx(1.0, abs=1e-14)
    assert law.saturation(law.pc_max) == pytest.approx(0.0, abs=1e-12)
    # the cut-off: S_e = s_c at pc_max, S differs from S_e by < s_c
    assert float(law.effective_saturation(law.pc_max)) == pytest.approx(law.cutoff, rel=1e-9)
    se = law.effective_saturation(p)
    assert np.max(np.abs(se - s)) <= 1.01e-6
    k = law.permeability(np.linspace(0, 1, 501))
    assert k[0] == 0.0 and k[-1] == pytest.approx(law.k_sat, rel=1e-12)
    assert np.all(np.diff(k) > 0)
    assert np.all(np.diff(law.pressure(np.linspace(0, 1, 501))) < 0)


@pytest.mark.parametrize("law", LAWS, ids=IDS)
def test_inverse_and_derivatives(law):
    s = np.linspace(0.001, 0.999, 97)
    p = law.pressure(s)
    np.testing.assert_allclose(law.saturation(p), s, rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(law.pressure_derivative(s), fd(law.pressure, s, 1e-7), rtol=1e-5)
    np.testing.assert_allclose(law.saturation_derivative(p), fd(law.saturation, p, 1e-6 * p),
                               rtol=1e-5)
    np.testing.assert_allclose(law.permeability_derivative(s), fd(law.permeability, s, 1e-7),
                               rtol=1e-5, atol=1e-12 * law.k_sat)
    np.testing.assert_allclose(law.kirchhoff_derivative(p), law.permeability(s), rtol=1e-9,
                               atol=1e-14 * law.k_sat)
    np.testing.assert_allclose(law.kirchhoff_derivative(p), fd(law.kirchhoff, p, 1e-5 * p),
                               rtol=2e-5, atol=1e-10 * law.k_sat)
    pw, dpw = law.pressure_with_derivative(s)
    np.testing.assert_allclose(pw, p, rtol=1e-13)
    np.testing.assert_allclose(dpw, law.pressure_derivative(s), rtol=1e-11)
    for si, pi in zip(s[::8], p[::8], strict=True):   # the scalar twins agree
        ps, dps = law.pressure_scalar(float(si))
        assert ps == pytest.approx(pi, rel=1e-12)
        assert dps == pytest.approx(float(law.pressure_derivative(si)), rel=1e-12)
        ss, dss = law.saturation_scalar(float(pi))
        assert ss == pytest.approx(si, rel=1e-10)
        assert dss == pytest.approx(float(law.saturation_derivative(pi)), rel=1e-10)


@pytest.mark.parametrize("law", LAWS, ids=IDS)
def test_kirchhoff_against_quadrature(law):
    # Φ(p) = ∫_{pc_min}^p K dp: closed form (BC) or table (VG) vs adaptive quadrature in ln p
    def integrand(x):
        return float(law.kirchhoff_derivative(math.exp(x))) * math.exp(x)
    total = quad(integrand, math.log(law.pc_min), math.log(law.pc_max), limit=400,
                 epsabs=0, epsrel=1e-12)[0]
    assert float(law.kirchhoff(law.pc_max)) == pytest.approx(total, rel=1e-9)
    for s in (0.999, 0.9, 0.5, 0.1, 0.01, 1e-4):
        p = float(law.pressure(s))
        ref = quad(integrand, math.log(law.pc_min), math.log(p), limit=400, epsabs=0,
                   epsrel=1e-12)[0]
        assert float(law.kirchhoff(p)) == pytest.approx(ref, rel=1e-9, abs=1e-10 * total)
    # saturated zone and beyond the cut-off
    assert float(law.kirchhoff(0.0)) == pytest.approx(-law.k_sat * law.pc_min, rel=1e-12)
    assert float(law.kirchhoff(10 * law.pc_max)) == float(law.kirchhoff(law.pc_max))
    p = np.geomspace(law.pc_min, law.pc_max, 20001)
    assert np.all(np.diff(law.kirchhoff(p)) >= -1e-15 * total)   # monotone (to round-off)


def test_brooks_corey_is_eq_c3_and_mualem_burdine_exponents():
    law, lam = LAWS[0], 1.1
    c = 2 * P.DW.surface_tension * math.cos(math.radians(P.MONDI_CF.contact_angle_deg))
    assert law.pc_min == pytest.approx(c / 2.0e-6)
    p = law.pc_min * np.array([1.0, 2.0, 10.0])
    np.testing.assert_allclose(law.effective_saturation(p), (law.pc_min / p) ** lam)
    assert law.eta == pytest.approx(2.5 + 2 / lam)
    assert LAWS[1].eta == pytest.approx(3 + 2 / lam)
    # K_sat is the linear model's (eq. D.12)
    from mol_paper.laws.linear import LinearRetention
    assert law.k_sat == pytest.approx(LinearRetention.of(P.MONDI_CF, P.DW).k_sat)


def test_van_genuchten_air_entry_and_mualem():
    law = LAWS[2]
    m = 1 - 1 / 2.15
    c = 2 * P.DW.surface_tension * math.cos(math.radians(P.MONDI_CF.contact_angle_deg))
    assert law.alpha == pytest.approx(4.3e-6 / c)
    assert law.pc_min == pytest.approx(c / P.MONDI_CF.r_max)    # default air entry r_max
    p = law.pc_min * np.array([1.0, 3.0, 30.0])
    svg = (1 + (law.alpha * p) ** 2.15) ** (-m)
    np.testing.assert_allclose(law.effective_saturation(p), svg / law.s_c)
    # without an air entry (h_s → 0) K_r is van Genuchten's eq. D.11
    plain = dataclasses.replace(law, air_entry_pressure=1e-6 * law.pc_min)
    ap = plain.alpha * p
    d11 = (1 - ap ** (2.15 - 1) * (1 + ap ** 2.15) ** (-m)) ** 2 / (1 + ap ** 2.15) ** (m / 2)
    np.testing.assert_allclose(plain.relative_permeability(plain.effective_saturation(p)), d11,
                               rtol=1e-6)
    # the air entry keeps dK_r/dS_e finite at S_e = 1 for n < 2
    soft = LAWS[3]
    assert np.isfinite(soft.relative_permeability_derivative(1.0))
    assert soft.relative_permeability_derivative(1.0) < 50


@pytest.mark.parametrize("law", LAWS, ids=IDS)
def test_regularised_law_is_c1_and_inverts(law):
    reg = RegularisedLaw(law)
    u = np.linspace(-0.2, reg.u_wet, 4001)
    p, dp = reg.pressure(u)
    assert np.all(np.diff(p) < 0) and np.all(dp < 0)
    # p_c(u_wet) = p_c(1) − pc_min (the saturated zone's line): van Genuchten's p_c(1)
    # carries the cancellation of x^{−1/m} − 1 = (α h_s)^n, ~1e-16/(α h_s)^n of pc_min
    # (1e-4 without an air entry, (α h_s)^n = 1e-12)
    cancel = 1e-16 / (law.alpha * law.pc_min) ** law.n if hasattr(law, "alpha") else 0.0
    assert float(reg.pressure(reg.u_wet)[0]) == pytest.approx(
        0.0, abs=max(1e-9, cancel) * law.pc_min)
    assert float(reg.pressure(0.0)[0]) == pytest.approx(law.pc_max, rel=1e-12)
    inner = u > 0.05      # (the slope at u = 0 is ~p/s_c: too steep for a difference check)
    if reg.saturation_length < 1.0:
        # the saturated zone's slope relaxes from p'(1) over L₀/2 in u, below this grid's
        # spacing for the pressure forms: checked at u = 1 itself below
        inner &= np.abs(u - 1.0) > 3.0 * (u[1] - u[0])
    np.testing.assert_allclose(dp[inner][1:-1], np.gradient(p, u)[inner][1:-1], rtol=2e-2)
    # C¹ at u = 1, seen from 1e-3 L₀ either side (without an air entry L₀ = 1.8e-12: then
    # the bend is finer than the spacing of doubles at 1, 2.2e-16, and not resolvable)
    if reg.saturation_length > 1e-9:
        d = 1e-3 * min(reg.saturation_length, 1e-10)
        below, above = reg.pressure(1.0 - d), reg.pressure(1.0 + d)
        assert above[0] == pytest.approx(below[0], rel=1e-6)
        assert above[1] == pytest.approx(below[1], rel=1e-5)
    s, _ = reg.saturation(reg.u_wet)
    # 1 + storage: the saturated zone is ≥ 1 long in u, the rounding has decayed
    assert reg.u_wet >= 2.0
    assert float(s) == pytest.approx(1 + DEFAULT_STORAGE_CHECK, abs=1e-5)
    sat = np.linspace(0, 1.0005, 301)
    np.testing.assert_allclose(reg.saturation(reg.inverse_saturation(sat))[0], sat, atol=1e-13)
    for ui in (-0.1, 0.3, 0.95, 1.2):
        assert reg.pressure_scalar(ui)[0] == pytest.approx(float(reg.pressure(ui)[0]), rel=1e-12)
    pq = np.array([0.5 * law.pc_min, 2 * law.pc_min, 2 * law.pc_max])
    sv, dsv = reg.saturation_at_pressure(pq)
    for k in range(3):
        assert reg.saturation_at_pressure_scalar(float(pq[k]))[0] == pytest.approx(sv[k])
        assert reg.saturation_at_pressure_scalar(float(pq[k]))[1] == pytest.approx(dsv[k])


DEFAULT_STORAGE_CHECK = 1e-3


def test_saturated_zone_of_a_law_flat_at_its_air_entry():
    # air entry far in van Genuchten's flat part: |p'(1)| = 4400 pc_min; the zone is
    # still 1 long in u, smooth, and the storage slope small
    law = VanGenuchten(1.2244e-6, 2.712, air_entry_radius=16 * 2.05e-6).law(P.MONDI_CF, P.DW)
    reg = RegularisedLaw(law)
    assert law.pc_min / -float(law.pressure_derivative(1.0)) < 1e-3
    assert reg.u_wet == 2.0 and reg.slope == pytest.approx(1e-3)
    u = np.linspace(0.999, 2.2, 20001)
    p, dp = reg.pressure(u)
    assert np.all(np.diff(p) < 0) and np.all(dp < 0)
    assert float(reg.pressure(2.0)[0]) == pytest.approx(0.0, abs=1e-9 * law.pc_min)
    uz = 1.0 + np.linspace(0.0, 1.2, 200001)   # the saturated zone (decay length 1.1e-4)
    pz = reg.pressure(uz)[0]
    np.testing.assert_allclose(np.diff(pz) / np.diff(uz), reg.pressure(0.5 * (uz[1:] + uz[:-1]))[1],
                               rtol=1e-3)
    below, above = reg.pressure(1.0 - 1e-12), reg.pressure(1.0 + 1e-12)   # C¹ at u = 1
    assert above[0] == pytest.approx(below[0], rel=1e-7)
    assert above[1] == pytest.approx(below[1], rel=1e-6)
    for ui in (1.0 + 1e-5, 1.3, 2.0, 2.1):
        ps, dps = reg.pressure_scalar(ui)
        assert ps == pytest.approx(float(reg.pressure(ui)[0]), rel=1e-12, abs=1e-9)
        assert dps == pytest.approx(float(reg.pressure(ui)[1]), rel=1e-12)


@pytest.mark.parametrize("bad", [
    lambda: BrooksCorey(0.0, 1.0), lambda: BrooksCorey(1e-6, -1.0),
    lambda: BrooksCorey(1e-6, 1.0, permeability="x"), lambda: BrooksCorey(1e-6, 1.0, 0.5),
    lambda: VanGenuchten(1e-6, 1.0), lambda: VanGenuchten(1e-6, 2.0, air_entry_radius=-1.0),
    lambda: VanGenuchten(float("nan"), 2.0),
    lambda: dataclasses.replace(P.MONDI_CF, retention="linear"),
])
def test_validation(bad):
    with pytest.raises(ValueError):
        bad()


@pytest.mark.parametrize("n", [1.0, 1.01, 1.049, 20.5])
def test_van_genuchten_n_is_refused_with_one_stated_range(n):
    """Every refused n names the same closed range [1.05, 20] (1.0 once named (1, 20])."""
    with pytest.raises(ValueError, match=r"VanGenuchten\.n = .* \[1\.05, 20\.0\]"):
        VanGenuchten(1e-6, n)
    assert VanGenuchten(1e-6, 1.05).n == 1.05


def test_parameters_scale_with_the_liquid():
    # radii are medium properties: p_b ∝ 2γcosθ, α ∝ 1/(2γcosθ)
    a, b = BC.law(P.MONDI_CF, P.DW), BC.law(P.MONDI_CF, P.ML1)
    assert a.pc_min / b.pc_min == pytest.approx(P.DW.surface_tension / P.ML1.surface_tension)
    bc = BrooksCorey.from_pressure(a.pc_min, 1.1, P.DW.surface_tension, 65.0)
    assert bc.bubbling_radius == pytest.approx(2.0e-6)
    v = VanGenuchten.from_pressure(LAWS[2].alpha, 2.15, P.DW.surface_tension, 65.0)
    assert v.alpha_radius == pytest.approx(4.3e-6)
