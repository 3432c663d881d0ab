"""Young–Laplace capillarity (thesis eq. 2.6): the one place 2γcosθ is computed.

A cylindrical pore of radius r fills at the capillary pressure ``p_c = 2γcosθ/r``;
``C = 2γcosθ`` [N/m] is the constant that links every pore radius of a medium to a
pressure for a given liquid (the linear law's pc_min/pc_max, Brooks–Corey's bubbling
pressure, van Genuchten's α, the mercury intrusion of a porosimeter).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["young_laplace_constant", "young_laplace_pressure", "young_laplace_radius"]


def young_laplace_constant(surface_tension: float, contact_angle_deg: float) -> float:
    """``C = 2 γ cos θ`` [N/m] of eq. 2.6.

    Parameters
    ----------
    surface_tension : float
        γ [N/m].
    contact_angle_deg : float
        θ [°]; above 90° (a non-wetting liquid such as mercury) C is negative: take
        ``abs()`` where the pressure applied to intrude it is meant.
    """
    return 2.0 * surface_tension * math.cos(math.radians(contact_angle_deg))


def young_laplace_pressure(radius: ArrayLike, surface_tension: float,
                           contact_angle_deg: float) -> np.ndarray:
    """Capillary pressure of a cylindrical pore, p_c = 2 γ cos θ / r [Pa] (eq. 2.6)."""
    return young_laplace_constant(surface_tension, contact_angle_deg) / np.asarray(radius)


def young_laplace_radius(p_c: ArrayLike, surface_tension: float,
                         contact_angle_deg: float) -> np.ndarray:
    """Pore radius that fills at capillary pressure ``p_c``, r = 2 γ cos θ / p_c [m]."""
    return young_laplace_constant(surface_tension, contact_angle_deg) / np.asarray(p_c)
