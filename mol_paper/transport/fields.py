"""The fields of a state: from the unknowns (θ, fiber unknown) to the generalised
saturation u, capillary pressure, saturations, fluxes and the pore–fiber exchange, and
their slopes for the Jacobian.

The pores of a node hold ``C θ − (fiber liquid)``; the owner's law gives u from it in
closed form (a single layer) or per layer, and an interface node, whose pores belong to
two layers with one capillary pressure, is solved by a safeguarded Newton iteration on
its monotone pore content(u). Fluxes are the two-point Kirchhoff fluxes
``q_{i+½} = (Φ(p_{i+1}) − Φ(p_i))/(η Δz)`` of the element's layer (thesis eq. 2.4),
plus, along an inclined strip, gravity: ``q = K̄ (Δp − ρ g sin β Δz)/(η Δz)`` with
the element's secant permeability ``K̄ = ΔΦ/Δp`` for upward flow and the upper node's
for downward flow (:func:`body_force_flux`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..laws.fibers import exchange_sign, fiber_state, wetted_area_constants, wetted_area_shape
from .layout import DofLayout
from .options import TransportOptions
from .stack import LayerStack

__all__ = ["LayerBlock", "FiberExchange", "Fields", "Slopes", "FieldEvaluator",
           "body_force_flux"]


# ---- gravity: the body-force part of the flux, all in this block --------------------
def body_force_flux(phi, k, dk, p, drop, tol):
    """What gravity adds to the element fluxes, times η Δz, and its derivatives.

    Darcy's ``q = (K/η)(∂p_c/∂x − ρ g sin β)`` on an element, with the hydrostatic
    drop ``Δ_g = ρ g sin β Δz`` [Pa] and ``r = Δp − Δ_g`` (> 0: the liquid moves up,
    from node i to node i+1), is ``q = K̄ r/(η Δz)`` with

    * r ≥ 0: the secant permeability ``K̄ = ΔΦ/Δp``, so ``q = (ΔΦ − K̄ Δ_g)/(η Δz)``
      (the Kirchhoff flux, thesis eq. 2.4, without gravity); its limit
      ``(K_i + K_{i+1})/2`` where ``|Δp| ≤ tol`` (agrees to O(Δp²), no cancellation);
    * r < 0: the permeability of the upper node, ``K̄ = K_{i+1}``, where the liquid
      comes from: a node without mobile liquid (K = 0, dry) cannot drain downwards,
      which the secant mean (positive when node i is wet) would let it do.

    q is continuous (0 at r = 0 on both sides), and ``r = 0``, the hydrostatic
    profile, is an exact discrete steady state whatever the mean.

    Parameters
    ----------
    phi, k, dk, p : ndarray
        Φ [m² Pa], K = dΦ/dp [m²], dK/dp [m²/Pa] and p_c [Pa] at the nodes of a layer
        (``dk`` may be None when only the term is wanted).
    drop : ndarray
        Δ_g per element [Pa].
    tol : float
        |Δp| below which the secant is replaced by the mean of the node values [Pa].

    Returns
    -------
    term, d_left, d_right : ndarray
        ``q η Δz − ΔΦ`` per element [m² Pa] and its derivatives in the element's left
        and right p_c [m²] (None without ``dk``).
    """
    dphi, dp = phi[1:] - phi[:-1], p[1:] - p[:-1]
    k_left, k_right = k[:-1], k[1:]
    small = np.abs(dp) <= tol
    safe = np.where(small, 1.0, dp)
    kbar = np.where(small, 0.5 * (k_left + k_right), dphi / safe)
    r = dp - drop
    up = r >= 0.0
    term = np.where(up, -kbar * drop, k_right * r - dphi)
    if dk is None:
        return term, None, None
    # ∂K̄/∂p_{i+1} = (K_{i+1} − K̄)/Δp, ∂K̄/∂p_i = (K̄ − K_i)/Δp; both K'/2 in the limit
    half = np.where(dp != 0.0, 0.5 * (k_right - k_left) / safe, 0.0)
    dk_right = np.where(small, half, (k_right - kbar) / safe)
    dk_left = np.where(small, half, (kbar - k_left) / safe)
    d_left = np.where(up, -dk_left * drop, k_left - k_right)
    d_right = np.where(up, -dk_right * drop, dk[1:] * r)
    return term, d_left, d_right
# ---- end of gravity -----------------------------------------------------------------


@dataclass(frozen=True)
class LayerBlock:
    """Per-layer data the residual loops over (at most three layers)."""

    start: int                 # first global node of the layer
    stop: int                  # one past its last global node
    ln_start: int              # first layer-node entry
    owned: np.ndarray          # block-local positions of nodes this layer owns
    foreign: np.ndarray        # block-local positions of nodes owned by a neighbour
    owned_global: np.ndarray   # the same as global node numbers
    foreign_global: np.ndarray
    inv_eta_dz: np.ndarray     # 1/(η Δz) per element [1/(Pa s m)]
    retention: object          # RegularisedLaw
    porosity: float
    k_sat: float               # the law's saturated permeability [m²]


@dataclass(frozen=True)
class FiberExchange:
    """Constants of the pore–fiber exchange ``c_f dv/dt = (A_w/V_f)(S_p) (D/d) G(v)``
    (thesis eq. 2.4b, 2.18–2.21) per fiber entry; ``area_args`` is None without fibers."""

    rate_coef: np.ndarray           # (D/d)/c_f per fiber entry [1/s · m]
    area_args: tuple | None         # (r_min, r_max, d) of the fibrous layer [m]
    area_k: float | None = None     # shape constant k of A_w/V_f = shape(S_p; k) · c
    rate_area: np.ndarray | None = None   # rate_coef · c
    area_divisor: float | None = None     # ln(r_max/r_min) d: A_w/V_f = shape / divisor

    @classmethod
    def of(cls, stack: LayerStack, layout: DofLayout,
           options: TransportOptions) -> "FiberExchange":
        layers = stack.layers
        med = [layers[j].medium for j in layout.ln_layer[layout.fiber_ln]]
        # c_f = φ_f (eq. 2.4b, "consistent") or φ_f (1 − φ_p) (eq. 3.4b, "weak_form")
        c_f = np.array([mm.fiber_capacity * (1 - mm.porosity) if options.exchange == "weak_form"
                        else mm.fiber_capacity for mm in med])
        rate = np.array([mm.fiber_diffusivity / mm.fiber_half_thickness
                         for mm in med]) / np.where(c_f > 0, c_f, 1.0)
        if not med:
            return cls(rate, None)
        mm = med[0]
        args = (mm.r_min, mm.r_max, mm.fiber_half_thickness)
        # A_w/V_f (eq. 2.21) = shape(S_p; k) · c: k, and the rate constant with c folded in
        k, c_area = wetted_area_constants(*args)
        # the ratio itself as wetted_area_ratio writes it: shape / (ln(r_max/r_min) d)
        return cls(rate, args, k, rate * c_area,
                   np.log(mm.r_max / mm.r_min) * mm.fiber_half_thickness)


class Fields(NamedTuple):
    """The fields of one state (what the residual needs)."""

    fiber_saturation: np.ndarray   # S_f per fiber entry [-]
    fiber_slope: np.ndarray        # dS_f/dv per fiber entry
    fiber_inflow: np.ndarray       # G(v) of eq. 2.18 per fiber entry
    u: np.ndarray                  # generalised saturation per node [-]
    pressure: np.ndarray           # p_c per node [Pa]
    pressure_slope: np.ndarray     # dp_c/du per node [Pa]
    pore_saturation: np.ndarray    # S_p per layer-node entry [-]
    pore_saturation_slope: np.ndarray | None   # dS_p/du per entry (None: not yet computed)
    flux: np.ndarray               # q per element [m/s]
    wetted_area: np.ndarray | None   # wetted-area shape per fiber entry
    exchange_sign: np.ndarray | None  # sign of the exchange per fiber entry


class Slopes(NamedTuple):
    """What the Jacobian needs beyond :class:`Fields`."""

    pore_saturation_slope: np.ndarray   # dS_p/du per layer-node entry
    flux_left: np.ndarray      # ∂q_e/∂u of the element's left node, times dp/du [m/s]
    flux_right: np.ndarray     # the same for its right node
    du_dcontent: np.ndarray    # du/dθ per node (0 at held faces)
    du_dfiber: np.ndarray      # du/dv per fiber entry (0 at held faces)
    fiber_inflow_slope: np.ndarray   # dG/dv per fiber entry


class FieldEvaluator:
    """The fields of the states of one discretisation, with the warm starts of its
    inversions and a cache of the last state's fields (the Jacobian is evaluated at the
    state of the last residual call)."""

    def __init__(self, stack: LayerStack, layout: DofLayout, viscosity: float,
                 options: TransportOptions, body_force: float = 0.0):
        self.layout, self.options = layout, options
        lay = layout
        self.blocks = []
        for j, ((a, b), layer) in enumerate(zip(lay.layer_spans, stack.layers, strict=False)):
            own = lay.owner[a:b] == j
            dz = np.diff(lay.z[a:b])
            self.blocks.append(LayerBlock(
                a, b, int(np.flatnonzero(lay.ln_layer == j)[0]), np.flatnonzero(own),
                np.flatnonzero(~own), a + np.flatnonzero(own), a + np.flatnonzero(~own),
                1.0 / (viscosity * dz), layer.retention, layer.medium.porosity,
                float(layer.retention.law.k_sat)))
        self.exchange = FiberExchange.of(stack, layout, options)
        self.single = len(self.blocks) == 1
        # gravity along the coordinate, ρ g sin β [Pa/m]: per block the hydrostatic drop
        # of each element [Pa] and the |Δp| of body_force_flux's limit; None without it
        self.gravity = None
        if body_force:
            self.gravity = [(body_force * np.diff(lay.z[b.start:b.stop]),
                             1e-6 * b.retention.law.pc_max) for b in self.blocks]
        # interface node → (owner's block, other block), half-cell volumes, pore volume,
        # the largest u of the bracket of its solve
        self.interfaces, self._iface_vol, self._iface_guess = {}, {}, {}
        self._iface_pore_volume, self._iface_u_max = {}, {}
        for i, (own_e, for_e) in lay.interfaces.items():
            self.interfaces[i] = (self.blocks[lay.ln_layer[own_e]],
                                  self.blocks[lay.ln_layer[for_e]])
            self._iface_vol[i] = (lay.ln_vol[own_e], lay.ln_vol[for_e])
            self._iface_pore_volume[i] = (lay.ln_vol[own_e] * lay.ln_porosity[own_e]
                                          + lay.ln_vol[for_e] * lay.ln_porosity[for_e])
            self._iface_u_max[i] = float(
                stack.layers[lay.ln_layer[own_e]].retention.inverse_saturation(2.0))
        self.u_wet = {f: stack.layers[lay.owner[lay.face_node[f]]].retention.u_wet
                      for f in lay.faces}
        self.wet_saturation = {}
        for f in lay.faces:
            ent = np.flatnonzero(lay.ln_node == lay.face_node[f])[0]
            s, _ = stack.layers[lay.ln_layer[ent]].retention.saturation(self.u_wet[f])
            self.wet_saturation[f] = float(s)
        # the layout's arrays the fields read at every call, bound here (the residual is
        # overhead-bound: an attribute hop costs ~1 % of a single-layer residual)
        self._content_s, self._fiber_s = lay.content_slice, lay.fiber_slice
        self._fiber_node_s, self._fiber_ln_s = lay.fiber_node_slice, lay.fiber_ln_slice
        self._capacity, self._coef = lay.capacity, lay.fiber_content_coef
        self._own_pore_volume = lay.own_pore_volume
        self._cache = None
        #: the last state's u per node: the warm start of the next inversion
        self.u_guess = None
        #: continuation device of backward Euler's Newton (0 = the model itself)
        self.permeability_floor = 0.0

    def set_permeability_floor(self, delta: float) -> None:
        """Add ``delta`` × K_sat of each layer to its permeability (Φ(p) + δ K_sat p).

        A continuation device of backward Euler's Newton only: with δ > 0 the
        permeability no longer vanishes in dry pores, so one Newton iteration can
        move a wetting front across many cells (with δ = 0 the linearisation at a dry
        node does not see its dry neighbour, and the front advances one cell per
        iteration). The model itself is δ = 0; every accepted step is solved there.
        """
        if not (math.isfinite(delta) and delta >= 0.0):
            raise ValueError(f"permeability floor delta = {delta!r} must be ≥ 0 and finite")
        if delta != self.permeability_floor:
            self.permeability_floor = float(delta)
            self._cache = None

    # -- u of the pore liquid -------------------------------------------------------------
    def owner_u(self, pore_liquid, wet, saturation=None) -> np.ndarray:
        """Generalised saturation u per node from the pore liquid of its control volume [m].

        Pure nodes invert S(u) in closed form; interface nodes (pores of two
        layers) by a safeguarded Newton iteration on the monotone content(u).
        ``saturation``: the single layer's pore liquid per pore volume, if the caller
        has it already.
        """
        lay = self.layout
        if self.single:
            if saturation is None:
                saturation = pore_liquid / lay.own_pore_volume
            # warm start of the rounding's Newton solve: the last state's u
            u = self.blocks[0].retention.inverse_saturation(saturation, self.u_guess)
            self.u_guess = u
        else:
            u = np.empty(lay.n_nodes)
            guess = self.u_guess
            for b in self.blocks:
                own = b.owned_global
                s = pore_liquid[own] / lay.own_pore_volume[own]
                u[own] = b.retention.inverse_saturation(s, None if guess is None else guess[own])
            self.u_guess = u.copy()
        for i, (bo, bf) in self.interfaces.items():
            u[i] = self._solve_interface(i, bo, bf, pore_liquid[i])
        for f in wet:
            u[lay.face_node[f]] = self.u_wet[f]
        return u

    def interface_content(self, i, bo, bf, u):
        """Pore liquid of interface node ``i`` [m] and its derivative in u."""
        ro, rf = bo.retention, bf.retention
        p, dp = ro.pressure_scalar(u)
        so, dso = ro.saturation_scalar(u)
        sf, dsf = rf.saturation_at_pressure_scalar(p)
        vo, vf = self._iface_vol[i]
        content = vo * bo.porosity * so + vf * bf.porosity * sf
        return content, vo * bo.porosity * dso + vf * bf.porosity * dsf * dp

    def _solve_interface(self, i, bo, bf, target):
        """u at interface node ``i`` holding ``target`` pore liquid: Newton, kept in a bracket."""
        lo, hi = -1.0, self._iface_u_max[i]
        tol = 1e-14 * self._iface_pore_volume[i]   # content is known to round-off only
        u = self._iface_guess.get(i, 0.0)   # the last solution: Newton then needs 1–3 steps
        for _ in range(60):
            c, dc = self.interface_content(i, bo, bf, u)
            f = c - target
            if abs(f) <= tol:
                break
            if f > 0:
                hi = u
            else:
                lo = u
            un = u - f / dc
            if not (lo < un < hi):
                un = 0.5 * (lo + hi)
            if abs(un - u) <= 1e-15 * max(1.0, abs(u)):
                u = un
                break
            u = un
        self._iface_guess[i] = u
        return u

    def pore_liquid(self, u):
        """Pore liquid per node [m] at generalised saturations ``u``, and its derivative
        in u (the inverse of :meth:`owner_u`)."""
        lay = self.layout
        content, d = np.empty(lay.n_nodes), np.empty(lay.n_nodes)
        for b in self.blocks:
            own = b.owned_global
            s, ds = b.retention.saturation(u[own])
            content[own] = lay.own_pore_volume[own] * s
            d[own] = lay.own_pore_volume[own] * ds
        for i, (bo, bf) in self.interfaces.items():
            content[i], d[i] = self.interface_content(i, bo, bf, u[i])
        return content, d

    # -- the fields -------------------------------------------------------------------------
    def evaluate(self, y, wet) -> Fields:
        """The :class:`Fields` of state ``y`` with the faces ``wet`` held (cached: the
        last state's)."""
        cache = self._cache
        key = y.tobytes()   # the state's bytes: a cheaper test than np.array_equal
        if cache is not None and cache[0] == wet and cache[1] == key:
            return cache[2]
        s_f, ds_dm, g, _ = fiber_state(y[self._fiber_s], self.options.fiber_floor,
                                       derivative=False)
        pore_liquid = self._capacity * y[self._content_s]
        if len(s_f):
            pore_liquid[self._fiber_node_s] -= self._coef * s_f
        if self.single:
            u, p, dp, sat, dsat, q = self._single_layer(pore_liquid, wet)
        else:
            u, p, dp, sat, dsat, q = self._layers(pore_liquid, wet)
        if len(s_f):
            # the exchange's S_p-dependence, for the residual and the Jacobian alike
            area = wetted_area_shape(sat[self._fiber_ln_s], self.exchange.area_k)
            sign = exchange_sign(area, g)
        else:
            area = sign = None
        fields = Fields(s_f, ds_dm, g, u, p, dp, sat, dsat, q, area, sign)
        self._cache = (wet, key, fields)
        return fields

    def _single_layer(self, pore_liquid, wet):
        """u, p_c, dp_c/du, S_p, None and q of a single layer (the fast path)."""
        b = self.blocks[0]
        # S_p(u) is the pore liquid per pore volume that u is solved from (to round-off;
        # held faces: S_p(u_wet)); dS_p/du only when the Jacobian asks for it
        sat = pore_liquid / self._own_pore_volume
        u = self.owner_u(pore_liquid, wet, sat)
        p, dp = b.retention.pressure(u)
        for f in wet:
            sat[self.layout.face_node[f]] = self.wet_saturation[f]
        phi = b.retention.kirchhoff(p)
        q = (phi[1:] - phi[:-1]) * b.inv_eta_dz
        if self.permeability_floor:
            q += (self.permeability_floor * b.k_sat) * (p[1:] - p[:-1]) * b.inv_eta_dz
        if self.gravity is not None:
            q += self._body_force(0, b, p, phi)[0] * b.inv_eta_dz
        return u, p, dp, sat, None, q

    def _layers(self, pore_liquid, wet):
        """u, p_c, dp_c/du, S_p, dS_p/du and q of several layers."""
        lay = self.layout
        u = self.owner_u(pore_liquid, wet)
        p = np.empty(lay.n_nodes)
        dp = np.empty(lay.n_nodes)
        sat = np.empty(len(lay.ln_node))
        dsat = np.empty(len(lay.ln_node))
        flux = []
        for b in self.blocks:
            p[b.owned_global], dp[b.owned_global] = b.retention.pressure(u[b.owned_global])
        for b in self.blocks:
            pb = p[b.start:b.stop]
            s, ds = b.retention.saturation(u[b.start:b.stop])
            for j, jg in zip(b.foreign.tolist(), b.foreign_global.tolist(), strict=True):
                # interface node of a neighbour's: this layer's S_p at the shared p_c
                sf, dsf = b.retention.saturation_at_pressure_scalar(float(pb[j]))
                s[j] = sf
                ds[j] = dsf * dp[jg]
            sl = slice(b.ln_start, b.ln_start + len(pb))
            sat[sl] = s
            dsat[sl] = ds
            phi = b.retention.kirchhoff(pb)
            gravity = (None if self.gravity is None else
                       self._body_force(len(flux), b, pb, phi)[0])
            if self.permeability_floor:
                phi = phi + (self.permeability_floor * b.k_sat) * pb
            q = (phi[1:] - phi[:-1]) * b.inv_eta_dz
            if gravity is not None:
                q += gravity * b.inv_eta_dz
            flux.append(q)
        return u, p, dp, sat, dsat, np.concatenate(flux)

    def _body_force(self, j, b, pb, phi=None, slopes=False, k=None):
        """:func:`body_force_flux` of block ``j`` (``b``) at its p_c ``pb`` (Φ and
        K = dΦ/dp if known; with ``slopes`` also its derivatives)."""
        drop, tol = self.gravity[j]
        if phi is None:
            phi = b.retention.kirchhoff(pb)
        if k is None:
            k = b.retention.kirchhoff_derivative(pb)
        dk = None
        if slopes:   # dK/dp = dK_p/dS · dS/dp_c of the law
            law = b.retention.law
            dk = law.permeability_derivative(law.saturation(pb)) * law.saturation_derivative(pb)
        return body_force_flux(phi, k, dk, pb, drop, tol)

    def slopes(self, y, wet, fields: Fields) -> Slopes:
        """The :class:`Slopes` of state ``y`` (whose fields are ``fields``)."""
        lay = self.layout
        u, p, dp = fields.u, fields.pressure, fields.pressure_slope
        dsat = fields.pore_saturation_slope
        if dsat is None:
            dsat = self.blocks[0].retention.saturation(u)[1]
        dg = fiber_state(y[lay.fiber], self.options.fiber_floor)[3]
        dq_left, dq_right = [], []
        for j, b in enumerate(self.blocks):
            k = b.retention.kirchhoff_derivative(p[b.start:b.stop])
            if self.permeability_floor:
                k = k + self.permeability_floor * b.k_sat
            if self.gravity is not None:   # (K before the floor: the flux's own)
                _, g_left, g_right = self._body_force(
                    j, b, p[b.start:b.stop], slopes=True,
                    k=b.retention.kirchhoff_derivative(p[b.start:b.stop]) if
                    self.permeability_floor else k)
                dpb = dp[b.start:b.stop]
                dq_left.append((-k[:-1] + g_left) * dpb[:-1] * b.inv_eta_dz)
                dq_right.append((k[1:] + g_right) * dpb[1:] * b.inv_eta_dz)
                continue
            k = k * dp[b.start:b.stop]
            dq_left.append(-k[:-1] * b.inv_eta_dz)
            dq_right.append(k[1:] * b.inv_eta_dz)
        # du/dθ and du/dm per node (0 at held faces)
        if self.single:
            dpore = lay.own_pore_volume * dsat
            dq_left, dq_right = dq_left[0], dq_right[0]
        else:
            dpore = np.bincount(lay.ln_node, lay.ln_vol * lay.ln_porosity * dsat, lay.n_nodes)
            dq_left, dq_right = np.concatenate(dq_left), np.concatenate(dq_right)
        du_dth = lay.capacity / dpore
        du_dm = -lay.fiber_content_coef * fields.fiber_slope / dpore[lay.fiber_node]
        for f in wet:
            node = lay.face_node[f]
            du_dth[node] = 0.0
            if lay.fiber_of_node[node] >= 0:
                du_dm[lay.fiber_of_node[node]] = 0.0
        return Slopes(dsat, dq_left, dq_right, du_dth, du_dm, dg)

