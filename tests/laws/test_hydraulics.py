"""Hydraulic parameters given directly: the residual saturation (a law read in the
effective saturation), the intrinsic permeability, van Genuchten's α and air entry in
pressure units and Mualem's pore connectivity, Brooks–Corey's bubbling pressure, media
without tube-bundle radii, the liquid's density; each against its definition, its
derivatives against differences, and in a run against a scaling law it implies."""

import dataclasses
import math

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.laws import (
    NO_AIR_ENTRY,
    RegularisedLaw,
    ResidualSaturationLaw,
    medium_law,
    saturated_permeability,
    young_laplace_constant,
)
from mol_paper.laws.linear import LinearRetention

rep = dataclasses.replace
C_DW = young_laplace_constant(P.DW.surface_tension, P.MONDI_CF.contact_angle_deg)
INNER = {"linear": LinearRetention.of(P.MONDI_CF, P.DW),
         "bc": mp.BrooksCorey(2e-6, 1.1).law(P.MONDI_CF, P.DW),
         "vg": mp.VanGenuchten(4.3e-6, 2.15).law(P.MONDI_CF, P.DW)}


def fd(f, x, h):
    return (f(x + h) - f(x - h)) / (2 * h)


@pytest.mark.parametrize("name", INNER)
def test_residual_saturation_reads_the_law_in_the_effective_saturation(name):
    inner, s_r = INNER[name], 0.25
    law = ResidualSaturationLaw(inner, s_r)
    s_e = np.linspace(0.0, 1.0, 41)
    s_p = s_r + (1 - s_r) * s_e
    np.testing.assert_allclose(law.pressure(s_p), inner.pressure(s_e), rtol=1e-12)
    np.testing.assert_allclose(law.permeability(s_p), inner.permeability(s_e), rtol=1e-12)
    p = inner.pressure(s_e[1:-1])
    np.testing.assert_allclose(law.saturation(p), s_p[1:-1], rtol=1e-10)
    # below S_r: immobile (K = 0), p_c rises linearly to 2 p_e(0) at S_p = 0
    dry = np.linspace(0.0, s_r, 11)[:-1]
    assert np.all(law.permeability(dry) == 0.0)
    assert law.pc_max == pytest.approx(2 * float(inner.pressure(0.0)), rel=1e-14)
    assert np.all(np.diff(law.pressure(np.linspace(0, 1, 2001))) < 0)
    np.testing.assert_allclose(law.saturation(law.pressure(dry)), dry, atol=1e-14)
    assert law.k_sat == inner.k_sat and law.pc_min == inner.pc_min
    # the flux sees the inner law: the same Kirchhoff potential
    q = np.geomspace(0.5 * inner.pc_min, 2 * law.pc_max, 50)
    np.testing.assert_array_equal(law.kirchhoff(q), inner.kirchhoff(q))


@pytest.mark.parametrize("name", INNER)
def test_residual_saturation_derivatives_match_differences(name):
    law = ResidualSaturationLaw(INNER[name], 0.25)
    # on both sides of S_r, away from the joint (C⁰ there) and the ends
    s = np.concatenate([np.linspace(0.01, 0.24, 12), np.linspace(0.26, 0.99, 40)])
    np.testing.assert_allclose(law.pressure_derivative(s), fd(law.pressure, s, 1e-7),
                               rtol=1e-5)
    p = law.pressure(s)
    np.testing.assert_allclose(law.saturation_derivative(p), fd(law.saturation, p, 1e-6 * p),
                               rtol=1e-5)
    np.testing.assert_allclose(law.permeability_derivative(s), fd(law.permeability, s, 1e-7),
                               rtol=1e-5, atol=1e-12 * law.k_sat)
    pw, dpw = law.pressure_with_derivative(s)
    for si, pi, dpi in zip(s[::5], pw[::5], dpw[::5], strict=True):
        assert law.pressure_scalar(float(si)) == pytest.approx((pi, dpi), rel=1e-13)
        assert law.saturation_scalar(float(pi))[0] == pytest.approx(si, rel=1e-10)
    reg = RegularisedLaw(law)            # the regularisation builds on it
    u = np.linspace(-0.1, reg.u_wet, 3001)
    pu, dpu = reg.pressure(u)
    assert np.all(np.diff(pu) < 0) and np.all(dpu < 0)


def test_medium_law_is_the_plain_law_without_residual_saturation():
    assert isinstance(medium_law(P.MONDI_CF, P.DW), LinearRetention)
    wrapped = medium_law(rep(P.MONDI_CF, residual_saturation=0.1), P.DW)
    assert isinstance(wrapped, ResidualSaturationLaw) and wrapped.residual == 0.1


def test_permeability_replaces_eq_d12_for_every_law():
    k_d12 = saturated_permeability(P.MONDI_CF)
    lin = LinearRetention.of(P.MONDI_CF, P.DW)
    assert k_d12 == lin.k_sat
    for retention in (None, mp.BrooksCorey(2e-6, 1.1), mp.VanGenuchten(4.3e-6, 2.15)):
        m = rep(P.MONDI_CF, retention=retention)
        law = medium_law(rep(m, permeability=3e-15), P.DW)
        assert law.k_sat == pytest.approx(3e-15, rel=1e-14)
        s = np.linspace(0, 1, 11)   # the law's shape scaled, its retention unchanged
        np.testing.assert_allclose(law.permeability(s) / law.k_sat,
                                   medium_law(m, P.DW).permeability(s) / k_d12, rtol=1e-12)
        np.testing.assert_array_equal(law.pressure(s), medium_law(m, P.DW).pressure(s))


def test_van_genuchten_pressure_forms_equal_the_radius_forms():
    alpha = 4.3e-6 / C_DW
    by_radius = mp.VanGenuchten(4.3e-6, 1.6, air_entry_radius=3e-6).law(P.MONDI_CF, P.DW)
    by_pressure = mp.VanGenuchten(alpha=alpha, n=1.6, air_entry_pressure=C_DW / 3e-6).law(
        P.MONDI_CF, P.DW)
    assert by_pressure.alpha == pytest.approx(by_radius.alpha, rel=1e-15)
    assert by_pressure.pc_min == pytest.approx(by_radius.pc_min, rel=1e-15)
    # α in 1/Pa is the law of the liquid simulated: it does not scale with γ cos θ
    ml1 = mp.VanGenuchten(alpha=alpha, n=1.6, air_entry_pressure=1e3).law(P.MONDI_CF, P.ML1)
    assert ml1.alpha == alpha and ml1.pc_min == 1e3


def test_mualem_pore_connectivity():
    base = dict(alpha=3e-5, n=1.8, air_entry_pressure=2e3)
    half = mp.VanGenuchten(**base).law(P.MONDI_CF, P.DW)
    assert half.l == 0.5
    se = np.linspace(0.0, 1.0, 101)
    for ell in (-1.0, 0.0, 1.0, 3.0):
        law = mp.VanGenuchten(**base, l=ell).law(P.MONDI_CF, P.DW)
        np.testing.assert_allclose(law.relative_permeability(se[1:]),
                                   half.relative_permeability(se[1:]) * se[1:] ** (ell - 0.5),
                                   rtol=1e-12)
        s = np.linspace(0.05, 0.99, 30)
        np.testing.assert_allclose(law.relative_permeability_derivative(s),
                                   fd(law.relative_permeability, s, 1e-7), rtol=1e-6)
        assert law.permeability(1.0) == pytest.approx(law.k_sat, rel=1e-12)


def test_van_genuchten_without_an_air_entry():
    membrane = mp.Medium.from_hydraulics(120e-6, 0.7, 3e-13, mp.VanGenuchten(alpha=2e-5, n=3.0))
    law = medium_law(membrane, P.DW)
    # (α h_s)^n = 1e-12: S_e within 1e-12 of pure van Genuchten
    assert (law.alpha * law.pc_min) ** law.n == pytest.approx(NO_AIR_ENTRY, rel=1e-12)
    p = np.geomspace(10 * law.pc_min, law.pc_max / 10, 200)
    pure = (1 + (law.alpha * p) ** law.n) ** (-law.m)
    np.testing.assert_allclose(law.effective_saturation(p), pure, rtol=2e-12)
    m = law.m   # K_r within 2·1e-12^m of pure van Genuchten–Mualem (eq. D.11)
    ap = law.alpha * p
    d11 = (1 - ap ** (law.n - 1) * (1 + ap ** law.n) ** (-m)) ** 2 / (1 + ap ** law.n) ** (m / 2)
    kr = law.relative_permeability(law.effective_saturation(p))
    assert np.max(np.abs(kr / d11 - 1)) < 2 * NO_AIR_ENTRY ** m * (1 + 1e-3)
    zero = mp.VanGenuchten(alpha=2e-5, n=3.0, air_entry_pressure=0.0).law(P.MONDI_CF, P.DW)
    assert zero.pc_min == law.pc_min   # air_entry_pressure = 0: the same, with radii too
    # an air entry below the floor (S_vg(h_s) would round to 1) is raised to it
    tiny = mp.VanGenuchten(alpha=2e-5, n=3.0, air_entry_pressure=1e-9).law(membrane, P.DW)
    assert tiny.pc_min == law.pc_min and math.isfinite(tiny.pressure_derivative(1.0))


def test_van_genuchten_below_n_2_needs_an_air_entry():
    # refused where the medium is made (no r_max to stand in), not first at simulate
    with pytest.raises(ValueError, match=r"Medium.retention = VanGenuchten\(n = 1.5\) .*"
                                         r"air_entry_pressure=h_s\) \[Pa\].* air_entry_radius="):
        mp.Medium.from_hydraulics(1e-4, 0.5, 1e-13, mp.VanGenuchten(alpha=1e-4, n=1.5))
    membrane = mp.Medium.from_hydraulics(1e-4, 0.5, 1e-13, mp.VanGenuchten(alpha=1e-4, n=2.5))
    with pytest.raises(ValueError, match=r"VanGenuchten\(n = 1.9\)"):
        dataclasses.replace(membrane, retention=mp.VanGenuchten(alpha=1e-4, n=1.9))
    # with radii, r_max is the air entry: accepted
    assert medium_law(dataclasses.replace(P.MONDI_CF, retention=mp.VanGenuchten(
        alpha=1e-4, n=1.5)), P.DW).pc_min > 0.0
    with pytest.raises(ValueError, match="air_entry_pressure = 0 .* needs n ≥ 2"):
        mp.VanGenuchten(alpha=1e-4, n=1.5, air_entry_pressure=0.0)
    law = medium_law(mp.Medium.from_hydraulics(
        1e-4, 0.5, 1e-13, mp.VanGenuchten(alpha=1e-4, n=1.5, air_entry_pressure=0.5)), P.DW)
    assert law.pc_min == 0.5


def test_brooks_corey_bubbling_pressure():
    by_radius = mp.BrooksCorey(2e-6, 1.1).law(P.MONDI_CF, P.DW)
    by_pressure = mp.BrooksCorey(bubbling_pressure=C_DW / 2e-6, lambda_=1.1).law(
        P.MONDI_CF, P.ML1)
    assert by_pressure.pc_min == pytest.approx(by_radius.pc_min, rel=1e-15)
    assert by_pressure.pc_max == pytest.approx(by_radius.pc_max, rel=1e-14)


@pytest.mark.parametrize("bad, match", [
    (lambda: mp.VanGenuchten(1e-6, 2.0, alpha=1e-4), "exactly one of alpha_radius"),
    (lambda: mp.VanGenuchten(n=2.0), "exactly one of alpha_radius"),
    (lambda: mp.VanGenuchten(alpha=1e-4), "VanGenuchten.n is missing"),
    (lambda: mp.VanGenuchten(alpha=-1.0, n=2.0), "VanGenuchten.alpha = -1.0"),
    (lambda: mp.VanGenuchten(1e-6, 2.0, air_entry_radius=1e-6, air_entry_pressure=1.0),
     "at most one of air_entry_radius"),
    (lambda: mp.VanGenuchten(1e-6, 2.0, air_entry_pressure=-1.0), "air_entry_pressure = -1.0"),
    (lambda: mp.VanGenuchten(1e-6, 2.0, l=-2.0), r"VanGenuchten.l = -2.0 .* \(-2.0, 10.0\]"),
    (lambda: mp.BrooksCorey(1e-6, 1.0, bubbling_pressure=1e4), "exactly one of bubbling"),
    (lambda: mp.BrooksCorey(bubbling_pressure=1e4), "BrooksCorey.lambda_ is missing"),
    (lambda: rep(P.MONDI_CF, residual_saturation=1.0), r"residual_saturation = 1.0 .*\[0.0, 1.0\)"),
    (lambda: rep(P.MONDI_CF, permeability=0.0), r"Medium.permeability = 0.0 .*\(0.0, 0.001\]"),
    (lambda: rep(P.MONDI_CF, r_min=None), "give both pore radii or neither"),
    (lambda: rep(P.MONDI_CF, r_min=None, r_max=None), "needs retention and permeability"),
    (lambda: mp.Medium.from_hydraulics(1e-4, 0.5, 1e-13, mp.VanGenuchten(alpha=1e-4, n=2.5),
                                       fiber_capacity=0.1, fiber_diffusivity=1e-12),
     "cannot have fibers"),
    (lambda: mp.Liquid(1e-3, 0.07, density=0.0), r"Liquid.density = 0.0 .*\(0.0, 100000.0\]"),
])
def test_every_new_parameter_is_validated_by_name(bad, match):
    with pytest.raises(ValueError, match=match):
        bad()


def test_liquid_density():
    assert mp.Liquid(1e-3, 0.07).density == 1000.0
    assert P.DW.density == 998.0
    assert all(liq.density == 1000.0 for name, liq in P.LIQUIDS.items() if name != "DW")


# ---------------------------------------------------------------- in a run

TIMES = np.geomspace(1e-3, 0.3, 10)
TIGHT = mp.IDA(rtol=1e-7, atol=1e-9)
MESH = mp.Mesh(40)
NO_FIBERS = rep(P.MONDI_CF, fiber_diffusivity=0.0)


def _uptake(medium, t, initial=None, options=None):
    initial = mp.InitialState() if initial is None else initial
    sol = mp.simulate(mp.Immersion(mp.Sheet(medium), P.DW, initial=initial), t[-1], t_eval=t,
                      mesh=MESH, solver=TIGHT, options=options)
    assert np.abs(sol.mass_balance_error).max() <= 1e-12 * sol.absorbed_volume[-1]
    return sol.absorbed_volume


@pytest.mark.parametrize("retention", [None, mp.BrooksCorey(2e-6, 1.1)], ids=["linear", "bc"])
def test_permeability_given_as_eq_d12_reproduces_the_default_run(retention):
    """Measured: bit for bit (the linear law's c_perm and K_sat round back exactly here)."""
    m = rep(P.MONDI_CF, retention=retention)
    a = mp.simulate(mp.Immersion(mp.Sheet(m), P.DW), 0.3, mesh=MESH)
    b = mp.simulate(mp.Immersion(mp.Sheet(rep(m, permeability=saturated_permeability(m))),
                                 P.DW), 0.3, mesh=MESH)
    np.testing.assert_allclose(b.absorbed_volume, a.absorbed_volume, rtol=1e-12, atol=0)
    np.testing.assert_allclose(b.strain, a.strain, rtol=1e-12, atol=0)


def test_permeability_scales_time():
    """Without fibers the pores' Richards equation has time only in K/η: K/3 takes 3 t
    for the same uptake (measured: to 3.6e-9 at rtol 1e-7)."""
    k = saturated_permeability(NO_FIBERS)
    slow = _uptake(rep(NO_FIBERS, permeability=k / 3), 3 * TIMES)
    np.testing.assert_allclose(slow, _uptake(NO_FIBERS, TIMES), rtol=1e-7)


def test_residual_saturation_scales_uptake_as_the_effective_saturation_predicts():
    """From S_p0 = S_r the mobile liquid obeys the S_r = 0 problem in S_e with porosity
    φ (1 − S_r), i.e. in time t/(1 − S_r): uptake_r(t) = (1 − S_r) uptake_0(t/(1 − S_r)).
    The regularisation is not in S_e (its saturated storage acts on S_p): with a
    storage of 1e-6 (and a rounding of 0.003) the two agree to 2.5e-7 (measured, also
    without rounding; at the default storage 1e-3 and rounding 0.03, to 2.5e-4)."""
    s_r = 0.2
    opts = mp.TransportOptions(kink_smoothing=0.003, saturated_storage=1e-6)
    wet = _uptake(rep(NO_FIBERS, residual_saturation=s_r), TIMES,
                  mp.InitialState(pore_saturation=s_r), opts)
    plain = _uptake(NO_FIBERS, TIMES / (1 - s_r), options=opts)
    np.testing.assert_allclose(wet, (1 - s_r) * plain, rtol=1e-6)


def test_a_dry_start_below_the_residual_saturation_conserves_liquid():
    """Dry below S_r: the entering liquid first fills the immobile part (no flux through
    it), so the front is slower than from S_r, and every bit is accounted for."""
    m = rep(P.MONDI_CF, residual_saturation=0.2)
    dry = _uptake(m, TIMES)
    assert np.all(np.diff(dry) > 0)
    from_residual = _uptake(m, TIMES, mp.InitialState(pore_saturation=0.2))
    assert dry[-1] > from_residual[-1]   # more room to fill …
    assert dry[0] < from_residual[0] + 0.2 * P.MONDI_CF.porosity * P.MONDI_CF.thickness


@pytest.mark.parametrize("air_entry, options", [
    (3e3, None),
    # without an air entry the saturated zone's p_c(u) is so steep that IDA stalls at the
    # default rounding when the sheet fills (docs/decisions.md); the wider rounding runs
    (0.0, mp.TransportOptions(kink_smoothing=0.1))], ids=["air_entry", "none"])
def test_a_medium_given_by_its_hydraulics_runs_with_both_integrators(air_entry, options):
    membrane = mp.Medium.from_hydraulics(
        120e-6, 0.7, 3e-14, mp.VanGenuchten(alpha=1e-4, n=2.5, air_entry_pressure=air_entry),
        0.05, name="membrane")
    scene = mp.Immersion(mp.Sheet(membrane), P.DW)
    ida = mp.simulate(scene, 0.05, mesh=MESH, options=options)
    be = mp.simulate(scene, 0.05, mesh=MESH, solver=mp.BackwardEuler(dt=1e-4),
                     options=options)
    # IDA conserves to round-off; backward Euler to its Newton tolerance (measured
    # without the air entry: 2.2e-7 of the uptake, in the step where the sheet fills)
    assert np.abs(ida.mass_balance_error).max() <= 1e-12 * ida.absorbed_volume[-1]
    assert np.abs(be.mass_balance_error).max() <= 1e-6 * be.absorbed_volume[-1]
    assert be.absorbed_volume[-1] == pytest.approx(ida.absorbed_volume[-1], rel=2e-2)
    # never more than the pores hold at p_c = 0 (with the saturated zone's storage 1e-3);
    # filled, the uptake is that capacity to round-off (measured 9.5e-16 below it with
    # the numpy residual, 1.1e-15 above it with the compiled one)
    assert ida.absorbed_volume[-1] <= 0.7 * 120e-6 * (1 + 1e-3) * (1 + 1e-13)
