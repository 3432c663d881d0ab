"""Time integration of a semi-discrete DAE ``F(t, y, ẏ) = 0``; nothing here knows what
the unknowns are (no paper, no grid).

* :mod:`~mol_paper.integrate.base` — the contract: :class:`DAESystem` (what an
  integrator reads from a system, the optional parts with neutral values) and
  :class:`NewtonCoordinates` (backward Euler's Newton coordinates);
* :mod:`~mol_paper.integrate.common` — :class:`SolverStats`, :class:`Segment`,
  :class:`IntegrationError`, the output recorder, IDA's step watch and stall detector,
  :func:`default_output_times`;
* :mod:`~mol_paper.integrate.ida` — :class:`IDA` (SUNDIALS through scikit-sundae);
* :mod:`~mol_paper.integrate.backward_euler` — :class:`BackwardEuler` (the fixed-step
  baseline);
* :mod:`~mol_paper.integrate.newton_kernels` — its compiled banded solve.

The paper model's system is the phase adapter of :mod:`mol_paper.simulate`.
"""

from __future__ import annotations

from .backward_euler import BackwardEuler
from .base import DAESystem, NewtonCoordinates
from .common import (
    IntegrationError,
    Segment,
    SolverStats,
    default_output_times,
    output_count,
)
from .ida import IDA

__all__ = ["IDA", "BackwardEuler", "DAESystem", "NewtonCoordinates", "Segment",
           "IntegrationError", "SolverStats", "default_output_times", "output_count"]
