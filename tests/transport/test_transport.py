"""The transport model on IDA: conservation, bounds, analytic limits, failure reporting."""

import dataclasses

import numpy as np
import pytest
from tolerances import MASS_BALANCE

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.fitting import with_fitted_law
from mol_paper.analysis.quantities import penetration_time
from mol_paper.laws import BrooksCorey, VanGenuchten, fibers
from mol_paper.laws.linear import LinearRetention

FAST = dict(mesh=mp.Mesh(30))


@pytest.fixture(scope="module")
def plain():
    return mp.simulate(mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW), 0.5, **FAST)


def test_plain_immersion_conserves_liquid(plain):
    # the balance law is written for the liquid content, so the scheme conserves it exactly
    err = np.abs(plain.mass_balance_error).max()
    assert err <= MASS_BALANCE * plain.absorbed_volume[-1]
    assert plain.success and plain.stats["steps"] > 0


def test_saturations_in_bounds_and_uptake_monotone(plain):
    # within the solver tolerance (rtol = 1e-4): measured undershoot at the dry front 1.7e-5
    assert plain.pore_saturation.min() >= -mp.IDA().rtol
    fs = plain.fiber_saturation
    assert np.nanmin(fs) >= -mp.IDA().rtol and np.nanmax(fs) <= 1 + mp.IDA().rtol
    assert np.all(np.diff(plain.absorbed_volume) >= -1e-15)


def test_pore_saturation_never_exceeds_its_value_at_zero_pressure(plain):
    eps = mp.TransportOptions().saturated_storage
    law = LinearRetention.of(P.MONDI_CF, P.DW)
    k1 = 1 - law.pc_min / law.pc_max
    assert plain.pore_saturation.max() <= 1 + eps / k1 + mp.IDA().rtol


def test_output_is_mirrored_and_whole_sheet(plain):
    z = plain.z
    assert z[0] == 0 and z[-1] == pytest.approx(P.MONDI_CF.thickness)
    np.testing.assert_allclose(plain.pore_saturation, plain.pore_saturation[:, ::-1])
    assert plain.pore_saturation.shape == (len(plain.t), len(z))


def test_pores_fill_before_fibers(plain):
    # thesis §6.1: pores full after ~0.1 s; the fibers then at 0.334 (docs/validation.md,
    # 200 nodes, 3 digits: ±5e-4); on these 30 nodes 0.33405
    sp = plain.mean_pore_saturation()
    sf = plain.mean_fiber_saturation()
    assert np.interp(0.1, plain.t, sp) > 0.99
    assert np.interp(0.1, plain.t, sf) == pytest.approx(0.334, abs=5e-4)


def _fibers_alone(exchange):
    """Huge permeability → S_p = 1 at once: the simulated times to the mean S_f at 10
    outputs and the closed-form times of eq. 2.18 integrated, with the capacity the
    exchange reading puts in front of dS_f/dt (φ_f, or φ_f (1 − φ_p) for the weak form)."""
    paper = dataclasses.replace(P.MONDI_CF, c_perm=1e-6, thickness=10e-6)
    sol = mp.simulate(mp.Immersion(mp.Sheet(paper), P.DW), 1.0, mesh=mp.Mesh(12),
                      t_eval=np.linspace(0, 1.0, 11), solver=mp.IDA(rtol=1e-7, atol=1e-9),
                      options=mp.TransportOptions(exchange=exchange))
    sf = sol.mean_fiber_saturation()[1:]
    capacity = paper.fiber_capacity * ((1 - paper.porosity) if exchange == "weak_form" else 1)
    t_exact = fibers.time_to_fiber_saturation(sf, 1 / paper.fiber_half_thickness,
                                              paper.fiber_diffusivity,
                                              paper.fiber_half_thickness, capacity)
    return sol.t[1:], t_exact


def test_fiber_uptake_matches_closed_form_when_pores_fill_instantly():
    """Analytic limit: S_f(t) of eq. 2.18 integrated. The pores take a finite time to
    fill (c_perm finite): measured 4.6e-4 relative, tolerance 1e-3."""
    t, t_exact = _fibers_alone("consistent")
    np.testing.assert_allclose(t_exact, t, rtol=1e-3)


def test_weak_form_fills_fibers_one_over_one_minus_porosity_faster():
    """The weak-form reading (thesis eq. 3.4b) puts φ_f (1 − φ_p) in front of dS_f/dt:
    in the analytic limit every time to a fiber saturation is (1 − φ_p) = 0.548× the
    consistent reading's (measured 3.3e-4 from its closed form; a factor off by 1 % fails)."""
    t, t_exact = _fibers_alone("weak_form")
    np.testing.assert_allclose(t_exact, t, rtol=1e-3)


def test_failure_raises_with_partial_solution():
    scene = mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW)
    with pytest.raises(mp.SolverError) as info:
        mp.simulate(scene, 10.0, solver=mp.IDA(max_wall_time=0.05), mesh=mp.Mesh(200))
    err = info.value
    assert "max_wall_time" in str(err)
    assert err.solution is not None and err.solution.status < 0
    assert len(err.solution.t) >= 1 and np.all(np.isfinite(err.solution.pore_saturation))


def test_invalid_input():
    scene = mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW)
    with pytest.raises(ValueError, match="t_end"):
        mp.simulate(scene, -1.0)
    with pytest.raises(ValueError, match="t_eval"):
        mp.simulate(scene, 1.0, t_eval=[0, 2.0])
    with pytest.raises(ValueError, match="rtol"):
        mp.IDA(rtol=0)
    with pytest.raises(ValueError, match="n_nodes"):
        mp.Mesh(2)
    with pytest.raises(ValueError, match="exchange"):
        mp.TransportOptions(exchange="strong")


def test_coated_sheet_conserves_and_delays_paper():
    sheet = mp.Sheet(P.MONDI_CF, P.COATING, "both")
    sol = mp.simulate(mp.Immersion(sheet, P.DW), 0.3, mesh=mp.Mesh(24))
    assert np.abs(sol.mass_balance_error).max() <= MASS_BALANCE * sol.absorbed_volume[-1]
    assert set(sol.layer) == {"paper", "coating"}
    assert np.all(np.isnan(sol.fiber_saturation[:, sol.layer == "coating"]))
    # the coating saturates before the paper pores start to fill
    sc, sp = sol.mean_pore_saturation("coating"), sol.mean_pore_saturation("paper")
    assert sol.time_to(sc, 0.5) < sol.time_to(sp, 0.01)


@pytest.mark.parametrize("coated", ["none", "both"])
def test_half_domain_equals_whole_thickness(coated):
    """Symmetry: the mirrored half-domain run equals a whole-thickness run wetted on both faces."""
    sheet = mp.Sheet(P.MONDI_CF, P.COATING, coated)
    t = np.array([0, 1e-3, 1e-2, 0.1, 0.3])
    tight = mp.IDA(rtol=1e-7, atol=1e-9)
    # uniform per layer, so that the whole-thickness mesh is the mirrored half mesh
    half = mp.simulate(mp.Immersion(sheet, P.DW), 0.3, t_eval=t, mesh=mp.Mesh(16, grading=0.0),
                       solver=tight)
    whole = mp.simulate(mp.Immersion(sheet, P.DW, exploit_symmetry=False), 0.3, t_eval=t,
                        mesh=mp.Mesh(31, grading=0.0), solver=tight)
    np.testing.assert_allclose(whole.z, half.z, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(whole.pore_saturation, half.pore_saturation, atol=1e-5)
    np.testing.assert_allclose(whole.absorbed_volume, half.absorbed_volume, rtol=1e-5)
    # and the whole-thickness run is itself symmetric
    np.testing.assert_allclose(whole.pore_saturation, whole.pore_saturation[:, ::-1], atol=1e-5)


def _quantities(sol):
    """Times to 50 %/95 % mean fiber saturation, to 50 % and 1 % mean paper-pore saturation [s]."""
    fs, sp = sol.mean_fiber_saturation(), sol.mean_pore_saturation("paper")
    return np.array([sol.time_to(fs, 0.5), sol.time_to(fs, 0.95), sol.time_to(sp, 0.5),
                     sol.time_to(sp, 0.01)])


def _law_quantities(sol, coated):
    """Every quantity of interest of an immersion: times to 50 %/95 % mean fiber saturation
    [s]; plain: time to 50 % mean pore saturation [s] and the mean pore saturation at 10 and
    30 ms [-]; coated: the paper-penetration time [s] and the mean paper-pore saturation at
    1 and 5 s [-] (just after the onset a saturation near 0 would magnify a time shift)."""
    fs, sp = sol.mean_fiber_saturation(), sol.mean_pore_saturation("paper")
    q = [sol.time_to(fs, 0.5), sol.time_to(fs, 0.95)]
    if coated:
        return np.array(q + [penetration_time(sol), np.interp(1.0, sol.t, sp),
                             np.interp(5.0, sol.t, sp)])
    return np.array(q + [sol.time_to(sp, 0.5), np.interp(0.01, sol.t, sp),
                         np.interp(0.03, sol.t, sp)])


@pytest.mark.slow
@pytest.mark.parametrize("coated", [False, True], ids=["plain", "coated"])
@pytest.mark.parametrize("law,permeability", [(None, None), (BrooksCorey, None),
                                              (BrooksCorey, "burdine"), (VanGenuchten, None)],
                         ids=["linear", "brooks_corey", "brooks_corey_burdine", "van_genuchten"])
def test_ten_times_smaller_regularisation_changes_every_law_by_less_than_0_1_percent(
        law, permeability, coated):
    """Each regularisation (kink smoothing, saturated storage, fiber floor) made 10× smaller
    moves every quantity of interest of every law (fitted to MondiCF and the coating) by
    < 0.1 %: the defaults sit within 0.1 % of the regularisation-free limit.

    Measured (60 nodes, rtol 1e-6): largest 0.078 % (van Genuchten coated, the penetration
    time under kink_smoothing 0.03 → 0.003); with the former default kink_smoothing 0.1
    every case fails, 0.17 … 0.84 % (Brooks–Corey–Burdine coated penetration time).
    """
    paper = with_fitted_law(P.MONDI_CF, law, permeability=permeability)
    sheet = (mp.Sheet(paper, with_fitted_law(P.COATING, law, permeability=permeability),
                      "both") if coated else mp.Sheet(paper))
    t_end = 10.0 if coated else 5.0
    t = np.concatenate([[0], np.logspace(-5, np.log10(t_end), 601)])
    defaults = mp.TransportOptions()
    run = [_law_quantities(mp.simulate(mp.Immersion(sheet, P.DW), t_end, t_eval=t,
                                       mesh=mp.Mesh(60), solver=mp.IDA(rtol=1e-6, atol=1e-8),
                                       options=mp.TransportOptions(**kw)), coated)
           for kw in ({}, dict(saturated_storage=defaults.saturated_storage / 10),
                      dict(kink_smoothing=defaults.kink_smoothing / 10),
                      dict(fiber_floor=defaults.fiber_floor / 10))]
    for q in run[1:]:
        np.testing.assert_array_less(np.abs(q / run[0] - 1), 1e-3)


def test_capped_fiber_singularity_matches_the_exact_form():
    """The default remedy (1/S_f capped at 1/s₀) against the exact S_f² form: < 0.1 %."""
    scene = mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW)
    t = np.concatenate([[0], np.logspace(-5, np.log10(3.0), 241)])
    capped = mp.simulate(scene, 3.0, t_eval=t, mesh=mp.Mesh(20))
    exact = mp.simulate(scene, 3.0, t_eval=t, mesh=mp.Mesh(20),
                        options=mp.TransportOptions(fiber_floor=0.0))
    np.testing.assert_allclose(_quantities(capped)[:2], _quantities(exact)[:2], rtol=1e-3)
    assert np.abs(exact.mass_balance_error).max() <= MASS_BALANCE * exact.absorbed_volume[-1]


def test_mesh_convergence_order():
    """Fitted observed order of the quantities of interest under mesh halving.

    Measured with 10…80 nodes (rtol 1e-6): 1.70 (time to 50 % fiber saturation), 1.75
    (S_f at 0.05 s), 1.40 (time to 50 % pore saturation; successive orders 1.90, 0.89:
    the degenerate pore front crosses cells, not yet asymptotic); each within ±0.15.
    Below 2 on these coarse meshes; the series 25 … 3200 nodes at rtol 1e-7
    (docs/validation.md, "Space") gives 2.03 (t50), 1.78 (t95), 1.83 (S_f(1 s))."""
    scene = mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW)
    t = np.concatenate([[0], np.logspace(-5, np.log10(2.0), 241)])
    nodes = np.array([10, 20, 40, 80])
    q = []
    for n in nodes:
        sol = mp.simulate(scene, 2.0, t_eval=t, mesh=mp.Mesh(int(n)),
                          solver=mp.IDA(rtol=1e-6, atol=1e-8))
        fs = sol.mean_fiber_saturation()
        q.append([sol.time_to(fs, 0.5), np.interp(0.05, sol.t, fs),
                  sol.time_to(sol.mean_pore_saturation(), 0.5)])
    diffs = np.abs(np.diff(np.array(q), axis=0))
    h = 1.0 / nodes[1:]
    order = np.array([np.polyfit(np.log(h), np.log(d), 1)[0] for d in diffs.T])
    np.testing.assert_allclose(order, [1.70, 1.75, 1.40], atol=0.15)
