"""Quantities of interest: pure functions of a :class:`~mol_paper.solution.Solution`.

Every function takes a solution and returns a float (``nan`` when the quantity
does not occur within the simulated time, e.g. no dose in an immersion).
Times are read off the output grid by linear interpolation between outputs
(:meth:`Solution.time_to`), so a dense output grid (``t_eval``) makes them sharp:
with 100 outputs per decade they are within ~1 % of the integrator's own. A level the
first output already meets (to round-off) is reached at the start, t = 0: from fibers
half full, ``t_fiber_50`` is 0.

:data:`REGISTRY` maps the names used by :func:`mol_paper.sweep`, the command
line and the figures to a :class:`Quantity` (function, unit, description);
:func:`evaluate` computes several by name. :data:`SERIES` names the time series a
measured history is fitted against (:func:`mol_paper.calibrate`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import NamedTuple

import numpy as np

__all__ = ["entry_time", "penetration_time", "fiber_time", "t_fiber_50", "t_fiber_95",
           "strain_final", "strain_max", "curvature_extreme", "curvature_abs_max",
           "t_curvature_max",
           "t_dose_absorbed", "wetted_length_final", "uptake_final", "t_front_reached",
           "mass_balance", "wall_time", "Quantity", "REGISTRY",
           "QUANTITIES", "UNITS", "DESCRIPTIONS", "DEFAULT", "Series", "SERIES", "evaluate",
           "check_names"]

ENTRY_LEVEL = 1e-3   #: paper pore saturation that marks liquid entering the paper [-]


def entry_time(sol, level: float = ENTRY_LEVEL) -> float:
    """First time any paper pore saturation exceeds its initial value by ``level`` [s].

    The penetration time through the coating (thesis §6.3, figure 6.11: "the time
    at which the paper pores initiate saturation"). The threshold is
    ``S_p0 + level`` with S_p0 the paper's initial pore saturation
    (``scene.initial``), as a front is read above the initial state
    (:meth:`Scene.front_saturation`): a dry start gives ``level`` itself, and paper that
    starts damp (S_p0 ≥ ``level``) is not counted as wetted at t = 0. On plain paper it
    is the time the first paper node wets (≈ the first output). nan for a wicking strip:
    it has no coating/paper interface.
    """
    if sol.scene.domain == "strip":
        return math.nan
    threshold = sol.scene.initial.pore_saturation_of("paper") + level
    return sol.time_to(np.max(sol.pore_saturation[:, sol.layer == "paper"], axis=1),
                       threshold)


def penetration_time(sol) -> float:
    """Penetration time through the coating [s]: :func:`entry_time`, the first time a
    paper S_p exceeds its initial value by 1e-3."""
    return entry_time(sol, ENTRY_LEVEL)


def fiber_time(sol, level: float) -> float:
    """First time the mean fiber saturation of the paper reaches ``level`` [s]."""
    return sol.time_to(sol.mean_fiber_saturation(), level)


def t_fiber_50(sol) -> float:
    """Time to 50 % mean fiber saturation [s]."""
    return fiber_time(sol, 0.5)


def t_fiber_95(sol) -> float:
    """Time to 95 % mean fiber saturation [s]."""
    return fiber_time(sol, 0.95)


def strain_final(sol) -> float:
    """Mean strain ε0 at the last output [-]."""
    return float(sol.strain[-1])


def strain_max(sol) -> float:
    """Largest mean strain ε0 over the run [-] (swelling is positive)."""
    return float(np.max(sol.strain))


def _largest_curl(sol) -> int | None:
    """Output index of the largest |κ|; None if κ is 0 throughout (no curl)."""
    k = int(np.argmax(np.abs(sol.curvature)))
    return None if sol.curvature[k] == 0.0 else k


def curvature_extreme(sol) -> float:
    """The signed curvature κ of largest magnitude over the run [1/m] (κ < 0 is a
    downward curl, a swollen top); 0 for a mirror-symmetric scene (``Solution.curvature``
    is exactly 0 there)."""
    k = _largest_curl(sol)
    return 0.0 if k is None else float(sol.curvature[k])


def curvature_abs_max(sol) -> float:
    """Largest |κ| over the run [1/m] (``abs(curvature_extreme(sol))``)."""
    return abs(curvature_extreme(sol))


def t_curvature_max(sol) -> float:
    """Output time of the largest |κ| [s]; nan if the sheet does not curl (κ = 0 at
    every output, as in a mirror-symmetric scene)."""
    k = _largest_curl(sol)
    return math.nan if k is None else float(sol.t[k])


def t_dose_absorbed(sol) -> float:
    """Time the last dose was absorbed [s] (``nan`` if there is no dose or it is not
    absorbed within the run). Names of doses are the scene's
    (:meth:`Scene.dose_names`); all of them are in ``sol.events``."""
    names = [n for _, n in sol.scene.dose_names()] if hasattr(sol.scene, "dose_names") else []
    times = [sol.events[n] for n in names if n in sol.events]
    if not names or len(times) < len(names):
        return math.nan
    return float(max(times))


def wetted_length_final(sol) -> float:
    """A wicking strip's wetted length at the last output [m]: the front at the scene's
    level (``stop_at``'s, else 0.5: ``Wicking.front_level``); nan for a sheet."""
    if sol.scene.domain != "strip":
        return math.nan
    return float(sol.front_position(sol.scene.front_level)[-1])


def uptake_final(sol) -> float:
    """Liquid taken up by the last output [m³/m²] (a strip: per unit cross-section)."""
    return float(sol.absorbed_volume[-1])


def t_front_reached(sol) -> float:
    """Time a wicking strip's front reached its ``stop_at`` position [s] (nan: not
    reached, or no ``stop_at``)."""
    return float(sol.events.get("front_reached", math.nan))


def mass_balance(sol) -> float:
    """Largest |mass-balance error| relative to the final absorbed volume [-]."""
    absorbed = float(sol.absorbed_volume[-1])
    if absorbed <= 0:
        return math.nan
    return float(np.max(np.abs(sol.mass_balance_error)) / absorbed)


def wall_time(sol) -> float:
    """Wall time of the integration [s] (``sol.stats['wall_time']``)."""
    return float(sol.stats.get("wall_time", math.nan))


class Quantity(NamedTuple):
    """One quantity of interest: how it is computed, its unit and what it means."""

    function: Callable      #: Solution → float
    unit: str               #: SI unit ("-" for a dimensionless one)
    description: str        #: one line, as the command line lists it


#: The quantities of interest by name: the one table that :func:`evaluate`, the
#: sweep, the command line (``mol-paper presets``) and the figures read.
REGISTRY: Mapping[str, Quantity] = MappingProxyType({
    "t_penetration": Quantity(penetration_time, "s",
                              "penetration time through the coating (first paper S_p > "
                              "initial + 1e-3; nan: wicking strip)"),
    "t_fiber_50": Quantity(t_fiber_50, "s", "time to 50 % mean fiber saturation"),
    "t_fiber_95": Quantity(t_fiber_95, "s", "time to 95 % mean fiber saturation"),
    "strain_final": Quantity(strain_final, "-", "mean strain at the last output"),
    "strain_max": Quantity(strain_max, "-", "largest mean strain"),
    "curvature_extreme": Quantity(curvature_extreme, "1/m",
                                  "signed curvature of largest magnitude (0: symmetric scene)"),
    "curvature_abs_max": Quantity(curvature_abs_max, "1/m", "largest |curvature|"),
    "t_curvature_max": Quantity(t_curvature_max, "s",
                                "time of the largest |curvature| (nan: no curl)"),
    "t_dose_absorbed": Quantity(t_dose_absorbed, "s", "time the (last) dose is absorbed"),
    "wetted_length_final": Quantity(wetted_length_final, "m",
                                    "wicking strip: wetted length at the end (the front "
                                    "at stop_at's level, else 0.5)"),
    "uptake_final": Quantity(uptake_final, "m³/m²", "liquid taken up by the end"),
    "t_front_reached": Quantity(t_front_reached, "s",
                                "wicking strip: time the front reached stop_at"),
    "mass_balance": Quantity(mass_balance, "-", "max |mass-balance error| / absorbed volume"),
    "wall_time": Quantity(wall_time, "s", "integration wall time"),
})
# views of the registry by column, for code that reads one of them
QUANTITIES: Mapping[str, Callable] = MappingProxyType({n: q.function for n, q in REGISTRY.items()})
UNITS: Mapping[str, str] = MappingProxyType({n: q.unit for n, q in REGISTRY.items()})
DESCRIPTIONS: Mapping[str, str] = MappingProxyType(
    {n: q.description for n, q in REGISTRY.items()})
DEFAULT = ("t_penetration", "t_fiber_50", "t_fiber_95", "strain_final", "strain_max",
           "curvature_extreme", "t_curvature_max", "t_dose_absorbed")
# names no longer computed → what replaces them (a clear error instead of a changed meaning)
_RENAMED = {"curvature_max": "curvature_extreme (signed) or curvature_abs_max (|κ|)"}


class Series(NamedTuple):
    """A time series of a solution that can be compared with a measured history."""

    read: Callable          #: Solution → (n_t,) array
    unit: str
    description: str


#: The time series a measurement is fitted against (:func:`mol_paper.calibrate`).
SERIES: Mapping[str, Series] = MappingProxyType({
    "strain": Series(lambda sol: sol.strain, "-", "mean (mid-plane) strain"),
    "curvature": Series(lambda sol: sol.curvature, "1/m", "curvature (negative: downward curl)"),
    "mean_fiber_saturation": Series(lambda sol: sol.mean_fiber_saturation(), "-",
                                    "mean fiber saturation of the paper"),
    "absorbed_volume": Series(lambda sol: sol.absorbed_volume, "m³/m²",
                              "liquid that entered through the faces per area"),
})


def check_names(names) -> tuple[str, ...]:
    """The quantity names as a tuple; ``ValueError`` naming an unknown one."""
    if isinstance(names, str):
        names = (names,)
    names = tuple(names)
    for n in names:
        if n in _RENAMED:
            raise ValueError(f"quantity {n!r} was renamed: use {_RENAMED[n]}")
        if n not in REGISTRY:
            raise ValueError(f"unknown quantity {n!r}; known: {', '.join(REGISTRY)}")
    return names


def evaluate(sol, names=DEFAULT) -> dict[str, float]:
    """``{name: value}`` of the named quantities of ``sol``."""
    return {n: float(REGISTRY[n].function(sol)) for n in check_names(names)}
