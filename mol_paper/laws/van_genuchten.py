"""The van Genuchten retention law (thesis eq. C.7–C.8) with its permeability.

:class:`VanGenuchten`, the parameters of :attr:`Medium.retention
<mol_paper.parameters.Medium>`, is a frozen dataclass checked on construction that
builds the layer's :class:`VanGenuchtenLaw` for a liquid (m = 1 − 1/n), with the van
Genuchten–Mualem permeability (eq. D.10–D.11, pore connectivity l) in the air-entry
form of Vogel et al. (2001) and Ippisch et al. (2006), and a tabulated Kirchhoff
potential. K_sat is the medium's ``permeability`` if given, else that of the linear
model of the same medium (eq. D.12), as in the thesis.

The parameters are pore *radii* (Young–Laplace, eq. 2.6, p = 2γcosθ/r), like the linear
model's r_min/r_max, so that one medium works with every liquid:
``α = r_α/(2γcosθ)`` [1/Pa], i.e. ``α p_c = r_α/r``; or α [1/Pa] and h_s [Pa] given
directly, for the liquid simulated.

Cut-offs: at the dry end a residual saturation (:mod:`~mol_paper.laws.cutoff`). At the
wet end van Genuchten has no air entry: dS/dp_c = 0 at p_c = 0 and, for n < 2, an
infinite slope of the Mualem conductivity at S = 1. The standard remedy (Vogel, van
Genuchten & Cislerova 2001; Ippisch, Vogel & Bastian 2006) puts an air-entry pressure
h_s = 2γcosθ/r_s: ``S_e = S_vg(p_c)/S_vg(h_s)`` for p_c ≥ h_s, 1 below, and
``K_r = S_e^l [(1 − (1 − (S_c S_e)^{1/m})^m)/(1 − (1 − S_c^{1/m})^m)]²`` with
``S_c = S_vg(h_s)``, finite-sloped at S_e = 1. Default r_s = the medium's r_max (the
largest pore, where the linear law saturates), see :meth:`VanGenuchten.air_entry`.
As h_s → 0 the law tends to pure van Genuchten–Mualem, where (1 − S_e ≈ m (α p_c)^n,
dK_r/dS_e ~ (α p_c)^{−1}) the permeability's slope in pressure near saturation,
dK/dp_c ~ (α p_c)^{n−2}, is finite for n ≥ 2 and unbounded for n < 2, the case in which
the solution depends on h_s (Ippisch et al. 2006); measured uptakes for decreasing h_s
are in docs/decisions.md. A small h_s ((α h_s)^n ≲ 1e-3) makes the law flatter at
saturation than the transport's saturated-zone pseudo-storage; the transport then
begins its saturated zone inside the law (the flat-law zone of
:class:`~mol_paper.laws.regularisation.GenericPressureInU`, docs/decisions.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..problem.validation import check_range as _check_range
from .capillarity import young_laplace_constant
from .cutoff import DEFAULT_CUTOFF, CutOffLaw, check_open
from .hydraulics import saturated_permeability
from .kernels import kernel, pointwise

if TYPE_CHECKING:   # (mol_paper.parameters builds the retention laws of its media)
    from ..problem.parameters import Liquid, Medium

__all__ = ["VanGenuchten", "VanGenuchtenLaw", "NO_AIR_ENTRY", "vg_pressure_of_s",
           "vg_saturation_of", "vg_conductivity_of", "vg_conductivity_slope_of",
           "vg_kirchhoff_of"]

#: (α h_s)^n of "no air entry" (n ≥ 2): S_e within 1e-12 of pure van Genuchten [-]
NO_AIR_ENTRY = 1e-12


@dataclass(frozen=True)
class VanGenuchten:
    """van Genuchten retention parameters (eq. C.7, m = 1 − 1/n, eq. C.8) of a medium.

    α is given either as a pore radius (``alpha_radius``, scaled with the liquid by
    Young–Laplace) or directly in 1/Pa (``alpha``, used as given for whichever liquid
    the law is built with: the law of the liquid simulated, as a retention curve
    fitted in pressure units is). The air entry likewise as a radius or a pressure.

    Parameters
    ----------
    alpha_radius : float or None
        r_α [m]: ``α = r_α/(2γcosθ)`` [1/Pa] for the liquid the law is built with
        (α p_c = r_α/r); 1/α is the pressure of the inflexion region.
    n : float
        Shape exponent n [-], in [1.05, 20] (below 1.05 the cut-off pressure
        overflows the floating-point range).
    air_entry_radius : float or None
        r_s [m] of the air-entry pressure h_s = 2γcosθ/r_s (Vogel/Ippisch, see
        the module notes).
    cutoff_saturation : float
        Residual saturation s_c at which the law is cut off [-] (numerical; the
        medium's physical residual saturation is ``Medium.residual_saturation``).
    alpha : float or None
        α [1/Pa] directly (instead of ``alpha_radius``), in (0, 1].
    air_entry_pressure : float or None
        h_s [Pa] directly (instead of ``air_entry_radius``), ≥ 0 and as small as
        wanted. 0 means no air entry, which needs n ≥ 2 (see :meth:`air_entry`).
    l : float
        Mualem's pore-connectivity exponent [-] (K_r = S_e^l (…)², eq. D.10), in
        (−2, 10]; 0.5 is Mualem's value.

    Notes
    -----
    Without an air entry given, h_s is the medium's r_max (as a radius), or, for a
    medium without tube-bundle radii, none (n ≥ 2 only).
    """

    alpha_radius: float | None = None
    n: float | None = None
    air_entry_radius: float | None = None
    cutoff_saturation: float = DEFAULT_CUTOFF
    alpha: float | None = None
    air_entry_pressure: float | None = None
    l: float = 0.5

    def __post_init__(self) -> None:
        o = "VanGenuchten"
        if (self.alpha_radius is None) == (self.alpha is None):
            raise ValueError(f"{o}: give exactly one of alpha_radius [m] and alpha [1/Pa] "
                             f"(got alpha_radius = {self.alpha_radius!r}, alpha = "
                             f"{self.alpha!r})")
        if self.alpha_radius is not None:
            check_open(o, "alpha_radius", self.alpha_radius, 0.0, 1e-2)
        else:
            check_open(o, "alpha", self.alpha, 0.0, 1.0)
        if self.n is None:
            raise ValueError(f"{o}.n is missing: give the shape exponent n in [1.05, 20]")
        # (closed at 1.05: below it the cut-off pressure is beyond any physical value)
        _check_range(o, "n", self.n, 1.05, 20.0)
        if self.air_entry_radius is not None and self.air_entry_pressure is not None:
            raise ValueError(f"{o}: give at most one of air_entry_radius [m] and "
                             "air_entry_pressure [Pa]")
        if self.air_entry_radius is not None:
            check_open(o, "air_entry_radius", self.air_entry_radius, 0.0, 1e-2)
        if self.air_entry_pressure is not None:
            _check_range(o, "air_entry_pressure", self.air_entry_pressure, 0.0, 1e9)
            if self.air_entry_pressure == 0.0 and self.n < 2.0:
                raise ValueError(
                    f"{o}.air_entry_pressure = 0 (no air entry) needs n ≥ 2, got n = "
                    f"{self.n!r}: below 2 the Mualem permeability has an infinite slope at "
                    "saturation; give a positive air_entry_pressure (as small as wanted)")
        check_open(o, "cutoff_saturation", self.cutoff_saturation, 0.0, 1e-2)
        check_open(o, "l", self.l, -2.0, 10.0)

    @property
    def m(self) -> float:
        """m = 1 − 1/n (eq. C.8) [-]."""
        return 1.0 - 1.0 / self.n

    @classmethod
    def from_pressure(cls, alpha: float, n: float, surface_tension: float,
                      contact_angle_deg: float, **kwargs) -> VanGenuchten:
        """The parameters of an α [1/Pa] measured with a liquid of surface tension γ
        [N/m] and contact angle θ [°] (r_α = α 2γcosθ), to be used with any liquid."""
        c = young_laplace_constant(surface_tension, contact_angle_deg)
        return cls(alpha * abs(c), n, **kwargs)

    def alpha_for(self, young_laplace: float) -> float:
        """α [1/Pa] for a liquid whose 2γcosθ is ``young_laplace`` [N/m]."""
        return self.alpha if self.alpha is not None else self.alpha_radius / young_laplace

    def air_entry(self, medium: Medium, young_laplace: float) -> float:
        """h_s [Pa] in ``medium`` for a liquid whose 2γcosθ is ``young_laplace`` [N/m].

        ``air_entry_pressure`` or ``2γcosθ/air_entry_radius`` if given; else
        ``2γcosθ/r_max`` of a medium with tube-bundle radii. No air entry
        (``air_entry_pressure = 0``, or a medium without radii) is taken as
        (α h_s)^n = :data:`NO_AIR_ENTRY` = 1e-12: S_e differs from pure van
        Genuchten's by < 1e-12 and, for n ≥ 2, K_r by < 2·1e-12^m ≤ 2e-6 (relative).
        A smaller h_s is raised to that floor: below it S_vg(h_s) rounds to 1 in
        floating point. The transport does not work with the law's slope at such an
        air entry (~1e10 Pa per unit S): a law flatter at saturation than the
        saturated zone's pseudo-storage has that zone begin inside the law, where its
        pressure length reaches the storage
        (:class:`~mol_paper.laws.regularisation.GenericPressureInU`).
        """
        floor = NO_AIR_ENTRY ** (1.0 / self.n) / self.alpha_for(young_laplace)
        if self.air_entry_pressure is not None and self.air_entry_pressure > 0.0:
            return max(float(self.air_entry_pressure), floor)
        if self.air_entry_radius is not None:
            return max(young_laplace / self.air_entry_radius, floor)
        if self.air_entry_pressure is None and medium.r_max is not None:
            return young_laplace / medium.r_max
        if self.n < 2.0:
            raise ValueError(
                f"VanGenuchten with n = {self.n!r} < 2 needs an air entry in a medium without "
                "tube-bundle radii: give air_entry_pressure [Pa] or air_entry_radius [m]")
        return floor

    def law(self, medium: Medium, liquid: Liquid) -> VanGenuchtenLaw:
        """The law of ``medium`` wetted by ``liquid`` (K_sat: ``medium.permeability``,
        else eq. D.12; the air entry: :meth:`air_entry`)."""
        c = young_laplace_constant(liquid.surface_tension, medium.contact_angle_deg)
        return VanGenuchtenLaw(self.alpha_for(c), self.n, self.air_entry(medium, c),
                               saturated_permeability(medium), self.cutoff_saturation,
                               l=self.l)


@dataclass(frozen=True)
class VanGenuchtenLaw(CutOffLaw):
    """van Genuchten law of one medium and liquid with an air entry h_s (module notes).

    ``S_vg = (1 + (α p_c)^n)^{−m}`` (eq. C.7), m = 1 − 1/n (eq. C.8);
    ``S_e = S_vg/S_c`` with S_c = S_vg(h_s); ``S = (S_e − s_c)/(1 − s_c)`` on
    [h_s, pc_max], 1 below h_s, 0 above ``pc_max`` (S_e(pc_max) = s_c). Mualem
    permeability with the air entry (eq. D.10–D.11, Ippisch et al. 2006)
    ``K_r = S_e^l (f(S_c S_e)/f(S_c))²``, ``f(x) = 1 − (1 − x^{1/m})^m``. The Kirchhoff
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
    l : float
        Mualem's pore-connectivity exponent [-]: ``K_r = S_e^l (f(S_c S_e)/f(S_c))²``.
    """

    alpha: float
    n: float
    air_entry_pressure: float
    k_sat: float
    cutoff: float = DEFAULT_CUTOFF
    table_intervals: int = 4000
    l: float = 0.5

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

    def _mualem_f(self, x: ArrayLike) -> np.ndarray:
        """f(x) = 1 − (1 − x^{1/m})^m, cancellation-free for small x."""
        return -np.expm1(self.m * np.log1p(-np.asarray(x, dtype=float) ** (1.0 / self.m)))

    def effective_saturation(self, p_c: ArrayLike) -> np.ndarray:
        """S_e = S_vg(p_c)/S_c on [h_s, pc_max], 1 below, s_c above [-]."""
        p = np.minimum(np.maximum(np.asarray(p_c, dtype=float), self.pc_min), self.pc_max)
        return (1.0 + (self.alpha * p) ** self.n) ** (-self.m) / self.s_c

    def saturation_derivative(self, p_c: ArrayLike) -> np.ndarray:
        """dS/dp_c [1/Pa]: ``−m n α (αp)^{n−1} (1 + (αp)^n)^{−m−1}/(S_c (1 − s_c))`` inside."""
        p = np.asarray(p_c, dtype=float)
        pc = np.minimum(np.maximum(p, self.pc_min), self.pc_max)
        ap = self.alpha * pc
        d = (-self.m * self.n * self.alpha * ap ** (self.n - 1.0)
             * (1.0 + ap ** self.n) ** (-self.m - 1.0) / (self.s_c * (1.0 - self.cutoff)))
        return np.where((p < self.pc_min) | (p > self.pc_max), 0.0, d)

    def pressure(self, saturation: ArrayLike) -> np.ndarray:
        """p_c(S) = ((S_c S_e)^{−1/m} − 1)^{1/n}/α [Pa], S_e = s_c + (1 − s_c) S, S clipped."""
        s = np.clip(saturation, 0.0, 1.0)
        x = self.s_c * (self.cutoff + (1.0 - self.cutoff) * s)
        return (x ** (-1.0 / self.m) - 1.0) ** (1.0 / self.n) / self.alpha

    def pressure_derivative(self, saturation: ArrayLike) -> np.ndarray:
        """dp_c/dS [Pa] (at the clipped S)."""
        s = np.clip(saturation, 0.0, 1.0)
        x = self.s_c * (self.cutoff + (1.0 - self.cutoff) * s)
        g = x ** (-1.0 / self.m) - 1.0
        return (-(1.0 - self.cutoff) * self.s_c / (self.alpha * self.n * self.m)
                * g ** (1.0 / self.n - 1.0) * x ** (-1.0 / self.m - 1.0))

    def pressure_with_derivative(self, saturation: ArrayLike
                                 ) -> tuple[np.ndarray, np.ndarray]:
        """(p_c, dp_c/dS) at S clipped to [0, 1], sharing the powers [Pa, Pa]:
        dp_c/dS = −(1 − s_c) S_c p_c (g + 1)/(n m g x), x = S_c S_e, g = x^{−1/m} − 1
        (:func:`vg_pressure_of_s`)."""
        return _pressure_of_s(saturation, self._header)

    #: the law's code in the compiled residual's dispatch
    kernel_kind = 2

    @cached_property
    def _header(self) -> np.ndarray:
        """The constants of the pointwise functions but the table."""
        return np.array([self.alpha, self.n, self.m, self.s_c, self.cutoff, self.k_sat,
                         self._kr_cut, self._f_c, self.pc_min, self.pc_max, self.l])

    @cached_property
    def _parameters(self) -> np.ndarray:
        x0, h, n, phi, dphi = self._table
        return np.concatenate([self._header, [x0, h, n], phi, dphi])

    def kernel_parameters(self) -> np.ndarray:
        """``[α, n, m, S_c, s_c, K_sat, K_r(s_c), f(S_c), h_s, pc_max, l, ln h_s, h, N,
        Φ at the N + 1 table nodes, dΦ/d ln p there]``: the constants of the pointwise
        functions (what the compiled residual reads)."""
        return self._parameters

    def _power_l(self, se: np.ndarray) -> np.ndarray:
        # S_e^l; Mualem's l = 1/2 as the square root (bit for bit the law before l)
        return np.sqrt(se) if self.l == 0.5 else se ** self.l

    def relative_permeability(self, effective_saturation: ArrayLike) -> np.ndarray:
        """K_r(S_e) = S_e^l (f(S_c S_e)/f(S_c))² [-] (eq. D.10–D.11 with the air entry)."""
        se = np.clip(effective_saturation, 0.0, 1.0)
        return self._power_l(se) * (self._mualem_f(self.s_c * se) / self._f_c) ** 2

    def relative_permeability_derivative(self, effective_saturation: ArrayLike) -> np.ndarray:
        """dK_r/dS_e [-]: ``l K_r/S_e + 2 S_e^l F (1 − y)^{m−1} y/(S_e f(S_c))``,
        F = f(S_c S_e)/f(S_c), y = (S_c S_e)^{1/m}."""
        se = np.clip(effective_saturation, self.cutoff, 1.0)   # (no underflow below s_c)
        y = (self.s_c * se) ** (1.0 / self.m)
        big_f = self._mualem_f(self.s_c * se) / self._f_c
        df = (1.0 - y) ** (self.m - 1.0) * y / (se * self._f_c)
        if self.l == 0.5:
            return 0.5 / np.sqrt(se) * big_f ** 2 + 2.0 * np.sqrt(se) * big_f * df
        pl = se ** self.l
        return self.l * pl / se * big_f ** 2 + 2.0 * pl * big_f * df


    def kirchhoff_derivative(self, p_c: ArrayLike) -> np.ndarray:
        """dΦ/dp_c = K_p(S(p_c)) [m²]: K_sat below h_s, 0 above pc_max
        (:func:`vg_conductivity_of`)."""
        return _conductivity_of(p_c, self._header)

    @cached_property
    def _table(self) -> tuple:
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

    def kirchhoff(self, p_c: ArrayLike) -> np.ndarray:
        """Φ(p_c) = ∫_{h_s}^{p_c} K_p(S(p)) dp [m² Pa], tabulated (:func:`vg_kirchhoff_of`).

        Node values by Gauss–Legendre quadrature on a uniform grid in ln p_c
        (``table_intervals`` intervals), interpolated by the cubic Hermite
        spline through them with the exact slopes dΦ/d ln p = K p (C¹, error
        O(h⁴); tested against adaptive quadrature); K_sat (p_c − h_s) below h_s,
        constant above pc_max.
        """
        return _kirchhoff_of(p_c, self._parameters)

    def pressure_scalar(self, s: float) -> tuple[float, float]:
        """(p_c, dp_c/dS) at one S in [0, 1]."""
        m, n = self.m, self.n
        x = self.s_c * (self.cutoff + (1.0 - self.cutoff) * min(max(s, 0.0), 1.0))
        g = x ** (-1.0 / m) - 1.0
        p = g ** (1.0 / n) / self.alpha
        dp = (-(1.0 - self.cutoff) * self.s_c / (self.alpha * n * m)
              * g ** (1.0 / n - 1.0) * x ** (-1.0 / m - 1.0))
        return p, dp

    def saturation_scalar(self, p: float) -> tuple[float, float]:
        """(S, dS/dp_c) at one p_c (:func:`vg_saturation_of`)."""
        s, ds = vg_saturation_of(float(p), self._header, 0)
        return float(s), float(ds)


# --- the pointwise functions (compiled with numba); q = VanGenuchtenLaw.kernel_parameters():
# α, n, m, S_c, s_c, K_sat, K_r(s_c), f(S_c), h_s, pc_max, then the Kirchhoff table

@pointwise
def vg_pressure_of_s(s, q, o):
    """(p_c [Pa], dp_c/dS [Pa]) at S clipped to [0, 1]."""
    alpha, n, m, s_c, cut = q[o], q[o + 1], q[o + 2], q[o + 3], q[o + 4]
    x = s_c * (cut + (1.0 - cut) * min(max(s, 0.0), 1.0))
    xm = x ** (-1.0 / m)
    g = xm - 1.0
    p = g ** (1.0 / n) / alpha
    return p, (-(1.0 - cut) * s_c / (n * m)) * p * xm / (g * x)


@pointwise
def vg_saturation_of(p, q, o):
    """(S [-], dS/dp_c [1/Pa]) at one p_c (1 below h_s, 0 above pc_max)."""
    alpha, n, m, s_c, cut = q[o], q[o + 1], q[o + 2], q[o + 3], q[o + 4]
    pc_min, pc_max = q[o + 8], q[o + 9]
    if p > pc_max:
        return 0.0, 0.0
    if p < pc_min:
        return 1.0, 0.0
    ap = alpha * p
    base = 1.0 + ap ** n
    se = base ** (-m) / s_c
    ds = -m * n * alpha * ap ** (n - 1.0) * base ** (-m - 1.0) / (s_c * (1.0 - cut))
    return (se - cut) / (1.0 - cut), ds


@pointwise
def vg_conductivity_of(p, q, o):
    """dΦ/dp_c = K_sat (K_r(S_e(p_c)) − K_r(s_c))/(1 − K_r(s_c)) [m²], 0 above pc_max;
    ``K_r = S_e^l (f(S_c S_e)/f(S_c))²``, ``f(x) = 1 − (1 − x^{1/m})^m`` computed
    without cancellation for small x."""
    alpha, n, m, s_c = q[o], q[o + 1], q[o + 2], q[o + 3]
    k_sat, krc, f_c = q[o + 5], q[o + 6], q[o + 7]
    pc_min, pc_max = q[o + 8], q[o + 9]
    pc = min(max(p, pc_min), pc_max)
    se = min(max((1.0 + (alpha * pc) ** n) ** (-m) / s_c, 0.0), 1.0)
    f = -math.expm1(m * math.log1p(-(s_c * se) ** (1.0 / m)))
    ell = q[o + 10]
    # Mualem's l = 1/2 as the square root (bit for bit the law before l was a parameter)
    pl = math.sqrt(se) if ell == 0.5 else se ** ell
    k = k_sat * (pl * (f / f_c) ** 2 - krc) / (1.0 - krc)
    return k if p < pc_max else 0.0


@pointwise
def vg_kirchhoff_of(p, q, o):
    """Φ(p_c) [m² Pa]: the cubic Hermite spline in ln p_c through the table of
    :meth:`VanGenuchtenLaw.kirchhoff`, K_sat (p_c − h_s) below h_s."""
    k_sat, pc_min, pc_max, x0, h = q[o + 5], q[o + 8], q[o + 9], q[o + 11], q[o + 12]
    n = int(q[o + 13])
    phi0, dphi0 = o + 14, o + 15 + n
    pc = min(max(p, pc_min), pc_max)
    t = (math.log(pc) - x0) / h
    i = int(min(max(math.floor(t), 0.0), n - 1.0))
    t = t - i
    t2 = t * t
    t3 = t2 * t
    y = (q[phi0 + i] * (2.0 * t3 - 3.0 * t2 + 1.0) + q[phi0 + i + 1] * (3.0 * t2 - 2.0 * t3)
         + h * (q[dphi0 + i] * (t3 - 2.0 * t2 + t) + q[dphi0 + i + 1] * (t3 - t2)))
    return y + k_sat * min(p - pc_min, 0.0)


@pointwise
def vg_conductivity_slope_of(p, q, o):
    """dK_p/dp_c = K_sat/(1 − K_r(s_c)) dK_r/dS_e dS_e/dp_c [m²/Pa] on [h_s, pc_max], 0
    outside: ``dK_r/dS_e = l K_r/S_e + 2 S_e^l F (1 − y)^{m−1} y/(S_e f(S_c))``,
    F = f(S_c S_e)/f(S_c), y = (S_c S_e)^{1/m}; ``dS_e/dp_c = −m n α (αp)^{n−1}
    (1 + (αp)^n)^{−m−1}/S_c``."""
    alpha, n, m, s_c, cut = q[o], q[o + 1], q[o + 2], q[o + 3], q[o + 4]
    k_sat, krc, f_c = q[o + 5], q[o + 6], q[o + 7]
    pc_min, pc_max, ell = q[o + 8], q[o + 9], q[o + 10]
    if p < pc_min or p > pc_max:
        return 0.0
    ap = alpha * p
    base = 1.0 + ap ** n
    dse = -m * n * alpha * ap ** (n - 1.0) * base ** (-m - 1.0) / s_c
    se = min(max(base ** (-m) / s_c, cut), 1.0)
    y = (s_c * se) ** (1.0 / m)
    big_f = -math.expm1(m * math.log1p(-y)) / f_c
    df = (1.0 - y) ** (m - 1.0) * y / (se * f_c)
    pl = math.sqrt(se) if ell == 0.5 else se ** ell
    dkr = ell * pl / se * big_f ** 2 + 2.0 * pl * big_f * df
    return k_sat / (1.0 - krc) * dkr * dse


@kernel
def _pressure_of_s(s, q):
    p, dp = np.empty(s.size), np.empty(s.size)
    o = np.int64(0)   # as the residual passes it: a literal 0 is another signature
    for i in range(s.size):
        p[i], dp[i] = vg_pressure_of_s(s[i], q, o)
    return p, dp


@kernel
def _kirchhoff_of(p, q):
    out = np.empty(p.size)
    o = np.int64(0)   # as the residual passes it: a literal 0 is another signature
    for i in range(p.size):
        out[i] = vg_kirchhoff_of(p[i], q, o)
    return out


@kernel
def _conductivity_of(p, q):
    out = np.empty(p.size)
    o = np.int64(0)   # as the residual passes it: a literal 0 is another signature
    for i in range(p.size):
        out[i] = vg_conductivity_of(p[i], q, o)
    return out
