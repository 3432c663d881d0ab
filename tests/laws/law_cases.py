"""The retention laws the end-to-end tests run every scene with: each fitted to the
linear law of the preset media (:func:`~mol_paper.analysis.fitting.with_fitted_law`),
so that the laws are compared like for like."""

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.fitting import with_fitted_law
from mol_paper.laws import BrooksCorey, VanGenuchten

#: test id → (law class or None for the linear law, permeability or None for the law's own)
LAWS = {"linear": (None, None),
        "brooks_corey": (BrooksCorey, None),
        "brooks_corey_burdine": (BrooksCorey, "burdine"),
        "van_genuchten": (VanGenuchten, None)}


def fitted(medium, law: str):
    """``medium`` with the law named ``law`` (a key of :data:`LAWS`) fitted to it."""
    cls, permeability = LAWS[law]
    return with_fitted_law(medium, cls, permeability=permeability)


def sheet_with_law(law: str, coated: bool) -> mp.Sheet:
    """MondiCF, plain or coated on both sides, every layer with the law ``law``."""
    paper = fitted(P.MONDI_CF, law)
    if not coated:
        return mp.Sheet(paper)
    return mp.Sheet(paper, fitted(P.COATING, law), "both")
