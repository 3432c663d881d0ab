"""Many simulations of varied scenes.

* :mod:`~mol_paper.studies.paths` — the parameter-path grammar (``paper.porosity``,
  ``paper.retention.lambda_``, ``mesh.n_nodes`` …) shared by sweeps, calibration and
  ``mol-paper run --set``;
* :mod:`~mol_paper.studies.sweep` — parallel, resumable parameter studies
  (:func:`mol_paper.sweep`).
"""
