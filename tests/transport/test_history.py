"""The residual and the Jacobian are functions of their arguments only: the same
(y, ẏ, held faces, permeability floor) gives the same values bit for bit whatever the
evaluator computed before, and so a run's Newton iterations do not depend on what ran
before it.

The states put many nodes inside the rounding of S_p at full saturation, where u is
found by a Newton iteration from θ, and the interface node of a coated sheet into its
saturated zone, where a content known to round-off leaves u known to ~1e-13 only:
there a solve that started from the last call's solution ended elsewhere than one from
a fresh start (measured: residuals 1e-10–3e-9 apart along a plain, coated and curl run,
saturated rows)."""

from __future__ import annotations

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.transport.dae import Discretisation
from mol_paper.transport.initial import initial_unknowns
from mol_paper.transport.options import TransportOptions
from mol_paper.transport.phase import Phase
from mol_paper.transport.stack import LayerStack

SCENES = {
    "plain immersion": mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "none"), P.DW),
    "coated immersion": mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW),
    "curl test, coated on top": mp.CurlTest(mp.Sheet(P.MONDI_CF, P.COATING, "top"), P.ML4),
}


def _disc(scene, nodes=40):
    stack = LayerStack.of(scene)
    faces = ("bottom",) if stack.mirrored else ("bottom", "top")
    wettable = tuple(f for f in faces if f in scene.wetted_faces)
    return Discretisation(stack, mp.Mesh(nodes), scene.liquid.viscosity, TransportOptions(),
                          wettable_faces=wettable, body_force=scene.body_force,
                          domain=scene.domain)


def _state(disc, seed, saturated):
    """A state with the faces held: with ``saturated``, every node inside the rounding
    of its saturation or beyond it (u from 1 − w to u at p_c = 0, at random), else a
    front halfway through, wet behind it, with fibers part full."""
    rng = np.random.default_rng(seed)
    lay = disc.layout
    wet = disc.layout.faces
    u_wet = disc.owner_u_wet()
    x = np.zeros(disc.n_unknowns)
    if saturated:
        w = max(layer.retention.rounding for layer in disc.stack.layers)
        u = (1.0 - w) + (u_wet - (1.0 - w)) * rng.random(disc.n_nodes) ** 3
        x[lay.fiber] = 0.5 + 0.5 * rng.random(len(lay.fiber))
    else:
        frac = (np.arange(disc.n_nodes) / (disc.n_nodes - 1))
        u = u_wet * np.clip(1.2 - 2.0 * np.minimum(frac, 1.0 - frac), 1e-3, 0.98)
        x[lay.fiber] = 0.3 * rng.random(len(lay.fiber))
    x[lay.content] = u
    for ia in lay.absorbed.values():
        x[ia] = 0.2 * rng.random()
    y = disc.newton.to_state(x, (), "u")
    return disc.switch_faces(y, (), wet), wet


def _residual(disc, y, yp, wet):
    res = np.empty(disc.n_unknowns)
    disc.residual(0.0, y, yp, res, wet)
    return res


def _jacobian(disc, y, wet, cj=3e3):
    return disc.jacobian_entries(y, cj, wet)[2].copy()


@pytest.mark.parametrize("case", SCENES)
def test_residual_and_jacobian_do_not_depend_on_earlier_evaluations(case):
    """F at state A, then at unrelated states B (another saturated state, a front, a
    dry sheet; with and without the continuation's permeability floor), then at A
    again: the same bits; a fresh evaluator asked B first, then A, agrees too. The
    Jacobian's values at A likewise."""
    disc = _disc(SCENES[case])
    rng = np.random.default_rng(7)
    yp = rng.normal(size=disc.n_unknowns)
    (ya, wet), (yb, _), (yc, _) = (_state(disc, s, sat) for s, sat in
                                   ((1, True), (2, True), (3, False)))
    dry = disc.switch_faces(initial_unknowns(disc, SCENES[case].initial), (), wet)
    fa, ja = _residual(disc, ya, yp, wet), _jacobian(disc, ya, wet)
    assert np.any(ya != yb)
    for others in ((yb,), (yc,), (dry, yb), (yc, dry)):
        for y in others:
            _residual(disc, y, yp, wet)
            _jacobian(disc, y, wet)
        np.testing.assert_array_equal(_residual(disc, ya, yp, wet), fa)
        for y in others:
            _residual(disc, y, yp, wet)
        np.testing.assert_array_equal(_jacobian(disc, ya, wet), ja)
    # the continuation's floor switched on and off again in between
    disc.fields.set_permeability_floor(1e-3)
    _residual(disc, yb, yp, wet)
    disc.fields.set_permeability_floor(0.0)
    np.testing.assert_array_equal(_residual(disc, ya, yp, wet), fa)
    fresh = _disc(SCENES[case])
    _residual(fresh, yb, yp, wet)
    _jacobian(fresh, yc, wet)
    np.testing.assert_array_equal(_residual(fresh, ya, yp, wet), fa)
    np.testing.assert_array_equal(_jacobian(fresh, ya, wet), ja)


def _run(disc, solver, y, t_end):
    """``solver`` on ``disc`` from state ``y`` (its faces held) to ``t_end`` [s]:
    (steps, Newton iterations, residual evaluations), final state."""
    wet = disc.layout.faces
    yp = disc.consistent_derivative(0.0, y, wet)
    seg = solver.run(Phase(disc, wet), 0.0, y, yp, np.array([t_end]), t_end)
    st = seg.stats
    return (st.steps, st.newton_iterations, st.residual_evaluations), seg.y_end


@pytest.mark.parametrize("solver", [mp.IDA(), mp.BackwardEuler(dt=0.02)],
                         ids=["IDA", "backward Euler"])
@pytest.mark.parametrize("case", ["plain immersion", "coated immersion"])
def test_a_run_does_not_depend_on_what_the_evaluator_did_before(case, solver):
    """A run from a saturated state (u inside the rounding and beyond, the coated
    sheet's interface node in its saturated zone) gives the same steps, Newton
    iterations, residual evaluations and final state bit for bit on a fresh
    discretisation and on one that ran another case first (the same sheet from dry)
    and evaluated unrelated states (measured before: IDA's final states up to 3e-8
    apart, backward Euler's 2e-16)."""
    scene = SCENES[case]
    for seed in (1, 5, 9):
        fresh = _disc(scene)
        y, _ = _state(fresh, seed, True)
        before = _run(fresh, solver, y, 0.2)
        used = _disc(scene)
        dry = initial_unknowns(used, scene.initial)
        _run(used, solver, used.switch_faces(dry, (), used.layout.faces), 0.2)
        for other in (3, 2):
            _residual(used, _state(used, other, other == 2)[0],
                      np.zeros(used.n_unknowns), used.layout.faces)
        after = _run(used, solver, y, 0.2)
        assert after[0] == before[0]
        np.testing.assert_array_equal(after[1], before[1])
