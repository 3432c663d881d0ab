"""Sorptivity of a medium: the Boltzmann similarity solution of horizontal uptake.

Without fibers and gravity, liquid entering a semi-infinite dry medium from a face
held at p_c = 0 obeys ``∂θ/∂t = ∂/∂z (K(p_c)/η ∂p_c/∂z)`` (θ = φ_p S_p), whose solution
depends on z/√t only (Boltzmann): the uptake per face is ``V = S √t`` with the
sorptivity S [m/√s]. This module computes S from the retention and permeability
laws alone, with numerics of its own (no finite volumes, no time stepping), so
that it checks the transport model independently.

Method (Philip's flux-concentration form). With λ = z/√t and
``F(θ) = ∫_{θ_i}^{θ} λ dθ'`` (twice the flux times √t), the similarity equation
becomes ``dλ/dΨ = −2/F`` with the Kirchhoff potential Ψ (dΨ = K/η |dp_c|, 0 at the
dry state), so

    λ(θ) = 2 ∫_{Ψ(θ)}^{Ψ_s} dΨ'/F,     F(θ) = ∫_{θ_i}^{θ} λ dθ',     S = F(θ_s).

A saturated zone (θ constant while p_c falls from pc_min to 0) is a jump of Ψ at
θ_s and is included exactly. The pair is solved by fixed-point iteration on a
grid of states, averaging each iterate geometrically with its image (F ↦ λ ↦ F
maps c F to F/c, so the plain iteration would not damp its scale).
"""

from __future__ import annotations

import numpy as np

__all__ = ["sorptivity_of_profile", "law_states", "regularised_states", "sorptivity"]


def sorptivity_of_profile(theta, psi, *, rtol: float = 1e-12, max_iter: int = 2000):
    """Sorptivity S [m/√s] of states ordered from dry to wet.

    Parameters
    ----------
    theta : array_like
        Liquid content θ [-] of each state, non-decreasing (θ[0] the initial, θ[-1]
        the content at the face).
    psi : array_like
        Kirchhoff potential Ψ = ∫K/η dp_c [m²/s] of each state, increasing, from
        the dry state (any constant).
    rtol : float
        Relative change of F between iterates at which to stop [-].
    max_iter : int
        Iteration limit; ``RuntimeError`` beyond it.

    Returns
    -------
    (S, lam) : float, ndarray
        The sorptivity [m/√s] and the similarity position λ = z/√t [m/√s] of each state.
    """
    theta = np.asarray(theta, dtype=float)
    psi = np.asarray(psi, dtype=float)
    dth = np.diff(theta)
    dpsi = np.diff(psi)
    if np.any(dth < 0) or np.any(dpsi < 0):
        raise ValueError("theta must be non-decreasing and psi increasing from dry to wet")
    # start: a linear profile with the sorptivity of constant diffusivity ΔΨ/Δθ
    span = theta[-1] - theta[0]
    f = 2.0 * np.sqrt((psi[-1] - psi[0]) * span / np.pi) * (theta - theta[0]) / span
    for _ in range(max_iter):
        # λ_j = 2 Σ_{k ≥ j} ΔΨ_k / F_{k+½}: midpoint rule, finite at the dry end (F_0 = 0)
        f_mid = 0.5 * (f[1:] + f[:-1])
        lam = np.zeros_like(f)
        # (states the permeability has not reached yet, ΔΨ = 0, add nothing)
        step = np.divide(dpsi, f_mid, out=np.zeros_like(dpsi), where=dpsi > 0)
        lam[:-1] = 2.0 * np.cumsum(step[::-1])[::-1]
        image = np.concatenate([[0.0], np.cumsum(0.5 * (lam[1:] + lam[:-1]) * dth)])
        new = np.sqrt(f * image)
        done = np.max(np.abs(new[1:] / f[1:] - 1.0)) <= rtol
        f = new
        if done:
            return float(f[-1]), lam
    raise RuntimeError(f"sorptivity iteration did not converge in {max_iter} iterations")


def _kirchhoff(law, p, viscosity):
    """Ψ(p) = ∫_p^{pc_max} K(S(p'))/η dp' [m²/s] at the pressures ``p`` (decreasing),
    by 8-point Gauss–Legendre in ln p between consecutive ones above pc_min and
    exactly (K = K_sat) below."""
    p = np.asarray(p, dtype=float)
    g, wg = np.polynomial.legendre.leggauss(8)
    psi = np.zeros_like(p)
    above = p >= law.pc_min
    pa = p[above]
    if len(pa) > 1:
        xa, xb = np.log(pa[:-1]), np.log(pa[1:])
        xq = 0.5 * (xa + xb)[:, None] + 0.5 * (xb - xa)[:, None] * g[None, :]
        pq = np.exp(xq)
        integrand = law.kirchhoff_derivative(pq) * pq
        seg = -0.5 * (xb - xa) * (integrand @ wg)     # ∫ over decreasing p: positive
        psi[above] = np.concatenate([[0.0], np.cumsum(seg)])
    last = psi[above][-1] if above.any() else 0.0
    p_last = pa[-1] if above.any() else law.pc_min
    psi[~above] = last + law.k_sat * (p_last - p[~above])
    return psi / viscosity


def law_states(law, n: int = 20000):
    """States (p_c [Pa], S_p [-]) of a law without regularisation, dry to wet.

    Pressures log-spaced from pc_max to pc_min merged with those of uniformly
    spaced saturations (so both the dry front and a steep wet end are resolved),
    then the saturated zone's end p_c = 0 at S_p = 1.
    """
    p_log = np.geomspace(law.pc_max, law.pc_min, n)
    s_lin = np.linspace(0.0, 1.0, n)
    p = np.unique(np.concatenate([p_log, law.pressure(s_lin)]))[::-1]
    p = p[(p <= law.pc_max) & (p >= law.pc_min)]
    s = np.clip(law.saturation(p), 0.0, 1.0)
    s[0], s[-1] = 0.0, 1.0
    return np.concatenate([p, [0.0]]), np.concatenate([s, [1.0]])


def regularised_states(reg, n: int = 20000):
    """States (p_c [Pa], S_p [-]) of a regularised law in the generalised saturation u
    (:class:`~mol_paper.laws.RegularisedLaw`), dry to wet, u from 0 to ``reg.u_wet``.

    The u grid is that of :func:`law_states` on [0, 1] plus a dense one over the
    rounding and the saturated zone.
    """
    p_law, _ = law_states(reg.law, n)
    u_law = np.clip(reg.law.saturation(p_law[:-1]), 0.0, 1.0)
    w = max(reg.rounding, 1e-12)
    u_round = 1.0 - w + w * np.linspace(0.0, 5.0, n // 4)
    u_sat = 1.0 + (reg.u_wet - 1.0) * np.concatenate(
        [np.geomspace(1e-12, 1.0, n // 4), np.linspace(0.0, 1.0, n // 4)])
    u = np.unique(np.concatenate([u_law, u_round, u_sat, [0.0, reg.u_wet]]))
    u = u[(u >= 0.0) & (u <= reg.u_wet)]
    p, _ = reg.pressure(u)
    s, _ = reg.saturation(u)
    p[-1] = 0.0
    return p, s


def sorptivity(law, porosity: float, viscosity: float, states=None, n: int = 20000):
    """Sorptivity S [m/√s] of a medium's law for a liquid of viscosity η, initially dry.

    Parameters
    ----------
    law : RetentionLaw
        The layer law (e.g. ``LinearRetention.of(medium, liquid)``,
        ``VanGenuchten(...).law(medium, liquid)``): its ``saturation``,
        ``pressure``, ``kirchhoff_derivative`` (= K_p(S_p(p_c))), ``pc_min``, ``pc_max``
        and ``k_sat`` are used.
    porosity : float
        φ_p [-].
    viscosity : float
        η [Pa s].
    states : (p_c, S_p) arrays, optional
        The states to solve on, dry to wet; default :func:`law_states` (no
        regularisation). Pass :func:`regularised_states` of a regularised law to get
        the sorptivity of the equation the finite-volume model solves.
    n : int
        Resolution of the default states.

    Returns
    -------
    float
        S [m/√s]; the uptake through one face is S √t [m³/m²].
    """
    p, s = law_states(law, n) if states is None else states
    psi = _kirchhoff(law, p, viscosity)
    s = np.asarray(s, dtype=float)
    # the dry state once (a law that is 0 to round-off over a range of p_c would put F = 0
    # there; its Ψ is kept, being cumulative)
    keep = np.concatenate([[True], s[1:] > s[0]])
    return sorptivity_of_profile(porosity * s[keep], psi[keep])[0]
