"""Grid → DAE: the transport discretisation of a layer stack on a mesh.

In pipeline order:

* :mod:`~mol_paper.transport.options` — ``TransportOptions`` (model choices);
* :mod:`~mol_paper.transport.mesh` — ``Mesh`` (node placement);
* :mod:`~mol_paper.transport.stack` — ``LayerStack`` (the solved domain's layers and
  laws, a mirrored half where the scene is symmetric);
* :mod:`~mol_paper.transport.layout` — ``DofLayout`` (nodes, layer-node entries, the
  numbering of the unknowns, the one sparsity pattern and its bands);
* :mod:`~mol_paper.transport.fields` — ``FieldEvaluator`` (u, p_c, saturations, fluxes
  and their slopes as named tuples; the interface solve);
* :mod:`~mol_paper.transport.dae` — ``Discretisation`` (residual, Jacobian, face
  switching, consistent derivatives, observation);
* :mod:`~mol_paper.transport.bounds` — the physical bounds of a state;
* :mod:`~mol_paper.transport.newton` — backward Euler's Newton coordinates;
* :mod:`~mol_paper.transport.phase` — ``Phase``, the system an integrator runs.

The package imports none of its modules itself: import them by their path.
"""
