"""The thesis' linear model (eq. 2.8–2.13): retention, tube-bundle permeability, Kirchhoff.

Each law is a small vectorised numpy function with its analytic derivative beside it.
:class:`LinearRetention` bundles them for one medium wetted by one liquid behind the
:class:`~mol_paper.laws.base.RetentionLaw` interface, and :class:`LinearPressureInU` is
its p_c(u) in the generalised saturation with the constants folded once: pointwise
functions of one u or p_c with their derivatives (:func:`linear_pressure_of_u`,
:func:`linear_kirchhoff_of`, :func:`linear_conductivity_of`, :func:`linear_u_at_pressure`,
compiled by numba: what the residual calls, :mod:`mol_paper.transport.compiled`; the rest
of the regularisation is :class:`~mol_paper.laws.regularisation.RegularisedLaw`'s).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .capillarity import young_laplace_constant
from .kernels import kernel, pointwise

if TYPE_CHECKING:   # (mol_paper.parameters builds the retention laws of its media)
    from ..problem.parameters import Liquid, Medium

__all__ = [
    "linear_saturation", "linear_saturation_derivative",
    "linear_pressure", "linear_pressure_derivative",
    "linear_permeability", "linear_permeability_derivative",
    "linear_kirchhoff", "LinearRetention", "LinearPressureInU",
    "linear_pressure_of_u", "linear_u_at_pressure", "linear_saturation_of",
    "linear_kirchhoff_of", "linear_conductivity_slope_of",
    "linear_conductivity_of",
]

# --- linear retention (eq. 2.9–2.10) -----------------------------------------------------

def linear_saturation(p_c: ArrayLike, pc_min: float, pc_max: float) -> np.ndarray:
    """Pore saturation S_p(p_c) of the linear model (eq. 2.10) [-].

    ``(pc_max/p_c − 1)/(pc_max/pc_min − 1)`` on [pc_min, pc_max], 1 below, 0 above.
    """
    p = np.asarray(p_c, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (pc_max / p - 1.0) / (pc_max / pc_min - 1.0)
    return np.where(p <= pc_min, 1.0, np.where(p >= pc_max, 0.0, s))


def linear_saturation_derivative(p_c: ArrayLike, pc_min: float, pc_max: float) -> np.ndarray:
    """dS_p/dp_c of :func:`linear_saturation` [1/Pa] (0 outside [pc_min, pc_max])."""
    p = np.asarray(p_c, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        ds = -pc_max / (p * p) / (pc_max / pc_min - 1.0)
    return np.where((p < pc_min) | (p > pc_max), 0.0, ds)


def linear_pressure(saturation: ArrayLike, pc_min: float, pc_max: float) -> np.ndarray:
    """Inverse of eq. 2.9: p_c(S_p) = pc_max / (1 + S_p (pc_max/pc_min − 1)) [Pa], S_p in [0, 1]."""
    return pc_max / (1.0 + np.asarray(saturation, dtype=float) * (pc_max / pc_min - 1.0))


def linear_pressure_derivative(saturation: ArrayLike, pc_min: float, pc_max: float) -> np.ndarray:
    """dp_c/dS_p of :func:`linear_pressure` [Pa]."""
    k = pc_max / pc_min - 1.0
    return -pc_max * k / (1.0 + np.asarray(saturation, dtype=float) * k) ** 2


# --- tube-bundle permeability (eq. 2.13, D.12) ---------------------------------------------

def linear_permeability(saturation: ArrayLike, r_min: float, r_max: float, porosity: float,
                        c_perm: float) -> np.ndarray:
    """Permeability K_p(S_p) of the scaled tube bundle (eq. 2.13) [m²], S_p clipped to [0, 1].

    ``φ_p/(24 c_perm) ((r_min + S_p (r_max − r_min))³ − r_min³)/(r_max − r_min)``.
    """
    s = np.clip(saturation, 0.0, 1.0)
    dr = r_max - r_min
    return porosity / (24.0 * c_perm) * ((r_min + s * dr) ** 3 - r_min ** 3) / dr


def linear_permeability_derivative(saturation: ArrayLike, r_min: float, r_max: float,
                                   porosity: float, c_perm: float) -> np.ndarray:
    """dK_p/dS_p of :func:`linear_permeability` [m²] (0 outside [0, 1])."""
    s = np.asarray(saturation, dtype=float)
    dk = porosity / (8.0 * c_perm) * (r_min + np.clip(s, 0.0, 1.0) * (r_max - r_min)) ** 2
    return np.where((s < 0.0) | (s > 1.0), 0.0, dk)


def linear_kirchhoff(p_c: ArrayLike, r_min: float, r_max: float, porosity: float, c_perm: float,
                     young_laplace_constant: float) -> np.ndarray:
    """Kirchhoff potential ∫_{pc_min}^{p_c} K_p(S_p(p)) dp of the linear model [m² Pa].

    With r = C/p (C = 2γcosθ) and dp = −C dr/r² the integral is closed-form:
    ``C φ_p/(24 c_perm Δr) [(r_max²/2 + r_min³/r_max) − (r²/2 + r_min³/r)]`` on
    [pc_min, pc_max]; K_sat (p_c − pc_min) below pc_min; constant above pc_max.
    Its derivative is K_p(S_p(p_c)). The two-point flux
    ``(Φ(p_{i+1}) − Φ(p_i))/(η Δz)`` is then exact for steady flow in a layer.
    """
    c = young_laplace_constant
    p = np.asarray(p_c, dtype=float)
    dr = r_max - r_min
    scale = c * porosity / (24.0 * c_perm * dr)
    pc_min, pc_max = c / r_max, c / r_min
    r = c / np.clip(p, pc_min, pc_max)
    inner = scale * ((0.5 * r_max ** 2 + r_min ** 3 / r_max) - (0.5 * r * r + r_min ** 3 / r))
    k_sat = porosity / (24.0 * c_perm) * (r_max ** 3 - r_min ** 3) / dr
    return np.where(p < pc_min, k_sat * (p - pc_min), inner)



@dataclass(frozen=True)
class LinearRetention:
    """The thesis' linear model (eq. 2.9–2.13) for one medium wetted by one liquid.

    Parameters
    ----------
    r_min, r_max : float
        Smallest and largest pore radius [m].
    porosity : float
        φ_p [-].
    c_perm : float
        Tortuosity factor of the tube bundle (eq. 2.13) [-].
    young_laplace_constant : float
        C = 2 γ cos θ [N/m] (eq. 2.6).
    """

    r_min: float
    r_max: float
    porosity: float
    c_perm: float
    young_laplace_constant: float  #: C = 2 γ cos θ [N/m]

    @classmethod
    def of(cls, medium: Medium, liquid: Liquid) -> LinearRetention:
        """The law of ``medium`` wetted by ``liquid``; with ``medium.permeability`` = k
        given, the tube bundle's c_perm is the one for which K_sat (eq. D.12) = k."""
        c = young_laplace_constant(liquid.surface_tension, medium.contact_angle_deg)
        c_perm = medium.c_perm
        if medium.permeability is not None:
            dr = medium.r_max - medium.r_min
            c_perm = (medium.porosity * (medium.r_max ** 3 - medium.r_min ** 3)
                      / (24.0 * dr * medium.permeability))
        return cls(medium.r_min, medium.r_max, medium.porosity, c_perm, c)

    @property
    def pc_min(self) -> float:
        """C/r_max [Pa]: the pores are full below it."""
        return self.young_laplace_constant / self.r_max

    @property
    def pc_max(self) -> float:
        """C/r_min [Pa]: the pores are empty above it."""
        return self.young_laplace_constant / self.r_min

    @property
    def k_sat(self) -> float:
        """Saturated permeability (eq. D.12) [m²]."""
        return float(linear_permeability(1.0, self.r_min, self.r_max, self.porosity, self.c_perm))

    def saturation(self, p_c: ArrayLike) -> np.ndarray:
        """S_p(p_c) [-] (:func:`linear_saturation`, eq. 2.10)."""
        return linear_saturation(p_c, self.pc_min, self.pc_max)

    def saturation_derivative(self, p_c: ArrayLike) -> np.ndarray:
        """dS_p/dp_c [1/Pa] (:func:`linear_saturation_derivative`)."""
        return linear_saturation_derivative(p_c, self.pc_min, self.pc_max)

    def pressure(self, saturation: ArrayLike) -> np.ndarray:
        """p_c(S_p) [Pa] (:func:`linear_pressure`, eq. 2.9)."""
        return linear_pressure(saturation, self.pc_min, self.pc_max)

    def pressure_derivative(self, saturation: ArrayLike) -> np.ndarray:
        """dp_c/dS_p [Pa] (:func:`linear_pressure_derivative`)."""
        return linear_pressure_derivative(saturation, self.pc_min, self.pc_max)

    def permeability(self, saturation: ArrayLike) -> np.ndarray:
        """K_p(S_p) [m²] (:func:`linear_permeability`, eq. 2.13)."""
        return linear_permeability(saturation, self.r_min, self.r_max, self.porosity, self.c_perm)

    def permeability_derivative(self, saturation: ArrayLike) -> np.ndarray:
        """dK_p/dS_p [m²] (:func:`linear_permeability_derivative`)."""
        return linear_permeability_derivative(saturation, self.r_min, self.r_max,
                                              self.porosity, self.c_perm)

    def kirchhoff(self, p_c: ArrayLike) -> np.ndarray:
        """Φ(p_c) = ∫K_p dp [m² Pa] (:func:`linear_kirchhoff`)."""
        return linear_kirchhoff(p_c, self.r_min, self.r_max, self.porosity, self.c_perm,
                                self.young_laplace_constant)

    def kirchhoff_derivative(self, p_c: ArrayLike) -> np.ndarray:
        """dΦ/dp_c = K_p(S_p(p_c)) [m²]."""
        return self.permeability(self.saturation(p_c))

    def pressure_in_u(self) -> LinearPressureInU:
        """p_c(u) in the generalised saturation, closed form (:class:`LinearPressureInU`)."""
        return LinearPressureInU(self)

    #: the law's code in the compiled residual's dispatch
    kernel_kind = 0

    @cached_property
    def _parameters(self) -> np.ndarray:
        return self.pressure_in_u().kernel_parameters()

    def kernel_parameters(self) -> np.ndarray:
        """The constants of the pointwise functions
        (:meth:`LinearPressureInU.kernel_parameters`)."""
        return self._parameters

    # what a wrapper in S_p (:class:`~mol_paper.laws.hydraulics.ResidualSaturationLaw`)
    # reads, through the pointwise functions the compiled residual runs
    def pressure_with_derivative(self, saturation: ArrayLike
                                 ) -> tuple[np.ndarray, np.ndarray]:
        """(p_c, dp_c/dS_p) at S_p clipped to [0, 1] [Pa, Pa] (:func:`linear_pressure_of_u`)."""
        return _pressure_of_u(np.clip(saturation, 0.0, 1.0), self.kernel_parameters())

    def pressure_scalar(self, s: float) -> tuple[float, float]:
        """(p_c, dp_c/dS_p) at one S_p, clipped to [0, 1]."""
        p, dp = linear_pressure_of_u(min(max(float(s), 0.0), 1.0), self.kernel_parameters(), 0)
        return float(p), float(dp)

    def saturation_scalar(self, p: float) -> tuple[float, float]:
        """(S_p, dS_p/dp_c) at one p_c (:func:`linear_saturation_of`)."""
        s, ds = linear_saturation_of(float(p), self.kernel_parameters(), 0)
        return float(s), float(ds)


# --- the linear law in the generalised saturation u --------------------------------------

@dataclass(frozen=True)
class LinearPressureInU:
    """The linear law's p_c(u), continued linearly with matching slope beyond [0, 1].

    (So p_c(u) is C¹ and strictly decreasing.)

    * ``u > 1`` (saturated zone): ``p_c = pc_min (1 − k₁ (u − 1))`` with
      ``k₁ = 1 − pc_min/pc_max``; ``p_c = 0`` at ``u_wet = 1 + 1/k₁``. The pores store
      ``S = 1 + storage k₁ (u − 1) = 1 + storage (1 − p_c/pc_min)``
      (pseudo-compressibility, :meth:`storage_slope`): the excess at p_c = 0 is
      ``storage`` of the pore volume, whatever the width of the pore size distribution.
      (Without the factor k₁ the excess was ``storage/k₁``: 10 % of the pore volume at
      r_max/r_min = 1.01.)
    * ``u < 0`` (below dry, only reached by round-off): ``p_c`` grows with the law's
      slope at S = 0.

    L₀ = 1/k₁ ≥ 1, so the rounding of S(u) is ``smoothing`` itself. The constants are
    folded once: the residual calls these thousands of times.
    """

    law: LinearRetention

    @property
    def saturation_length(self) -> float:
        """L₀ = pc_min/|dp_c/du| at u = 1, ``1/k₁`` ≥ 1 [-]."""
        return 1.0 / (1.0 - self.law.pc_min / self.law.pc_max)

    def storage_slope(self, storage: float) -> float:
        """dS/du in the saturated zone, ``storage k₁`` [-] (see the class notes)."""
        return storage * (1.0 - self.law.pc_min / self.law.pc_max)

    @property
    def u_wet(self) -> float:
        """Generalised saturation at p_c = 0, ``1 + 1/k₁`` [-]."""
        return 1.0 + 1.0 / (1.0 - self.law.pc_min / self.law.pc_max)

    def pressure(self, u: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """p_c(u) [Pa] and dp_c/du [Pa], C¹ and strictly decreasing
        (:func:`linear_pressure_of_u`)."""
        return _pressure_of_u(u, self._parameters)

    @cached_property
    def _parameters(self) -> np.ndarray:
        law = self.law
        c = law.young_laplace_constant
        dr = law.r_max - law.r_min
        scale = c * law.porosity / (24.0 * law.c_perm * dr)
        base = scale * (0.5 * law.r_max ** 2 + law.r_min ** 3 / law.r_max)
        k_sat = law.porosity / (24.0 * law.c_perm) * (law.r_max ** 3 - law.r_min ** 3) / dr
        kp = law.porosity / (24.0 * law.c_perm * dr)
        return np.array([law.pc_min, law.pc_max, law.pc_max / law.pc_min - 1.0,
                         float(law.pressure_derivative(0.0)),
                         float(law.pressure_derivative(1.0)),
                         c, scale, base, k_sat, law.r_min, kp])

    def kernel_parameters(self) -> np.ndarray:
        """The constants of the pointwise functions, folded once: ``[pc_min, pc_max,
        k = pc_max/pc_min − 1, p'(0), p'(1), C, Φ's scale, Φ's base, K_sat, r_min,
        K's factor]`` (what the compiled residual reads)."""
        return self._parameters

    def kirchhoff(self, p_c: ArrayLike) -> np.ndarray:
        """The layer law's Kirchhoff potential ∫K_p dp [m² Pa] (:func:`linear_kirchhoff`,
        constants folded once: :func:`linear_kirchhoff_of`)."""
        return _kirchhoff_of(p_c, self._parameters)

    def kirchhoff_derivative(self, p_c: ArrayLike) -> np.ndarray:
        """dΦ/dp_c = K_p(S_p(p_c)) [m²]: K_sat below pc_min, 0 above pc_max
        (:func:`linear_conductivity_of`)."""
        return _conductivity_of(p_c, self._parameters)

    def pressure_scalar(self, u: float) -> tuple[float, float]:
        """:meth:`pressure` at one u (floats)."""
        p, dp = linear_pressure_of_u(float(u), self._parameters, 0)
        return float(p), float(dp)

    def u_at_pressure_scalar(self, p: float) -> tuple[float, float]:
        """Inverse of :meth:`pressure_scalar`: u at p_c and du/dp_c [1/Pa] (floats)."""
        u, du = linear_u_at_pressure(float(p), self._parameters, 0)
        return float(u), float(du)


# --- the linear law's pointwise functions in u, constants folded (compiled with numba) ---
# q = LinearPressureInU.kernel_parameters(): pc_min, pc_max, k, p'(0), p'(1), C, scale,
# base, K_sat, r_min, K's factor

@pointwise(inline=True)
def linear_pressure_of_u(u, q, o):
    """p_c(u) [Pa] and dp_c/du [Pa] of the linear law in u.

    On [0, 1] the linear law's inverse ``pc_max/(1 + u (pc_max/pc_min − 1))``
    (eq. 2.9); linear continuation with the end slopes outside. (Written without
    branches: the end slopes are the law's slope at u = 0 and u = 1, so
    ``dp_c/du = −pc_max k/den²`` with ``den`` at the clipped u holds everywhere.)
    """
    pc_max, k, dp0, dp1 = q[o + 1], q[o + 2], q[o + 3], q[o + 4]
    inv = 1.0 / (1.0 + k * min(max(u, 0.0), 1.0))
    return (pc_max * inv + dp0 * min(u, 0.0) + dp1 * max(u - 1.0, 0.0),
            (-pc_max * k) * (inv * inv))


@pointwise(inline=True)
def linear_u_at_pressure(p, q, o):
    """The inverse of :func:`linear_pressure_of_u`: u at p_c and du/dp_c [1/Pa]."""
    pc_min, pc_max, k, dp0, dp1 = q[o], q[o + 1], q[o + 2], q[o + 3], q[o + 4]
    if p < pc_min:
        return 1.0 + (p - pc_min) / dp1, 1.0 / dp1
    if p > pc_max:
        return (p - pc_max) / dp0, 1.0 / dp0
    return (pc_max / p - 1.0) / k, -pc_max / (p * p) / k


@pointwise(inline=True)
def linear_saturation_of(p, q, o):
    """(S_p [-], dS_p/dp_c [1/Pa]) of eq. 2.10 at one p_c: 1 below pc_min, 0 above pc_max
    (:func:`linear_saturation`)."""
    pc_min, pc_max, k = q[o], q[o + 1], q[o + 2]
    if p <= pc_min:
        return 1.0, 0.0
    if p >= pc_max:
        return 0.0, 0.0
    return (pc_max / p - 1.0) / k, -pc_max / (p * p) / k


@pointwise(inline=True)
def linear_kirchhoff_of(p, q, o):
    """:func:`linear_kirchhoff` [m² Pa] with its constants folded."""
    pc_min, pc_max, c, scale = q[o], q[o + 1], q[o + 5], q[o + 6]
    base, k_sat, r_min = q[o + 7], q[o + 8], q[o + 9]
    r = c / min(max(p, pc_min), pc_max)
    return base - scale * (0.5 * r * r + r_min ** 3 / r) + k_sat * min(p - pc_min, 0.0)


@pointwise(inline=True)
def linear_conductivity_of(p, q, o):
    """dΦ/dp_c = K_p(S_p(p_c)) [m²] of :func:`linear_kirchhoff_of`."""
    pc_min, pc_max, c, r_min, kp = q[o], q[o + 1], q[o + 5], q[o + 9], q[o + 10]
    r = c / min(max(p, pc_min), pc_max)   # the largest filled radius
    # exactly 0 when dry (c/pc_max need not round to r_min)
    return kp * (r * r * r - r_min ** 3) if p < pc_max else 0.0


@pointwise(inline=True)
def linear_conductivity_slope_of(p, q, o):
    """dK_p/dp_c [m²/Pa] of :func:`linear_conductivity_of`: ``−3 K's factor r³/p_c`` on
    [pc_min, pc_max] (r = C/p_c), 0 outside."""
    pc_min, pc_max, c, kp = q[o], q[o + 1], q[o + 5], q[o + 10]
    if p < pc_min or p > pc_max:
        return 0.0
    r = c / p
    return -3.0 * kp * (r * r * r) / p


@kernel
def _pressure_of_u(u, q):
    p, dp = np.empty(u.size), np.empty(u.size)
    o = np.int64(0)   # as the residual passes it: a literal 0 is another signature
    for i in range(u.size):
        p[i], dp[i] = linear_pressure_of_u(u[i], q, o)
    return p, dp


@kernel
def _kirchhoff_of(p, q):
    out = np.empty(p.size)
    o = np.int64(0)   # as the residual passes it: a literal 0 is another signature
    for i in range(p.size):
        out[i] = linear_kirchhoff_of(p[i], q, o)
    return out


@kernel
def _conductivity_of(p, q):
    out = np.empty(p.size)
    o = np.int64(0)   # as the residual passes it: a literal 0 is another signature
    for i in range(p.size):
        out[i] = linear_conductivity_of(p[i], q, o)
    return out
