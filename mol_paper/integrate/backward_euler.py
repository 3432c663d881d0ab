"""Fixed-step backward Euler, the accuracy and speed baseline, on any
:class:`~mol_paper.integrate.base.DAESystem`.

:class:`BackwardEuler` holds the settings and marches; each step equation is solved by
a per-run ``_StepSolver``: damped Newton (``_Newton``, its line search and stall rules
as named methods) from the last state or its similarity stretch and, when that stalls,
the continuation in the system's :class:`~mol_paper.integrate.base.NewtonCoordinates`
(permeability floors, the final Newton in p then u, the ordered sweep); a segment's first
step along a strip of one medium without fibers is first built from shorter ones
(``_cascade``).
"""

from __future__ import annotations

import contextlib
import math
import time
from dataclasses import dataclass

import numpy as np
from scipy import linalg, optimize

from ..text import count
from .base import DAESystem, check_system
from .common import OutputRecorder, Segment, SolverStats
from .newton_kernels import banded_solve, damped_update

__all__ = ["BackwardEuler", "DEFAULT_DT"]

#: backward Euler's continuation: permeability floors δ (× K_sat), iterations per stage,
#: and the stage's loose tolerance (the largest update of an O(1) unknown)
_FLOORS = (0.1, 1e-3)
_STAGE_ITERATIONS = 4
_STAGE_TOL = 1e-3
#: from this floor stage on (0: the first, δ = 0.1) the continuation's box keeps the
#: coordinates' ``monotone`` unknowns (fiber saturations, whose uptake is one-way) at or
#: above their value at the step's start: the δ = 0.1 stage drains the dosed side through
#: its floor and clips fibers there to S_f = 0, from where the uptake term b/(S_f + s₀)
#: lets Newton only double S_f + s₀ per iteration (12 iterations to recover S_f ≈ 0.6);
#: in the δ = 0.1 stage itself the bound made another case worse (plain curl test,
#: 800 nodes, Δt = 10 s: 24 → 28)
_MONOTONE_FROM_STAGE = 1
#: a third floor, for steps with no face held (liquid redistributing after a dose): the
#: δ = 1e-3 stage leaves the front tens of cells short under a smear of liquid on every
#: node, which the exact Newton then carries one cell per iteration; on a nearly exact
#: problem that still couples the dry nodes the front lands within a few cells
_REDISTRIBUTION_FLOOR = 1e-6
#: the final Newton in pressure coordinates changes to u after this many successive full
#: updates that each left more than ``_LINEAR_RATE`` of the residual, once it is below
#: ``_LINEAR_BELOW`` (linear convergence: nodes near a law's dry cut-off, see above)
_LINEAR_STEPS = 2
_LINEAR_RATE = 0.3
_LINEAR_BELOW = 0.1   # 1e-2 let a Brooks–Corey / van Genuchten dry start creep 5–8 more
                      # linear iterations in p before the hand-over to u
_LINEAR_DIAGONAL = 1e-3   #: ... at a node whose scaled Jacobian diagonal is below this
#: the final Newton in pressure coordinates changes to u, too, after this many successive
#: iterations whose line search cut the update below ``_STUCK_LAMBDA`` and lowered the
#: residual by less than ``_STUCK_DECREASE`` (relative): a tiny step that still "descends"
#: is no progress (a node at the sharp bend of p_c(u) where the saturated zone begins)
_STUCK_STEPS = 2
_STUCK_LAMBDA = 0.01
_STUCK_DECREASE = 1e-3
#: largest change of the liquid balance (per domain capacity) a stagnated step may make
_BALANCE_TOL = 1e-12
#: largest scaled residual (per-node content mismatch) a stagnated Newton is accepted at
_STAGNATION_RESIDUAL = 1e-6
#: the ordered sweep's local Newton: iterations per node, and the node's residual at which
#: it stops (per-node content mismatch)
_SWEEP_LOCAL = 4
_SWEEP_TOL = 1e-8
#: Newton in u from the step's start is abandoned for the continuation once the wetted
#: set has grown by exactly one node in each of this many successive iterations (a
#: front crossing dry cells one per iteration) while the residual is above
#: ``_CRAWL_RESIDUAL``; with no face held (a redistribution after a dose), by at most
#: one node in each and by at least ``_CRAWL_GROWTH`` since the start, while the
#: residual is above ``_CRAWL_RESIDUAL_FREE``
_CRAWL_STEPS = 3
_CRAWL_RESIDUAL = 1.0
_CRAWL_GROWTH = 2
_CRAWL_RESIDUAL_FREE = 0.1
#: the default step ``BackwardEuler(dt=None)`` [s] (a caller that knows the problem may
#: choose another grid: ``mol_paper.simulate`` grows it along a wicking strip)
DEFAULT_DT = 1e-4
#: a first Newton that stops below this scaled residual hands its iterate to the final
#: Newton (p, then u) instead of restarting the continuation from the step's start
_NEAR_RESIDUAL = 1e-4
#: the first step of a segment from a uniform start (faces held since t_s = t0): its
#: solution is a profile of x/√h (the backward-Euler step θ − θ_0 = h ∂x(D ∂xθ) is
#: invariant under x → r x, h → r² h), so a start is built from the same step made
#: ``_CASCADE_RATIO``² times shorter, stretched by ``_CASCADE_RATIO``, down to
#: ``_CASCADE_LEVELS`` levels (the shortest whose front Newton carries directly)
_CASCADE_RATIO = 8.0
_CASCADE_LEVELS = 12
#: ... the shortest is the first whose scaled residual at the start (the inflow of the
#: step at the uniform state, per node capacity) is at most this: a front within a cell
_CASCADE_START = 1.0


#: the context of :meth:`_Newton._underflow_ignored` where numpy ignores underflow
_NO_CONTEXT = contextlib.nullcontext()


class _NewtonFailure(Exception):
    """A backward-Euler step could not be solved."""


def _banded_update(rows, cols, vals, rhs, lband, uband, lu, pivots):
    """``dx`` of ``J dx = rhs``, J the Newton matrix of the entries ``rows, cols, vals``
    in bands ``lband``, ``uband`` (:func:`~mol_paper.integrate.newton_kernels.banded_solve`,
    LAPACK's ``gbsv`` as one compiled loop, in the work arrays ``lu``, ``pivots``), or
    None if it has a non-finite entry; raises :class:`scipy.linalg.LinAlgError` for a
    zero pivot, ``ValueError`` for an entry outside the bands."""
    dx = np.empty(len(rhs))
    info = banded_solve(np.asarray(rows, np.int64), np.asarray(cols, np.int64),
                        np.asarray(vals, float), np.asarray(rhs, float), lband, uband, lu,
                        pivots, dx)
    if info > 0:
        raise linalg.LinAlgError(f"singular matrix (pivot {info} is zero)")
    if info == -2:
        return None
    if info < 0:
        raise ValueError(f"a Jacobian entry lies outside the bands ({lband}, {uband})")
    return dx


# outcomes of a line search
_CONVERGED, _DESCENT, _NO_DESCENT = "converged", "descent", "no descent"


class _Newton:
    """Damped Newton on backward-Euler step equations ``F(t+h, y, (y − y_old)/h) = 0``,
    for one run.

    Holds what the run's solves share: the banded Newton matrix and residual buffers,
    which rows are differential, the system's Newton coordinates (read once: each read
    may build a new object) and balance weights, the last scaled residual, and the
    run's statistics.
    """

    def __init__(self, settings: "BackwardEuler", system: DAESystem, n: int,
                 stats: SolverStats):
        self.system, self.stats = system, stats
        self.newton_tol, self.max_newton = settings.newton_tol, settings.max_newton
        self.lband, self.uband = system.lband, system.uband
        self.res = np.empty(n)
        # the banded solve's work arrays: LAPACK's LU factors and pivots
        self.lu = np.zeros((n, 2 * self.lband + self.uband + 1))
        self.pivots = np.zeros(n, np.int64)
        self.differential = np.ones(n, bool)
        self.differential[system.algebraic] = False
        self.coordinates = system.coordinates
        # w · (scaled residual) = the step's change of the balance (per capacity)
        self.balance = system.balance_weights
        self.last_scaled = None
        self._scale_h, self._scale = None, None   # the row scale of the last h
        # numpy's floating-point mode at the start of the run: whether an underflow
        # would raise or warn (numpy's default ignores it)
        self._underflow_reported = np.geterr()["under"] != "ignore"
        #: (lo, hi) that replaces the coordinates' box (the continuation's stages), or None
        self.box_override = None

    # -- the scaled residual and the round-off floor ------------------------------------

    def scaled_residual(self, t1, y, y_old, h) -> float:
        """‖F(t1, y, (y − y_old)/h)‖₂ with the differential rows times h (every row
        is then a dimensionless content mismatch); F is left in ``res``."""
        self.system.residual(t1, y, (y - y_old) / h, self.res)
        self.stats.residual_evaluations += 1
        r = self.res * self._row_scale(h)
        self.last_scaled = r
        with self._underflow_ignored():   # tiny rows of a nearly dry sheet
            norm = float(np.sqrt(r @ r))
        if not math.isfinite(norm):
            raise _NewtonFailure("the residual became non-finite")
        return norm

    def _underflow_ignored(self):
        """``np.errstate(under="ignore")``, or no context where numpy ignores an
        underflow already (entering an errstate costs more than a residual's numpy
        glue)."""
        return np.errstate(under="ignore") if self._underflow_reported else _NO_CONTEXT

    def _row_scale(self, h) -> np.ndarray:
        """h at the differential rows, 1 at the others (cached for the last h): the
        residual times it is the scaled residual."""
        if h != self._scale_h:
            self._scale = np.where(self.differential, h, 1.0)
            self._scale_h = h
        return self._scale

    def balanced(self) -> bool:
        """The last scaled residual keeps the balance to round-off."""
        return (self.balance is None
                or abs(float(self.balance @ self.last_scaled)) <= _BALANCE_TOL)

    def at_floor(self, norm, rows, vals, h) -> bool:
        """``norm`` is at the scaled residual's round-off floor (a few hundred ulps of
        its largest Jacobian entry, rows scaled like the residual, times O(1)
        unknowns; at least ``_STAGNATION_RESIDUAL``) and the step keeps the balance."""
        if norm > _STAGNATION_RESIDUAL:
            floor = 1e3 * np.finfo(float).eps * float(
                np.abs(vals * np.where(self.differential[rows], h, 1.0)).max())
            if norm > floor:
                return False
        return self.balanced()

    def _stagnated(self, norm: float) -> None:
        """Count a solve accepted on a stall rule, with its residual."""
        self.stats.newton_stagnations += 1
        self.stats.newton_residual_max = max(self.stats.newton_residual_max, norm)

    def conserve(self, t1, y, y_old, h, rows, cols, vals):
        """A stagnated step's state ``y`` (the last residual evaluated) with its discrete
        balance made exact: ``y`` moved by the Newton update of the balance alone, or
        ``y`` itself.

        A stall rule accepts a state whose scaled residual r keeps the balance only to
        ``_BALANCE_TOL`` of the capacity, and the residues w·r have one sign step after
        step (MondiNF curl test, Mesh(800), Δt = 1e-3 s: ≈ 1e-14 each, 1.2e-10 of the
        absorbed volume over 2000 steps). w·r is linear in the state (the storage is the
        change of content, the fluxes cancel between neighbours), so the update δx of
        J δx = (w·r) v/(w·v) with v = max(w, 0) (J: the Newton matrix of the last
        iterate, ``rows, cols, vals`` of ``_direction``, in its coordinates) zeroes it
        to round-off and moves each row of the liquid held by about w·r only, the
        absorbed volumes' rows not at all (what entered stays the inflow). Made only
        where |w·r| is above an ulp of the liquid's sum, and taken only if it changes no
        unknown by more than ``newton_tol``, lowers |w·r| and leaves ‖r‖ within its
        floor: the state is still the step's solution to the tolerance."""
        if self.balance is None:
            return y
        r_y, f_y = self.last_scaled, self.res.copy()   # y's (the caller's last residual)
        norm = float(np.sqrt(r_y @ r_y))
        b = float(self.balance @ r_y)
        # below an ulp of the liquid's sum w·r is the summation's own round-off: moving
        # the state by it would only decide differently between runs equal to round-off
        # (a scene and its mirror image)
        if abs(b) <= np.finfo(float).eps * float(np.abs(self.balance)
                                                 @ (np.abs(y) + np.abs(y_old))):
            return y
        # the rows of the liquid held (w > 0) take the correction, the absorbed volumes
        # (w < 0) keep theirs: what entered stays the inflow (a dose stays the dose)
        v = np.maximum(self.balance, 0.0)
        rhs = b / float(self.balance @ v) * np.where(self.differential, v / h, v)
        try:
            dx = self._solve(rows, cols, vals, rhs)
        except (linalg.LinAlgError, ValueError):
            return y
        if dx is None:
            return y
        if self.coordinates is None:
            y_new = y - dx
        else:
            # from y's own coordinates (the matrix is the last iterate's), unclipped: a fiber
            # at S_f = 0 or 1 clipped back would keep part of the correction's liquid
            # (a one-signed 3e-15 of the capacity per step left of 1e-14)
            y_new = self.coordinates.to_state(self.coordinates.to_coordinates(y) - dx)
        if not (np.isfinite(y_new).all() and np.max(np.abs(y_new - y)) <= self.newton_tol):
            return y
        new_norm = self.scaled_residual(t1, y_new, y_old, h)
        if (abs(float(self.balance @ self.last_scaled)) < abs(b)
                and new_norm <= max(norm, _STAGNATION_RESIDUAL)):
            self.stats.balance_corrections += 1
            return y_new
        self.last_scaled, self.res[:] = r_y, f_y   # y's residual again
        return y

    def newton(self, t1, y, y_old, h, max_it, tol, give_up, crawl=False,
               redistribution=False):
        """Damped Newton from ``y``: (y, converged, iterations).

        In the system's Newton coordinates x(y) if it has them, clipped to their
        physical box while far from the solution; the update is halved until the
        scaled residual decreases (Armijo). Converged when the full, undamped
        update changes no unknown by more than ``tol``; a damped update that
        changes none by more than ``tol`` is accepted too if the residual is at most
        ``_STAGNATION_RESIDUAL`` (a floor the update cannot lower), and counted; so is
        an iterate after two successive iterations that each lowered the residual by
        less than 10 % if it is at the residual's round-off floor with the liquid
        balance kept (``at_floor``).
        ``give_up``: True: stop early once two successive iterations reduce the
        residual by less than 10 %, the line search cut the update below 1 %, or
        it stagnated above that floor (the continuation then takes over); None:
        stop when the line search finds no decrease at all, when full updates
        converge only linearly (``_LINEAR_STEPS``), or when damped updates make no
        progress (``_STUCK_STEPS``; the caller then changes coordinates); False:
        never stop early. ``crawl`` (with ``give_up`` True): stop too once a front
        crawls one cell per iteration (``_Crawl``; ``redistribution``: no face held)."""
        norm = self.scaled_residual(t1, y, y_old, h)
        slow = linear = stuck = 0
        box = self.coordinates is not None
        crawl = _Crawl(self.coordinates if give_up and crawl else None, y, redistribution)
        final = tol == self.newton_tol
        for it in range(1, max_it + 1):
            x, rows, cols, vals, dx = self._direction(t1, y, y_old, h)
            found, y_try, new_norm, lam, box, change = self._line_search(
                t1, x, dx, y, y_old, h, norm, tol, box)
            if found is _CONVERGED:
                return y_try, True, it
            if found is _NO_DESCENT:
                # no decrease even at λ = 1/4096: at the residual's round-off floor
                # the iterate is converged (elsewhere the tiny step is taken)
                if final and norm <= _STAGNATION_RESIDUAL * 1e6:
                    self.scaled_residual(t1, y, y_old, h)   # the balance of y itself
                    if self.at_floor(norm, rows, vals, h):
                        self._stagnated(norm)
                        return self.conserve(t1, y, y_old, h, rows, cols, vals), True, it
                if give_up is not False:
                    # no descent along the Newton direction: the linearisation in
                    # these coordinates is not trustworthy here (a caller that can
                    # change the coordinates does; an ascent step would not help)
                    return y, False, it
            slow = slow + 1 if new_norm > 0.9 * norm else 0
            if give_up is None:
                linear = self._linear_count(linear, lam, norm, new_norm, dx, rows, cols,
                                            vals, h)
                stuck = stuck + 1 if (lam < _STUCK_LAMBDA and new_norm
                                       > (1.0 - _STUCK_DECREASE) * norm) else 0
                if linear >= _LINEAR_STEPS or stuck >= _STUCK_STEPS:
                    return y_try, False, it
            if change is None:
                change = np.abs(y_try - y).max()
            if slow >= 2 and final and self.at_floor(new_norm, rows, vals, h):
                # two iterations in a row without a 10 % decrease, at the residual's
                # round-off floor with the balance kept: the full update there is
                # round-off amplified by the Newton matrix (saturated zones in
                # pressure coordinates), further iterations cannot improve the step
                self._stagnated(new_norm)
                return self.conserve(t1, y_try, y_old, h, rows, cols, vals), True, it
            y, norm = y_try, new_norm
            if change <= tol and final and self.at_floor(norm, rows, vals, h):
                # the line search stagnates at a point the full update does not improve
                # (a residual floor): accepted as before, but counted and its residual
                # reported
                self._stagnated(norm)
                return self.conserve(t1, y, y_old, h, rows, cols, vals), True, it
            if give_up and (slow >= 2 or lam < 0.01 or change <= tol
                            or crawl.crawling(y, norm)):
                return y, False, it
        return y, False, max_it

    def _direction(self, t1, y, y_old, h):
        """The Newton update at ``y`` (right-hand side: the residual left in ``res``):
        ``(x, rows, cols, vals, dx)`` with the coordinates x and the Jacobian entries."""
        yp = (y - y_old) / h
        with self._underflow_ignored():   # products of a dry node's round-off (~1e-160)
            if self.coordinates is None:
                x = y
                rows, cols, vals = self.system.jacobian_entries(t1, y, yp, 1.0 / h)
            else:
                x, rows, cols, vals = self.coordinates.jacobian_entries(t1, y, yp, 1.0 / h)
        self.stats.jacobian_evaluations += 1
        try:
            dx = self._solve(rows, cols, vals, self.res)
        except (linalg.LinAlgError, ValueError) as err:
            raise _NewtonFailure(f"singular Newton matrix ({err})") from None
        if dx is None:
            raise _NewtonFailure("Newton produced a non-finite update")
        return x, rows, cols, vals, dx

    def _solve(self, rows, cols, vals, rhs):
        """``_banded_update`` in this run's bands and work arrays."""
        return _banded_update(rows, cols, vals, rhs, self.lband, self.uband, self.lu,
                              self.pivots)

    def _line_search(self, t1, x, dx, y, y_old, h, norm, tol, box):
        """Halve the update ``dx`` until the scaled residual decreases (12 times at
        most): ``(outcome, y_try, new_norm, lam, box, change)``, the outcome
        ``_CONVERGED`` (the full update is below ``tol``), ``_DESCENT`` or
        ``_NO_DESCENT`` (then the last trial); ``change``: the largest change of an
        unknown from ``y`` to ``y_try`` if it was computed (the full update), else
        None."""
        coordinates = self.coordinates
        lam = 1.0
        n = len(x)
        for _ in range(12):
            clipped = False
            if coordinates is None:
                x_try = y_try = x - lam * dx
            else:
                x_try, x_kept = np.empty(n), np.empty(n)
                bounds = (coordinates.relaxed_bounds if not box else coordinates.bounds
                          if self.box_override is None else self.box_override)
                clipped = damped_update(x, dx, lam, *bounds, x_try, x_kept)
                if not box:
                    x_try, clipped = x_kept, False
                y_try = coordinates.to_state(x_kept)
            change = None
            if lam == 1.0:
                change = np.abs(y_try - y).max()
                if change <= tol:
                    if not clipped:   # the full Newton update is below the tolerance
                        norm = self.scaled_residual(t1, y_try, y_old, h)
                        self.stats.newton_residual_max = max(
                            self.stats.newton_residual_max, norm)
                        return _CONVERGED, y_try, norm, lam, box, change
                    # a point on the box is no solution: the step's solution lies just
                    # outside (e.g. S_p < 0 where fast fibers drain a node); go on
                    # unboxed
                    box = False
            new_norm = self.scaled_residual(t1, y_try, y_old, h)
            if new_norm <= (1.0 - 1e-4 * lam) * norm or new_norm == 0.0:
                return _DESCENT, y_try, new_norm, lam, box, change
            if clipped and lam == 1.0:
                # the clipped step fails: the solution may lie just outside the
                # box (see above); the full update, if it decreases the residual
                y_free = coordinates.to_state(x_try.clip(*coordinates.relaxed_bounds))
                free_norm = self.scaled_residual(t1, y_free, y_old, h)
                if free_norm <= (1.0 - 1e-4) * norm:
                    return _DESCENT, y_free, free_norm, lam, False, None
            lam *= 0.5
            self.stats.line_search_backtracks += 1
        return _NO_DESCENT, y_try, new_norm, lam, box, None

    def _linear_count(self, linear, lam, norm, new_norm, dx, rows, cols, vals, h) -> int:
        """Successive full updates that converged only linearly where the largest update
        sits at a degenerate column (|∂F_k/∂x_k| small: a node near a law's dry
        cut-off)."""
        k_big = int(np.argmax(np.abs(dx)))
        on_diag = (rows == k_big) & (cols == k_big)
        degenerate = float(np.abs(vals[on_diag]).sum()) * (
            h if self.differential[k_big] else 1.0) < _LINEAR_DIAGONAL
        return linear + 1 if (lam == 1.0 and new_norm > _LINEAR_RATE * norm
                              and new_norm < _LINEAR_BELOW and degenerate) else 0


class _Crawl:
    """Whether Newton is carrying a wetting front across dry cells one per iteration
    (the linearisation at a dry node does not see its dry neighbour): the wetted set
    grew by exactly one node in each of the last ``_CRAWL_STEPS`` iterations while the
    residual stayed above ``_CRAWL_RESIDUAL``. Such a solve needs as many iterations
    as the front has cells to cross; the continuation places the front at once.
    ``redistribution`` (no face held): a front fed only by the liquid behind it
    advances by one node in some iterations and by none in others, so there the
    wetted set need only grow by at most one node in each of those iterations, by
    ``_CRAWL_GROWTH`` since the start, above ``_CRAWL_RESIDUAL_FREE``."""

    def __init__(self, coordinates, y, redistribution=False):
        self.coordinates = coordinates
        self.wetted = coordinates.wetted(y) if coordinates is not None else 0
        self.start = self.wetted
        self.run = 0
        self.redistribution = redistribution

    def crawling(self, y, norm) -> bool:
        """Record the iterate ``y`` (residual ``norm``): is the front crawling?"""
        if self.coordinates is None:
            return False
        wetted = self.coordinates.wetted(y)
        if self.redistribution:
            self.run = self.run + 1 if 0 <= wetted - self.wetted <= 1 else 0
            self.wetted = wetted
            return (self.run >= _CRAWL_STEPS and wetted - self.start >= _CRAWL_GROWTH
                    and norm > _CRAWL_RESIDUAL_FREE)
        self.run = self.run + 1 if wetted == self.wetted + 1 else 0
        self.wetted = wetted
        return self.run >= _CRAWL_STEPS and norm > _CRAWL_RESIDUAL


class _StepSolver:
    """One backward-Euler step solve after another for one run: Newton from the guess,
    and the continuation when it stalls (its stages, and the ordered sweep)."""

    def __init__(self, settings: "BackwardEuler", system: DAESystem, n: int,
                 stats: SolverStats):
        self.nt = _Newton(settings, system, n, stats)
        self.stats = stats
        self.newton_tol, self.max_newton = settings.newton_tol, settings.max_newton
        self.coordinates = self.nt.coordinates
        # the continuation needs a permeability floor and pressure coordinates
        self.continuation = self.coordinates is not None
        self.used = 0   # Newton iterations of the current step solve
        self.held_since = None   # start of the segment [s]: when its faces became held
        self.held = True   # whether the current step has a face held
        #: whether the coordinates hold a face (their stretch is not None), once known
        self.faces_held = False

    def step(self, t0, y_old, h, y_guess):
        """One backward-Euler step of size h: (y, ẏ), or raise _NewtonFailure.

        Newton in the generalised saturations u from ``y_guess`` or the similarity
        predictor (``_predict``). If it stops next to the solution (residual below
        ``_NEAR_RESIDUAL``), the final Newton finishes from there; if it stalls (a
        wetting front crossing dry cells, where the linearisation moves it one
        cell per iteration; or a wide zone near equilibrium whose pressures must
        shift together, where the curvature of p_c(u) limits the step), a
        continuation builds a start from ``y_old`` instead (``_continue``).
        Every iteration counts against ``max_newton``."""
        t1 = t0 + h
        stats = self.stats
        self.used = 0
        ok = False
        try:
            start, held = self._predict(t0, t1, y_old, h, y_guess)
            self.held = held
            # a front crawling from a predicted start (the front did not move as √t),
            # with no face held (liquid redistributing after a dose) or in a strip's
            # first step from its uniform start (the front has tens to hundreds of cells
            # to cross: MondiCF strip, Mesh(800), Δt = 1 s, 24 iterations of one cell
            # each before the 10 % rule stopped it) is handed to the continuation at once
            first_open_ended = (self.continuation and t0 == self.held_since
                                and self.coordinates.open_ended)
            y, ok, self.used = self.nt.newton(t1, start.copy(), y_old, h, self.max_newton,
                                           self.newton_tol, self.continuation,
                                           crawl=(start is not y_guess or not held
                                                  or first_open_ended),
                                           redistribution=not held)
            if (not ok and self.continuation and self.used < self.max_newton
                    and self.nt.scaled_residual(t1, y, y_old, h) < _NEAR_RESIDUAL):
                # stalled next to the solution (a law's degenerate dry end, where
                # Newton in u converges only linearly): finish it in p, then u
                self.coordinates.use("p")
                y_near, ok = self._final_newton(t1, y, y_old, h)
                y = y_near if ok else y
            if (not ok and self.continuation and held and t0 == self.held_since
                    and self.coordinates.self_similar and self.used < self.max_newton):
                # the segment's first step: a front to carry far into a dry domain
                y_first, ok = self._cascade(t0, y_old, h)
                y = y_first if ok else y
            if not ok and self.continuation and self.used < self.max_newton:
                y, ok = self._continue(t1, y_old, h)
        finally:
            if self.continuation:
                self.coordinates.set_permeability_floor(0.0)
                self.coordinates.use("u")
            stats.newton_iterations += self.used
            stats.newton_solves += 1
            stats.newton_iterations_max = max(stats.newton_iterations_max, self.used)
        if not ok:
            raise _NewtonFailure("Newton did not converge in "
                                 f"{count(self.max_newton, 'iteration')}")
        return y, (y - y_old) / h

    def _predict(self, t0, t1, y_old, h, y_guess):
        """Newton's start and whether a face is held: ``y_guess``, or, where faces are
        held since t_s = ``held_since`` < t0 and a front is still inside the sheet,
        ``y_old`` stretched away from them by √((t1 − t_s)/(t0 − t_s)) (where the
        similarity solution of a sheet wetted from held faces has its front at t1).

        From ``y_old`` Newton moves a front across dry cells one cell per iteration
        (the linearisation at a dry node does not see its dry neighbour); a start with
        the front near its new position needs no crawl. Only the start changes: the
        step's equations and their solution do not."""
        ts = self.held_since
        if not self.continuation:
            return y_guess, True
        ratio = math.sqrt((t1 - ts) / (t0 - ts)) if t0 > ts else 1.0
        wetted = None
        if self.faces_held:
            # a stretch wets no node more than the start where every node is wet:
            # not built (its result would not be used)
            wetted = self.coordinates.wetted(y_old)
            if ratio == 1.0 or wetted >= self.coordinates.nodes:
                return y_guess, True
        guess = self.coordinates.stretched(y_old, ratio)
        self.faces_held = guess is not None   # stretched: None where no face is held
        if guess is None:
            return y_guess, False
        if wetted is None:
            wetted = self.coordinates.wetted(y_old)
        if ratio == 1.0 or self.coordinates.wetted(guess) <= wetted:
            return y_guess, True     # no front to carry (e.g. the sheet is all wet)
        self.stats.predictions += 1
        return guess, True

    def _cascade(self, t0, y_old, h):
        """The segment's first step from ``y_old`` by its self-similarity: (y, converged).

        The same step made ``_CASCADE_RATIO``² times shorter, again and again, until
        Newton from ``y_old`` solves it (its front crosses only a few cells); then each
        solution, stretched by the ratio away from the held faces (``stretched``: the
        step's x/√h invariance, exact for a homogeneous strip from a uniform start,
        approximate with fibers and layers), is the start of the step ratio² times
        longer, up to ``h``. The shorter steps only build the start; their iterations
        count in ``used``. Gives up (the continuation takes over) when a level does
        not converge."""
        r = _CASCADE_RATIO
        for bottom in range(1, _CASCADE_LEVELS + 1):
            h_level = h / r ** (2 * bottom)
            if (self.nt.scaled_residual(t0 + h_level, y_old, y_old, h_level)
                    > _CASCADE_START and bottom < _CASCADE_LEVELS):
                continue   # the start would fill more than a node: shorter still
            y, ok = self._cascade_level(t0, y_old.copy(), y_old, h_level)
            if ok:
                break
            if self.used >= self.max_newton:
                return y_old, False
        else:
            return y_old, False
        for level in range(bottom - 1, -1, -1):
            start = self.coordinates.stretched(y, r, inlet_pressure=True)
            if start is None or self.coordinates.wetted(start) >= self.coordinates.nodes:
                # the stretched front reaches the far end: the step is no longer that
                # of a semi-infinite domain (a sheet wetted through), the continuation's
                return y_old, False
            # from a placed front: Newton to the end unless it finds no descent (the
            # first Newton's rule of 10 % per iteration gave up next to the inlet,
            # where the stretched start is coarsest, at λ = 1/16)
            y, ok = self._cascade_level(t0, start, y_old, h / r ** (2 * level), None)
            if not ok:
                return y_old, False
        return y, True

    def _cascade_level(self, t0, start, y_old, h, give_up=True):
        """Newton in u for the step ``h`` from ``y_old``, started at ``start``, stopped
        early (the stall and crawl rules of the first Newton): (y, converged)."""
        self.coordinates.use("u")
        y, ok, k = self.nt.newton(t0 + h, start, y_old, h, self.max_newton - self.used,
                                  self.newton_tol, give_up, crawl=True)
        self.used += k
        return y, ok

    def _stage(self, t1, y, y_old, h, max_it, tol, give_up):
        """One Newton stage of a continuation, counted in ``used``: (y, converged)."""
        y, ok, k = self.nt.newton(t1, y, y_old, h, max_it, tol, give_up)
        self.used += k
        return y, ok

    def _continue(self, t1, y_old, h):
        """The continuation from ``y_old``: (y, converged).

        In pressure coordinates: Newton on the problem with δ K_sat added to every
        permeability, δ = 10⁻¹ then 10⁻³ (and 10⁻⁶ when no face is held; a few
        iterations each, to a loose tolerance), then Newton on the step itself
        (δ = 0) to ``newton_tol``; if that finds no descent or converges only
        linearly (nodes near a law's dry cut-off, where the content hardly depends
        on p_c), it goes on in u from where it stopped; with no face held, if that
        fails, the same final Newton from ``y_old``; if that stalls too, one
        ordered nonlinear Gauss–Seidel sweep (counted as one iteration) and Newton in
        p, then in u."""
        self.stats.continuations += 1
        y = self._permeability_floors(t1, y_old, h)
        y, ok = self._final_newton(t1, y, y_old, h)
        if not ok and not self.held and self.used < self.max_newton:
            # again from y_old: the floors' iterate holds liquid on every node (they
            # conduct into the dry nodes), which a zone of tiny storage cannot dry back
            self.coordinates.use("p")
            y_again, ok = self._final_newton(t1, y_old.copy(), y_old, h)
            y = y_again if ok else y
        if not ok and self.used < self.max_newton:
            y, ok = self._after_sweep(t1, y, y_old, h)
        return y, ok

    def _permeability_floors(self, t1, y_old, h):
        """The continuation's start: a few Newton iterations in p on the problem with
        each permeability floor of ``_FLOORS`` in turn (and ``_REDISTRIBUTION_FLOOR``
        when no face is held), from ``y_old``; from stage ``_MONOTONE_FROM_STAGE`` on,
        the coordinates' monotone unknowns (fibers) are kept at or above their value
        in ``y_old``."""
        coordinates = self.coordinates
        coordinates.use("p")
        y = y_old.copy()
        # the later stages' box: monotone unknowns at least at the step's start (a
        # bound the step's solution keeps wherever its pores are not overdrawn; the
        # stages only build the final Newton's start, which has the physical box)
        lo, hi = (b.copy() for b in coordinates.bounds)
        grow = coordinates.monotone
        lo[grow] = np.maximum(lo[grow], np.minimum(y_old[grow], hi[grow]))
        floors = _FLOORS if self.held else _FLOORS + (_REDISTRIBUTION_FLOOR,)
        try:
            for stage, delta in enumerate(floors):
                coordinates.set_permeability_floor(delta)
                self.nt.box_override = (lo, hi) if stage >= _MONOTONE_FROM_STAGE else None
                y, _ = self._stage(t1, y, y_old, h, min(_STAGE_ITERATIONS,
                                                        self.max_newton - self.used),
                                   _STAGE_TOL, False)
        finally:
            self.nt.box_override = None
        coordinates.set_permeability_floor(0.0)
        return y

    def _final_newton(self, t1, y, y_old, h):
        """Newton on the step itself in p, then (no descent, or only linear
        convergence) in u from where it stopped: (y, converged)."""
        y, ok = self._stage(t1, y, y_old, h, max(self.max_newton - self.used, 0),
                            self.newton_tol, None)
        if not ok and self.used < self.max_newton:
            # no descent, or only linear convergence, in pressure coordinates: at
            # nodes near the Brooks–Corey / van Genuchten dry cut-off the content
            # hardly depends on p_c (dθ/dx ~ λ s_c with x = p_c/p_c,max), the Newton
            # matrix is nearly singular there and the full update overshoots past the
            # cut-off; in u the same nodes are well conditioned
            self.coordinates.use("u")
            y, ok = self._stage(t1, y, y_old, h, self.max_newton - self.used,
                                self.newton_tol, True)
        return y, ok

    def _after_sweep(self, t1, y, y_old, h):
        """Still no progress: an ordered sweep solves each node's own rows, which no
        global Newton direction lowered (e.g. a node whose content and inflow follow
        two layers' very different laws); one iteration; then Newton in p, and in u,
        to the end: (y, converged)."""
        ok = False
        norm = self.nt.scaled_residual(t1, y, y_old, h)
        y_swept = self.sweep(t1, y, y_old, h)
        self.used += 1
        if self.nt.scaled_residual(t1, y_swept, y_old, h) < norm:
            y = y_swept
            self.coordinates.use("p")
            y, ok = self._stage(t1, y, y_old, h, self.max_newton - self.used,
                                self.newton_tol, None)
        if not ok and self.used < self.max_newton:
            self.coordinates.use("u")
            y, ok = self._stage(t1, y, y_old, h, self.max_newton - self.used,
                                self.newton_tol, False)
        return y, ok

    def sweep(self, t1, y, y_old, h):
        """One ordered nonlinear Gauss–Seidel sweep from ``y``: the new state.

        Node by node in the potential ordering of ``sweep_blocks`` (from the held
        faces into the sheet), each node's unknowns (θ, S_f) are solved on the
        node's own rows with every other unknown fixed: damped Newton in u on the
        node's 2×2 (1×1 without fibers) block of difference quotients, to a block
        residual of ``_SWEEP_TOL`` or ``_SWEEP_LOCAL`` iterations; then each
        absorbed volume on its own row."""
        self.stats.ordered_sweeps += 1
        coordinates = self.coordinates
        kind = coordinates.kind
        coordinates.use("u")
        try:
            blocks = coordinates.sweep_blocks(y)
            self.nt.scaled_residual(t1, y, y_old, h)
            r = self.nt.last_scaled
            x = coordinates.to_coordinates(y)
            for blk in blocks:
                x, y, r = _solve_block(self.nt, coordinates, t1, y_old, h, blk, x,
                                       y, r)
        finally:
            coordinates.use(kind)
        return y


def _solve_block(nt, coordinates, t1, y_old, h, blk, x, y, r):
    """The ordered sweep's local damped Newton on the rows ``blk`` (``nt``: the run's
    :class:`_Newton`): (x, y, r) after it."""
    lo, hi = coordinates.bounds
    for _ in range(_SWEEP_LOCAL):
        n_blk = float(np.sqrt(r[blk] @ r[blk]))
        if n_blk <= _SWEEP_TOL:
            break
        a = np.empty((len(blk), len(blk)))
        for j, c in enumerate(blk):
            e = 1e-7 * max(1.0, abs(x[c]))
            x_e = x.copy()
            x_e[c] += e
            nt.scaled_residual(t1, coordinates.to_state(x_e), y_old, h)
            a[:, j] = (nt.last_scaled[blk] - r[blk]) / e
        try:
            d = np.linalg.solve(a, r[blk])
        except np.linalg.LinAlgError:
            break
        lam = 1.0
        for _ in range(6):
            x_try = x.copy()
            x_try[blk] = np.clip(x[blk] - lam * d, lo[blk], hi[blk])
            y_try = coordinates.to_state(x_try)
            nt.scaled_residual(t1, y_try, y_old, h)
            r_try = nt.last_scaled
            if float(np.sqrt(r_try[blk] @ r_try[blk])) < n_blk:
                x, y, r = x_try, y_try, r_try
                break
            lam *= 0.5
        else:
            break   # no decrease of this node's rows: leave it
    return x, y, r


@dataclass(frozen=True)
class BackwardEuler:
    """Fixed-step backward Euler (thesis ch. 3): the accuracy and speed baseline.

    Each step solves ``F(t+Δt, y, (y − y_n)/Δt) = 0`` for ``y`` by Newton's
    method with the system's analytic Jacobian (``∂F/∂y + ∂F/∂ẏ / Δt``) in
    banded form (LAPACK ``gbsv``'s elimination as one compiled loop,
    :func:`~mol_paper.integrate.newton_kernels.banded_solve`).
    The residual is the one IDA sees; its storage term is the change of the
    liquid content, so each step conserves liquid up to the Newton tolerance; a step
    accepted at the residual's round-off floor is then moved (by at most
    ``newton_tol``) so that its discrete balance is exact, else those residues add up
    over the steps.

    Parameters
    ----------
    dt : float or None
        Step [s] (the first step, if ``growth`` > 1). None (default):
        uniform 1e-4 s steps (``DEFAULT_DT``); :func:`mol_paper.simulate` makes it the
        scene's grid (``scene_solver``, ``from mol_paper.simulate import scene_solver``):
        1e-4 s through a sheet; along a wicking strip a geometric grid from 1e-4 s
        growing by ``STRIP_GROWTH`` = 1.02 (unless another ``growth`` is given).
    growth : float
        Each step is ``growth`` times the previous one (1: uniform steps; > 1: a
        geometric grid, the second baseline), up to ``dt_max``.
    dt_max : float
        Largest step of a geometric grid [s].
    newton_tol : float
        Newton has converged when the full (undamped) Newton update changes no
        unknown (all O(1)) by more than this.
    max_newton : int
        Newton iterations per step solve before the run fails (all of them: the
        continuation's included). 100: where the exact Newton has to carry a wetting
        front across many cells it advances about one cell per iteration (the
        permeability vanishes in dry pores), which took up to 66 iterations in a
        step before the similarity predictor and the third permeability floor (plain
        curl test, 800 nodes, Δt = 10 s: liquid redistributing after the dose) and up
        to 32 in the cases of docs/backward_euler.md since; a solve that makes no
        progress is stopped earlier by the stall rules.
    max_wall_time : float
        Seconds after which the run is aborted with an error [s].

    Notes
    -----
    Newton iterates in generalised saturations u (smooth pressures and fluxes), from
    the last state or, while faces are held and a front is inside the sheet, from the
    last state stretched away from the held faces by √((t_{n+1} − t_s)/(t_n − t_s))
    (t_s: when the faces became held; the front of a sheet wetted from held faces
    moves as distance/√t), so that Newton need not carry the front cell by cell. When
    it stalls — a wetting front crossing many dry cells in one step (the linearisation
    at a dry node does not see its dry neighbour, so Newton moves the front one cell
    per iteration), or a wide zone near equilibrium whose pressures must shift together
    — the start is rebuilt by a continuation from the step's initial state, in
    capillary-pressure coordinates: a few iterations on the problem with a
    permeability floor δ K_sat (δ = 0.1, then 1e-3, and 1e-6 when no face is held),
    then Newton on the step itself. Before that, the first step of a segment along a
    strip of one medium without fibers (a membrane) is started from the same step made
    64, 64², … times shorter, each solution stretched by 8 (the step from a uniform
    state is a profile of x/√Δt), since the floors smear a strip's front over its whole
    length.
    Where Newton in both coordinates still finds no descent, one ordered nonlinear
    Gauss–Seidel sweep (each node's own rows solved in turn, in the direction liquid
    flows) restarts it. The accepted state always solves the requested step of the
    model (δ = 0) to ``newton_tol``; no step is split. ``stats`` counts the Newton
    iterations (total, mean and max per step solve; a sweep counts as one), line-search
    halvings, continuations, sweeps, predicted starts and the largest scaled residual a
    step was accepted with (docs/backward_euler.md).

    Outputs between two steps are interpolated linearly (the scheme's own
    order). An event (a dose absorbed) inside a step is located by Brent's
    method on the step fraction: each trial is a backward-Euler step of that
    fraction of Δt from the step's start, and the run ends at the root, so the
    absorbed volume at the switch matches the dose to the root tolerance
    (1e-12 Δt in time).
    """

    dt: float | None = None
    growth: float = 1.0
    dt_max: float = math.inf
    newton_tol: float = 1e-10
    max_newton: int = 100
    max_steps: int = 50_000_000
    max_wall_time: float = 600.0

    def __post_init__(self) -> None:
        if self.dt is not None and not (math.isfinite(self.dt) and 0.0 < self.dt):
            raise ValueError(f"BackwardEuler.dt = {self.dt!r} must be a positive finite step [s]")
        if not (math.isfinite(self.growth) and 1.0 <= self.growth <= 10.0):
            raise ValueError(f"BackwardEuler.growth = {self.growth!r} is outside the allowed "
                             "range [1, 10]")
        dt = DEFAULT_DT if self.dt is None else self.dt
        if not self.dt_max >= dt:
            raise ValueError(f"BackwardEuler.dt_max = {self.dt_max!r} must be ≥ dt = {dt!r}")
        if not (0.0 < self.newton_tol < 1e-2):
            raise ValueError(f"BackwardEuler.newton_tol = {self.newton_tol!r} is outside the "
                             "allowed range (0, 1e-2)")
        if not (isinstance(self.max_newton, int) and self.max_newton >= 1):
            raise ValueError(f"BackwardEuler.max_newton = {self.max_newton!r} must be a "
                             "positive integer")
        if not (isinstance(self.max_steps, int) and not isinstance(self.max_steps, bool)
                and self.max_steps >= 1):
            raise ValueError(f"BackwardEuler.max_steps = {self.max_steps!r} must be a positive "
                             "integer")
        if not (isinstance(self.max_wall_time, (int, float))
                and not isinstance(self.max_wall_time, bool) and self.max_wall_time > 0):
            raise ValueError(f"BackwardEuler.max_wall_time = {self.max_wall_time!r} must be a "
                             "positive time [s] (math.inf: no limit)")

    def run(self, system: DAESystem, t_start: float, y0, yp0, t_out,
            t_stop: float | None = None, *, progress=None) -> Segment:
        """Integrate ``system`` from ``t_start`` [s] to ``t_stop`` [s] (or an event),
        recording the states at the increasing output times ``t_out`` [s] on the way.

        ``y0``, ``yp0``: initial state and derivative, ``(n,)``; ``progress(t, steps)``,
        if given, is called on every accepted step.
        """
        check_system(system, "BackwardEuler")
        stats = SolverStats()
        n = len(y0)
        rec = OutputRecorder(t_out, t_stop, n, stats)
        solver = _StepSolver(self, system, n, stats)
        solver.held_since = float(t_start)
        events = _Events(system)

        def finish(failed_message=None, t_now=None, y_now=None, yp_now=None):
            stats.step_attempts = stats.steps
            return rec.finish(failed_message, t_now, y_now, yp_now)

        y = np.asarray(y0, float).copy()
        yp = np.asarray(yp0, float).copy()
        t = float(t_start)
        while rec.pending and rec.next_output <= t:
            rec.add(y)
        g_old = events(t, y, yp) if events.n else None
        h = DEFAULT_DT if self.dt is None else self.dt
        deadline = rec.clock + self.max_wall_time
        t_end = rec.t_end
        # a run after the first counts its steps from its own start, where the held faces
        # changed (a dose began or was absorbed): "after 0 steps" alone reads as the
        # first step of the whole simulation
        since = f" since this phase began at t = {t:.6g} s" if t > 0.0 else ""
        while t < t_end:
            h_now = min(h, t_end - t)
            if t_end - (t + h_now) <= 1e-12 * max(t_end, 1.0):
                h_now = t_end - t        # do not leave a sliver of a step
            try:
                y_new, yp_new = solver.step(t, y, h_now, y)
            except _NewtonFailure as err:
                return finish(f"backward Euler failed at t = {t:.6g} s (step {h_now:.3g} s, "
                              f"after {count(stats.steps, 'step')}{since}): {err}", t, y, yp)
            t_new = t + h_now
            fired = ()
            if events.n:
                g_new = events(t_new, y_new, yp_new)
                crossed = np.flatnonzero((np.sign(g_new) != np.sign(g_old)) | (g_new == 0))
                if len(crossed):
                    try:
                        frac, y_new, yp_new, fired = self._locate(
                            events, solver.step, t, y, h_now, g_old, g_new, crossed)
                    except _NewtonFailure as err:
                        return finish(f"backward Euler failed locating an event after "
                                      f"t = {t:.6g} s: {err}", t, y, yp)
                    t_new = t + frac * h_now
                g_old = g_new
            if (problem := system.check_step(t_new, y_new)) is not None:
                return finish(problem, t_new, y_new, yp_new)
            stats.steps += 1
            if progress is not None:
                progress(t_new, stats.steps)
            while rec.pending and rec.next_output <= t_new:
                w = (rec.next_output - t) / (t_new - t)
                rec.add((1 - w) * y + w * y_new)
            t, y, yp = t_new, y_new, yp_new
            if fired:
                rec.seg.fired = fired
                break
            h = min(h * self.growth, self.dt_max)
            if (problem := self._over_budget(stats, t, deadline)) is not None:
                return finish(problem, t, y, yp)
        return finish(None, t, y, yp)

    def _over_budget(self, stats: SolverStats, t: float, deadline: float) -> str | None:
        """Why the run must stop after the step to ``t`` (max_steps, wall time), or None."""
        if stats.steps >= self.max_steps:
            return f"backward Euler reached max_steps = {self.max_steps} at t = {t:.6g} s"
        if time.perf_counter() > deadline:
            return (f"backward Euler exceeded max_wall_time = {self.max_wall_time:g} s at "
                    f"t = {t:.6g} s after {count(stats.steps, 'step')}")
        return None

    @staticmethod
    def _locate(events, step, t, y, h, g_old, g_new, crossed):
        """Earliest root inside the step: (fraction, y, ẏ, fired event indices).

        The step's ends are known (``g_old`` at its start, ``g_new`` after the full
        step), so Brent's method only solves the steps inside it."""
        best = None
        for i in crossed:
            def g(frac, i=i):
                if frac <= 0.0:
                    return g_old[i]
                if frac >= 1.0:
                    return g_new[i]
                y1, yp1 = step(t, y, frac * h, y)
                return events(t + frac * h, y1, yp1)[i]
            frac = 0.0 if g_old[i] == 0 else optimize.brentq(g, 0.0, 1.0, xtol=1e-12,
                                                            rtol=1e-14)
            if best is None or frac < best[0]:
                best = (frac, [int(i)])
            elif frac == best[0]:
                best[1].append(int(i))
        frac = max(best[0], 1e-14)
        y1, yp1 = step(t, y, frac * h, y)
        return frac, y1, yp1, tuple(best[1])


class _Events:
    """The system's event functions as a fresh array per call (``n`` of them)."""

    def __init__(self, system: DAESystem):
        self.system, self.n = system, system.n_events
        self.out = np.empty(self.n)

    def __call__(self, t, y, yp) -> np.ndarray:
        self.system.events(t, y, yp, self.out)
        return self.out.copy()
