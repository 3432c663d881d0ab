"""Backward Euler's Newton coordinates: the state with each free node's θ replaced by
its generalised saturation u or its capillary pressure.

Liquid content is a kinked function of pressure at saturation and a degenerate one at
the dry front; in u the pressure and the fluxes are smooth, so Newton's method
converges where in θ it crawls. Where a wide zone is near equilibrium (its pressures
shift together while small differences carry large fluxes, e.g. a saturated coating
feeding an unsaturated paper across a fine interface element), the curvature of p(u)
limits Newton's step in u; in p the fluxes are nearly linear.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..integrate import base as contract
from ..integrate.newton_kernels import safeguarded_newton_step
from ..laws.fibers import FIT_A, FIT_B, fiber_uptake_at
from ..laws.kernels import kernel

if TYPE_CHECKING:
    from .dae import Discretisation

__all__ = ["NewtonMap", "NewtonCoordinates", "WET_CONTENT"]

#: content θ (per node capacity) above which a node counts as wetted by a front
WET_CONTENT = 1e-6
#: |u| and S_f below this are a dry node's round-off (set to 0 by the predictor's stretch)
_DRY_ROUND_OFF = 1e-30
#: cells next to a held face over which a stretch with ``inlet_pressure`` interpolates the
#: capillary pressure instead of u (1–4 tried on eleven first steps of the HF135 strip,
#: Mesh(200)–(800), Δt = 0.1–6 s: 2 and 3 made none worse; 1: Mesh(800) Δt = 1 s 30 → 32,
#: 4: Mesh(400) Δt = 1 s 25 → 26)
_INLET_CELLS = 2


class NewtonMap:
    """The map between states and Newton coordinates of one discretisation, with its
    Jacobian and its box, for either kind of coordinate: ``"u"`` (generalised
    saturations) or ``"p"`` (capillary pressures over the owner's p_c at u = 0)."""

    def __init__(self, disc: Discretisation):
        self.disc = disc
        self.layout, self.fields = disc.layout, disc.fields
        # p_c at u = 0 of each node's owner: the scale of the pressure coordinates
        scale = [float(b.retention.pressure(0.0)[0]) for b in self.fields.blocks]
        self.pc_scale = np.array(scale)[self.layout.owner]
        self._plans = {}   # held faces → the chain rule's index maps
        self._stretch_plans = {}   # held faces → the stretch's geometry
        self._held_plans = {}   # held faces → their nodes' indices
        self._fiber_capacity = self.layout.capacity[self.layout.fiber_node]

    def coordinates(self, y, wet, kind: str = "u"):
        """``x``: the state with each free node's θ replaced by its generalised
        saturation u (``kind="u"``) or by its capillary pressure over the owner's
        p_c at u = 0 (``kind="p"``; held face nodes keep θ), and ``(dθ/dx per node,
        dθ/dv per fiber entry)`` (1 and 0 at held nodes)."""
        lay = self.layout
        fld = self.fields.evaluate(y, wet)    # u as the residual solved it
        dth_du = self.fields.pore_liquid(fld.u)[1] / lay.capacity
        dth_dv = lay.fiber_content_coef * fld.fiber_slope / self._fiber_capacity
        x = np.array(y, dtype=float)
        if kind == "p":
            x[lay.content] = fld.pressure / self.pc_scale
            dth_du = dth_du * self.pc_scale / fld.pressure_slope
        else:
            x[lay.content] = fld.u
        nodes, contents, fibers = self._held(wet)
        x[contents] = y[contents]
        dth_du[nodes] = 1.0
        dth_dv[fibers] = 0.0
        return x, dth_du, dth_dv

    def _held(self, wet):
        """The held face nodes of ``wet``, their content unknowns and their fiber
        entries (of those with fibers), as index arrays (cached)."""
        plan = self._held_plans.get(wet)
        if plan is None:
            lay = self.layout
            nodes = np.array([lay.face_node[f] for f in wet], np.int64)
            fibers = lay.fiber_of_node[nodes]
            plan = self._held_plans[wet] = (nodes, lay.content[nodes], fibers[fibers >= 0])
        return plan

    def to_state(self, x, wet, kind: str = "u"):
        """The state y of coordinates ``x`` (inverse of :meth:`coordinates`)."""
        lay = self.layout
        y = np.array(x, dtype=float)
        u = x[lay.content]
        if kind == "p":
            u = self.u_of_pressure(u * self.pc_scale)
        _contents(self.fields.pore_liquid(u)[0], x, lay.fiber, lay.fiber_node,
                  lay.fiber_content_coef, lay.content, lay.capacity,
                  self.disc.options.fiber_floor, FIT_A, FIT_B, y)
        held = self._held(wet)[1]
        y[held] = x[held]
        return y

    def u_of_pressure(self, p):
        """u per node with p_c(u) = ``p`` of the node's owner (safeguarded Newton on the
        strictly decreasing p_c(u), bracketed by [−1, u_wet + 1], from the closed-form
        inverse: a function of ``p`` alone)."""
        u = np.empty(self.layout.n_nodes)
        guess = self.fields.u_at_pressure(p)
        for b in self.fields.blocks:
            own = b.owned_global
            target = p[own]
            lo = np.full(len(own), -1.0)
            hi = np.full(len(own), b.retention.u_wet + 1.0)
            x = np.clip(guess[own], lo, hi)
            for _ in range(100):
                if safeguarded_newton_step(x, *b.retention.pressure(x), target, lo, hi):
                    break
            u[own] = x
        return u

    def jacobian_entries(self, y, cj, wet, kind: str = "u"):
        """``(x, rows, cols, values)``: the coordinates of :meth:`coordinates` and the
        entries of ∂F/∂x + cj ∂F/∂ẋ (chain rule through θ(x, v); the pattern is that of
        :meth:`~mol_paper.transport.dae.Discretisation.jacobian_entries`)."""
        rows, cols, vals = self.disc.jacobian_entries(y, cj, wet)
        x, dth_du, dth_dv = self.coordinates(y, wet, kind)
        col_node, col_fiber, target = self._chain_plan(wet, rows, cols)
        scaled = np.empty_like(vals)
        _chain_rule(vals, col_node, col_fiber, target, dth_du, dth_dv, scaled)
        return x, rows, cols, scaled

    def _chain_plan(self, wet, rows, cols):
        """Per Jacobian entry: the node whose θ its column is (−1: none), that node's
        fiber entry (−1: none) and the entry of the same row and that fiber column (−1:
        none) — cached per set of held faces."""
        plan = self._plans.get(wet)
        if plan is None:
            lay = self.layout
            col_node = lay.node_of_content[cols]          # node whose θ a column is, or −1
            is_th = col_node >= 0
            k = np.where(is_th, lay.fiber_of_node[np.where(is_th, col_node, 0)], -1)
            move = k >= 0
            flat = self.disc.jacobian_structure(wet).flat   # row·n + col, sorted (np.unique)
            target = np.full(len(cols), -1, np.int64)
            target[move] = np.searchsorted(flat, rows[move] * lay.n_unknowns
                                           + lay.fiber[k[move]])
            plan = self._plans[wet] = (col_node.astype(np.int64), k.astype(np.int64), target)
        return plan

    def sweep_blocks(self, y, wet):
        """The unknowns of each node (θ and, with fibers, S_f; index arrays) in the
        potential ordering of a nonlinear Gauss–Seidel sweep, then each absorbed volume.

        Liquid flows from low to high capillary pressure, so the nodes are ordered by
        increasing p_c/pc_max of ``y`` (held face nodes first; ties, e.g. a dry region,
        by the distance from the nearest held face): each node is solved after the
        nodes that feed it (Kwok & Tchelepi, J. Comput. Phys. 227 (2007) 706–727).
        """
        lay = self.layout
        p = self.fields.evaluate(y, wet).pressure / self.pc_scale
        dist = np.full(lay.n_nodes, float(lay.n_nodes))
        for f in wet:
            node = lay.face_node[f]
            p[node] = -np.inf
            dist = np.minimum(dist, np.abs(np.arange(lay.n_nodes) - node))
        order = np.lexsort((dist, p))
        blocks = [np.array([lay.content[i]] + ([lay.fiber[lay.fiber_of_node[i]]]
                                                if lay.fiber_of_node[i] >= 0 else []))
                  for i in order]
        return blocks + [np.array([ia]) for ia in lay.absorbed.values()]

    def stretched(self, y, wet, ratio: float, inlet_pressure: bool = False):
        """State ``y`` stretched away from the held faces ``wet`` by ``ratio`` (> 1):
        each node at distance ξ from its nearest held face takes the generalised
        saturation u and fiber state S_f that ``y`` has at ξ/ratio (linear
        interpolation) if that point lies in the node's own layer (else the node keeps
        its value: u and S_f mean different contents in different layers), each held
        face's absorbed volume is multiplied by ``ratio``, the held face nodes keep
        their content. A profile that moves as a function of
        ξ/√t alone (the similarity solution of a sheet wetted from held faces) is
        carried from t to t·ratio² exactly, up to the interpolation.

        ``inlet_pressure``: the nodes whose source point lies within the first
        ``_INLET_CELLS`` cells from a held face take the capillary pressure
        interpolated (from p_c = 0 at the face) instead of u (whose face value is the
        face node's content)."""
        lay = self.layout
        x, _, _ = self.coordinates(y, wet, "u")
        out = x.copy()
        dist, faces, dry_cols = self._stretch_plan(wet)
        if inlet_pressure:
            pressure = self.fields.evaluate(y, wet).pressure
            p_inlet = pressure.copy()
        inlet = np.zeros(lay.n_nodes, bool)    # nodes whose source is next to a face
        for j, (f, nodes, xi, owner, content, fib, fiber_cols) in enumerate(faces):
            xr = xi / ratio
            # a node whose source point ξ/ratio lies in another layer keeps its value
            # (u and S_f mean different contents in different layers)
            upper = np.minimum(np.maximum(np.searchsorted(xi, xr), 1), len(xi) - 1)
            same = (owner[upper] == owner) & (owner[upper - 1] == owner)
            out[content[same]] = np.interp(xr[same], xi, x[content])
            has = (fib >= 0) & same
            if has.any():
                out[lay.fiber[fib[has]]] = np.interp(xr[has], xi[fib >= 0], x[fiber_cols])
            if f in lay.absorbed:
                out[lay.absorbed[f]] = x[lay.absorbed[f]] * ratio
            # over the first ``_INLET_CELLS`` cells from the held face (p_c = 0) the
            # profile is taken piecewise linear in p_c, not in u: stretched by 8 (the
            # first step's cascade), each cell of the shorter step becomes 8, across
            # which p(u) is far from linear next to the inlet (u runs from the face
            # node's content, not the law's u at p_c = 0, and through the bend of a
            # law near saturation), and u put the stretched start's residual next to
            # the inlet at 10³–10⁴ node capacities (the HF135 strip's first step)
            if inlet_pressure and len(nodes) > 1:
                k = min(_INLET_CELLS, len(nodes) - 1)
                first = nodes[1:][(xr[1:] < xi[k]) & same[1:]]
                if np.any(lay.owner[nodes[1:k + 1]] != lay.owner[nodes[1]]):
                    continue   # a layer boundary within those cells: u interpolated
                first = first[lay.owner[first] == lay.owner[nodes[1]]]
                inlet[first] = True
                p_inlet[first] = np.interp(dist[first, j] / ratio, xi[:k + 1],
                                           np.r_[0.0, pressure[nodes[1:k + 1]]])
        if inlet.any():
            out[lay.content[inlet]] = self.u_of_pressure(p_inlet)[inlet]
        # round-off of a dry region (|u|, S_f ~ 1e-40 … 1e-180) is dry: interpolated, its
        # products would underflow in the laws
        out[dry_cols] = np.where(np.abs(out[dry_cols]) < _DRY_ROUND_OFF, 0.0, out[dry_cols])
        return self.to_state(out, wet, "u")

    def _stretch_plan(self, wet):
        """What :meth:`stretched` reads of the grid for the held faces ``wet`` (cached):
        each node's distance from each held face, per held face (in order) the face,
        the nodes nearest to it ordered by that distance ξ, their ξ, owners, content
        unknowns, fiber entries (−1: none) and the fiber unknowns of those with one; and
        the content and fiber unknowns."""
        plan = self._stretch_plans.get(wet)
        if plan is None:
            lay = self.layout
            faces = list(wet)
            dist = np.abs(lay.z[:, None] - np.array([lay.z[lay.face_node[f]] for f in faces]))
            nearest = np.argmin(dist, axis=1)
            per_face = []
            for j, f in enumerate(faces):
                nodes = np.flatnonzero(nearest == j)
                nodes = nodes[np.argsort(dist[nodes, j], kind="stable")]
                fib = lay.fiber_of_node[nodes]
                per_face.append((f, nodes, dist[nodes, j], lay.owner[nodes],
                                 lay.content[nodes], fib, lay.fiber[fib[fib >= 0]]))
            plan = self._stretch_plans[wet] = (dist, per_face,
                                               np.concatenate([lay.content, lay.fiber]))
        return plan

    def bounds(self, wet, kind: str = "u"):
        """Box (lo, hi) of the Newton coordinates that holds every physical state:
        0 ≤ u ≤ u at p_c = 0 of the node's owner (``kind="p"``: 0 ≤ p_c/pc_max ≤ 1),
        0 ≤ S_f ≤ 1."""
        lay = self.layout
        lo = np.full(lay.n_unknowns, -np.inf)
        hi = np.full(lay.n_unknowns, np.inf)
        lo[lay.content] = 0.0
        if kind == "p":
            hi[lay.content] = 1.0
        else:
            hi[lay.content] = self.disc.owner_u_wet()
        for f in wet:
            lo[lay.content[lay.face_node[f]]] = -np.inf
            hi[lay.content[lay.face_node[f]]] = np.inf
        lo[lay.fiber], hi[lay.fiber] = 0.0, 1.0
        return lo, hi


class NewtonCoordinates(contract.NewtonCoordinates):
    """The coordinates in which backward Euler's Newton iterates for one set of held
    faces ``wet`` (:class:`NewtonMap`): generalised saturations u (``kind="u"``) or
    capillary pressures (``"p"``), switched by :meth:`use`; and the permeability floor
    of its continuation."""

    def __init__(self, disc: Discretisation, wet):
        self.disc, self.wet = disc, wet
        self._bounds = {k: disc.newton.bounds(wet, k) for k in ("u", "p")}
        self.kind = "u"
        # only the fibers' box: pore coordinates may leave theirs (the model continues
        # beyond it) once Newton is close to a solution that lies just outside
        lo, hi = (b.copy() for b in self._bounds["u"])
        lo[disc.layout.content], hi[disc.layout.content] = -np.inf, np.inf
        self.relaxed_bounds = (lo, hi)
        self.nodes = int(disc.layout.content.size)
        # the fibers only take up liquid (dS_f/dt ∝ A_w(S_p) G(S_f) ≥ 0 for S_p ≥ 0, in
        # both fiber unknowns, S_f and S_f²; they give liquid back only from overdrawn
        # pores, S_p < 0, where the model continues smoothly); a fiber unknown is its own
        # Newton coordinate in u and in p
        self.monotone = disc.layout.fiber.copy()
        # a backward-Euler step from a uniform state is invariant under x → r x,
        # Δt → r² Δt for the pore equation of one medium on a semi-infinite domain
        # (with gravity, nearly: over a first step its head is small against the
        # capillary pressure); not with fibers (their uptake has its own time scale) or
        # layers (their own lengths), and not through a sheet, which a first step fills
        # (there the continuation does better: a membrane immersion, Δt = 1e-3 s,
        # took 39 iterations instead of 19 from the shorter steps)
        lay = disc.layout
        self.open_ended = lay.domain == "strip"
        self.self_similar = (self.open_ended and lay.fiber.size == 0
                             and np.unique(lay.owner).size == 1)

    def use(self, kind: str) -> None:
        """Iterate in ``kind`` coordinates from now on (``"u"`` or ``"p"``)."""
        self.kind = kind

    @property
    def bounds(self):
        """Box (lo, hi) of the coordinates of the current kind."""
        return self._bounds[self.kind]

    def jacobian_entries(self, t, y, yp, cj):
        """``(x, rows, cols, values)`` of :meth:`NewtonMap.jacobian_entries`."""
        return self.disc.newton.jacobian_entries(y, cj, self.wet, self.kind)

    def to_state(self, x):
        """The state of coordinates ``x``."""
        return self.disc.newton.to_state(x, self.wet, self.kind)

    def set_permeability_floor(self, delta: float) -> None:
        """See :meth:`~mol_paper.transport.fields.FieldEvaluator.set_permeability_floor`."""
        self.disc.fields.set_permeability_floor(delta)

    def sweep_blocks(self, y):
        """The node blocks of :meth:`NewtonMap.sweep_blocks` for state ``y``."""
        return self.disc.newton.sweep_blocks(y, self.wet)

    def stretched(self, y, ratio: float, inlet_pressure: bool = False):
        """See :meth:`NewtonMap.stretched`; None if no face is held."""
        if not self.wet:
            return None
        return self.disc.newton.stretched(y, self.wet, ratio, inlet_pressure)

    def wetted(self, y) -> int:
        """How many nodes of state ``y`` hold liquid: pore-and-fiber content θ above
        ``WET_CONTENT`` (a dimensionless fraction of the node's capacity)."""
        return int(np.count_nonzero(y[self.disc.layout.content] > WET_CONTENT))

    def to_coordinates(self, y):
        """The coordinates ``x`` of state ``y`` (of the current kind)."""
        return self.disc.newton.coordinates(y, self.wet, self.kind)[0]


@kernel
def _chain_rule(vals, col_node, col_fiber, target, dth_du, dth_dv, out):
    """∂F/∂x from ∂F/∂y (``vals``): each θ column times dθ/dx of its node, and
    ∂F/∂v|_x = ∂F/∂v|_θ + ∂F/∂θ · ∂θ/∂v (each θ entry added onto its node's v entry of
    the same row, ``target``)."""
    for e in range(vals.size):
        m = col_node[e]
        out[e] = vals[e] * dth_du[m] if m >= 0 else vals[e]
    for e in range(vals.size):
        if target[e] >= 0:
            out[target[e]] += vals[e] * dth_dv[col_fiber[e]]
    return 0


@kernel
def _contents(pore, x, fiber, fiber_node, coef, content, capacity, floor, a, b, y):
    """Each node's content θ into ``y``: its pore liquid ``pore`` [m] plus the liquid
    of its fibers (``coef`` · S_f of each fiber unknown of ``x``,
    :func:`~mol_paper.laws.fibers.fiber_state`), over its capacity (``pore`` is
    updated in place)."""
    for k in range(fiber.size):
        pore[fiber_node[k]] += coef[k] * fiber_uptake_at(x[fiber[k]], floor, a, b)[0]
    for i in range(content.size):
        y[content[i]] = pore[i] / capacity[i]
    return 0
