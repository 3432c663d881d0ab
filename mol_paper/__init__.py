"""mol_paper: ink penetration, fiber uptake and hygro-expansion of plain and coated paper.

Method of lines: a finite-volume semi-discretisation of the layered pore–fiber
model (thesis ch. 2–3) integrated by SUNDIALS IDA (scikit-sundae), followed by the
hygro-elastic equilibrium of the sheet (mean strain and curvature, thesis §2.4).
SI units throughout (angles in degrees, named ``*_deg``). ::

    import mol_paper as mp
    from mol_paper import presets as P
    sol = mp.simulate(mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW), 10.0)
    sol.mean_fiber_saturation()[-1], sol.strain[-1]

Map of the API
--------------
Parameters (frozen dataclasses, checked on construction)
    :class:`Medium` (a paper or coating layer), :class:`Liquid`, :class:`Sheet`
    (coating | paper | coating); :mod:`presets` (MONDI_CF, MONDI_NF, COATING; DW,
    ML1–ML4; ``presets.paper("MondiCF")`` …); retention laws per layer
    :class:`BrooksCorey`, :class:`VanGenuchten` (default: the thesis' linear law);
    ``Medium.from_hydraulics`` for a medium given by k, a law and S_r.
Scenes (what happens at the faces)
    :class:`Immersion` (both faces in a bath), :class:`CurlTest` (a dose on one
    face), :class:`Scene` of :class:`Bath` and :class:`Dose` conditions (e.g. duplex;
    :class:`DoseOverflowWarning` for doses beyond what the sheet holds),
    :class:`Wicking` (a strip dipped at one end: lateral flow, capillary rise); each
    from its ``initial`` :class:`InitialState` (default dry;
    :func:`fiber_saturation_from_moisture` for conditioned paper).
Running
    :func:`simulate` (scene, t_end → :class:`Solution`; raises :class:`SolverError`
    with the partial solution); integrators :class:`IDA` (default) and
    :class:`BackwardEuler`; :class:`Mesh`; :class:`TransportOptions` (model choices).
Results
    :class:`Solution`: t, z, layer, pore/fiber saturation and capillary pressure
    profiles, absorbed volume, mass balance, strain, curvature, events, stats;
    :mod:`quantities` (penetration time, fiber times, curl extremes …).
Mechanics
    :func:`sheet_response` (strain and curvature of any S_f profile),
    :func:`sheet_properties`, :func:`laminate`; :mod:`mechanics` for the laws
    (:class:`ModulusFloorWarning` where a wet modulus would reach zero).
Files
    :func:`save` / :meth:`Solution.save` (``.nc`` NetCDF, ``.csv`` time series),
    :func:`load`, :func:`save_csv`; :mod:`io` (layout, ``io.SAVE_SUFFIXES``).
Studies
    :func:`sweep` (product or zip of dotted parameter paths, parallel, resumable
    JSON-lines file) → :class:`SweepResult` of :class:`CaseRecord`.
Data
    :func:`read_measured`, :class:`Measurement`, :func:`misfit` (RMS in log time);
    :func:`read_mip_csv`, :func:`fit_retention` (MIP → retention law);
    :func:`calibrate` → :class:`CalibrationResult`.
Figures
    :mod:`mol_paper.plots` (thesis figure types 6.1–6.12, sweeps, measured data).
Command line
    ``mol-paper run | sweep | presets`` (:mod:`mol_paper.cli`); ``python -m
    mol_paper`` runs the main job.

Layout
------
:mod:`mol_paper.problem` (what is simulated: parameters, presets, scenes, their
serialisation), :mod:`mol_paper.laws`, :mod:`mol_paper.transport` and the integrators (how),
:mod:`mol_paper.simulate`, :mod:`mol_paper.solution`, :mod:`mol_paper.mechanics`,
:mod:`mol_paper.analysis` (quantities, measured data, fitting, calibration),
:mod:`mol_paper.studies` (parameter paths, sweeps), :mod:`mol_paper.io`,
:mod:`mol_paper.plots`, :mod:`mol_paper.cli`. The names above are imported on first
use, so that ``import mol_paper`` is quick and the modules that do not integrate
(problem, laws, mechanics) work without SUNDIALS installed.
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import TYPE_CHECKING

from ._compat import MovedModuleFinder

__version__ = "0.1.0"

# public name → the module that defines it (a module itself where the name is one)
_LAZY = {
    "CalibrationResult": "analysis.calibration", "calibrate": "analysis.calibration",
    "TransportOptions": "transport.options",
    "fit_retention": "analysis.fitting", "read_mip_csv": "analysis.fitting",
    "IDA": "integrate", "BackwardEuler": "integrate",
    "load": "io", "save": "io", "save_csv": "io",
    "BrooksCorey": "laws", "VanGenuchten": "laws",
    "Measurement": "analysis.measured", "misfit": "analysis.measured",
    "read_measured": "analysis.measured",
    "ModulusFloorWarning": "mechanics", "laminate": "mechanics",
    "sheet_properties": "mechanics", "sheet_response": "mechanics",
    "Mesh": "transport.mesh",
    "Liquid": "problem.parameters", "Medium": "problem.parameters",
    "Sheet": "problem.parameters",
    "InitialState": "problem.initial", "fiber_saturation_from_moisture": "problem.initial",
    "Bath": "problem.scenes", "CurlTest": "problem.scenes", "Dose": "problem.scenes",
    "Immersion": "problem.scenes", "Scene": "problem.scenes", "Wicking": "problem.scenes",
    "DoseOverflowWarning": "problem.scenes",
    "simulate": "simulate",
    "Solution": "solution", "SolverError": "solution",
    "CaseRecord": "studies.sweep", "SweepResult": "studies.sweep", "sweep": "studies.sweep",
}
# the submodules that were attributes of the package when it imported them all eagerly
_MODULES = {"io": "io", "mechanics": "mechanics", "plots": "plots", "presets": "problem.presets",
            "quantities": "analysis.quantities", "scenes": "problem.scenes",
            "parameters": "problem.parameters", "calibration": "analysis.calibration",
            "fitting": "analysis.fitting", "measured": "analysis.measured",
            "discretisation": "transport.dae", "integrators": "integrate", "laws": "laws",
            "integrate": "integrate",
            "mesh": "transport.mesh", "solution": "solution",
            "stack": "transport.stack", "transport": "transport"}

__all__ = ["presets", "Medium", "Liquid", "Sheet", "Immersion", "CurlTest", "Scene",
           "Wicking", "Bath",
           "Dose", "simulate", "Solution", "SolverError", "IDA", "BackwardEuler", "Mesh",
           "TransportOptions", "mechanics", "laminate", "sheet_response", "sheet_properties",
           "ModulusFloorWarning", "DoseOverflowWarning", "io", "quantities", "load", "save",
           "save_csv", "sweep",
           "SweepResult", "CaseRecord", "read_measured", "Measurement", "misfit",
           "BrooksCorey", "VanGenuchten", "fit_retention", "read_mip_csv", "calibrate",
           "CalibrationResult", "InitialState", "fiber_saturation_from_moisture",
           "__version__"]


def __getattr__(name: str):
    """Import a public name on first use (PEP 562) and keep it on the package."""
    if name in _MODULES:
        value = importlib.import_module(f"{__name__}.{_MODULES[name]}")
    elif name in _LAZY:
        value = getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__) | set(_MODULES))


class _Package(types.ModuleType):
    """The package's module type: the import system binds every loaded submodule on
    its package, and the submodule ``mol_paper.simulate`` (or the deprecated alias
    ``mol_paper.sweep``) must not hide the function of the same name."""

    def __setattr__(self, name, value):
        if name in _LAZY and isinstance(value, types.ModuleType):
            return   # a function or class name is never bound to a module
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
if not any(isinstance(f, MovedModuleFinder) for f in sys.meta_path):
    # the old module paths, deprecated; first, so that a stale file left at an old path
    # (an earlier install, an editable install of an older checkout) cannot shadow it
    sys.meta_path.insert(0, MovedModuleFinder())

if TYPE_CHECKING:   # the same names, visible to type checkers, IDEs and doc tools
    from . import integrate, io, laws, mechanics, solution, transport  # noqa: F401
    from .analysis import calibration, fitting, measured, quantities  # noqa: F401
    from .analysis.calibration import CalibrationResult, calibrate
    from .analysis.fitting import fit_retention, read_mip_csv
    from .analysis.measured import Measurement, misfit, read_measured
    from .integrate import IDA, BackwardEuler
    from .io import load, save, save_csv
    from .laws import BrooksCorey, VanGenuchten
    from .mechanics import ModulusFloorWarning, laminate, sheet_properties, sheet_response
    from .problem import parameters, presets, scenes  # noqa: F401
    from .problem.initial import InitialState, fiber_saturation_from_moisture
    from .problem.parameters import Liquid, Medium, Sheet
    from .problem.scenes import Bath, CurlTest, Dose, DoseOverflowWarning, Immersion, Scene, Wicking
    from .simulate import simulate
    from .solution import Solution, SolverError
    from .studies.sweep import CaseRecord, SweepResult, sweep
    from .transport import dae as discretisation  # noqa: F401
    from .transport import mesh, stack  # noqa: F401
    from .transport.mesh import Mesh
    from .transport.options import TransportOptions
