"""What is read off solutions and compared with measurements.

* :mod:`~mol_paper.analysis.quantities` — quantities of interest, one registry of
  name → (function, unit, description), and the time series fitted to measurements;
* :mod:`~mol_paper.analysis.measured` — measured histories (CSV) and the misfit;
* :mod:`~mol_paper.analysis.fitting` — retention laws fitted to MIP curves;
* :mod:`~mol_paper.analysis.calibration` — model parameters fitted to a measured history;
* :mod:`~mol_paper.analysis.similarity` — the sorptivity of a law from the similarity
  solution of horizontal uptake (an independent reference for the transport model).
"""
