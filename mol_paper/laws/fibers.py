"""Pore–fiber exchange (thesis §2.3, eq. 2.14–2.21).

The fitted inflow ``q_f(S_f)`` (eq. 2.18) is singular at ``S_f = 0``: the
true inflow at first contact is infinite but integrable (``S_f ~ √t``).
:func:`fiber_state` offers two remedies. The exact one integrates ``m = S_f²``:
``2 S_f q_f(S_f) = 2 (D/d)(1 − S_f)(a S_f + b)`` is finite at 0, but the pores then
see the fibers through ``√m``, which is not Lipschitz at 0 and makes IDA slow
and its error estimate unreliable at tight tolerances. The default caps the
singularity, ``1/S_f → 1/(S_f + s₀)`` with s₀ = 1e-4, and integrates S_f itself;
the tests show the quantities of interest move by < 0.1 % from the exact form.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .kernels import kernel, pointwise

__all__ = [
    "FIT_A", "FIT_B", "DRY_RESTORE_SCALE", "fiber_inflow", "fiber_uptake_rate", "fiber_state",
    "wetted_area_ratio", "wetted_area_ratio_derivative", "wetted_area_constants",
    "wetted_area_shape", "exchange_sign", "fiber_uptake_at", "wetted_area_shape_at",
    "wetted_area_shape_slope_at", "exchange_sign_at",
    "fourier_fiber_uptake", "time_to_fiber_saturation",
]

FIT_A = 1.45  #: fitted constant a of eq. 2.18
FIT_B = 0.6   #: fitted constant b of eq. 2.18
#: s_r of the wetted area's continuation below S_p = 0 (:func:`wetted_area_ratio`) [-]:
#: the overdraw at which the restoring exchange is 4× its rate at S_p = 0 (the
#: tolerance scale of the default rtol 1e-4; the bounds guard allows −1e-3 there)
DRY_RESTORE_SCALE = 1e-4


def fiber_inflow(fiber_saturation: ArrayLike, diffusivity: float, half_thickness: float,
                 a: float = FIT_A, b: float = FIT_B) -> np.ndarray:
    """Fitted inflow through a wetted fiber surface, eq. 2.18 [m/s].

    ``q_f = (D/d) (a (1 − S_f) + b (1/S_f − 1))``; infinite at ``S_f = 0``.
    """
    s = np.asarray(fiber_saturation, dtype=float)
    with np.errstate(divide="ignore"):
        return diffusivity / half_thickness * (a * (1.0 - s) + b * (1.0 / s - 1.0))


def fiber_uptake_rate(fiber_saturation: ArrayLike, a: float = FIT_A,
                      b: float = FIT_B) -> np.ndarray:
    """``2 S_f q_f(S_f) d/D = 2 (1 − S_f)(a S_f + b)`` [-]: the regular form of eq. 2.18.

    ``φ_f dm/dt = (A_w/V_f) (D/d) · fiber_uptake_rate(√m)`` with ``m = S_f²``.
    """
    s = np.asarray(fiber_saturation, dtype=float)
    return 2.0 * (1.0 - s) * (a * s + b)


def fiber_state(v: ArrayLike, floor: float = 0.0, a: float = FIT_A, b: float = FIT_B,
                derivative: bool = True
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    """The fiber unknown ``v`` of the transport model and its uptake law.

    ``φ_f dv/dt = (A_w/V_f)(S_p) (D/d) G(v)`` with

    * ``floor = 0``: ``v = S_f²``, ``G = 2 (1 − S_f)(a S_f + b)`` — eq. 2.18 exactly,
      the singularity removed by the change of variable (the coupling to the pores
      through S_f = √v is then not Lipschitz at v = 0);
    * ``floor = s₀ > 0``: ``v = S_f``, ``G = a (1 − S_f) + b (1/(S_f + s₀) − 1/(1 + s₀))`` —
      eq. 2.18 with the 1/S_f singularity capped at 1/s₀ (and still G(1) = 0).

    Returns
    -------
    S_f, dS_f/dv, G, dG/dv : ndarray
        (dG/dv is None with ``derivative=False``: the residual does not need it.)
    """
    s, ds, g, dg = _fiber_state(v, floor, a, b)
    return s, ds, g, (dg if derivative else None)


@pointwise(inline=True)
def fiber_uptake_at(v, floor, a, b):
    """:func:`fiber_state` at one fiber unknown v: (S_f, dS_f/dv, G, dG/dv)."""
    if floor == 0.0:
        s = math.sqrt(max(v, 0.0))
        ds = 0.5 / math.sqrt(max(v, 1e-16))
        sc = min(s, 1.0)
        g = 2.0 * (1.0 - sc) * (a * sc + b)
        return s, ds, g, (2.0 * (a - b - 2.0 * a * sc) if s < 1.0 else 0.0) * ds
    inv = 1.0 / (max(v, 0.0) + floor)
    g = a * (1.0 - v) + b * (inv - 1.0 / (1.0 + floor))
    return v, 1.0, g, -a - (b * inv * inv if v >= 0.0 else 0.0)


@kernel
def _fiber_state(v, floor, a, b):
    s, ds, g, dg = np.empty(v.size), np.empty(v.size), np.empty(v.size), np.empty(v.size)
    for i in range(v.size):
        s[i], ds[i], g[i], dg[i] = fiber_uptake_at(v[i], floor, a, b)
    return s, ds, g, dg


def wetted_area_ratio(pore_saturation: ArrayLike, r_min: float, r_max: float,
                      half_thickness: float) -> np.ndarray:
    """Wetted fiber surface per fiber volume, eq. 2.21 [1/m], S_p capped at 1.

    ``ln(1 + S_p (r_max − r_min)/r_min) / (ln(r_max/r_min) d)``: 0 when dry, 1/d when full.
    Below S_p = 0 (reached only through the time discretisation, when fast fibers
    drain a filling node) it turns negative, so the fibers hand the overdrawn liquid
    back: S_p = 0 is then a smooth, attracting state. (Clipped at 0, the exchange had
    a kink there and IDA's higher-order BDF steps overdrew the pores by up to 2 % of
    their volume at D = 1e-8 m²/s without noticing.) The continuation is
    ``k s − k² s²/2 + k s³/s_r²`` (``s = S_p``, ``k = (r_max − r_min)/r_min``,
    ``s_r`` = :data:`DRY_RESTORE_SCALE`): it matches ``ln(1 + k s)`` to second order
    at 0 (C², no kink for the BDF steps), and its slope, the rate at which an
    overdrawn node is refilled, is 4× the slope at 0 at ``s = −s_r`` and 301× at
    ``−10 s_r``. Continued linearly, an overdraw was pulled back only at the rate
    at which the fibers drain the node, which BDF's extrapolated history could
    outrun: a slowly advancing dry front (pores at S_p ~ 1e-3, fibers taking up
    fast) was overdrawn to S_p = −1.4e-3 in two accepted steps. Steeper, the
    overdrawn trial step's corrector moves far from its predictor and fails the
    error test. For ``S_p ≥ 0`` the function is eq. 2.21 unchanged.
    """
    k, _ = wetted_area_constants(r_min, r_max, half_thickness)
    return wetted_area_shape(pore_saturation, k) / (np.log(r_max / r_min) * half_thickness)


def wetted_area_constants(r_min: float, r_max: float,
                          half_thickness: float) -> tuple[float, float]:
    """``(k, c)`` of eq. 2.21 written as ``A_w/V_f = c · wetted_area_shape(S_p, k)``:
    ``k = (r_max − r_min)/r_min`` [-], ``c = 1/(ln(r_max/r_min) d)`` [1/m] (the residual
    folds them once)."""
    return (r_max - r_min) / r_min, 1.0 / (np.log(r_max / r_min) * half_thickness)


def wetted_area_shape(pore_saturation: ArrayLike, k: float) -> np.ndarray:
    """``ln(1 + k S_p)`` with S_p capped at 1 and continued below 0 as in
    :func:`wetted_area_ratio` [-]
    (the S_p-dependence of :func:`wetted_area_ratio`: :func:`wetted_area_shape_at`)."""
    return _wetted_area_shape(pore_saturation, k)


@pointwise(inline=True)
def wetted_area_shape_at(s, k):
    """:func:`wetted_area_shape` at one S_p [-]."""
    s = min(s, 1.0)
    n = min(s, 0.0)
    if s < 0.0:
        # below 0: ln(1 + k s)'s Taylor polynomial to second order (C² at 0) plus a cubic
        # that makes the restoring slope 4k at −DRY_RESTORE_SCALE and 301k at −10× it
        return n * (k - n * (0.5 * k * k - k / DRY_RESTORE_SCALE ** 2 * n))
    return math.log1p(max(s, 0.0) * k)


@pointwise(inline=True)
def wetted_area_shape_slope_at(s, k):
    """d/dS_p of :func:`wetted_area_shape_at` [-] (0 above S_p = 1)."""
    if s > 1.0:
        return 0.0
    n = min(s, 0.0)
    if s < 0.0:
        return k - k * k * n + 3.0 * k / DRY_RESTORE_SCALE ** 2 * n * n
    return k / (1.0 + min(max(s, 0.0), 1.0) * k)


@pointwise(inline=True)
def exchange_sign_at(area, uptake):
    """:func:`exchange_sign` of one fiber entry."""
    return -1.0 if area < 0.0 and uptake < 0.0 else 1.0


@kernel
def _wetted_area_shape(s, k):
    out = np.empty(s.size)
    for i in range(s.size):
        out[i] = wetted_area_shape_at(s[i], k)
    return out


@kernel
def _wetted_area_slope(s, k):
    out = np.empty(s.size)
    for i in range(s.size):
        out[i] = wetted_area_shape_slope_at(s[i], k)
    return out


def wetted_area_ratio_derivative(pore_saturation: ArrayLike, r_min: float, r_max: float,
                                 half_thickness: float) -> np.ndarray:
    """d/dS_p of :func:`wetted_area_ratio` [1/m] (0 above S_p = 1; below 0 that of the
    continuation, ``k − k² S_p + 3 k S_p²/s_r²`` times ``1/(ln(r_max/r_min) d)``)."""
    k, _ = wetted_area_constants(r_min, r_max, half_thickness)
    return _wetted_area_slope(pore_saturation, k) / (np.log(r_max / r_min) * half_thickness)


def exchange_sign(area: ArrayLike, uptake: ArrayLike) -> np.ndarray:
    """−1 where the wetted area and the fibers' uptake law are both negative, else 1.

    Both are continued beyond their physical range so that an overshoot is pulled
    back: A_w < 0 for overdrawn pores (S_p < 0, :func:`wetted_area_ratio`), G < 0 for
    overfull fibers (S_f > 1, :func:`fiber_state`). Their product would turn positive
    (more uptake) when both overshoot at once; the exchange ``sign · A_w · G`` keeps
    returning liquid there (the sign is piecewise constant: its derivative is 0).
    """
    area, uptake = np.broadcast_arrays(np.asarray(area, float), np.asarray(uptake, float))
    return _exchange_sign(area, np.ascontiguousarray(uptake))


@kernel
def _exchange_sign(area, uptake):
    out = np.empty(area.size)
    for i in range(area.size):
        out[i] = exchange_sign_at(area[i], uptake[i])
    return out


def fourier_fiber_uptake(t: ArrayLike, diffusivity: float, half_thickness: float,
                         fiber_capacity: float, n_terms: int = 1000
                         ) -> tuple[np.ndarray, np.ndarray]:
    """Exact diffusion into a fiber wall after a step wetting (eq. 2.15–2.17).

    Returns
    -------
    fiber_saturation : ndarray
        Wall-averaged saturation s_f(t) = 1 − (8/π²) Σ e^{−λ_n t}/(2n+1)² (eq. 2.16) [-].
    inflow : ndarray
        Surface inflow q(d, t) = D ∂s/∂ζ(d, t) = (2D/d) Σ e^{−λ_n t} (eq. 2.17) [m/s],
        with λ_n = (D/φ_f) ((2n+1)π/(2d))².
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))[:, None]
    k = 2.0 * np.arange(n_terms) + 1.0
    with np.errstate(under="ignore"):  # late terms vanish; that is the point of the series
        decay = np.exp(-diffusivity / fiber_capacity * (k * np.pi / (2.0 * half_thickness)) ** 2
                       * t)
        s_f = 1.0 - 8.0 / np.pi ** 2 * np.sum(decay / k ** 2, axis=1)
    q = 2.0 * diffusivity / half_thickness * np.sum(decay, axis=1)
    return s_f, q


def time_to_fiber_saturation(fiber_saturation: ArrayLike, area_ratio: float, diffusivity: float,
                             half_thickness: float, fiber_capacity: float,
                             a: float = FIT_A, b: float = FIT_B) -> np.ndarray:
    """Time for a fiber to reach ``S_f`` under a constant wetted area ratio [s].

    Closed-form integral of ``φ_f dS_f/dt = A q_f(S_f)`` from ``S_f = 0``:
    ``t = φ_f d/(A D) [−ln(1 − S)/(a + b) − b/(a (a + b)) ln(1 + a S/b)]``.
    The analytic limit the transport model is tested against.
    """
    s = np.asarray(fiber_saturation, dtype=float)
    integral = -np.log1p(-s) / (a + b) - b / (a * (a + b)) * np.log1p(a * s / b)
    return fiber_capacity * half_thickness / (area_ratio * diffusivity) * integral
