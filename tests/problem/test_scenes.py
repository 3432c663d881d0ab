"""Scenes from face conditions: the curl test's dose event, composed doses, duplex printing."""

import warnings

import numpy as np
import pytest
from tolerances import MASS_BALANCE

import mol_paper as mp
from mol_paper import presets as P

PLAIN = mp.Sheet(P.MONDI_CF)
MESH = mp.Mesh(40)
DOSE = 8.7e-6


@pytest.fixture(scope="module")
def curl():
    return mp.simulate(mp.CurlTest(PLAIN, P.ML4), 1.0, mesh=MESH)


def test_curl_test_is_solved_on_the_whole_thickness(curl):
    assert not mp.CurlTest(PLAIN, P.ML4).is_symmetric
    assert curl.stats["n_nodes"] == MESH.n_nodes
    assert curl.z[0] == 0.0 and curl.z[-1] == pytest.approx(PLAIN.thickness)


def test_dose_event_is_located_to_solver_tolerance(curl):
    """An output placed at the event time (same steps: outputs are interpolated)
    holds exactly the dose; afterwards the sheet holds the dose for good."""
    t_ev = curl.events["dose_absorbed"]
    assert 0.0 < t_ev < 1.0
    t = np.sort(np.append(curl.t, t_ev))
    again = mp.simulate(mp.CurlTest(PLAIN, P.ML4), 1.0, mesh=MESH, t_eval=t)
    assert again.events["dose_absorbed"] == t_ev
    k = int(np.searchsorted(t, t_ev))
    # IDA's root finder stops within 100 ε (|t| + |h|) of the sign change of the outstanding
    # dose, ≤ ~1e-13 of the dose at the absorption rate there (measured 2e-16: 1.7e-21 m³/m²)
    assert abs(again.absorbed_volume[k] - DOSE) <= 1e-12 * DOSE
    after = again.t > t_ev
    np.testing.assert_allclose(again.absorbed_volume[after], DOSE, rtol=1e-12)
    np.testing.assert_allclose(again.liquid_volume[after], DOSE, rtol=1e-9)
    before = again.t < t_ev
    assert np.all(again.absorbed_volume[before] < DOSE)
    assert np.all(np.diff(again.absorbed_volume) >= -1e-12 * DOSE)


def test_liquid_redistributes_after_the_switch(curl):
    """After the dose is absorbed the top face is no-flow: the wetted top layer
    drains into the sheet (its pore saturation falls) while the fibers keep filling."""
    t_ev = curl.events["dose_absorbed"]
    k0 = int(np.searchsorted(curl.t, t_ev))
    top = curl.pore_saturation[:, -1]
    assert top[k0 - 1] > 0.99 and top[-1] < 0.5
    fs = curl.mean_fiber_saturation()
    assert np.all(np.diff(fs[k0:]) >= -1e-9)
    assert np.abs(curl.mass_balance_error).max() <= MASS_BALANCE * DOSE


def test_doses_on_a_face_still_absorbing_add_up():
    """Two doses on the top, the second put while the first is still being absorbed:
    the face never dries, so it is the same as one dose of the sum at t = 0."""
    tight = mp.IDA(rtol=1e-7, atol=1e-9)
    one = mp.simulate(mp.CurlTest(PLAIN, P.ML4), 0.1, mesh=MESH, solver=tight)
    t_one = one.events["dose_absorbed"]
    two = mp.simulate(mp.Scene(PLAIN, P.ML4, (mp.Dose("top", 4e-6),
                                               mp.Dose("top", DOSE - 4e-6, start=0.2 * t_one))),
                      0.1, mesh=MESH, solver=tight)
    assert two.events["dose_absorbed_top"] == two.events["dose_absorbed_top_2"]
    assert two.events["dose_absorbed_top"] == pytest.approx(t_one, rel=1e-5)
    assert two.absorbed_volume[-1] == pytest.approx(DOSE, rel=1e-10)


def test_a_later_dose_on_a_dry_face_restarts_absorption():
    """A second dose after the first is absorbed: the face is wetted again."""
    scene = mp.Scene(PLAIN, P.ML4, (mp.Dose("top", 4e-6), mp.Dose("top", 4e-6, start=0.05)))
    sol = mp.simulate(scene, 0.5, mesh=MESH)
    t1, t2 = sol.events["dose_absorbed_top"], sol.events["dose_absorbed_top_2"]
    assert t1 < 0.05 < t2
    plateau = (sol.t > t1) & (sol.t < 0.05)
    np.testing.assert_allclose(sol.absorbed_volume[plateau], 4e-6, rtol=1e-12)
    assert sol.absorbed_volume[-1] == pytest.approx(8e-6, rel=1e-10)
    assert np.abs(sol.mass_balance_error).max() <= MASS_BALANCE * 8e-6


def test_duplex_printing_conserves_both_doses():
    scene = mp.Scene(PLAIN, P.ML4, (mp.Dose("top", DOSE), mp.Dose("bottom", DOSE, start=1.0)))
    assert not scene.is_symmetric
    sol = mp.simulate(scene, 2.0, mesh=MESH)
    assert sol.events["dose_absorbed_top"] < 1.0 < sol.events["dose_absorbed_bottom"]
    mid = (sol.t > sol.events["dose_absorbed_top"]) & (sol.t < 1.0)
    np.testing.assert_allclose(sol.absorbed_volume[mid], DOSE, rtol=1e-12)
    assert sol.absorbed_volume[-1] == pytest.approx(2 * DOSE, rel=1e-12)
    assert np.abs(sol.mass_balance_error).max() <= MASS_BALANCE * 2 * DOSE
    # before the second dose the bottom face is still dry
    k = int(np.searchsorted(sol.t, 1.0))
    assert sol.pore_saturation[k - 1, 0] < sol.pore_saturation[k - 1, -1]


def test_bottom_dose_is_the_mirror_image_of_a_top_dose():
    tight = mp.IDA(rtol=1e-7, atol=1e-9)
    top = mp.simulate(mp.CurlTest(PLAIN, P.ML4), 0.2, mesh=MESH, solver=tight)
    bottom = mp.simulate(mp.CurlTest(PLAIN, P.ML4, face="bottom"), 0.2, mesh=MESH, solver=tight)
    assert bottom.events["dose_absorbed"] == pytest.approx(top.events["dose_absorbed"], rel=1e-5)
    np.testing.assert_allclose(bottom.mean_fiber_saturation(), top.mean_fiber_saturation(),
                               atol=1e-5)
    late = top.t > 0.05
    np.testing.assert_allclose(bottom.pore_saturation[late][:, ::-1],
                               top.pore_saturation[late], atol=1e-4)
    # a wetted top curls down (κ < 0), a wetted bottom up, by the same amount
    assert top.curvature[-1] < 0 < bottom.curvature[-1]
    np.testing.assert_allclose(bottom.curvature, -top.curvature, atol=1e-3 * np.abs(
        top.curvature).max())
    np.testing.assert_allclose(bottom.strain, top.strain, atol=1e-6)


def _curl_orders(nodes):
    """Curvature, strain and the dose time at 1 s on three meshes, each twice the last: the
    observed orders log2(|q1 − q2| / |q2 − q3|) from successive differences."""
    t = np.concatenate([[0.0], np.logspace(-4, 0, 41)])
    q = []
    for n in nodes:
        sol = mp.simulate(mp.CurlTest(PLAIN, P.ML4), 1.0, mesh=mp.Mesh(n), t_eval=t,
                          solver=mp.IDA(rtol=1e-7, atol=1e-9))
        q.append([sol.curvature[-1], sol.strain[-1], sol.events["dose_absorbed"]])
    q = np.array(q)
    return np.log2(np.abs(q[0] - q[1]) / np.abs(q[1] - q[2]))


def test_curl_test_converges_at_second_order_in_the_mesh():
    """Curvature and strain at 1 s from 20/40/80 nodes: order about 2 (measured 2.02, 1.95;
    80/160/320: 2.02, 2.04; 160/320/640: 1.97, 1.96)."""
    order = _curl_orders((20, 40, 80))[:2]
    assert np.all((1.6 < order) & (order < 2.6)), order


@pytest.mark.slow
def test_curl_dose_time_converges_at_second_order_in_the_mesh():
    """The dose time's order from 80/160/320 nodes, where it is asymptotic: measured 1.93
    (160/320/640: 2.03). On 20/40/80 it is pre-asymptotic (2.74, 40/80/160: 1.77; with the
    former kink_smoothing 0.1: 2.39, 1.86, 2.01, 1.99)."""
    order = _curl_orders((80, 160, 320))[2]
    assert 1.6 < order < 2.6, order


@pytest.mark.slow
def test_dose_time_mesh_series():
    """The series behind the published dose time 0.02413 s (docs/validation.md): 100 /
    200 / 400 nodes at rtol 1e-7 give 0.024117 / 0.024125 / 0.024128 s (each within
    1e-6 s, the published digits and 10× the rtol-1e-7 time error), the differences
    fall at order ≥ 1.5 and the Richardson limit rounds to 0.02413 s."""
    t = [mp.simulate(mp.CurlTest(PLAIN, P.ML4), 0.05, mesh=mp.Mesh(n),
                     solver=mp.IDA(rtol=1e-7, atol=1e-9)).events["dose_absorbed"]
         for n in (100, 200, 400)]
    np.testing.assert_allclose(t, [0.024117, 0.024125, 0.024128], atol=1e-6)
    order = np.log2((t[1] - t[0]) / (t[2] - t[1]))
    assert order >= 1.5, (t, order)
    limit = t[2] + (t[2] - t[1]) / (2 ** order - 1)
    assert round(limit, 5) == 0.02413, limit


def test_symmetric_doses_use_the_half_domain():
    both = (mp.Dose("top", DOSE), mp.Dose("bottom", DOSE))
    half = mp.simulate(mp.Scene(PLAIN, P.ML4, both), 0.2, mesh=mp.Mesh(20, grading=0.0))
    whole = mp.simulate(mp.Scene(PLAIN, P.ML4, both, exploit_symmetry=False), 0.2,
                        mesh=mp.Mesh(39, grading=0.0))
    assert half.stats["mesh_nodes"] == half.stats["n_nodes"] == 20
    assert half.stats["solved_domain"] == "half" and whole.stats["solved_domain"] == "whole"
    assert half.stats["output_points"] == whole.stats["output_points"] == len(half.z) == 39
    assert whole.stats["mesh_nodes"] == 39
    assert half.events["dose_absorbed_top"] == half.events["dose_absorbed_bottom"]
    assert half.events["dose_absorbed_top"] == pytest.approx(
        whole.events["dose_absorbed_top"], rel=1e-3)
    assert half.absorbed_volume[-1] == pytest.approx(2 * DOSE, rel=1e-12)


def test_dose_beyond_the_sheet_capacity_stays_on_the_surface():
    """The excess stays on the face, and simulate says so (DoseOverflowWarning, naming
    the dose, the capacity and what happens), rather than accepting it without a word."""
    capacity = P.MONDI_CF.thickness * P.MONDI_CF.liquid_capacity
    with pytest.warns(mp.DoseOverflowWarning) as record:
        sol = mp.simulate(mp.CurlTest(PLAIN, P.DW, dose=3 * capacity), 5.0, mesh=MESH)
    (w,) = record
    text = str(w.message)
    assert f"dose 'dose_absorbed' = {3 * capacity:.3g} m³/m²" in text
    assert f"can take up from its initial state, {capacity:.3g} m³/m²" in text
    assert f"the rest, {2 * capacity:.3g} m³/m², stays on the top face" in text
    assert "its absorption is not reported" in text
    assert "dose_absorbed" not in sol.events
    assert sol.absorbed_volume[-1] < 3 * capacity
    # full, and a little more: the saturated zone's pseudo-compressible storage (measured
    # 0.083 % at 40 and at 200 nodes, DW and ML4; docs/decisions.md says 0.08 %)
    assert 0.0 < sol.absorbed_volume[-1] / capacity - 1.0 < 1e-3
    assert np.abs(sol.mass_balance_error).max() <= MASS_BALANCE * sol.absorbed_volume[-1]


def test_uptake_capacity_counts_pores_and_fibers_left_by_the_initial_state():
    """Σ H (φ_p (1 − S_p0) + φ_f (1 − φ_p)(1 − S_f0)) over the layers (eq. 2.1–2.3)."""
    cf, c = P.MONDI_CF, P.COATING
    assert mp.CurlTest(PLAIN, P.ML4).uptake_capacity == pytest.approx(
        cf.thickness * (cf.porosity + cf.fiber_capacity * (1 - cf.porosity)), rel=1e-14)
    both = mp.Sheet(cf, c, "both")
    wet = mp.InitialState(pore_saturation={"paper": 0.2, "coating": 0.5},
                          fiber_saturation=0.6)
    expected = (cf.thickness * (0.8 * cf.porosity + 0.4 * cf.fiber_capacity * (1 - cf.porosity))
                + 2 * c.thickness * 0.5 * c.porosity)
    assert mp.Immersion(both, P.DW, initial=wet).uptake_capacity == pytest.approx(
        expected, rel=1e-14)


def test_doses_within_the_capacity_do_not_warn():
    """A dose equal to the capacity (its sum here computed another way) is absorbed
    without a warning; doses that add up to more warn, naming each."""
    capacity = P.MONDI_CF.thickness * P.MONDI_CF.liquid_capacity
    assert mp.CurlTest(PLAIN, P.ML4, dose=capacity).dose_overflow() == ""
    assert mp.CurlTest(PLAIN, P.ML4, dose=0.999 * capacity).dose_overflow() == ""
    wet = mp.InitialState(fiber_saturation=1.0)   # the fibers' share is taken already
    assert "more than the sheet can take up" in mp.CurlTest(
        PLAIN, P.ML4, dose=0.999 * capacity, initial=wet).dose_overflow()
    duplex = mp.Scene(PLAIN, P.ML4, (mp.Dose("top", 0.6 * capacity),
                                     mp.Dose("bottom", 0.6 * capacity, start=1.0)))
    text = duplex.dose_overflow()
    assert "doses 'dose_absorbed_top', 'dose_absorbed_bottom' add up to" in text
    assert f"the rest, {0.2 * capacity:.3g} m³/m², stays on the faces" in text
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # no warning for the thesis' dose
        mp.simulate(mp.CurlTest(PLAIN, P.ML4), 0.01, mesh=MESH)


def test_dose_the_mesh_cannot_resolve_is_refused():
    with pytest.raises(ValueError, match="refine the mesh"):
        mp.simulate(mp.CurlTest(PLAIN, P.ML4, dose=1e-12), 0.1, mesh=MESH)


@pytest.mark.parametrize("bad", [
    dict(dose=0.0), dict(dose=-1e-6), dict(dose=float("nan")), dict(face="left")])
def test_invalid_curl_test_is_refused(bad):
    with pytest.raises(ValueError):
        mp.CurlTest(PLAIN, P.ML4, **bad)


@pytest.mark.parametrize("conditions", [
    (), (mp.Dose("top", DOSE, name="x"), mp.Dose("bottom", DOSE, name="x")), ("top",)])
def test_invalid_scene_is_refused(conditions):
    with pytest.raises(ValueError):
        mp.Scene(PLAIN, P.ML4, conditions)


def test_invalid_conditions_are_refused():
    with pytest.raises(ValueError, match="start"):
        mp.Dose("top", DOSE, start=-1.0)
    with pytest.raises(ValueError, match="face"):
        mp.Bath("side")


def test_progress_shows_time_reached_and_steps(capsys):
    sol = mp.simulate(mp.CurlTest(PLAIN, P.ML4), 0.1, mesh=MESH, progress=True)
    err = capsys.readouterr().err
    assert f"{sol.stats['steps']} steps" in err and "t = 0.1 s" in err


# ---------------------------------------------------------------- booleans

@pytest.mark.parametrize("bad", ["no", "True", 1, 0, None, 1.0])
def test_boolean_fields_accept_only_bool(bad):
    makers = {"Immersion": lambda v: mp.Immersion(PLAIN, P.DW, exploit_symmetry=v),
              "Scene": lambda v: mp.Scene(PLAIN, P.DW, (mp.Bath("bottom"),),
                                          exploit_symmetry=v)}
    for owner, make in makers.items():
        with pytest.raises(ValueError, match=f"{owner}.exploit_symmetry = {bad!r} must be "
                           "True or False"):
            make(bad)
        assert make(np.bool_(False)).exploit_symmetry is False
        assert make(True).exploit_symmetry is True


# ---------------------------------------------------------------- curvature: sign and symmetry

def test_curvature_extreme_keeps_the_sign(curl):
    k = int(np.argmax(np.abs(curl.curvature)))
    q = mp.quantities.evaluate(curl, ["curvature_extreme", "curvature_abs_max",
                                      "t_curvature_max"])
    assert q["curvature_extreme"] == curl.curvature[k] < 0          # swollen top: κ < 0
    assert q["curvature_abs_max"] == -q["curvature_extreme"]
    assert q["t_curvature_max"] == curl.t[k]
    # the mirror image, at a tolerance where IDA's error is far below 1e-6: at the default
    # rtol the mirrored system's round-off takes IDA on another step sequence (750 / 782
    # steps, κ differing by 7e-6 relative, within rtol); at rtol 1e-7 by 4e-9
    tight = mp.IDA(rtol=1e-7, atol=1e-9)
    top, bottom = (mp.simulate(mp.CurlTest(PLAIN, P.ML4, face=face), 1.0, mesh=MESH,
                               solver=tight) for face in ("top", "bottom"))
    assert mp.quantities.curvature_extreme(bottom) == pytest.approx(
        -mp.quantities.curvature_extreme(top), rel=1e-6)


def test_a_mirror_symmetric_scene_has_exactly_zero_curvature():
    """Half or whole thickness solved: κ = 0 exactly, where the laminate's sums leave
    round-off (the whole-thickness run also the solver's asymmetric round-off)."""
    coated = mp.Sheet(P.MONDI_CF, P.COATING, "both")
    both = (mp.Dose("top", DOSE), mp.Dose("bottom", DOSE))
    scenes = [mp.Immersion(coated, P.DW), mp.Immersion(coated, P.DW, exploit_symmetry=False),
              mp.Scene(PLAIN, P.ML4, both, exploit_symmetry=False)]
    raw = []
    for scene in scenes:
        assert scene.is_mirror_symmetric
        sol = mp.simulate(scene, 0.05, mesh=mp.Mesh(20))
        assert np.all(sol.curvature == 0.0)
        assert mp.quantities.curvature_extreme(sol) == 0.0
        assert np.isnan(mp.quantities.t_curvature_max(sol))
        raw.append(np.abs(mp.sheet_response(scene.sheet, sol.z, sol.layer,
                                            sol.fiber_saturation)[1]).max())
    assert 0 < max(raw) < 1e-6   # what was reported as data before
    assert not mp.CurlTest(PLAIN, P.ML4).is_mirror_symmetric
    assert not mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "top"), P.DW).is_mirror_symmetric


# ---------------------------------------------------------------- node counts

def test_node_counts_mean_the_mesh_and_output_points_are_separate(curl):
    assert curl.stats["mesh_nodes"] == curl.stats["n_nodes"] == MESH.n_nodes == len(curl.z)
    assert curl.stats["output_points"] == 40 and curl.stats["solved_domain"] == "whole"
    imm = mp.simulate(mp.Immersion(PLAIN, P.DW), 0.01, mesh=mp.Mesh(60))
    assert imm.stats["mesh_nodes"] == imm.stats["n_nodes"] == 60
    assert imm.stats["output_points"] == len(imm.z) == 119
    coated = mp.simulate(mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW), 0.01,
                         mesh=mp.Mesh(60))
    # the interface appears twice on each side of the mirror
    assert coated.stats["mesh_nodes"] == 60 and coated.stats["output_points"] == 2 * 61 - 1
