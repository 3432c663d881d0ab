"""Immersion and curl test of plain and coated MondiCF with every retention law:
they run to completion, conserve liquid, and a law fitted to the linear one behaves alike."""


import dataclasses

import numpy as np
import pytest
from law_cases import LAWS, sheet_with_law
from tolerances import MASS_BALANCE

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.fitting import with_fitted_law
from mol_paper.analysis.quantities import penetration_time
from mol_paper.laws import BrooksCorey


@pytest.mark.parametrize("coated", [False, True], ids=["plain", "coated"])
@pytest.mark.parametrize("law", LAWS)
def test_immersion_with_every_law(law, coated):
    sol = mp.simulate(mp.Immersion(sheet_with_law(law, coated), P.DW), 2.0, mesh=mp.Mesh(30))
    assert sol.success and sol.t[-1] == 2.0
    absorbed = sol.absorbed_volume[-1]
    assert absorbed > 0
    assert np.max(np.abs(sol.mass_balance_error)) <= MASS_BALANCE * absorbed
    assert np.all(np.diff(sol.mean_fiber_saturation()) >= -1e-9)
    assert 0.3 < sol.mean_fiber_saturation()[-1] < 1.0


def test_coating_and_paper_may_use_different_laws():
    paper = with_fitted_law(P.MONDI_CF, mp.VanGenuchten)
    sheet = mp.Sheet(paper, P.COATING, "both")            # linear coating, VG paper
    sol = mp.simulate(mp.Immersion(sheet, P.DW), 1.0, mesh=mp.Mesh(30))
    assert sol.success
    assert np.max(np.abs(sol.mass_balance_error)) <= MASS_BALANCE * sol.absorbed_volume[-1]


def test_fitted_laws_track_the_linear_one():
    """Fitted to the same S(p_c), the laws' plain immersion (docs/validation.md, the law
    comparison at 200 nodes): mean S_p = 0.99 at 0.0719 / 0.0804 / 0.0805 s and fibers
    95 % at 1.270 / 1.277 / 1.276 s (linear / Brooks–Corey / van Genuchten). The ratios
    to the linear law agree on 30 nodes within 2e-3: the table's 3 digits round each
    ratio by ≤ 1.4e-3 (measured on 30 nodes: 1.1182, 1.1189; 1.0045, 1.0043)."""
    t = np.concatenate([[0], np.geomspace(1e-5, 2.0, 1500)])
    out = {}
    for law in ("linear", "brooks_corey", "van_genuchten"):
        sol = mp.simulate(mp.Immersion(sheet_with_law(law, False), P.DW), 2.0, t_eval=t,
                          mesh=mp.Mesh(30))
        out[law] = np.array([sol.time_to(sol.mean_pore_saturation("paper"), 0.99),
                             sol.time_to(sol.mean_fiber_saturation(), 0.95)])
    table = {"linear": (0.0719, 1.270), "brooks_corey": (0.0804, 1.277),
             "van_genuchten": (0.0805, 1.276)}
    for law in ("brooks_corey", "van_genuchten"):
        np.testing.assert_allclose(out[law] / out["linear"],
                                   np.divide(table[law], table["linear"]), rtol=2e-3)


def test_bc_parameters_default_to_mualem():
    assert BrooksCorey(1e-6, 1.0).permeability == "mualem"


def test_analytic_jacobian_matches_differences_with_the_new_laws():
    from mol_paper.transport.dae import Discretisation
    from mol_paper.transport.options import TransportOptions
    from mol_paper.transport.stack import LayerStack

    paper = with_fitted_law(P.MONDI_CF, mp.VanGenuchten)
    coating = with_fitted_law(P.COATING, BrooksCorey)
    scene = mp.Immersion(mp.Sheet(paper, coating, "both"), P.DW)
    stack = LayerStack.of(scene)
    disc = Discretisation(stack, mp.Mesh(20), P.DW.viscosity, TransportOptions(),
                          wettable_faces=("bottom",))
    wet = ("bottom",)
    # a partly wet state: content falling from the wet face inwards, fibers part full
    y, _ = disc.initial_state(wet)
    n = disc.n_nodes
    frac = np.linspace(1.0, 0.2, n)
    y[disc.layout.content] = np.maximum(y[disc.layout.content], 0.6 * frac)
    y[disc.layout.fiber] = 0.3 * frac[disc.layout.fiber_node]
    rows, cols, vals = disc.jacobian_entries(y, 0.0, wet)
    jac = np.zeros((disc.n_unknowns, disc.n_unknowns))
    jac[rows, cols] = vals
    res0, res1 = np.empty_like(y), np.empty_like(y)
    fd = np.zeros_like(jac)
    zeros = np.zeros_like(y)
    for j in range(len(y)):
        h = 1e-7 * max(1.0, abs(y[j]))
        yp_, ym_ = y.copy(), y.copy()
        yp_[j] += h
        ym_[j] -= h
        disc.residual(0.0, yp_, zeros, res0, wet)
        disc.residual(0.0, ym_, zeros, res1, wet)
        fd[:, j] = (res0 - res1) / (2 * h)
    scale = np.abs(fd).max(axis=1, keepdims=True) + 1e-30
    assert np.max(np.abs(jac - fd) / scale) < 1e-4


def test_backward_euler_follows_ida_with_brooks_corey():
    """Backward Euler against a tight IDA on the mean fiber saturation at 201 times to
    0.2 s (the transient, not the saturated end state both reach): first order, the
    largest error 1.04e-3 at Δt = 1e-3 and 5.4e-4 at 5e-4 (measured); a wrong transient
    (e.g. the fibers 1 % slower: 3e-3) fails the bound."""
    sheet = sheet_with_law("brooks_corey", False)
    t = np.linspace(0.0, 0.2, 201)
    ida = mp.simulate(mp.Immersion(sheet, P.DW), 0.2, t_eval=t, mesh=mp.Mesh(30),
                      solver=mp.IDA(rtol=1e-8, atol=1e-10))
    errors = []
    for dt in (1e-3, 5e-4):
        be = mp.simulate(mp.Immersion(sheet, P.DW), 0.2, t_eval=t, mesh=mp.Mesh(30),
                         solver=mp.BackwardEuler(dt=dt))
        assert np.max(np.abs(be.mass_balance_error)) <= MASS_BALANCE * be.absorbed_volume[-1]
        errors.append(np.abs(be.mean_fiber_saturation() - ida.mean_fiber_saturation()).max())
    assert errors[0] <= 1.2e-3, errors
    assert 1.8 <= errors[0] / errors[1] <= 2.1, errors     # first order: Δt halved


@pytest.mark.slow
@pytest.mark.parametrize("coated", [False, True], ids=["plain", "coated"])
@pytest.mark.parametrize("law", ["brooks_corey", "van_genuchten"])
def test_dry_cut_off_ten_times_smaller_changes_nothing_measurable(law, coated):
    """The dry cut-off s_c = 1e-6 → 1e-7: the penetration time (plain: mean pore
    saturation 0.5; coated: the liquid enters the paper) and the times to 50 % (and, plain,
    95 %) fiber saturation move by ≤ 1.1e-5 relative (measured, 40 nodes, rtol 1e-7:
    Brooks–Corey coated, the entry into the paper; the fiber times ≤ 1.4e-6, the size of
    the rtol-1e-7 solve's own noise); tolerance 5e-5.

    With s_c = 1e-7 the van Genuchten coated run carries subnormal contents ahead of the
    dry front; numpy's default ignores their underflow to 0, the suite's strict mode
    raises on it (in the residual's field evaluation and the step's bounds check): here
    underflow alone is let through, as outside the tests."""
    def cut(medium):
        return dataclasses.replace(medium, retention=dataclasses.replace(
            medium.retention, cutoff_saturation=1e-7))

    sheet = sheet_with_law(law, coated)
    other = mp.Sheet(cut(sheet.paper), cut(sheet.coating), "both") if coated else \
        mp.Sheet(cut(sheet.paper))
    t_end = 3.0 if coated else 1.5
    t = np.concatenate([[0], np.geomspace(1e-5, t_end, 1500)])
    q = []
    for s in (sheet, other):
        with np.errstate(under="ignore"):
            sol = mp.simulate(mp.Immersion(s, P.DW), t_end, t_eval=t, mesh=mp.Mesh(40),
                              solver=mp.IDA(rtol=1e-7, atol=1e-9))
        fs = sol.mean_fiber_saturation()
        entry = (penetration_time(sol) if coated
                 else sol.time_to(sol.mean_pore_saturation(), 0.5))
        q.append([entry, sol.time_to(fs, 0.5)] + ([] if coated else [sol.time_to(fs, 0.95)]))
    np.testing.assert_allclose(q[1], q[0], rtol=5e-5)
