"""mol_paper: ink penetration, fiber uptake and hygro-expansion of plain and coated paper.

Method of lines: a finite-volume semi-discretisation of the layered pore–fiber
model (thesis ch. 2–3) integrated by SUNDIALS IDA (scikit-sundae), followed by the
hygro-elastic equilibrium of the sheet (mean strain and curvature, thesis §2.4).
"""

from . import io, mechanics, presets, quantities
from .calibration import CalibrationResult, calibrate
from .discretisation import TransportOptions
from .fitting import fit_retention, read_mip_csv
from .integrators import IDA, BackwardEuler
from .io import load, save, save_csv
from .laws import BrooksCorey, VanGenuchten
from .measured import Measurement, misfit, read_measured
from .mechanics import ModulusFloorWarning, laminate, sheet_properties, sheet_response
from .mesh import Mesh
from .parameters import Liquid, Medium, Sheet
from .scenes import Bath, CurlTest, Dose, Immersion, Scene
from .simulate import simulate
from .solution import Solution, SolverError
from .sweep import CaseRecord, SweepResult, sweep

__version__ = "0.1.0"

__all__ = ["presets", "Medium", "Liquid", "Sheet", "Immersion", "CurlTest", "Scene", "Bath",
           "Dose", "simulate", "Solution", "SolverError", "IDA", "BackwardEuler", "Mesh",
           "TransportOptions", "mechanics", "laminate", "sheet_response", "sheet_properties",
           "ModulusFloorWarning", "io", "quantities", "load", "save", "save_csv", "sweep",
           "SweepResult", "CaseRecord", "read_measured", "Measurement", "misfit",
           "BrooksCorey", "VanGenuchten", "fit_retention", "read_mip_csv", "calibrate",
           "CalibrationResult", "__version__"]
