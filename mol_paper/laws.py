"""Brooks–Corey and van Genuchten retention laws (thesis appendices C and D).

Two parameter objects for :attr:`Medium.retention <mol_paper.parameters.Medium>`,
each a frozen dataclass that is checked on construction and builds the layer's
law for a liquid, and the laws themselves:

* :class:`BrooksCorey` (eq. C.3) with the Burdine or Mualem permeability
  (K_r = S_e^{3+2/λ} or S_e^{5/2+2/λ}, eq. D.10 for Mualem), closed-form
  Kirchhoff potential;
* :class:`VanGenuchten` (eq. C.7–C.8, m = 1 − 1/n) with the van Genuchten–Mualem
  permeability (eq. D.10–D.11) in the air-entry form of Vogel et al. (2001) and
  Ippisch et al. (2006), Kirchhoff potential tabulated.

K_sat is that of the linear model of the same medium (eq. D.12), as in the thesis.

Parameters are pore *radii* (Young–Laplace, eq. 2.6, p = 2γcosθ/r), like the
linear model's r_min/r_max, so that one medium works with every liquid: the
bubbling pressure of Brooks–Corey is ``p_b = 2γcosθ/r_b`` and van Genuchten's
``α = r_α/(2γcosθ)`` [1/Pa], i.e. ``α p_c = r_α/r``.

Cut-offs (both laws are positive for every p_c, so a dry state needs one):

* **dry end**: a residual saturation s_c (``cutoff_saturation``, default 1e-6).
  The law used is ``S = (S_e(p_c) − s_c)/(1 − s_c)``, which is exactly 0 at
  ``pc_max = S_e⁻¹(s_c)`` and differs from S_e by < s_c everywhere; its
  permeability is ``K_sat (K_r(S_e) − K_r(s_c))/(1 − K_r(s_c))`` (0 at pc_max,
  K_sat at S = 1). This mirrors the linear law, which also ends with a finite slope
  at its pc_max, and makes the dry initial state representable.
* **wet end**: Brooks–Corey saturates at the bubbling pressure (pc_min = p_b).
  van Genuchten has no air entry: dS/dp_c = 0 at p_c = 0 and, for n < 2, an
  infinite slope of the Mualem conductivity at S = 1. The standard remedy
  (Vogel, van Genuchten & Cislerova 2001; Ippisch, Vogel & Bastian 2006) puts an
  air-entry pressure h_s = 2γcosθ/r_s: ``S_e = S_vg(p_c)/S_vg(h_s)`` for p_c ≥ h_s,
  1 below, and
  ``K_r = S_e^{1/2} [(1 − (1 − (S_c S_e)^{1/m})^m)/(1 − (1 − S_c^{1/m})^m)]²`` with
  ``S_c = S_vg(h_s)``, finite-sloped at S_e = 1. Default r_s = the medium's r_max
  (the largest pore, where the linear law saturates), see
  :meth:`VanGenuchten.law`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property, partial

import numpy as np

from .problem.validation import check_range as _check_range
from .retention import (
    DEFAULT_SMOOTHING,
    DEFAULT_STORAGE,
    LinearRetention,
    RoundedSaturation,
)

__all__ = ["BrooksCorey", "VanGenuchten", "BrooksCoreyLaw", "VanGenuchtenLaw",
           "RegularisedLaw", "DEFAULT_CUTOFF"]

DEFAULT_CUTOFF = 1e-6   #: residual saturation s_c at which the BC/VG laws are cut off [-]


#: ValueError naming the field unless low < value ≤ high (the parameters' own check)
_check = partial(_check_range, low_open=True)


# --- parameter objects ---------------------------------------------------------------------

@dataclass(frozen=True)
class BrooksCorey:
    """Brooks–Corey retention parameters (eq. C.3) of a medium.

    Parameters
    ----------
    bubbling_radius : float
        r_b [m]: the largest pore; the bubbling (air-entry) pressure is
        ``p_b = 2γcosθ/r_b`` [Pa] for the liquid the law is built with.
    lambda_ : float
        Pore-size distribution index λ [-], in (0.05, 50] (the slope −λ of
        log S vs log p_c, eq. C.6).
    permeability : {"mualem", "burdine"}
        Relative permeability: Mualem (eq. D.10, K_r = S_e^{5/2 + 2/λ}) or
        Burdine (K_r = S_e^{3 + 2/λ}).
    cutoff_saturation : float
        Residual saturation s_c at which the law is cut off (see the module notes) [-].
    """

    bubbling_radius: float
    lambda_: float
    permeability: str = "mualem"
    cutoff_saturation: float = DEFAULT_CUTOFF

    def __post_init__(self) -> None:
        _check("BrooksCorey", "bubbling_radius", self.bubbling_radius, 0.0, 1e-2)
        _check("BrooksCorey", "lambda_", self.lambda_, 0.05, 50.0)
        if self.permeability not in ("mualem", "burdine"):
            raise ValueError(f"BrooksCorey.permeability = {self.permeability!r} must be "
                             "'mualem' or 'burdine'")
        _check("BrooksCorey", "cutoff_saturation", self.cutoff_saturation, 0.0, 1e-2)

    @classmethod
    def from_pressure(cls, bubbling_pressure: float, lambda_: float, surface_tension: float,
                      contact_angle_deg: float, **kwargs) -> "BrooksCorey":
        """The parameters of a bubbling pressure p_b [Pa] measured with a liquid of
        surface tension γ [N/m] and contact angle θ [°] (r_b = 2γcosθ/p_b)."""
        c = 2.0 * surface_tension * math.cos(math.radians(contact_angle_deg))
        return cls(abs(c) / bubbling_pressure, lambda_, **kwargs)

    def law(self, medium, liquid) -> "BrooksCoreyLaw":
        """The law of ``medium`` wetted by ``liquid`` (K_sat from eq. D.12)."""
        # C = 2 γ cos θ (eq. 2.6) and K_sat (eq. D.12) as the linear model has them
        lin = LinearRetention.of(medium, liquid)
        c = lin.young_laplace_constant
        return BrooksCoreyLaw(c / self.bubbling_radius, self.lambda_, lin.k_sat,
                              self.permeability, self.cutoff_saturation)


@dataclass(frozen=True)
class VanGenuchten:
    """van Genuchten retention parameters (eq. C.7, m = 1 − 1/n, eq. C.8) of a medium.

    Parameters
    ----------
    alpha_radius : float
        r_α [m]: ``α = r_α/(2γcosθ)`` [1/Pa] for the liquid the law is built with
        (α p_c = r_α/r); 1/α is the pressure of the inflexion region.
    n : float
        Shape exponent n [-], in [1.05, 20] (below 1.05 the cut-off pressure
        overflows the floating-point range).
    air_entry_radius : float or None
        r_s [m] of the air-entry pressure h_s = 2γcosθ/r_s (Vogel/Ippisch, see
        the module notes). None: the medium's r_max.
    cutoff_saturation : float
        Residual saturation s_c at which the law is cut off [-].
    """

    alpha_radius: float
    n: float
    air_entry_radius: float | None = None
    cutoff_saturation: float = DEFAULT_CUTOFF

    def __post_init__(self) -> None:
        _check("VanGenuchten", "alpha_radius", self.alpha_radius, 0.0, 1e-2)
        _check("VanGenuchten", "n", self.n, 1.0, 20.0)
        if self.n < 1.05:
            raise ValueError(f"VanGenuchten.n = {self.n!r} is outside the allowed range "
                             "[1.05, 20] (m = 1 − 1/n must be positive)")
        if self.air_entry_radius is not None:
            _check("VanGenuchten", "air_entry_radius", self.air_entry_radius, 0.0, 1e-2)
        _check("VanGenuchten", "cutoff_saturation", self.cutoff_saturation, 0.0, 1e-2)

    @property
    def m(self) -> float:
        """m = 1 − 1/n (eq. C.8) [-]."""
        return 1.0 - 1.0 / self.n

    @classmethod
    def from_pressure(cls, alpha: float, n: float, surface_tension: float,
                      contact_angle_deg: float, **kwargs) -> "VanGenuchten":
        """The parameters of an α [1/Pa] measured with a liquid of surface tension γ
        [N/m] and contact angle θ [°] (r_α = α 2γcosθ)."""
        c = 2.0 * surface_tension * math.cos(math.radians(contact_angle_deg))
        return cls(alpha * abs(c), n, **kwargs)

    def law(self, medium, liquid) -> "VanGenuchtenLaw":
        """The law of ``medium`` wetted by ``liquid`` (K_sat from eq. D.12; the
        air-entry radius defaults to ``medium.r_max``)."""
        lin = LinearRetention.of(medium, liquid)
        c = lin.young_laplace_constant
        r_s = medium.r_max if self.air_entry_radius is None else self.air_entry_radius
        return VanGenuchtenLaw(self.alpha_radius / c, self.n, c / r_s, lin.k_sat,
                               self.cutoff_saturation)


# --- Brooks–Corey ----------------------------------------------------------------------------

class _CutOffLaw:
    """What Brooks–Corey and van Genuchten share: the cut-off at s_c (module notes).

    Needs ``pc_min``, ``pc_max``, ``cutoff``, ``k_sat``, ``_kr_cut`` = K_r(s_c), and the
    law's ``effective_saturation(p_c)``, ``relative_permeability(S_e)`` and
    ``relative_permeability_derivative(S_e)``.
    """

    def saturation(self, p_c):
        """S(p_c) = (S_e − s_c)/(1 − s_c) [-]: 1 below pc_min, 0 above pc_max."""
        p = np.asarray(p_c, dtype=float)
        s = (self.effective_saturation(p) - self.cutoff) / (1.0 - self.cutoff)
        return np.where(p <= self.pc_min, 1.0, np.where(p >= self.pc_max, 0.0, s))

    def permeability(self, saturation):
        """K_p(S) = K_sat (K_r(S_e) − K_r(s_c))/(1 − K_r(s_c)) [m²], S clipped to [0, 1]."""
        se = self.cutoff + (1.0 - self.cutoff) * np.clip(saturation, 0.0, 1.0)
        return self.k_sat * (self.relative_permeability(se) - self._kr_cut) / (1.0 - self._kr_cut)

    def permeability_derivative(self, saturation):
        """dK_p/dS [m²] (0 outside [0, 1])."""
        s = np.asarray(saturation, dtype=float)
        se = self.cutoff + (1.0 - self.cutoff) * np.clip(s, 0.0, 1.0)
        d = (self.k_sat * (1.0 - self.cutoff) / (1.0 - self._kr_cut)
             * self.relative_permeability_derivative(se))
        return np.where((s < 0.0) | (s > 1.0), 0.0, d)


@dataclass(frozen=True)
class BrooksCoreyLaw(_CutOffLaw):
    """Brooks–Corey law of one medium and liquid, cut off at s_c (module notes).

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
    def effective_saturation(self, p_c):
        """S_e = (p_b/p_c)^λ on [p_b, pc_max] (eq. C.3), 1 below, s_c above [-]."""
        p = np.minimum(np.maximum(np.asarray(p_c, dtype=float), self.pc_min), self.pc_max)
        return (self.pc_min / p) ** self.lambda_

    def saturation_derivative(self, p_c):
        """dS/dp_c [1/Pa]: ``−λ S_e/(p_c (1 − s_c))`` inside, 0 outside."""
        p = np.asarray(p_c, dtype=float)
        pc = np.minimum(np.maximum(p, self.pc_min), self.pc_max)
        d = -self.lambda_ * (self.pc_min / pc) ** self.lambda_ / (pc * (1.0 - self.cutoff))
        return np.where((p < self.pc_min) | (p > self.pc_max), 0.0, d)

    def pressure(self, saturation):
        """p_c(S) = p_b (s_c + (1 − s_c) S)^{−1/λ} [Pa], S clipped to [0, 1]."""
        s = np.clip(saturation, 0.0, 1.0)
        return self.pc_min * (self.cutoff + (1.0 - self.cutoff) * s) ** (-1.0 / self.lambda_)

    def pressure_derivative(self, saturation):
        """dp_c/dS [Pa] (at the clipped S)."""
        s = np.clip(saturation, 0.0, 1.0)
        se = self.cutoff + (1.0 - self.cutoff) * s
        return -(1.0 - self.cutoff) * self.pc_min / self.lambda_ * se ** (-1.0 / self.lambda_ - 1.0)

    def pressure_with_derivative(self, saturation):
        """(p_c, dp_c/dS) at S clipped to [0, 1], sharing the power [Pa, Pa]."""
        se = self.cutoff + (1.0 - self.cutoff) * np.clip(saturation, 0.0, 1.0)
        p = self.pc_min * se ** (-1.0 / self.lambda_)
        return p, (-(1.0 - self.cutoff) / self.lambda_) * p / se

    def relative_permeability(self, effective_saturation):
        """K_r(S_e) = S_e^η [-] (Mualem: eq. D.10 integrated with eq. C.3)."""
        return np.clip(effective_saturation, 0.0, 1.0) ** self.eta

    def relative_permeability_derivative(self, effective_saturation):
        """dK_r/dS_e = η S_e^{η−1} [-]."""
        return self.eta * np.clip(effective_saturation, 0.0, 1.0) ** (self.eta - 1.0)

    def kirchhoff(self, p_c):
        """Φ(p_c) = ∫_{p_b}^{p_c} K_p(S(p)) dp [m² Pa], closed form.

        With a = λη: ``K_sat/(1 − K_rc) [p_b/(a − 1) (1 − (p_b/p)^{a−1}) − K_rc (p − p_b)]``
        on [p_b, pc_max], K_sat (p_c − p_b) below, constant above.
        """
        p = np.asarray(p_c, dtype=float)
        pb, a, krc = self.pc_min, self.lambda_ * self.eta, self._kr_cut
        pc = np.minimum(np.maximum(p, pb), self.pc_max)
        inner = self.k_sat / (1.0 - krc) * (pb / (a - 1.0) * (1.0 - (pb / pc) ** (a - 1.0))
                                            - krc * (pc - pb))
        return inner + self.k_sat * np.minimum(p - pb, 0.0)

    def kirchhoff_derivative(self, p_c):
        """dΦ/dp_c = K_p(S(p_c)) [m²]: K_sat below p_b, 0 above pc_max."""
        p = np.asarray(p_c, dtype=float)
        pb, krc = self.pc_min, self._kr_cut
        pc = np.minimum(np.maximum(p, pb), self.pc_max)
        k = self.k_sat * ((pb / pc) ** (self.lambda_ * self.eta) - krc) / (1.0 - krc)
        return np.where(p < self.pc_max, k, 0.0)

    # scalar twins (Python floats) for the interface solve
    def pressure_scalar(self, s: float):
        """(p_c, dp_c/dS) at one S in [0, 1]."""
        se = self.cutoff + (1.0 - self.cutoff) * min(max(s, 0.0), 1.0)
        p = self.pc_min * se ** (-1.0 / self.lambda_)
        return p, -(1.0 - self.cutoff) * p / (self.lambda_ * se)

    def saturation_scalar(self, p: float):
        """(S, dS/dp_c) at one p_c."""
        if p > self.pc_max:
            return 0.0, 0.0
        if p < self.pc_min:
            return 1.0, 0.0
        se = (self.pc_min / p) ** self.lambda_
        return (se - self.cutoff) / (1.0 - self.cutoff), -self.lambda_ * se / (
            p * (1.0 - self.cutoff))


# --- van Genuchten ---------------------------------------------------------------------------

@dataclass(frozen=True)
class VanGenuchtenLaw(_CutOffLaw):
    """van Genuchten law of one medium and liquid with an air entry h_s (module notes).

    ``S_vg = (1 + (α p_c)^n)^{−m}`` (eq. C.7), m = 1 − 1/n (eq. C.8);
    ``S_e = S_vg/S_c`` with S_c = S_vg(h_s); ``S = (S_e − s_c)/(1 − s_c)`` on
    [h_s, pc_max], 1 below h_s, 0 above ``pc_max`` (S_e(pc_max) = s_c). Mualem
    permeability with the air entry (eq. D.10–D.11, Ippisch et al. 2006)
    ``K_r = S_e^{1/2} (f(S_c S_e)/f(S_c))²``, ``f(x) = 1 − (1 − x^{1/m})^m``. The Kirchhoff
    potential is tabulated (:meth:`kirchhoff`).

    Parameters
    ----------
    alpha : float
        α [1/Pa].
    n : float
        n [-].
    air_entry_pressure : float
        h_s [Pa] (> 0).
    k_sat : float
        Saturated permeability [m²].
    cutoff : float
        s_c [-].
    table_intervals : int
        Intervals of the Kirchhoff table (uniform in ln p_c).
    """

    alpha: float
    n: float
    air_entry_pressure: float
    k_sat: float
    cutoff: float = DEFAULT_CUTOFF
    table_intervals: int = 4000

    @property
    def m(self) -> float:
        return 1.0 - 1.0 / self.n

    @property
    def pc_min(self) -> float:
        """h_s [Pa]: the pores are full below it."""
        return self.air_entry_pressure

    @cached_property
    def s_c(self) -> float:
        """S_c = S_vg(h_s) [-]."""
        return (1.0 + (self.alpha * self.air_entry_pressure) ** self.n) ** (-self.m)

    @cached_property
    def pc_max(self) -> float:
        """The cut-off pressure, S_e(pc_max) = s_c [Pa]."""
        x = self.s_c * self.cutoff
        return (x ** (-1.0 / self.m) - 1.0) ** (1.0 / self.n) / self.alpha

    @cached_property
    def _f_c(self) -> float:
        return self._mualem_f(self.s_c)

    @cached_property
    def _kr_cut(self) -> float:
        return float(self.relative_permeability(self.cutoff))

    def _mualem_f(self, x):
        """f(x) = 1 − (1 − x^{1/m})^m, cancellation-free for small x."""
        return -np.expm1(self.m * np.log1p(-np.asarray(x, dtype=float) ** (1.0 / self.m)))

    def effective_saturation(self, p_c):
        """S_e = S_vg(p_c)/S_c on [h_s, pc_max], 1 below, s_c above [-]."""
        p = np.minimum(np.maximum(np.asarray(p_c, dtype=float), self.pc_min), self.pc_max)
        return (1.0 + (self.alpha * p) ** self.n) ** (-self.m) / self.s_c

    def saturation_derivative(self, p_c):
        """dS/dp_c [1/Pa]: ``−m n α (αp)^{n−1} (1 + (αp)^n)^{−m−1}/(S_c (1 − s_c))`` inside."""
        p = np.asarray(p_c, dtype=float)
        pc = np.minimum(np.maximum(p, self.pc_min), self.pc_max)
        ap = self.alpha * pc
        d = (-self.m * self.n * self.alpha * ap ** (self.n - 1.0)
             * (1.0 + ap ** self.n) ** (-self.m - 1.0) / (self.s_c * (1.0 - self.cutoff)))
        return np.where((p < self.pc_min) | (p > self.pc_max), 0.0, d)

    def pressure(self, saturation):
        """p_c(S) = ((S_c S_e)^{−1/m} − 1)^{1/n}/α [Pa], S_e = s_c + (1 − s_c) S, S clipped."""
        s = np.clip(saturation, 0.0, 1.0)
        x = self.s_c * (self.cutoff + (1.0 - self.cutoff) * s)
        return (x ** (-1.0 / self.m) - 1.0) ** (1.0 / self.n) / self.alpha

    def pressure_derivative(self, saturation):
        """dp_c/dS [Pa] (at the clipped S)."""
        s = np.clip(saturation, 0.0, 1.0)
        x = self.s_c * (self.cutoff + (1.0 - self.cutoff) * s)
        g = x ** (-1.0 / self.m) - 1.0
        return (-(1.0 - self.cutoff) * self.s_c / (self.alpha * self.n * self.m)
                * g ** (1.0 / self.n - 1.0) * x ** (-1.0 / self.m - 1.0))

    def pressure_with_derivative(self, saturation):
        """(p_c, dp_c/dS) at S clipped to [0, 1], sharing the powers [Pa, Pa]:
        dp_c/dS = −(1 − s_c) S_c p_c (g + 1)/(n m g x), x = S_c S_e, g = x^{−1/m} − 1."""
        x = self.s_c * (self.cutoff + (1.0 - self.cutoff) * np.clip(saturation, 0.0, 1.0))
        xm = x ** (-1.0 / self.m)
        g = xm - 1.0
        p = g ** (1.0 / self.n) / self.alpha
        return p, (-(1.0 - self.cutoff) * self.s_c / (self.n * self.m)) * p * xm / (g * x)

    def relative_permeability(self, effective_saturation):
        """K_r(S_e) = S_e^{1/2} (f(S_c S_e)/f(S_c))² [-] (eq. D.10–D.11 with the air entry)."""
        se = np.clip(effective_saturation, 0.0, 1.0)
        return np.sqrt(se) * (self._mualem_f(self.s_c * se) / self._f_c) ** 2

    def relative_permeability_derivative(self, effective_saturation):
        """dK_r/dS_e [-]: ``K_r/(2 S_e) + 2 S_e^{1/2} F (1 − y)^{m−1} y/(S_e f(S_c))``,
        F = f(S_c S_e)/f(S_c), y = (S_c S_e)^{1/m}."""
        se = np.clip(effective_saturation, self.cutoff, 1.0)   # (no underflow below s_c)
        y = (self.s_c * se) ** (1.0 / self.m)
        big_f = self._mualem_f(self.s_c * se) / self._f_c
        df = (1.0 - y) ** (self.m - 1.0) * y / (se * self._f_c)
        return 0.5 / np.sqrt(se) * big_f ** 2 + 2.0 * np.sqrt(se) * big_f * df


    def kirchhoff_derivative(self, p_c):
        """dΦ/dp_c = K_p(S(p_c)) [m²]: K_sat below h_s, 0 above pc_max."""
        p = np.asarray(p_c, dtype=float)
        k = self.k_sat * (self.relative_permeability(self.effective_saturation(p))
                          - self._kr_cut) / (1.0 - self._kr_cut)
        return np.where(p < self.pc_max, k, 0.0)

    @cached_property
    def _table(self):
        """Φ at the nodes of a uniform grid in x = ln p_c on [ln h_s, ln pc_max]
        (8-point Gauss–Legendre per interval of ∫K(e^x) e^x dx) and dΦ/dx = K p there."""
        n = self.table_intervals
        x0, x1 = math.log(self.pc_min), math.log(self.pc_max)
        h = (x1 - x0) / n
        xs = x0 + h * np.arange(n + 1)
        g, wg = np.polynomial.legendre.leggauss(8)
        xq = (xs[:-1, None] + 0.5 * h * (g[None, :] + 1.0)).ravel()
        pq = np.exp(xq)
        f = (self.kirchhoff_derivative(pq) * pq).reshape(n, 8)
        phi = np.concatenate([[0.0], np.cumsum(0.5 * h * (f @ wg))])
        ps = np.exp(xs)
        ps[0], ps[-1] = self.pc_min, self.pc_max
        dphi = self.kirchhoff_derivative(ps) * ps
        dphi[-1] = 0.0
        return x0, h, n, phi, dphi

    def kirchhoff(self, p_c):
        """Φ(p_c) = ∫_{h_s}^{p_c} K_p(S(p)) dp [m² Pa], tabulated.

        Node values by Gauss–Legendre quadrature on a uniform grid in ln p_c
        (``table_intervals`` intervals), interpolated by the cubic Hermite
        spline through them with the exact slopes dΦ/d ln p = K p (C¹, error
        O(h⁴); tested against adaptive quadrature); K_sat (p_c − h_s) below h_s,
        constant above pc_max.
        """
        x0, h, n, phi, dphi = self._table
        p = np.asarray(p_c, dtype=float)
        pc = np.minimum(np.maximum(p, self.pc_min), self.pc_max)
        t = (np.log(pc) - x0) / h
        i = np.minimum(np.maximum(np.floor(t), 0), n - 1).astype(np.intp)
        t = t - i
        t2 = t * t
        t3 = t2 * t
        y = (phi[i] * (2.0 * t3 - 3.0 * t2 + 1.0) + phi[i + 1] * (3.0 * t2 - 2.0 * t3)
             + h * (dphi[i] * (t3 - 2.0 * t2 + t) + dphi[i + 1] * (t3 - t2)))
        return y + self.k_sat * np.minimum(p - self.pc_min, 0.0)

    def pressure_scalar(self, s: float):
        """(p_c, dp_c/dS) at one S in [0, 1]."""
        m, n = self.m, self.n
        x = self.s_c * (self.cutoff + (1.0 - self.cutoff) * min(max(s, 0.0), 1.0))
        g = x ** (-1.0 / m) - 1.0
        p = g ** (1.0 / n) / self.alpha
        dp = (-(1.0 - self.cutoff) * self.s_c / (self.alpha * n * m)
              * g ** (1.0 / n - 1.0) * x ** (-1.0 / m - 1.0))
        return p, dp

    def saturation_scalar(self, p: float):
        """(S, dS/dp_c) at one p_c."""
        if p > self.pc_max:
            return 0.0, 0.0
        if p < self.pc_min:
            return 1.0, 0.0
        ap = self.alpha * p
        base = 1.0 + ap ** self.n
        se = base ** (-self.m) / self.s_c
        ds = (-self.m * self.n * self.alpha * ap ** (self.n - 1.0) * base ** (-self.m - 1.0)
              / (self.s_c * (1.0 - self.cutoff)))
        return (se - self.cutoff) / (1.0 - self.cutoff), ds


# --- any law in the generalised saturation u ---------------------------------------------------

@dataclass(frozen=True)
class RegularisedLaw(RoundedSaturation):
    """A Brooks–Corey or van Genuchten law in the generalised saturation u [-].

    The same construction as :class:`~mol_paper.retention.RegularisedRetention`
    (which keeps the closed forms of the linear law): S = u on [0, 1] with the
    exponential rounding at u = 1 (:func:`~mol_paper.retention.rounded_saturation`),
    p_c(u) the law's inverse on [0, 1], continued linearly with the slope p'(0)
    below 0 and into a saturated zone above 1 that ends at p_c = 0 at ``u_wet``:

    * ``L₀ = pc_min/|p'(1)| ≥ 1``: ``p_c = pc_min + p'(1) (u − 1)``, u_wet = 1 + L₀
      (as the linear law, whose L₀ = 1/k₁ ≥ 1);
    * ``L₀ < 1`` (a law nearly flat at its air entry, e.g. van Genuchten with h_s in
      its flat part, where L₀ can be 1e-4): the slope relaxes exponentially from
      p'(1) to a gentle one, ``p_c = pc_min − a x − b w₂ (1 − e^{−x/w₂})``, x = u − 1,
      w₂ = L₀/2, a + b = |p'(1)|, a fixed by p_c = 0 at u_wet = 2. C^∞, decreasing,
      and the zone keeps length 1 in u, so the rounding (length ≤ smoothing, see
      below) has decayed there and the storage slope stays small.

    The pores store ``1 + ε (u − 1)`` with ``ε = storage/(u_wet − 1)``: the excess at
    p_c = 0 is ``storage`` of the pore volume, as for the linear law.

    The rounding's width in u is ``smoothing · min(1, max(L₀, 0.1))``
    (:attr:`~mol_paper.retention.RoundedSaturation.rounding`): a law with L₀ < 1 is
    rounded over a narrower range of u, so over a small range of pressure around
    pc_min as the linear law, not over the wide one its flat top would give.
    """

    law: object   # BrooksCoreyLaw | VanGenuchtenLaw
    storage: float = DEFAULT_STORAGE
    smoothing: float = DEFAULT_SMOOTHING

    @cached_property
    def _constants(self):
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

    @property
    def saturation_length(self) -> float:
        """L₀ = pc_min/|p'(1)| [-] (see :attr:`~mol_paper.retention.RoundedSaturation.rounding`)."""
        law = self.law
        return law.pc_min / -float(law.pressure_derivative(1.0))

    @cached_property
    def slope(self) -> float:
        """dS/du in the saturated zone, ε = storage/(u_wet − 1) [-]."""
        return self.storage / (self.u_wet - 1.0)

    @property
    def u_wet(self) -> float:
        """Generalised saturation at p_c = 0."""
        return self._constants[7]

    def pressure(self, u):
        """p_c(u) [Pa] and dp_c/du [Pa], C¹ and strictly decreasing."""
        _, _, dp0, _, a, b, w2, _, _ = self._constants
        u = np.asarray(u, dtype=float)
        uc = np.minimum(np.maximum(u, 0.0), 1.0)
        x = np.maximum(u - 1.0, 0.0)
        p, dp = self.law.pressure_with_derivative(uc)
        p = p + dp0 * np.minimum(u, 0.0) - a * x
        if b:
            e = np.exp(np.maximum(x * (-1.0 / w2), -700.0))
            p = p - b * w2 * (1.0 - e)
            return p, np.where(u > 1.0, -a - b * e, dp)
        return p, np.where(u > 1.0, -a, dp)

    def kirchhoff(self, p_c):
        """The law's Kirchhoff potential ∫K_p dp [m² Pa]."""
        return self.law.kirchhoff(p_c)

    def kirchhoff_derivative(self, p_c):
        """dΦ/dp_c = K_p(S(p_c)) [m²]."""
        return self.law.kirchhoff_derivative(p_c)

    def pressure_scalar(self, u: float):
        """:meth:`pressure` at one u (floats)."""
        _, _, dp0, _, a, b, w2, _, p1 = self._constants
        if u > 1.0:
            x = u - 1.0
            e = math.exp(max(-x / w2, -700.0))
            return p1 - a * x - b * w2 * (1.0 - e), -a - b * e
        p, dp = self.law.pressure_scalar(max(u, 0.0))
        return p + dp0 * min(u, 0.0), dp

    def u_at_pressure_scalar(self, p: float):
        """Inverse of :meth:`pressure_scalar`: u at p_c and du/dp_c [1/Pa] (floats).

        In the saturated zone with the relaxing slope, Newton on x = u − 1 from 0:
        p_c(x) is convex and decreasing, so the iterates rise monotonically to the root.
        """
        pc_min, pc_max, dp0, _, a, b, w2, _, p1 = self._constants
        if p > pc_max:
            return (p - pc_max) / dp0, 1.0 / dp0
        if p >= pc_min:
            return self.law.saturation_scalar(p)
        if not b:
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
