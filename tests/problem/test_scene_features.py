"""Scene features each against an equivalent scene: a bath on one face, a bath that
starts later, a bath together with a dose."""

import dataclasses

import numpy as np
import pytest
from tolerances import MASS_BALANCE

import mol_paper as mp
from mol_paper import presets as P

PLAIN = mp.Sheet(P.MONDI_CF)
TIGHT = mp.IDA(rtol=1e-7, atol=1e-9)
UNIFORM = mp.Mesh(30, grading=0.0)
T = np.concatenate([[0.0], np.geomspace(1e-5, 0.5, 200)])


@pytest.fixture(scope="module")
def one_sided():
    return mp.simulate(mp.Scene(PLAIN, P.DW, (mp.Bath("bottom"),)), 0.5, t_eval=T,
                       mesh=UNIFORM, solver=TIGHT)


def test_bath_on_one_face_is_half_of_a_twice_as_thick_immersion(one_sided):
    """A bath on the bottom, the top face no-flow, solves the equations of the mirrored
    half of a sheet twice as thick in the bath on both faces (its mid-plane no-flow):
    on the same uniform nodes the fields agree and the thick sheet takes up twice the
    liquid (measured: identical to the last bit; tolerance 1e-12)."""
    thick = dataclasses.replace(P.MONDI_CF, thickness=2 * P.MONDI_CF.thickness)
    ref = mp.simulate(mp.Immersion(mp.Sheet(thick), P.DW), 0.5, t_eval=T, mesh=UNIFORM,
                      solver=TIGHT)
    n = len(one_sided.z)
    assert one_sided.stats["solved_domain"] == "whole" and n == UNIFORM.n_nodes
    np.testing.assert_allclose(ref.z[:n], one_sided.z, rtol=1e-14)
    np.testing.assert_allclose(one_sided.pore_saturation, ref.pore_saturation[:, :n],
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(one_sided.fiber_saturation, ref.fiber_saturation[:, :n],
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(2 * one_sided.absorbed_volume, ref.absorbed_volume,
                               rtol=1e-12)
    assert np.abs(one_sided.mass_balance_error).max() <= (MASS_BALANCE
                                                          * one_sided.absorbed_volume[-1])
    assert one_sided.curvature[-1] > 0    # swollen bottom: the sheet curls up


def test_a_bath_that_starts_later_is_the_same_run_shifted(one_sided):
    """Bath from t = 0.1 s: nothing is taken up before; afterwards the run is the
    one from t = 0 shifted by 0.1 s (measured: fields within 3e-13, uptake within 1e-14
    of the final; tolerance 1e-9). The output at the start itself is the state just
    before the switch (dry), where the run from t = 0 reports the held face full."""
    start = 0.1
    t = np.concatenate([[0.0, 0.05], start + T])
    late = mp.simulate(mp.Scene(PLAIN, P.DW, (mp.Bath("bottom", start=start),)), start + 0.5,
                       t_eval=t, mesh=UNIFORM, solver=TIGHT)
    np.testing.assert_array_equal(late.absorbed_volume[:3], 0.0)
    np.testing.assert_array_equal(late.pore_saturation[:3], 0.0)
    np.testing.assert_allclose(late.pore_saturation[3:], one_sided.pore_saturation[1:],
                               rtol=0, atol=1e-9)
    np.testing.assert_allclose(late.absorbed_volume[3:], one_sided.absorbed_volume[1:],
                               rtol=0, atol=1e-9 * one_sided.absorbed_volume[-1])


def test_a_bath_and_a_dose_on_the_other_face_add_up():
    """A bath on the bottom and the curl test's dose on the top: until the two fronts
    meet (not before 0.1 s) each face takes up what it takes alone — the dose is
    absorbed at the curl test's time (measured 7e-10 relative; tolerance 1e-6) and the
    uptake is the sum of the two runs' (measured within 1e-7 of the total; tolerance
    1e-6)."""
    t = np.concatenate([[0.0], np.geomspace(1e-5, 0.1, 200)])
    run = {}
    for name, conditions in (("both", (mp.Bath("bottom"), mp.Dose("top", 8.7e-6))),
                             ("bath", (mp.Bath("bottom"),)), ("dose", (mp.Dose("top", 8.7e-6),))):
        run[name] = mp.simulate(mp.Scene(PLAIN, P.ML4, conditions), 0.1, t_eval=t,
                                mesh=mp.Mesh(40), solver=TIGHT)
    both = run["both"]
    assert both.events["dose_absorbed_top"] == pytest.approx(
        run["dose"].events["dose_absorbed_top"], rel=1e-6)
    np.testing.assert_allclose(both.absorbed_volume,
                               run["bath"].absorbed_volume + run["dose"].absorbed_volume,
                               rtol=0, atol=1e-6 * both.absorbed_volume[-1])
    assert np.abs(both.mass_balance_error).max() <= MASS_BALANCE * both.absorbed_volume[-1]
