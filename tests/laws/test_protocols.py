"""Every law satisfies the two interfaces, and every derivative they name is the
derivative (central finite differences, away from the laws' kinks)."""

import numpy as np
import pytest

from mol_paper import presets as P
from mol_paper.laws import (
    BrooksCorey,
    GeneralisedSaturationLaw,
    LinearRetention,
    PressureInU,
    RegularisedLaw,
    RetentionLaw,
    VanGenuchten,
)

M, C, DW = P.MONDI_CF, P.COATING, P.DW
P_LAWS = {
    "linear_paper": LinearRetention.of(M, DW),
    "linear_coating": LinearRetention.of(C, DW),
    "bc_mualem": BrooksCorey(2.0e-6, 1.1).law(M, DW),
    "bc_burdine": BrooksCorey(2.0e-6, 1.1, permeability="burdine").law(M, DW),
    "vg": VanGenuchten(1.2244e-6, 2.712).law(M, DW),
    "vg_n1.4": VanGenuchten(4.3e-6, 1.4).law(M, DW),
    "vg_flat_air_entry": VanGenuchten(1.2244e-6, 2.712,
                                      air_entry_radius=16 * 2.05e-6).law(M, DW),
}
IDS = list(P_LAWS)


def fd(f, x, h):
    return (f(x + h) - f(x - h)) / (2 * h)


@pytest.mark.parametrize("name", IDS)
def test_each_law_is_a_retention_law_and_its_regularisation_a_generalised_one(name):
    law = P_LAWS[name]
    reg = RegularisedLaw(law)
    assert isinstance(law, RetentionLaw)
    assert isinstance(law.pressure_in_u(), PressureInU)
    assert isinstance(reg, GeneralisedSaturationLaw)
    assert not isinstance(law, GeneralisedSaturationLaw)   # the check can fail
    assert not isinstance(reg.in_u, RetentionLaw)


@pytest.mark.parametrize("name", IDS)
def test_retention_law_derivatives(name):
    law = P_LAWS[name]
    s = np.linspace(0.02, 0.98, 49)
    np.testing.assert_allclose(law.pressure_derivative(s), fd(law.pressure, s, 1e-7),
                               rtol=1e-5)
    np.testing.assert_allclose(law.permeability_derivative(s), fd(law.permeability, s, 1e-7),
                               rtol=1e-5, atol=1e-12 * law.k_sat)
    p = law.pressure(s)   # strictly inside (pc_min, pc_max)
    np.testing.assert_allclose(law.saturation_derivative(p), fd(law.saturation, p, 1e-6 * p),
                               rtol=1e-5)
    # the Kirchhoff potential also below pc_min (K_sat) and above pc_max (0)
    pk = np.concatenate([p, law.pc_min * np.array([0.2, 0.5, 0.9]),
                         law.pc_max * np.array([1.1, 2.0])])
    np.testing.assert_allclose(law.kirchhoff_derivative(pk), fd(law.kirchhoff, pk, 1e-6 * pk),
                               rtol=2e-5, atol=1e-10 * law.k_sat)


def _u_points(reg):
    """u in the dry continuation, on (0, 1) and in the saturated zone, off every kink
    (0, 1 − w, 1, u_wet)."""
    u = np.concatenate([[-0.3, -0.05], np.linspace(0.02, 0.98, 25),
                        1.0 + (reg.u_wet - 1.0) * np.array([0.05, 0.3, 0.6, 0.9, 1.2])])
    return u[np.abs(u - (1.0 - reg.rounding)) > 1e-3]


@pytest.mark.parametrize("name", IDS)
def test_generalised_saturation_derivatives(name):
    reg = RegularisedLaw(P_LAWS[name])
    u = _u_points(reg)
    h = 1e-7
    s, ds = reg.saturation(u)
    # S ≈ 1 in the saturated zone: the difference quotient's round-off is ~1e-16/h
    np.testing.assert_allclose(ds, fd(lambda x: reg.saturation(x)[0], u, h), rtol=1e-6,
                               atol=1e-8)
    p, dp = reg.pressure(u)
    np.testing.assert_allclose(dp, fd(lambda x: reg.pressure(x)[0], u, h), rtol=1e-5)
    for k, x in enumerate(u):
        x = float(x)
        assert reg.saturation_scalar(x) == pytest.approx((s[k], ds[k]), rel=1e-13)
        assert reg.pressure_scalar(x) == pytest.approx((p[k], dp[k]), rel=1e-12)
        assert reg.saturation_scalar(x)[1] == pytest.approx(
            fd(lambda y: reg.saturation_scalar(y)[0], x, h), rel=1e-6, abs=1e-8)
        assert reg.pressure_scalar(x)[1] == pytest.approx(
            fd(lambda y: reg.pressure_scalar(y)[0], x, h), rel=1e-5)
        # the inverse pressure (PressureInU) and the saturation at a pressure
        pk = float(p[k])
        hp = 1e-7 * abs(pk)
        uk, du = reg.u_at_pressure_scalar(pk)
        assert uk == pytest.approx(x, rel=1e-9, abs=1e-12)
        assert du == pytest.approx(fd(lambda y: reg.u_at_pressure_scalar(y)[0], pk, hp),
                                   rel=1e-5)
        assert reg.saturation_at_pressure_scalar(pk)[1] == pytest.approx(
            fd(lambda y: reg.saturation_at_pressure_scalar(y)[0], pk, hp), rel=1e-5)
    np.testing.assert_allclose(reg.inverse_saturation(s), u, rtol=1e-9, atol=1e-12)
    pk = p[p > 0]
    np.testing.assert_allclose(reg.kirchhoff_derivative(pk),
                               fd(reg.kirchhoff, pk, 1e-6 * pk), rtol=2e-5,
                               atol=1e-10 * reg.law.k_sat)
