"""Scene features each against an equivalent scene: a bath on one face, a bath that
starts later, a bath together with a dose, and the mirror image of a scene (a coating, a
bath or a dose on the other face)."""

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


# ---------------------------------------------------------------- mirror images

TOP = mp.Sheet(P.MONDI_CF, P.COATING, "top")
BOTTOM = mp.Sheet(P.MONDI_CF, P.COATING, "bottom")
MESH = mp.Mesh(60)
# (a scene, its mirror image about the mid-plane, the simulated time [s])
MIRRORS = {
    "coated immersion": (mp.Immersion(TOP, P.DW), mp.Immersion(BOTTOM, P.DW), 1.0),
    "curl test through the coating": (mp.CurlTest(TOP, P.ML4, face="top"),
                                      mp.CurlTest(BOTTOM, P.ML4, face="bottom"), 3.0),
    "curl test on the uncoated face": (mp.CurlTest(TOP, P.ML4, face="bottom"),
                                       mp.CurlTest(BOTTOM, P.ML4, face="top"), 0.2),
    "bath on the coated face": (mp.Scene(TOP, P.DW, (mp.Bath("top"),)),
                                mp.Scene(BOTTOM, P.DW, (mp.Bath("bottom"),)), 1.0),
    "plain sheet, bath on one face": (mp.Scene(PLAIN, P.DW, (mp.Bath("bottom"),)),
                                      mp.Scene(PLAIN, P.DW, (mp.Bath("top"),)), 0.5),
}


def _mirror_differences(a, b) -> dict:
    """How far ``b`` is from the mirror image of ``a`` (z → L − z): the largest
    difference of the saturation fields and of the paper's mean fiber saturation [-],
    of the uptake relative to the final, of κ + κ_mirror relative to max |κ| and of
    the strain relative to its largest, and of the events relative to their time."""
    h = a.scene.sheet.thickness
    np.testing.assert_array_equal(b.layer[::-1], a.layer)
    np.testing.assert_allclose(h - b.z[::-1], a.z, rtol=0, atol=1e-15 * h)
    assert set(a.events) == set(b.events)
    both = (a.fiber_saturation, b.fiber_saturation[:, ::-1])
    assert np.array_equal(*(np.isnan(f) for f in both))
    kappa = np.abs(a.curvature).max()
    return {"S_p": np.abs(a.pore_saturation - b.pore_saturation[:, ::-1]).max(),
            "S_f": np.nanmax(np.abs(both[0] - both[1])),
            "mean S_f": np.abs(a.mean_fiber_saturation() - b.mean_fiber_saturation()).max(),
            "uptake": (np.abs(a.absorbed_volume - b.absorbed_volume).max()
                       / a.absorbed_volume[-1]),
            "curvature": np.abs(a.curvature + b.curvature).max() / kappa if kappa else 0.0,
            "strain": np.abs(a.strain - b.strain).max() / np.abs(a.strain).max(),
            "events": max([abs(a.events[k] - b.events[k]) / a.events[k] for k in a.events],
                          default=0.0)}


@pytest.mark.parametrize("name", list(MIRRORS))
def test_the_mirror_image_of_a_scene_is_its_run_mirrored(name):
    """The coating on the bottom face (or the bath, or the dose) is the mirror image of
    the scene with it on the top: the mirrored run gives the mirrored fields
    (S(z) → S(L − z)), the same uptake, fiber uptake, strain and event times, and the
    opposite curvature. The discrete equations are each other's mirror image to round-off
    (``tests/transport/test_jacobian.py::test_the_bottom_coated_residual_is_the_mirror_of_
    the_top_coated``), but the unknowns are numbered from the bottom face, so the two
    runs round differently, and IDA's adaptive steps then differ (2275 vs 2315 steps in
    the default coated immersion to 1 s): the runs agree to IDA's tolerance, not to
    round-off. Each run's global error in S_p at rtol = 1e-8 was measured ≤ 7.3e-8
    (against rtol = 1e-11, coated immersion and the two baths), so the two may differ by
    twice that: every difference must be ≤ 20 rtol = 2e-7 (measured, all five scenes:
    S_p ≤ 7.4e-8, S_f ≤ 4.6e-8, mean S_f ≤ 1.1e-8, uptake ≤ 3.1e-9, κ ≤ 6.3e-8, strain
    ≤ 1.5e-8, dose absorbed ≤ 6.5e-10), and the largest must fall at least 10× from
    rtol = 1e-6 (measured 21–170×): a mirror asymmetry of the discretisation would not
    fall with rtol."""
    scene, mirrored, t_end = MIRRORS[name]
    t = np.concatenate([[0.0], np.geomspace(1e-5, t_end, 60)])
    diffs = {}
    for rtol in (1e-6, 1e-8):
        solver = mp.IDA(rtol=rtol, atol=1e-2 * rtol)
        a, b = (mp.simulate(s, t_end, t_eval=t, mesh=MESH, solver=solver)
                for s in (scene, mirrored))
        diffs[rtol] = _mirror_differences(a, b)
    if name.startswith("curl"):
        assert a.events["dose_absorbed"] < t_end   # the dose is absorbed within the run
    if scene.sheet.coated_sides == "top":
        assert np.sign(a.curvature[-1]) == -np.sign(b.curvature[-1]) != 0
    fine, coarse = diffs[1e-8], diffs[1e-6]
    assert max(fine.values()) <= 20 * 1e-8, fine
    assert max(fine.values()) <= 0.1 * max(coarse.values()), (fine, coarse)


@pytest.mark.parametrize("name", ["coated immersion", "curl test on the uncoated face",
                                  "plain sheet, bath on one face"])
def test_backward_euler_mirrors_to_round_off(name):
    """Backward Euler's fixed steps are the same in a scene and its mirror image, and its
    Newton iterates are each other's mirror to round-off: the runs agree to round-off,
    the dose's absorption time included (measured, to 0.1 s on 40 nodes: fields
    ≤ 2.6e-15, the rest ≤ 1e-15, the absorption time identical; tolerance 1e-12)."""
    scene, mirrored, t_end = MIRRORS[name]
    t_end = min(t_end, 0.1)
    solver = mp.BackwardEuler(dt=1e-3)
    t = np.linspace(0.0, t_end, 26)
    a, b = (mp.simulate(s, t_end, t_eval=t, mesh=mp.Mesh(40), solver=solver)
            for s in (scene, mirrored))
    diffs = _mirror_differences(a, b)
    assert a.stats["steps"] == b.stats["steps"]
    if name.startswith("curl"):
        assert a.events["dose_absorbed"] < t_end
    assert max(diffs.values()) <= 1e-12, diffs


# ------------------------------------------- one layer against several of the same medium

NO_FIBERS = dataclasses.replace(P.MONDI_CF, fiber_diffusivity=0.0)


def _layers_of(fractions):
    """The pores of MondiCF (no fibers: two fibrous layers cannot share a node) as
    ``coating | paper | coating`` of one medium, the layers ``fractions`` of its
    thickness."""
    h = NO_FIBERS.thickness
    lower, middle, upper = (dataclasses.replace(NO_FIBERS, thickness=f * h) if f else None
                            for f in fractions)
    if lower is None:
        return mp.Sheet(middle, upper, "top")
    assert lower == upper
    return mp.Sheet(middle, lower, "both")


@pytest.mark.parametrize("fractions, conditions", [
    ((0.0, 0.5, 0.5), (mp.Bath("bottom"),)),
    ((0.0, 0.5, 0.5), (mp.Dose("top", 8.7e-6),)),
    ((0.2, 0.6, 0.2), (mp.Dose("top", 8.7e-6),)),
    ((0.2, 0.6, 0.2), (mp.Bath("bottom"), mp.Bath("top"))),   # the mirrored half
], ids=["two layers, bath", "two layers, dose", "three layers, dose",
        "three layers, immersion"])
def test_one_layer_is_the_stack_of_its_parts(fractions, conditions):
    """A single layer (every node's u from its one law) and the same medium cut into two
    or three layers (interface nodes solved by the safeguarded Newton iteration on their
    pore content, each element with its layer's Kirchhoff potential) are the same
    physics: on
    coinciding uniform nodes (placed to 1.5e-16 of the thickness) backward Euler's
    fixed steps give the same run to round-off (measured: S_p ≤ 3.3e-14, p_c ≤ 1.3e-13
    of its largest, uptake and dose time ≤ 4e-15; tolerance 1e-11), IDA's at
    rtol = 1e-8 to its tolerance (the stacks have more unknowns, so IDA steps
    differently; measured S_p ≤ 1.6e-8, p_c ≤ 9.2e-8, uptake ≤ 4.7e-10; tolerance
    20 rtol, as for the mirror images)."""
    mesh = mp.Mesh(41, grading=0.0)
    t = np.linspace(0.0, 0.05, 21)
    stack = _layers_of(fractions)
    assert len(stack.layers) == len([f for f in fractions if f])
    for solver, tol in ((mp.BackwardEuler(dt=1e-3), 1e-11),
                        (mp.IDA(rtol=1e-8, atol=1e-10), 2e-7)):
        one, split = (mp.simulate(mp.Scene(sheet, P.ML4, conditions), 0.05, t_eval=t,
                                  mesh=mesh, solver=solver)
                      for sheet in (mp.Sheet(NO_FIBERS), stack))
        assert one.stats["solved_domain"] == split.stats["solved_domain"]
        node = np.concatenate([[True], np.diff(split.z) != 0])   # an interface: once
        h = NO_FIBERS.thickness
        np.testing.assert_allclose(split.z[node], one.z, rtol=0, atol=1e-15 * h)
        np.testing.assert_allclose(split.pore_saturation[:, node], one.pore_saturation,
                                   rtol=0, atol=tol)
        scale = np.abs(one.capillary_pressure).max()
        np.testing.assert_allclose(split.capillary_pressure[:, node],
                                   one.capillary_pressure, rtol=0, atol=tol * scale)
        np.testing.assert_allclose(split.absorbed_volume, one.absorbed_volume, rtol=0,
                                   atol=tol * one.absorbed_volume[-1])
        assert set(split.events) == set(one.events)
        for name, t_event in one.events.items():
            assert split.events[name] == pytest.approx(t_event, rel=tol)


def test_a_dose_on_a_face_already_in_a_bath_is_refused():
    """A bathed face is held at p_c = 0: a dose put there at or after the bath's start
    would never be absorbed (and never reported), so the scene is refused; a dose on the
    other face, or before the bath starts, is a valid scene."""
    sheet = mp.Sheet(P.MONDI_CF)
    for bath_start, dose_start in ((0.0, 0.0), (0.0, 1.0), (1.0, 1.0)):
        with pytest.raises(ValueError, match="never be absorbed"):
            mp.Scene(sheet, P.DW, (mp.Bath("top", start=bath_start),
                                   mp.Dose("top", 8.7e-6, start=dose_start)))
    mp.Scene(sheet, P.DW, (mp.Bath("top", start=1.0), mp.Dose("top", 8.7e-6)))
    mp.Scene(sheet, P.DW, (mp.Bath("bottom"), mp.Dose("top", 8.7e-6)))
