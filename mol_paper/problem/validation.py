"""Range checks of parameter values, shared by every frozen parameter dataclass.

A bad value raises ``ValueError`` naming the owner, the field, the value and the
allowed range (``Medium.porosity = 1.2 is outside the allowed range (0.0, 1.0)``).
"""

from __future__ import annotations

import math

__all__ = ["check_range"]


def check_range(owner: str, name: str, value: float, low: float, high: float,
                *, low_open: bool = False, high_open: bool = False) -> None:
    """Raise ``ValueError`` unless ``low (<|<=) value (<|<=) high``.

    Parameters
    ----------
    owner, name : str
        The class and the field, as the message names them (``"Medium"``, ``"porosity"``).
    value : float
        The value to check; a bool or a non-number is refused.
    low, high : float
        The bounds of the allowed range, in the field's unit.
    low_open, high_open : bool
        Exclude the bound (``(`` / ``)`` in the message) instead of including it.
    """
    lb = "(" if low_open else "["
    hb = ")" if high_open else "]"
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        raise ValueError(f"{owner}.{name} = {value!r} is not a number (allowed range "
                         f"{lb}{low}, {high}{hb})")
    ok = not math.isnan(value) and (value > low if low_open else value >= low) and (
        value < high if high_open else value <= high)
    if not ok:
        raise ValueError(
            f"{owner}.{name} = {value!r} is outside the allowed range {lb}{low}, {high}{hb}")
