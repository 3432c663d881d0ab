"""The DAE ``F(t, y, ẏ) = 0`` of the vertex-centred finite-volume semi-discretisation
of the pore–fiber model: residual, analytic Jacobian, face switching, consistent
derivatives, the physical bounds and the observed fields.

Where the physics lives on the grid (the integrators only see the DAE). The unknowns
(:mod:`mol_paper.transport.layout`): per node θ, the liquid in the control volume
(pores and fibers) divided by its capacity [-], differential, so that liquid is
conserved exactly by the discrete scheme (up to the Newton tolerance); the fiber
unknown v (S_f, or S_f² for the exact form; see
:func:`mol_paper.laws.fibers.fiber_state`) at nodes touching paper, differential; and
for every face that can take up liquid ``A'_f``, the liquid that has crossed from the
face node into the interior [normalised by the domain's capacity]. The liquid
absorbed through the face is ``A'_f`` plus the content of the face's control volume.
Each node's generalised saturation u is that of the layer that *owns* the node (the
adjacent layer with the larger ``pc_max``), so ``p_c = p_c(u)`` is single and
continuous at an interface (:mod:`mol_paper.transport.fields`).

Equations (thesis eq. 2.4, with the exchange read consistently with eq. 2.3):

* pores+fibers, every node: ``C_i dθ_i/dt = q_{i−½} − q_{i+½}`` with the
  two-point Kirchhoff flux ``q_{i+½} = (Φ(p_{i+1}) − Φ(p_i))/(η Δz)`` of the
  element's layer (``Φ = ∫K_p dp``): exact for steady flow through an element,
  and the natural average of a permeability that vanishes at the dry front
  (liquid moves towards higher p_c). A wetted face node is held at p_c = 0
  instead.
* content, every node: ``C_i θ_i = Σ_half-cells V (φ_p S_p + φ_f (1 − φ_p) S_f)``.
* fibers: ``c_f dv/dt = (A_w/V_f)(S_p) (D/d) G(v)``, i.e.
  ``φ_f dS_f/dt = Γ`` (eq. 2.4b, ``c_f = φ_f``, default) or the thesis' weak form
  (eq. 3.4b, ``c_f = φ_f (1 − φ_p)``). The pore sink ``(1 − φ_p) Γ`` needs no term
  of its own: it is the change of the fiber part of θ.
"""

from __future__ import annotations

import numpy as np

from ..laws.fibers import FIT_A, FIT_B, fiber_uptake_at
from .bounds import BoundsCheck
from .fields import FieldEvaluator
from .layout import DofLayout
from .mesh import Mesh
from .newton import NewtonMap
from .options import TransportOptions
from .stack import LayerStack

__all__ = ["Discretisation", "TransportOptions"]


class Discretisation:
    """The DAE of one layer stack on one mesh.

    Parameters
    ----------
    stack : LayerStack
        Layers of the solved domain.
    mesh : Mesh
        Node placement.
    viscosity : float
        Liquid viscosity η [Pa s].
    options : TransportOptions
        Model choices.
    wettable_faces : tuple of {"bottom", "top"}
        Domain faces that may be held at p_c = 0 (each gets an absorbed-volume
        unknown). The mid-plane of a mirrored half is never wettable.
    body_force : float
        Gravity along the coordinate, ρ g sin β [Pa/m] (a wicking strip inclined by β
        from the horizontal, the coordinate pointing up it); 0 through a sheet.
    domain : {"sheet", "strip"}
        What the domain is, for messages (positions as z in µm, or x in mm along a strip).

    Attributes
    ----------
    layout : DofLayout
        Nodes, layer-node entries, faces, the numbering of the unknowns, the sparsity
        pattern and its bands.
    fields : FieldEvaluator
        The fields of a state (u, p_c, saturations, fluxes) and their slopes.
    newton : NewtonMap
        Backward Euler's Newton coordinates of a state.
    """

    def __init__(self, stack: LayerStack, mesh: Mesh, viscosity: float,
                 options: TransportOptions, wettable_faces=("bottom", "top"),
                 body_force: float = 0.0, domain: str = "sheet"):
        self.stack, self.options, self.viscosity = stack, options, viscosity
        self.layout = layout = DofLayout(stack, mesh, wettable_faces, domain)
        self.fields = FieldEvaluator(stack, layout, viscosity, options, body_force)
        self.newton = NewtonMap(self)
        self._bounds = BoundsCheck(self)
        # what the integrators read
        self.n_nodes, self.n_unknowns, self.z = layout.n_nodes, layout.n_unknowns, layout.z
        self.pattern, self.lband, self.uband = layout.pattern, layout.lband, layout.uband
        self.volume_scale = layout.volume_scale
        # liquid a held face node's pores hold (at p_c = 0) [m]
        self._wet_pore_liquid = {}
        for f in layout.faces:
            ent = np.flatnonzero(layout.ln_node == layout.face_node[f])[0]
            self._wet_pore_liquid[f] = float(layout.ln_vol[ent] * layout.ln_porosity[ent]
                                             * self.fields.wet_saturation[f])
        self._jac_cache = {}   # held faces → (JacobianStructure, slots, values)

    def algebraic_indices(self, wet) -> np.ndarray:
        """Indices of algebraic unknowns when the faces in ``wet`` are held at p_c = 0."""
        return self.layout.algebraic(wet)

    # -- the residual ---------------------------------------------------------------------
    def residual(self, t, y, yp, res, wet) -> None:
        """Fill ``res`` with F(t, y, ẏ) for the faces in ``wet`` held at p_c = 0
        (one compiled evaluation: :mod:`mol_paper.transport.compiled`)."""
        self.fields.residual(y, yp, res, wet)

    def residual_function(self, wet):
        """:meth:`residual` for the held faces ``wet`` as ``f(y, yp, res)`` (no ``t``:
        the equations are autonomous), its arguments bound once
        (:meth:`~mol_paper.transport.fields.FieldEvaluator.residual_function`)."""
        return self.fields.residual_function(wet)

    def wet_pore_liquid(self, f) -> float:
        """Liquid the pores of face ``f``'s node hold when it is held at p_c = 0 [m]."""
        return self._wet_pore_liquid[f]

    def _face_content(self, f, y, s_f=None):
        """Liquid in a held face node's control volume (pores full at p_c = 0) [m]."""
        lay = self.layout
        c = self._wet_pore_liquid[f]
        k = lay.fiber_of_node[lay.face_node[f]]
        if k >= 0:
            s_fk = (fiber_uptake_at(float(y[lay.fiber[k]]), self.options.fiber_floor, FIT_A,
                                    FIT_B)[0] if s_f is None else s_f[k])
            c = c + lay.fiber_content_coef[k] * float(s_fk)
        return c

    # -- the Jacobian ---------------------------------------------------------------------
    def jacobian(self, t, y, yp, cj, jac, wet) -> None:
        """Fill the pattern entries of ``jac`` (2-D) with ∂F/∂y + cj ∂F/∂ẏ (analytic)."""
        vals = self._jacobian_into(y, cj, wet)[2]
        np.put(jac, self._jac_cache[wet][0].flat, vals)   # row·n + col: places in the 2-D jac

    def jacobian_structure(self, wet):
        """The :class:`~mol_paper.transport.layout.JacobianStructure` for the held
        faces ``wet`` (cached)."""
        return self._jacobian_plan(wet)[0]

    def _jacobian_plan(self, wet):
        """The structure for ``wet``, where each entry of the layout's blocks and of the
        held rows adds (−1: a dropped row), the held faces in order, and the buffers of
        the coalesced values and of the entries."""
        plan = self._jac_cache.get(wet)
        if plan is None:
            st = self.layout.jacobian_structure(wet)
            n_keep = int(st.keep.sum())
            slot = np.full(len(st.keep), -1, np.int64)
            slot[st.keep] = st.inverse[:n_keep]
            order = np.array([0 if f == "bottom" else 1 for f in wet], np.int64)
            held = st.inverse[n_keep:].astype(np.int64)
            plan = self._jac_cache[wet] = (st, slot, held, order, np.zeros(len(st.rows)),
                                           np.zeros(len(slot) + len(held)))
        return plan

    def jacobian_entries(self, y, cj, wet):
        """(rows, cols, values) of ∂F/∂y + cj ∂F/∂ẏ, sorted by (row, col)."""
        rows, cols, vals = self._jacobian_into(y, cj, wet)
        return rows, cols, vals.copy()

    def _jacobian_into(self, y, cj, wet):
        """:meth:`jacobian_entries` in the plan's value buffer (reused by the next call)."""
        st, slot, held_slot, order, vals, raw = self._jacobian_plan(wet)
        self.fields.jacobian_values(y, float(cj), wet, vals, raw, slot, held_slot, order)
        return st.rows, st.cols, vals

    # -- states ---------------------------------------------------------------------------
    def initial_state(self, wet):
        """Dry sheet (S_p = 0, S_f = 0) with the faces in ``wet`` at p_c = 0, and a consistent ẏ."""
        y = self.switch_faces(np.zeros(self.n_unknowns), (), wet)
        return y, self.consistent_derivative(0.0, y, wet)

    def switch_faces(self, y, wet_before, wet_after):
        """The state after the set of held faces changes from ``wet_before`` to
        ``wet_after``, with the absorbed volume of every face continuous.

        A face that stops being held keeps its node's liquid, which now counts as
        inside the sheet (``A'_f`` takes it over). A face that starts being held
        fills its node's pores at once (p_c = 0), as at t = 0: that liquid is
        absorbed at the switch.
        """
        lay = self.layout
        y = np.array(y, dtype=float)
        for f, ia in lay.absorbed.items():
            node = lay.content[lay.face_node[f]]
            if f in wet_before and f not in wet_after:
                y[ia] += self._face_content(f, y) / self.volume_scale
            elif f in wet_after and f not in wet_before:
                y[ia] -= y[node] * lay.capacity[lay.face_node[f]] / self.volume_scale
                y[node] = self._face_content(f, y) / lay.capacity[lay.face_node[f]]
        return y

    def consistent_derivative(self, t, y, wet):
        """ẏ of the differential unknowns from F(t, y, ẏ) = 0 (each is linear in its ẏ)."""
        res = np.empty_like(y)
        self.residual(t, y, np.zeros_like(y), res, wet)
        yp = -res
        yp[self.algebraic_indices(wet)] = 0.0
        return yp

    def held_face_content(self, f) -> float:
        """Liquid a held face node takes up at once when its face is wetted dry [m]."""
        return self._face_content(f, np.zeros(self.n_unknowns))

    def owner_u_wet(self) -> np.ndarray:
        """u at p_c = 0 of every node's owning layer."""
        return np.array([self.stack.layers[j].retention.u_wet for j in self.layout.owner])

    def pore_deficits(self):
        """The linear map from a state to each node's pore liquid deficit
        ``(pore liquid − pore liquid at p_c = 0)/C`` (≤ 0, and 0 when the pores are full
        at p_c = 0, whatever the fibers hold): ``y[theta] − offset``, minus ``coef ·
        y[cols]`` (the fiber liquid per capacity) at the nodes ``rows`` of ``theta``.

        Exact for the capped fiber law, where the fiber unknown is S_f; with
        ``fiber_floor = 0`` (unknown S_f²) the same linear map is used and it is the
        pore deficit only up to C⁻¹ coef (S_f − S_f²). IDA's error test holds these
        deficits as well as the unknowns (see :class:`~mol_paper.integrate.IDA`).

        Returns
        -------
        theta : ndarray of int
            θ entries, node by node.
        offset : ndarray
            Pore liquid at p_c = 0 per capacity of each node [-].
        rows, cols : ndarray of int
            θ entries of fiber nodes, and their fiber entries.
        coef : ndarray
            Fiber liquid at S_f = 1 per capacity of the node [-].
        """
        lay = self.layout
        offset = self.fields.pore_liquid(self.owner_u_wet())[0] / lay.capacity
        return (lay.content.copy(), offset, lay.content[lay.fiber_node], lay.fiber.copy(),
                lay.fiber_content_coef / lay.capacity[lay.fiber_node])

    def bounds_violation(self, y, wet, p_tol: float, tol: float):
        """The breach of the physical bounds in state ``y``, or None.

        Checks p_c ≥ −``p_tol`` [Pa] at every node (no liquid overpressure: the only
        prescribed pressure is p_c = 0 on held faces and a sheet starts dry, so by
        the maximum principle p_c ≥ 0), pore saturation ≥ −``tol`` and fiber
        saturation in [−``tol``, 1 + ``tol``] [-]. The test reads the liquid contents
        only (no inversion, no cached fields touched), so the integrators can call it
        on every accepted step; only a breach computes the fields.

        Returns
        -------
        str or None
            What breaks which bound where, e.g. ``"capillary pressure = -3.2e+05 Pa
            at z = 5.9 µm (allowed ≥ -1e+03 Pa)"``.
        """
        return self._bounds.violation(y, wet, p_tol, tol)

    def step_checker(self, wet, p_tol: float, tol: float, allowed: float, held: float,
                     top: np.ndarray):
        """The bounds test of :meth:`bounds_violation` and the test that the liquid taken
        up did not fall by more than ``allowed`` of the liquid held (``held`` [m] at
        t = 0 plus the most taken up, ``top[0]`` [m]) as one compiled call per state:
        :meth:`~mol_paper.transport.bounds.BoundsCheck.step_checker`."""
        return self._bounds.step_checker(wet, p_tol, tol, allowed, held, top)

    # -- read-out ---------------------------------------------------------------------------
    def front_probe(self, position: float) -> tuple[int, float]:
        """``(entry, weight)`` of the layer-node entries around ``position`` [m]: the
        pore saturation there is ``(1 − weight) S[entry] + weight S[entry + 1]``
        (linear interpolation along the coordinate, within one layer)."""
        z = self.layout.ln_z
        i = int(np.clip(np.searchsorted(z, position, side="right") - 1, 0, len(z) - 2))
        if z[i + 1] == z[i]:   # an interface entry pair: the next layer's element
            i += 1
        return i, float(np.clip((position - z[i]) / (z[i + 1] - z[i]), 0.0, 1.0))

    def probe_saturation(self, y, wet, entry: int, weight: float) -> float:
        """The pore saturation of state ``y`` at a :meth:`front_probe` [-]."""
        s = self.fields.evaluate(y, wet).pore_saturation
        return float((1.0 - weight) * s[entry] + weight * s[entry + 1])

    def inlet_flux(self, y, wet, face: str = "bottom") -> float:
        """The Darcy flux entering through a held ``face`` [m/s]: the flux of its
        element plus what its node's fibers take up (the rate of the absorbed volume);
        0 for a face not held."""
        lay = self.layout
        if face not in wet:
            return 0.0
        yp = self.consistent_derivative(0.0, y, wet)
        rate = yp[lay.absorbed[face]] * self.volume_scale
        k = lay.fiber_of_node[lay.face_node[face]]
        if k >= 0:
            slope = self.fields.evaluate(y, wet).fiber_slope[k]
            rate += lay.fiber_content_coef[k] * slope * yp[lay.fiber[k]]
        return float(rate)

    def describe_unknown(self, i: int) -> str:
        """Which unknown index ``i`` is and where it sits
        (:meth:`~mol_paper.transport.layout.DofLayout.describe_unknown`)."""
        return self.layout.describe_unknown(i, self.stack.layers)

    def absorbed(self, y, wet, s_f=None) -> dict:
        """Liquid that has entered through each wettable face [m]: what crossed into
        the interior plus what a held face node holds (``s_f``: the state's fiber
        saturations, if the caller has them)."""
        return {f: y[ia] * self.volume_scale + (self._face_content(f, y, s_f) if f in wet
                                                else 0.0)
                for f, ia in self.layout.absorbed.items()}

    def observe(self, y, wet):
        """Physical fields of one state.

        Returns a dict with per layer-node arrays ``capillary_pressure`` [Pa],
        ``pore_saturation`` [-] and ``fiber_saturation`` [-] (nan without fibers),
        both the physical saturations in [0, 1], and scalars ``liquid`` (the volume
        they hold per area [m]), ``excess`` (what the state holds beyond them [m]:
        the saturated zone's pseudo-compressed liquid, ≤ ε of its pore volume, plus
        any tolerance-level excursion of a saturation outside [0, 1]; so ``liquid +
        excess`` is the state's liquid content, which the scheme conserves) and
        ``absorbed`` (per wettable face [m]).
        """
        lay = self.layout
        fld = self.fields.evaluate(y, wet)
        sat, s_f = fld.pore_saturation, fld.fiber_saturation
        pore_sat = np.clip(sat, 0.0, 1.0)
        fiber_sat = np.clip(s_f, 0.0, 1.0)
        fs = np.full(len(lay.ln_node), np.nan)
        fs[lay.fiber_ln] = fiber_sat
        pore_vol = lay.ln_vol * lay.ln_porosity
        coef = lay.fiber_content_coef
        liquid = float(pore_vol @ pore_sat + coef @ fiber_sat)
        excess = float(pore_vol @ (sat - pore_sat) + coef @ (s_f - fiber_sat))
        absorbed = self.absorbed(y, wet, s_f)
        return dict(capillary_pressure=fld.pressure[lay.ln_node], pore_saturation=pore_sat,
                    fiber_saturation=fs, liquid=liquid, excess=excess, absorbed=absorbed)
