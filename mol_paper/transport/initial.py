"""The unknowns of a scene's initial state (:class:`~mol_paper.problem.initial.InitialState`)
on a discretisation: each node's liquid content θ and each fiber entry's unknown.

Each half-cell holds its layer's pore liquid ``V φ_p S_p0`` and fiber liquid; a node's θ
is their sum over its half-cells per capacity, so the liquid put in is exactly what the
state says, also at an interface node between layers of different S_p0 (whose common
u the interface solve then finds from that liquid). No face is held yet: the faces are
switched from this state (:meth:`~mol_paper.transport.dae.Discretisation.switch_faces`),
which fills a held face node's pores and counts that as absorbed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..problem.initial import InitialState
    from .dae import Discretisation

__all__ = ["initial_unknowns"]


def initial_unknowns(disc: Discretisation, initial: InitialState) -> np.ndarray:
    """The state vector of ``initial`` with no face held (all zeros when dry)."""
    lay = disc.layout
    layers = disc.stack.layers
    s_p = np.array([initial.pore_saturation_of(layer.role) for layer in layers])
    s_f = np.array([initial.fiber_saturation_of(layer.role, layer.has_fibers)
                    for layer in layers])
    liquid = np.bincount(lay.ln_node, lay.ln_vol * lay.ln_porosity * s_p[lay.ln_layer],
                         lay.n_nodes)
    fiber = s_f[lay.ln_layer[lay.fiber_ln]]
    liquid[lay.fiber_node] += lay.fiber_content_coef * fiber
    y = np.zeros(disc.n_unknowns)
    y[lay.content] = liquid / lay.capacity
    # the fiber unknown is S_f (capped law) or S_f² (the exact form, fiber_floor = 0)
    y[lay.fiber] = fiber if disc.options.fiber_floor > 0.0 else fiber * fiber
    return y
