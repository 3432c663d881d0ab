"""The Brooks–Corey retention law (thesis eq. C.3) with its permeability.

:class:`BrooksCorey`, the parameters of :attr:`Medium.retention
<mol_paper.parameters.Medium>`, is a frozen dataclass checked on construction that
builds the layer's :class:`BrooksCoreyLaw` for a liquid: the Burdine or Mualem
permeability (K_r = S_e^{3+2/λ} or S_e^{5/2+2/λ}, eq. D.10 for Mualem) and a
closed-form Kirchhoff potential. K_sat is the medium's ``permeability`` if given, else
that of the linear model of the same medium (eq. D.12), as in the thesis.

The parameter is a pore *radius* (Young–Laplace, eq. 2.6, p = 2γcosθ/r), like the
linear model's r_min/r_max, so that one medium works with every liquid: the bubbling
pressure is ``p_b = 2γcosθ/r_b``; or p_b [Pa] given directly, for the liquid simulated.
The law saturates at p_b (pc_min = p_b) and is cut
off at a residual saturation at its dry end (:mod:`~mol_paper.laws.cutoff`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .capillarity import young_laplace_constant
from .cutoff import DEFAULT_CUTOFF, CutOffLaw, check_open
from .hydraulics import saturated_permeability
from .kernels import kernel, pointwise

if TYPE_CHECKING:   # (mol_paper.parameters builds the retention laws of its media)
    from ..problem.parameters import Liquid, Medium

__all__ = ["BrooksCorey", "BrooksCoreyLaw", "bc_pressure_of_s", "bc_saturation_of",
           "bc_kirchhoff_of", "bc_conductivity_of", "bc_conductivity_slope_of"]


@dataclass(frozen=True)
class BrooksCorey:
    """Brooks–Corey retention parameters (eq. C.3) of a medium.

    Parameters
    ----------
    bubbling_radius : float or None
        r_b [m]: the largest pore; the bubbling (air-entry) pressure is
        ``p_b = 2γcosθ/r_b`` [Pa] for the liquid the law is built with.
    lambda_ : float
        Pore-size distribution index λ [-], in (0.05, 50] (the slope −λ of
        log S vs log p_c, eq. C.6).
    permeability : {"mualem", "burdine"}
        Relative permeability: Mualem (eq. D.10, K_r = S_e^{5/2 + 2/λ}) or
        Burdine (K_r = S_e^{3 + 2/λ}).
    cutoff_saturation : float
        Residual saturation s_c at which the law is cut off (:mod:`~mol_paper.laws.cutoff`)
        [-] (numerical; the medium's physical one is ``Medium.residual_saturation``).
    bubbling_pressure : float or None
        p_b [Pa] directly (instead of ``bubbling_radius``), used as given for the
        liquid simulated, in (0, 1e9].
    """

    bubbling_radius: float | None = None
    lambda_: float | None = None
    permeability: str = "mualem"
    cutoff_saturation: float = DEFAULT_CUTOFF
    bubbling_pressure: float | None = None

    def __post_init__(self) -> None:
        if (self.bubbling_radius is None) == (self.bubbling_pressure is None):
            raise ValueError(
                "BrooksCorey: give exactly one of bubbling_radius [m] and bubbling_pressure "
                f"[Pa] (got bubbling_radius = {self.bubbling_radius!r}, bubbling_pressure = "
                f"{self.bubbling_pressure!r})")
        if self.bubbling_radius is not None:
            check_open("BrooksCorey", "bubbling_radius", self.bubbling_radius, 0.0, 1e-2)
        else:
            check_open("BrooksCorey", "bubbling_pressure", self.bubbling_pressure, 0.0, 1e9)
        if self.lambda_ is None:
            raise ValueError("BrooksCorey.lambda_ is missing: give the pore-size "
                             "distribution index λ in (0.05, 50]")
        check_open("BrooksCorey", "lambda_", self.lambda_, 0.05, 50.0)
        if self.permeability not in ("mualem", "burdine"):
            raise ValueError(f"BrooksCorey.permeability = {self.permeability!r} must be "
                             "'mualem' or 'burdine'")
        check_open("BrooksCorey", "cutoff_saturation", self.cutoff_saturation, 0.0, 1e-2)

    @classmethod
    def from_pressure(cls, bubbling_pressure: float, lambda_: float, surface_tension: float,
                      contact_angle_deg: float, **kwargs) -> BrooksCorey:
        """The parameters of a bubbling pressure p_b [Pa] measured with a liquid of
        surface tension γ [N/m] and contact angle θ [°] (r_b = 2γcosθ/p_b)."""
        c = young_laplace_constant(surface_tension, contact_angle_deg)
        return cls(abs(c) / bubbling_pressure, lambda_, **kwargs)

    def law(self, medium: Medium, liquid: Liquid) -> BrooksCoreyLaw:
        """The law of ``medium`` wetted by ``liquid`` (K_sat: ``medium.permeability``,
        else eq. D.12)."""
        if self.bubbling_pressure is not None:
            p_b = float(self.bubbling_pressure)
        else:   # C = 2 γ cos θ (eq. 2.6)
            p_b = young_laplace_constant(liquid.surface_tension,
                                         medium.contact_angle_deg) / self.bubbling_radius
        return BrooksCoreyLaw(p_b, self.lambda_, saturated_permeability(medium),
                              self.permeability, self.cutoff_saturation)


@dataclass(frozen=True)
class BrooksCoreyLaw(CutOffLaw):
    """Brooks–Corey law of one medium and liquid, cut off at s_c (:mod:`~mol_paper.laws.cutoff`).

    ``S_e = (p_b/p_c)^λ`` (eq. C.3), ``S = (S_e − s_c)/(1 − s_c)`` on
    [p_b, pc_max], 1 below p_b, 0 above ``pc_max = p_b s_c^{−1/λ}``;
    ``K_r(S_e) = S_e^η`` with η = 5/2 + 2/λ (Mualem) or 3 + 2/λ (Burdine).

    Parameters
    ----------
    bubbling_pressure : float
        p_b [Pa].
    lambda_ : float
        λ [-].
    k_sat : float
        Saturated permeability [m²].
    kind : {"mualem", "burdine"}
    cutoff : float
        s_c [-].
    """

    bubbling_pressure: float
    lambda_: float
    k_sat: float
    kind: str = "mualem"
    cutoff: float = DEFAULT_CUTOFF

    @property
    def pc_min(self) -> float:
        """p_b [Pa]: the pores are full below it."""
        return self.bubbling_pressure

    @cached_property
    def pc_max(self) -> float:
        """p_b s_c^{−1/λ} [Pa]: the cut-off, the pores are empty above it."""
        return self.bubbling_pressure * self.cutoff ** (-1.0 / self.lambda_)

    @cached_property
    def eta(self) -> float:
        """Exponent η of K_r = S_e^η [-]."""
        return (2.5 if self.kind == "mualem" else 3.0) + 2.0 / self.lambda_

    @cached_property
    def _kr_cut(self) -> float:
        return self.cutoff ** self.eta

    # effective saturation S_e(p) of eq. C.3, p clipped to [p_b, pc_max]
    def effective_saturation(self, p_c: ArrayLike) -> np.ndarray:
        """S_e = (p_b/p_c)^λ on [p_b, pc_max] (eq. C.3), 1 below, s_c above [-]."""
        p = np.minimum(np.maximum(np.asarray(p_c, dtype=float), self.pc_min), self.pc_max)
        return (self.pc_min / p) ** self.lambda_

    def saturation_derivative(self, p_c: ArrayLike) -> np.ndarray:
        """dS/dp_c [1/Pa]: ``−λ S_e/(p_c (1 − s_c))`` inside, 0 outside."""
        p = np.asarray(p_c, dtype=float)
        pc = np.minimum(np.maximum(p, self.pc_min), self.pc_max)
        d = -self.lambda_ * (self.pc_min / pc) ** self.lambda_ / (pc * (1.0 - self.cutoff))
        return np.where((p < self.pc_min) | (p > self.pc_max), 0.0, d)

    def pressure(self, saturation: ArrayLike) -> np.ndarray:
        """p_c(S) = p_b (s_c + (1 − s_c) S)^{−1/λ} [Pa], S clipped to [0, 1]."""
        s = np.clip(saturation, 0.0, 1.0)
        return self.pc_min * (self.cutoff + (1.0 - self.cutoff) * s) ** (-1.0 / self.lambda_)

    def pressure_derivative(self, saturation: ArrayLike) -> np.ndarray:
        """dp_c/dS [Pa] (at the clipped S)."""
        s = np.clip(saturation, 0.0, 1.0)
        se = self.cutoff + (1.0 - self.cutoff) * s
        return -(1.0 - self.cutoff) * self.pc_min / self.lambda_ * se ** (-1.0 / self.lambda_ - 1.0)

    def pressure_with_derivative(self, saturation: ArrayLike
                                 ) -> tuple[np.ndarray, np.ndarray]:
        """(p_c, dp_c/dS) at S clipped to [0, 1], sharing the power [Pa, Pa]
        (:func:`bc_pressure_of_s`)."""
        return _pressure_of_s(saturation, self.kernel_parameters())

    #: the law's code in the compiled residual's dispatch
    kernel_kind = 1

    @cached_property
    def _parameters(self) -> np.ndarray:
        return np.array([self.pc_min, self.lambda_, self.cutoff, self.eta, self.k_sat,
                         self._kr_cut, self.pc_max])

    def kernel_parameters(self) -> np.ndarray:
        """``[p_b, λ, s_c, η, K_sat, K_r(s_c), pc_max]``: the constants of the pointwise
        functions (what the compiled residual reads)."""
        return self._parameters

    def relative_permeability(self, effective_saturation: ArrayLike) -> np.ndarray:
        """K_r(S_e) = S_e^η [-] (Mualem: eq. D.10 integrated with eq. C.3)."""
        return np.clip(effective_saturation, 0.0, 1.0) ** self.eta

    def relative_permeability_derivative(self, effective_saturation: ArrayLike) -> np.ndarray:
        """dK_r/dS_e = η S_e^{η−1} [-]."""
        return self.eta * np.clip(effective_saturation, 0.0, 1.0) ** (self.eta - 1.0)

    def kirchhoff(self, p_c: ArrayLike) -> np.ndarray:
        """Φ(p_c) = ∫_{p_b}^{p_c} K_p(S(p)) dp [m² Pa], closed form (:func:`bc_kirchhoff_of`)."""
        return _kirchhoff_of(p_c, self._parameters)

    def kirchhoff_derivative(self, p_c: ArrayLike) -> np.ndarray:
        """dΦ/dp_c = K_p(S(p_c)) [m²]: K_sat below p_b, 0 above pc_max
        (:func:`bc_conductivity_of`)."""
        return _conductivity_of(p_c, self._parameters)

    # scalar twins (Python floats) for the interface solve
    def pressure_scalar(self, s: float) -> tuple[float, float]:
        """(p_c, dp_c/dS) at one S in [0, 1]."""
        se = self.cutoff + (1.0 - self.cutoff) * min(max(s, 0.0), 1.0)
        p = self.pc_min * se ** (-1.0 / self.lambda_)
        return p, -(1.0 - self.cutoff) * p / (self.lambda_ * se)

    def saturation_scalar(self, p: float) -> tuple[float, float]:
        """(S, dS/dp_c) at one p_c (:func:`bc_saturation_of`)."""
        s, ds = bc_saturation_of(float(p), self._parameters, 0)
        return float(s), float(ds)


# --- the pointwise functions (compiled with numba); q = BrooksCoreyLaw.kernel_parameters():
# p_b, λ, s_c, η, K_sat, K_r(s_c), pc_max

@pointwise
def bc_pressure_of_s(s, q, o):
    """(p_c [Pa], dp_c/dS [Pa]) at S clipped to [0, 1]: ``p_b (s_c + (1 − s_c) S)^{−1/λ}``."""
    pb, lam, cut = q[o], q[o + 1], q[o + 2]
    se = cut + (1.0 - cut) * min(max(s, 0.0), 1.0)
    p = pb * se ** (-1.0 / lam)
    return p, (-(1.0 - cut) / lam) * p / se


@pointwise
def bc_saturation_of(p, q, o):
    """(S [-], dS/dp_c [1/Pa]) at one p_c (1 below p_b, 0 above pc_max)."""
    pb, lam, cut, pc_max = q[o], q[o + 1], q[o + 2], q[o + 6]
    if p > pc_max:
        return 0.0, 0.0
    if p < pb:
        return 1.0, 0.0
    se = (pb / p) ** lam
    return (se - cut) / (1.0 - cut), -lam * se / (p * (1.0 - cut))


@pointwise
def bc_kirchhoff_of(p, q, o):
    """Φ(p_c) [m² Pa]: with a = λη, ``K_sat/(1 − K_rc) [p_b/(a − 1) (1 − (p_b/p)^{a−1})
    − K_rc (p − p_b)]`` on [p_b, pc_max], K_sat (p_c − p_b) below, constant above."""
    pb, a, k_sat, krc, pc_max = q[o], q[o + 1] * q[o + 3], q[o + 4], q[o + 5], q[o + 6]
    pc = min(max(p, pb), pc_max)
    inner = k_sat / (1.0 - krc) * (pb / (a - 1.0) * (1.0 - (pb / pc) ** (a - 1.0))
                                   - krc * (pc - pb))
    return inner + k_sat * min(p - pb, 0.0)


@pointwise
def bc_conductivity_of(p, q, o):
    """dΦ/dp_c = K_sat ((p_b/p)^{λη} − K_rc)/(1 − K_rc) [m²], 0 above pc_max."""
    pb, k_sat, krc, pc_max = q[o], q[o + 4], q[o + 5], q[o + 6]
    pc = min(max(p, pb), pc_max)
    k = k_sat * ((pb / pc) ** (q[o + 1] * q[o + 3]) - krc) / (1.0 - krc)
    return k if p < pc_max else 0.0


@pointwise
def bc_conductivity_slope_of(p, q, o):
    """dK_p/dp_c = −λη K_sat (p_b/p)^{λη}/(p (1 − K_rc)) [m²/Pa] on [p_b, pc_max], 0
    outside."""
    pb, k_sat, krc, pc_max = q[o], q[o + 4], q[o + 5], q[o + 6]
    if p < pb or p > pc_max:
        return 0.0
    a = q[o + 1] * q[o + 3]
    return -a * k_sat * (pb / p) ** a / (p * (1.0 - krc))


@kernel
def _pressure_of_s(s, q):
    p, dp = np.empty(s.size), np.empty(s.size)
    o = np.int64(0)   # as the residual passes it: a literal 0 is another signature
    for i in range(s.size):
        p[i], dp[i] = bc_pressure_of_s(s[i], q, o)
    return p, dp


@kernel
def _kirchhoff_of(p, q):
    out = np.empty(p.size)
    o = np.int64(0)   # as the residual passes it: a literal 0 is another signature
    for i in range(p.size):
        out[i] = bc_kirchhoff_of(p[i], q, o)
    return out


@kernel
def _conductivity_of(p, q):
    out = np.empty(p.size)
    o = np.int64(0)   # as the residual passes it: a literal 0 is another signature
    for i in range(p.size):
        out[i] = bc_conductivity_of(p[i], q, o)
    return out
