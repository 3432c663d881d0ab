"""mol_paper: ink penetration, fiber uptake and hygro-expansion of plain and coated paper.

Method of lines: a finite-volume semi-discretisation of the layered pore–fiber
model (thesis ch. 2–3) integrated by SUNDIALS IDA (scikit-sundae).
"""

from . import presets
from .discretisation import TransportOptions
from .integrators import IDA
from .mesh import Mesh
from .parameters import Liquid, Medium, Sheet
from .scenes import Immersion
from .simulate import simulate
from .solution import Solution, SolverError

__version__ = "0.1.0"

__all__ = ["presets", "Medium", "Liquid", "Sheet", "Immersion", "simulate", "Solution",
           "SolverError", "IDA", "Mesh", "TransportOptions", "__version__"]
