"""The contract between a semi-discrete DAE ``F(t, y, ẏ) = 0`` and the integrators.

Rules for an integrator (:class:`~mol_paper.integrate.ida.IDA` and
:class:`~mol_paper.integrate.backward_euler.BackwardEuler` are final; no subclassing):

1. It is a frozen dataclass of settings with a method
   ``run(system, t_start, y0, yp0, t_out, t_stop=None, *, progress=None) -> Segment``.
2. ``system`` is a :class:`DAESystem`: everything an integrator reads from it is a
   member of that protocol. The optional parts are members too, with neutral values
   (no events, a check that accepts every step, no deficit map, no Newton coordinates,
   no balance weights); a class that subclasses :class:`DAESystem` inherits them.
3. ``run`` integrates to ``t_stop`` (default: the last output time) or to the first
   event, and returns the states at every output time reached, the final state
   (``t_end, y_end, yp_end``), which events fired, and its statistics; on failure it
   raises :class:`~mol_paper.integrate.common.IntegrationError` carrying the partial
   segment. ``progress(t, steps)``, if given, is called on every accepted step.

Shapes: ``n`` is the number of unknowns, ``y``, ``ẏ`` and ``res`` are float arrays of
shape ``(n,)``. The integrators treat the unknowns as O(1) (one absolute tolerance for
all, up to the system's optional per-unknown factors); time is in seconds, so ``ẏ`` is
in [unit of y]/s and ``F`` in the unit of the equation (the integrators never interpret it).
"""

from __future__ import annotations

import inspect
from typing import Protocol, runtime_checkable

import numpy as np
from scipy import sparse

__all__ = ["DAESystem", "NewtonCoordinates", "missing_members", "check_system"]

#: ``(rows, cols, values)``: a sparse matrix as index arrays and values (duplicates
#: not allowed), shape ``(nnz,)`` each
Entries = tuple[np.ndarray, np.ndarray, np.ndarray]


@runtime_checkable
class NewtonCoordinates(Protocol):
    """The coordinates ``x(y)`` in which backward Euler's Newton iterates.

    Two kinds, switched by :meth:`use`: ``"u"`` (the default, used from every start)
    and ``"p"`` (the continuation's). Every member is required: backward Euler uses
    all of them (the continuation, the box, the ordered sweep).

    Attributes
    ----------
    kind : str
        The kind in use, ``"u"`` or ``"p"``.
    bounds : tuple of ndarray
        ``(lo, hi)``, each ``(n,)``: the box of the current kind that holds every
        physical state; Newton clips its iterates to it while far from the solution.
    relaxed_bounds : tuple of ndarray
        ``(lo, hi)``, each ``(n,)``: the box of the u coordinates that still holds
        once an iterate is close to a solution that lies just outside ``bounds``
        (``±inf`` where the model continues beyond the physical box).
    nodes : int
        How many nodes a state has (the most :meth:`wetted` can count).
    monotone : ndarray of int
        Indices of unknowns that are their own coordinates (x = y there) and that a
        step does not lower while the rest of the state stays physical (a one-way
        uptake, e.g. fiber saturations); the continuation's later stages keep them at
        or above their value at the step's start (empty: none).
    open_ended : bool
        Whether the domain has no far face that a first step's front could reach (a
        strip: the front crosses tens to hundreds of cells): backward Euler then hands
        a first step whose front crawls one cell per Newton iteration to the
        continuation.
    self_similar : bool
        Whether a step from a uniform state is invariant under stretching space by r
        and the step by r² (a strip of one medium without fibers): backward Euler then
        builds the first step of a segment from shorter ones (:meth:`stretched`).
    """

    kind: str
    nodes: int
    monotone: np.ndarray
    open_ended: bool
    self_similar: bool
    bounds: tuple[np.ndarray, np.ndarray]
    relaxed_bounds: tuple[np.ndarray, np.ndarray]

    def use(self, kind: str) -> None:
        """Iterate in coordinates ``kind`` (``"u"`` or ``"p"``) from now on."""

    def jacobian_entries(self, t: float, y: np.ndarray, yp: np.ndarray, cj: float
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(x, rows, cols, values)``: the coordinates ``x(y)`` ``(n,)`` and the entries
        of ``∂F/∂x`` with ``ẏ`` moving as ``cj (y(x) − y_old)`` (``cj = 1/Δt`` [1/s])."""

    def to_state(self, x: np.ndarray) -> np.ndarray:
        """The state ``y`` ``(n,)`` at coordinates ``x`` ``(n,)``."""

    def to_coordinates(self, y: np.ndarray) -> np.ndarray:
        """The coordinates ``x`` ``(n,)`` of the state ``y`` ``(n,)``."""

    def set_permeability_floor(self, delta: float) -> None:
        """Add ``delta`` (dimensionless, × the saturated value) to every transport
        coefficient of ``F`` (0: the model itself): the continuation's regularisation."""

    def sweep_blocks(self, y: np.ndarray) -> list[np.ndarray]:
        """The ordered sweep's blocks at state ``y``: index arrays of unknowns solved
        together on their own rows, in the order they are solved (in the direction
        the solution propagates)."""

    def stretched(self, y: np.ndarray, ratio: float, inlet_pressure: bool = False
                  ) -> np.ndarray | None:
        """State ``y`` stretched away from the held faces by ``ratio`` (> 1): the
        profile a front moving as (distance from the faces)/√t has at ``ratio``² times
        the time since the faces were held (backward Euler's predictor).
        ``inlet_pressure``: between each held face and its first free node,
        interpolate the capillary pressure (from 0 at the face) instead of the
        coordinate (the first-step cascade, whose ratio makes that cell many)."""

    def wetted(self, y: np.ndarray) -> int:
        """How many nodes of state ``y`` hold liquid (the extent of a wetting front)."""


@runtime_checkable
class DAESystem(Protocol):
    """A semi-discrete DAE ``F(t, y, ẏ) = 0`` as the integrators see it.

    Required: :meth:`residual`, :meth:`jacobian` (IDA's dense template),
    :meth:`jacobian_entries` (backward Euler, and IDA with :attr:`deficits`),
    :attr:`algebraic`, :attr:`lband`, :attr:`uband`. The other members have neutral
    values here; a system that subclasses this protocol inherits them and overrides
    what it has.

    Attributes
    ----------
    algebraic : ndarray of int
        Indices of the algebraic unknowns (rows without ``ẏ``), shape ``(n_alg,)``.
    lband, uband : int
        Lower and upper bandwidth of ``∂F/∂y`` and ``∂F/∂ẏ``.
    pattern : scipy.sparse matrix or None
        ``(n, n)`` sparsity of the Jacobian (IDA's sparse solver); None: dense.
    deficits : tuple or None
        ``(theta, offset, rows, cols, coef)``: a linear map of the state whose values
        IDA's error test also holds, ``e_k = y[theta[k]] − offset[k] − Σ coef ·
        y[cols]`` over the entries ``rows == theta[k]`` (``theta``, ``offset``:
        ``(m,)``; ``rows``, ``cols``, ``coef``: ``(n_coef,)``; see
        :class:`~mol_paper.integrate.ida.IDA`). None (neutral): IDA integrates ``y``.
    n_events : int
        Number of event functions (neutral: 0); the first zero crossing of any ends a
        run.
    balance_weights : ndarray or None
        ``(n,)`` weights ``w`` such that ``w · r`` of backward Euler's scaled residual
        ``r`` (differential rows × Δt) is the step's change of the conserved quantity's
        balance (per capacity); a stagnated Newton is accepted only where it is kept
        to round-off. None (neutral): no balance condition.
    coordinates : NewtonCoordinates or None
        Backward Euler's Newton coordinates, read once per run (a new object each
        read is fine). None (neutral): Newton in ``y`` itself, no box, no continuation.
    atol_scale : ndarray or None
        ``(n,)`` factors on IDA's absolute tolerance, one per unknown: how much coarser
        than the finest unknown an unknown's absolute error may be where it is ≈ 0
        (IDA holds unknown ``i`` to ``rtol |y_i| + atol · atol_scale[i]``). None
        (neutral): 1 for every unknown.
    """

    algebraic: np.ndarray
    lband: int
    uband: int
    pattern: sparse.spmatrix | None = None
    deficits: tuple | None = None
    n_events: int = 0
    balance_weights: np.ndarray | None = None
    coordinates: NewtonCoordinates | None = None
    atol_scale: np.ndarray | None = None

    def residual(self, t: float, y: np.ndarray, yp: np.ndarray, res: np.ndarray) -> None:
        """Write ``F(t, y, ẏ)`` into ``res`` ``(n,)`` (``t`` [s])."""

    def jacobian(self, t: float, y: np.ndarray, yp: np.ndarray, res: np.ndarray,
                 cj: float, jac: np.ndarray) -> None:
        """Write ``∂F/∂y + cj ∂F/∂ẏ`` (``cj`` [1/s]) into IDA's dense template ``jac``
        ``(n, n)``; its entries outside the pattern are zero and stay so."""
        raise NotImplementedError(f"{type(self).__name__} has no analytic Jacobian: "
                                  "use IDA(jacobian='difference')")

    def jacobian_entries(self, t: float, y: np.ndarray, yp: np.ndarray, cj: float
                         ) -> Entries:
        """The entries ``(rows, cols, values)`` of ``∂F/∂y + cj ∂F/∂ẏ`` (``cj`` [1/s])."""
        raise NotImplementedError(f"{type(self).__name__} has no Jacobian entries")

    def events(self, t: float, y: np.ndarray, yp: np.ndarray, out: np.ndarray) -> None:
        """Write the ``n_events`` event functions into ``out`` (neutral: none)."""

    def check_step(self, t: float, y: np.ndarray) -> str | None:
        """Called on every accepted step: a message refuses the run at that step
        (:class:`~mol_paper.integrate.common.IntegrationError`); None accepts it
        (neutral: always None)."""
        return None

    def describe_unknown(self, i: int) -> str:
        """Where unknown ``i`` sits, for error messages (neutral: ``"unknown i"``)."""
        return f"unknown {i}"


def missing_members(system) -> list[str]:
    """The members of :class:`DAESystem` that ``system`` lacks (empty: it has them all).

    Looked up statically, so no property is evaluated (reading ``coordinates`` may
    build an object); a subclass of :class:`DAESystem` lacks none of the optional ones.
    """
    names = set(DAESystem.__annotations__)
    names |= {n for n, v in vars(DAESystem).items()
              if inspect.isfunction(v) and not n.startswith("_")}
    missing = []
    for name in sorted(names):
        try:
            inspect.getattr_static(system, name)
        except AttributeError:
            missing.append(name)
    return missing


def check_system(system, integrator: str) -> None:
    """Refuse a ``system`` that is no :class:`~mol_paper.integrate.base.DAESystem`,
    naming the members it lacks."""
    missing = missing_members(system)
    if missing:
        raise TypeError(f"{integrator}.run: {type(system).__name__} is not a DAESystem: it "
                        f"lacks {', '.join(missing)} (subclass mol_paper.integrate.DAESystem "
                        "for the neutral optional members)")
