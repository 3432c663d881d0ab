"""The physical bounds of a state: no liquid overpressure, saturations in [0, 1].

Read from the liquid contents only (no inversion, no cached fields touched), so the
integrators can test every accepted step; only a breach computes the fields, to say
where it is.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from . import compiled as cc

if TYPE_CHECKING:
    from .dae import Discretisation

__all__ = ["BoundsCheck"]


class BoundsCheck:
    """The test of :meth:`~mol_paper.transport.dae.Discretisation.bounds_violation`
    for one discretisation (its ranges cached per (p_tol, tol, held faces))."""

    def __init__(self, disc: Discretisation):
        self.disc = disc
        self._key = None     # (p_tol, tol, wet) of the cached ranges
        self._range = None   # (most, least) pore liquid per node [m]

    def overpressure_content(self, p_tol: float) -> np.ndarray:
        """Pore liquid per node [m] at p_c = −``p_tol`` (the saturated zone's
        pseudo-compressibility stores a little more there than at p_c = 0)."""
        disc = self.disc
        owner = disc.layout.owner
        u = disc.owner_u_wet()
        for _ in range(30):   # Newton on the decreasing, smooth p_c(u) of each owner
            p, dp = np.empty(disc.n_nodes), np.empty(disc.n_nodes)
            for j, layer in enumerate(disc.stack.layers):
                own = owner == j
                p[own], dp[own] = layer.retention.pressure(u[own])
            step = (p + p_tol) / dp
            u = u - step
            if np.all(np.abs(step) <= 1e-14 * np.abs(u)):
                break
        return disc.fields.pore_liquid(u)[0]

    def ranges(self, wet, p_tol: float, tol: float) -> tuple[np.ndarray, np.ndarray]:
        """(most, least) pore liquid per node [m] for ``p_tol`` [Pa], ``tol`` [-] and the
        held faces ``wet`` (cached)."""
        key = (p_tol, tol, wet)
        if self._key != key:
            lay = self.disc.layout
            pore_volume = np.bincount(lay.ln_node, lay.ln_vol * lay.ln_porosity, lay.n_nodes)
            # most and least pore liquid per node; a held face node is full at p_c = 0 by
            # its equation: its pores are not tested
            hi, lo = self.overpressure_content(p_tol), -tol * pore_volume
            held = [lay.face_node[f] for f in wet]
            hi[held], lo[held] = np.inf, -np.inf
            self._key, self._range = key, (hi, lo)
        return self._range

    def step_checker(self, wet, p_tol: float, tol: float, allowed: float, held: float,
                     top: np.ndarray):
        """The per-step check of :class:`~mol_paper.transport.phase.Phase` as one compiled
        call on preallocated arrays (:func:`~mol_paper.transport.compiled.step_check`):
        ``check(y)`` → 0 (accepted), 1 (a bound breached) or 2 (the liquid taken up fell
        by more than ``allowed`` of the liquid held, ``held`` [m] at t = 0 plus the most
        taken up, ``top[0]`` [m], which it updates)."""
        disc = self.disc
        lay, fld = disc.layout, disc.fields
        hi, lo = (np.array(r) for r in self.ranges(wet, p_tol, tol))
        ui, uf = [], []
        for f, ia in lay.absorbed.items():   # the order of Discretisation.absorbed
            k = int(lay.fiber_of_node[lay.face_node[f]]) if f in wet else -1
            ui.append([ia, int(f in wet), k])
            uf.append([disc.wet_pore_liquid(f) if f in wet else 0.0,
                       float(lay.fiber_content_coef[k]) if k >= 0 else 0.0])
        ui = np.array(ui, np.int64).reshape(-1, 3).T.copy()
        uf = np.array(uf, float).reshape(-1, 2).T.copy()
        us = np.array([disc.volume_scale, allowed, held, 1e-13 * disc.volume_scale])
        args = (*fld.bounds_tables(), hi, lo, float(tol), np.empty(lay.n_nodes), ui, uf, us,
                top)
        step_check = cc.step_check

        def check(y) -> int:
            return step_check(y, *args)
        return check

    def violation(self, y, wet, p_tol: float, tol: float):
        """What breaks which bound where in state ``y``, or None."""
        disc = self.disc
        lay = disc.layout
        hi, lo = self.ranges(wet, p_tol, tol)
        if not disc.fields.breached(y, hi, lo, tol):
            return None
        v = y[lay.fiber_slice]
        s_f = v if disc.options.fiber_floor > 0 else np.sqrt(np.maximum(v, 0.0))
        pore = lay.capacity * y[lay.content_slice]
        if len(s_f):
            pore[lay.fiber_node_slice] -= lay.fiber_content_coef * s_f
        return self._describe(y, wet, p_tol, tol, pore, hi, lo, (pore > hi).any())

    def _describe(self, y, wet, p_tol, tol, pore, hi, lo, over) -> str:
        """The message of a breach."""
        lay = self.disc.layout
        fld = self.disc.fields.evaluate(y, wet)
        p, sat, s_f = fld.pressure, fld.pore_saturation, fld.fiber_saturation
        if over:
            i = int(np.argmin(p))
            return (f"capillary pressure = {p[i]:.3g} Pa at {lay.where(lay.z[i])} "
                    f"(allowed ≥ {-p_tol:.3g} Pa)")
        if sat.min() < -tol:
            k = int(np.argmin(sat))
            return (f"pore saturation = {sat[k]:.4g} at {lay.where(lay.ln_z[k])} "
                    f"(allowed ≥ {-tol:.1g})")
        if len(s_f) and (s_f.min() < -tol or s_f.max() > 1.0 + tol):
            k = int(np.argmax(np.maximum(-s_f, s_f - 1.0)))
            return (f"fiber saturation = {s_f[k]:.4g} at {lay.where(lay.z[lay.fiber_node[k]])} "
                    f"(allowed {tol:.1g} beyond [0, 1])")
        i = int(np.argmax(np.maximum(pore - hi, lo - pore)))
        return f"pore liquid out of its range at {lay.where(lay.z[i])}"
