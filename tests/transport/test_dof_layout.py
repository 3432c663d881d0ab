"""The degree-of-freedom layout: the index sets partition the unknowns node by node, the
one sparsity pattern holds every Jacobian entry for every set of held faces (and its
bands are the integrators' bands), and the pattern's entries that no state fills are
exactly 0."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.transport.dae import Discretisation
from mol_paper.transport.options import TransportOptions
from mol_paper.transport.stack import LayerStack

SCENES = {
    "plain immersion": mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW),
    "coated immersion": mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW),
    "top-coated immersion": mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "top"), P.DW),
    "coated curl test": mp.CurlTest(mp.Sheet(P.MONDI_CF, P.COATING, "top"), P.ML4),
}


def _disc(scene, n=12):
    stack = LayerStack.of(scene)
    faces = ("bottom",) if stack.mirrored else ("bottom", "top")
    wettable = tuple(f for f in faces if f in scene.wetted_faces)
    return Discretisation(stack, mp.Mesh(n), scene.liquid.viscosity, TransportOptions(),
                          wettable_faces=wettable)


def _held_sets(disc):
    faces = disc.layout.wettable
    return [w for k in range(len(faces) + 1) for w in itertools.combinations(faces, k)]


def _state(disc, wet, seed):
    rng = np.random.default_rng(seed)
    lay = disc.layout
    y = np.zeros(disc.n_unknowns)
    y[lay.content] = 0.05 + 0.8 * rng.random(lay.n_nodes)
    y[lay.fiber] = 0.05 + 0.7 * rng.random(len(lay.fiber))
    for ia in lay.absorbed.values():
        y[ia] = rng.random()
    return disc.switch_faces(y, (), wet)


@pytest.mark.parametrize("name", list(SCENES))
def test_index_sets_number_every_unknown_once_node_by_node(name):
    lay = _disc(SCENES[name]).layout
    every = np.concatenate([lay.content, lay.fiber, list(lay.absorbed.values())])
    assert np.array_equal(np.sort(every), np.arange(lay.n_unknowns))
    assert np.all(np.diff(lay.content) > 0)                       # node by node
    assert np.array_equal(lay.fiber, lay.content[lay.fiber_node] + 1)   # after its θ
    assert np.array_equal(lay.node_of_content[lay.content], np.arange(lay.n_nodes))
    assert lay.absorbed.get("bottom", 0) == 0
    if "top" in lay.absorbed:
        assert lay.absorbed["top"] == lay.n_unknowns - 1


@pytest.mark.parametrize("name", list(SCENES))
def test_one_pattern_holds_every_entry_and_sets_the_bands(name):
    disc = _disc(SCENES[name])
    lay = disc.layout
    pattern = disc.pattern.toarray() != 0
    rows, cols = np.nonzero(pattern)
    assert disc.lband == (rows - cols).max() and disc.uband == (cols - rows).max()
    seen = np.zeros_like(pattern)
    for k, wet in enumerate(_held_sets(disc)):
        r, c, v = disc.jacobian_entries(_state(disc, wet, k), 2e3, wet)
        assert pattern[r, c].all()                   # every entry lies in the pattern
        seen[r, c] = True
        nonzero = v != 0.0
        # each absorbed-volume row reads the face node's unknowns only through the
        # face element's flux, whose derivative there is 0 (held: u fixed; free: Ȧ'_f)
        for f, ia in lay.absorbed.items():
            node = lay.face_node[f]
            face = [lay.content[node]] + ([lay.fiber[lay.fiber_of_node[node]]]
                                          if lay.fiber_of_node[node] >= 0 else [])
            assert not nonzero[(r == ia) & np.isin(c, face)].any()
    assert np.array_equal(seen, pattern)             # and nothing more
