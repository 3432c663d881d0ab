"""The result of a simulation: fields through the whole thickness over time, plus bookkeeping."""

from __future__ import annotations

from functools import cached_property
from pathlib import Path

import numpy as np

from .formats import save, save_csv
from .mechanics import laminate, sheet_properties
from .problem.scenes import FRONT_LEVEL

__all__ = ["Solution", "SolverError", "START_ROUNDOFF"]

#: a level the first output of a series misses by at most this (× max(1, |level|)) is
#: met at the start (:meth:`Solution.time_to`): the rounding of a weighted mean of ~10³
#: values, ~1e-16 relative, with a wide margin; far below any physical difference
START_ROUNDOFF = 1e-12


class Solution:
    """Fields and scalars of one simulation.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Output times [s].
    z : ndarray, shape (n_z,)
        Positions through the whole sheet, 0 at the bottom face, H at the top [m].
        An interface position appears twice (once per layer), so that the jump
        of the pore saturation there is kept; symmetric scenes are mirrored. For a
        :class:`~mol_paper.problem.scenes.Wicking` strip: the distance from the wetted
        end along the strip (also readable as ``x``).
    layer : ndarray of str, shape (n_z,)
        ``"paper"`` or ``"coating"`` for every position.
    capillary_pressure : ndarray, shape (n_t, n_z)
        p_c [Pa]. Where the pores are dry it is only known to be ≥ pc_max; the
        value of the node's owning layer's pc_max is shown.
    pore_saturation, fiber_saturation : ndarray, shape (n_t, n_z)
        The physical saturations S_p and S_f [-], in [0, 1]; S_f is nan where there
        are no fibers.
    absorbed_volume : ndarray, shape (n_t,)
        Liquid that entered through the faces since t = 0 [m³/m²] (a wicking strip: per
        unit cross-section of the strip).
    inlet_flux : ndarray, shape (n_t,) or None
        A wicking strip's Darcy flux entering at x = 0 [m/s] (the rate of
        ``absorbed_volume``). None for a sheet (Immersion, CurlTest, Scene: liquid enters
        through two faces, not one end); a sheet's rate of uptake through its faces
        is ``np.gradient(sol.absorbed_volume, sol.t)``.
    liquid_volume : ndarray, shape (n_t,)
        Liquid in the sheet, from the reported saturations [m³/m²] (the liquid of the
        initial state included).
    initial_liquid_volume : float
        Liquid the sheet held at t = 0 (``scene.initial``; 0 for a dry start) [m³/m²].
    excess_liquid_volume : ndarray, shape (n_t,)
        Liquid the solved state holds beyond the reported saturations [m³/m²]: the
        saturated zone's pseudo-compressibility (pores at p_c < pc_min hold up to
        ε = ``TransportOptions.saturated_storage`` more than their volume; the
        solver's device, not physics) plus any tolerance-level excursion of a
        saturation outside [0, 1]. ≥ 0 up to such excursions; ≤ ε times the pore
        volume.
    mass_balance_error : ndarray, shape (n_t,)
        ``liquid_volume + excess_liquid_volume − initial_liquid_volume −
        absorbed_volume`` [m³/m²]: the
        discrete scheme conserves liquid, so this is round-off (|error| / absorbed
        ≲ 1e-12; with IDA it grows with the permeability, the round-off of its linear
        solves entering through its last Newton update: 6.2e-8 for a sheet at
        k = 1e-9 m², 1.5e-9 at rtol 1e-6, docs/wicking.md).
    strain, curvature : ndarray, shape (n_t,)
        Mean strain ε0 [-] and curvature κ [1/m] (negative for a swollen top) from
        :func:`mol_paper.mechanics.sheet_response`, computed on first access. κ is
        exactly 0 for a mirror-symmetric scene (``scene.is_mirror_symmetric``: a
        symmetric sheet with mirrored face conditions, half or whole thickness solved).
        Both are relative to the initial state (``scene.initial``), the stress-free
        reference: the hygro-strain is ``β φ_f (S_f − S_f0)`` (eq. 2.23 with the
        reference moisture of the initial fibers), the modulus follows the actual S_f.
        nan for a wicking strip (the laminate is through a sheet's thickness, not
        along a strip).
    hygro_strain : ndarray, shape (n_t, n_z)
        Hygro-expansive strain ε_h [-] relative to the initial state (0 in coatings),
        computed on first access.
    scene : Immersion, CurlTest or Scene
        The scene that was simulated (sheet, liquid, face conditions).
    settings : dict
        The run's settings as plain data: ``solver`` (the integrator's fields),
        ``solver_name`` ("IDA" or "BackwardEuler"), ``mesh`` (n_nodes, grading)
        and ``options`` (the :class:`~mol_paper.transport.options.TransportOptions`).
    events : dict
        Event name → time [s].
    stats : dict
        steps, step_attempts, failed_steps, residual_evaluations,
        jacobian_evaluations, wall_time [s], n_unknowns; ``mesh_nodes`` (= ``n_nodes``):
        the nodes of the solved domain as placed by ``Mesh(n)`` (the half sheet of a
        mirrored scene; n up to the per-layer rounding); ``solved_domain``
        (``"half"`` or ``"whole"``); ``output_points`` = ``len(z)`` (a mirrored half
        gives ``2 mesh_nodes − 1``, and interface positions appear twice); and
        compiled_kernels (whether numba compiled the residual and Jacobian,
        :mod:`mol_paper.laws.kernels`); ``lband``, ``uband`` (the Jacobian's bands).
        ``slowest_progress``: the least fraction of the elapsed time any window of the
        stall detector advanced. Backward Euler adds ``newton_iterations``,
        ``newton_solves``, ``newton_iterations_mean``, ``newton_iterations_max`` (per step
        solve), ``line_search_backtracks``, ``continuations``, ``newton_stagnations``,
        ``balance_corrections`` (stall-accepted steps whose balance was made exact),
        ``newton_residual_max`` and ``ordered_sweeps`` (docs/backward_euler.md).
    status, message : int, str
        0 and "ok" for a completed run; a wicking strip whose ``stop_at`` position the
        front did not reach by t_end: 0 and "ok; stop_at not reached: the front … is at
        … m of … m at t_end = … s".
    success : bool
        ``status == 0``.
    weights : ndarray, shape (n_z,)
        Each position's control-volume width within its layer [m] (the integration
        weights of the means).
    """

    def __init__(self, *, t, z, layer, weights, capillary_pressure, pore_saturation,
                 fiber_saturation, absorbed_volume, liquid_volume, events, stats, scene,
                 settings, status=0, message="ok", excess_liquid_volume=None,
                 initial_liquid_volume=0.0, inlet_flux=None):
        self.t = np.asarray(t)
        self.z = np.asarray(z)
        self.layer = np.asarray(layer)
        self._weights = np.asarray(weights)
        self.capillary_pressure = capillary_pressure
        self.pore_saturation = pore_saturation
        self.fiber_saturation = fiber_saturation
        self.absorbed_volume = np.asarray(absorbed_volume)
        self.liquid_volume = np.asarray(liquid_volume)
        self.excess_liquid_volume = (np.zeros_like(self.liquid_volume)
                                     if excess_liquid_volume is None
                                     else np.asarray(excess_liquid_volume))
        self.initial_liquid_volume = float(initial_liquid_volume)
        self.mass_balance_error = (self.liquid_volume + self.excess_liquid_volume
                                   - self.initial_liquid_volume - self.absorbed_volume)
        self.inlet_flux = None if inlet_flux is None else np.asarray(inlet_flux, dtype=float)
        self.events = dict(events)
        self.stats = dict(stats)
        self.scene = scene
        self.settings = dict(settings)
        self.status = status
        self.message = message

    @property
    def x(self) -> np.ndarray:
        """``z`` by its name along a wicking strip: distance from the wetted end [m]."""
        return self.z

    def front_position(self, level: float = FRONT_LEVEL) -> np.ndarray:
        """Wetted length: how far from the wetted end (z = 0) the front at ``level`` is
        [m], per output time: where the pore saturation first falls below the scene's
        :meth:`~mol_paper.problem.scenes.Wicking.front_saturation` at ``level`` (linear
        interpolation between the positions; 0 if the face position is below it, the
        far end if none is).

        ``level`` is on the effective saturation above the initial state, as a
        fraction of its rise to full: 0.5 is half-way from the initial state
        (or the residual saturation, if higher) to saturated pores; for a dry start
        without residual saturation the pore saturation itself. With
        ``Wicking(stop_at=(x, level))`` the event fires when this reaches x (for a
        profile falling monotonically from the wetted end).

        Raises
        ------
        ValueError
            For a sheet (a scene other than :class:`~mol_paper.problem.scenes.Wicking`):
            its ``z`` runs through the thickness from the bottom face and liquid may
            enter through either face, so there is no wetted end to measure from. The
            penetration into a sheet is read from ``pore_saturation`` against ``z``
            (``mean_pore_saturation(layer)``) and the quantities ``t_penetration`` (first
            paper S_p 1e-3 above its initial value, through a coating), ``t_fiber_50``,
            ``t_fiber_95`` (:func:`mol_paper.quantities.evaluate`).
        """
        if self.scene.domain != "strip":
            raise ValueError(
                f"front_position is a wicking strip's wetted length (distance from its "
                f"wetted end); this solution is of a sheet ({type(self.scene).__name__}), "
                "whose z runs through the thickness and which liquid enters through its "
                "faces: read the penetration from pore_saturation against z "
                "(mean_pore_saturation(layer)) or the quantities t_penetration, t_fiber_50, "
                "t_fiber_95 (mol_paper.quantities.evaluate(sol, names))")
        if not (isinstance(level, (int, float, np.floating)) and not isinstance(level, bool)
                and 0.0 < level < 1.0):
            raise ValueError(f"level = {level!r} must be a front level in (0, 1) (the "
                             "fraction of the rise of the effective saturation from the "
                             "initial state to full)")
        marks = {role: self.scene.front_saturation(level, role)
                 for role in dict.fromkeys(self.layer.tolist())}
        # the pore saturation above the front's saturation, per position
        z, s = self.z, self.pore_saturation - np.array([marks[r] for r in self.layer])
        out = np.empty(len(self.t))
        for k, row in enumerate(s):
            below = np.flatnonzero(row < 0.0)
            if len(below) == 0:
                out[k] = z[-1]
            elif below[0] == 0:
                out[k] = z[0]
            else:
                j = below[0]
                out[k] = z[j - 1] + row[j - 1] / (row[j - 1] - row[j]) * (z[j] - z[j - 1])
        return out

    @property
    def success(self) -> bool:
        """True for a completed run (``status == 0``)."""
        return self.status == 0

    @property
    def weights(self) -> np.ndarray:
        """Width of each position's share of its layer (control volume per layer) [m];
        the means are ``field @ weights / sum(weights)`` over a layer's positions."""
        return self._weights

    def save(self, path) -> Path:
        """Write to NetCDF (``.nc``, needs xarray: ``pip install mol_paper[io]``) or the
        scalar time series to CSV (``.csv``), by the suffix (any case; others are refused:
        :data:`mol_paper.io.SAVE_SUFFIXES`); :func:`mol_paper.load` reads a ``.nc`` back.
        Returns the path written, as ``SweepResult.to_csv`` does."""
        save(self, path)
        return Path(path)

    def to_csv(self, path) -> Path:
        """The scalar time series (t, mean saturations, absorbed volume, strain,
        curvature) as CSV, for spreadsheets; returns the path written."""
        save_csv(self, path)
        return Path(path)

    def _mean(self, field, layer):
        if layer is None:
            mask = np.isfinite(field[0]) if len(field) else np.ones(len(self.z), bool)
        else:
            if layer not in ("paper", "coating"):
                raise ValueError(f"layer = {layer!r} must be 'paper', 'coating' or None")
            mask = self.layer == layer
            if not mask.any():
                raise ValueError(f"this sheet has no {layer!r} layer")
        w = self._weights[mask]
        return field[:, mask] @ w / w.sum()

    def mean_pore_saturation(self, layer: str | None = "paper") -> np.ndarray:
        """Volume-averaged pore saturation of ``layer`` ("paper", "coating" or None: all) [-]."""
        return self._mean(self.pore_saturation, layer)

    def mean_fiber_saturation(self) -> np.ndarray:
        """Volume-averaged fiber saturation of the paper [-]."""
        return self._mean(self.fiber_saturation, "paper")

    @cached_property
    def _properties(self) -> tuple[np.ndarray, np.ndarray]:
        # modulus and hygro-strain profiles, shared by the laminate solve and hygro_strain
        # the hygro-strain relative to the initial fibers (the paper is the fibrous layer)
        reference = self.scene.initial.fiber_saturation_of(
            "paper", self.scene.sheet.paper.has_fibers)
        with np.errstate(under="ignore"):   # subnormal saturations ahead of a dry front
            return sheet_properties(self.scene.sheet, self.layer, self.fiber_saturation,
                                    reference_fiber_saturation=reference)

    @cached_property
    def _mechanics(self) -> tuple[np.ndarray, np.ndarray]:
        if self.scene.domain == "strip":   # no through-thickness laminate
            nan = np.full(len(self.t), np.nan)
            return nan, nan.copy()
        with np.errstate(under="ignore"):   # (as in _properties)
            strain, curvature = laminate(self.z, *self._properties)   # as sheet_response
        if self.scene.is_mirror_symmetric:
            # a mirror-symmetric sheet under mirrored conditions cannot curl: its moment
            # integral is 0 and what the sums leave (~1e-15 1/m) is round-off, not data
            curvature = np.zeros_like(curvature)
        return strain, curvature

    @property
    def strain(self) -> np.ndarray:
        """Mean (mid-plane) strain ε0 [-], shape (n_t,) (eq. 2.32; computed once)."""
        return self._mechanics[0]

    @property
    def curvature(self) -> np.ndarray:
        """Curvature κ [1/m], shape (n_t,); negative for a swollen top (eq. 2.32; computed once)."""
        return self._mechanics[1]

    @cached_property
    def hygro_strain(self) -> np.ndarray:
        """Hygro-expansive strain ε_h = β φ_f S_f [-] (eq. 2.23), (n_t, n_z); 0 in coatings."""
        return self._properties[1]

    def time_to(self, values: np.ndarray, level: float) -> float:
        """First time at which the increasing series ``values`` reaches ``level`` (linear
        interpolation between outputs; nan if never) [s].

        A level the first output already meets to round-off (within
        :data:`START_ROUNDOFF` × max(1, |level|) below it) is reached at the first
        output time, the start: a run from fibers half full (``InitialState(
        fiber_saturation=0.5)``) has ``t_fiber_50`` = 0, although the mean of its
        uniform initial profile may come out an ulp or two below 0.5 (the weighted sum's
        rounding), which read as a crossing would put it at ~1e-14 s.
        """
        values = np.asarray(values)
        if len(values) and values[0] >= level - START_ROUNDOFF * max(1.0, abs(level)):
            return float(self.t[0])
        above = np.flatnonzero(values >= level)
        if len(above) == 0:
            return float("nan")
        k = above[0]
        t0, t1, v0, v1 = self.t[k - 1], self.t[k], values[k - 1], values[k]
        return float(t0 + (level - v0) * (t1 - t0) / (v1 - v0))

    def __repr__(self) -> str:
        return (f"Solution(status={self.status}, t=[{self.t[0]:.3g} … {self.t[-1]:.3g}] s "
                f"({len(self.t)} outputs), {len(self.z)} positions, "
                f"steps={self.stats.get('steps')}, wall={self.stats.get('wall_time', 0):.3g} s)")


class SolverError(RuntimeError):
    """A simulation failed. ``solution`` holds everything up to ``t`` [s]."""

    def __init__(self, message: str, t: float, solution: Solution | None):
        super().__init__(message)
        self.t = t
        self.solution = solution
