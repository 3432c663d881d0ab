"""What is simulated, as pure data: parameters, presets, scenes and their serialisation.

* :mod:`~mol_paper.problem.parameters` — :class:`Medium`, :class:`Liquid`, :class:`Sheet`
  (frozen dataclasses checked on construction, :func:`check_range`);
* :mod:`~mol_paper.problem.presets` — the thesis' papers, coating and liquids;
* :mod:`~mol_paper.problem.initial` — :class:`InitialState`, the state a scene starts
  from, and :func:`fiber_saturation_from_moisture`;
* :mod:`~mol_paper.problem.scenes` — :class:`Bath`, :class:`Dose`, :class:`Scene`,
  :class:`Immersion`, :class:`CurlTest`, :class:`Wicking` and the scene registry
  :data:`SCENE_TYPES`;
* :mod:`~mol_paper.problem.serialise` — scenes as plain data and JSON, and back.

Nothing here grids, integrates or needs SUNDIALS; the names are imported on first use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import exports

_TABLE = {"Medium": "parameters", "Liquid": "parameters", "Sheet": "parameters",
          "check_range": "validation", "Bath": "scenes", "Dose": "scenes",
          "Scene": "scenes", "Immersion": "scenes", "CurlTest": "scenes",
          "Wicking": "scenes",
          "SCENE_TYPES": "scenes", "scene_type": "scenes", "scene_to_dict": "serialise",
          "scene_from_dict": "serialise", "InitialState": "initial",
          "fiber_saturation_from_moisture": "initial"}
__all__ = ["Medium", "Liquid", "Sheet", "check_range", "Bath", "Dose", "Scene", "Immersion",
           "CurlTest", "Wicking", "SCENE_TYPES", "scene_type", "scene_to_dict",
           "scene_from_dict", "InitialState", "fiber_saturation_from_moisture"]
__getattr__, __dir__ = exports(__name__, _TABLE)

if TYPE_CHECKING:
    from .initial import InitialState, fiber_saturation_from_moisture
    from .parameters import Liquid, Medium, Sheet
    from .scenes import SCENE_TYPES, Bath, CurlTest, Dose, Immersion, Scene, Wicking, scene_type
    from .serialise import scene_from_dict, scene_to_dict
    from .validation import check_range
