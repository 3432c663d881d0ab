"""The thesis' media and liquids (tables 5.1–5.3), as ready-made parameter objects.

Vary them with :func:`dataclasses.replace`, e.g.
``replace(MONDI_CF, porosity=0.5)``.
"""

from __future__ import annotations

from ..text import brief
from .parameters import Liquid, Medium

__all__ = ["MONDI_CF", "MONDI_NF", "COATING", "DW", "ML1", "ML2", "ML3", "ML4",
           "PAPERS", "COATINGS", "LIQUIDS", "paper", "coating", "liquid"]

_PAPER_MECHANICS = dict(elastic_modulus=2.2e9, chi_E=0.16, hygro_coefficient=0.25)

MONDI_CF = Medium(thickness=89.4e-6, r_min=0.05e-6, r_max=2.05e-6, porosity=0.4518,
                  contact_angle_deg=65.0, fiber_capacity=0.164, fiber_half_thickness=5e-6,
                  fiber_diffusivity=0.4e-11, name="MondiCF", **_PAPER_MECHANICS)
"""MondiCF paper, 89.4 µm (thesis tables 5.1–5.2)."""
MONDI_NF = Medium(thickness=109e-6, r_min=0.5e-6, r_max=2.5e-6, porosity=0.4312,
                  contact_angle_deg=65.0, fiber_capacity=0.175, fiber_half_thickness=5e-6,
                  fiber_diffusivity=0.4e-11, name="MondiNF", **_PAPER_MECHANICS)
"""MondiNF paper, 109 µm (thesis tables 5.1–5.2)."""
COATING = Medium(thickness=15e-6, r_min=0.01e-6, r_max=0.1e-6, porosity=0.34,
                 contact_angle_deg=45.0, elastic_modulus=22e6, name="Coating")
"""The pigment coating, 15 µm per side (thesis table 5.1)."""

DW = Liquid(viscosity=0.89e-3, surface_tension=72e-3, name="DW", density=998.0)
"""Demineralised water (thesis table 5.3; density 998 kg/m³, water at 20 °C)."""
ML1 = Liquid(viscosity=7.2e-3, surface_tension=27.5e-3, name="ML1")
"""Model liquid 1 (thesis table 5.3)."""
ML2 = Liquid(viscosity=3.0e-3, surface_tension=26.8e-3, name="ML2")
"""Model liquid 2 (thesis table 5.3)."""
ML3 = Liquid(viscosity=7.9e-3, surface_tension=68.0e-3, name="ML3")
"""Model liquid 3 (thesis table 5.3)."""
ML4 = Liquid(viscosity=1.7e-3, surface_tension=70.5e-3, name="ML4")
"""Model liquid 4 (thesis table 5.3)."""

PAPERS = {m.name: m for m in (MONDI_CF, MONDI_NF)}
"""Paper presets by name."""
COATINGS = {m.name: m for m in (COATING,)}
"""Coating presets by name."""
LIQUIDS = {m.name: m for m in (DW, ML1, ML2, ML3, ML4)}
"""Liquid presets by name."""


def _lookup(table: dict, kind: str, name: str):
    for key, value in table.items():
        if key.lower() == str(name).lower():
            return value
    raise ValueError(f"unknown {kind} {brief(name)}; known: {', '.join(table)}")


def paper(name: str) -> Medium:
    """The paper preset called ``name`` (case-insensitive), e.g. ``"MondiCF"``."""
    return _lookup(PAPERS, "paper", name)


def coating(name: str) -> Medium:
    """The coating preset called ``name`` (case-insensitive), e.g. ``"Coating"``."""
    return _lookup(COATINGS, "coating", name)


def liquid(name: str) -> Liquid:
    """The liquid preset called ``name`` (case-insensitive), e.g. ``"ML4"``."""
    return _lookup(LIQUIDS, "liquid", name)
