"""The state a scene starts from: pore and fiber saturations, uniform or per layer.

The thesis' sheet starts bone dry (:class:`InitialState` ``()``, the default of every
scene). Conditioned paper starts with moist fibers (and possibly liquid in its pores):
``InitialState(fiber_saturation=0.4)``, or per layer by its role in the sheet,
``InitialState(pore_saturation={"coating": 0.2})``; layers a mapping leaves out start
dry. :func:`fiber_saturation_from_moisture` turns a moisture content (g water per g
dry fiber) into the fiber saturation.

What this changes downstream: the integrators start from this state (its pore
liquid, fiber liquid and a consistent derivative); the mass balance counts only the
liquid that entered through the faces (``Solution.absorbed_volume`` starts at 0,
``liquid_volume`` includes the initial liquid); strain and curvature are relative to
the initial state, which is the mechanics' stress-free reference (eq. 2.23 with the
reference moisture content χ* of the initial fibers), while the modulus (eq. 2.25)
follows the actual moisture.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from .validation import check_range

__all__ = ["InitialState", "LAYER_ROLES", "fiber_saturation_from_moisture",
           "FIBER_WALL_DENSITY"]

#: the layer names a per-layer initial state may use (the roles in ``Sheet.layers``)
LAYER_ROLES = ("paper", "coating")
#: density of the fibers' cell-wall material, cellulose [kg/m³] (the default of
#: :func:`fiber_saturation_from_moisture`)
FIBER_WALL_DENSITY = 1500.0

# (field, whether 1 itself is excluded)
_FIELDS = (("pore_saturation", True), ("fiber_saturation", False))


def _checked(name: str, value, high_open: bool):
    """``value`` as a float or a {role: float} dict, each in [0, 1) or [0, 1]."""
    if isinstance(value, Mapping):
        out = {}
        for role, v in value.items():
            if role not in LAYER_ROLES:
                raise ValueError(f"InitialState.{name}: unknown layer {role!r}; "
                                 f"the layers are named {', '.join(LAYER_ROLES)}")
            check_range("InitialState", f"{name}[{role!r}]", v, 0.0, 1.0,
                        high_open=high_open)
            out[role] = float(v)
        return out
    check_range("InitialState", name, value, 0.0, 1.0, high_open=high_open)
    return float(value)


@dataclass(frozen=True)
class InitialState:
    """Pore and fiber saturations at t = 0, uniform or per layer.

    Parameters
    ----------
    pore_saturation : float or mapping of str to float
        S_p0 [-], in [0, 1) (a full pore space would have no capillary suction left
        to take liquid up): one value for every layer, or ``{"paper": …,
        "coating": …}`` (layers left out: 0).
    fiber_saturation : float or mapping of str to float
        S_f0 [-], in [0, 1]: one value for every layer with fibers, or per layer
        (a layer without fibers must have 0).
    """

    pore_saturation: float | Mapping[str, float] = 0.0
    fiber_saturation: float | Mapping[str, float] = 0.0

    def __post_init__(self) -> None:
        for name, high_open in _FIELDS:
            object.__setattr__(self, name, _checked(name, getattr(self, name), high_open))

    def __hash__(self) -> int:   # (a mapping is not hashable: hash its items)
        return hash(tuple(tuple(sorted(v.items())) if isinstance(v, dict) else v
                          for v in (self.pore_saturation, self.fiber_saturation)))

    @property
    def is_dry(self) -> bool:
        """True for the thesis' bone-dry start (every saturation 0)."""
        return all(self._of(name, role) == 0.0 for name, _ in _FIELDS for role in LAYER_ROLES)

    def _of(self, name: str, role: str) -> float:
        v = getattr(self, name)
        return v.get(role, 0.0) if isinstance(v, dict) else v

    def pore_saturation_of(self, role: str) -> float:
        """S_p0 of the layer ``role`` ("paper" or "coating") [-]."""
        return self._of("pore_saturation", role)

    def fiber_saturation_of(self, role: str, has_fibers: bool = True) -> float:
        """S_f0 of the layer ``role`` [-] (0 for a layer without fibers)."""
        return self._of("fiber_saturation", role) if has_fibers else 0.0

    def check_layers(self, layers, owner: str = "scene", domain: str = "sheet") -> None:
        """``ValueError`` unless this state fits ``layers`` (``(role, medium)`` pairs, as
        ``Sheet.layers``): a mapping names only layers that are there, a layer without
        fibers gets S_f0 = 0, and a uniform S_f0 > 0 needs a layer with fibers.
        ``domain`` names the solved domain in the messages ("sheet", or "strip": a
        wicking strip, one layer keyed "paper")."""
        present = {role: medium for role, medium in layers}
        for name, _ in _FIELDS:
            v = getattr(self, name)
            if isinstance(v, dict):
                for role in v:
                    if role not in present:
                        raise ValueError(f"{owner}.initial.{name} names the layer {role!r}, "
                                         f"which this {domain} does not have")
        sf = self.fiber_saturation
        if isinstance(sf, dict):
            for role, v in sf.items():
                if v > 0.0 and not present[role].has_fibers:
                    what = "strip" if domain == "strip" else role
                    raise ValueError(f"{owner}.initial.fiber_saturation[{role!r}] = {v!r}: "
                                     f"the {what} has no fibers (give 0)")
        elif sf > 0.0 and not any(m.has_fibers for m in present.values()):
            where = "the strip has no fibers" if domain == "strip" else (
                "no layer of this sheet has fibers")
            raise ValueError(f"{owner}.initial.fiber_saturation = {sf!r}: {where} (give 0)")


def fiber_saturation_from_moisture(medium, moisture_content: float, *,
                                   sheet_density: float | None = None,
                                   fiber_wall_density: float = FIBER_WALL_DENSITY,
                                   liquid_density: float = 1000.0) -> float:
    """The fiber saturation S_f [-] of a medium whose fibers hold ``moisture_content``
    g of liquid per g of dry fiber (e.g. conditioned paper at a lab's humidity).

    The fibers hold ``χ_f = φ_f (1 − φ_p) S_f`` liquid per sheet volume (eq. 2.3), of
    mass ``ρ_l χ_f``. The dry fiber mass per sheet volume is taken as

    * ``sheet_density`` [kg/m³] if given: the dry sheet's apparent density
      (grammage / thickness), all of it fiber;
    * else ``ρ_w (1 − φ_f)(1 − φ_p)``: the fibers fill the sheet's non-pore volume
      (1 − φ_p), of which a dry fiber's cell-wall material takes (1 − φ_f), the rest
      being the room the liquid takes up; ρ_w = ``fiber_wall_density`` (cellulose,
      1500 kg/m³). Swelling is neglected, as in the model.

    So ``S_f = X ρ_w (1 − φ_f)/(ρ_l φ_f)`` by default, ``X ρ_s/(ρ_l φ_f (1 − φ_p))``
    with ``sheet_density`` ρ_s. For MondiCF (φ_f = 0.164), 7 % moisture gives
    S_f = 0.535 by default; the largest moisture the fibers hold is
    ``ρ_l φ_f/(ρ_w (1 − φ_f))`` = 0.130781 g/g (S_f = 1; a moisture within 1e-6 of
    the largest, relative, gives S_f = 1, a larger one is refused).

    Parameters
    ----------
    medium : Medium
        A medium with fibers (φ_f > 0).
    moisture_content : float
        X [g/g], ≥ 0.
    sheet_density, fiber_wall_density, liquid_density : float
        ρ_s, ρ_w, ρ_l [kg/m³] (see above; ρ_l: the liquid in the fibers, water).

    Raises
    ------
    ValueError
        For a medium without fibers, a negative X, or an X beyond the fibers' capacity
        (the message gives the capacity to 6 significant digits).
    """
    check_range("fiber_saturation_from_moisture", "moisture_content", moisture_content,
                0.0, math.inf)
    check_range("fiber_saturation_from_moisture", "fiber_wall_density", fiber_wall_density,
                0.0, 1e5, low_open=True)
    check_range("fiber_saturation_from_moisture", "liquid_density", liquid_density,
                0.0, 1e5, low_open=True)
    phi_f, phi_p = medium.fiber_capacity, medium.porosity
    if not medium.has_fibers:
        raise ValueError(f"fiber_saturation_from_moisture: medium {medium.name or ''!r} has "
                         "no fibers (fiber_capacity and fiber_diffusivity must be > 0)")
    if sheet_density is None:
        dry_fiber = fiber_wall_density * (1.0 - phi_f) * (1.0 - phi_p)
    else:
        check_range("fiber_saturation_from_moisture", "sheet_density", sheet_density,
                    0.0, 1e5, low_open=True)
        dry_fiber = float(sheet_density)
    s_f = moisture_content * dry_fiber / (liquid_density * phi_f * (1.0 - phi_p))
    # within 1e-6 of the capacity is the capacity: the limit the message prints (6
    # significant digits) must itself be accepted
    if s_f > 1.0 + 1e-6:
        most = liquid_density * phi_f * (1.0 - phi_p) / dry_fiber
        raise ValueError(f"fiber_saturation_from_moisture: moisture_content = "
                         f"{moisture_content!r} g/g is more than the fibers of "
                         f"{medium.name or 'this medium'} hold ({most:.6g} g/g at S_f = 1)")
    return float(min(s_f, 1.0))
