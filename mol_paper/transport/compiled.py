"""The residual and the Jacobian's entries of the discretisation as one compiled loop
each (numba; :mod:`mol_paper.laws.kernels`): the single implementation of the
discrete physics, run as plain Python with ``MOL_PAPER_JIT=0``.

A layer's law is a kind code (0 linear, 1 Brooks–Corey, 2 van Genuchten, 3 one of
these read in the effective saturation of a residual saturation; the laws'
``kernel_kind``) and its parameter array (``kernel_parameters()``, the generic
continuation's in front of all but the plain linear law's; kind 3's own in front of its
inner law's kind and parameters); the ``layer_*`` functions dispatch to the pointwise
functions in the laws' modules. The arrays of one
discretisation are packed by :class:`~mol_paper.transport.fields.FieldEvaluator`
(index tables per node, layer-node entry, element, fiber entry, interface and face;
their rows are named by the constants below); the fields of the last state stay in
its work arrays, where the Jacobian reads them.
"""

from __future__ import annotations

import numpy as np

from ..laws.brooks_corey import (
    bc_conductivity_of,
    bc_conductivity_slope_of,
    bc_kirchhoff_of,
    bc_pressure_of_s,
    bc_saturation_of,
)
from ..laws.fibers import (
    exchange_sign_at,
    fiber_uptake_at,
    wetted_area_shape_at,
    wetted_area_shape_slope_at,
)
from ..laws.hydraulics import (
    residual_effective_of,
    residual_pressure_of_s,
    residual_saturation_of,
)
from ..laws.kernels import entry, pointwise
from ..laws.linear import (
    linear_conductivity_of,
    linear_conductivity_slope_of,
    linear_kirchhoff_of,
    linear_pressure_of_u,
    linear_saturation_of,
    linear_u_at_pressure,
)
from ..laws.regularisation import (
    flat_pressure,
    flat_u_at_pressure,
    generic_continuation,
    generic_saturated_u,
    rounded_inverse_at,
    rounded_saturation_at,
)
from ..laws.van_genuchten import (
    vg_conductivity_of,
    vg_conductivity_slope_of,
    vg_kirchhoff_of,
    vg_pressure_of_s,
    vg_saturation_of,
)

__all__ = ["layer_pressure", "layer_kirchhoff", "layer_conductivity", "layer_conductivity_slope",
           "body_force_term", "body_force_slopes",
           "layer_saturation_at_pressure", "element_flux", "element_flux_slopes",
           "evaluate_fields", "write_residual", "residual", "jacobian_slopes",
           "jacobian_values", "pore_liquid_of_u", "u_at_pressure_of",
           "breached", "breached_into", "step_check"]

# rows of the index and value tables
N_OWNER, N_IFACE, N_THETA, N_FIBER = 0, 1, 2, 3           # node ints
N_CAP, N_OWN_PV, N_INV_CAP = 0, 1, 2                      # node floats
L_NODE, L_LAYER, L_OWNED = 0, 1, 2                        # layer-node entry ints
E_LEFT, E_RIGHT, E_LAYER = 0, 1, 2                        # element ints
E_INV, E_DROP, E_TOL = 0, 1, 2                            # element floats
F_NODE, F_LN, F_Y = 0, 1, 2                               # fiber entry ints
F_COEF, F_RATE_AREA, F_RATE = 0, 1, 2                     # fiber entry floats
I_NODE, I_OWN_LN, I_FOR_LN, I_NEXT = 0, 1, 2, 3           # interface ints
I_VO, I_VF, I_TOL, I_UMAX = 0, 1, 2, 3                    # interface floats
S_EPS, S_W, S_KSAT = 0, 1, 2                              # layer scalars
# work rows: per node, per layer-node entry, per fiber entry
W_U, W_P, W_DP, W_PORE, W_DPORE, W_DUDTH = 0, 1, 2, 3, 4, 5
WL_SAT, WL_PHI, WL_DSAT, WL_K, WL_DK = 0, 1, 2, 3, 4
WF_S, WF_DS, WF_G, WF_DG, WF_AREA, WF_SIGN, WF_DUDM = 0, 1, 2, 3, 4, 5, 6
# the scalars array
C_FLOOR, C_AREA_K, C_VSCALE, C_PERM, C_FIT_A, C_FIT_B, C_AREA_DIV, C_SINGLE, C_GRAVITY = range(9)


# --- one layer's law, by kind ------------------------------------------------------------

# a law in S_p (kinds 0–2, then kind 3 around one of them); ``q[o]`` on: its parameters

@pointwise
def _base_pressure_of_s(kind, q, o, s):
    """(p_c [Pa], dp_c/dS_p [Pa]) of a linear, Brooks–Corey or van Genuchten law at S_p
    clipped to [0, 1]."""
    if kind is None or kind == 0:
        return linear_pressure_of_u(min(max(s, 0.0), 1.0), q, o)
    if kind == 1:
        return bc_pressure_of_s(s, q, o)
    return vg_pressure_of_s(s, q, o)


@pointwise
def _base_saturation_of(kind, q, o, p):
    """(S_p [-], dS_p/dp_c [1/Pa]) of a linear, Brooks–Corey or van Genuchten law."""
    if kind is None or kind == 0:
        return linear_saturation_of(p, q, o)
    if kind == 1:
        return bc_saturation_of(p, q, o)
    return vg_saturation_of(p, q, o)


@pointwise
def _base_kirchhoff(kind, q, o, p):
    if kind is None or kind == 0:
        return linear_kirchhoff_of(p, q, o)
    if kind == 1:
        return bc_kirchhoff_of(p, q, o)
    return vg_kirchhoff_of(p, q, o)


@pointwise
def _base_conductivity(kind, q, o, p):
    if kind is None or kind == 0:
        return linear_conductivity_of(p, q, o)
    if kind == 1:
        return bc_conductivity_of(p, q, o)
    return vg_conductivity_of(p, q, o)


@pointwise
def _base_conductivity_slope(kind, q, o, p):
    if kind is None or kind == 0:
        return linear_conductivity_slope_of(p, q, o)
    if kind == 1:
        return bc_conductivity_slope_of(p, q, o)
    return vg_conductivity_slope_of(p, q, o)


#: length of kind 3's own parameters (``ResidualSaturationLaw.kernel_parameters()``)
_R = 5
#: length of the generic continuation's parameters in front of a law's (kinds 1–3:
#: ``GenericPressureInU.kernel_parameters()``), and where its flat-law zone starts
_G = 14
_FLAT = 7


@pointwise
def law_pressure_of_s(kind, q, o, s):
    """(p_c [Pa], dp_c/dS_p [Pa]) of a law of kind 1–3 at S_p clipped to [0, 1]."""
    if kind == 3:
        p_e, dp_e = _base_pressure_of_s(int(q[o + 4]), q, o + _R,
                                        residual_effective_of(s, q, o))
        return residual_pressure_of_s(s, p_e, dp_e, q, o)
    return _base_pressure_of_s(kind, q, o, s)


@pointwise
def law_saturation_of(kind, q, o, p):
    """(S_p [-], dS_p/dp_c [1/Pa]) of a law of kind 1–3 at one p_c."""
    if kind == 3:
        s_e, ds_e = _base_saturation_of(int(q[o + 4]), q, o + _R, p)
        return residual_saturation_of(p, s_e, ds_e, q, o)
    return _base_saturation_of(kind, q, o, p)


@pointwise
def layer_pressure(kind, q, o, u):
    """p_c(u) [Pa] and dp_c/du [Pa] of a layer's regularised law (its parameters from
    ``q[o]`` on)."""
    if kind is None or kind == 0:
        return linear_pressure_of_u(u, q, o)
    if q[o + _FLAT] > 0.0:   # a law flat at saturation: its zone at the rounded S(u)
        s, ds = rounded_saturation_at(u, q[o + _FLAT + 5], q[o + _FLAT + 6])
        p, dp = law_pressure_of_s(kind, q, o + _G, min(max(s, 0.0), q[o + _FLAT + 1]))
        return flat_pressure(s, ds, p, dp, q[o], q, o + _FLAT)
    p, dp = law_pressure_of_s(kind, q, o + _G, min(max(u, 0.0), 1.0))
    return generic_continuation(u, p, dp, q[o], q[o + 1], q[o + 2], q[o + 3])


@pointwise
def layer_kirchhoff(kind, q, o, p):
    """The Kirchhoff potential Φ(p_c) [m² Pa] of a layer's law (a residual saturation
    leaves the inner law's Φ(p_c))."""
    if kind is None or kind == 0:
        return linear_kirchhoff_of(p, q, o)
    if kind == 3:
        return _base_kirchhoff(int(q[o + _G + 4]), q, o + _G + _R, p)
    return _base_kirchhoff(kind, q, o + _G, p)


@pointwise
def layer_conductivity(kind, q, o, p):
    """dΦ/dp_c = K_p(S_p(p_c)) [m²] of a layer's law."""
    if kind is None or kind == 0:
        return linear_conductivity_of(p, q, o)
    if kind == 3:
        return _base_conductivity(int(q[o + _G + 4]), q, o + _G + _R, p)
    return _base_conductivity(kind, q, o + _G, p)


@pointwise
def layer_conductivity_slope(kind, q, o, p):
    """d²Φ/dp_c² = dK_p/dp_c [m²/Pa] of a layer's law (what gravity's flux needs)."""
    if kind is None or kind == 0:
        return linear_conductivity_slope_of(p, q, o)
    if kind == 3:
        return _base_conductivity_slope(int(q[o + _G + 4]), q, o + _G + _R, p)
    return _base_conductivity_slope(kind, q, o + _G, p)


@pointwise(inline=True)
def layer_u_at_pressure(kind, q, o, p):
    """u [-] at p_c [Pa] and du/dp_c [1/Pa] of a layer's law (the inverse of
    :func:`layer_pressure`)."""
    if kind is None or kind == 0:
        return linear_u_at_pressure(p, q, o)
    dp0, pc_min, pc_max = q[o], q[o + 4], q[o + 5]
    if p > pc_max:
        return (p - pc_max) / dp0, 1.0 / dp0
    if q[o + _FLAT] > 0.0:
        s, ds = law_saturation_of(kind, q, o + _G, max(p, q[o + _FLAT]))
        return flat_u_at_pressure(p, s, ds, q, o + _FLAT)
    if p >= pc_min:
        return law_saturation_of(kind, q, o + _G, p)
    return generic_saturated_u(p, q[o + 1], q[o + 2], q[o + 3], q[o + 6])


@pointwise
def layer_saturation_at_pressure(kind, q, o, eps, w, p):
    """The layer's pore saturation [-] and dS/dp_c [1/Pa] at a p_c [Pa] (the half-cell of
    an interface node it does not own): its own S(u(p_c)), rounding included."""
    u, du = layer_u_at_pressure(kind, q, o, p)
    if u <= 0.0:
        return 0.0, 0.0
    s, ds = rounded_saturation_at(u, eps, w)
    return s, ds * du


# --- the flux through one element ----------------------------------------------------------

@pointwise(inline=True)
def body_force_term(phi_left, phi_right, p_left, p_right, k_left, k_right, drop, tol):
    """What gravity adds to an element's flux, times η Δz [m² Pa].

    Darcy's ``q = (K/η)(∂p_c/∂x − ρ g sin β)`` on an element, with the hydrostatic drop
    ``Δ_g = ρ g sin β Δz`` [Pa] (``drop``) and ``r = Δp − Δ_g`` (> 0: the liquid moves
    up, from the left node to the right one), is ``q = K̄ r/(η Δz)`` with

    * r ≥ 0: the secant permeability ``K̄ = ΔΦ/Δp``, so ``q = (ΔΦ − K̄ Δ_g)/(η Δz)``
      (the Kirchhoff flux, thesis eq. 2.4, without gravity); its limit
      ``(K_left + K_right)/2`` where ``|Δp| ≤ tol`` [Pa] (agrees to O(Δp²), no
      cancellation);
    * r < 0: the permeability of the upper node, ``K̄ = K_right``, where the liquid
      comes from: a node without mobile liquid (K = 0, dry) cannot drain downwards,
      which the secant mean (positive when the lower node is wet) would let it do.

    q is continuous (0 at r = 0 on both sides), and ``r = 0``, the hydrostatic
    profile, is an exact discrete steady state whatever the mean. Returns
    ``q η Δz − ΔΦ``.
    """
    dphi, dp = phi_right - phi_left, p_right - p_left
    kbar = 0.5 * (k_left + k_right) if abs(dp) <= tol else dphi / dp
    r = dp - drop
    if r >= 0.0:
        return -kbar * drop
    return k_right * r - dphi


@pointwise(inline=True)
def body_force_slopes(phi_left, phi_right, p_left, p_right, k_left, k_right, dk_left,
                      dk_right, drop, tol):
    """∂/∂p_c of :func:`body_force_term` by the element's left and right p_c [m²]
    (``dk_*``: dK/dp_c at the nodes [m²/Pa]). ∂K̄/∂p_right = (K_right − K̄)/Δp,
    ∂K̄/∂p_left = (K̄ − K_left)/Δp; in the limit, K̄ = (K_left + K_right)/2, K'/2 at
    each node (the derivative of what the flux uses there)."""
    dphi, dp = phi_right - phi_left, p_right - p_left
    r = dp - drop
    if r < 0.0:
        return k_left - k_right, dk_right * r
    if abs(dp) <= tol:
        return -0.5 * dk_left * drop, -0.5 * dk_right * drop
    kbar = dphi / dp
    return -((kbar - k_left) / dp) * drop, -((k_right - kbar) / dp) * drop


@pointwise(inline=True)
def element_flux(phi_left, phi_right, p_left, p_right, k_left, k_right, drop, tol,
                 inv_eta_dz, floor_k):
    """Two-point Kirchhoff flux ``q = (Φ(p_right) − Φ(p_left))/(η Δz)`` [m/s] of one
    element (thesis eq. 2.4), plus the continuation's ``δ K_sat (p_right − p_left)/(η Δz)``
    (``floor_k`` = δ K_sat [m²], 0 for the model), plus gravity's
    :func:`body_force_term` where the element's hydrostatic drop ``drop`` [Pa] is not 0
    (``k_*``: the conductivities dΦ/dp_c at the nodes [m²], read only then)."""
    q = (phi_right - phi_left) * inv_eta_dz
    if floor_k != 0.0:
        q += floor_k * (p_right - p_left) * inv_eta_dz
    if drop != 0.0:
        q += body_force_term(phi_left, phi_right, p_left, p_right, k_left, k_right, drop,
                             tol) * inv_eta_dz
    return q


@pointwise(inline=True)
def element_flux_slopes(k_left, k_right, dp_left, dp_right, g_left, g_right, inv_eta_dz,
                        floor_k):
    """∂q/∂u of :func:`element_flux` by the u of its left and right node [m/s]
    (``k_*``: the conductivities dΦ/dp_c there [m²], ``dp_*``: dp_c/du [Pa], ``g_*``:
    :func:`body_force_slopes`, 0 without gravity [m²])."""
    if floor_k != 0.0:
        k_left = k_left + floor_k
        k_right = k_right + floor_k
    return (-k_left + g_left) * dp_left * inv_eta_dz, (k_right + g_right) * dp_right * inv_eta_dz


# --- the fields of a state -------------------------------------------------------------------

@pointwise
def _interface_content(u, q, ko, oo, eo, wo, kf, of, ef, wf, vo, vf):
    """Pore liquid [m] of an interface node at u (its owner's) and its derivative in u."""
    p, dp = layer_pressure(ko, q, oo, u)
    so, dso = rounded_saturation_at(u, eo, wo)
    sf, dsf = layer_saturation_at_pressure(kf, q, of, ef, wf, p)
    return vo * so + vf * sf, vo * dso + vf * dsf * dp


@pointwise(inline=True)
def _solve_interface(target, start, q, ko, oo, eo, wo, kf, of, ef, wf, vo, vf, tol, u_max):
    """u at an interface node holding ``target`` pore liquid: Newton from ``start``,
    kept in a bracket, bisecting where a step leaves it or does not halve the one
    before (across the foreign layer's rounding the content turns from steep to flat
    within ~0.01 in u, and plain Newton cycles between the two sides)."""
    lo, hi = -1.0, u_max
    u = min(max(start, lo), hi)
    step_old = hi - lo
    for _ in range(60):
        c, dc = _interface_content(u, q, ko, oo, eo, wo, kf, of, ef, wf, vo, vf)
        f = c - target
        if abs(f) <= tol:
            # one more step: the root to round-off of u, whatever the start (the content
            # tolerance alone leaves u ~tol/(ε V) off in the saturated zone)
            un = u - f / dc
            if lo < un < hi:
                u = un
            break
        if f > 0:
            hi = u
        else:
            lo = u
        un = u - f / dc
        if not (lo < un < hi) or abs(2.0 * f) > abs(step_old * dc):
            un = 0.5 * (lo + hi)
        step_old = abs(un - u)
        if step_old <= 1e-15 * max(1.0, abs(u)):
            u = un
            break
        u = un
    return u


@pointwise
def evaluate_fields(y, wet, ni, nf, li, lpv, ei, ef, fi, ff, ii, iff, face_i,
                    face_f, kinds, prm, poff, lsc, c, wn, wl, wf, eflux):
    """The fields of state ``y`` with the faces ``wet`` (0/1 per face) held, into the
    work arrays ``wn`` (per node), ``wl`` (per layer-node entry), ``wf`` (per fiber
    entry) and ``eflux`` (per element): fiber state, pore liquid, u (closed form or the
    rounding's Newton per node, safeguarded Newton at interfaces), p_c, saturations,
    Kirchhoff potentials, fluxes, wetted area and exchange sign.

    A function of ``y`` and ``wet`` only (and the permeability floor in ``c``): every
    inner solve starts from a value of this state, never from an earlier call's
    solution, so the same arguments give the same fields bit for bit."""
    n = ni.shape[1]
    floor, a_fit, b_fit, area_k = c[C_FLOOR], c[C_FIT_A], c[C_FIT_B], c[C_AREA_K]
    perm, gravity = c[C_PERM], c[C_GRAVITY] != 0.0
    for i in range(n):
        wn[W_PORE, i] = nf[N_CAP, i] * y[ni[N_THETA, i]]
    for k in range(fi.shape[1]):
        s, ds, g, dg = fiber_uptake_at(y[fi[F_Y, k]], floor, a_fit, b_fit)
        wf[WF_S, k], wf[WF_DS, k], wf[WF_G, k], wf[WF_DG, k] = s, ds, g, dg
        wn[W_PORE, fi[F_NODE, k]] -= ff[F_COEF, k] * s
    # u per node: closed form or the rounding's Newton in the owner's law, from the
    # root's lower bound
    for i in range(n):
        j = ni[N_OWNER, i]
        if ni[N_IFACE, i] >= 0:
            continue
        s = wn[W_PORE, i] / nf[N_OWN_PV, i]
        wn[W_U, i] = rounded_inverse_at(s, lsc[j, S_EPS], lsc[j, S_W], s)
    # interfaces from the u of the next node in the owner's layer (one p_c across the
    # node), or from the owner's u at the node's mean saturation
    for m in range(ii.shape[1]):
        i, nb = ii[I_NODE, m], ii[I_NEXT, m]
        lo_, lf_ = li[L_LAYER, ii[I_OWN_LN, m]], li[L_LAYER, ii[I_FOR_LN, m]]
        s = wn[W_PORE, i] / (iff[I_VO, m] + iff[I_VF, m])
        start = wn[W_U, nb] if nb >= 0 else rounded_inverse_at(s, lsc[lo_, S_EPS],
                                                                lsc[lo_, S_W], s)
        wn[W_U, i] = _solve_interface(wn[W_PORE, i], start, prm,
                                      entry(kinds, lo_), poff[lo_], lsc[lo_, S_EPS],
                                      lsc[lo_, S_W], entry(kinds, lf_), poff[lf_],
                                      lsc[lf_, S_EPS], lsc[lf_, S_W], iff[I_VO, m],
                                      iff[I_VF, m], iff[I_TOL, m], iff[I_UMAX, m])
    for f in range(2):
        if wet[f]:
            wn[W_U, face_i[0, f]] = face_f[0, f]
    for i in range(n):
        j = ni[N_OWNER, i]
        wn[W_P, i], wn[W_DP, i] = layer_pressure(entry(kinds, j), prm, poff[j], wn[W_U, i])
    # saturation and Kirchhoff potential per layer-node entry
    for e in range(li.shape[1]):
        i, j = li[L_NODE, e], li[L_LAYER, e]
        o = poff[j]
        if ni[N_IFACE, i] < 0:
            # the pore liquid per pore volume that u is solved from (to round-off)
            wl[WL_SAT, e] = wn[W_PORE, i] / nf[N_OWN_PV, i]
        elif li[L_OWNED, e]:
            wl[WL_SAT, e] = rounded_saturation_at(wn[W_U, i], lsc[j, S_EPS], lsc[j, S_W])[0]
        else:
            wl[WL_SAT, e] = layer_saturation_at_pressure(entry(kinds, j), prm, o, lsc[j, S_EPS],
                                                         lsc[j, S_W], wn[W_P, i])[0]
        wl[WL_PHI, e] = layer_kirchhoff(entry(kinds, j), prm, o, wn[W_P, i])
        if gravity:
            wl[WL_K, e] = layer_conductivity(entry(kinds, j), prm, o, wn[W_P, i])
    for f in range(2):
        if wet[f]:
            i = face_i[0, f]
            for e in range(li.shape[1]):
                if li[L_NODE, e] == i and li[L_OWNED, e]:
                    wl[WL_SAT, e] = face_f[1, f]
    for e in range(ei.shape[1]):
        left, right = ei[E_LEFT, e], ei[E_RIGHT, e]
        eflux[e] = element_flux(wl[WL_PHI, left], wl[WL_PHI, right], wn[W_P, li[L_NODE, left]],
                                wn[W_P, li[L_NODE, right]], wl[WL_K, left], wl[WL_K, right],
                                ef[E_DROP, e], ef[E_TOL, e], ef[E_INV, e],
                                perm * lsc[ei[E_LAYER, e], S_KSAT])
    for k in range(fi.shape[1]):
        area = wetted_area_shape_at(wl[WL_SAT, fi[F_LN, k]], area_k)
        wf[WF_AREA, k] = area
        wf[WF_SIGN, k] = exchange_sign_at(area, wf[WF_G, k])
    return 0


@pointwise
def residual(y, yp, res, state, wet, ni, nf, li, lpv, ei, ef, fi, ff, ii, iff,
             face_i, face_f, kinds, prm, poff, lsc, c, wn, wl, wf, eflux):
    """F(t, y, ẏ) into ``res`` (:func:`evaluate_fields`, then :func:`write_residual`),
    and ``y`` into ``state`` (the state whose fields the work arrays hold)."""
    evaluate_fields(y, wet, ni, nf, li, lpv, ei, ef, fi, ff, ii, iff, face_i,
                    face_f, kinds, prm, poff, lsc, c, wn, wl, wf, eflux)
    write_residual(yp, y, wet, ni, nf, fi, ff, face_i, face_f, c, wf, eflux, res)
    for k in range(y.size):
        state[k] = y[k]
    return 0


@pointwise(inline=True)
def write_residual(yp, y, wet, ni, nf, fi, ff, face_i, face_f, c, wf, eflux, res):
    """F(t, y, ẏ) into ``res`` from the fields of :func:`evaluate_fields`: the balance
    ``θ̇_i − (q_{i−1} − q_i)/C_i``, the fiber rows ``v̇ − (rate · c) sign A_w G``, the held
    face nodes' ``θ − content/C`` and the absorbed volumes' ``Ȧ'_f − inflow/V``."""
    n = ni.shape[1]
    for i in range(n):
        net = (eflux[i - 1] if i > 0 else 0.0) - (eflux[i] if i < n - 1 else 0.0)
        k = ni[N_THETA, i]
        res[k] = yp[k] - net * nf[N_INV_CAP, i]
    for k in range(fi.shape[1]):
        m = fi[F_Y, k]
        res[m] = yp[m] - ff[F_RATE_AREA, k] * (wf[WF_SIGN, k] * wf[WF_AREA, k] * wf[WF_G, k])
    for f in range(2):
        ia = face_i[1, f]
        if ia < 0:
            continue
        if wet[f]:
            i = face_i[0, f]
            content = face_f[2, f]
            kf = ni[N_FIBER, i]
            if kf >= 0:
                content = content + ff[F_COEF, kf] * wf[WF_S, kf]
            res[ni[N_THETA, i]] = y[ni[N_THETA, i]] - content / nf[N_CAP, i]
            inflow = eflux[0] if f == 0 else -eflux[n - 2]
            res[ia] = yp[ia] - inflow / c[C_VSCALE]
        else:
            res[ia] = yp[ia]
    return 0


# --- the Jacobian ----------------------------------------------------------------------------

@pointwise(inline=True)
def jacobian_slopes(wet, ni, nf, li, lpv, ei, ef, fi, ff, face_i, kinds, prm, poff, lsc, c,
                    wn, wl, wf, wel):
    """What the Jacobian needs beyond the fields, at the state of the last
    :func:`evaluate_fields`: dS_p/du and the conductivity per layer-node entry, du/dθ per
    node and du/dv per fiber entry (0 at held faces), ∂q/∂u of each element by its two
    nodes (``wel``)."""
    n = ni.shape[1]
    perm, gravity = c[C_PERM], c[C_GRAVITY] != 0.0
    # dS_p/du per layer-node entry, and du/dθ, du/dv (0 at held faces)
    for i in range(n):
        wn[W_DPORE, i] = 0.0
    for e in range(li.shape[1]):
        i, j = li[L_NODE, e], li[L_LAYER, e]
        if li[L_OWNED, e]:
            ds = rounded_saturation_at(wn[W_U, i], lsc[j, S_EPS], lsc[j, S_W])[1]
        else:
            ds = layer_saturation_at_pressure(entry(kinds, j), prm, poff[j],
                                              lsc[j, S_EPS], lsc[j, S_W],
                                              wn[W_P, i])[1] * wn[W_DP, i]
        wl[WL_DSAT, e] = ds
        wn[W_DPORE, i] += lpv[e] * ds
        wl[WL_K, e] = layer_conductivity(entry(kinds, j), prm, poff[j], wn[W_P, i])
        if gravity:
            wl[WL_DK, e] = layer_conductivity_slope(entry(kinds, j), prm, poff[j], wn[W_P, i])
    for i in range(n):
        wn[W_DUDTH, i] = nf[N_CAP, i] / wn[W_DPORE, i]
    for k in range(fi.shape[1]):
        wf[WF_DUDM, k] = -ff[F_COEF, k] * wf[WF_DS, k] / wn[W_DPORE, fi[F_NODE, k]]
    for f in range(2):
        if wet[f]:
            i = face_i[0, f]
            wn[W_DUDTH, i] = 0.0
            if ni[N_FIBER, i] >= 0:
                wf[WF_DUDM, ni[N_FIBER, i]] = 0.0
    for e in range(ei.shape[1]):
        left, right = ei[E_LEFT, e], ei[E_RIGHT, e]
        il, ir = li[L_NODE, left], li[L_NODE, right]
        g_left, g_right = 0.0, 0.0
        if ef[E_DROP, e] != 0.0:
            g_left, g_right = body_force_slopes(
                wl[WL_PHI, left], wl[WL_PHI, right], wn[W_P, il], wn[W_P, ir],
                wl[WL_K, left], wl[WL_K, right], wl[WL_DK, left], wl[WL_DK, right],
                ef[E_DROP, e], ef[E_TOL, e])
        wel[0, e], wel[1, e] = element_flux_slopes(
            wl[WL_K, left], wl[WL_K, right], wn[W_DP, il], wn[W_DP, ir], g_left, g_right,
            ef[E_INV, e], perm * lsc[ei[E_LAYER, e], S_KSAT])
    return 0


@pointwise(inline=True)
def _fiber_and_face_entries(raw, k, cj, wet, ni, fi, ff, face_i, c, wn, wl, wf, wel):
    """The Jacobian's entries of the fiber rows and the absorbed-volume rows into
    ``raw`` from entry ``k`` on; the next entry."""
    n_el = wel.shape[1]
    area_k, area_div, vscale = c[C_AREA_K], c[C_AREA_DIV], c[C_VSCALE]
    # fiber rows: v̇ − rate · sign · (A_w/V_f)(S_p) G(v)
    for sub in range(2):
        for m in range(fi.shape[1]):
            g = wf[WF_G, m]
            ln = fi[F_LN, m]
            area = wf[WF_AREA, m] / area_div
            darea = (wetted_area_shape_slope_at(wl[WL_SAT, ln], area_k) / area_div
                     * wl[WL_DSAT, ln])
            cc = ff[F_RATE, m] * wf[WF_SIGN, m]
            if sub == 0:
                raw[k] = cj - cc * (area * wf[WF_DG, m] + g * darea * wf[WF_DUDM, m])
                k += 1
            else:
                raw[k] = -cc * g * darea * wn[W_DUDTH, fi[F_NODE, m]]
                k += 1
    # absorbed volumes: the flux through the face element by the unknowns of its nodes
    for f in range(2):
        if face_i[1, f] < 0:
            continue
        node = face_i[0, f]
        nb = node + 1 if f == 0 else node - 1
        dq_node, dq_nb = 0.0, 0.0
        if wet[f]:
            if f == 0:
                dq_node, dq_nb = wel[0, 0], wel[1, 0]
            else:
                dq_node, dq_nb = -wel[1, n_el - 1], -wel[0, n_el - 1]
        raw[k] = cj
        k += 1
        for side in range(2):
            mm = node if side == 0 else nb
            dq = dq_node if side == 0 else dq_nb
            raw[k] = -dq * wn[W_DUDTH, mm] / vscale
            k += 1
            if ni[N_FIBER, mm] >= 0:
                raw[k] = -dq * wf[WF_DUDM, ni[N_FIBER, mm]] / vscale
                k += 1
    return k


@pointwise
def jacobian_values(vals, raw, cj, wet, slot, held_slot, wet_order, ni, nf, li, lpv, ei,
                    ef, fi, ff, face_i, kinds, prm, poff, lsc, c, wn, wl, wf, wel):
    """∂F/∂y + cj ∂F/∂ẏ at the state of the last :func:`evaluate_fields` into ``vals``
    (coalesced, sorted by row and column): the entries of the layout's blocks, then the
    held rows', in their order into ``raw``, each then added at its place ``slot`` /
    ``held_slot`` (−1: a dropped row)."""
    n = ni.shape[1]
    jacobian_slopes(wet, ni, nf, li, lpv, ei, ef, fi, ff, face_i, kinds, prm, poff, lsc, c,
                    wn, wl, wf, wel)
    for m in range(n):
        raw[m] = cj
    k = n   # (not k = 0: numba would first compile the callee below for a literal 0)
    # R_i = θ̇_i − (q_{i−1} − q_i)/C_i, q_e by u_e and u_{e+1}: the left neighbour, the
    # right neighbour, the node itself; θ columns, then fiber columns
    for block in range(3):
        for sub in range(2):
            for i in range(n):
                if block == 0:
                    if i == 0:
                        continue
                    jn, dnet = i - 1, wel[0, i - 1]
                elif block == 1:
                    if i == n - 1:
                        continue
                    jn, dnet = i + 1, -wel[1, i]
                else:
                    jn = i
                    dnet = (wel[1, i - 1] if i > 0 else 0.0) - (wel[0, i] if i < n - 1 else 0.0)
                if sub == 0:
                    raw[k] = -dnet * wn[W_DUDTH, jn] * nf[N_INV_CAP, i]
                    k += 1
                elif ni[N_FIBER, jn] >= 0:
                    raw[k] = -dnet * wf[WF_DUDM, ni[N_FIBER, jn]] * nf[N_INV_CAP, i]
                    k += 1
    k = _fiber_and_face_entries(raw, k, cj, wet, ni, fi, ff, face_i, c, wn, wl, wf, wel)
    # the held rows θ − content(S_f)/C
    h = k
    for w in range(wet_order.size):
        i = face_i[0, wet_order[w]]
        raw[h] = 1.0
        h += 1
        kf = ni[N_FIBER, i]
        if kf >= 0:
            raw[h] = -ff[F_COEF, kf] * wf[WF_DS, kf] / nf[N_CAP, i]
            h += 1
    for m in range(vals.size):
        vals[m] = 0.0
    for e in range(k):
        if slot[e] >= 0:
            vals[slot[e]] += raw[e]
    for e in range(h - k):
        vals[held_slot[e]] += raw[k + e]
    return 0


@pointwise
def pore_liquid_of_u(u, ni, nf, li, ii, iff, kinds, prm, poff, lsc, out):
    """Pore liquid per node [m] at generalised saturations ``u`` and its derivative in
    u, into ``out`` (2, n)."""
    for i in range(u.size):
        j = ni[N_OWNER, i]
        s, ds = rounded_saturation_at(u[i], lsc[j, S_EPS], lsc[j, S_W])
        out[0, i] = nf[N_OWN_PV, i] * s
        out[1, i] = nf[N_OWN_PV, i] * ds
    for m in range(ii.shape[1]):
        i = ii[I_NODE, m]
        lo_, lf_ = li[L_LAYER, ii[I_OWN_LN, m]], li[L_LAYER, ii[I_FOR_LN, m]]
        out[0, i], out[1, i] = _interface_content(
            u[i], prm, entry(kinds, lo_), poff[lo_], lsc[lo_, S_EPS], lsc[lo_, S_W],
            entry(kinds, lf_), poff[lf_], lsc[lf_, S_EPS], lsc[lf_, S_W],
            iff[I_VO, m], iff[I_VF, m])
    return 0


@pointwise
def u_at_pressure_of(p, ni, kinds, prm, poff, out):
    """u per node [-] at capillary pressures ``p`` [Pa] in the law of its owner
    (:func:`layer_u_at_pressure`), into ``out``."""
    for i in range(p.size):
        j = ni[N_OWNER, i]
        out[i] = layer_u_at_pressure(entry(kinds, j), prm, poff[j], p[i])[0]
    return 0


@pointwise
def breached(y, ni, nf, fi, ff, floor, hi, lo, tol):
    """Whether state ``y`` holds more pore liquid than ``hi`` or less than ``lo`` at a
    node [m], or a fiber saturation beyond [−tol, 1 + tol]."""
    return breached_into(y, ni, nf, fi, ff, floor, hi, lo, tol, np.empty(ni.shape[1]))


@pointwise
def breached_into(y, ni, nf, fi, ff, floor, hi, lo, tol, pore):
    """:func:`breached`, with the pore liquid per node [m] written into ``pore``."""
    n = ni.shape[1]
    for i in range(n):
        pore[i] = nf[N_CAP, i] * y[ni[N_THETA, i]]
    for k in range(fi.shape[1]):
        s = fiber_uptake_at(y[fi[F_Y, k]], floor, 0.0, 0.0)[0]
        if s < -tol or s > 1.0 + tol:
            return True
        pore[fi[F_NODE, k]] -= ff[F_COEF, k] * s
    for i in range(n):
        if pore[i] > hi[i] or pore[i] < lo[i]:
            return True
    return False


@pointwise
def step_check(y, ni, nf, fi, ff, floor, hi, lo, tol, pore, ui, uf, us, top):
    """The check of an accepted state ``y``: 0 within its bounds, 1 a bound breached
    (:func:`breached_into`), 2 the liquid taken up fell by more than allowed.

    The uptake is ``Σ_f y[ia_f] V + (c_f + coef_f S_f)`` over the absorbed faces
    (``ui``: ia, held 0/1, fiber entry or −1; ``uf``: c_f, the pore liquid of a held
    face node, and coef_f), in their order; ``us``: the volume scale V, the allowed
    relative decrease, the liquid held at t = 0 [m] and the round-off floor [m];
    ``top[0]``: the most taken up so far [m], which a state within the bounds that
    took up more raises (a breach is not tested further, and leaves it)."""
    if breached_into(y, ni, nf, fi, ff, floor, hi, lo, tol, pore):
        return 1
    absorbed = 0.0
    for f in range(ui.shape[1]):
        a = y[ui[0, f]] * us[0]
        if ui[1, f]:
            c = uf[0, f]
            k = ui[2, f]
            if k >= 0:
                c = c + uf[1, f] * fiber_uptake_at(y[fi[F_Y, k]], floor, 0.0, 0.0)[0]
            a = a + c
        absorbed += a
    most = top[0]
    if absorbed >= most:
        top[0] = absorbed
        return 0
    if most - absorbed <= us[1] * (most + us[2]) + us[3]:
        return 0
    return 2
