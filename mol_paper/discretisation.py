"""Vertex-centred finite-volume semi-discretisation of the pore–fiber model.

Where the physics lives on the grid (the integrators only see a DAE
``F(t, y, ẏ) = 0``). Nodes sit on every layer interface; each node's control
volume is made of half-elements ("half-cells") that may belong to two layers.

Unknowns per node ``i`` (interleaved, so the Jacobian is banded):

* ``u_i`` — generalised saturation of the layer that *owns* the node (the
  adjacent layer with the larger ``pc_max``); ``p_c,i = p_c(u_i)`` is then the
  single, continuous capillary pressure at an interface. Algebraic.
* ``θ_i`` — liquid in the control volume (pores and fibers) divided by its
  capacity [-]. Differential; the balance law is written for it, so liquid
  is conserved exactly by the discrete scheme (up to the Newton tolerance).
* ``v_k`` — the fiber unknown (S_f, or S_f² for the exact form; see
  :func:`mol_paper.laws.fibers.fiber_state`), only at nodes touching paper. Differential.

plus, for every face that can take up liquid, ``A'_f``: the liquid that has
crossed from the face node into the interior [normalised by the domain's
capacity]. The liquid absorbed through the face is ``A'_f`` plus the content of
the face's control volume.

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

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy import sparse

from .laws.fibers import (
    exchange_sign,
    fiber_state,
    wetted_area_constants,
    wetted_area_ratio_derivative,
    wetted_area_shape,
)
from .laws.regularisation import DEFAULT_SMOOTHING, DEFAULT_STORAGE
from .mesh import Mesh
from .stack import LayerStack

__all__ = ["TransportOptions", "Discretisation"]


@dataclass(frozen=True)
class TransportOptions:
    """Model choices of the transport discretisation.

    Parameters
    ----------
    exchange : {"consistent", "weak_form"}
        Reading of the pore–fiber exchange (the thesis' strong and weak forms
        disagree). ``"consistent"``: Γ is the
        uptake rate per fiber volume, ``φ_f dS_f/dt = Γ`` (eq. 2.4b with 2.3 and
        2.14–2.20). ``"weak_form"``: the thesis' discretised eq. 3.4b,
        ``φ_f (1 − φ_p) dS_f/dt = Γ`` (fibers fill 1/(1 − φ_p) times faster).
        Both conserve liquid.
    saturated_storage : float
        Pseudo-compressibility ε of the saturated zone (see
        :class:`~mol_paper.laws.regularisation.RegularisedLaw`) [-]. The pores hold
        at most a fraction ~ε more liquid than their volume.
    kink_smoothing : float
        Length w of the exponential rounding of S_p(u) at full saturation [-]
        (the storage dS_p/du decays from 1 to ε as e^{−(u − 1 + w)/w}; see
        :class:`~mol_paper.laws.regularisation.RegularisedLaw`), scaled down for a law
        whose pressure falls steeply at saturation
        (:attr:`~mol_paper.laws.regularisation.RegularisedLaw.rounding`); 0 = none.
        Measured against the regularisation-free limit (200 nodes): the fiber times
        move ≤ 0.05 %, the coated penetration time −0.56 % and the plain time to 50 %
        pore saturation +0.19 % at the default 0.1; 0.03 brings every quantity of
        every law within 0.06 % at 1.7×/1.25× the steps (docs/regularisation.md).
    fiber_floor : float
        s₀ of :func:`~mol_paper.laws.fibers.fiber_state`: the fiber inflow's 1/S_f
        singularity (eq. 2.18) is capped at 1/s₀ and S_f is the unknown. 0 integrates
        m = S_f² instead, which is exact but couples to the pores through √m (not
        Lipschitz at 0), and then IDA needs ~5× more steps at tight tolerances and
        its error estimate can be fooled. Measured on plain MondiCF/DW: s₀ = 1e-4
        moves the times to 50 %/95 % fiber saturation by 0.05 %/0.07 % from the
        exact limit, s₀ = 1e-5 by 0.02 %/0.06 %.
    """

    exchange: Literal["consistent", "weak_form"] = "consistent"
    saturated_storage: float = DEFAULT_STORAGE
    kink_smoothing: float = DEFAULT_SMOOTHING
    fiber_floor: float = 1e-4

    def __post_init__(self) -> None:
        if self.exchange not in ("consistent", "weak_form"):
            raise ValueError(f"TransportOptions.exchange = {self.exchange!r} must be "
                             "'consistent' or 'weak_form'")
        if not 0.0 < self.saturated_storage <= 0.1:
            raise ValueError(f"TransportOptions.saturated_storage = {self.saturated_storage!r} "
                             "is outside the allowed range (0, 0.1]")
        if not 0.0 <= self.fiber_floor <= 0.1:
            raise ValueError(f"TransportOptions.fiber_floor = {self.fiber_floor!r} "
                             "is outside the allowed range [0, 0.1]")
        if not 0.0 <= self.kink_smoothing <= 0.2:
            raise ValueError(f"TransportOptions.kink_smoothing = {self.kink_smoothing!r} "
                             "is outside the allowed range [0, 0.2]")


@dataclass(frozen=True)
class _LayerBlock:
    """Per-layer data the residual loops over (at most three layers)."""

    start: int              # first global node of the layer
    stop: int               # one past its last global node
    ln_start: int           # first layer-node entry
    owned: np.ndarray       # block-local positions of nodes this layer owns
    foreign: np.ndarray     # block-local positions of nodes owned by a neighbour
    inv_eta_dz: np.ndarray  # 1/(η Δz) per element [1/(Pa s m)]
    retention: object       # RegularisedLaw
    porosity: float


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
    """

    def __init__(self, stack: LayerStack, mesh: Mesh, viscosity: float,
                 options: TransportOptions, wettable_faces=("bottom", "top")):
        self.stack = stack
        self.options = options
        self.viscosity = viscosity
        layers = stack.layers
        local = mesh.layer_nodes([layer.thickness for layer in layers])

        # layer-node entries: every (layer, node) pair; interface nodes appear twice
        z_nodes, ln_node, ln_layer, ln_vol = [], [], [], []
        start = 0
        bounds = []
        for j, (layer, zl) in enumerate(zip(layers, local, strict=False)):
            z = layer.z_bottom + zl
            if j > 0:
                z[0] = z_nodes[-1][-1]  # the shared interface node, bit for bit
            n = len(z)
            vol = np.zeros(n)
            dz = np.diff(z)
            vol[:-1] += 0.5 * dz
            vol[1:] += 0.5 * dz
            ln_node.append(np.arange(start, start + n))
            ln_layer.append(np.full(n, j))
            ln_vol.append(vol)
            bounds.append((start, start + n))
            z_nodes.append(z if j == 0 else z[1:])
            start += n - 1
        self.z = np.concatenate(z_nodes)
        n_nodes = len(self.z)
        self.n_nodes = n_nodes
        self.ln_node = np.concatenate(ln_node)
        self.ln_layer = np.concatenate(ln_layer)
        self.ln_vol = np.concatenate(ln_vol)
        self.ln_z = self.z[self.ln_node]

        # owner of each node: the adjacent layer that empties last (largest pc_max)
        pcmax = np.array([layer.retention.law.pc_max for layer in layers])
        owner = np.full(n_nodes, -1)
        for j, (a, b) in enumerate(bounds):
            nodes = np.arange(a, b)
            take = (owner[nodes] < 0) | (pcmax[j] > pcmax[owner[nodes]])
            owner[nodes[take]] = j
        self.owner = owner
        self.ln_owned = owner[self.ln_node] == self.ln_layer

        porosity = np.array([layer.medium.porosity for layer in layers])
        fiber_frac = np.array([layer.medium.fiber_volume_fraction for layer in layers])
        self.ln_porosity = porosity[self.ln_layer]
        capacity = np.bincount(self.ln_node, self.ln_vol * (porosity + fiber_frac)[self.ln_layer],
                               n_nodes)
        self.capacity = capacity  # liquid per area a control volume holds when full [m]

        # fibers: one unknown per layer-node entry of a layer with fibers
        has_f = np.array([layer.has_fibers for layer in layers])
        fib = np.flatnonzero(has_f[self.ln_layer])
        self.fiber_ln = fib
        self.fiber_node = self.ln_node[fib]
        if len(np.unique(self.fiber_node)) != len(fib):
            raise ValueError("two fibrous layers share a node; not supported")
        med = [layers[j].medium for j in self.ln_layer[fib]]
        self.fiber_content_coef = np.array(
            [mm.fiber_volume_fraction for mm in med]) * self.ln_vol[fib]
        c_f = np.array([mm.fiber_capacity * (1 - mm.porosity) if options.exchange == "weak_form"
                        else mm.fiber_capacity for mm in med])
        self.fiber_rate_coef = np.array([mm.fiber_diffusivity / mm.fiber_half_thickness
                                         for mm in med]) / np.where(c_f > 0, c_f, 1.0)
        fiber_layers = sorted(set(self.ln_layer[fib].tolist()))
        if len(fiber_layers) > 1:
            raise ValueError("more than one fibrous layer; not supported")
        if fiber_layers:
            mm = layers[fiber_layers[0]].medium
            self._area_args = (mm.r_min, mm.r_max, mm.fiber_half_thickness)
            # A_w/V_f (eq. 2.21) = shape(S_p; k) · c: k, and the rate constant with c folded in
            self._area_k, c_area = wetted_area_constants(*self._area_args)
            self._fiber_rate_area = self.fiber_rate_coef * c_area
            # the ratio itself as wetted_area_ratio writes it: shape / (ln(r_max/r_min) d)
            self._area_divisor = np.log(mm.r_max / mm.r_min) * mm.fiber_half_thickness
        else:
            self._area_args = None

        # blocks for the residual
        blocks = []
        for j, ((a, b), layer) in enumerate(zip(bounds, layers, strict=False)):
            own = owner[a:b] == j
            dz = np.diff(self.z[a:b])
            blocks.append(_LayerBlock(a, b, int(np.flatnonzero(self.ln_layer == j)[0]),
                                      np.flatnonzero(own), np.flatnonzero(~own),
                                      1.0 / (viscosity * dz), layer.retention,
                                      layer.medium.porosity))
        self._blocks = blocks

        # faces
        self.faces = ("bottom",) + (() if stack.mirrored else ("top",))
        self.wettable = tuple(f for f in self.faces if f in wettable_faces)
        self.face_node = {"bottom": 0, "top": n_nodes - 1}
        self.u_wet = {f: layers[owner[self.face_node[f]]].retention.u_wet for f in self.faces}

        # unknown layout
        self._fiber_of_node = np.full(n_nodes, -1)   # fiber entry of a node, −1 if none
        self._fiber_of_node[self.fiber_node] = np.arange(len(self.fiber_node))
        k = 1 if "bottom" in self.wettable else 0
        ith = np.empty(n_nodes, int)
        im = np.full(n_nodes, -1)
        for i in range(n_nodes):
            ith[i] = k
            k += 1
            if self._fiber_of_node[i] >= 0:
                im[i] = k
                k += 1
        self.iA = {}
        if "bottom" in self.wettable:
            self.iA["bottom"] = 0
        if "top" in self.wettable:
            self.iA["top"] = k
            k += 1
        self.n_unknowns = k
        self.ith = ith
        self.im = im[self.fiber_node]   # ordered like fiber_ln
        # pore volume of each node's owning layer, and the interface nodes
        own_vol = np.bincount(self.ln_node, self.ln_vol * self.ln_porosity * self.ln_owned,
                              n_nodes)
        self._own_pore_volume = own_vol
        self._interfaces, self._iface_vol, self._iface_guess = {}, {}, {}
        self._iface_pore_volume, self._iface_u_max = {}, {}
        for i in np.flatnonzero(np.bincount(self.ln_node, minlength=n_nodes) > 1):
            entries = np.flatnonzero(self.ln_node == i)
            own_e = entries[self.ln_owned[entries]][0]
            for_e = entries[~self.ln_owned[entries]][0]
            self._interfaces[int(i)] = (blocks[self.ln_layer[own_e]], blocks[self.ln_layer[for_e]])
            self._iface_vol[int(i)] = (self.ln_vol[own_e], self.ln_vol[for_e])
            self._iface_pore_volume[int(i)] = (self.ln_vol[own_e] * self.ln_porosity[own_e]
                                               + self.ln_vol[for_e] * self.ln_porosity[for_e])
            self._iface_u_max[int(i)] = float(
                layers[self.ln_layer[own_e]].retention.inverse_saturation(2.0))
        self._wet_pore_liquid, self._wet_saturation = {}, {}
        for f in self.faces:
            node = self.face_node[f]
            ent = np.flatnonzero(self.ln_node == node)[0]
            s, _ = layers[self.ln_layer[ent]].retention.saturation(self.u_wet[f])
            self._wet_pore_liquid[f] = float(self.ln_vol[ent] * self.ln_porosity[ent] * s)
            self._wet_saturation[f] = float(s)
        self.volume_scale = float(capacity.sum())
        # precomputed for the residual (it is overhead-bound: a few µs per numpy call)
        self._single = len(blocks) == 1
        self._own_global = [b.start + b.owned for b in blocks]
        self._foreign_global = [b.start + b.foreign for b in blocks]
        self._inv_capacity = 1.0 / capacity
        self._net = np.zeros(n_nodes)
        # the same index sets as slices where they are strided (a slice indexes in
        # ~0.2 µs, an index array in ~1.5 µs)
        self._ith_s, self._im_s, self._fiber_node_s, self._fiber_ln_s = (
            _as_slice(a) for a in (self.ith, self.im, self.fiber_node, self.fiber_ln))
        self._fields_cache = None
        self._u_guess = None
        # continuation device of backward Euler's Newton (0 = the model itself); see
        # set_permeability_floor
        self.permeability_floor = 0.0
        # p_c at u = 0 of each node's owner: the scale of the pressure coordinates
        self._pc_scale = np.array([float(blocks[j].retention.pressure(0.0)[0])
                                   for j in owner])
        self._k_sat = [float(b.retention.law.k_sat) for b in blocks]
        self._bounds_key = None   # (p_tol, tol, wet) of the cached bounds_violation ranges
        self._jac_index = []
        for i_row, j_node, has in self._coupled_nodes():
            inv_c = 1.0 / capacity[i_row]
            self._jac_index.append((j_node, inv_c, has, self._fiber_of_node[j_node[has]],
                                    inv_c[has]))
        self.pattern = self._sparsity()
        self._jac_cache = {}
        self._node_of_theta = np.full(self.n_unknowns, -1)
        self._node_of_theta[ith] = np.arange(n_nodes)
        rows, cols = self.pattern.nonzero()
        self.lband = int(max(0, (rows - cols).max()))
        self.uband = int(max(0, (cols - rows).max()))

    # -- structure ------------------------------------------------------------------------
    def _sparsity(self) -> sparse.csr_matrix:
        n = self.n_unknowns
        pat = sparse.lil_matrix((n, n), dtype=np.int8)
        ith = self.ith
        node_vars = [[ith[i]] for i in range(self.n_nodes)]
        for node, mk in zip(self.fiber_node, self.im, strict=False):
            node_vars[node].append(mk)
        for i in range(self.n_nodes):
            for j in (i - 1, i, i + 1):
                if 0 <= j < self.n_nodes:
                    for c in node_vars[j]:
                        pat[ith[i], c] = 1
        for node, mk in zip(self.fiber_node, self.im, strict=False):
            for c in node_vars[node]:
                pat[mk, c] = 1
        for f, ia in self.iA.items():
            node = self.face_node[f]
            nb = node + 1 if f == "bottom" else node - 1
            pat[ia, ia] = 1
            for c in node_vars[node] + node_vars[nb]:
                pat[ia, c] = 1
        return pat.tocsr()

    def algebraic_indices(self, wet) -> np.ndarray:
        """Indices of algebraic unknowns when the faces in ``wet`` are held at p_c = 0."""
        return np.array(sorted(self.ith[self.face_node[f]] for f in wet), dtype=int)

    # -- physics --------------------------------------------------------------------------
    def _owner_u(self, pore_liquid, wet, saturation=None):
        """Generalised saturation u per node from the pore liquid of its control volume [m].

        Pure nodes invert S(u) in closed form; interface nodes (pores of two
        layers) by a safeguarded Newton iteration on the monotone content(u).
        ``saturation``: the single layer's pore liquid per pore volume, if the caller
        has it already.
        """
        if self._single:
            if saturation is None:
                saturation = pore_liquid / self._own_pore_volume
            # warm start of the rounding's Newton solve: the last state's u
            u = self._blocks[0].retention.inverse_saturation(saturation, self._u_guess)
            self._u_guess = u
        else:
            u = np.empty(self.n_nodes)
            guess = self._u_guess
            for b, own in zip(self._blocks, self._own_global, strict=True):
                s = pore_liquid[own] / self._own_pore_volume[own]
                u[own] = b.retention.inverse_saturation(s, None if guess is None else guess[own])
            self._u_guess = u.copy()
        for i, (bo, bf) in self._interfaces.items():
            u[i] = self._solve_interface(i, bo, bf, pore_liquid[i])
        for f in wet:
            u[self.face_node[f]] = self.u_wet[f]
        return u

    def _interface_content(self, i, bo, bf, u):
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
            c, dc = self._interface_content(i, bo, bf, u)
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

    def _fields(self, y, wet):
        """Fields the residual needs (cached for the Jacobian, which IDA evaluates at the
        state of the last residual call): S_f, G, u, p_c, dp_c/du per node, S_p and
        dS_p/du per layer-node entry, flux per element, and the wetted-area shape and
        exchange sign per fiber entry."""
        cache = self._fields_cache
        key = y.tobytes()   # the state's bytes: a cheaper test than np.array_equal
        if cache is not None and cache[0] == wet and cache[1] == key:
            return cache[2]
        s_f, ds_dm, g, _ = fiber_state(y[self._im_s], self.options.fiber_floor, derivative=False)
        pore_liquid = self.capacity * y[self._ith_s]
        if len(s_f):
            pore_liquid[self._fiber_node_s] -= self.fiber_content_coef * s_f
        if self._single:
            b = self._blocks[0]
            # S_p(u) is the pore liquid per pore volume that u is solved from (to round-off;
            # held faces: S_p(u_wet)); dS_p/du only when the Jacobian asks for it
            sat = pore_liquid / self._own_pore_volume
            u = self._owner_u(pore_liquid, wet, sat)
            p, dp = b.retention.pressure(u)
            for f in wet:
                sat[self.face_node[f]] = self._wet_saturation[f]
            dsat = None
            phi = b.retention.kirchhoff(p)
            q = (phi[1:] - phi[:-1]) * b.inv_eta_dz
            if self.permeability_floor:
                q += (self.permeability_floor * self._k_sat[0]) * (p[1:] - p[:-1]) * b.inv_eta_dz
        else:
            u = self._owner_u(pore_liquid, wet)
            p = np.empty(self.n_nodes)
            dp = np.empty(self.n_nodes)
            sat = np.empty(len(self.ln_node))
            dsat = np.empty(len(self.ln_node))
            flux = []
            for b, own in zip(self._blocks, self._own_global, strict=True):
                p[own], dp[own] = b.retention.pressure(u[own])
            for b, foreign, k_sat in zip(self._blocks, self._foreign_global, self._k_sat,
                                         strict=True):
                pb = p[b.start:b.stop]
                s, ds = b.retention.saturation(u[b.start:b.stop])
                for j, jg in zip(b.foreign.tolist(), foreign.tolist(), strict=True):
                    # interface node of a neighbour's: this layer's S_p at the shared p_c
                    sf, dsf = b.retention.saturation_at_pressure_scalar(float(pb[j]))
                    s[j] = sf
                    ds[j] = dsf * dp[jg]
                sl = slice(b.ln_start, b.ln_start + len(pb))
                sat[sl] = s
                dsat[sl] = ds
                phi = b.retention.kirchhoff(pb)
                if self.permeability_floor:
                    phi = phi + (self.permeability_floor * k_sat) * pb
                flux.append((phi[1:] - phi[:-1]) * b.inv_eta_dz)
            q = np.concatenate(flux)
        if len(s_f):
            # the exchange's S_p-dependence, for the residual and the Jacobian alike
            area = wetted_area_shape(sat[self._fiber_ln_s], self._area_k)
            sign = exchange_sign(area, g)
        else:
            area = sign = None
        fields = (s_f, ds_dm, g, u, p, dp, sat, dsat, q, area, sign)
        self._fields_cache = (wet, key, fields)
        return fields

    def _state(self, y, wet, derivatives: bool = False):
        """Fields of a state: p_c per node, S_p per layer-node entry, fluxes per
        element, S_f per fiber entry (and, with ``derivatives``, what the
        Jacobian needs)."""
        s_f, ds_dm, g, u, p, dp, sat, dsat, q, area, sign = self._fields(y, wet)
        if not derivatives:
            return p, sat, q, s_f, g
        if dsat is None:
            dsat = self._blocks[0].retention.saturation(u)[1]
        dg = fiber_state(y[self.im], self.options.fiber_floor)[3]
        dq_left, dq_right = [], []
        for b, k_sat in zip(self._blocks, self._k_sat, strict=True):
            k = b.retention.kirchhoff_derivative(p[b.start:b.stop])
            if self.permeability_floor:
                k = k + self.permeability_floor * k_sat
            k = k * dp[b.start:b.stop]
            dq_left.append(-k[:-1] * b.inv_eta_dz)
            dq_right.append(k[1:] * b.inv_eta_dz)
        # du/dθ and du/dm per node (0 at held faces)
        if self._single:
            dpore = self._own_pore_volume * dsat
            dq_left, dq_right = dq_left[0], dq_right[0]
        else:
            dpore = np.bincount(self.ln_node, self.ln_vol * self.ln_porosity * dsat,
                                self.n_nodes)
            dq_left, dq_right = np.concatenate(dq_left), np.concatenate(dq_right)
        du_dth = self.capacity / dpore
        du_dm = -self.fiber_content_coef * ds_dm / dpore[self.fiber_node]
        for f in wet:
            node = self.face_node[f]
            du_dth[node] = 0.0
            if self._fiber_of_node[node] >= 0:
                du_dm[self._fiber_of_node[node]] = 0.0
        return (p, sat, q, s_f, dsat, dq_left, dq_right, du_dth, du_dm, ds_dm, g, dg, area,
                sign)

    def residual(self, t, y, yp, res, wet) -> None:
        """Fill ``res`` with F(t, y, ẏ) for the faces in ``wet`` held at p_c = 0."""
        s_f, _, g, _, _, _, _, _, q, area, sign = self._fields(y, wet)
        net = self._net
        net[0] = 0.0
        net[1:] = q
        net[:-1] -= q
        res[self._ith_s] = yp[self._ith_s] - net * self._inv_capacity
        if len(s_f):
            res[self._im_s] = yp[self._im_s] - self._fiber_rate_area * (sign * area * g)
        for f, ia in self.iA.items():
            if f in wet:
                node = self.face_node[f]
                held = self._face_content(f, y, s_f) / self.capacity[node]
                res[self.ith[node]] = y[self.ith[node]] - held
                inflow = q[0] if f == "bottom" else -q[-1]
                res[ia] = yp[ia] - inflow / self.volume_scale
            else:
                res[ia] = yp[ia]

    def _face_content(self, f, y, s_f=None):
        """Liquid in a held face node's control volume (pores full at p_c = 0) [m]."""
        node = self.face_node[f]
        c = self._wet_pore_liquid[f]
        k = self._fiber_of_node[node]
        if k >= 0:
            s_fk = (fiber_state(y[self.im[k]], self.options.fiber_floor)[0] if s_f is None
                    else s_f[k])
            c = c + self.fiber_content_coef[k] * float(s_fk)
        return c

    def jacobian(self, t, y, yp, cj, jac, wet) -> None:
        """Fill the pattern entries of ``jac`` (2-D) with ∂F/∂y + cj ∂F/∂ẏ (analytic)."""
        vals = self.jacobian_entries(y, cj, wet)[2]
        np.put(jac, self._jac_cache[wet][4], vals)   # row·n + col: places in the 2-D jac

    def jacobian_entries(self, y, cj, wet):
        """(rows, cols, values) of ∂F/∂y + cj ∂F/∂ẏ, repeated (row, col) pairs summed."""
        if wet not in self._jac_cache:
            self._jac_cache[wet] = self._jacobian_structure(wet)
        rows, cols, keep, inverse = self._jac_cache[wet][:4]
        vals = np.concatenate([self._jacobian_values(y, cj, wet)[keep],
                               self._held_values(y, wet)])
        return rows, cols, np.bincount(inverse, vals, len(rows))  # duplicates add up

    def _jacobian_blocks(self):
        """(rows, cols) of the Jacobian entries, block by block in the order of
        :meth:`_jacobian_values` (independent of which faces are held)."""
        ith, im, fib_of = self.ith, self.im, self._fiber_of_node
        blocks = [(ith, ith)]
        for i_row, j_node, has in self._coupled_nodes():
            blocks += [(ith[i_row], ith[j_node]), (ith[i_row[has]], im[fib_of[j_node[has]]])]
        blocks += [(im, im), (im, ith[self.fiber_node])]
        for f, ia in self.iA.items():
            nb = self._face_neighbour(f)
            k = fib_of[nb]
            blocks.append((np.array([ia, ia] + ([ia] if k >= 0 else [])),
                           np.array([ia, ith[nb]] + ([im[k]] if k >= 0 else []))))
        return blocks

    def _coupled_nodes(self):
        """(balance-row nodes i, nodes j whose unknowns enter row i, whether j has fibers):
        the left neighbour, the right neighbour and the node itself."""
        n = self.n_nodes
        for i_row, j_node in ((np.arange(1, n), np.arange(n - 1)),
                              (np.arange(n - 1), np.arange(1, n)),
                              (np.arange(n), np.arange(n))):
            yield i_row, j_node, self._fiber_of_node[j_node] >= 0

    def _jacobian_structure(self, wet):
        """Coalesced pattern for the held faces ``wet``: rows, cols, which base entries
        survive (a held face node's balance row is replaced), and the summation map."""
        rows = np.concatenate([r for r, _ in self._jacobian_blocks()])
        cols = np.concatenate([c for _, c in self._jacobian_blocks()])
        keep = ~np.isin(rows, [self.ith[self.face_node[f]] for f in wet])
        hr, hc = [], []
        for f in wet:
            node = self.face_node[f]
            hr.append(self.ith[node])
            hc.append(self.ith[node])
            if self._fiber_of_node[node] >= 0:
                hr.append(self.ith[node])
                hc.append(self.im[self._fiber_of_node[node]])
        rows = np.concatenate([rows[keep], np.array(hr, int)])
        cols = np.concatenate([cols[keep], np.array(hc, int)])
        flat, inverse = np.unique(rows * self.n_unknowns + cols, return_inverse=True)
        return flat // self.n_unknowns, flat % self.n_unknowns, keep, inverse, flat

    def _held_values(self, y, wet):
        """Entries of the rows θ − content(S_f)/C of held face nodes."""
        ds_dm = self._fields(y, wet)[1]
        v = []
        for f in wet:
            node = self.face_node[f]
            v.append(1.0)
            k = self._fiber_of_node[node]
            if k >= 0:
                v.append(-self.fiber_content_coef[k] * ds_dm[k] / self.capacity[node])
        return np.array(v)

    def _jacobian_values(self, y, cj, wet) -> np.ndarray:
        """∂F/∂y + cj ∂F/∂ẏ at the entries of :meth:`_jacobian_blocks`, in their order."""
        (_, sat, _, s_f, dsat, dql, dqr, du_dth, du_dm, _, g, dg, shape,
         sign) = self._state(y, wet, True)
        n, fib_of = self.n_nodes, self._fiber_of_node
        vals = [np.full(n, cj)]
        # R1_i = θ̇_i − (q_{i−1} − q_i)/C_i, and q_e depends on u_e and u_{e+1}
        diag = np.zeros(n)
        diag[1:] += dqr
        diag[:-1] -= dql
        for (j_node, inv_c, has, fib_has, inv_c_has), dnet in zip(
                self._jac_index, (dql, -dqr, diag), strict=True):
            vals += [-dnet * du_dth[j_node] * inv_c,
                     -dnet[has] * du_dm[fib_has] * inv_c_has]
        if len(s_f):
            sp = sat[self.fiber_ln]
            area = shape / self._area_divisor   # fibers.wetted_area_ratio
            darea = wetted_area_ratio_derivative(sp, *self._area_args) * dsat[self.fiber_ln]
            c = self.fiber_rate_coef * sign
            vals += [cj - c * (area * dg + g * darea * du_dm),
                     -c * g * darea * du_dth[self.fiber_node]]
        else:
            vals += [np.empty(0), np.empty(0)]
        for f in self.iA:
            nb = self._face_neighbour(f)
            dq_nb = (dqr[0] if f == "bottom" else -dql[-1]) if f in wet else 0.0
            v = [cj, -dq_nb * du_dth[nb] / self.volume_scale]
            if fib_of[nb] >= 0:
                v.append(-dq_nb * du_dm[fib_of[nb]] / self.volume_scale)
            vals.append(np.array(v))
        return np.concatenate(vals)

    def _face_neighbour(self, f):
        return self.face_node[f] + 1 if f == "bottom" else self.face_node[f] - 1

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
        y = np.array(y, dtype=float)
        for f, ia in self.iA.items():
            node = self.ith[self.face_node[f]]
            if f in wet_before and f not in wet_after:
                y[ia] += self._face_content(f, y) / self.volume_scale
            elif f in wet_after and f not in wet_before:
                y[ia] -= y[node] * self.capacity[self.face_node[f]] / self.volume_scale
                y[node] = self._face_content(f, y) / self.capacity[self.face_node[f]]
        return y

    # -- Newton coordinates (for the backward-Euler baseline) --------------------------------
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
            self._fields_cache = None

    def newton_coordinates(self, y, wet, kind: str = "u"):
        """``x``: the state with each free node's θ replaced by its generalised
        saturation u (``kind="u"``) or by its capillary pressure over the owner's
        pc_max (``kind="p"``; held face nodes keep θ), and ``(dθ/dx per node, dθ/dv
        per fiber entry)`` (1 and 0 at held nodes).

        Liquid content is a kinked function of pressure at saturation and a
        degenerate one at the dry front; in u the pressure and the fluxes are
        smooth, so Newton's method converges where in θ it crawls. Where a wide
        zone is near equilibrium (its pressures shift together while small
        differences carry large fluxes, e.g. a saturated coating feeding an
        unsaturated paper across a fine interface element), the curvature of p(u)
        limits Newton's step in u; in p the fluxes are nearly linear.
        """
        _, ds_dm, _, u, p, dp, *_ = self._fields(y, wet)    # u as the residual solved it
        dth_du = self._pore_liquid(u)[1] / self.capacity
        dth_dv = self.fiber_content_coef * ds_dm / self.capacity[self.fiber_node]
        x = np.array(y, dtype=float)
        if kind == "p":
            x[self.ith] = p / self._pc_scale
            dth_du = dth_du * self._pc_scale / dp
        else:
            x[self.ith] = u
        for f in wet:
            node = self.face_node[f]
            x[self.ith[node]] = y[self.ith[node]]
            dth_du[node] = 1.0
            if self._fiber_of_node[node] >= 0:
                dth_dv[self._fiber_of_node[node]] = 0.0
        return x, dth_du, dth_dv

    def from_newton_coordinates(self, x, wet, kind: str = "u"):
        """The state y of coordinates ``x`` (inverse of :meth:`newton_coordinates`)."""
        y = np.array(x, dtype=float)
        u = x[self.ith]
        if kind == "p":
            u = self._u_of_pressure(u * self._pc_scale)
        pore = self._pore_liquid(u)[0]
        s_f = fiber_state(x[self.im], self.options.fiber_floor)[0]
        pore[self.fiber_node] += self.fiber_content_coef * s_f
        y[self.ith] = pore / self.capacity
        for f in wet:
            node = self.ith[self.face_node[f]]
            y[node] = x[node]
        return y

    def _u_of_pressure(self, p):
        """u per node with p_c(u) = ``p`` of the node's owner (safeguarded Newton on the
        strictly decreasing p_c(u), bracketed by [−1, u_wet + 1])."""
        u = np.empty(self.n_nodes)
        for b, own in zip(self._blocks, self._own_global, strict=True):
            target = p[own]
            lo = np.full(len(own), -1.0)
            hi = np.full(len(own), b.retention.u_wet + 1.0)
            x = np.clip(self._u_guess[own] if self._u_guess is not None else 0.5 * hi,
                        lo, hi)
            scale = float(b.retention.pressure(0.0)[0])
            for _ in range(100):
                f, df = b.retention.pressure(x)
                f = f - target
                done = np.abs(f) <= 1e-14 * scale
                if done.all():
                    break
                hi = np.where(f < 0.0, x, hi)      # p_c decreasing: too low means u too high
                lo = np.where(f > 0.0, x, lo)
                xn = x - f / df
                xn = np.where((xn > lo) & (xn < hi), xn, 0.5 * (lo + hi))
                x = np.where(done, x, xn)
            u[own] = x
        return u

    def newton_jacobian_entries(self, y, cj, wet, kind: str = "u"):
        """``(x, rows, cols, values)``: the coordinates of :meth:`newton_coordinates`
        and the entries of ∂F/∂x + cj ∂F/∂ẋ (chain rule through θ(x, v); the
        pattern is that of :meth:`jacobian_entries`)."""
        rows, cols, vals = self.jacobian_entries(y, cj, wet)
        x, dth_du, dth_dv = self.newton_coordinates(y, wet, kind)
        col_node = self._node_of_theta[cols]          # node whose θ a column is, or −1
        is_th = col_node >= 0
        scaled = vals.copy()
        scaled[is_th] *= dth_du[col_node[is_th]]
        # ∂F/∂v|_x = ∂F/∂v|_θ + ∂F/∂θ · ∂θ/∂v: add each θ column onto its node's v column
        k = self._fiber_of_node[np.where(is_th, col_node, 0)]
        move = is_th & (k >= 0)
        flat = self._jac_cache[wet][4]                 # row·n + col, sorted (np.unique)
        target = np.searchsorted(flat, rows[move] * self.n_unknowns + self.im[k[move]])
        np.add.at(scaled, target, vals[move] * dth_dv[k[move]])
        return x, rows, cols, scaled

    def sweep_blocks(self, y, wet):
        """The unknowns of each node (θ and, with fibers, S_f; index arrays) in the
        potential ordering of a nonlinear Gauss–Seidel sweep, then each absorbed volume.

        Liquid flows from low to high capillary pressure, so the nodes are ordered by
        increasing p_c/pc_max of ``y`` (held face nodes first; ties, e.g. a dry region,
        by the distance from the nearest held face): each node is solved after the
        nodes that feed it (Kwok & Tchelepi, J. Comput. Phys. 227 (2007) 706–727).
        """
        p = self._fields(y, wet)[4] / self._pc_scale
        dist = np.full(self.n_nodes, float(self.n_nodes))
        for f in wet:
            node = self.face_node[f]
            p[node] = -np.inf
            dist = np.minimum(dist, np.abs(np.arange(self.n_nodes) - node))
        order = np.lexsort((dist, p))
        blocks = [np.array([self.ith[i]] + ([self.im[self._fiber_of_node[i]]]
                                             if self._fiber_of_node[i] >= 0 else []))
                  for i in order]
        return blocks + [np.array([ia]) for ia in self.iA.values()]

    def _pore_liquid(self, u):
        """Pore liquid per node [m] at generalised saturations ``u``, and its derivative
        in u (the inverse of :meth:`_owner_u`)."""
        content, d = np.empty(self.n_nodes), np.empty(self.n_nodes)
        for b, own in zip(self._blocks, self._own_global, strict=True):
            s, ds = b.retention.saturation(u[own])
            content[own] = self._own_pore_volume[own] * s
            d[own] = self._own_pore_volume[own] * ds
        for i, (bo, bf) in self._interfaces.items():
            content[i], d[i] = self._interface_content(i, bo, bf, u[i])
        return content, d

    def newton_bounds(self, wet, kind: str = "u"):
        """Box (lo, hi) of the Newton coordinates that holds every physical state:
        0 ≤ u ≤ u at p_c = 0 of the node's owner (``kind="p"``: 0 ≤ p_c/pc_max ≤ 1),
        0 ≤ S_f ≤ 1."""
        lo = np.full(self.n_unknowns, -np.inf)
        hi = np.full(self.n_unknowns, np.inf)
        lo[self.ith] = 0.0
        if kind == "p":
            hi[self.ith] = 1.0
        else:
            hi[self.ith] = [self.stack.layers[j].retention.u_wet for j in self.owner]
        for f in wet:
            lo[self.ith[self.face_node[f]]] = -np.inf
            hi[self.ith[self.face_node[f]]] = np.inf
        lo[self.im], hi[self.im] = 0.0, 1.0
        return lo, hi

    def pore_deficits(self):
        """The linear map from a state to each node's pore liquid deficit
        ``(pore liquid − pore liquid at p_c = 0)/C`` (≤ 0, and 0 when the pores are full
        at p_c = 0, whatever the fibers hold): ``y[theta] − offset``, minus ``coef ·
        y[cols]`` (the fiber liquid per capacity) at the nodes ``rows`` of ``theta``.

        Exact for the capped fiber law, where the fiber unknown is S_f; with
        ``fiber_floor = 0`` (unknown S_f²) the same linear map is used and it is the
        pore deficit only up to C⁻¹ coef (S_f − S_f²). IDA's error test holds these
        deficits as well as the unknowns (see :class:`~mol_paper.integrators.IDA`).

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
        offset = self._pore_liquid(self._owner_u_wet())[0] / self.capacity
        return (self.ith.copy(), offset, self.ith[self.fiber_node], self.im.copy(),
                self.fiber_content_coef / self.capacity[self.fiber_node])

    def _owner_u_wet(self) -> np.ndarray:
        """u at p_c = 0 of every node's owning layer."""
        return np.array([self.stack.layers[j].retention.u_wet for j in self.owner])

    def _overpressure_content(self, p_tol: float) -> np.ndarray:
        """Pore liquid per node [m] at p_c = −``p_tol`` (the saturated zone's
        pseudo-compressibility stores a little more there than at p_c = 0)."""
        u = self._owner_u_wet()
        for _ in range(30):   # Newton on the decreasing, smooth p_c(u) of each owner
            p, dp = np.empty(self.n_nodes), np.empty(self.n_nodes)
            for j, layer in enumerate(self.stack.layers):
                own = self.owner == j
                p[own], dp[own] = layer.retention.pressure(u[own])
            step = (p + p_tol) / dp
            u = u - step
            if np.all(np.abs(step) <= 1e-14 * np.abs(u)):
                break
        return self._pore_liquid(u)[0]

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
        key = (p_tol, tol, wet)
        if self._bounds_key != key:
            pore_volume = np.bincount(self.ln_node, self.ln_vol * self.ln_porosity, self.n_nodes)
            # most and least pore liquid per node; a held face node is full at p_c = 0 by
            # its equation: its pores are not tested
            hi, lo = self._overpressure_content(p_tol), -tol * pore_volume
            held = [self.face_node[f] for f in wet]
            hi[held], lo[held] = np.inf, -np.inf
            self._bounds_key, self._bounds_range = key, (hi, lo)
        hi, lo = self._bounds_range
        v = y[self._im_s]
        s_f = v if self.options.fiber_floor > 0 else np.sqrt(np.maximum(v, 0.0))
        pore = self.capacity * y[self._ith_s]
        fibers_ok = True
        if len(s_f):
            pore[self._fiber_node_s] -= self.fiber_content_coef * s_f
            fibers_ok = s_f.min() >= -tol and s_f.max() <= 1.0 + tol
        over = (pore > hi).any()
        if fibers_ok and not over and not (pore < lo).any():
            return None
        p, sat, _, s_f, _ = self._state(y, wet)
        if over:
            i = int(np.argmin(p))
            return (f"capillary pressure = {p[i]:.3g} Pa at z = {self.z[i] * 1e6:.4g} µm "
                    f"(allowed ≥ {-p_tol:.3g} Pa)")
        if sat.min() < -tol:
            k = int(np.argmin(sat))
            return (f"pore saturation = {sat[k]:.4g} at z = {self.ln_z[k] * 1e6:.4g} µm "
                    f"(allowed ≥ {-tol:.1g})")
        if len(s_f) and (s_f.min() < -tol or s_f.max() > 1.0 + tol):
            k = int(np.argmax(np.maximum(-s_f, s_f - 1.0)))
            return (f"fiber saturation = {s_f[k]:.4g} at z = "
                    f"{self.z[self.fiber_node[k]] * 1e6:.4g} µm (allowed {tol:.1g} beyond [0, 1])")
        i = int(np.argmax(np.maximum(pore - hi, lo - pore)))
        return f"pore liquid out of its range at z = {self.z[i] * 1e6:.4g} µm"

    def held_face_content(self, f) -> float:
        """Liquid a held face node takes up at once when its face is wetted dry [m]."""
        return self._face_content(f, np.zeros(self.n_unknowns))

    def consistent_derivative(self, t, y, wet):
        """ẏ of the differential unknowns from F(t, y, ẏ) = 0 (each is linear in its ẏ)."""
        res = np.empty_like(y)
        self.residual(t, y, np.zeros_like(y), res, wet)
        yp = -res
        yp[self.algebraic_indices(wet)] = 0.0
        return yp

    def describe_unknown(self, i: int) -> str:
        """Which unknown index ``i`` is and where it sits: its kind, node, z (from the
        bottom face of the solved domain) and layer (both at an interface, the owner
        first)."""
        if i in self.iA.values():
            face = next(f for f, ia in self.iA.items() if ia == i)
            return f"absorbed volume of the {face} face"
        nodes = np.flatnonzero(self.ith == i)
        if len(nodes):
            node, kind = int(nodes[0]), "θ (liquid content)"
        else:
            node, kind = int(self.fiber_node[np.flatnonzero(self.im == i)[0]]), "fiber state"
        layers = self.stack.layers
        names = [f"{layers[j].role} {layers[j].medium.name}"
                 for j in dict.fromkeys([int(self.owner[node]),
                                         *self.ln_layer[self.ln_node == node].tolist()])]
        where = "interface " + " | ".join(names) if len(names) > 1 else names[0]
        return f"{kind} at node {node} (z = {self.z[node] * 1e6:.4g} µm, {where})"

    # -- read-out ---------------------------------------------------------------------------
    def absorbed(self, y, wet, s_f=None) -> dict:
        """Liquid that has entered through each wettable face [m]: what crossed into
        the interior plus what a held face node holds (``s_f``: the state's fiber
        saturations, if the caller has them)."""
        return {f: y[ia] * self.volume_scale + (self._face_content(f, y, s_f) if f in wet
                                                else 0.0)
                for f, ia in self.iA.items()}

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
        p, sat, _, s_f, _ = self._state(y, wet)
        pore_sat = np.clip(sat, 0.0, 1.0)
        fiber_sat = np.clip(s_f, 0.0, 1.0)
        fs = np.full(len(self.ln_node), np.nan)
        fs[self.fiber_ln] = fiber_sat
        pore_vol = self.ln_vol * self.ln_porosity
        liquid = float(pore_vol @ pore_sat + self.fiber_content_coef @ fiber_sat)
        excess = float(pore_vol @ (sat - pore_sat) + self.fiber_content_coef @ (s_f - fiber_sat))
        absorbed = self.absorbed(y, wet, s_f)
        return dict(capillary_pressure=p[self.ln_node], pore_saturation=pore_sat,
                    fiber_saturation=fs, liquid=liquid, excess=excess, absorbed=absorbed)


def _as_slice(index: np.ndarray):
    """``index`` as an equivalent slice if it is an increasing arithmetic progression,
    else ``index`` itself."""
    index = np.asarray(index)
    if index.size == 0:
        return slice(0, 0)
    step = int(index[1] - index[0]) if index.size > 1 else 1
    if step > 0 and np.array_equal(index, index[0] + step * np.arange(index.size)):
        return slice(int(index[0]), int(index[-1]) + 1, step)
    return index
