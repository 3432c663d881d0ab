"""Node placement through the layer stack."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Mesh"]


@dataclass(frozen=True)
class Mesh:
    """Non-uniform 1-D mesh settings.

    Parameters
    ----------
    n_nodes : int
        Number of nodes in the solved domain (≥ 3 per layer are always kept).
    grading : float
        In [0, 1). Each layer maps a uniform ξ in [0, 1] to
        ``z = ξ − grading sin(2πξ)/(2π)``: the spacing is ``1 − grading`` times
        the uniform one at both ends of every layer (the wetted faces and the
        interfaces, where the fronts are steepest) and ``1 + grading`` times it
        in the middle. The spacing varies smoothly, which keeps the
        finite-volume scheme second order. 0 gives a uniform mesh.
    """

    n_nodes: int = 200
    grading: float = 0.8

    def __post_init__(self) -> None:
        if not isinstance(self.n_nodes, (int, np.integer)) or self.n_nodes < 4:
            raise ValueError(f"Mesh.n_nodes = {self.n_nodes!r} must be an integer ≥ 4")
        number = isinstance(self.grading, (int, float, np.integer, np.floating)) and \
            not isinstance(self.grading, bool)
        if not (number and 0.0 <= self.grading < 1.0):
            raise ValueError(f"Mesh.grading = {self.grading!r} is outside the allowed range [0, 1)")

    def layer_nodes(self, thicknesses) -> list[np.ndarray]:
        """Node positions per layer, each from 0 to the layer's thickness [m].

        Elements are shared out in proportion to thickness, at least 2 per layer.
        Consecutive layers share their interface node (it appears in both arrays).
        """
        h = np.asarray(thicknesses, dtype=float)
        n_elements = self.n_nodes - 1
        share = np.maximum(2, np.round(n_elements * h / h.sum()).astype(int))
        out = []
        for thickness, n in zip(h, share, strict=False):
            xi = np.linspace(0.0, 1.0, n + 1)
            out.append(thickness * (xi - self.grading * np.sin(2 * np.pi * xi) / (2 * np.pi)))
        return out
