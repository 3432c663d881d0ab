"""IDA's error weights: a system's per-unknown ``atol_scale``, and that the defaults keep
every quantity of interest of the paper scenes within 0.1 % of a tight reference."""

import numpy as np
import pytest
from scipy import sparse

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis import quantities as q
from mol_paper.integrate import IDA, DAESystem


class _TwoDecays(DAESystem):
    """y_i' = −k_i y_i from y_i(0) = 1e-4: atol-dominated (|y| ≲ atol/rtol)."""

    algebraic = np.array([], int)
    lband = uband = 1
    k = np.array([1.0, 30.0])

    def __init__(self, atol_scale=None):
        self.atol_scale = atol_scale

    def residual(self, t, y, yp, res):
        res[:] = yp + self.k * y


def _run(system, atol):
    y0 = np.full(2, 1e-4)
    return IDA(rtol=1e-4, atol=atol, jacobian="difference").run(
        system, 0.0, y0, -_TwoDecays.k * y0, np.linspace(0.0, 3.0, 7))


def test_atol_scale_multiplies_atol_per_unknown():
    plain, coarse = _run(_TwoDecays(), 1e-9), _run(_TwoDecays(np.array([10.0, 10.0])), 1e-9)
    same = _run(_TwoDecays(), 1e-8)
    # scaling every unknown by 10 is atol × 10: the same steps and states
    assert coarse.stats.steps == same.stats.steps < plain.stats.steps
    np.testing.assert_array_equal(coarse.y, same.y)
    # one unknown scaled: between the two
    one = _run(_TwoDecays(np.array([1.0, 10.0])), 1e-9)
    assert same.stats.steps <= one.stats.steps <= plain.stats.steps
    assert one.stats.steps != plain.stats.steps


class _TwoDeficitsOnOneUnknown(_TwoDecays):
    """The decays with two deficits on unknown 0 (``y_0`` and ``y_0 − 1``, as a fiber
    unknown has its pore deficit and its distance to full) and one on unknown 1."""

    deficits = (np.array([0, 0, 1]), np.array([0.0, 1.0, 0.0]), np.array([], int),
                np.array([], int), np.array([]))
    pattern = sparse.identity(2, format="csr")


def test_two_deficits_on_one_unknown_each_get_their_own_place():
    """IDA places every deficit after its node's last unknown; two on the same one
    (a fiber's pore deficit and its distance to full) get consecutive places, and the
    run is the plain one within its tolerances (rtol 1e-10, atol 1e-14; unplaced, one
    deficit row was never written and IDA refused its input)."""
    y0 = np.full(2, 1e-4)
    t = np.linspace(0.0, 3.0, 7)
    ida = IDA(rtol=1e-10, atol=1e-14, jacobian="difference")
    plain = ida.run(_TwoDecays(), 0.0, y0, -_TwoDecays.k * y0, t)
    both = ida.run(_TwoDeficitsOnOneUnknown(), 0.0, y0, -_TwoDecays.k * y0, t)
    exact = y0 * np.exp(-np.outer(t, _TwoDecays.k))
    np.testing.assert_allclose(both.y, exact, rtol=1e-7, atol=1e-13)
    np.testing.assert_allclose(both.y, plain.y, rtol=1e-7, atol=1e-13)


SCENES = {
    "plain immersion": mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW),
    "coated immersion": mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW),
    "plain curl test": mp.CurlTest(mp.Sheet(P.MONDI_CF), P.ML4, 8.7e-6),
}


def _quantities(sol, name):
    t = np.asarray(sol.t)
    at = [int(np.argmin(abs(t - tt))) for tt in (0.1, 1.0, 10.0)]
    sf = sol.mean_fiber_saturation()
    out = {f"S_f({t[k]:.2g} s)": sf[k] for k in at}
    out.update(t_fiber_50=q.t_fiber_50(sol), t_fiber_95=q.t_fiber_95(sol))
    if "coated" in name:
        out["t_penetration"] = q.penetration_time(sol)
    if "curl" in name:
        out.update({f"curvature({t[k]:.2g} s)": sol.curvature[k] for k in at})
        out["t_dose_absorbed"] = q.t_dose_absorbed(sol)
    else:
        out.update({f"strain({t[k]:.2g} s)": sol.strain[k] for k in at})
    return out, sf


@pytest.mark.slow
@pytest.mark.parametrize("name", list(SCENES))
def test_default_tolerances_keep_every_quantity_within_0_1_percent_of_a_tight_reference(
        name):
    """200 nodes, to 10 s, dense outputs (interpolated times are then the solver's):
    the defaults within 0.1 % of IDA(rtol=1e-8, atol=1e-11) in every quantity, and the
    mean fiber saturation within 1e-4 at every output (measured with the defaults:
    worst quantity 0.0086 % plain, 0.0018 % coated, 0.0015 % curl; mean S_f 4.2e-5,
    3.1e-5, 7.4e-6; without the fibers' distance to full in IDA's error test 5.1e-5,
    1.05e-4, 8.6e-6)."""
    scene = SCENES[name]
    t = np.concatenate([[0.0], np.logspace(-5, 1, 1201)])
    ref, ref_sf = _quantities(mp.simulate(scene, 10.0, t_eval=t,
                                          solver=mp.IDA(rtol=1e-8, atol=1e-11)), name)
    val, sf = _quantities(mp.simulate(scene, 10.0, t_eval=t), name)
    for key, r in ref.items():
        if np.isnan(r):      # never reached (the curl test's fibers stay below 95 %)
            assert np.isnan(val[key]), key
        else:
            assert val[key] == pytest.approx(r, rel=1e-3), key
    assert np.abs(sf - ref_sf).max() < 1e-4
