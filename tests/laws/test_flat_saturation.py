"""The saturated zone of a law flatter at saturation than the zone's pseudo-storage
(L₀ < storage: van Genuchten without an air entry, or with a tiny one): it begins at the
pressure p_r where the law's pressure length p |dS/dp| reaches the storage, the law is
kept above p_r, |dp_c/dS_p| stays below ~1.5 p_r/storage, and every law steeper at its
air entry keeps its continuation unchanged."""

import dataclasses

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.laws import LinearRetention, RegularisedLaw
from mol_paper.laws.regularisation import GenericPressureInU
from mol_paper.transport import compiled as cc

ALPHA = 2e-5   # [1/Pa]
STORAGE, SMOOTHING = 1e-3, 0.03


def _law(n, entry):
    """van Genuchten with α = 2e-5 1/Pa and (α h_s)^n = ``entry`` (0: none; a string:
    a pressure in Pa)."""
    if isinstance(entry, str):
        h_s = float(entry)
    else:
        h_s = 0.0 if entry == 0.0 else entry ** (1.0 / n) / ALPHA
    medium = mp.Medium.from_hydraulics(120e-6, 0.7, 3e-13, mp.VanGenuchten(
        alpha=ALPHA, n=n, air_entry_pressure=h_s))
    return medium.retention.law(medium, P.DW)


CASES = [(1.5, "1e-3"), (1.5, "1")] + [(n, e) for n in (2.0, 2.5, 4.0)
                                       for e in (0.0, 1e-8, 1e-4)]
IDS = [f"n{n:g}-{e}" for n, e in CASES]


@pytest.mark.parametrize("n,entry", CASES, ids=IDS)
def test_flat_law_keeps_the_law_above_p_r_and_caps_the_pressure_slope(n, entry):
    law = _law(n, entry)
    reg = RegularisedLaw(law, STORAGE, SMOOTHING)
    assert reg.saturation_length < STORAGE
    p_r, s_r, s_wet, m0, m1, eps, w = reg.in_u.flat_zone
    assert p_r > law.pc_min and eps == reg.slope and w == reg.rounding
    # p_r is where the law's pressure length reaches the storage
    s, ds = law.saturation_scalar(p_r)
    assert -p_r * ds == pytest.approx(STORAGE, rel=1e-9) and s == s_r
    # above p_r the regularised S_p(p_c) is the law's, rounding or not (the rounding of
    # S(u) only shapes the coordinate u); below it lies between the law and law + 1.5 ε
    ps = np.geomspace(p_r, 0.5 * law.pc_max, 200)
    s_reg = np.array([reg.saturation_at_pressure_scalar(p)[0] for p in ps])
    np.testing.assert_allclose(s_reg, law.saturation(ps), rtol=0, atol=4e-16)
    ps = np.linspace(0.0, p_r, 200)
    excess = np.array([reg.saturation_at_pressure_scalar(p)[0] for p in ps]) - law.saturation(ps)
    assert excess.min() >= -4e-16 and excess.max() <= 1.5 * STORAGE
    # p_c(u): C¹, decreasing, 0 at u_wet, its inverse, and |dp_c/dS_p| ≤ 1.6 p_r/storage
    u = np.concatenate([np.linspace(0.95, 1.05, 800, endpoint=False), np.linspace(1.05, 2.2, 200)])
    p, dp = reg.pressure(u)
    assert np.all(np.diff(p) < 0) and np.all(dp < 0)
    h = 1e-7
    fd = (reg.pressure(u + h)[0] - reg.pressure(u - h)[0]) / (2 * h)
    np.testing.assert_allclose(fd, dp, rtol=2e-5)
    assert abs(reg.pressure_scalar(reg.u_wet)[0]) <= 1e-9 * p_r
    back = np.array([reg.u_at_pressure_scalar(float(x))[0] for x in p])
    np.testing.assert_allclose(back, u, rtol=0, atol=5e-12)
    slope = np.abs(dp / reg.saturation(u)[1])
    assert slope.max() <= 1.6 * p_r / STORAGE, (slope.max(), p_r / STORAGE)
    # the compiled residual's p_c(u) and u(p_c) are the same functions (the law's own
    # Python twin pressure_scalar may differ from its pointwise function in the last bit)
    kind, q = law.kernel_kind, reg.in_u.kernel_parameters()
    for x in u[::50]:
        np.testing.assert_allclose(cc.layer_pressure(kind, q, 0, x),
                                   reg.pressure_scalar(float(x)), rtol=1e-14)
    for x in p[::50]:
        np.testing.assert_allclose(cc.layer_u_at_pressure(kind, q, 0, x),
                                   reg.u_at_pressure_scalar(float(x)), rtol=1e-14)


def test_without_the_flat_zone_the_pressure_slope_is_the_laws_1e10():
    """What the zone replaces: the continuation of the law's own floor air entry
    ((α h_s)^n = 1e-12) reaches |dp_c/dS_p| ~ 1e10 Pa at u = 1."""
    law = _law(2.0, 0.0)
    own = GenericPressureInU(law)
    assert np.all(own.flat_zone == 0.0)
    u = np.linspace(0.99, 1.0, 1001)
    assert np.abs(own.pressure(u)[1]).max() > 1e10


@pytest.mark.parametrize("name", ["linear", "bc", "vg_fitted", "vg_air_entry_at_r_max"])
def test_laws_steeper_at_their_air_entry_keep_their_continuation(name):
    """L₀ ≥ storage: no flat zone, the same p_c(u) as the law's own continuation, so
    every scene with the linear law (the presets) or a fitted law is unchanged."""
    m = P.MONDI_CF
    law = {"linear": LinearRetention.of(m, P.DW),
           "bc": mp.BrooksCorey(2e-6, 1.1).law(m, P.DW),
           "vg_fitted": mp.VanGenuchten(4.3e-6, 2.15).law(m, P.DW),
           "vg_air_entry_at_r_max": mp.VanGenuchten(1.2244e-6, 2.712).law(m, P.DW)}[name]
    reg = RegularisedLaw(law, STORAGE, SMOOTHING)
    own = law.pressure_in_u()
    if isinstance(reg.in_u, GenericPressureInU):
        assert np.all(reg.in_u.flat_zone == 0.0)
        np.testing.assert_array_equal(
            np.delete(reg.in_u.kernel_parameters(), np.s_[7:14]), own.kernel_parameters()[
                np.r_[0:7, 14:len(own.kernel_parameters())]])
    else:
        assert reg.in_u is not None and type(reg.in_u) is type(own)
    u = np.linspace(-0.1, reg.u_wet + 0.1, 500)
    np.testing.assert_array_equal(reg.pressure(u)[0], own.pressure(u)[0])


def test_storage_to_zero_moves_the_zone_to_the_laws_air_entry():
    """The zone is a regularisation: with the storage 10× smaller its p_r falls by
    10^(1/n) (the law's pressure length ~ (n − 1)(α p)^n near saturation)."""
    law = _law(2.5, 0.0)
    p1 = RegularisedLaw(law, 1e-3, SMOOTHING).in_u.flat_zone[0]
    p2 = RegularisedLaw(law, 1e-4, SMOOTHING).in_u.flat_zone[0]
    assert p1 / p2 == pytest.approx(10 ** (1 / 2.5), rel=2e-3)
    assert dataclasses.replace(law).pc_min < p2
