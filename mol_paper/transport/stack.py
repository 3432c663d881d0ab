"""The layer stack a scene needs: which layers, where, and with which laws.

Builds the solved domain from a scene: the whole thickness, or its bottom half
with a no-flow mid-plane when the scene is symmetric ("model only what the
scene requires").
"""

from __future__ import annotations

from dataclasses import dataclass

from ..laws.hydraulics import medium_law
from ..laws.regularisation import DEFAULT_SMOOTHING, DEFAULT_STORAGE, RegularisedLaw
from ..problem.parameters import Medium

__all__ = ["Layer", "LayerStack"]


@dataclass(frozen=True)
class Layer:
    """One layer of the solved domain.

    Parameters
    ----------
    role : str
        ``"paper"`` or ``"coating"``.
    medium : Medium
        Its material.
    retention : RegularisedLaw
        Its retention/permeability law for the scene's liquid, in the
        generalised saturation (:func:`~mol_paper.laws.hydraulics.medium_law`: the
        linear law or ``medium.retention``'s, with the medium's K_sat and residual
        saturation).
    z_bottom, z_top : float
        Its extent in the sheet coordinate (0 at the bottom face) [m].
    """

    role: str
    medium: Medium
    retention: RegularisedLaw
    z_bottom: float
    z_top: float

    @property
    def thickness(self) -> float:
        return self.z_top - self.z_bottom

    @property
    def has_fibers(self) -> bool:
        return self.medium.has_fibers


@dataclass(frozen=True)
class LayerStack:
    """The solved domain: its layers bottom-up, and whether it is a mirrored half."""

    layers: tuple[Layer, ...]
    sheet_thickness: float
    mirrored: bool

    @classmethod
    def of(cls, scene, saturated_storage: float = DEFAULT_STORAGE,
           smoothing: float = DEFAULT_SMOOTHING) -> "LayerStack":
        sheet, liquid = scene.sheet, scene.liquid
        mirrored = scene.is_symmetric
        height = sheet.thickness
        end = 0.5 * height if mirrored else height
        layers, z = [], 0.0
        for role, medium in sheet.layers:
            top = min(z + medium.thickness, end)
            law = RegularisedLaw(medium_law(medium, liquid), saturated_storage, smoothing)
            layers.append(Layer(role, medium, law, z, top))
            z += medium.thickness
            if z >= end * (1 - 1e-12):
                break
        return cls(tuple(layers), height, mirrored)
