"""The front door: ``simulate(scene, t_end, ...) -> Solution``."""

from __future__ import annotations

import dataclasses
import os
import warnings

import numpy as np

from .integrate import IDA, BackwardEuler, IntegrationError, Segment, default_output_times
from .integrate.backward_euler import DEFAULT_DT
from .laws.kernels import JIT
from .problem.scenes import Bath, DoseOverflowWarning, Wicking
from .solution import Solution, SolverError
from .text import count
from .transport.dae import Discretisation
from .transport.initial import initial_unknowns
from .transport.mesh import Mesh
from .transport.options import IDA_SHARPEST_SMOOTHING, TransportOptions
from .transport.phase import Phase
from .transport.stack import LayerStack

__all__ = ["simulate", "scene_solver", "STRIP_GROWTH", "available_memory", "check_memory",
           "memory_estimate", "check_rounding", "check_output_times"]

#: the step growth of backward Euler's default grid along a wicking strip
#: (``BackwardEuler(dt=None)``, from 1e-4 s): a front moving as √t has no time scale of
#: its own, and a geometric grid holds the step to a fixed fraction (≈ 2 %) of the time
#: elapsed, so the steps grow only with log t_end (docs/wicking.md)
STRIP_GROWTH = 1.02


class _Progress:
    """Simulated time reached (on a log scale) and steps taken, as a tqdm bar on stderr."""

    def __init__(self, t_end: float):
        from tqdm.auto import tqdm
        self.t0 = min(1e-6, 1e-6 * t_end)
        self.scale = 1000.0 / np.log(t_end / self.t0)
        self.bar = tqdm(total=1000, bar_format="{desc} |{bar}| [{elapsed}<{remaining}]",
                        desc="t = 0 s, 0 steps")
        self.steps_before = 0
        self.shown = 0

    def __call__(self, t: float, steps: int) -> None:
        pos = int(self.scale * np.log(max(t, self.t0) / self.t0))
        if pos > self.shown:
            self.bar.set_description_str(
                f"t = {t:.3g} s, {count(self.steps_before + steps, 'step')}", refresh=False)
            self.bar.update(min(pos, 1000) - self.shown)
            self.shown = min(pos, 1000)

    def end_phase(self, steps: int) -> None:
        self.steps_before += steps

    def close(self) -> None:
        self.bar.close()


class _FaceLog:
    """What has been put on the solved domain's faces so far.

    A face is held wet while it is bathed or has doses still being absorbed
    (``pending``: their event names). On a mirrored half the conditions of the other
    face are the mirror images of this face's: they add their event names only.
    """

    def __init__(self, scene, faces, mirrored: bool):
        self.faces = faces
        self.bathed = {f: False for f in faces}
        self.target = {f: 0.0 for f in faces}      # doses put on the face so far [m]
        self.pending = {f: [] for f in faces}      # names of doses still being absorbed
        todo = []
        for c, name in scene.named_conditions():
            if c.face in faces:
                todo.append((c.start, c, name, c.face))
            elif mirrored and faces:
                todo.append((c.start, None, name, faces[0]))
        self.todo = sorted(todo, key=lambda e: e[0])

    def apply(self, t) -> None:
        """Put on the faces every condition that starts at or before ``t``."""
        while self.todo and self.todo[0][0] <= t:
            _, c, name, face = self.todo.pop(0)
            if isinstance(c, Bath):
                self.bathed[face] = True
            elif name:
                self.target[face] += 0.0 if c is None else c.volume
                self.pending[face].append(name)

    def next_start(self) -> float:
        """Start of the next condition not yet applied (:meth:`apply` has taken all
        that start by now) [s]."""
        return self.todo[0][0] if self.todo else np.inf

    def wet(self) -> tuple:
        return tuple(f for f in self.faces if self.bathed[f] or self.pending[f])

    def dose_targets(self) -> dict:
        return {f: self.target[f] for f in self.faces
                if not self.bathed[f] and self.pending[f]}

    def absorbed(self, face) -> list:
        """The doses on ``face`` are all absorbed: their event names."""
        names, self.pending[face] = self.pending[face], []
        return names


def simulate(scene, t_end: float, *, t_eval=None, solver=None, mesh: Mesh | None = None,
             options: TransportOptions | None = None, progress: bool = False) -> Solution:
    """Simulate a scene from its initial state at t = 0 (``scene.initial``; default a
    dry sheet) to ``t_end``.

    The run is split into phases at every change of the held faces: the start
    of a bath or dose, and the absorption of a dose (located by the
    integrator's root finding on the outstanding dose). Each phase starts from
    a consistent state (:meth:`Discretisation.switch_faces`) with a fresh
    integrator. A wicking strip's ``stop_at`` ends the run when the front gets there
    (root finding; event ``"front_reached"``, whose state is the last output).

    Parameters
    ----------
    scene : Immersion, CurlTest, Scene or Wicking
        What to simulate.
    t_end : float
        Final time [s].
    t_eval : array_like, optional
        Output times [s] (increasing, within [0, t_end]); default: 0 plus a
        log-spaced grid from 1e-5 s to ``t_end``.
    solver : IDA or BackwardEuler, optional
        Time integrator and its settings; default ``IDA()``. ``BackwardEuler(dt=None)``
        takes the scene's grid (``scene_solver``): 1e-4 s, along a wicking strip growing
        by 1.02 per step (``STRIP_GROWTH``) unless another ``growth`` is given.
    mesh : Mesh, optional
        Node placement; default ``Mesh()`` (200 nodes, graded).
    options : TransportOptions, optional
        Model choices (exchange reading, regularisation); default ``TransportOptions()``.
    progress : bool
        Show the simulated time reached (log scale) and the steps taken (tqdm, stderr).

    Returns
    -------
    Solution

    Warns
    -----
    DoseOverflowWarning
        If the doses add up to more than the sheet can take up
        (``scene.uptake_capacity``): the run goes on, the rest stays on the face.

    Raises
    ------
    ValueError
        On invalid input, or a dose smaller than what the first control volume
        of its face takes up at once (refine the mesh there).
    SolverError
        If the integration fails, or an accepted step leaves the physical bounds (checked
        on every step, so the verdict does not depend on ``t_eval``); its ``solution``
        holds the partial result.
    """
    if not (isinstance(t_end, (int, float)) and np.isfinite(t_end) and t_end > 0):
        raise ValueError(f"t_end = {t_end!r} must be a positive finite number of seconds")
    t_eval = check_output_times(t_eval, t_end)
    solver = scene_solver(solver, scene)
    mesh = Mesh() if mesh is None else mesh
    options = TransportOptions() if options is None else options
    check_rounding(solver, options)

    stack, faces, wettable, disc = _discretise(scene, mesh, options)
    _check_memory(solver, disc, len(t_eval), mesh)
    log = _FaceLog(scene, wettable, stack.mirrored)
    y0 = initial_unknowns(disc, scene.initial)
    _check_doses(scene, disc, faces, y0)
    settings = dict(solver=dataclasses.asdict(solver), solver_name=type(solver).__name__,
                    mesh=dataclasses.asdict(mesh), options=dataclasses.asdict(options))

    bar = _Progress(float(t_end)) if progress else None
    try:
        # gradual underflow (contents ~1e-300 ahead of a dry front) is exact to the
        # subnormal range and harmless: not an error even where a caller raises on all
        with np.errstate(under="ignore"):
            return _run_phases(scene, float(t_end), t_eval, solver, disc, log, settings,
                               bar, y0)
    finally:
        if bar is not None:
            bar.close()


def check_output_times(t_eval, t_end: float) -> np.ndarray:
    """The output times :func:`simulate` takes for ``t_eval`` and ``t_end`` (a new
    float array; None: the default grid), or ``ValueError`` naming t_eval, t_end and
    what is wrong: they must be finite, strictly increasing, from 0 on and at most
    t_end (a last time up to ``t_end (1 + 1e-12)`` is taken as t_end)."""
    if t_eval is None:
        return default_output_times(float(t_end))
    t_eval = np.array(t_eval, dtype=float)
    what = None
    if t_eval.ndim != 1 or len(t_eval) < 1:
        what = f"got shape {t_eval.shape}"
    elif not np.all(np.isfinite(t_eval)):
        what = "it holds a non-finite time"
    elif np.any(np.diff(t_eval) <= 0):
        what = "its times do not increase strictly"
    elif t_eval[0] < 0:
        what = f"its first time {t_eval[0]:g} s is negative"
    elif t_eval[-1] > t_end * (1 + 1e-12):
        what = f"its last time {t_eval[-1]:g} s is beyond t_end = {t_end:g} s"
    if what is not None:
        raise ValueError("t_eval must be a strictly increasing 1-D array within "
                         f"[0, t_end]: {what}")
    t_eval[-1] = min(t_eval[-1], t_end)   # accepted up to t_end (1 + 1e-12): not beyond
    return t_eval


def scene_solver(solver, scene):
    """The integrator settings :func:`simulate` runs ``scene`` with (and records in
    ``Solution.settings``): ``IDA()`` for None; a :class:`BackwardEuler` with ``dt=None``
    gets the scene's default step grid, ``dt`` = 1e-4 s (``DEFAULT_DT``) and, along a
    wicking strip with ``growth`` = 1, :data:`STRIP_GROWTH` per step (through a sheet
    uniform); any other solver, or a given ``dt``, is returned as it is."""
    if solver is None:
        return IDA()
    if not isinstance(solver, BackwardEuler) or solver.dt is not None:
        return solver
    growth = solver.growth
    if scene.domain == "strip" and growth == 1.0:
        growth = STRIP_GROWTH
    return dataclasses.replace(solver, dt=DEFAULT_DT, growth=growth)


def _run_phases(scene, t_end, t_eval, solver, disc, log, settings, bar, y0) -> Solution:
    """Integrate phase after phase (the held faces change between phases) from the
    state ``y0`` (no face held)."""
    segments, events = [], {}
    t, wet = 0.0, ()
    obs = disc.observe(y0, ())
    initial = obs["liquid"] + obs["excess"]   # what the sheet holds at t = 0 [m]
    y = y0
    bounds = (*_bounds(disc, solver), initial)   # the uptake guard: relative to all held
    front = None
    if scene.stop_at is not None:
        # (entry, weight, the pore saturation of the front at the stop_at level)
        front = (*disc.front_probe(scene.stop_at[0]), scene.front_saturation(scene.stop_at[1]))
    k_out = 0   # first output time not yet recorded
    while True:
        log.apply(t)
        new_wet = log.wet()
        y = disc.switch_faces(y, wet, new_wet)
        wet = new_wet
        yp = disc.consistent_derivative(t, y, wet)
        if front is not None and disc.probe_saturation(y, wet, *front[:2]) >= front[2]:
            # reached as the end is wetted (a position inside the first cell)
            events["front_reached"] = t
            segments.append((Segment(np.array([t]), y[None, :].copy(), t_end=t,
                                     y_end=y, yp_end=yp), wet))
            break
        phase = Phase(disc, wet, log.dose_targets(), bounds, front)
        t_stop = min(log.next_start(), t_end)
        try:
            seg = solver.run(phase, t, y, yp, t_eval[k_out:], t_stop, progress=bar)
        except IntegrationError as err:
            segments.append((err.segment, wet))
            partial = _assemble(disc, scene, segments, events, settings, initial,
                                status=-1, message=str(err))
            raise SolverError(str(err), err.t, partial) from None
        segments.append((seg, wet))
        if bar is not None:
            bar.end_phase(seg.stats.steps)
        k_out += len(seg.t)
        t, y = seg.t_end, seg.y_end
        reached = False
        for i in seg.fired:
            if i == phase.front_index:
                events["front_reached"] = t
                reached = True
            else:
                events.update(dict.fromkeys(log.absorbed(phase.event_faces[i]), t))
        if reached:
            if not (len(seg.t) and seg.t[-1] >= t):   # the state at the event: last output
                segments.append((Segment(np.array([t]), y[None, :].copy(), t_end=t,
                                         y_end=y, yp_end=seg.yp_end), wet))
            break
        if t >= t_end:
            break
    sol = _assemble(disc, scene, segments, events, settings, initial)
    if scene.stop_at is not None and "front_reached" not in events:
        x, level = scene.stop_at
        sol.message = (f"ok; stop_at not reached: the front (level {level:g}) is at "
                       f"{sol.front_position(level)[-1]:.4g} m of {x:g} m at t_end = "
                       f"{t_end:g} s")
    return sol


def _bounds(disc: Discretisation, solver) -> tuple[float, float, float]:
    """What every accepted step may exceed the physical bounds by: a liquid
    overpressure of max(rtol, 1e-4) × the stack's largest pc_max [Pa], saturations
    10 max(rtol, 1e-4) outside [0, 1] [-], and a decrease of the liquid taken up by
    1e-5 of the liquid held (taken up plus held at t = 0) [-] (measured at default
    tolerances: ≤ 2.1e-6, a 0.05 µm coating late on, from dry)."""
    scale = max(getattr(solver, "rtol", 1e-4), 1e-4)
    pc_max = max(layer.retention.law.pc_max for layer in disc.stack.layers)
    return scale * pc_max, 10.0 * scale, 1e-5


def check_rounding(solver, options: TransportOptions, *,
                   backward_euler: str = "solver=BackwardEuler(...)") -> None:
    """``ValueError`` if IDA is asked to integrate a kink sharper than it can follow
    (``options.kink_smoothing`` below ``IDA_SHARPEST_SMOOTHING``), the check
    :func:`simulate` makes first. ``backward_euler`` is how the message names the way
    to backward Euler (the command line: ``--solver be``)."""
    w = options.kink_smoothing
    if isinstance(solver, IDA) and w < IDA_SHARPEST_SMOOTHING:
        raise ValueError(
            f"TransportOptions.kink_smoothing = {w!r} is below {IDA_SHARPEST_SMOOTHING:g}, "
            "the sharpest rounding of the saturation kink with which IDA runs every scene: "
            "with a sharper kink IDA's error test on the pore liquid deficits takes steps "
            "of ~atol/(filling rate) at each node's crossing of full saturation and crawls "
            "where many nodes fill at once (the plain MondiCF immersion is refused by the "
            "stall detector on 200-800 nodes at 0, on 400 nodes at 0.002); use "
            f"kink_smoothing >= {IDA_SHARPEST_SMOOTHING:g}, or {backward_euler}, "
            "which takes any (docs/regularisation.md)")


def _discretise(scene, mesh: Mesh, options: TransportOptions) -> tuple:
    """``(stack, faces, wettable faces, Discretisation)`` of a scene on a mesh."""
    stack = LayerStack.of(scene, options.saturated_storage, options.kink_smoothing)
    faces = ("bottom",) if stack.mirrored else ("bottom", "top")
    wettable = tuple(f for f in faces if f in scene.wetted_faces)
    disc = Discretisation(stack, mesh, scene.liquid.viscosity, options, wettable_faces=wettable,
                          body_force=scene.body_force, domain=scene.domain)
    return stack, faces, wettable, disc


def check_memory(scene, n_outputs: int, *, solver=None, mesh: Mesh | None = None,
                 options: TransportOptions | None = None) -> None:
    """The memory check :func:`simulate` makes, for ``n_outputs`` output times, without
    building them or running: ``ValueError`` (starting ``Mesh.n_nodes`` or ``t_eval``,
    the larger part of the need) if :func:`memory_estimate` exceeds
    :func:`available_memory`."""
    solver = IDA() if solver is None else solver
    mesh = Mesh() if mesh is None else mesh
    options = TransportOptions() if options is None else options
    _check_memory(solver, _discretise(scene, mesh, options)[3], int(n_outputs), mesh)


def available_memory() -> float | None:
    """Memory this process can still take without swapping [bytes]: ``MemAvailable``
    of ``/proc/meminfo`` (free plus reclaimable pages), else the free physical pages
    of ``os.sysconf``; None where neither is known."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except (OSError, ValueError, IndexError):
        pass
    try:
        return float(os.sysconf("SC_AVPHYS_PAGES")) * float(os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def memory_estimate(solver, n_unknowns: int, n_outputs: int, n_points: int,
                    n_deficits: int = 0) -> float:
    """Bytes a run needs beyond the O(n) work arrays: the Jacobian matrices and the outputs.

    scikit-sundae allocates a dense ``n × n`` float64 template for a user Jacobian
    whatever the linear solver, where IDA's ``n`` is ``n_unknowns`` plus its deficits
    (``n_deficits``: one per node and one per fiber unknown; see
    :class:`~mol_paper.integrate.IDA`), so IDA's
    analytic band Jacobian costs 8 n² bytes, and SUNDIALS' dense solver holds one more
    dense matrix; IDA's band
    difference Jacobian, its sparse solver and backward Euler store only bands or
    non-zeros. The outputs: the states at every output time and the fields the
    solution and its mechanics build from them (~8 per output point).
    """
    dense = 0
    if isinstance(solver, IDA) and solver.linear_solver in ("band", "dense"):
        dense = (solver.jacobian == "analytic") + (solver.linear_solver == "dense")
    n_ida = float(n_unknowns) + (n_deficits if isinstance(solver, IDA) else 0)
    return 8.0 * (dense * n_ida ** 2 + n_outputs * (n_unknowns + 8.0 * n_points))


def _check_memory(solver, disc: Discretisation, n_outputs: int, mesh: Mesh) -> None:
    """Refuse a run whose :func:`memory_estimate` exceeds :func:`available_memory`,
    naming its larger part: the mesh (the dense template) or the output times."""
    available = available_memory()
    points = 2 * len(disc.layout.ln_z) if disc.stack.mirrored else len(disc.layout.ln_z)
    deficits = disc.n_nodes + len(disc.layout.fiber)   # IDA's: pores and fibers
    need = memory_estimate(solver, disc.n_unknowns, n_outputs, points, deficits)
    if available is None or need <= available:
        return
    template = memory_estimate(solver, disc.n_unknowns, 0, 0, deficits)
    what = (f"about {need / 2**30:.3g} GiB ({disc.n_unknowns} unknowns, {n_outputs} "
            f"outputs" + (f", a dense {disc.n_unknowns + deficits}² Jacobian template "
                          "(the unknowns and a deficit per node and per fiber)" if template else "")
            + f"), more than the {available / 2**30:.3g} GiB of memory available now")
    if template < need - template:
        per_output = memory_estimate(solver, disc.n_unknowns, 1, points, deficits) - template
        n_fit = max(0, int((available - template) / per_output))
        raise ValueError(f"t_eval: {count(n_outputs, 'output time')} need {what}; at most "
                         f"about {count(n_fit, 'output time')} fit on this mesh")
    # the largest mesh that fits: need grows like a n² + b n in the node count n
    per_node = disc.n_unknowns / disc.n_nodes
    a = memory_estimate(solver, per_node, 0, 0, deficits / disc.n_nodes)
    b = 8.0 * n_outputs * (per_node + 8.0 * points / disc.n_nodes)
    n_fit = int((-b + np.sqrt(b * b + 4 * a * available)) / (2 * a))
    raise ValueError(f"Mesh.n_nodes = {mesh.n_nodes} needs {what}; at most about {n_fit} "
                     "nodes fit (IDA(linear_solver='sparse') and BackwardEuler need no "
                     "dense template)")


def _check_doses(scene, disc: Discretisation, faces, y0) -> None:
    """Refuse a dose the mesh cannot resolve: less than its face node fills at once
    from the initial state ``y0``; warn of doses beyond what the sheet can take up
    (accepted: the model holds the rest on the face)."""
    overflow = scene.dose_overflow()
    if overflow:
        warnings.warn(overflow, DoseOverflowWarning, stacklevel=3)   # simulate's caller
    for c, name in scene.dose_names():
        if c.face not in faces:
            continue
        first = disc.absorbed(disc.switch_faces(y0, (), (c.face,)), (c.face,))[c.face]
        if c.volume < first:
            raise ValueError(
                f"dose {name!r} = {c.volume:.3g} m³/m² is smaller than the liquid the first "
                f"control volume of the {c.face} face takes up at once ({first:.3g} m³/m²); "
                "refine the mesh near that face (more nodes or a stronger grading)")


def _assemble(disc: Discretisation, scene, segments: list[tuple[Segment, tuple]], events,
              settings, initial: float = 0.0, status=0, message="ok") -> Solution:
    """Turn integrator segments into a Solution over the whole sheet (``initial``: the
    liquid the solved domain holds at t = 0 [m])."""
    stack = disc.stack
    roles = np.array([layer.role for layer in stack.layers])[disc.layout.ln_layer]
    z, w = disc.layout.ln_z, disc.layout.ln_vol
    ts, p, sp, sf, absorbed, liquid, excess = [], [], [], [], [], [], []
    inlet = [] if isinstance(scene, Wicking) else None
    stats = None
    for seg, wet in segments:
        for t, y in zip(seg.t, seg.y, strict=False):
            obs = disc.observe(y, wet)
            if inlet is not None:
                inlet.append(disc.inlet_flux(y, wet, "bottom"))
            ts.append(t)
            p.append(obs["capillary_pressure"])
            sp.append(obs["pore_saturation"])
            sf.append(obs["fiber_saturation"])
            absorbed.append(sum(obs["absorbed"].values()))
            liquid.append(obs["liquid"])
            excess.append(obs["excess"])
        if stats is None:
            stats = seg.stats
        else:
            stats.add(seg.stats)
    n_ln = len(z)
    shape = (len(ts), n_ln)
    p, sp, sf = (np.array(a).reshape(shape) for a in (p, sp, sf))
    absorbed, liquid, excess = np.array(absorbed), np.array(liquid), np.array(excess)
    if stack.mirrored:
        # mirror about the mid-plane (the last entry is the mid-plane node itself)
        def mirror(a):
            return np.concatenate([a, a[..., -2::-1]], axis=-1)
        z = np.concatenate([z, stack.sheet_thickness - z[-2::-1]])
        w = mirror(w)
        w[n_ln - 1] *= 2.0   # the mid-plane node's control volume spans both halves
        roles = mirror(roles)
        p, sp, sf = mirror(p), mirror(sp), mirror(sf)
        absorbed, liquid, excess = 2 * absorbed, 2 * liquid, 2 * excess
        initial = 2 * initial
    st = stats.as_dict() if stats is not None else {}
    # n_nodes (kept for readers of earlier versions) means the mesh's nodes, as mesh_nodes
    st.update(n_nodes=disc.n_nodes, mesh_nodes=disc.n_nodes, output_points=len(z),
              solved_domain="half" if stack.mirrored else "whole",
              n_unknowns=disc.n_unknowns, lband=disc.lband, uband=disc.uband,
              compiled_kernels=JIT)
    return Solution(t=np.array(ts), z=z, layer=roles, weights=w, capillary_pressure=p,
                    pore_saturation=sp, fiber_saturation=sf, absorbed_volume=absorbed,
                    liquid_volume=liquid, excess_liquid_volume=excess, events=events,
                    stats=st, scene=scene, settings=settings, status=status,
                    message=message, initial_liquid_volume=initial, inlet_flux=inlet)
