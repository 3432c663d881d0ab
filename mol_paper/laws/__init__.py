"""Pointwise constitutive laws, no grid: what a pore, a fiber and a liquid do at a point.

* :mod:`~mol_paper.laws.capillarity` — Young–Laplace, the one 2γcosθ (eq. 2.6);
* :mod:`~mol_paper.laws.base` — the two interfaces: a law in p_c
  (:class:`RetentionLaw`) and in the generalised saturation u
  (:class:`GeneralisedSaturationLaw`, what the transport calls);
* :mod:`~mol_paper.laws.linear` — the thesis' linear law (eq. 2.8–2.13);
* :mod:`~mol_paper.laws.brooks_corey`, :mod:`~mol_paper.laws.van_genuchten` — the laws
  of appendices C and D, cut off at a residual saturation (:mod:`~mol_paper.laws.cutoff`);
* :mod:`~mol_paper.laws.hydraulics` — a medium's K_sat, residual saturation and law
  for a liquid (:func:`medium_law`);
* :mod:`~mol_paper.laws.regularisation` — the one regularisation of every law in u
  (:class:`RegularisedLaw`);
* :mod:`~mol_paper.laws.fibers` — pore–fiber exchange (§2.3);
* :mod:`~mol_paper.laws.kernels` — the numba compilation of the pointwise laws and the
  loops over them.

Every law keeps its analytic derivatives beside it; what the residual evaluates is a
pointwise function of floats in the law's module (compiled), and the law's vectorised
methods are loops over it.
"""

from .base import GeneralisedSaturationLaw, PressureInU, RetentionLaw
from .brooks_corey import BrooksCorey, BrooksCoreyLaw
from .capillarity import young_laplace_constant, young_laplace_pressure, young_laplace_radius
from .cutoff import DEFAULT_CUTOFF, CutOffLaw
from .hydraulics import ResidualSaturationLaw, medium_law, saturated_permeability
from .linear import LinearRetention
from .regularisation import DEFAULT_SMOOTHING, DEFAULT_STORAGE, RegularisedLaw
from .van_genuchten import NO_AIR_ENTRY, VanGenuchten, VanGenuchtenLaw

__all__ = [
    "BrooksCorey", "VanGenuchten", "BrooksCoreyLaw", "VanGenuchtenLaw", "LinearRetention",
    "RegularisedLaw", "CutOffLaw", "ResidualSaturationLaw", "medium_law",
    "saturated_permeability", "NO_AIR_ENTRY", "DEFAULT_CUTOFF", "DEFAULT_STORAGE",
    "DEFAULT_SMOOTHING",
    "RetentionLaw", "GeneralisedSaturationLaw", "PressureInU",
    "young_laplace_constant", "young_laplace_pressure", "young_laplace_radius",
]
