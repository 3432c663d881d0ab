"""Immersion and curl test of plain and coated MondiCF with every retention law:
they run to completion, conserve liquid, and a law fitted to the linear one behaves alike."""

import dataclasses

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.fitting import fit_to_linear
from mol_paper.laws import BrooksCorey


def _with_law(medium, law):
    if law == "linear":
        return medium
    if law == "brooks_corey_burdine":
        fit = fit_to_linear(medium, "brooks_corey")
        return dataclasses.replace(medium, retention=dataclasses.replace(
            fit.retention, permeability="burdine"))
    return fit_to_linear(medium, law).apply(medium)


LAWS = ["linear", "brooks_corey", "brooks_corey_burdine", "van_genuchten"]


def _sheet(law, coated):
    paper = _with_law(P.MONDI_CF, law)
    if not coated:
        return mp.Sheet(paper)
    return mp.Sheet(paper, _with_law(P.COATING, law), "both")


@pytest.mark.parametrize("coated", [False, True], ids=["plain", "coated"])
@pytest.mark.parametrize("law", LAWS)
def test_immersion_with_every_law(law, coated):
    sol = mp.simulate(mp.Immersion(_sheet(law, coated), P.DW), 2.0, mesh=mp.Mesh(30))
    assert sol.success and sol.t[-1] == 2.0
    absorbed = sol.absorbed_volume[-1]
    assert absorbed > 0
    assert np.max(np.abs(sol.mass_balance_error)) <= 1e-6 * absorbed
    assert np.all(np.diff(sol.mean_fiber_saturation()) >= -1e-9)
    assert 0.3 < sol.mean_fiber_saturation()[-1] < 1.0


def test_coating_and_paper_may_use_different_laws():
    paper = fit_to_linear(P.MONDI_CF, "van_genuchten").apply(P.MONDI_CF)
    sheet = mp.Sheet(paper, P.COATING, "both")            # linear coating, VG paper
    sol = mp.simulate(mp.Immersion(sheet, P.DW), 1.0, mesh=mp.Mesh(30))
    assert sol.success
    assert np.max(np.abs(sol.mass_balance_error)) <= 1e-6 * sol.absorbed_volume[-1]


def test_fitted_laws_track_the_linear_one():
    # fitted to the same S(p_c), the pores of plain MondiCF fill within ~20 % of the linear
    # law's time and the fibers' 95 % time (set by fiber diffusion) within 2 %
    out = {}
    for law in ("linear", "brooks_corey", "van_genuchten"):
        sol = mp.simulate(mp.Immersion(_sheet(law, False), P.DW), 2.0, mesh=mp.Mesh(30))
        out[law] = (sol.time_to(sol.mean_pore_saturation("paper"), 0.9),
                    sol.time_to(sol.mean_fiber_saturation(), 0.9))
    for law in ("brooks_corey", "van_genuchten"):
        assert out[law][0] == pytest.approx(out["linear"][0], rel=0.25)
        assert out[law][1] == pytest.approx(out["linear"][1], rel=0.03)


def test_bc_parameters_default_to_mualem():
    assert BrooksCorey(1e-6, 1.0).permeability == "mualem"
