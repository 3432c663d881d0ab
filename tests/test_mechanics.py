"""Mechanics (eq. 2.22–2.37): constitutive laws, the laminate solve against closed forms,
integration order, the modulus floor, sign convention, input validation, and a real run."""

import dataclasses
import warnings

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import mechanics as M
from mol_paper import presets as P

CF = P.MONDI_CF
H = CF.thickness


def fd(f, x, h):
    return (f(x + h) - f(x - h)) / (2 * h)


def front(z, centre=0.7, width=0.1):
    """A smooth wetting front: S_f ≈ 1 near the top, 0 near the bottom."""
    return 0.5 * (1.0 + np.tanh((z / H - centre) / width))


def paper_response(z, s_f, **kw):
    sheet = mp.Sheet(paper=CF)
    return M.sheet_response(sheet, z, np.full(len(z), "paper"), s_f, **kw)


# --- constitutive laws -------------------------------------------------------------------

def test_laws_values():
    # eq. 2.23 and 2.25 with χ_f = φ_f (1 − φ_p) S_f; wet MondiCF has E ≈ 0.44 E0
    assert M.hygro_expansive_strain(1.0, CF) == pytest.approx(0.25 * 0.164)
    e_wet = M.elastic_modulus(1.0, CF)
    assert e_wet / CF.elastic_modulus == pytest.approx(1 - 0.164 * (1 - 0.4518) / 0.16)
    assert 0.43 < e_wet / CF.elastic_modulus < 0.45
    assert M.elastic_modulus(0.0, CF) == CF.elastic_modulus
    # no χ_E (default inf): the modulus does not soften
    stiff = dataclasses.replace(CF, chi_E=float("inf"))
    np.testing.assert_array_equal(M.elastic_modulus(np.linspace(0, 1, 5), stiff),
                                  stiff.elastic_modulus)


@pytest.mark.parametrize("law", ["hygro_expansive_strain", "elastic_modulus",
                                 "fiber_moisture_content"])
@pytest.mark.parametrize("chi_e", [0.16, 0.05])
def test_derivatives_against_finite_differences(law, chi_e):
    medium = dataclasses.replace(CF, chi_E=chi_e)
    # 0.05: the floor is active above S_f ≈ 0.556; keep the points off the kink
    s = np.concatenate([np.linspace(0.0, 0.5, 11), np.linspace(0.6, 1.0, 9)])
    f, d = getattr(M, law), getattr(M, law + "_derivative")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", M.ModulusFloorWarning)
        ref = fd(lambda x: f(x, medium), s, 1e-6)
    np.testing.assert_allclose(d(s, medium), ref, rtol=1e-6, atol=1e-9 * abs(ref).max())
    if law == "elastic_modulus" and chi_e == 0.05:
        assert np.all(d(s[s > 0.56], medium) == 0.0)
        assert np.all(d(s[s < 0.55], medium) < 0.0)


def test_modulus_floor_warning_counts_positions_not_position_time_points():
    """A history (n_t, n_z) floored at 3 of 5 positions at 2 of 4 times: "3 positions (at
    2 of 4 output times)", not the 6 points it said ("2699 position(s)" on 30 nodes)."""
    soft = dataclasses.replace(CF, chi_E=0.05)
    s = np.zeros((4, 5))
    s[2:, 2:] = 1.0
    with pytest.warns(mp.ModulusFloorWarning,
                      match=r"at 3 positions \(at 2 of 4 output times\), where") as rec:
        M.elastic_modulus(s, soft)
    assert len(rec) == 1
    with pytest.warns(mp.ModulusFloorWarning, match=r"at 1 position, where"):
        M.elastic_modulus(np.array([0.0, 1.0]), soft)


def test_modulus_floor_warns_and_stays_positive():
    soft = dataclasses.replace(CF, chi_E=0.05)   # χ_f of wet paper = 0.0899 > χ_E
    with pytest.warns(mp.ModulusFloorWarning, match="χ_E"):
        e = M.elastic_modulus(np.array([0.0, 0.5, 1.0]), soft)
    assert np.all(e > 0)
    assert e[2] == pytest.approx(M.DEFAULT_FLOOR_FRACTION * soft.elastic_modulus)
    with pytest.warns(mp.ModulusFloorWarning):
        e = M.elastic_modulus(1.0, soft, floor_fraction=0.01)
    assert e == pytest.approx(0.01 * soft.elastic_modulus)
    # through the sheet: warns, and the answer stays finite
    z = np.linspace(0, H, 41)
    with pytest.warns(mp.ModulusFloorWarning):
        eps, kap = M.sheet_response(mp.Sheet(paper=soft), z, np.full(41, "paper"), front(z))
    assert np.isfinite(eps) and np.isfinite(kap) and kap < 0
    # the thesis' parameters never reach the floor
    with warnings.catch_warnings():
        warnings.simplefilter("error", M.ModulusFloorWarning)
        M.elastic_modulus(np.linspace(0, 1, 11), CF)
        paper_response(z, np.ones(41))


# --- the laminate solve ------------------------------------------------------------------

@pytest.mark.parametrize("integration", ["exact", "trapezoid"])
@pytest.mark.parametrize("s_f", [0.0, 0.3, 1.0])
def test_uniform_saturation_gives_free_swelling(integration, s_f):
    z = np.sort(np.random.default_rng(1).uniform(0, H, 30))
    z = np.concatenate([[0.0], z, [H]])
    eps, kap = paper_response(z, np.full(len(z), s_f), integration=integration)
    assert eps == pytest.approx(0.25 * 0.164 * s_f, rel=1e-13, abs=1e-18)
    assert abs(kap) * H <= 1e-13 * 0.25 * 0.164


@pytest.mark.parametrize("integration", ["exact", "trapezoid"])
def test_symmetric_profile_does_not_curl(integration):
    # graded, symmetric mesh; profile symmetric about the mid-plane (wet faces, dry middle)
    xi = np.linspace(0, 1, 61)
    z = H * (xi - 0.8 * np.sin(2 * np.pi * xi) / (2 * np.pi))
    s_f = front(z, 0.8, 0.05) + front(H - z, 0.8, 0.05)
    eps, kap = paper_response(z, s_f, integration=integration)
    assert eps > 0
    assert abs(kap) * H / 2 <= 1e-12 * eps


def bimetal(h1, e1, eh1, h2, eh2, e2):
    """Timoshenko (1925): bilayer, layer 1 at the bottom, constant properties.

    1/ρ = 6 Δε (1+m)² / (h [3 (1+m)² + (1 + m n)(m² + 1/(m n))]),  m = h1/h2, n = E1/E2,
    the more-swelling layer on the convex side; our κ = −1/ρ when the top swells more.
    ε0 from the force balance with B = (E2 − E1) h1 h2 / 2 about the mid-plane.
    """
    m, n, h = h1 / h2, e1 / e2, h1 + h2
    kappa = -6 * (eh2 - eh1) * (1 + m) ** 2 / (
        h * (3 * (1 + m) ** 2 + (1 + m * n) * (m * m + 1 / (m * n))))
    a = e1 * h1 + e2 * h2
    b = (e2 - e1) * h1 * h2 / 2
    eps0 = (e1 * h1 * eh1 + e2 * h2 * eh2 + b * kappa) / a
    return eps0, kappa


@pytest.mark.parametrize("layers", [
    (60e-6, 1e9, 0.01, 30e-6, 0.03, 3e9),       # stiff top swells more → κ < 0
    (30e-6, 3e9, 0.04, 50e-6, 0.0, 1e9),        # bottom swells → κ > 0
    (89.4e-6, 2.2e9, 0.0, 15e-6, 0.0, 22e6),    # dry: nothing happens
    (89.4e-6, 0.96e9, 0.041, 15e-6, 0.0, 22e6),  # wet MondiCF under a dry coating
])
@pytest.mark.parametrize("n_per_layer", [2, 7])
def test_two_layer_strip_against_timoshenko(layers, n_per_layer):
    h1, e1, eh1, h2, eh2, e2 = layers
    z = np.concatenate([np.linspace(0, h1, n_per_layer), np.linspace(h1, h1 + h2, n_per_layer)])
    modulus = np.repeat([e1, e2], n_per_layer)
    hygro = np.repeat([eh1, eh2], n_per_layer)
    eps, kap = mp.laminate(z, modulus, hygro)
    eps_ref, kap_ref = bimetal(h1, e1, eh1, h2, eh2, e2)
    scale = max(abs(eh1), abs(eh2), 1e-300)
    assert eps == pytest.approx(eps_ref, rel=1e-12, abs=1e-14 * scale)
    assert kap == pytest.approx(kap_ref, rel=1e-12, abs=1e-14 * scale / (h1 + h2))
    if eh2 > eh1:
        assert kap < 0
    if eh1 > eh2:
        assert kap > 0


def test_coating_layer_through_sheet_response():
    # uniformly wet paper under a dry, non-swelling coating on top: the coating holds the
    # top back, the sheet curls up (κ > 0); Timoshenko with the laws' values
    sheet = mp.Sheet(paper=CF, coating=P.COATING, coated_sides="top")
    hp, hc = CF.thickness, P.COATING.thickness
    z = np.concatenate([np.linspace(0, hp, 9), np.linspace(hp, hp + hc, 4)])
    layer = np.array(["paper"] * 9 + ["coating"] * 4)
    s_f = np.concatenate([np.full(9, 1.0), np.full(4, np.nan)])
    eps, kap = mp.sheet_response(sheet, z, layer, s_f)
    e1 = float(M.elastic_modulus(1.0, CF))
    eps_ref, kap_ref = bimetal(hp, e1, 0.25 * 0.164, hc, 0.0, P.COATING.elastic_modulus)
    assert eps == pytest.approx(eps_ref, rel=1e-12)
    assert kap == pytest.approx(kap_ref, rel=1e-12)
    assert kap > 0
    # the soft coating barely restrains the paper (thesis §6.1.3)
    assert 0.99 * 0.25 * 0.164 < eps < 0.25 * 0.164
    _, hygro = mp.sheet_properties(sheet, layer, s_f)
    np.testing.assert_array_equal(hygro[9:], 0.0)


def test_coating_on_the_bottom_face_curls_the_other_way():
    """The same wet paper with its dry coating on the bottom face: Timoshenko's bilayer
    with the coating as layer 1 (κ < 0: the coating holds the bottom back, the sheet
    curls down), the mirror image of the top-coated sheet: −κ and the same ε0 to
    round-off (tolerance 1e-12)."""
    top = mp.Sheet(paper=CF, coating=P.COATING, coated_sides="top")
    bottom = mp.Sheet(paper=CF, coating=P.COATING, coated_sides="bottom")
    hp, hc = CF.thickness, P.COATING.thickness
    z = np.concatenate([np.linspace(0, hp, 9), np.linspace(hp, hp + hc, 4)])
    layer = np.array(["paper"] * 9 + ["coating"] * 4)
    s_f = np.concatenate([np.full(9, 1.0), np.full(4, np.nan)])
    eps_top, kap_top = mp.sheet_response(top, z, layer, s_f)
    eps, kap = mp.sheet_response(bottom, (hp + hc) - z[::-1], layer[::-1], s_f[::-1])
    e1 = float(M.elastic_modulus(1.0, CF))
    eps_ref, kap_ref = bimetal(hc, P.COATING.elastic_modulus, 0.0, hp, 0.25 * 0.164, e1)
    assert eps == pytest.approx(eps_ref, rel=1e-12)
    assert kap == pytest.approx(kap_ref, rel=1e-12)
    assert kap < 0 < kap_top
    assert kap == pytest.approx(-kap_top, rel=1e-12)
    assert eps == pytest.approx(eps_top, rel=1e-12)


@pytest.mark.parametrize("integration", ["exact", "trapezoid"])
def test_mirror_flips_curvature_and_keeps_strain(integration):
    rng = np.random.default_rng(7)
    z = np.concatenate([[0.0], np.sort(rng.uniform(0, H, 25)), [H]])
    s_f = front(z)
    eps, kap = paper_response(z, s_f, integration=integration)
    eps_m, kap_m = paper_response(H - z[::-1], s_f[::-1], integration=integration)
    assert kap < 0          # swollen top: downward curl, negative (thesis §4.2)
    assert kap_m > 0        # swollen bottom
    assert kap_m == pytest.approx(-kap, rel=1e-12)
    assert eps_m == pytest.approx(eps, rel=1e-12)


def test_vectorised_over_time_matches_one_by_one():
    z = np.linspace(0, H, 21)
    s_f = np.stack([front(z, c) for c in (1.2, 0.9, 0.7, 0.4, -0.5)])
    eps, kap = paper_response(z, s_f)
    assert eps.shape == kap.shape == (5,)
    for k in range(5):
        e_k, k_k = paper_response(z, s_f[k])
        assert np.ndim(e_k) == 0
        assert eps[k] == pytest.approx(e_k, rel=1e-14)
        assert kap[k] == pytest.approx(k_k, rel=1e-14, abs=1e-18)
    # the curl grows and then vanishes again as the front sweeps through
    assert np.all(np.diff(eps) > 0)
    assert abs(kap[-1]) < 1e-3 * np.abs(kap).max()


# --- integration rules ---------------------------------------------------------------------

def refine(z, values, k):
    """Subdivide each element into k, interpolating the values linearly."""
    t = np.linspace(0.0, 1.0, k + 1)[:-1]
    zz = (z[:-1, None] + t * np.diff(z)[:, None]).ravel()
    vv = [(v[:-1, None] + t * np.diff(v)[:, None]).ravel() for v in values]
    return np.append(zz, z[-1]), [np.append(a, v[-1]) for a, v in zip(vv, values, strict=True)]


def test_exact_rule_is_the_limit_of_the_trapezoid_rule_at_second_order():
    # piecewise-linear data on a coarse non-uniform mesh with a duplicated interface
    z = np.array([0.0, 10e-6, 25e-6, 40e-6, 40e-6, 60e-6, 75e-6, 89.4e-6])
    e = np.array([2.2e9, 2.0e9, 1.5e9, 1.0e9, 2.0e8, 1.5e8, 1.2e8, 1.0e8])
    eh = np.array([0.0, 0.001, 0.01, 0.03, 0.035, 0.038, 0.04, 0.041])
    eps, kap = mp.laminate(z, e, eh)
    ks = np.array([1, 2, 4, 8, 16, 32])
    err_eps, err_kap = [], []
    for k in ks:
        zz, (ee, hh) = refine(z, (e, eh), k)
        eps_k, kap_k = mp.laminate(zz, ee, hh, integration="trapezoid")
        err_eps.append(abs(eps_k - eps))
        err_kap.append(abs(kap_k - kap))
    err_eps, err_kap = np.array(err_eps), np.array(err_kap)
    # the finest trapezoid reference agrees with the exact rule
    assert err_eps[-1] < 1e-4 * abs(eps) and err_kap[-1] < 1e-4 * abs(kap)
    for err in (err_eps, err_kap):
        order = -np.polyfit(np.log(ks), np.log(err), 1)[0]
        assert 1.95 < order < 2.05
    # refining changes nothing for the exact rule (the data are the same piecewise-linear)
    zz, (ee, hh) = refine(z, (e, eh), 5)
    eps5, kap5 = mp.laminate(zz, ee, hh)
    assert eps5 == pytest.approx(eps, rel=1e-12) and kap5 == pytest.approx(kap, rel=1e-12)


def test_both_rules_converge_at_second_order_on_a_smooth_profile():
    ref = paper_response(np.linspace(0, H, 40001), front(np.linspace(0, H, 40001)))
    ns = np.array([21, 41, 81, 161, 321])
    for integration in ("exact", "trapezoid"):
        errs = []
        for n in ns:
            z = np.linspace(0, H, n)
            eps, kap = paper_response(z, front(z), integration=integration)
            errs.append([abs(eps / ref[0] - 1), abs(kap / ref[1] - 1)])
        errs = np.array(errs)
        for j in range(2):
            order = -np.polyfit(np.log(ns - 1), np.log(errs[:, j]), 1)[0]
            assert 1.9 < order < 2.1, (integration, j, errs[:, j])


# --- validation ----------------------------------------------------------------------------

Z = np.linspace(0, H, 5)
E5 = np.full(5, 1e9)
EH5 = np.linspace(0, 0.01, 5)


@pytest.mark.parametrize("args, kwargs, name", [
    ((Z[::-1], E5, EH5), {}, "z"),
    ((np.zeros(5), E5, EH5), {}, "z"),
    ((Z[:1], E5[:1], EH5[:1]), {}, "z"),
    ((np.stack([Z, Z]), E5, EH5), {}, "z"),
    ((np.where(Z > 0, Z, np.nan), E5, EH5), {}, "z"),
    ((Z, E5[:4], EH5), {}, "modulus"),
    ((Z, -E5, EH5), {}, "modulus"),
    ((Z, np.where(Z > 0, E5, np.inf), EH5), {}, "modulus"),
    ((Z, E5, np.ones((2, 3, 5))), {}, "hygro_strain"),
    ((Z, np.ones((2, 5)), np.ones((3, 5))), {}, "hygro_strain"),
    ((Z, E5, np.where(Z > 0, EH5, np.nan)), {}, "hygro_strain"),
    ((Z, E5, ["a"] * 5), {}, "hygro_strain"),
    ((Z, E5, EH5), {"integration": "simpson"}, "integration"),
])
def test_laminate_rejects_bad_input(args, kwargs, name):
    with pytest.raises(ValueError, match=name):
        mp.laminate(*args, **kwargs)


def test_laminate_shapes():
    eps, kap = mp.laminate(Z, E5, np.tile(EH5, (3, 1)))
    assert eps.shape == kap.shape == (3,)
    eps, kap = mp.laminate(Z, E5, np.empty((0, 5)))
    assert eps.shape == (0,)


PAPER5 = np.full(5, "paper")


@pytest.mark.parametrize("call, name", [
    (lambda: mp.sheet_response(mp.Sheet(CF), Z, PAPER5, np.full(5, np.nan)), "fiber_saturation"),
    (lambda: mp.sheet_response(mp.Sheet(CF), Z, PAPER5, np.ones(4)), "fiber_saturation"),
    (lambda: mp.sheet_response(mp.Sheet(CF), Z, PAPER5[:4], np.ones(5)), "layer"),
    (lambda: mp.sheet_response(mp.Sheet(CF), Z, np.full(5, "pulp"), np.ones(5)), "layer"),
    (lambda: mp.sheet_response(mp.Sheet(CF), Z, np.full(5, "coating"), np.ones(5)), "coating"),
    (lambda: mp.sheet_response(CF, Z, PAPER5, np.ones(5)), "sheet"),
    (lambda: mp.sheet_response(mp.Sheet(CF), Z, PAPER5, np.ones(5), floor_fraction=0.0),
     "floor_fraction"),
    (lambda: M.elastic_modulus(1.0, CF, floor_fraction=2.0), "floor_fraction"),
    (lambda: mp.sheet_response(mp.Sheet(CF), Z, PAPER5, np.ones(5), integration="x"),
     "integration"),
])
def test_sheet_response_rejects_bad_input(call, name):
    with pytest.raises(ValueError, match=name):
        call()


ZF = np.linspace(0, H, 41)
PAPER41 = np.full(41, "paper")


@pytest.mark.parametrize("z, s_f, match", [
    (ZF * 1e6, front(ZF), "z spans 89.4 m but the sheet is 8.94e-05 m thick"),   # µm
    (ZF[:21], front(ZF)[:21], "z spans 4.47e-05 m"),                              # half
    (ZF[::-1], front(ZF), "z must be non-decreasing"),
    (ZF, np.full(41, 1.5), r"fiber_saturation must lie in \[0, 1\].*1\.5"),
    (ZF, -front(ZF), "fiber_saturation must lie in"),
])
def test_sheet_response_refuses_profiles_that_are_not_the_sheet(z, s_f, match):
    with pytest.raises(ValueError, match=match):
        mp.sheet_response(mp.Sheet(CF), z, np.full(len(z), "paper"), s_f)


def test_sheet_response_tolerances():
    # 1 % of the thickness and 1e-2 of S_f are accepted (rounded positions, the solver's
    # overshoot); just beyond, refused
    sheet = mp.Sheet(CF)
    ok = mp.sheet_response(sheet, ZF * (1 + 0.009), PAPER41, np.clip(front(ZF) * 1.009, 0, 1.009))
    assert np.isfinite(ok[1]) and ok[1] < 0
    with pytest.raises(ValueError, match="z spans"):
        mp.sheet_response(sheet, ZF * 1.011, PAPER41, front(ZF))
    with pytest.raises(ValueError, match="fiber_saturation"):
        mp.sheet_response(sheet, ZF, PAPER41, np.full(41, 1.011))


def test_paper_without_fibers_reads_nan_as_dry():
    dry = dataclasses.replace(CF, fiber_diffusivity=0.0)
    eps, kap = mp.sheet_response(mp.Sheet(dry), Z, PAPER5, np.full(5, np.nan))
    assert eps == 0.0 and kap == 0.0


# --- a real run ----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def immersion():
    return mp.simulate(mp.Immersion(mp.Sheet(paper=P.MONDI_CF), P.DW), t_end=1.0,
                       mesh=mp.Mesh(n_nodes=40))


def test_immersion_swells_without_curling(immersion):
    sol = immersion
    eps, kap = sol.strain, sol.curvature
    assert eps.shape == kap.shape == sol.t.shape
    assert np.all(np.isfinite(eps)) and np.all(np.isfinite(kap))
    assert eps[0] == 0.0 and np.all(eps[1:] > 0)
    assert np.all(np.diff(eps) >= -1e-9 * eps.max())
    # symmetric immersion: no curl
    assert np.max(np.abs(kap)) * sol.z[-1] / 2 <= 1e-9 * eps.max()
    # the mean strain is a modulus-weighted mean of ε_h (κ = 0): between its extremes
    eh = sol.hygro_strain
    assert eh.shape == sol.fiber_saturation.shape
    assert np.all(eps <= eh.max(axis=1) * (1 + 1e-12))
    assert np.all(eps >= eh.min(axis=1) * (1 - 1e-12))
    # cached, and the same as calling sheet_response
    assert sol.strain is eps
    ref = mp.sheet_response(sol.scene.sheet, sol.z, sol.layer, sol.fiber_saturation)
    np.testing.assert_array_equal(ref[0], eps)


def test_mechanics_plots(immersion):
    import matplotlib.pyplot as plt

    from mol_paper import plots
    fig, axes = plt.subplots(1, 3)
    assert plots.plot_strain(immersion, axes[0]) is axes[0]
    assert plots.plot_curvature(immersion, axes[1]) is axes[1]
    assert plots.plot_hygro_strain_profile(immersion, axes[2], time=0.1) is axes[2]
    np.testing.assert_allclose(axes[0].lines[0].get_ydata(), immersion.strain[immersion.t > 0])
    # a mirror-symmetric scene: κ plotted as 0, and the panel says why
    assert immersion.scene.is_mirror_symmetric and np.all(axes[1].lines[0].get_ydata() == 0)
    assert [t.get_text() for t in axes[1].texts] == ["κ = 0: mirror-symmetric scene (no curl)"]
    assert plots.plot_hygro_strain_profile(immersion) is not None
    plt.close("all")
