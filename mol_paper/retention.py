"""Pore-scale constitutive laws: Young–Laplace, retention S_p(p_c), permeability K_p(S_p).

Each law is a small vectorised numpy function with its analytic derivative
beside it. :class:`LinearRetention` bundles the thesis' "linear model"
(eq. 2.8–2.13) behind the interface the discretisation uses
(:class:`RetentionLaw`), so that other laws (Brooks–Corey, van Genuchten)
plug in without touching the discretisation.

The discretisation never calls these laws with raw capillary pressures only:
it works with a per-layer generalised saturation ``u`` (see
:class:`RegularisedRetention`), which keeps the storage term non-degenerate in
dry and saturated regions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Protocol

import numpy as np

from .kernels import kernel

if TYPE_CHECKING:   # annotations only (mol_paper.problem.parameters imports mol_paper.laws)
    from .problem.parameters import Liquid, Medium

__all__ = [
    "young_laplace_pressure", "young_laplace_radius",
    "linear_saturation", "linear_saturation_derivative",
    "linear_pressure", "linear_pressure_derivative",
    "linear_permeability", "linear_permeability_derivative",
    "linear_kirchhoff", "RetentionLaw", "LinearRetention", "RegularisedRetention",
    "DEFAULT_STORAGE", "DEFAULT_SMOOTHING",
    "rounded_saturation", "rounded_inverse_saturation", "rounded_saturation_scalar",
    "RoundedSaturation",
]


# --- Young–Laplace (eq. 2.6) -------------------------------------------------------------

def young_laplace_pressure(radius, surface_tension: float, contact_angle_deg: float):
    """Capillary pressure of a cylindrical pore, p_c = 2 γ cos θ / r [Pa] (eq. 2.6)."""
    return 2.0 * surface_tension * math.cos(math.radians(contact_angle_deg)) / np.asarray(radius)


def young_laplace_radius(p_c, surface_tension: float, contact_angle_deg: float):
    """Pore radius that fills at capillary pressure ``p_c``, r = 2 γ cos θ / p_c [m]."""
    return 2.0 * surface_tension * math.cos(math.radians(contact_angle_deg)) / np.asarray(p_c)


# --- linear retention (eq. 2.9–2.10) -----------------------------------------------------

def linear_saturation(p_c, pc_min: float, pc_max: float):
    """Pore saturation S_p(p_c) of the linear model (eq. 2.10) [-].

    ``(pc_max/p_c − 1)/(pc_max/pc_min − 1)`` on [pc_min, pc_max], 1 below, 0 above.
    """
    p = np.asarray(p_c, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (pc_max / p - 1.0) / (pc_max / pc_min - 1.0)
    return np.where(p <= pc_min, 1.0, np.where(p >= pc_max, 0.0, s))


def linear_saturation_derivative(p_c, pc_min: float, pc_max: float):
    """dS_p/dp_c of :func:`linear_saturation` [1/Pa] (0 outside [pc_min, pc_max])."""
    p = np.asarray(p_c, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        ds = -pc_max / (p * p) / (pc_max / pc_min - 1.0)
    return np.where((p < pc_min) | (p > pc_max), 0.0, ds)


def linear_pressure(saturation, pc_min: float, pc_max: float):
    """Inverse of eq. 2.9: p_c(S_p) = pc_max / (1 + S_p (pc_max/pc_min − 1)) [Pa], S_p in [0, 1]."""
    return pc_max / (1.0 + np.asarray(saturation, dtype=float) * (pc_max / pc_min - 1.0))


def linear_pressure_derivative(saturation, pc_min: float, pc_max: float):
    """dp_c/dS_p of :func:`linear_pressure` [Pa]."""
    k = pc_max / pc_min - 1.0
    return -pc_max * k / (1.0 + np.asarray(saturation, dtype=float) * k) ** 2


# --- tube-bundle permeability (eq. 2.13, D.12) ---------------------------------------------

def linear_permeability(saturation, r_min: float, r_max: float, porosity: float,
                        c_perm: float):
    """Permeability K_p(S_p) of the scaled tube bundle (eq. 2.13) [m²], S_p clipped to [0, 1].

    ``φ_p/(24 c_perm) ((r_min + S_p (r_max − r_min))³ − r_min³)/(r_max − r_min)``.
    """
    s = np.clip(saturation, 0.0, 1.0)
    dr = r_max - r_min
    return porosity / (24.0 * c_perm) * ((r_min + s * dr) ** 3 - r_min ** 3) / dr


def linear_permeability_derivative(saturation, r_min: float, r_max: float, porosity: float,
                                   c_perm: float):
    """dK_p/dS_p of :func:`linear_permeability` [m²] (0 outside [0, 1])."""
    s = np.asarray(saturation, dtype=float)
    dk = porosity / (8.0 * c_perm) * (r_min + np.clip(s, 0.0, 1.0) * (r_max - r_min)) ** 2
    return np.where((s < 0.0) | (s > 1.0), 0.0, dk)


def linear_kirchhoff(p_c, r_min: float, r_max: float, porosity: float, c_perm: float,
                     young_laplace_constant: float):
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


# --- the interface the discretisation uses ------------------------------------------------

class RetentionLaw(Protocol):
    """What the discretisation needs of a layer's retention and permeability laws.

    Rules for a new law (see :mod:`mol_paper.laws`, Brooks–Corey and van Genuchten):
    implement every method below as a vectorised function; ``pressure`` must be
    strictly decreasing on [0, 1] with finite values at both ends (cap it at a
    residual saturation if the law diverges), ``kirchhoff`` must be
    ``∫ permeability(saturation(p)) dp`` (any constant), and its derivative
    ``kirchhoff_derivative`` that permeability. Add the scalar twins
    ``pressure_scalar(s) -> (p_c, dp_c/dS)`` and ``saturation_scalar(p_c) -> (S, dS/dp_c)``
    (Python floats, for the interface solve) and wrap the law in
    :class:`mol_paper.laws.RegularisedLaw`; nothing in the discretisation changes.
    """

    pc_min: float   #: capillary pressure below which the pores are full [Pa]
    pc_max: float   #: capillary pressure above which the pores are empty [Pa]
    k_sat: float    #: saturated permeability [m²]

    def saturation(self, p_c): ...             # S_p(p_c) on all p_c, in [0, 1]
    def saturation_derivative(self, p_c): ...  # dS_p/dp_c
    def pressure(self, saturation): ...        # p_c(S_p) on [0, 1]
    def pressure_derivative(self, saturation): ...
    def permeability(self, saturation): ...    # K_p(S_p) [m²]
    def permeability_derivative(self, saturation): ...
    def kirchhoff(self, p_c): ...              # ∫ K_p dp [m² Pa]
    def kirchhoff_derivative(self, p_c): ...   # K_p(S_p(p_c)) [m²]


@dataclass(frozen=True)
class LinearRetention:
    """The thesis' linear model (eq. 2.9–2.13) for one medium wetted by one liquid."""

    r_min: float
    r_max: float
    porosity: float
    c_perm: float
    young_laplace_constant: float  #: C = 2 γ cos θ [N/m]

    @classmethod
    def of(cls, medium: Medium, liquid: Liquid) -> "LinearRetention":
        """The law of ``medium`` wetted by ``liquid``."""
        c = 2.0 * liquid.surface_tension * math.cos(math.radians(medium.contact_angle_deg))
        return cls(medium.r_min, medium.r_max, medium.porosity, medium.c_perm, c)

    @property
    def pc_min(self) -> float:
        return self.young_laplace_constant / self.r_max

    @property
    def pc_max(self) -> float:
        return self.young_laplace_constant / self.r_min

    @property
    def k_sat(self) -> float:
        """Saturated permeability (eq. D.12) [m²]."""
        return float(linear_permeability(1.0, self.r_min, self.r_max, self.porosity, self.c_perm))

    def saturation(self, p_c):
        return linear_saturation(p_c, self.pc_min, self.pc_max)

    def saturation_derivative(self, p_c):
        return linear_saturation_derivative(p_c, self.pc_min, self.pc_max)

    def pressure(self, saturation):
        return linear_pressure(saturation, self.pc_min, self.pc_max)

    def pressure_derivative(self, saturation):
        return linear_pressure_derivative(saturation, self.pc_min, self.pc_max)

    def permeability(self, saturation):
        return linear_permeability(saturation, self.r_min, self.r_max, self.porosity, self.c_perm)

    def permeability_derivative(self, saturation):
        return linear_permeability_derivative(saturation, self.r_min, self.r_max,
                                              self.porosity, self.c_perm)

    def kirchhoff(self, p_c):
        return linear_kirchhoff(p_c, self.r_min, self.r_max, self.porosity, self.c_perm,
                                self.young_laplace_constant)

    def kirchhoff_derivative(self, p_c):
        return self.permeability(self.saturation(p_c))


# --- the rounding of S(u) at full saturation (shared by every regularised law) ------------

#: beyond x = u − (1 − w) > _LINEAR_TAIL·w the rounding is the saturated line to round-off
_LINEAR_TAIL = 40.0


def rounded_saturation(u, eps: float, w: float):
    """Pore saturation S(u) [-] and dS/du of a regularised law.

    With smoothing w > 0: ``S = u − (1 − ε) (x − w (1 − e^{−x/w}))``,
    ``x = (u − (1 − w))⁺``, so ``dS/du = ε + (1 − ε) e^{−x/w}`` decays from 1 to
    the saturated-zone storage ε with length w, and S approaches the saturated
    line ``1 + ε (u − 1)`` from below. w = 0: S = u up to 1, the saturated line above.
    """
    u = np.asarray(u, dtype=float)
    if w > 0.0:
        return _rounded_saturation(u, eps, w)
    above = u > 1.0
    s = np.where(above, 1.0 + eps * (u - 1.0), u)
    ds = np.where(above, eps, 1.0)
    return s, ds


@kernel
def _rounded_saturation(u, eps, w):
    x = np.maximum(u - (1.0 - w), 0.0)
    e = np.exp(np.maximum(x * (-1.0 / w), -700.0))   # no underflow; e^{−700} ≈ 0
    return u - (1.0 - eps) * (x - w * (1.0 - e)), eps + (1.0 - eps) * e


def rounded_inverse_saturation(s, eps: float, w: float, guess=None):
    """u with :func:`rounded_saturation` (u) = s.

    Closed form outside the rounding; inside it a vectorised Newton solve
    (ε x + (1 − ε) w (1 − e^{−x/w}) is concave and increasing in x: from below the
    root the iterates increase monotonically to it, from above the first step lands
    below it). ``guess`` (an earlier u of the same entries, e.g. the last residual's)
    starts it; a start is never taken below the lower bound
    max(s − (1 − w), the saturated line's inverse).
    """
    s = np.asarray(s, dtype=float)
    if w <= 0.0:
        return np.where(s > 1.0, 1.0 + (s - 1.0) / eps, s)
    # guess = s starts every entry at its lower bound, the same as no guess
    return _rounded_inverse(s, eps, w, s if guess is None else np.asarray(guess, dtype=float))


@kernel
def _rounded_inverse(s, eps, w, guess):
    lo = 1.0 - w
    a = (1.0 - eps) * w
    # the saturated line inverted: a lower bound of x, exact once e^{−x/w} < e^{−40}
    x_lin = (s - lo - a) / eps
    u = np.where(x_lin > _LINEAR_TAIL * w, lo + x_lin, s)
    band = np.flatnonzero((s > lo) & (x_lin <= _LINEAR_TAIL * w))
    if band.size:
        t = s[band] - lo
        lb = np.maximum(np.maximum(t, x_lin[band]), 0.0)   # lower bound of the root
        x = np.maximum(lb, guess[band] - lo)
        for _ in range(100):
            e = np.exp(np.maximum(x * (-1.0 / w), -700.0))
            r = t - eps * x - a * (1.0 - e)
            x = np.maximum(x + r / (eps + (1.0 - eps) * e), lb)
            if np.abs(r).max() <= 4e-16:   # S matched to round-off
                break
        u[band] = lo + x
    return u


def rounded_saturation_scalar(u: float, eps: float, w: float):
    """:func:`rounded_saturation` at one u (Python floats)."""
    if w > 0.0:
        x = max(u - (1.0 - w), 0.0)
        e = math.exp(x * (-1.0 / w))
        return u - (1.0 - eps) * (x - w * (1.0 - e)), eps + (1.0 - eps) * e
    return (1.0 + eps * (u - 1.0), eps) if u > 1.0 else (u, 1.0)


# --- the generalised saturation u --------------------------------------------------------

class RoundedSaturation:
    """S(u) of every regularised law: :func:`rounded_saturation` with ε = ``self.slope``
    (the saturated-zone storage dS/du) and w = ``self.rounding`` (the law's own width,
    ``smoothing`` scaled by its pressure length at saturation, see :attr:`rounding`)."""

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
        has L₀ = 1/(1 − pc_min/pc_max) ≥ 1: w = smoothing.
        """
        return self.smoothing * min(1.0, max(self.saturation_length, 0.1))

    def saturation(self, u):
        """Pore saturation S(u) [-] and dS/du of the layer that owns the node."""
        return rounded_saturation(u, self.slope, self.rounding)

    def inverse_saturation(self, s, guess=None):
        """u with S(u) = s (:func:`rounded_inverse_saturation`)."""
        return rounded_inverse_saturation(s, self.slope, self.rounding, guess)

    def saturation_scalar(self, u: float):
        """:meth:`saturation` at one u (floats)."""
        return rounded_saturation_scalar(u, self.slope, self.rounding)

    def saturation_at_pressure_scalar(self, p: float):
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

    def saturation_at_pressure(self, p_c):
        """:meth:`saturation_at_pressure_scalar` on an array of p_c (off the hot path)."""
        p = np.asarray(p_c, dtype=float)
        s, ds = np.empty(p.shape), np.empty(p.shape)
        for k, pk in np.ndenumerate(p):
            s[k], ds[k] = self.saturation_at_pressure_scalar(float(pk))
        return s, ds


DEFAULT_STORAGE = 1e-3   #: pseudo-compressibility of the saturated zone [-]
DEFAULT_SMOOTHING = 0.1  #: length of the exponential rounding of S(u) at full saturation [-]

@dataclass(frozen=True)
class RegularisedRetention(RoundedSaturation):
    """A layer's retention law written in a generalised saturation ``u`` [-].

    ``u`` is the pore saturation on [0, 1]; outside it the pressure is
    continued linearly with matching slope (so p_c(u) is C¹ and strictly
    decreasing):

    * ``u > 1`` (saturated zone): ``p_c = pc_min (1 − k₁ (u − 1))`` with
      ``k₁ = 1 − pc_min/pc_max``, and the pores store a little more liquid,
      ``S = 1 + storage k₁ (u − 1) = 1 + storage (1 − p_c/pc_min)``
      (pseudo-compressibility). ``p_c = 0`` at ``u = 1 + 1/k₁``, where the
      excess is ``storage`` of the pore volume, whatever the width of the pore
      size distribution. (Without the factor k₁ the excess was ``storage/k₁``:
      10 % of the pore volume at r_max/r_min = 1.01.)
    * ``u < 0`` (below dry, only reached by round-off): ``p_c`` grows with
      the law's slope at S = 0 and ``S = u``.

    So dS/du ≥ ``storage k₁`` > 0 everywhere: the storage term never degenerates,
    which is what lets IDA start from a dry sheet (with p_c as the unknown and
    tiny regularisation it failed at t = 0 on ≥ 400 nodes).

    ``smoothing`` = w > 0 rounds the kink of S(u) at u = 1 exponentially from
    u = 1 − w on: the storage dS/du decays from 1 to ε as ``e^{−x/w}``
    (S(1) = 1 − (1 − ε) w/e, 0.963 at the default w = 0.1; S within w e^{-5} of
    the saturated line from u = 1 + 4w on); 0 keeps it sharp. The linear law's
    :attr:`rounding` is w itself. Seen from the liquid content (the
    unknown), the stiffness 1/(dS/du) then grows over a content interval ~ε w
    instead of the ~ε² w of a quadratic rounding, which is what IDA's error
    test and Newton iteration stumble on each time a node fills.
    """

    law: LinearRetention
    storage: float = DEFAULT_STORAGE
    smoothing: float = DEFAULT_SMOOTHING

    @cached_property
    def _constants(self):
        # the residual calls these laws thousands of times: fold the constants once
        law = self.law
        return (law.pc_min, law.pc_max, law.pc_max / law.pc_min - 1.0,
                float(law.pressure_derivative(0.0)), float(law.pressure_derivative(1.0)))

    @property
    def saturation_length(self) -> float:
        """L₀ = pc_min/|dp_c/du| at u = 1, ``1/k₁`` ≥ 1 [-] (see :attr:`rounding`)."""
        return 1.0 / (1.0 - self.law.pc_min / self.law.pc_max)

    @cached_property
    def slope(self) -> float:
        """dS/du in the saturated zone, ``storage k₁`` [-] (see the class notes)."""
        return self.storage * (1.0 - self.law.pc_min / self.law.pc_max)

    @property
    def u_wet(self) -> float:
        """Generalised saturation at p_c = 0 (a face in contact with liquid)."""
        return 1.0 + 1.0 / (1.0 - self.law.pc_min / self.law.pc_max)

    def pressure(self, u):
        """p_c(u) [Pa] and dp_c/du [Pa], C¹ and strictly decreasing.

        On [0, 1] the linear law's inverse ``pc_max/(1 + u (pc_max/pc_min − 1))``
        (eq. 2.9); linear continuation with the end slopes outside. (Written without
        branches: the end slopes are the law's slope at u = 0 and u = 1, so
        ``dp_c/du = −pc_max k/den²`` with ``den`` at the clipped u holds everywhere.)
        """
        _, pc_max, k, dp0, dp1 = self._constants
        return _pressure_of_u(np.asarray(u, dtype=float), pc_max, k, dp0, dp1)

    @cached_property
    def _kirchhoff_constants(self):
        law = self.law
        c = law.young_laplace_constant
        dr = law.r_max - law.r_min
        scale = c * law.porosity / (24.0 * law.c_perm * dr)
        base = scale * (0.5 * law.r_max ** 2 + law.r_min ** 3 / law.r_max)
        k_sat = law.porosity / (24.0 * law.c_perm) * (law.r_max ** 3 - law.r_min ** 3) / dr
        kp = law.porosity / (24.0 * law.c_perm * dr)
        return c, scale, base, k_sat, law.pc_min, law.pc_max, law.r_min, kp

    def kirchhoff(self, p_c):
        """The layer law's Kirchhoff potential ∫K_p dp [m² Pa] (:func:`linear_kirchhoff`,
        constants folded once)."""
        c, scale, base, k_sat, pc_min, pc_max, r_min, _ = self._kirchhoff_constants
        return _linear_kirchhoff_folded(np.asarray(p_c, dtype=float), c, scale, base, k_sat,
                                        pc_min, pc_max, r_min)

    def kirchhoff_derivative(self, p_c):
        """dΦ/dp_c = K_p(S_p(p_c)) [m²]: K_sat below pc_min, 0 above pc_max."""
        c, _, _, _, pc_min, pc_max, r_min, kp = self._kirchhoff_constants
        return _linear_kirchhoff_derivative_folded(np.asarray(p_c, dtype=float), c, pc_min,
                                                   pc_max, r_min, kp)

    # scalar twins of pressure / saturation and the inverse of the pressure (Python
    # floats): the interface solve calls them a few times per residual, where numpy's
    # per-call overhead would dominate
    def pressure_scalar(self, u: float):
        """:meth:`pressure` at one u (floats)."""
        pc_min, pc_max, k, dp0, dp1 = self._constants
        inv = 1.0 / (1.0 + k * min(max(u, 0.0), 1.0))
        return (pc_max * inv + dp0 * min(u, 0.0) + dp1 * max(u - 1.0, 0.0),
                (-pc_max * k) * (inv * inv))

    def u_at_pressure_scalar(self, p: float):
        """Inverse of :meth:`pressure_scalar`: u at p_c and du/dp_c [1/Pa] (floats)."""
        pc_min, pc_max, k, dp0, dp1 = self._constants
        if p < pc_min:
            return 1.0 + (p - pc_min) / dp1, 1.0 / dp1
        if p > pc_max:
            return (p - pc_max) / dp0, 1.0 / dp0
        return (pc_max / p - 1.0) / k, -pc_max / (p * p) / k


# --- the linear law's hot paths with their constants folded (compiled with numba) -------

@kernel
def _pressure_of_u(u, pc_max, k, dp0, dp1):
    den = 1.0 + k * np.minimum(np.maximum(u, 0.0), 1.0)
    inv = 1.0 / den
    p = pc_max * inv + dp0 * np.minimum(u, 0.0) + dp1 * np.maximum(u - 1.0, 0.0)
    return p, (-pc_max * k) * (inv * inv)


@kernel
def _linear_kirchhoff_folded(p, c, scale, base, k_sat, pc_min, pc_max, r_min):
    r = c / np.minimum(np.maximum(p, pc_min), pc_max)
    return base - scale * (0.5 * r * r + r_min ** 3 / r) + k_sat * np.minimum(p - pc_min, 0.0)


@kernel
def _linear_kirchhoff_derivative_folded(p, c, pc_min, pc_max, r_min, kp):
    r = c / np.minimum(np.maximum(p, pc_min), pc_max)   # the largest filled radius
    # exactly 0 when dry (c/pc_max need not round to r_min)
    return np.where(p < pc_max, kp * (r * r * r - r_min ** 3), 0.0)
