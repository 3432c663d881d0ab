"""The fields of a state: from the unknowns (θ, fiber unknown) to the generalised
saturation u, capillary pressure, saturations, fluxes and the pore–fiber exchange, and
their slopes for the Jacobian.

The pores of a node hold ``C θ − (fiber liquid)``; the owner's rounded saturation gives
u from it (closed form, or a Newton iteration within the rounding), and an interface
node, whose pores belong to two layers with one capillary pressure, is solved by a
safeguarded Newton iteration on
its monotone pore content(u). Fluxes are the two-point Kirchhoff fluxes
``q_{i+½} = (Φ(p_{i+1}) − Φ(p_i))/(η Δz)`` of the element's layer (thesis eq. 2.4),
plus, along an inclined strip, gravity: ``q = K̄ (Δp − ρ g sin β Δz)/(η Δz)`` with
the element's secant permeability ``K̄ = ΔΦ/Δp`` for upward flow and the upper node's
for downward flow (:func:`~mol_paper.transport.compiled.body_force_term`).

:class:`FieldEvaluator` packs the discretisation into the index tables and parameter
arrays of :mod:`mol_paper.transport.compiled` once, and holds the work arrays the
compiled residual writes the fields of the last state into (the Jacobian at the same
state reads them; nothing is allocated per call). The fields are a function of the
state, the held faces and the permeability floor alone: each inner solve starts from a
value of the state itself, never from an earlier call's solution, so the residual and
the Jacobian at the same arguments are the same bit for bit whatever was evaluated
before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..laws.fibers import FIT_A, FIT_B, wetted_area_constants
from . import compiled as cc
from .layout import DofLayout
from .options import TransportOptions
from .stack import LayerStack

__all__ = ["LayerBlock", "FiberExchange", "Fields", "FieldEvaluator"]


@dataclass(frozen=True)
class LayerBlock:
    """A layer's nodes and law (at most three layers)."""

    start: int                 # first global node of the layer
    stop: int                  # one past its last global node
    owned_global: np.ndarray   # global nodes this layer owns
    retention: object          # RegularisedLaw


@dataclass(frozen=True)
class FiberExchange:
    """Constants of the pore–fiber exchange ``c_f dv/dt = (A_w/V_f)(S_p) (D/d) G(v)``
    (thesis eq. 2.4b, 2.18–2.21) per fiber entry (``area_k`` and ``area_divisor`` are 1
    without fibers)."""

    rate_coef: np.ndarray           # (D/d)/c_f per fiber entry [1/s · m]
    rate_area: np.ndarray           # rate_coef · c, A_w/V_f = shape(S_p; k) · c
    area_k: float = 1.0             # shape constant k of A_w/V_f
    area_divisor: float = 1.0       # ln(r_max/r_min) d: A_w/V_f = shape / divisor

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
            return cls(rate, rate)
        mm = med[0]
        # A_w/V_f (eq. 2.21) = shape(S_p; k) · c: k, and the rate constant with c folded in
        k, c_area = wetted_area_constants(mm.r_min, mm.r_max, mm.fiber_half_thickness)
        # the ratio itself as wetted_area_ratio writes it: shape / (ln(r_max/r_min) d)
        return cls(rate, rate * c_area, k,
                   np.log(mm.r_max / mm.r_min) * mm.fiber_half_thickness)


class Fields(NamedTuple):
    """The fields of one state (copies: what the read-outs and the Newton map need)."""

    fiber_saturation: np.ndarray   # S_f per fiber entry [-]
    fiber_slope: np.ndarray        # dS_f/dv per fiber entry
    fiber_inflow: np.ndarray       # G(v) of eq. 2.18 per fiber entry
    u: np.ndarray                  # generalised saturation per node [-]
    pressure: np.ndarray           # p_c per node [Pa]
    pressure_slope: np.ndarray     # dp_c/du per node [Pa]
    pore_saturation: np.ndarray    # S_p per layer-node entry [-]
    flux: np.ndarray               # q per element [m/s]
    wetted_area: np.ndarray        # wetted-area shape per fiber entry
    exchange_sign: np.ndarray      # sign of the exchange per fiber entry


class FieldEvaluator:
    """The fields of the states of one discretisation: the packed arrays of the compiled
    residual and Jacobian, and the work arrays that hold the last state's fields."""

    def __init__(self, stack: LayerStack, layout: DofLayout, viscosity: float,
                 options: TransportOptions, body_force: float = 0.0):
        self.layout, self.options = layout, options
        #: gravity along the coordinate, ρ g sin β [Pa/m] (0 through a sheet)
        self.body_force = float(body_force)
        lay = layout
        self.blocks = [LayerBlock(a, b, a + np.flatnonzero(lay.owner[a:b] == j), layer.retention)
                       for j, ((a, b), layer) in enumerate(zip(lay.layer_spans, stack.layers,
                                                               strict=False))]
        self.exchange = FiberExchange.of(stack, layout, options)
        self.u_wet = {f: stack.layers[lay.owner[lay.face_node[f]]].retention.u_wet
                      for f in lay.faces}
        self.wet_saturation = {}
        for f in lay.faces:
            ent = np.flatnonzero(lay.ln_node == lay.face_node[f])[0]
            s, _ = stack.layers[lay.ln_layer[ent]].retention.saturation(self.u_wet[f])
            self.wet_saturation[f] = float(s)
        self._pack_laws(stack)
        self._pack_grid(stack, viscosity)
        #: continuation device of backward Euler's Newton (0 = the model itself)
        self.permeability_floor = 0.0
        self._state = np.full(lay.n_unknowns, np.nan)   # the state of the work arrays
        self._state_wet = None

    def _pack_laws(self, stack: LayerStack) -> None:
        """Kind code, parameter array and (ε, w, K_sat) of each layer's law."""
        kinds, prm, scal = [], [], []
        for layer in stack.layers:
            reg = layer.retention
            kinds.append(reg.law.kernel_kind)
            prm.append(np.asarray(reg.in_u.kernel_parameters(), float))
            scal.append([reg.slope, reg.rounding, float(reg.law.k_sat)])
        # None: every layer's law is linear (kind 0), and the kernels are compiled for that
        self._kinds = None if not any(kinds) else np.array(kinds, np.int64)
        self._prm = np.concatenate(prm)
        self._poff = np.concatenate([[0], np.cumsum([len(q) for q in prm])]).astype(np.int64)
        self._lsc = np.array(scal, float)

    def _pack_grid(self, stack: LayerStack, viscosity: float) -> None:
        """The index tables and constants of nodes, entries, elements, fibers,
        interfaces and faces, and the work arrays."""
        lay, fx = self.layout, self.exchange
        n, n_ln, n_f = lay.n_nodes, len(lay.ln_node), len(lay.fiber_node)
        iface = np.full(n, -1)
        for m, i in enumerate(lay.interfaces):
            iface[i] = m
        self._ni = np.array([lay.owner, iface, lay.content, lay.fiber_of_node], np.int64)
        self._nf = np.array([lay.capacity, lay.own_pore_volume, 1.0 / lay.capacity])
        self._li = np.array([lay.ln_node, lay.ln_layer, lay.ln_owned], np.int64)
        self._lpv = lay.ln_vol * lay.ln_porosity
        # element e joins nodes e and e+1 inside one layer: its two layer-node entries
        # per element 1/(η Δz), gravity's hydrostatic drop ρ g sin β Δz [Pa] and the |Δp|
        # of body_force_term's limit [Pa]
        left, right, el_layer, inv, drop, tol = [], [], [], [], [], []
        for j, (a, b) in enumerate(lay.layer_spans):
            first = int(np.flatnonzero(lay.ln_layer == j)[0])
            left += range(first, first + b - a - 1)
            right += range(first + 1, first + b - a)
            el_layer += [j] * (b - a - 1)
            dz = np.diff(lay.z[a:b])
            inv.append(1.0 / (viscosity * dz))
            drop.append(self.body_force * dz)
            tol.append(np.full(b - a - 1, 1e-6 * stack.layers[j].retention.law.pc_max))
        self._ei = np.array([left, right, el_layer], np.int64).reshape(3, -1)
        self._ef = np.array([np.concatenate(inv), np.concatenate(drop), np.concatenate(tol)])
        self._fi = np.array([lay.fiber_node, lay.fiber_ln, lay.fiber], np.int64).reshape(3, n_f)
        self._ff = np.array([lay.fiber_content_coef, fx.rate_area, fx.rate_coef]).reshape(3, n_f)
        ii, iff = [], []
        for i, (own_e, for_e) in lay.interfaces.items():
            layer = stack.layers[lay.ln_layer[own_e]]
            pore = (lay.ln_vol[own_e] * lay.ln_porosity[own_e]
                    + lay.ln_vol[for_e] * lay.ln_porosity[for_e])
            # the next node inside the owner's layer, whose u starts the solve (−1: an
            # interface too, solved in the same loop)
            a, b = lay.layer_spans[lay.ln_layer[own_e]]
            nb = i + 1 if i == a else i - 1
            ii.append([i, own_e, for_e, nb if a <= nb < b and iface[nb] < 0 else -1])
            iff.append([lay.ln_vol[own_e] * lay.ln_porosity[own_e],
                        lay.ln_vol[for_e] * lay.ln_porosity[for_e],
                        1e-14 * pore,   # content is known to round-off only
                        float(layer.retention.inverse_saturation(2.0))])
        self._ii = np.array(ii, np.int64).reshape(-1, 4).T.copy()
        self._iff = np.array(iff, float).reshape(-1, 4).T.copy()
        face_i, face_f = np.full((2, 2), -1, np.int64), np.zeros((3, 2))
        for f in lay.faces:
            k = 0 if f == "bottom" else 1
            ent = np.flatnonzero(lay.ln_node == lay.face_node[f])[0]
            face_i[:, k] = lay.face_node[f], lay.absorbed.get(f, -1)
            face_f[:, k] = (self.u_wet[f], self.wet_saturation[f],
                            lay.ln_vol[ent] * lay.ln_porosity[ent] * self.wet_saturation[f])
        self._face_i, self._face_f = face_i, face_f
        self._c = np.array([self.options.fiber_floor, fx.area_k, lay.volume_scale, 0.0,
                            FIT_A, FIT_B, fx.area_divisor, float(len(self.blocks) == 1),
                            float(self.body_force != 0.0)])
        self._wn = np.zeros((6, n))
        self._wl = np.zeros((5, n_ln))
        self._wf = np.zeros((7, n_f))
        self._eflux = np.zeros(self._ei.shape[1])
        self._wel = np.zeros((2, self._ei.shape[1]))
        self._wet_flags = {}
        self._liquid = np.zeros((2, n))

    def wet_flags(self, wet) -> np.ndarray:
        """0/1 per face (bottom, top): held in ``wet``."""
        flags = self._wet_flags.get(wet)
        if flags is None:
            flags = self._wet_flags[wet] = np.array(["bottom" in wet, "top" in wet], np.int64)
        return flags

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
            self._c[cc.C_PERM] = self.permeability_floor
            self._state_wet = None

    # -- the compiled evaluations ------------------------------------------------------------
    def compute(self, y, wet) -> None:
        """The fields of state ``y`` with the faces ``wet`` held into the work arrays."""
        cc.evaluate_fields(y, self.wet_flags(wet), self._ni, self._nf, self._li, self._lpv,
                           self._ei, self._ef, self._fi, self._ff, self._ii, self._iff,
                           self._face_i, self._face_f, self._kinds, self._prm,
                           self._poff, self._lsc, self._c, self._wn, self._wl, self._wf,
                           self._eflux)
        self._state[:] = y
        self._state_wet = wet

    def residual(self, y, yp, res, wet) -> None:
        """F(t, y, ẏ) into ``res`` (the fields of ``y`` stay in the work arrays)."""
        cc.residual(y, yp, res, *self._residual_arguments(wet))
        self._state_wet = wet

    def residual_function(self, wet):
        """:meth:`residual` for the held faces ``wet`` as ``f(y, yp, res)``, its
        arguments gathered once (the integrators call it about twice per step: the
        tables and work arrays are bound, so they change in place only)."""
        args = self._residual_arguments(wet)

        def residual(y, yp, res) -> None:
            cc.residual(y, yp, res, *args)
            self._state_wet = wet
        return residual

    def _residual_arguments(self, wet) -> tuple:
        """The arguments of :func:`~.compiled.residual` after ``y, yp, res``."""
        return (self._state, self.wet_flags(wet), self._ni, self._nf, self._li, self._lpv,
                self._ei, self._ef, self._fi, self._ff, self._ii, self._iff,
                self._face_i, self._face_f, self._kinds, self._prm, self._poff, self._lsc,
                self._c, self._wn, self._wl, self._wf, self._eflux)

    def ensure(self, y, wet) -> None:
        """The work arrays hold the fields of ``y`` (computed if they do not)."""
        if self._state_wet != wet or not np.array_equal(self._state, y):
            self.compute(y, wet)

    def jacobian_values(self, y, cj, wet, vals, raw, slot, held_slot, wet_order) -> None:
        """∂F/∂y + cj ∂F/∂ẏ at ``y`` into ``vals`` (:func:`~.compiled.jacobian_values`),
        reusing the fields of the last residual when it was evaluated at ``y``."""
        self.ensure(y, wet)
        cc.jacobian_values(vals, raw, cj, self.wet_flags(wet), slot, held_slot, wet_order,
                           self._ni, self._nf, self._li, self._lpv, self._ei, self._ef,
                           self._fi, self._ff, self._face_i, self._kinds, self._prm,
                           self._poff, self._lsc, self._c, self._wn, self._wl, self._wf,
                           self._wel)

    def breached(self, y, hi, lo, tol: float) -> bool:
        """Whether state ``y`` holds more pore liquid than ``hi`` or less than ``lo`` at a
        node [m], or a fiber saturation beyond [−``tol``, 1 + ``tol``]."""
        return bool(cc.breached(y, self._ni, self._nf, self._fi, self._ff,
                                self.options.fiber_floor, hi, lo, tol))

    def bounds_tables(self) -> tuple:
        """The arguments of :func:`~.compiled.breached` after ``y`` up to ``hi``: the node
        and fiber tables and the fiber floor."""
        return self._ni, self._nf, self._fi, self._ff, float(self.options.fiber_floor)

    def pore_liquid(self, u):
        """Pore liquid per node [m] at generalised saturations ``u``, and its derivative
        in u (the inverse of the fields' inversion)."""
        out = np.empty((2, self.layout.n_nodes))
        cc.pore_liquid_of_u(np.asarray(u, float), self._ni, self._nf, self._li, self._ii,
                            self._iff, self._kinds, self._prm, self._poff, self._lsc, out)
        return out[0], out[1]

    def u_at_pressure(self, p: np.ndarray) -> np.ndarray:
        """u per node [-] at capillary pressures ``p`` [Pa] in its owner's law (closed
        form; the inverse of the fields' p_c(u) to round-off)."""
        out = np.empty(self.layout.n_nodes)
        cc.u_at_pressure_of(np.asarray(p, float), self._ni, self._kinds, self._prm,
                            self._poff, out)
        return out

    def evaluate(self, y, wet) -> Fields:
        """The :class:`Fields` of state ``y`` with the faces ``wet`` held (copies)."""
        self.ensure(y, wet)
        wn, wl, wf = self._wn, self._wl, self._wf
        return Fields(wf[cc.WF_S].copy(), wf[cc.WF_DS].copy(), wf[cc.WF_G].copy(),
                      wn[cc.W_U].copy(), wn[cc.W_P].copy(), wn[cc.W_DP].copy(),
                      wl[cc.WL_SAT].copy(), self._eflux.copy(), wf[cc.WF_AREA].copy(),
                      wf[cc.WF_SIGN].copy())
