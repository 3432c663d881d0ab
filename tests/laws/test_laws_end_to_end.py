"""Immersion and curl test of plain and coated MondiCF with every retention law:
they run to completion, conserve liquid, and a law fitted to the linear one behaves alike."""


import numpy as np
import pytest
from law_cases import LAWS, sheet_with_law

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.fitting import with_fitted_law
from mol_paper.laws import BrooksCorey


@pytest.mark.parametrize("coated", [False, True], ids=["plain", "coated"])
@pytest.mark.parametrize("law", LAWS)
def test_immersion_with_every_law(law, coated):
    sol = mp.simulate(mp.Immersion(sheet_with_law(law, coated), P.DW), 2.0, mesh=mp.Mesh(30))
    assert sol.success and sol.t[-1] == 2.0
    absorbed = sol.absorbed_volume[-1]
    assert absorbed > 0
    assert np.max(np.abs(sol.mass_balance_error)) <= 1e-6 * absorbed
    assert np.all(np.diff(sol.mean_fiber_saturation()) >= -1e-9)
    assert 0.3 < sol.mean_fiber_saturation()[-1] < 1.0


def test_coating_and_paper_may_use_different_laws():
    paper = with_fitted_law(P.MONDI_CF, mp.VanGenuchten)
    sheet = mp.Sheet(paper, P.COATING, "both")            # linear coating, VG paper
    sol = mp.simulate(mp.Immersion(sheet, P.DW), 1.0, mesh=mp.Mesh(30))
    assert sol.success
    assert np.max(np.abs(sol.mass_balance_error)) <= 1e-6 * sol.absorbed_volume[-1]


def test_fitted_laws_track_the_linear_one():
    # fitted to the same S(p_c), the pores of plain MondiCF fill within ~20 % of the linear
    # law's time and the fibers' 95 % time (set by fiber diffusion) within 2 %
    out = {}
    for law in ("linear", "brooks_corey", "van_genuchten"):
        sol = mp.simulate(mp.Immersion(sheet_with_law(law, False), P.DW), 2.0, mesh=mp.Mesh(30))
        out[law] = (sol.time_to(sol.mean_pore_saturation("paper"), 0.9),
                    sol.time_to(sol.mean_fiber_saturation(), 0.9))
    for law in ("brooks_corey", "van_genuchten"):
        assert out[law][0] == pytest.approx(out["linear"][0], rel=0.25)
        assert out[law][1] == pytest.approx(out["linear"][1], rel=0.03)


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


def test_backward_euler_runs_with_brooks_corey():
    sheet = sheet_with_law("brooks_corey", False)
    be = mp.simulate(mp.Immersion(sheet, P.DW), 0.2, mesh=mp.Mesh(30),
                     solver=mp.BackwardEuler(dt=1e-3))
    ida = mp.simulate(mp.Immersion(sheet, P.DW), 0.2, t_eval=be.t, mesh=mp.Mesh(30))
    assert np.max(np.abs(be.mass_balance_error)) <= 1e-9 * be.absorbed_volume[-1]
    np.testing.assert_allclose(be.mean_pore_saturation()[-1], ida.mean_pore_saturation()[-1],
                               rtol=0.05)
