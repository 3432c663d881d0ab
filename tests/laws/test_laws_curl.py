"""Curl test of plain and top-coated MondiCF with every retention law: it runs to
completion, the dose event is found, liquid is conserved."""

import numpy as np
import pytest
from law_cases import LAWS, sheet_with_law
from tolerances import MASS_BALANCE

import mol_paper as mp
from mol_paper import presets as P


@pytest.mark.parametrize("coated", [False, True], ids=["plain", "coated"])
@pytest.mark.parametrize("law", LAWS)
def test_curl_test_with_every_law(law, coated):
    sheet = sheet_with_law(law, coated)
    if coated:
        sheet = mp.Sheet(sheet.paper, sheet.coating, "top")
    sol = mp.simulate(mp.CurlTest(sheet, P.ML4, dose=8.7e-6), 8.0 if coated else 1.0,
                      mesh=mp.Mesh(40))
    assert sol.success and "dose_absorbed" in sol.events
    assert sol.absorbed_volume[-1] == pytest.approx(8.7e-6, rel=1e-6)
    assert np.max(np.abs(sol.mass_balance_error)) <= MASS_BALANCE * 8.7e-6
    assert sol.curvature.min() < 0   # a wetted top curls downwards
