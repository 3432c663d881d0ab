"""A medium's hydraulics for a liquid: its saturated permeability, its residual
saturation, and the one function that builds its law (:func:`medium_law`).

* **Saturated permeability** K_sat = K_p(S_p = 1) [m²]: ``Medium.permeability`` if
  given (a permeameter's intrinsic k), else the tube bundle's eq. D.12 from r_min,
  r_max, φ_p and c_perm (the thesis). Every law takes it from
  :func:`saturated_permeability`.
* **Residual saturation** S_r [-] (``Medium.residual_saturation``): liquid below it
  does not move. The law of the medium (linear, Brooks–Corey, van Genuchten) is read
  as a law in the effective saturation ``S_e = (S_p − S_r)/(1 − S_r)``: retention
  ``S_p(p_c) = S_r + (1 − S_r) S_e(p_c)`` and permeability ``K_p = K_sat K_r(S_e)``
  (:class:`ResidualSaturationLaw`). Below S_r, K_p = 0 and p_c continues linearly in
  S_p beyond the law's dry end p_e(0), to 2 p_e(0) at S_p = 0, so that a medium drier
  than S_r (e.g. a dry start) is a state like any other: liquid entering it first fills
  the immobile part, held by capillarity. The flux does not see the shape of that
  continuation (Φ = ∫K_p dp is constant beyond the law's dry end, and K_p p_c' → 0 at
  S_r from above, so Φ(p_c(u)) stays C¹ through S_r although p_c(u) kinks there); a
  continuation with the law's own slope at its dry end (~10⁶ p_e(0) per unit S_p for
  the cut-off laws) would put p_c(0) at ~10⁵ p_e(0), and with it the scale of every
  pressure bound. S_r = 0 is the law itself (no wrapper).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .base import RetentionLaw
from .kernels import kernel, pointwise
from .linear import LinearRetention, linear_permeability
from .regularisation import GenericPressureInU

if TYPE_CHECKING:   # (mol_paper.problem builds on this package)
    from ..problem.parameters import Liquid, Medium

__all__ = ["saturated_permeability", "medium_law", "ResidualSaturationLaw",
           "residual_effective_of", "residual_pressure_of_s", "residual_saturation_of"]


def saturated_permeability(medium: Medium) -> float:
    """K_sat [m²]: ``medium.permeability``, else eq. D.12 (the tube bundle)."""
    if medium.permeability is not None:
        return float(medium.permeability)
    return float(linear_permeability(1.0, medium.r_min, medium.r_max, medium.porosity,
                                     medium.c_perm))


def medium_law(medium: Medium, liquid: Liquid) -> RetentionLaw:
    """The retention and permeability law in p_c of ``medium`` wetted by ``liquid``:
    the linear law (``retention`` None) or ``medium.retention``'s, with the medium's
    K_sat, read in the effective saturation when ``residual_saturation`` > 0."""
    if medium.retention is None:
        law = LinearRetention.of(medium, liquid)
    else:
        law = medium.retention.law(medium, liquid)
    if medium.residual_saturation > 0.0:
        return ResidualSaturationLaw(law, float(medium.residual_saturation))
    return law


@dataclass(frozen=True)
class ResidualSaturationLaw:
    """A law ``inner`` in the effective saturation S_e, for a medium with residual
    saturation S_r (module notes). Implements
    :class:`~mol_paper.laws.base.RetentionLaw` in the pore saturation S_p.

    On [S_r, 1]: ``S_p = S_r + (1 − S_r) S_e(p_c)``, ``p_c(S_p) = p_e(S_e)``,
    ``K_p = K_e(S_e)`` (``inner``'s). On [0, S_r): ``p_c = p_e(0) (2 − S_p/S_r)``,
    ``K_p = 0``. ``pc_max`` = p_c(0) = 2 p_e(0).

    Parameters
    ----------
    inner : RetentionLaw
        The medium's law in S_e (linear, Brooks–Corey, van Genuchten).
    residual : float
        S_r [-], in (0, 1).
    """

    inner: RetentionLaw
    residual: float

    @property
    def pc_min(self) -> float:
        """The inner law's pc_min [Pa]: the pores are full below it."""
        return self.inner.pc_min

    @property
    def k_sat(self) -> float:
        """K_sat [m²] (the inner law's)."""
        return self.inner.k_sat

    @cached_property
    def _dry(self) -> tuple[float, float]:
        """(p_e(0) [Pa], dp_c/dS_p below S_r [Pa])."""
        p0 = float(self.inner.pressure(0.0))
        return p0, -p0 / self.residual

    @cached_property
    def pc_max(self) -> float:
        """p_c at S_p = 0, 2 p_e(0) [Pa]: above it the pores are empty."""
        return 2.0 * self._dry[0]

    def _effective(self, saturation: ArrayLike) -> np.ndarray:
        s = np.clip(np.asarray(saturation, dtype=float), 0.0, 1.0)
        return (s - self.residual) / (1.0 - self.residual)

    #: the law's code in the compiled residual's dispatch
    kernel_kind = 3

    @cached_property
    def _parameters(self) -> np.ndarray:
        p0, slope = self._dry
        return np.concatenate([[self.residual, p0, slope, self.pc_max,
                                float(self.inner.kernel_kind)],
                               self.inner.kernel_parameters()])

    def kernel_parameters(self) -> np.ndarray:
        """``[S_r, p_e(0), dp_c/dS_p below S_r, pc_max, the inner law's kind code]``, then
        the inner law's ``kernel_parameters()`` (what the compiled residual reads; the
        wrapper's pointwise functions read the first four)."""
        return self._parameters

    def saturation(self, p_c: ArrayLike) -> np.ndarray:
        """S_p(p_c) [-]: 1 below pc_min, S_r at the inner law's dry end, 0 above pc_max."""
        p = np.asarray(p_c, dtype=float)
        return _saturation_of(p, self.inner.saturation(p),
                              self.inner.saturation_derivative(p), self._parameters)[0]

    def saturation_derivative(self, p_c: ArrayLike) -> np.ndarray:
        """dS_p/dp_c [1/Pa] (0 outside [pc_min, pc_max])."""
        p = np.asarray(p_c, dtype=float)
        return _saturation_of(p, self.inner.saturation(p),
                              self.inner.saturation_derivative(p), self._parameters)[1]

    def pressure(self, saturation: ArrayLike) -> np.ndarray:
        """p_c(S_p) [Pa], S_p clipped to [0, 1]."""
        return self.pressure_with_derivative(saturation)[0]

    def pressure_derivative(self, saturation: ArrayLike) -> np.ndarray:
        """dp_c/dS_p [Pa] (< 0)."""
        return self.pressure_with_derivative(saturation)[1]

    def pressure_with_derivative(self, saturation: ArrayLike
                                 ) -> tuple[np.ndarray, np.ndarray]:
        """(p_c, dp_c/dS_p) at S_p clipped to [0, 1] [Pa, Pa]
        (:func:`residual_pressure_of_s` on the inner law's at S_e)."""
        s = np.asarray(saturation, dtype=float)
        se = _effective_of(s, self._parameters)
        p_e, dp_e = self.inner.pressure_with_derivative(se)
        return _pressure_of_s(s, np.asarray(p_e, dtype=float),
                              np.asarray(dp_e, dtype=float), self._parameters)

    def permeability(self, saturation: ArrayLike) -> np.ndarray:
        """K_p(S_p) = K_e(S_e) [m²]: 0 below S_r, K_sat when full."""
        return self.inner.permeability(np.maximum(self._effective(saturation), 0.0))

    def permeability_derivative(self, saturation: ArrayLike) -> np.ndarray:
        """dK_p/dS_p [m²] (0 below S_r and above 1)."""
        s = np.asarray(saturation, dtype=float)
        se = self._effective(s)
        d = self.inner.permeability_derivative(np.maximum(se, 0.0)) / (1.0 - self.residual)
        return np.where((s < self.residual) | (s > 1.0), 0.0, d)

    def kirchhoff(self, p_c: ArrayLike) -> np.ndarray:
        """Φ(p_c) [m² Pa]: the inner law's (K_p = 0 beyond its dry end)."""
        return self.inner.kirchhoff(p_c)

    def kirchhoff_derivative(self, p_c: ArrayLike) -> np.ndarray:
        """dΦ/dp_c = K_p [m²] (the inner law's)."""
        return self.inner.kirchhoff_derivative(p_c)

    # float twins (the pointwise functions at one point)
    def pressure_scalar(self, s: float) -> tuple[float, float]:
        """(p_c, dp_c/dS_p) at one S_p."""
        q = self._parameters
        p_e, dp_e = self.inner.pressure_scalar(residual_effective_of(float(s), q, 0))
        p, dp = residual_pressure_of_s(float(s), p_e, dp_e, q, 0)
        return float(p), float(dp)

    def saturation_scalar(self, p: float) -> tuple[float, float]:
        """(S_p, dS_p/dp_c) at one p_c."""
        s_e, ds_e = self.inner.saturation_scalar(float(p))
        s, ds = residual_saturation_of(float(p), s_e, ds_e, self._parameters, 0)
        return float(s), float(ds)

    def pressure_in_u(self) -> GenericPressureInU:
        """p_c(u) in the generalised saturation (:class:`GenericPressureInU`)."""
        return GenericPressureInU(self)


# --- the pointwise functions of the wrapper (compiled with numba), from the inner law's
# values; q = ResidualSaturationLaw.kernel_parameters(): S_r, p_e(0), dp_c/dS_p below S_r,
# pc_max (then the inner law's kind and parameters, read by the compiled dispatch)

@pointwise
def residual_effective_of(s, q, o):
    """S_e [-] at which the inner law is evaluated: ``(S_p − S_r)/(1 − S_r)`` at S_p
    clipped to [0, 1], at least 0."""
    sr = q[o]
    return max((min(max(s, 0.0), 1.0) - sr) / (1.0 - sr), 0.0)


@pointwise
def residual_pressure_of_s(s, p_e, dp_e, q, o):
    """(p_c [Pa], dp_c/dS_p [Pa]) at S_p clipped to [0, 1] from the inner law's
    (p_e, dp_e/dS_e) at :func:`residual_effective_of` (S_p): the inner law on [S_r, 1],
    the linear continuation ``p_e(0) + slope (S_p − S_r)`` below S_r."""
    sr, p0, slope = q[o], q[o + 1], q[o + 2]
    sc = min(max(s, 0.0), 1.0)
    if sc < sr:
        return p0 + slope * (sc - sr), slope
    return p_e, dp_e / (1.0 - sr)


@pointwise
def residual_saturation_of(p, s_e, ds_e, q, o):
    """(S_p [-], dS_p/dp_c [1/Pa]) at one p_c from the inner law's (S_e, dS_e/dp_c) there:
    ``S_r + (1 − S_r) S_e`` up to the inner law's dry end p_e(0), the linear continuation
    down to 0 at pc_max beyond it."""
    sr, p0, slope, pc_max = q[o], q[o + 1], q[o + 2], q[o + 3]
    if p <= p0:
        return sr + (1.0 - sr) * s_e, (1.0 - sr) * ds_e
    return max(sr + (p - p0) / slope, 0.0), (1.0 / slope if p <= pc_max else 0.0)


@kernel
def _effective_of(s, q):
    out = np.empty(s.size)
    o = np.int64(0)   # as the residual passes it: a literal 0 is another signature
    for i in range(s.size):
        out[i] = residual_effective_of(s[i], q, o)
    return out


@kernel
def _pressure_of_s(s, p_e, dp_e, q):
    p, dp = np.empty(s.size), np.empty(s.size)
    o = np.int64(0)   # as the residual passes it: a literal 0 is another signature
    for i in range(s.size):
        p[i], dp[i] = residual_pressure_of_s(s[i], p_e[i], dp_e[i], q, o)
    return p, dp


@kernel
def _saturation_of(p, s_e, ds_e, q):
    s, ds = np.empty(p.size), np.empty(p.size)
    o = np.int64(0)   # as the residual passes it: a literal 0 is another signature
    for i in range(p.size):
        s[i], ds[i] = residual_saturation_of(p[i], s_e[i], ds_e[i], q, o)
    return s, ds
