"""Deprecated module paths: the old flat module names, kept working for one release.

``import mol_paper.sweep`` (and the others in :data:`MOVED`) gives the module at its
new place with a ``DeprecationWarning``. The aliases are made by an import finder, not
by files at the old paths, so that version control sees the modules as moved.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import warnings

__all__ = ["MOVED", "MovedModuleFinder"]

#: old module path → the module it moved to
MOVED = {f"mol_paper.{old}": f"mol_paper.{new}" for old, new in {
    "parameters": "problem.parameters", "presets": "problem.presets",
    "scenes": "problem.scenes", "quantities": "analysis.quantities",
    "measured": "analysis.measured", "fitting": "analysis.fitting",
    "calibration": "analysis.calibration", "sweep": "studies.sweep",
    "discretisation": "transport.dae", "mesh": "transport.mesh",
    "stack": "transport.stack", "integrators": "integrate",
    "similarity": "analysis.similarity"}.items()}


class _Alias(importlib.abc.Loader):
    """Loads an old path as the new module itself (same object: names, and a
    monkeypatch of one, are shared)."""

    def __init__(self, new: str):
        self.new = new

    def create_module(self, spec):
        warnings.warn(f"{spec.name} is deprecated: import {self.new} instead (the old "
                      "path will be removed in the next release)", DeprecationWarning,
                      stacklevel=2)
        module = importlib.import_module(self.new)
        self.spec = module.__spec__
        return module

    def exec_module(self, module) -> None:
        module.__spec__ = self.spec   # the import system set the alias' spec on it


class MovedModuleFinder(importlib.abc.MetaPathFinder):
    """Finds the old module paths of :data:`MOVED` (installed by ``mol_paper``)."""

    def find_spec(self, fullname, path=None, target=None):
        if fullname not in MOVED:
            return None
        return importlib.machinery.ModuleSpec(fullname, _Alias(MOVED[fullname]))
