"""The analytic Jacobian ∂F/∂y + cj ∂F/∂ẏ against central differences of the residual, on
every path the residual has: a single layer (linear law), held faces whose
node has fibers, interfaces between every pair of retention laws (both orders), the
Brooks–Corey–Burdine law, the cj terms, free and held faces, gravity along a wicking strip
(both branches of its flux), and backward Euler's Newton coordinates (u and pressure, with
and without the permeability floor) — each at states before, during and after the wetting
front passes."""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.fitting import with_fitted_law
from mol_paper.transport.dae import Discretisation
from mol_paper.transport.options import TransportOptions
from mol_paper.transport.stack import LayerStack

LAWS = ("linear", "brooks_corey", "brooks_corey_burdine", "van_genuchten")
# where the front stands, as a fraction of the solved domain from the wetted face:
# ahead of most nodes, in the middle, and passed (every node wet, fibers filling)
FRONTS = {"before": 0.15, "during": 0.55, "after": None}
CJ = (0.0, 3e3)          # 0: ∂F/∂y alone; 3e3 ~ 1/Δt of IDA's early steps

# Central differences, Richardson-extrapolated ((4 D(h/2) − D(h))/3, error O(h⁴)), with
# the step h_j = 1e-6 · max(1, |x_j|) per column (every unknown is O(1): a content per
# capacity, a fiber saturation, an absorbed volume per domain capacity). Plain central
# differences were measured to err as h², from 1e-2 of the entry at h = 1e-4 to 2e-8 at
# h = 1e-7 (the rounding of S_p(u) at saturation curves θ ↦ F on a content scale ~3e-4);
# below that round-off takes over: the residual is known to ~1e-16 of its row's largest
# term (a saturated node's u is solved from θ to round-off of S_p), so a quotient carries
# ~1e-16/h of its row's norm. Each entry is compared relative to max(its column's norm,
# ROW × its row's norm), and must agree to TOL = 1e-6: the differencing error measured
# on these states is ≤ 4.4e-8 on the sheets with the laws' own parameters (every pair at
# an interface included), ≤ 3.2e-7 with the hydraulic variants (a residual saturation,
# pressure forms) and gravity along a strip (θ coordinates), and ≤ 3.3e-7 in Newton
# coordinates, while an
# entry wrong by 1 % that matters (≥ 1e-2 of its column or 1e-4 of its row) is ≥ 10×
# above TOL.
H_REL = 1e-6
TOL = 1e-6
ROW = 1e-2
H_NEWTON = 1e-5


def _indices(disc):
    """(θ unknown of each node, fiber unknown of each fiber entry, node of each fiber
    entry): the one place that knows the layout of the unknowns."""
    lay = disc.layout
    return lay.content, lay.fiber, lay.fiber_node


def _disc(scene, wettable, options=None):
    return Discretisation(LayerStack.of(scene), mp.Mesh(10), scene.liquid.viscosity,
                          options or TransportOptions(), wettable_faces=wettable,
                          body_force=scene.body_force)


def _state(disc, from_faces, front, wet, seed):
    """A state with the front at ``front`` (fraction of the domain from ``from_faces``;
    None: passed), perturbed at random within the physical range, the faces ``wet``
    held (their nodes' pores full, as :meth:`switch_faces` makes them).

    Dry nodes ahead of the front hold a trace (u, S_f ~ 1e-3), not exactly 0: the laws
    and the fiber uptake are continued through 0 with a kink there, where a central
    difference straddles two one-sided derivatives."""
    rng = np.random.default_rng(seed)
    th, fib, fnode = _indices(disc)
    height = disc.z[-1] - disc.z[0]
    dist = np.min([(disc.z - disc.z[0]) if f == "bottom" else (disc.z[-1] - disc.z)
                   for f in from_faces], axis=0) / height
    behind = np.ones_like(dist) if front is None else np.clip(1.0 - dist / front, 0.0, 1.0)
    u_wet = disc.newton.bounds((), "u")[1][th]
    trace = 1e-3 * (1.0 + rng.random(disc.n_nodes))
    if front is None:   # saturated near the faces, through the rounding's kink inwards
        u = u_wet * (1.0 - 0.12 * dist * rng.random(disc.n_nodes) - 0.01)
    else:
        u = np.maximum(u_wet * behind ** 0.5 * (0.97 - 0.1 * rng.random(disc.n_nodes)),
                       trace * u_wet)
    x = np.zeros(disc.n_unknowns)
    x[th] = u
    fill = (0.95 if front is None else 0.6) * behind[fnode] ** 2
    x[fib] = np.maximum(fill * (0.7 + 0.3 * rng.random(len(fnode))), trace[fnode])
    for ia in disc.layout.absorbed.values():
        x[ia] = 0.3 * rng.random()
    y = disc.newton.to_state(x, (), "u")
    return disc.switch_faces(y, (), wet)


def _dense(n, rows, cols, vals):
    jac = np.zeros((n, n))
    np.add.at(jac, (rows, cols), vals)
    return jac


def _differences(fun, x, h_rel=None, unit=None):
    """Richardson-extrapolated central differences of ``fun`` at ``x``, one column per
    unknown, with the step ``h_rel_j · max(|x_j|, unit_j)`` (default H_REL, unit 1)
    (the residual is a function of its arguments alone: the order of the evaluations
    does not matter, ``tests/transport/test_history.py``)."""
    h_rel = np.full(len(x), H_REL) if h_rel is None else h_rel
    unit = np.ones(len(x)) if unit is None else unit

    def central(j, h):
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        return (fun(xp) - fun(xm)) / (2.0 * h)

    cols = []
    for j in range(len(x)):
        h = h_rel[j] * max(unit[j], abs(x[j]))
        cols.append((4.0 * central(j, 0.5 * h) - central(j, h)) / 3.0)
    return np.column_stack(cols)


def _relative_error(analytic, fd):
    """Largest |analytic − differences| relative to max(column norm, ROW × row norm)
    (the entries outside the analytic pattern included: a missing entry counts)."""
    scale = np.maximum(np.abs(fd).max(axis=0)[None, :],
                       ROW * np.abs(fd).max(axis=1)[:, None])
    scale = np.where(scale > 0.0, scale, 1.0)
    return float((np.abs(analytic - fd) / scale).max())


def check_jacobian(disc, y, wet, cj, yp_seed=0):
    """max relative error of :meth:`jacobian_entries` against the differences of
    F(y, ẏ) in y plus cj times those in ẏ."""
    yp = np.random.default_rng(yp_seed).normal(size=len(y))
    res = np.empty(len(y))

    def in_y(v):
        disc.residual(0.0, v, yp, res, wet)
        return res.copy()

    def in_yp(v):
        disc.residual(0.0, y, v, res, wet)
        return res.copy()

    fd = _differences(in_y, y) + cj * _differences(in_yp, yp)
    disc.residual(0.0, y, yp, res, wet)     # the Jacobian is asked at the last residual's state
    analytic = _dense(len(y), *disc.jacobian_entries(y, cj, wet))
    # IDA's 2-D fill of the pattern gives the same matrix
    jac = np.zeros((len(y), len(y)))
    disc.jacobian(0.0, y, yp, cj, jac, wet)
    assert np.array_equal(jac, analytic)
    return _relative_error(analytic, fd)


def check_newton(disc, y, wet, cj, kind):
    """max relative error of :meth:`newton_jacobian_entries` against the differences of
    x ↦ F(y(x), ẏ_old + cj (y(x) − y)), backward Euler's step residual in coordinates x."""
    yp0 = np.random.default_rng(1).normal(size=len(y))
    res = np.empty(len(y))
    x, rows, cols, vals = disc.newton.jacobian_entries(y, cj, wet, kind)
    assert np.allclose(disc.newton.to_state(x, wet, kind), y, rtol=1e-12, atol=1e-14)

    def step_residual(v):
        yv = disc.newton.to_state(v, wet, kind)
        disc.residual(0.0, yv, yp0 + cj * (yv - y), res, wet)
        return res.copy()

    # In u the pore coordinates are O(1) like θ, but smoother: 10× the step keeps the
    # round-off of the rows, whose entries are dθ/du ~ 1e-3 times smaller, below TOL.
    # In p/pc_max the saturated zone sits at x ~ 1e-7…1e-5, next to θ(p)'s kink at p = 0,
    # and x ↦ u is solved to a few 1e-15 in x (measured: the error of a difference
    # quotient grows as 4e-15/h below h ~ 1e-8): there the step is 1e-4 of x, at least
    # 3e-8 (round-off ≤ 1e-7 of the entry; truncation measured ≤ 1e-8 at 1e-2 of x).
    h_rel = np.full(len(x), H_NEWTON)
    unit = np.ones(len(x))
    if kind == "p":
        h_rel[_indices(disc)[0]] = 1e-4
        unit[_indices(disc)[0]] = 3e-4
    fd = _differences(step_residual, x, h_rel, unit)
    return _relative_error(_dense(len(y), rows, cols, vals), fd)


#: law id → (law class or None for the linear law, permeability or None for the law's own)
LAW_CLASSES = {"linear": (None, None), "brooks_corey": (mp.BrooksCorey, None),
               "brooks_corey_burdine": (mp.BrooksCorey, "burdine"),
               "van_genuchten": (mp.VanGenuchten, None)}


def _fitted(medium, law):
    cls, permeability = LAW_CLASSES[law]
    return with_fitted_law(medium, cls, permeability=permeability)


def _sheet(paper_law, coating_law=None, sides="both"):
    paper = _fitted(P.MONDI_CF, paper_law)
    if coating_law is None:
        return mp.Sheet(paper)
    return mp.Sheet(paper, _fitted(P.COATING, coating_law), sides)


# (scene, wettable faces, the held-face sets to check, faces the front comes from)
CASES = {
    # mirrored half, one layer; the held bottom face node has fibers
    "plain immersion": (mp.Immersion(_sheet("linear"), P.DW), ("bottom",),
                        [("bottom",), ()], ("bottom",)),
    # whole sheet, one layer: each face free or held, both held
    "plain curl": (mp.CurlTest(_sheet("linear"), P.ML4), ("bottom", "top"),
                   [("top",), (), ("bottom", "top")], ("top",)),
    # an interface; a held coating face on top, the paper face (fibers) at the bottom
    "top-coated curl": (mp.CurlTest(_sheet("linear", "linear", "top"), P.ML4),
                        ("bottom", "top"), [("top",), ("bottom", "top"), ()], ("top",)),
    # its mirror image: the coating below the paper, dosed through it from the bottom
    "bottom-coated curl": (mp.CurlTest(_sheet("linear", "linear", "bottom"), P.ML4,
                                       face="bottom"), ("bottom", "top"),
                           [("bottom",), ("bottom", "top"), ()], ("bottom",)),
}
for _law in LAWS[1:]:
    CASES[f"plain immersion {_law}"] = (mp.Immersion(_sheet(_law), P.DW), ("bottom",),
                                        [("bottom",), ()], ("bottom",))
# a vertical strip of coarse pores (p_c ~ 10 kPa) 1 m long: on 10 nodes the hydrostatic
# drop of an element (~1.1 kPa) is of the order of the p_c differences, so the random
# states below have elements of both branches of the gravity flux (upwards: secant
# permeability; downwards: the upper node's); fibers as in paper
COARSE = dataclasses.replace(P.MONDI_CF, r_min=5e-6, r_max=20e-6)
for _law in LAWS:
    CASES[f"vertical wicking {_law}"] = (mp.Wicking(_fitted(COARSE, _law), P.DW, 1.0, 90.0),
                                         ("bottom",), [("bottom",), ()], ("bottom",))

# the hydraulic parameters given directly: a residual saturation (the linear law and
# van Genuchten read in S_e), a permeability instead of eq. D.12, van Genuchten's α and
# air entry in pressure units with another pore connectivity, Brooks–Corey's bubbling
# pressure, and a medium without tube-bundle radii. (At a node ahead of the front the
# law's K_p may be ~1e-11 K_sat: where a whole row and column are that small, a
# difference quotient is round-off. The residual saturation keeps such nodes' K_p at 0
# in the membrane; and van Genuchten without an air entry, n ≥ 2, runs the same code
# as with one, its p_c(u) bending by ~1e12 pc_min per unit u at saturation, which a
# difference of step 1e-6 straddles: it is checked by the laws' tests.)
_VG_P = mp.VanGenuchten(alpha=3e-5, n=1.6, air_entry_pressure=2e3, l=-0.5)
_BC_P = mp.BrooksCorey(bubbling_pressure=2e5, lambda_=0.9)
_MEMBRANE = mp.Medium.from_hydraulics(
    120e-6, 0.7, 1e-14, mp.VanGenuchten(alpha=1e-4, n=2.5, l=1.0, air_entry_pressure=3e3),
    0.1)
HYDRAULIC = {
    "linear S_r": dataclasses.replace(P.MONDI_CF, residual_saturation=0.2),
    "vg pressure form l": dataclasses.replace(P.MONDI_CF, retention=_VG_P),
    "vg pressure form S_r k": dataclasses.replace(P.MONDI_CF, retention=_VG_P,
                                                  residual_saturation=0.1,
                                                  permeability=2e-14),
}
for _name, _paper in HYDRAULIC.items():
    CASES[f"plain curl {_name}"] = (mp.CurlTest(mp.Sheet(_paper), P.ML4), ("bottom", "top"),
                                    [("top",), ()], ("top",))
# gravity's flux with a residual saturation (kind 3) and van Genuchten's l ≠ 1/2
CASES["vertical wicking vg pressure form S_r k"] = (
    mp.Wicking(dataclasses.replace(COARSE, retention=_VG_P, residual_saturation=0.1,
                                   permeability=2e-13), P.DW, 1.0, 90.0),
    ("bottom",), [("bottom",), ()], ("bottom",))
CASES["membrane immersion, no radii"] = (
    mp.Immersion(mp.Sheet(_MEMBRANE), P.DW), ("bottom",), [("bottom",), ()], ("bottom",))
CASES["top-coated curl S_r both, bc pressure form"] = (
    mp.CurlTest(mp.Sheet(HYDRAULIC["vg pressure form S_r k"],
                         dataclasses.replace(P.COATING, retention=_BC_P,
                                             residual_saturation=0.3), "top"), P.ML4),
    ("bottom", "top"), [("top",), ("bottom", "top"), ()], ("top",))


@pytest.mark.parametrize("front", FRONTS)
@pytest.mark.parametrize("case", CASES)
def test_jacobian_matches_differences(case, front):
    scene, wettable, wet_sets, from_faces = CASES[case]
    disc = _disc(scene, wettable)
    worst = 0.0
    for k, wet in enumerate(wet_sets):
        y = _state(disc, from_faces, FRONTS[front], wet, seed=k)
        for cj in CJ:
            worst = max(worst, check_jacobian(disc, y, wet, cj))
    assert worst < TOL, worst


@pytest.mark.parametrize("front", FRONTS)
@pytest.mark.parametrize("coating_law", LAWS)
@pytest.mark.parametrize("paper_law", LAWS)
def test_jacobian_at_interfaces_of_every_pair_of_laws(paper_law, coating_law, front):
    """Coated on both faces (mirrored half: the face node in the coating, one interface
    node whose pores belong to two laws)."""
    scene = mp.Immersion(_sheet(paper_law, coating_law), P.DW)
    disc = _disc(scene, ("bottom",))
    assert len(disc.stack.layers) == 2
    worst = 0.0
    for k, wet in enumerate([("bottom",), ()]):
        y = _state(disc, ("bottom",), FRONTS[front], wet, seed=10 + k)
        for cj in CJ:
            worst = max(worst, check_jacobian(disc, y, wet, cj))
    assert worst < TOL, worst


@pytest.mark.parametrize("options", [TransportOptions(exchange="weak_form"),
                                     TransportOptions(fiber_floor=1e-2)],
                         ids=["weak_form", "floor_1e-2"])
def test_jacobian_with_other_model_choices(options):
    disc = _disc(mp.CurlTest(_sheet("van_genuchten", "brooks_corey", "top"), P.ML4),
                 ("bottom", "top"), options)
    worst = 0.0
    for front in FRONTS.values():
        for k, wet in enumerate([("top",), ()]):
            y = _state(disc, ("top",), front, wet, seed=20 + k)
            worst = max(worst, check_jacobian(disc, y, wet, CJ[1]))
    assert worst < TOL, worst


NEWTON_CASES = {
    "plain immersion": CASES["plain immersion"],
    "top-coated curl": CASES["top-coated curl"],
    "coated immersion vg/bc": (mp.Immersion(_sheet("van_genuchten", "brooks_corey"), P.DW),
                               ("bottom",), [("bottom",), ()], ("bottom",)),
    "plain curl linear S_r": CASES["plain curl linear S_r"],
}


@pytest.mark.parametrize("floor", [0.0, 1e-3, 0.1])
@pytest.mark.parametrize("kind", ["u", "p"])
@pytest.mark.parametrize("case", NEWTON_CASES)
def test_newton_coordinates_jacobian_matches_differences(case, kind, floor):
    """Backward Euler's Newton Jacobian (chain rule through θ(x, v)), in generalised
    saturations and in pressures, on the model (floor 0) and on the continuation's
    problems with a permeability floor δ K_sat (the residual carries the floor too)."""
    scene, wettable, wet_sets, from_faces = NEWTON_CASES[case]
    disc = _disc(scene, wettable)
    disc.fields.set_permeability_floor(floor)
    worst = 0.0
    for front in FRONTS.values():
        for k, wet in enumerate(wet_sets):
            y = _state(disc, from_faces, front, wet, seed=30 + k)
            worst = max(worst, check_newton(disc, y, wet, 1e3, kind))
    assert worst < TOL, worst


def test_jacobian_with_gravity_across_layers():
    """The several-layer path of the gravity flux (no scene has one yet): a top-coated
    sheet with an artificial body force of 3e9 Pa/m, whose hydrostatic drop per element
    (~3e4 Pa) is of the order of the p_c differences (measured: elements of both signs of
    r = Δp − Δ_g in these states)."""
    scene = mp.CurlTest(_sheet("van_genuchten", "brooks_corey", "top"), P.ML4)
    disc = Discretisation(LayerStack.of(scene), mp.Mesh(10), scene.liquid.viscosity,
                          TransportOptions(), wettable_faces=("bottom", "top"),
                          body_force=3e9)
    worst = 0.0
    for front in FRONTS.values():
        for k, wet in enumerate([("top",), ()]):
            y = _state(disc, ("top",), front, wet, seed=40 + k)
            for cj in CJ:
                worst = max(worst, check_jacobian(disc, y, wet, cj))
    assert worst < TOL, worst


MIRROR = {"bottom": "top", "top": "bottom"}


def _mirror_permutation(disc, other):
    """``perm`` with ``y_other[perm] = y`` for the mirror image of a state of ``disc``:
    node i ↔ node n − 1 − i (its θ and its fiber unknown), A'_bottom ↔ A'_top."""
    lay, lay_o = disc.layout, other.layout
    n = lay.n_nodes
    assert (lay_o.n_nodes, lay_o.n_unknowns) == (n, lay.n_unknowns)
    perm = np.full(lay.n_unknowns, -1)
    perm[lay.content] = lay_o.content[::-1]
    fib, fib_o = lay.fiber_of_node, lay_o.fiber_of_node[::-1]
    np.testing.assert_array_equal(fib < 0, fib_o < 0)
    perm[lay.fiber[fib[fib >= 0]]] = lay_o.fiber[fib_o[fib_o >= 0]]
    for f, ia in lay.absorbed.items():
        perm[ia] = lay_o.absorbed[MIRROR[f]]
    assert sorted(perm) == list(range(lay.n_unknowns))
    return perm


@pytest.mark.parametrize("face", ["top", "bottom"])
@pytest.mark.parametrize("paper_law", ["linear", "van_genuchten"])
def test_the_bottom_coated_residual_is_the_mirror_of_the_top_coated(paper_law, face):
    """The discrete equations of a sheet coated on the bottom face are those of the
    top-coated sheet mirrored (z → L − z, the held faces swapped): for the mirrored
    state, F is the mirrored residual and the Jacobian the mirrored Jacobian, before,
    during and after the front, every held-face set, both cj. Only round-off differs:
    the nodes are placed from the bottom face (z mirrored to 1.3e-16 of L), and the
    fluxes of a saturated zone cancel in each row (measured: residual ≤ 3.1e-12 of its
    largest entry, Jacobian ≤ 5.2e-13 of its row's largest; tolerance 1e-10: a flux of
    the wrong sign or a layer in the wrong place is O(1))."""
    top = mp.CurlTest(_sheet(paper_law, "brooks_corey", "top"), P.ML4, face=face)
    bottom = mp.CurlTest(_sheet(paper_law, "brooks_corey", "bottom"), P.ML4,
                         face=MIRROR[face])
    disc, other = (_disc(s, ("bottom", "top")) for s in (top, bottom))
    height = disc.z[-1]
    np.testing.assert_allclose(height - other.z[::-1], disc.z, rtol=0, atol=1e-15 * height)
    perm = _mirror_permutation(disc, other)
    worst_res = worst_jac = 0.0
    for front in FRONTS.values():
        for k, wet in enumerate([(face,), (), ("bottom", "top")]):
            wet_o = tuple(sorted(MIRROR[f] for f in wet))
            y = _state(disc, (face,), front, wet, seed=50 + k)
            yp = np.random.default_rng(k).normal(size=len(y))
            y_o, yp_o = np.empty_like(y), np.empty_like(yp)
            y_o[perm], yp_o[perm] = y, yp
            res, res_o = np.empty(len(y)), np.empty(len(y))
            disc.residual(0.0, y, yp, res, wet)
            other.residual(0.0, y_o, yp_o, res_o, wet_o)
            worst_res = max(worst_res, np.abs(res_o[perm] - res).max() / np.abs(res).max())
            for cj in CJ:
                jac = _dense(len(y), *disc.jacobian_entries(y, cj, wet))
                jac_o = _dense(len(y), *other.jacobian_entries(y_o, cj, wet_o))
                scale = np.abs(jac).max(axis=1)[:, None]
                scale = np.where(scale > 0.0, scale, 1.0)   # (a free face's A' row: 0)
                worst_jac = max(worst_jac,
                                (np.abs(jac_o[np.ix_(perm, perm)] - jac) / scale).max())
    assert worst_res < 1e-10 and worst_jac < 1e-10, (worst_res, worst_jac)


def test_vertical_wicking_states_reach_both_branches_of_the_gravity_flux():
    """The states of the Jacobian checks have elements flowing up and down (r = Δp − Δ_g
    of both signs), so both branches of body_force_flux are differentiated above."""
    scene, wettable, wet_sets, from_faces = CASES["vertical wicking linear"]
    disc = _disc(scene, wettable)
    signs = set()
    for front in FRONTS.values():
        for k, wet in enumerate(wet_sets):
            p = disc.fields.evaluate(_state(disc, from_faces, front, wet, seed=k), wet).pressure
            r = np.diff(p) - scene.body_force * np.diff(disc.z)
            signs |= set(np.sign(r[np.abs(r) > 1.0]).tolist())
    assert signs == {-1.0, 1.0}


def test_a_wrong_entry_is_caught():
    """The comparison can fail: one analytic entry off by 1 % of its column is seen."""
    scene, wettable, wet_sets, from_faces = CASES["plain immersion"]
    disc = _disc(scene, wettable)
    y = _state(disc, from_faces, FRONTS["during"], ("bottom",), seed=0)
    rows, cols, vals = disc.jacobian_entries(y, 0.0, ("bottom",))
    res = np.empty(len(y))
    fd = _differences(lambda v: (disc.residual(0.0, v, np.zeros_like(v), res, ("bottom",)),
                                 res.copy())[1], y)
    analytic = _dense(len(y), rows, cols, vals)
    assert _relative_error(analytic, fd) < TOL
    j = int(np.argmax(np.abs(fd).max(axis=0)))
    i = int(np.argmax(np.abs(fd[:, j])))
    analytic[i, j] += 0.01 * np.abs(fd[:, j]).max()
    assert _relative_error(analytic, fd) > 100 * TOL


@pytest.mark.parametrize("case", CASES)
def test_jacobian_at_the_dry_start_is_a_one_sided_derivative(case):
    """At t = 0 (pores and fibers exactly empty, the held faces full: the first Jacobian
    of every run) the laws' and the uptake's continuations through 0 kink, and the
    analytic Jacobian takes one side: each entry equals the forward or the backward
    difference quotient, to its O(h / (S_f + s₀)) error (measured 1e-5 at h = 1e-9, so
    ~1e-6 at h = 1e-10)."""
    scene, wettable, wet_sets, _ = CASES[case]
    disc = _disc(scene, wettable)
    h = 1e-10
    for wet in wet_sets:
        y, yp = disc.initial_state(wet)
        res = np.empty(len(y))

        def residual(v, wet=wet, yp=yp, res=res):
            disc.residual(0.0, v, yp, res, wet)
            return res.copy()

        f0 = residual(y)
        analytic = _dense(len(y), *disc.jacobian_entries(y, 0.0, wet))
        step = h * np.eye(len(y))
        forward = np.column_stack([(residual(y + e) - f0) / h for e in step])
        backward = np.column_stack([(f0 - residual(y - e)) / h for e in step])
        scale = np.maximum(np.abs(forward).max(axis=0)[None, :],
                           ROW * np.abs(forward).max(axis=1)[:, None])
        scale = np.where(scale > 0.0, scale, 1.0)
        err = np.minimum(np.abs(analytic - forward), np.abs(analytic - backward)) / scale
        assert err.max() < 1e-5, (wet, err.max())


# The same residual and Jacobian, compiled and as plain Python (MOL_PAPER_JIT=0), on
# every residual path: the single layer with a held face node that has fibers, a held
# coating face and an interface, interfaces between different laws (the tabulated van
# Genuchten Kirchhoff potential included), and the hydraulic variants (a residual
# saturation around each law, van Genuchten's pressure form with l ≠ 1/2, Brooks–Corey's
# bubbling pressure, a given permeability, a medium without tube-bundle radii) and
# gravity along a vertical strip, at random states through the whole range.
COMPARE = """
import dataclasses, json, sys, numpy as np, mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.fitting import with_fitted_law
from mol_paper.transport.dae import Discretisation
from mol_paper.transport.options import TransportOptions
from mol_paper.transport.stack import LayerStack
from mol_paper.laws.kernels import JIT
bc = with_fitted_law(P.MONDI_CF, mp.BrooksCorey)
vg = with_fitted_law(P.COATING, mp.VanGenuchten)
cases = [(mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW), ("bottom",), [("bottom",), ()]),
         (mp.CurlTest(mp.Sheet(P.MONDI_CF, P.COATING, "top"), P.ML4), ("bottom", "top"),
          [("top",), ("bottom", "top"), ()]),
         (mp.Immersion(mp.Sheet(bc, vg, "both"), P.DW), ("bottom",), [("bottom",), ()])]
rep = dataclasses.replace
vg_p = mp.VanGenuchten(alpha=3e-5, n=1.6, air_entry_pressure=2e3, l=-0.5)
bc_p = mp.BrooksCorey(bubbling_pressure=2e5, lambda_=0.9)
membrane = mp.Medium.from_hydraulics(
    120e-6, 0.7, 1e-14, mp.VanGenuchten(alpha=1e-4, n=2.5, l=1.0, air_entry_pressure=3e3),
    0.1)
paper = rep(P.MONDI_CF, retention=vg_p, residual_saturation=0.1, permeability=2e-14)
curl = (("bottom", "top"), [("top",), ("bottom", "top"), ()])
cases += [(mp.CurlTest(mp.Sheet(rep(P.MONDI_CF, residual_saturation=0.2),
                                rep(vg, residual_saturation=0.15), "top"), P.ML4), *curl),
          (mp.CurlTest(mp.Sheet(paper, rep(P.COATING, retention=bc_p,
                                           residual_saturation=0.3), "top"), P.ML4), *curl),
          (mp.Immersion(mp.Sheet(membrane), P.DW), ("bottom",), [("bottom",), ()]),
          (mp.Wicking(rep(P.MONDI_CF, r_min=5e-6, r_max=20e-6, residual_saturation=0.1),
                      P.DW, 1.0, 90.0), ("bottom",), [("bottom",), ()])]
out = []
for scene, wettable, wets in cases:
    disc = Discretisation(LayerStack.of(scene), mp.Mesh(12), scene.liquid.viscosity,
                          TransportOptions(), wettable_faces=wettable,
                          body_force=scene.body_force)
    lay = disc.layout
    hi = disc.newton.bounds((), "u")[1][lay.content]
    for seed in range(3):
        rng = np.random.default_rng(seed)
        x = np.zeros(disc.n_unknowns)
        x[lay.content] = hi * rng.uniform(-0.01, 1.0, disc.n_nodes)
        x[lay.fiber] = rng.uniform(-0.01, 1.01, len(lay.fiber))
        for wet in wets:
            y = disc.switch_faces(disc.newton.to_state(x, (), "u"), (), wet)
            yp = rng.normal(size=len(y))
            res = np.empty(len(y))
            disc.residual(0.0, y, yp, res, wet)
            out.append(res.tolist())
            out.append(disc.jacobian_entries(y, 3e3, wet)[2].tolist())
print(json.dumps(dict(jit=JIT, values=out)))
"""


def _compare_run(jit: str) -> dict:
    env = dict(os.environ, MOL_PAPER_JIT=jit)
    out = subprocess.run([sys.executable, "-c", COMPARE], env=env, capture_output=True,
                         text=True, check=True, timeout=600)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_compiled_residual_and_jacobian_equal_their_python_source():
    plain, compiled = _compare_run("0"), _compare_run("1")
    assert plain["jit"] is False and compiled["jit"] is True
    assert len(plain["values"]) == len(compiled["values"]) == 2 * 3 * 17
    for a, b in zip(plain["values"], compiled["values"], strict=True):
        a, b = np.array(a), np.array(b)
        # the same arithmetic; Python's math and the compiled libm calls may differ in
        # the last bit, amplified at most by the cancellation of a flux difference
        assert np.abs(a - b).max() <= 1e-14 * np.abs(a).max(), np.abs(a - b).max()


@pytest.mark.parametrize("wet", [("bottom", "top"), ("top",), ()], ids=str)
def test_the_bound_residual_function_is_the_residual(wet):
    """``residual_function(wet)`` (the compiled call with its arguments bound once, as
    the integrators call it through the phase) writes the residual of
    :meth:`Discretisation.residual` bit for bit, and leaves the fields of its state
    for the Jacobian: two discretisations of a coated sheet (an interface's inner
    solve, whose warm start carries over between calls) see the same states."""
    scene = mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW)
    plain, bound = _disc(scene, ("bottom", "top")), _disc(scene, ("bottom", "top"))
    f = bound.residual_function(wet)
    n = plain.n_unknowns
    rng = np.random.default_rng(7)
    for seed, front in enumerate((0.15, 0.55, None, 0.55)):
        y = _state(plain, ("bottom", "top"), front, wet, seed)
        yp = rng.normal(size=n)
        r_plain, r_bound = np.empty(n), np.empty(n)
        plain.residual(0.0, y, yp, r_plain, wet)
        f(y, yp, r_bound)
        assert r_bound.tobytes() == r_plain.tobytes()
        assert (bound.jacobian_entries(y, 3e3, wet)[2].tobytes()
                == plain.jacobian_entries(y, 3e3, wet)[2].tobytes())
