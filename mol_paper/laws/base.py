"""The two interfaces of a constitutive law: in the capillary pressure, and in u.

* :class:`RetentionLaw` — a layer's retention S_p(p_c) and permeability K_p(S_p) for
  one medium and liquid, as the thesis writes them (the linear law, eq. 2.9–2.13;
  Brooks–Corey and van Genuchten, appendices C and D). Pointwise, vectorised, no grid.
* :class:`GeneralisedSaturationLaw` — the same law written in a generalised
  saturation ``u`` [-] (:class:`~mol_paper.laws.regularisation.RegularisedLaw`): exactly
  what the transport discretisation and the integrators call, nothing else.
* :class:`PressureInU` — how a law continues its p_c(S) beyond [0, 1] in u (the part of
  the regularisation that depends on the law; the linear law has closed forms of its
  own, every other law gets :class:`~mol_paper.laws.regularisation.GenericPressureInU`).

Array arguments are numpy arrays of any shape (0-d included) and the results have that
shape; the ``*_scalar`` twins take and return Python floats (the interface solve calls
them a few times per residual, where numpy's per-call overhead would dominate).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["RetentionLaw", "GeneralisedSaturationLaw", "PressureInU"]


@runtime_checkable
class RetentionLaw(Protocol):
    """A layer's retention and permeability laws in the capillary pressure p_c.

    Rules for a new law (see :mod:`~mol_paper.laws.brooks_corey` and
    :mod:`~mol_paper.laws.van_genuchten`): implement every member below as a
    vectorised function with its analytic derivative beside it; ``pressure`` must be
    strictly decreasing on [0, 1] with finite values at both ends (cap it at a
    residual saturation if the law diverges, as :class:`~mol_paper.laws.cutoff.CutOffLaw`
    does), ``kirchhoff`` must be ``∫ permeability(saturation(p)) dp`` (any constant),
    and ``kirchhoff_derivative`` that permeability. ``pressure_in_u`` says how the law
    continues into u < 0 and u > 1; deriving from ``CutOffLaw`` gives the generic
    continuation. Wrap the law in :class:`~mol_paper.laws.regularisation.RegularisedLaw`;
    nothing in the discretisation changes.
    """

    #: capillary pressure below which the pores are full [Pa]
    pc_min: float
    #: capillary pressure above which the pores are empty [Pa]
    pc_max: float
    #: saturated permeability K_p(1) [m²]
    k_sat: float

    def saturation(self, p_c: ArrayLike) -> np.ndarray:
        """Pore saturation S_p(p_c) [-] in [0, 1]: 1 below pc_min, 0 above pc_max."""

    def saturation_derivative(self, p_c: ArrayLike) -> np.ndarray:
        """dS_p/dp_c [1/Pa] (0 outside [pc_min, pc_max])."""

    def pressure(self, saturation: ArrayLike) -> np.ndarray:
        """p_c(S_p) [Pa], the inverse of :meth:`saturation` on [0, 1]."""

    def pressure_derivative(self, saturation: ArrayLike) -> np.ndarray:
        """dp_c/dS_p [Pa] (< 0)."""

    def permeability(self, saturation: ArrayLike) -> np.ndarray:
        """K_p(S_p) [m²], S_p clipped to [0, 1]: 0 when dry, k_sat when full."""

    def permeability_derivative(self, saturation: ArrayLike) -> np.ndarray:
        """dK_p/dS_p [m²] (0 outside [0, 1])."""

    def kirchhoff(self, p_c: ArrayLike) -> np.ndarray:
        """Kirchhoff potential Φ(p_c) = ∫ K_p(S_p(p)) dp [m² Pa]."""

    def kirchhoff_derivative(self, p_c: ArrayLike) -> np.ndarray:
        """dΦ/dp_c = K_p(S_p(p_c)) [m²]."""

    def pressure_in_u(self) -> PressureInU:
        """The law's p_c(u) continued beyond [0, 1] (:class:`PressureInU`)."""


@runtime_checkable
class PressureInU(Protocol):
    """A law's capillary pressure in the generalised saturation u, and its inverse.

    On [0, 1] ``p_c(u)`` is the law's :meth:`RetentionLaw.pressure`; below 0 it is
    continued with the slope at u = 0; above 1 it falls through a saturated zone to
    p_c = 0 at ``u_wet``, C¹ and strictly decreasing everywhere.
    """

    #: generalised saturation at p_c = 0 (a face in contact with liquid) [-]
    u_wet: float
    #: L₀ = pc_min/|dp_c/du| at u = 1, the law's pressure length at saturation [-]
    saturation_length: float

    def storage_slope(self, storage: float) -> float:
        """dS/du in the saturated zone [-] for a saturated-zone storage (the excess
        liquid at p_c = 0, as a fraction of the pore volume) [-]."""

    def pressure(self, u: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """p_c(u) [Pa] and dp_c/du [Pa]."""

    def pressure_scalar(self, u: float) -> tuple[float, float]:
        """:meth:`pressure` at one u [Pa, Pa]."""

    def u_at_pressure_scalar(self, p: float) -> tuple[float, float]:
        """The inverse of :meth:`pressure_scalar`: u [-] at p_c [Pa] and du/dp_c [1/Pa]."""

    def kirchhoff(self, p_c: ArrayLike) -> np.ndarray:
        """The law's Kirchhoff potential [m² Pa] (:meth:`RetentionLaw.kirchhoff`)."""

    def kirchhoff_derivative(self, p_c: ArrayLike) -> np.ndarray:
        """dΦ/dp_c [m²] (:meth:`RetentionLaw.kirchhoff_derivative`)."""


@runtime_checkable
class GeneralisedSaturationLaw(Protocol):
    """A layer law in the generalised saturation u: what the transport calls.

    ``u`` [-] is the pore saturation on [0, 1], continued beyond it so that the
    storage dS/du never vanishes (the dry and saturated zones stay regular). The
    discretisation holds one such law per layer
    (:class:`~mol_paper.laws.regularisation.RegularisedLaw`) and calls only the members
    below; the integrators call none of them directly.
    """

    #: the law in p_c it regularises (its ``pc_max`` and ``k_sat`` are read)
    law: RetentionLaw
    #: generalised saturation at p_c = 0 (a face in contact with liquid) [-]
    u_wet: float
    #: width w of the rounding of S(u) at full saturation, in u [-]
    rounding: float

    def saturation(self, u: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Pore saturation S(u) [-] and dS/du [-] (> 0 everywhere)."""

    def inverse_saturation(self, s: ArrayLike, guess: ArrayLike | None = None) -> np.ndarray:
        """u [-] with S(u) = s; ``guess``, an earlier u of the same entries, starts the
        Newton solve in the rounding."""

    def saturation_scalar(self, u: float) -> tuple[float, float]:
        """:meth:`saturation` at one u [-, -]."""

    def pressure(self, u: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Capillary pressure p_c(u) [Pa] and dp_c/du [Pa] (C¹, strictly decreasing)."""

    def pressure_scalar(self, u: float) -> tuple[float, float]:
        """:meth:`pressure` at one u [Pa, Pa]."""

    def saturation_at_pressure_scalar(self, p: float) -> tuple[float, float]:
        """Pore saturation [-] and dS/dp_c [1/Pa] of the layer at a given p_c [Pa]
        (the half-cell of an interface node the layer does not own)."""

    def kirchhoff(self, p_c: ArrayLike) -> np.ndarray:
        """Kirchhoff potential Φ(p_c) = ∫ K_p dp [m² Pa] (the two-point flux)."""

    def kirchhoff_derivative(self, p_c: ArrayLike) -> np.ndarray:
        """dΦ/dp_c = K_p(S_p(p_c)) [m²]."""
