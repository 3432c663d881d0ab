"""Scenes: what is simulated (sheet, liquid, and which faces are in contact with liquid when).

A scene only says *what*; where (the grid) and when (the integrator) are
decided elsewhere.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from .parameters import Liquid, Sheet

__all__ = ["Immersion", "Scene", "Face"]

Face = Literal["bottom", "top"]


@dataclass(frozen=True)
class Immersion:
    """Immersion test (thesis §4.1): both faces in liquid (p_c = 0) for all time.

    A symmetric sheet is solved on its bottom half with a no-flow mid-plane and
    mirrored; a sheet coated on the top only is solved over its whole thickness.
    """

    sheet: Sheet
    liquid: Liquid
    exploit_symmetry: bool = True  #: solve half of a symmetric sheet (False: whole thickness)

    def __post_init__(self) -> None:
        if not isinstance(self.sheet, Sheet):
            raise ValueError(f"Immersion.sheet = {self.sheet!r} must be a Sheet")
        if not isinstance(self.liquid, Liquid):
            raise ValueError(f"Immersion.liquid = {self.liquid!r} must be a Liquid")

    @property
    def wetted_faces(self) -> tuple[Face, ...]:
        """Faces held at p_c = 0."""
        return ("bottom", "top")

    @property
    def is_symmetric(self) -> bool:
        """True if the half domain is solved: the scene is mirror-symmetric about the
        mid-plane and ``exploit_symmetry`` is set."""
        return self.exploit_symmetry and self.sheet.is_symmetric


Scene = Immersion
