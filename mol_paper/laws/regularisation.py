"""The one regularisation of every retention law: a generalised saturation u.

The discretisation's unknown is not p_c but a per-layer generalised saturation ``u``
[-]: the pore saturation on [0, 1], continued beyond it so that the storage dS/du never
vanishes, which is what lets IDA start from a dry sheet (with p_c as the unknown and
tiny regularisation it failed at t = 0 on ≥ 400 nodes) and fill a node without a kink.
:class:`RegularisedLaw` is that construction for any
:class:`~mol_paper.laws.base.RetentionLaw`; the law supplies only its p_c(u) beyond
[0, 1] (:class:`~mol_paper.laws.base.PressureInU`: the linear law's closed forms,
:class:`~mol_paper.laws.linear.LinearPressureInU`, or :class:`GenericPressureInU`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from .base import PressureInU, RetentionLaw
from .kernels import kernel, pointwise

__all__ = [
    "DEFAULT_STORAGE", "DEFAULT_SMOOTHING",
    "rounded_saturation", "rounded_inverse_saturation", "rounded_saturation_scalar",
    "rounded_saturation_at", "rounded_inverse_at", "generic_continuation",
    "flat_zone_pressure", "flat_zone_saturation", "flat_pressure", "flat_u_at_pressure",
    "RegularisedLaw", "GenericPressureInU",
]

DEFAULT_STORAGE = 1e-3   #: pseudo-compressibility of the saturated zone [-]
DEFAULT_SMOOTHING = 0.03  #: length of the exponential rounding of S(u) at full saturation [-]


# --- the rounding of S(u) at full saturation -------------------------------------------

#: beyond x = u − (1 − w) > _LINEAR_TAIL·w the rounding is the saturated line to round-off
_LINEAR_TAIL = 40.0


@pointwise
def rounded_saturation_at(u, eps, w):
    """:func:`rounded_saturation` at one u: (S [-], dS/du [-])."""
    if w > 0.0:
        x = max(u - (1.0 - w), 0.0)
        e = math.exp(max(x * (-1.0 / w), -700.0))   # no underflow; e^{−700} ≈ 0
        return u - (1.0 - eps) * (x - w * (1.0 - e)), eps + (1.0 - eps) * e
    if u > 1.0:
        return 1.0 + eps * (u - 1.0), eps
    return u, 1.0


@pointwise
def rounded_inverse_at(s, eps, w, guess):
    """u with :func:`rounded_saturation_at` (u) = s (see :func:`rounded_inverse_saturation`);
    ``guess`` starts the Newton solve in the rounding."""
    if w <= 0.0:
        return 1.0 + (s - 1.0) / eps if s > 1.0 else s
    lo = 1.0 - w
    a = (1.0 - eps) * w
    # the saturated line inverted: a lower bound of x, exact once e^{−x/w} < e^{−40}
    x_lin = (s - lo - a) / eps
    if x_lin > _LINEAR_TAIL * w:
        return lo + x_lin
    if not s > lo:
        return s
    t = s - lo
    lb = max(max(t, x_lin), 0.0)   # lower bound of the root
    x = max(lb, guess - lo)
    for _ in range(100):
        e = math.exp(max(x * (-1.0 / w), -700.0))
        r = t - eps * x - a * (1.0 - e)
        x = max(x + r / (eps + (1.0 - eps) * e), lb)
        if abs(r) <= 4e-16:   # S matched to round-off
            break
    return lo + x


def rounded_saturation(u: ArrayLike, eps: float, w: float) -> tuple[np.ndarray, np.ndarray]:
    """Pore saturation S(u) [-] and dS/du of a regularised law.

    With smoothing w > 0: ``S = u − (1 − ε) (x − w (1 − e^{−x/w}))``,
    ``x = (u − (1 − w))⁺``, so ``dS/du = ε + (1 − ε) e^{−x/w}`` decays from 1 to
    the saturated-zone storage ε with length w, and S approaches the saturated
    line ``1 + ε (u − 1)`` from below. w = 0: S = u up to 1, the saturated line above.
    """
    return _rounded_saturation(u, eps, w)


@kernel(scalar=rounded_saturation_at)
def _rounded_saturation(u, eps, w):
    s, ds = np.empty(u.size), np.empty(u.size)
    for i in range(u.size):
        s[i], ds[i] = rounded_saturation_at(u[i], eps, w)
    return s, ds


def rounded_inverse_saturation(s: ArrayLike, eps: float, w: float,
                               guess: ArrayLike | None = None) -> np.ndarray:
    """u with :func:`rounded_saturation` (u) = s.

    Closed form outside the rounding; inside it a Newton solve per entry
    (ε x + (1 − ε) w (1 − e^{−x/w}) is concave and increasing in x: from below the
    root the iterates increase monotonically to it, from above the first step lands
    below it). ``guess`` (an approximate u of the same entries; the residual passes
    none, so that its result depends on s only) starts it; a start is never taken
    below the lower bound max(s − (1 − w), the saturated line's inverse).
    """
    s = np.asarray(s, dtype=float)
    # guess = s starts every entry at its lower bound, the same as no guess
    return _rounded_inverse(s, eps, w, s if guess is None else np.asarray(guess, dtype=float))


@kernel(scalar=rounded_inverse_at)
def _rounded_inverse(s, eps, w, guess):
    u = np.empty(s.size)
    for i in range(s.size):
        u[i] = rounded_inverse_at(s[i], eps, w, guess[i])
    return u


def rounded_saturation_scalar(u: float, eps: float, w: float) -> tuple[float, float]:
    """:func:`rounded_saturation` at one u (Python floats)."""
    s, ds = rounded_saturation_at(float(u), eps, w)
    return float(s), float(ds)


# --- a law in the generalised saturation u -------------------------------------------------

@dataclass(frozen=True)
class RegularisedLaw:
    """A layer's retention law written in the generalised saturation ``u`` [-].

    * **pressure** p_c(u): the law's inverse p_c(S) on [0, 1], continued C¹ and strictly
      decreasing beyond it (``law.pressure_in_u()``): below u = 0 (reached only by
      round-off) with the law's slope at S = 0, above u = 1 through a saturated zone
      that ends at p_c = 0 at :attr:`u_wet`.
    * **saturation** S(u) = u on [0, 1 − w], then rounded into the saturated line
      ``1 + ε (u − 1)`` (:func:`rounded_saturation`) with the saturated-zone storage
      ε = :attr:`slope` (pseudo-compressibility: the pores hold ``storage`` of their
      volume more liquid at p_c = 0, whatever the law) and the width w =
      :attr:`rounding`.

    So dS/du ≥ ε > 0 everywhere: the storage term never degenerates. ``smoothing`` =
    w > 0 rounds the kink of S(u) at u = 1 exponentially from u = 1 − w on: the storage
    dS/du decays from 1 to ε as ``e^{−x/w}`` (S(1) = 1 − (1 − ε) w/e, 0.963 at the
    default w = 0.1; S within w e^{-5} of the saturated line from u = 1 + 4w on); 0 keeps
    it sharp. Seen from the liquid content (the unknown), the stiffness 1/(dS/du) then
    grows over a content interval ~ε w instead of the ~ε² w of a quadratic rounding,
    which is what IDA's error test and Newton iteration stumble on each time a node
    fills.

    Implements :class:`~mol_paper.laws.base.GeneralisedSaturationLaw`.

    Parameters
    ----------
    law : RetentionLaw
        The layer's law in p_c (linear, Brooks–Corey, van Genuchten).
    storage : float
        Excess liquid at p_c = 0 as a fraction of the pore volume [-].
    smoothing : float
        Width of the rounding of S(u) at u = 1 for a law with L₀ ≥ 1 [-] (see
        :attr:`rounding`); 0 = none.
    """

    law: RetentionLaw
    storage: float = DEFAULT_STORAGE
    smoothing: float = DEFAULT_SMOOTHING

    @cached_property
    def _law_in_u(self) -> PressureInU:
        """The law's own continuation (``law.pressure_in_u()``)."""
        return self.law.pressure_in_u()

    @cached_property
    def in_u(self) -> PressureInU:
        """The law's p_c(u) beyond [0, 1] (``law.pressure_in_u()``; a law flatter at
        saturation than the saturated zone, L₀ < ``storage``, continued by
        :meth:`GenericPressureInU.regularised`)."""
        base = self._law_in_u
        if isinstance(base, GenericPressureInU):
            return base.regularised(self.storage, self.rounding)
        return base

    @property
    def saturation_length(self) -> float:
        """L₀ = pc_min/|dp_c/du| at u = 1 [-] (see :attr:`rounding`)."""
        return self._law_in_u.saturation_length

    @cached_property
    def slope(self) -> float:
        """dS/du in the saturated zone, ε [-]: ``storage`` spread over the zone."""
        return self._law_in_u.storage_slope(self.storage)

    @property
    def u_wet(self) -> float:
        """Generalised saturation at p_c = 0 (a face in contact with liquid) [-]."""
        return self.in_u.u_wet

    @cached_property
    def rounding(self) -> float:
        """Width w of the rounding in u [-]: ``smoothing · min(1, max(L₀, 0.1))``.

        ``L₀ = pc_min/|dp_c/du|`` at u = 1 is the law's own pressure length at
        saturation (how far in u the pressure would take to fall from pc_min to 0 at
        its slope there). Over the rounding p_c moves by ~w |dp_c/du| = smoothing ·
        pc_min · min(1, L₀)/L₀ ≤ smoothing · pc_min on either side of pc_min, so
        every law is rounded over the same small fraction of its saturated zone's
        pressure range, and S_p(p_c) is the law's outside it. A law that is nearly
        flat at saturation (van Genuchten with a far air entry: L₀ ~ 1e-10) would
        otherwise be rounded over pressures up to ~1/α, where its permeability is
        largest (a sorptivity 1.4 % low at smoothing 0.1). The floor 0.1 keeps such a
        law rounded at all: there p_c(u) is so steep at u = 1 that IDA's error estimate
        failed without it before the saturated nodes' deficit became IDA's unknown (that
        sheet: S_p = 1.03 at smoothing·L₀, a 500 000-step stall at w = 0.001, none at
        0.003); it costs < 0.1 % (sorptivity −0.073 % at smoothing 0.1). The linear law
        has L₀ = 1/(1 − pc_min/pc_max) ≥ 1: w = smoothing. A law with L₀ < ``storage``
        is not rounded at all in S_p(p_c): its saturated zone begins inside the law
        (:meth:`GenericPressureInU.regularised`), and w shapes only the coordinate u.
        """
        return self.smoothing * min(1.0, max(self.saturation_length, 0.1))

    def saturation(self, u: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Pore saturation S(u) [-] and dS/du of the layer that owns the node."""
        return rounded_saturation(u, self.slope, self.rounding)

    def inverse_saturation(self, s: ArrayLike, guess: ArrayLike | None = None) -> np.ndarray:
        """u with S(u) = s (:func:`rounded_inverse_saturation`)."""
        return rounded_inverse_saturation(s, self.slope, self.rounding, guess)

    def saturation_scalar(self, u: float) -> tuple[float, float]:
        """:meth:`saturation` at one u (floats)."""
        return rounded_saturation_scalar(u, self.slope, self.rounding)

    def saturation_at_pressure_scalar(self, p: float) -> tuple[float, float]:
        """Pore saturation [-] and dS/dp_c [1/Pa] at a given p_c (across an interface).

        The layer's own S(u(p_c)), rounding included, with u(p_c) the inverse of
        its p_c(u) (``u_at_pressure_scalar``), so a layer holds the same liquid at
        a given p_c whether or not it owns the node; 0 above pc_max. (Without the
        rounding here, a foreign half-cell kinks at the layer's air entry where the
        owned nodes beside it are smooth: an interface node held near that p_c
        made IDA's error test fail on every other step.)
        """
        u, du_dp = self.u_at_pressure_scalar(p)
        if u <= 0.0:
            return 0.0, 0.0
        s, ds = self.saturation_scalar(u)
        return s, ds * du_dp

    def saturation_at_pressure(self, p_c: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`saturation_at_pressure_scalar` on an array of p_c (off the hot path)."""
        p = np.asarray(p_c, dtype=float)
        s, ds = np.empty(p.shape), np.empty(p.shape)
        for k, pk in np.ndenumerate(p):
            s[k], ds[k] = self.saturation_at_pressure_scalar(float(pk))
        return s, ds


    def pressure(self, u: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """p_c(u) [Pa] and dp_c/du [Pa], C¹ and strictly decreasing."""
        return self.in_u.pressure(u)

    def pressure_scalar(self, u: float) -> tuple[float, float]:
        """:meth:`pressure` at one u (floats)."""
        return self.in_u.pressure_scalar(u)

    def u_at_pressure_scalar(self, p: float) -> tuple[float, float]:
        """Inverse of :meth:`pressure_scalar`: u at p_c and du/dp_c [1/Pa] (floats)."""
        return self.in_u.u_at_pressure_scalar(p)

    def kirchhoff(self, p_c: ArrayLike) -> np.ndarray:
        """The law's Kirchhoff potential ∫K_p dp [m² Pa]."""
        return self.in_u.kirchhoff(p_c)

    def kirchhoff_derivative(self, p_c: ArrayLike) -> np.ndarray:
        """dΦ/dp_c = K_p(S(p_c)) [m²]: K_sat below pc_min, 0 above pc_max."""
        return self.in_u.kirchhoff_derivative(p_c)


# --- the continuation of any law beyond [0, 1] -------------------------------------------

@dataclass(frozen=True)
class GenericPressureInU:
    """p_c(u) of any law (Brooks–Corey, van Genuchten): its inverse on [0, 1],
    continued linearly with the slope p'(0) below 0 and into a saturated zone above 1
    that ends at p_c = 0 at ``u_wet``:

    * ``L₀ = pc_min/|p'(1)| ≥ 1``: ``p_c = pc_min + p'(1) (u − 1)``, u_wet = 1 + L₀
      (as the linear law, whose L₀ = 1/k₁ ≥ 1);
    * ``L₀ < 1`` (a law nearly flat at its air entry, e.g. van Genuchten with h_s in
      its flat part, where L₀ can be 1e-4): the slope relaxes exponentially from
      p'(1) to a gentle one, ``p_c = pc_min − a x − b w₂ (1 − e^{−x/w₂})``, x = u − 1,
      w₂ = L₀/2, a + b = |p'(1)|, a fixed by p_c = 0 at u_wet = 2. C^∞, decreasing,
      and the zone keeps length 1 in u, so the rounding (length ≤ smoothing) has
      decayed there and the storage slope stays small.
    * ``L₀ < storage`` (:meth:`regularised`; a law flatter at saturation than the
      saturated zone's pseudo-storage, e.g. van Genuchten without an air entry, L₀ ~
      1e-12): the saturated zone begins inside the law, at the pressure p_r where the
      law's own pressure length ``L(p) = p |dS/dp|`` reaches the pseudo-storage. Above
      p_r the law is kept; for S_p ≥ S(p_r) the pressure is a monotone cubic in S_p
      from (S(p_r), p_r), with the law's slope there, to p_c = 0 at the saturated
      zone's content S(u_wet) = 1 + ε(1 − …) (:func:`flat_zone_pressure`), and
      p_c(u) = that pressure at the rounded saturation S(u). So |dp_c/dS_p| ≤ ~1.5
      p_r/storage (instead of the law's ~p_c/(n (1 − S)), 1e10 Pa and more near a
      missing air entry), the rounding of S(u) shapes only the coordinate u and no
      longer the law S_p(p_c), and no p_c is reached only within round-off of S_p.

    The pores store ``1 + ε (u − 1)`` with ``ε = storage/(u_wet − 1)``
    (:meth:`storage_slope`): the excess at p_c = 0 is ``storage`` of the pore volume,
    as for the linear law.

    Needs of the law, besides :class:`~mol_paper.laws.base.RetentionLaw`:
    ``pressure_with_derivative(S) -> (p_c, dp_c/dS)`` and the float twins
    ``pressure_scalar(S) -> (p_c, dp_c/dS)``, ``saturation_scalar(p_c) -> (S, dS/dp_c)``
    (:class:`~mol_paper.laws.cutoff.CutOffLaw` has them).

    Parameters
    ----------
    law : RetentionLaw
        The law.
    storage : float
        The saturated zone's excess liquid at p_c = 0 (fraction of the pore volume)
        [-]; 0: the law's own air entry ends the unsaturated zone whatever its slope.
    rounding : float
        Width w of the rounding of S(u) [-] (:attr:`RegularisedLaw.rounding`).
    """

    law: RetentionLaw
    storage: float = 0.0
    rounding: float = 0.0

    def regularised(self, storage: float, rounding: float) -> GenericPressureInU:
        """This continuation for a saturated zone of ``storage`` [-] and a rounding of
        width ``rounding`` [-]: for a law with L₀ < storage the flat-law zone above."""
        return GenericPressureInU(self.law, float(storage), float(rounding))

    @cached_property
    def _constants(self) -> tuple[float, ...]:
        """pc_min, pc_max, p'(0), p'(1), the saturated zone's a, b, w₂, u_wet, and p_c(1)."""
        law = self.law
        pc_min = law.pc_min
        dp0 = float(law.pressure_derivative(0.0))
        dp1 = float(law.pressure_derivative(1.0))
        length = pc_min / (-dp1)
        if length >= 1.0:
            a, b, w2, u_wet = -dp1, 0.0, 1.0, 1.0 + length
        else:
            w2 = 0.5 * length
            c = -math.expm1(-1.0 / w2)
            a = (pc_min + dp1 * w2 * c) / (1.0 - w2 * c)
            b = -dp1 - a
            u_wet = 2.0
        return pc_min, law.pc_max, dp0, dp1, a, b, w2, u_wet, float(law.pressure(1.0))

    @cached_property
    def flat_zone(self) -> np.ndarray:
        """``[p_r, S(p_r), S_wet, p'(S(p_r)), m₁, ε, w]`` of the flat-law zone [Pa, -, -,
        Pa, Pa, -, -] (:func:`flat_zone_pressure`), or zeros where the law keeps its own
        air entry (L₀ ≥ storage)."""
        out = np.zeros(7)
        storage = self.storage
        if not (storage > 0.0 and self.saturation_length < storage):
            return out
        law = self.law
        pc_min, pc_max = law.pc_min, law.pc_max

        def length(p):   # the law's pressure length p |dS/dp| [-]
            return -p * law.saturation_scalar(p)[1]

        lo, hi = pc_min, 2.0 * pc_min
        while length(hi) < storage:
            lo, hi = hi, 2.0 * hi
            if hi >= pc_max:   # never as steep as the pseudo-storage: keep the air entry
                return out
        for _ in range(200):   # bisection in ln p to round-off
            mid = math.sqrt(lo * hi)
            if not lo < mid < hi:
                break
            lo, hi = (mid, hi) if length(mid) < storage else (lo, mid)
        p_r = hi
        s_r, ds_r = law.saturation_scalar(p_r)
        eps = self.storage_slope(storage)
        s_wet = rounded_saturation_at(self.u_wet, eps, self.rounding)[0]
        # the secant slope at the wet end: the cubic is monotone for
        # p'(S(p_r))/secant = (S_wet − S(p_r))/storage ≈ 1 + 1/n ≤ 3 (Fritsch–Carlson)
        out[:] = p_r, s_r, s_wet, 1.0 / ds_r, -p_r / (s_wet - s_r), eps, self.rounding
        return out

    @property
    def saturation_length(self) -> float:
        """L₀ = pc_min/|p'(1)| [-] (see :attr:`RegularisedLaw.rounding`)."""
        law = self.law
        return law.pc_min / -float(law.pressure_derivative(1.0))

    def storage_slope(self, storage: float) -> float:
        """dS/du in the saturated zone, ε = storage/(u_wet − 1) [-]."""
        return storage / (self.u_wet - 1.0)

    @property
    def u_wet(self) -> float:
        """Generalised saturation at p_c = 0."""
        return self._constants[7]

    def pressure(self, u: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """p_c(u) [Pa] and dp_c/du [Pa], C¹ and strictly decreasing."""
        _, _, dp0, _, a, b, w2, _, _ = self._constants
        u = np.asarray(u, dtype=float)
        z = self.flat_zone
        if z[0] > 0.0:
            s, ds = rounded_saturation(u, z[5], z[6])
            p, dp = self.law.pressure_with_derivative(np.minimum(np.maximum(s, 0.0), z[1]))
            return _flat_continued(s, ds, np.asarray(p, dtype=float),
                                   np.asarray(dp, dtype=float), dp0, z)
        p, dp = self.law.pressure_with_derivative(np.minimum(np.maximum(u, 0.0), 1.0))
        return _continued(u, np.asarray(p, dtype=float), np.asarray(dp, dtype=float),
                          dp0, a, b, w2)

    def kernel_parameters(self) -> np.ndarray:
        """``[p'(0), a, b, w₂, pc_min, pc_max, p_c(1)]`` of :func:`generic_continuation`
        and :func:`generic_saturated_u`, the :attr:`flat_zone`, then the law's own
        ``kernel_parameters()`` (what the compiled residual reads)."""
        pc_min, pc_max, dp0, _, a, b, w2, _, p1 = self._constants
        return np.concatenate([[dp0, a, b, w2, pc_min, pc_max, p1], self.flat_zone,
                               self.law.kernel_parameters()])

    def kirchhoff(self, p_c: ArrayLike) -> np.ndarray:
        """The law's Kirchhoff potential ∫K_p dp [m² Pa]."""
        return self.law.kirchhoff(p_c)

    def kirchhoff_derivative(self, p_c: ArrayLike) -> np.ndarray:
        """dΦ/dp_c = K_p(S(p_c)) [m²]."""
        return self.law.kirchhoff_derivative(p_c)

    def pressure_scalar(self, u: float) -> tuple[float, float]:
        """:meth:`pressure` at one u (floats)."""
        _, _, dp0, _, a, b, w2, _, p1 = self._constants
        z = self.flat_zone
        if z[0] > 0.0:
            s, ds = rounded_saturation_at(float(u), z[5], z[6])
            p, dp = self.law.pressure_scalar(min(max(s, 0.0), z[1]))
            p, dp = flat_pressure(s, ds, p, dp, dp0, z, 0)
            return float(p), float(dp)
        if u > 1.0:
            x = u - 1.0
            e = math.exp(max(-x / w2, -700.0))
            return p1 - a * x - b * w2 * (1.0 - e), -a - b * e
        p, dp = self.law.pressure_scalar(max(u, 0.0))
        return p + dp0 * min(u, 0.0), dp

    def u_at_pressure_scalar(self, p: float) -> tuple[float, float]:
        """Inverse of :meth:`pressure_scalar`: u at p_c and du/dp_c [1/Pa] (floats).

        In the saturated zone with the relaxing slope, Newton on x = u − 1 from 0:
        p_c(x) is convex and decreasing, so the iterates rise monotonically to the root.
        """
        pc_min, pc_max, dp0, _, a, b, w2, _, p1 = self._constants
        if p > pc_max:
            return (p - pc_max) / dp0, 1.0 / dp0
        z = self.flat_zone
        if z[0] > 0.0:
            s, ds = self.law.saturation_scalar(max(float(p), z[0]))
            u, du = flat_u_at_pressure(float(p), s, ds, z, 0)
            return float(u), float(du)
        if p >= pc_min:
            return self.law.saturation_scalar(p)
        u, du = generic_saturated_u(float(p), a, b, w2, p1)
        return float(u), float(du)


# --- the saturated zone of a law flat at saturation ---------------------------------------
# z = GenericPressureInU.flat_zone from z[o] on: p_r, S_r = S(p_r), S_wet, m₀ = p'(S_r), m₁,
# ε, w

@pointwise
def flat_zone_pressure(s, z, o):
    """(p_c [Pa], dp_c/dS [Pa]) at S ≥ S_r in the flat-law zone of
    :class:`GenericPressureInU`: the cubic Hermite interpolant in S from (S_r, p_r) with
    slope m₀ (the law's) to (S_wet, 0) with slope m₁ (the secant), and beyond S_wet
    (a liquid overpressure) the line of slope m₁."""
    p_r, s_r, s_wet, m0, m1 = z[o], z[o + 1], z[o + 2], z[o + 3], z[o + 4]
    if s >= s_wet:
        return m1 * (s - s_wet), m1
    h = s_wet - s_r
    t = (s - s_r) / h
    t2 = t * t
    t3 = t2 * t
    p = (2.0 * t3 - 3.0 * t2 + 1.0) * p_r + (t3 - 2.0 * t2 + t) * h * m0 + (t3 - t2) * h * m1
    dp = ((6.0 * t2 - 6.0 * t) * p_r / h + (3.0 * t2 - 4.0 * t + 1.0) * m0
          + (3.0 * t2 - 2.0 * t) * m1)
    return p, dp


@pointwise
def flat_zone_saturation(p, z, o):
    """(S [-], dS/dp_c [1/Pa]) at p_c < p_r: the inverse of :func:`flat_zone_pressure`
    (safeguarded Newton in S on [S_r, S_wet]; the line beyond S_wet below p_c = 0)."""
    p_r, s_r, s_wet, m1 = z[o], z[o + 1], z[o + 2], z[o + 4]
    if p <= 0.0:
        return s_wet + p / m1, 1.0 / m1
    lo, hi = s_r, s_wet
    s = s_r + (s_wet - s_r) * (1.0 - p / p_r)
    for _ in range(100):
        f, df = flat_zone_pressure(s, z, o)
        r = f - p
        if r > 0.0:   # p_c decreasing in S: the root lies above s
            lo = s
        else:
            hi = s
        s_new = s - r / df
        if not lo <= s_new <= hi:
            s_new = 0.5 * (lo + hi)
        if abs(s_new - s) <= 2e-16:
            s = s_new
            break
        s = s_new
    return s, 1.0 / flat_zone_pressure(s, z, o)[1]


@pointwise
def flat_pressure(s, ds, p, dp, dp0, z, o):
    """p_c(u) [Pa] and dp_c/du [Pa] of a flat law from its rounded saturation S(u),
    dS/du and the law's (p_c, dp_c/dS) at S clipped to [0, S_r] (``z[o]`` on: the zone)."""
    if s >= z[o + 1]:
        pz, dpz = flat_zone_pressure(s, z, o)
        return pz, dpz * ds
    return p + dp0 * min(s, 0.0), dp * ds


@pointwise
def flat_u_at_pressure(p, s, ds, z, o):
    """u [-] and du/dp_c [1/Pa] of a flat law at p_c ≤ pc_max from the law's (S, dS/dp_c)
    at max(p_c, p_r): the saturation S(p_c) (the law's, or the zone's below p_r)
    inverted through the rounding."""
    if p < z[o]:
        s, ds = flat_zone_saturation(p, z, o)
    eps, w = z[o + 5], z[o + 6]
    u = rounded_inverse_at(s, eps, w, s)
    return u, ds / rounded_saturation_at(u, eps, w)[1]


@kernel
def _flat_continued(s, ds, p, dp, dp0, z):
    out, dout = np.empty(s.size), np.empty(s.size)
    o = np.int64(0)   # as the residual passes it: a literal 0 is another signature
    for i in range(s.size):
        out[i], dout[i] = flat_pressure(s[i], ds[i], p[i], dp[i], dp0, z, o)
    return out, dout


@pointwise
def generic_continuation(u, p, dp, dp0, a, b, w2):
    """p_c(u) and dp_c/du of :class:`GenericPressureInU` from the law's (p_c, dp_c/dS)
    at u clipped to [0, 1]: the slope p'(0) below 0, the saturated zone above 1."""
    x = max(u - 1.0, 0.0)
    p = p + dp0 * min(u, 0.0) - a * x
    if b != 0.0:
        e = math.exp(max(x * (-1.0 / w2), -700.0))
        p = p - b * w2 * (1.0 - e)
        return p, (-a - b * e) if u > 1.0 else dp
    return p, -a if u > 1.0 else dp


@kernel
def _continued(u, p, dp, dp0, a, b, w2):
    out, dout = np.empty(u.size), np.empty(u.size)
    for i in range(u.size):
        out[i], dout[i] = generic_continuation(u[i], p[i], dp[i], dp0, a, b, w2)
    return out, dout


@pointwise
def generic_saturated_u(p, a, b, w2, p1):
    """u [-] and du/dp_c [1/Pa] at p_c < pc_min in the saturated zone of
    :class:`GenericPressureInU` (with the relaxing slope, Newton on x = u − 1 from 0:
    p_c(x) is convex and decreasing, so the iterates rise monotonically to the root)."""
    if b == 0.0:
        return 1.0 + (p1 - p) / a, -1.0 / a
    x = 0.0
    for _ in range(100):
        e = math.exp(max(-x / w2, -700.0))
        r = p1 - a * x - b * w2 * (1.0 - e) - p
        x_new = x + r / (a + b * e)
        if abs(x_new - x) <= 1e-15 * max(1.0, x):
            x = x_new
            break
        x = x_new
    e = math.exp(max(-x / w2, -700.0))
    return 1.0 + x, -1.0 / (a + b * e)
