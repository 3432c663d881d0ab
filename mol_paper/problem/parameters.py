"""Material and liquid parameters (thesis tables 5.1–5.3), as frozen dataclasses.

Everything is SI; angles are in degrees and carry ``_deg`` in their name.
Every field is checked on construction and a bad value raises ``ValueError``
naming the field, its value and the allowed range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

from ..text import brief
from .validation import check_range as _check

if TYPE_CHECKING:   # annotations only: mol_paper.laws builds on this package
    from ..laws import BrooksCorey, VanGenuchten

__all__ = ["Medium", "Liquid", "Sheet", "CoatedSides", "COATED_SIDES", "MEDIUM_UNITS",
           "LIQUID_UNITS"]

CoatedSides = Literal["none", "top", "bottom", "both"]
#: the allowed values of :attr:`Sheet.coated_sides`
COATED_SIDES = ("none", "top", "bottom", "both")


@dataclass(frozen=True)
class Medium:
    """A porous layer: paper (pores and fibers) or coating (pores only).

    Parameters
    ----------
    thickness : float
        Layer thickness H [m].
    r_min, r_max : float or None
        Smallest and largest pore radius of the linear retention model (eq. 2.8) [m].
        With another ``retention`` law they still give K_sat (eq. D.12, unless
        ``permeability`` is given), the fibers' wetted area (eq. 2.21) and van
        Genuchten's default air entry (r_max). Both None: a medium given by its
        hydraulic properties (:meth:`from_hydraulics`), which then needs
        ``permeability`` and ``retention`` and has no fibers.
    porosity : float
        Pore volume fraction φ_p [-], in (0, 1).
    contact_angle_deg : float
        Contact angle θ of the liquid on this medium [°], in [0, 90).
        θ ≥ 90° means no spontaneous imbibition and is refused.
    fiber_capacity : float
        Fiber storage capacity φ_f [-] (liquid volume per fiber volume at
        saturation). 0 means no fibers.
    fiber_half_thickness : float
        Fiber wall (half) thickness d [m] (eq. 2.14).
    fiber_diffusivity : float
        Fiber diffusivity D [m²/s]; 0 means no fiber uptake.
    c_perm : float
        Permeability scaling factor of the tube-bundle model (eq. 2.13) [-].
    elastic_modulus : float
        Dry elastic modulus E0 [Pa] (eq. 2.25).
    chi_E : float
        Moisture content at which the modulus would vanish [-] (eq. 2.25).
    hygro_coefficient : float
        Hygro-expansion coefficient β [-] (eq. 2.23).
    name : str
        Label used in plots and tables.
    retention : BrooksCorey, VanGenuchten or None
        The retention and permeability law of the pores
        (:mod:`mol_paper.laws`). None (default): the thesis' linear model
        (eq. 2.9–2.13) from r_min and r_max. Whatever the law, K_sat is
        ``permeability`` or the linear model's (eq. D.12, as in the thesis) and the
        fibers' wetted area keeps eq. 2.21 in S_p with r_min, r_max.
    residual_saturation : float
        Residual pore saturation S_r [-], in [0, 1): liquid below it does not move;
        the retention law is read in the effective saturation
        S_e = (S_p − S_r)/(1 − S_r) and the relative permeability is K_r(S_e)
        (:mod:`mol_paper.laws.hydraulics`). 0 (default): the thesis' model.
    permeability : float or None
        Intrinsic (saturated) permeability k = K_p(S_p = 1) [m²], in (0, 1e-3], e.g.
        from a permeameter; it replaces eq. D.12 with c_perm (the linear law keeps
        its shape, scaled to k). None (default): eq. D.12.
    """

    thickness: float
    r_min: float | None
    r_max: float | None
    porosity: float
    contact_angle_deg: float
    fiber_capacity: float = 0.0
    fiber_half_thickness: float = 5e-6
    fiber_diffusivity: float = 0.0
    c_perm: float = 600.0
    elastic_modulus: float = 1e9
    chi_E: float = math.inf
    hygro_coefficient: float = 0.0
    name: str = ""
    retention: BrooksCorey | VanGenuchten | None = None
    residual_saturation: float = 0.0
    permeability: float | None = None

    def __post_init__(self) -> None:
        o = "Medium"
        _check(o, "thickness", self.thickness, 0.0, 1.0, low_open=True)
        if self.r_min is None or self.r_max is None:
            self._check_without_radii()
        else:
            _check(o, "r_min", self.r_min, 0.0, 1e-2, low_open=True)
            _check(o, "r_max", self.r_max, 0.0, 1e-2, low_open=True)
            if not self.r_min < self.r_max:
                raise ValueError(f"Medium.r_min = {self.r_min!r} must be smaller than "
                                 f"Medium.r_max = {self.r_max!r}")
        _check(o, "residual_saturation", self.residual_saturation, 0.0, 1.0, high_open=True)
        if self.permeability is not None:
            _check(o, "permeability", self.permeability, 0.0, 1e-3, low_open=True)
        _check(o, "porosity", self.porosity, 0.0, 1.0, low_open=True, high_open=True)
        _check(o, "contact_angle_deg", self.contact_angle_deg, 0.0, 90.0, high_open=True)
        _check(o, "fiber_capacity", self.fiber_capacity, 0.0, 1.0)
        _check(o, "fiber_half_thickness", self.fiber_half_thickness, 0.0, 1e-2, low_open=True)
        _check(o, "fiber_diffusivity", self.fiber_diffusivity, 0.0, 1e-3)
        _check(o, "c_perm", self.c_perm, 0.0, 1e12, low_open=True)
        _check(o, "elastic_modulus", self.elastic_modulus, 0.0, 1e13, low_open=True)
        _check(o, "chi_E", self.chi_E, 0.0, math.inf, low_open=True)
        _check(o, "hygro_coefficient", self.hygro_coefficient, 0.0, 10.0)
        if not isinstance(self.name, str):
            raise ValueError(f"Medium.name = {self.name!r} must be a string")
        if self.retention is not None:
            from ..laws import BrooksCorey, VanGenuchten
            if not isinstance(self.retention, (BrooksCorey, VanGenuchten)):
                raise ValueError(f"Medium.retention = {self.retention!r} must be None, "
                                 "a BrooksCorey or a VanGenuchten")
            law = self.retention
            if (isinstance(law, VanGenuchten) and law.n < 2.0 and self.r_max is None
                    and law.air_entry_pressure is None and law.air_entry_radius is None):
                # refused here, where it is first known that no r_max supplies the air
                # entry (VanGenuchten.air_entry would refuse it only when a run builds it)
                raise ValueError(
                    f"Medium.retention = VanGenuchten(n = {law.n!r}) in a medium without "
                    "tube-bundle radii has no air entry, which n < 2 needs (the Mualem "
                    "permeability's slope is infinite at saturation): give "
                    "VanGenuchten(..., air_entry_pressure=h_s) [Pa], as small as wanted "
                    "(e.g. 1e-3), or air_entry_radius= [m]; or n ≥ 2")

    def _check_without_radii(self) -> None:
        """A medium without tube-bundle radii: both None, a law and k given, no fibers."""
        if (self.r_min is None) != (self.r_max is None):
            raise ValueError(f"Medium.r_min = {self.r_min!r} and Medium.r_max = "
                             f"{self.r_max!r}: give both pore radii or neither")
        missing = [n for n in ("retention", "permeability") if getattr(self, n) is None]
        if missing:
            raise ValueError(f"Medium without pore radii (r_min = r_max = None) needs "
                             f"{' and '.join(missing)}: its law and K_sat cannot come from the "
                             "tube bundle (see Medium.from_hydraulics)")
        if self.has_fibers:
            raise ValueError("Medium without pore radii (r_min = r_max = None) cannot have "
                             "fibers: their wetted area (eq. 2.21) needs r_min and r_max")

    @classmethod
    def from_hydraulics(cls, thickness: float, porosity: float, permeability: float,
                        retention: BrooksCorey | VanGenuchten,
                        residual_saturation: float = 0.0, *, contact_angle_deg: float = 0.0,
                        r_min: float | None = None, r_max: float | None = None,
                        **kwargs) -> Medium:
        """A medium given by its hydraulic properties, without tube-bundle radii (a
        nitrocellulose membrane, filter paper, a soil column).

        Parameters
        ----------
        thickness : float
            Layer thickness (or strip length's medium depth) H [m].
        porosity : float
            φ_p [-], in (0, 1).
        permeability : float
            Intrinsic permeability k [m²] (K_p at S_p = 1).
        retention : BrooksCorey or VanGenuchten
            The retention law, best in pressure units (``VanGenuchten(alpha=…, n=…)``
            [1/Pa], ``BrooksCorey(bubbling_pressure=…, lambda_=…)`` [Pa]); van Genuchten
            with n < 2 needs an ``air_entry_pressure``.
        residual_saturation : float
            S_r [-], in [0, 1).
        contact_angle_deg : float
            θ [°]; only the radius forms of a law read it (default 0).
        r_min, r_max : float or None
            Pore radii [m], needed only for fibers (their wetted area, eq. 2.21).
        **kwargs
            Any other :class:`Medium` field (``name``, mechanics, fibers with radii).
        """
        return cls(thickness, r_min, r_max, porosity, contact_angle_deg, retention=retention,
                   residual_saturation=residual_saturation, permeability=permeability,
                   **kwargs)

    @property
    def has_fibers(self) -> bool:
        """True if the medium takes liquid up into fibers (φ_f > 0 and D > 0)."""
        return self.fiber_capacity > 0.0 and self.fiber_diffusivity > 0.0

    @property
    def fiber_volume_fraction(self) -> float:
        """Liquid volume the fibers hold at saturation per sheet volume, φ_f (1 − φ_p) [-]."""
        return self.fiber_capacity * (1.0 - self.porosity) if self.has_fibers else 0.0

    @property
    def liquid_capacity(self) -> float:
        """Liquid volume per sheet volume at full saturation, pores and fibers [-]."""
        return self.porosity + self.fiber_volume_fraction


@dataclass(frozen=True)
class Liquid:
    """A Newtonian liquid.

    Parameters
    ----------
    viscosity : float
        Dynamic viscosity η [Pa s].
    surface_tension : float
        Surface tension γ [N/m].
    name : str
        Label.
    density : float
        Density ρ [kg/m³], in (0, 1e5] (gravity's ρ g in an inclined wicking strip; and the
        moisture recipe of :func:`~mol_paper.problem.initial.fiber_saturation_from_moisture`).
        Default 1000.
    """

    viscosity: float
    surface_tension: float
    name: str = ""
    density: float = 1000.0

    def __post_init__(self) -> None:
        _check("Liquid", "viscosity", self.viscosity, 0.0, 1e6, low_open=True)
        _check("Liquid", "surface_tension", self.surface_tension, 0.0, 10.0, low_open=True)
        _check("Liquid", "density", self.density, 0.0, 1e5, low_open=True)


#: unit of each numeric :class:`Medium` field (for tables and axis labels)
MEDIUM_UNITS = {"thickness": "m", "r_min": "m", "r_max": "m", "porosity": "-",
                "contact_angle_deg": "°", "fiber_capacity": "-", "fiber_half_thickness": "m",
                "fiber_diffusivity": "m²/s", "c_perm": "-", "elastic_modulus": "Pa",
                "chi_E": "-", "hygro_coefficient": "-", "residual_saturation": "-",
                "permeability": "m²"}
#: unit of each numeric :class:`Liquid` field
LIQUID_UNITS = {"viscosity": "Pa s", "surface_tension": "N/m", "density": "kg/m³"}


@dataclass(frozen=True)
class Sheet:
    """A stack ``coating | paper | coating`` through the thickness.

    The sheet coordinate z runs from the bottom face (z = 0) to the top face
    (z = ``thickness``); :attr:`layers` lists the layers in that order.

    Parameters
    ----------
    paper : Medium
        The base sheet.
    coating : Medium or None
        The coating medium (used on the sides named by ``coated_sides``).
    coated_sides : {"none", "top", "bottom", "both"} or None
        Which faces carry a coating layer: ``"top"`` the face at z = thickness
        (layers paper, coating), ``"bottom"`` the face at z = 0 (coating, paper),
        the mirror image of ``"top"``. None (not given) is ``"none"`` without a
        coating; with a coating it is refused, as no face is the obvious one:
        ``Sheet(paper, coating)`` raises ``ValueError``, say which faces. An explicit
        ``"none"`` keeps a coating medium that no face carries (what
        ``dataclasses.replace(sheet, coated_sides="none")`` and a study varying the
        coated sides of a coated sheet need); ``"top"``, ``"bottom"`` and ``"both"``
        need a coating.

    Raises
    ------
    ValueError
        A ``paper`` that is not a Medium, a ``coating`` that is neither None nor a
        Medium, an unknown ``coated_sides``, a coating without ``coated_sides``, a
        coated side without a coating, or a coating with fibers (``has_fibers``: a
        coating layer has pores only; without fibers it neither swells nor softens, so
        its modulus is its ``elastic_modulus``).
    """

    paper: Medium
    coating: Medium | None = None
    coated_sides: CoatedSides | None = None
    _layers: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.paper, Medium):
            raise ValueError(f"Sheet.paper = {brief(self.paper)} must be a Medium")
        if self.coating is not None and not isinstance(self.coating, Medium):
            raise ValueError(f"Sheet.coating = {brief(self.coating)} must be a Medium or None "
                             "(a preset by name: mol_paper.presets.coating(name))")
        if self.coating is not None:
            self._check_coating()
        if self.coated_sides is None:
            if self.coating is not None:   # which faces? none is the obvious one
                what = f"Medium {self.coating.name!r}" if self.coating.name else "a Medium"
                raise ValueError(
                    f"Sheet.coated_sides = None (not given) with a coating ({what}): pass "
                    "coated_sides='top', 'bottom' or 'both' to coat those faces, or "
                    "'none' for an uncoated sheet (the coating medium then unused)")
            object.__setattr__(self, "coated_sides", "none")
        if self.coated_sides not in COATED_SIDES:
            raise ValueError(f"Sheet.coated_sides = {self.coated_sides!r} must be one of "
                             f"{', '.join(map(repr, COATED_SIDES))}")
        if self.coated_sides != "none" and self.coating is None:
            raise ValueError(
                f"Sheet.coating = None must be a Medium when coated_sides = "
                f"{self.coated_sides!r}: pass coating= (e.g. mol_paper.presets.COATING), "
                "or coated_sides='none' for an uncoated sheet")
        if self.coated_sides == "none":
            layers = (("paper", self.paper),)
        elif self.coated_sides == "top":
            layers = (("paper", self.paper), ("coating", self.coating))
        elif self.coated_sides == "bottom":
            layers = (("coating", self.coating), ("paper", self.paper))
        else:
            layers = (("coating", self.coating), ("paper", self.paper), ("coating", self.coating))
        object.__setattr__(self, "_layers", layers)

    def _check_coating(self) -> None:
        """A coating layer has pores only: a coating medium with fibers is refused (the
        model has no fibers in a coating, nor their swelling)."""
        c = self.coating
        if c.has_fibers:
            what = f"Medium {c.name!r}" if c.name else "a Medium"
            raise ValueError(
                f"Sheet.coating = {what} has fibers (fiber_capacity = {c.fiber_capacity!r}, "
                f"fiber_diffusivity = {c.fiber_diffusivity!r}): a coating layer has pores "
                "only, and the model has no fibers in it; give fiber_capacity=0 or "
                "fiber_diffusivity=0")

    @property
    def layers(self) -> tuple[tuple[str, Medium], ...]:
        """The layers from the bottom face upwards, as ``(role, medium)`` pairs."""
        return self._layers

    @property
    def thickness(self) -> float:
        """Total thickness [m]."""
        return sum(m.thickness for _, m in self._layers)

    @property
    def is_symmetric(self) -> bool:
        """True if the stack is its own mirror image about the mid-plane."""
        return self.coated_sides in ("none", "both")
