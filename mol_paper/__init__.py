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
    :class:`BrooksCorey`, :class:`VanGenuchten` (default: the thesis' linear law).
Scenes (what happens at the faces)
    :class:`Immersion` (both faces in a bath), :class:`CurlTest` (a dose on one
    face), :class:`Scene` of :class:`Bath` and :class:`Dose` conditions (e.g. duplex).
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
"""

from . import io, mechanics, presets, quantities
from .calibration import CalibrationResult, calibrate
from .fitting import fit_retention, read_mip_csv
from .integrators import IDA, BackwardEuler
from .io import load, save, save_csv
from .laws import BrooksCorey, VanGenuchten
from .measured import Measurement, misfit, read_measured
from .mechanics import ModulusFloorWarning, laminate, sheet_properties, sheet_response
from .parameters import Liquid, Medium, Sheet
from .scenes import Bath, CurlTest, Dose, Immersion, Scene
from .simulate import simulate
from .solution import Solution, SolverError
from .sweep import CaseRecord, SweepResult, sweep
from .transport.mesh import Mesh
from .transport.options import TransportOptions

__version__ = "0.1.0"

__all__ = ["presets", "Medium", "Liquid", "Sheet", "Immersion", "CurlTest", "Scene", "Bath",
           "Dose", "simulate", "Solution", "SolverError", "IDA", "BackwardEuler", "Mesh",
           "TransportOptions", "mechanics", "laminate", "sheet_response", "sheet_properties",
           "ModulusFloorWarning", "io", "quantities", "load", "save", "save_csv", "sweep",
           "SweepResult", "CaseRecord", "read_measured", "Measurement", "misfit",
           "BrooksCorey", "VanGenuchten", "fit_retention", "read_mip_csv", "calibrate",
           "CalibrationResult", "__version__"]
