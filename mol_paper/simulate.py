"""The front door: ``simulate(scene, t_end, ...) -> Solution``."""

from __future__ import annotations

import dataclasses

import numpy as np

from .discretisation import Discretisation, TransportOptions
from .integrators import IDA, IntegrationError, Segment, default_output_times
from .mesh import Mesh
from .solution import Solution, SolverError
from .stack import LayerStack

__all__ = ["simulate"]


class _Phase:
    """The DAE of one discretisation with a fixed set of wetted faces (what integrators see)."""

    def __init__(self, disc: Discretisation, wet):
        self.disc = disc
        self.wet = tuple(wet)
        self.algebraic = disc.algebraic_indices(self.wet)
        self.lband, self.uband, self.pattern = disc.lband, disc.uband, disc.pattern

    def residual(self, t, y, yp, res):
        self.disc.residual(t, y, yp, res, self.wet)

    def jacobian(self, t, y, yp, res, cj, jac):
        self.disc.jacobian(t, y, yp, cj, jac, self.wet)


def _wetted_domain_faces(scene, stack) -> tuple:
    faces = tuple(scene.wetted_faces)
    if stack.mirrored:
        return ("bottom",) if faces else ()
    return faces


def simulate(scene, t_end: float, *, t_eval=None, solver=None, mesh: Mesh | None = None,
             options: TransportOptions | None = None) -> Solution:
    """Simulate a scene from a dry sheet at t = 0 to ``t_end``.

    Parameters
    ----------
    scene : Immersion
        What to simulate.
    t_end : float
        Final time [s].
    t_eval : array_like, optional
        Output times [s] (increasing, within [0, t_end]); default: 0 plus a
        log-spaced grid from 1e-5 s to ``t_end``.
    solver : IDA, optional
        Time integrator and its tolerances; default ``IDA()``.
    mesh : Mesh, optional
        Node placement; default ``Mesh()`` (200 nodes, graded).
    options : TransportOptions, optional
        Model choices (exchange reading, regularisation); default ``TransportOptions()``.

    Returns
    -------
    Solution

    Raises
    ------
    ValueError
        On invalid input.
    SolverError
        If the integration fails; its ``solution`` holds the partial result.
    """
    if not (isinstance(t_end, (int, float)) and np.isfinite(t_end) and t_end > 0):
        raise ValueError(f"t_end = {t_end!r} must be a positive finite number of seconds")
    if t_eval is None:
        t_eval = default_output_times(float(t_end))
    t_eval = np.asarray(t_eval, dtype=float)
    if (t_eval.ndim != 1 or len(t_eval) < 1 or np.any(np.diff(t_eval) <= 0)
            or t_eval[0] < 0 or t_eval[-1] > t_end * (1 + 1e-12)
            or not np.all(np.isfinite(t_eval))):
        raise ValueError("t_eval must be a strictly increasing 1-D array within [0, t_end]")
    solver = IDA() if solver is None else solver
    mesh = Mesh() if mesh is None else mesh
    options = TransportOptions() if options is None else options

    stack = LayerStack.of(scene, options.saturated_storage, options.kink_smoothing)
    wet = _wetted_domain_faces(scene, stack)
    disc = Discretisation(stack, mesh, scene.liquid.viscosity, options, wettable_faces=wet)
    phase = _Phase(disc, wet)
    y0, yp0 = disc.initial_state(wet)
    settings = dict(solver=dataclasses.asdict(solver), solver_name=type(solver).__name__,
                    mesh=dataclasses.asdict(mesh), options=dataclasses.asdict(options))
    try:
        seg = solver.run(phase, 0.0, y0, yp0, t_eval)
    except IntegrationError as err:
        partial = _assemble(disc, scene, [(err.segment, wet)], {}, settings,
                            status=-1, message=str(err))
        raise SolverError(str(err), err.t, partial) from None
    return _assemble(disc, scene, [(seg, wet)], {}, settings)


def _assemble(disc: Discretisation, scene, segments: list[tuple[Segment, tuple]], events,
              settings, status=0, message="ok") -> Solution:
    """Turn integrator segments into a Solution over the whole sheet."""
    stack = disc.stack
    roles = np.array([layer.role for layer in stack.layers])[disc.ln_layer]
    z, w = disc.ln_z, disc.ln_vol
    ts, p, sp, sf, absorbed, liquid = [], [], [], [], [], []
    stats = None
    for seg, wet in segments:
        for t, y in zip(seg.t, seg.y, strict=False):
            obs = disc.observe(y, wet)
            ts.append(t)
            p.append(obs["capillary_pressure"])
            sp.append(obs["pore_saturation"])
            sf.append(obs["fiber_saturation"])
            absorbed.append(sum(obs["absorbed"].values()))
            liquid.append(obs["liquid"])
        if stats is None:
            stats = seg.stats
        else:
            stats.add(seg.stats)
    n_ln = len(z)
    shape = (len(ts), n_ln)
    p, sp, sf = (np.array(a).reshape(shape) for a in (p, sp, sf))
    absorbed, liquid = np.array(absorbed), np.array(liquid)
    if stack.mirrored:
        # mirror about the mid-plane (the last entry is the mid-plane node itself)
        def mirror(a):
            return np.concatenate([a, a[..., -2::-1]], axis=-1)
        z = np.concatenate([z, stack.sheet_thickness - z[-2::-1]])
        w = mirror(w)
        roles = mirror(roles)
        p, sp, sf = mirror(p), mirror(sp), mirror(sf)
        absorbed, liquid = 2 * absorbed, 2 * liquid
    st = stats.as_dict() if stats is not None else {}
    st.update(n_nodes=2 * disc.n_nodes - 1 if stack.mirrored else disc.n_nodes,
              n_unknowns=disc.n_unknowns, lband=disc.lband, uband=disc.uband)
    return Solution(t=np.array(ts), z=z, layer=roles, weights=w, capillary_pressure=p,
                    pore_saturation=sp, fiber_saturation=sf, absorbed_volume=absorbed,
                    liquid_volume=liquid, events=events, stats=st, scene=scene,
                    settings=settings, status=status, message=message)
