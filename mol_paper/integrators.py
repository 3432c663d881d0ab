"""Time integrators for the semi-discrete DAE ``F(t, y, ẏ) = 0``.

Two integrators, :class:`IDA` (SUNDIALS, adaptive order and step) and
:class:`BackwardEuler` (the fixed-step baseline), on the same system. Rules for an
integrator (both implementations are final; no subclassing):

1. It is a frozen dataclass of settings with a method
   ``run(system, t_start, y0, yp0, t_out, t_stop=None) -> Segment``.
2. ``system`` provides ``residual(t, y, yp, res)`` (the one residual of the code
   base), ``jacobian(t, y, yp, res, cj, jac)`` (IDA's dense 2-D template) or
   ``jacobian_entries(t, y, yp, cj)`` (rows, cols, values; backward Euler) or
   ``coordinates`` (Newton coordinates for backward Euler, with their own
   ``jacobian_entries``), ``algebraic`` (indices),
   ``lband``/``uband`` and ``pattern`` (sparsity), and ``n_events`` with
   ``events(t, y, yp, out)``: functions whose first zero crossing ends the run.
   Optional: ``check_step(t, y) -> str | None``, called on every accepted step (a
   message refuses the run at that step: :class:`IntegrationError`), and
   ``deficits`` (a linear map of the state whose values IDA's error test also holds,
   see :class:`IDA`; it then uses ``jacobian_entries(t, y, yp, cj)`` too).
3. ``run`` integrates to ``t_stop`` (default: the last output time) or to the
   first event, and returns the states at every output time reached, the
   final state (``t_end, y_end, yp_end``), which events fired, and its
   statistics; on failure it raises :class:`IntegrationError` carrying the
   partial segment.
"""

from __future__ import annotations

import collections
import math
import numbers
import time
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import sksundae
from scipy import linalg, optimize, sparse

__all__ = ["IDA", "BackwardEuler", "Segment", "IntegrationError", "SolverStats"]


@dataclass
class SolverStats:
    """Work counters of a solve."""

    steps: int = 0                 #: accepted time steps
    step_attempts: int = 0         #: attempted steps (accepted + rejected)
    residual_evaluations: int = 0  #: calls of the residual, difference Jacobians included
    jacobian_evaluations: int = 0  #: Jacobian (re)evaluations
    wall_time: float = 0.0         #: seconds
    #: least share of its elapsed time a run advanced over any stall window of IDA (1: none)
    slowest_progress: float = 1.0
    # backward Euler's Newton (not reported for IDA)
    newton_iterations: int = 0        #: Newton iterations, all solves (continuation included)
    newton_solves: int = 0            #: backward-Euler step solves (event location included)
    newton_iterations_max: int = 0    #: most Newton iterations one step solve took
    line_search_backtracks: int = 0   #: halvings of a Newton update
    newton_residual_max: float = 0.0  #: largest scaled residual a step was accepted with
    newton_stagnations: int = 0       #: step solves accepted on a stall rule (round-off floor)
    continuations: int = 0            #: step solves that needed the permeability continuation
    ordered_sweeps: int = 0           #: ordered nonlinear Gauss–Seidel sweeps (backward Euler)

    @property
    def failed_steps(self) -> int:
        """Rejected step attempts (error-test or Newton failures)."""
        return max(0, self.step_attempts - self.steps)

    def add(self, other: "SolverStats") -> None:
        for name in ("steps", "step_attempts", "residual_evaluations",
                     "jacobian_evaluations", "wall_time", "newton_iterations",
                     "newton_solves", "line_search_backtracks", "continuations",
                     "newton_stagnations", "ordered_sweeps"):
            setattr(self, name, getattr(self, name) + getattr(other, name))
        self.newton_iterations_max = max(self.newton_iterations_max,
                                         other.newton_iterations_max)
        self.newton_residual_max = max(self.newton_residual_max, other.newton_residual_max)
        self.slowest_progress = min(self.slowest_progress, other.slowest_progress)

    def as_dict(self) -> dict:
        d = dict(steps=self.steps, step_attempts=self.step_attempts,
                 failed_steps=self.failed_steps,
                 residual_evaluations=self.residual_evaluations,
                 jacobian_evaluations=self.jacobian_evaluations,
                 wall_time=self.wall_time, slowest_progress=self.slowest_progress)
        if self.newton_solves:
            d.update(newton_iterations=self.newton_iterations,
                     newton_solves=self.newton_solves,
                     newton_iterations_mean=self.newton_iterations / self.newton_solves,
                     newton_iterations_max=self.newton_iterations_max,
                     line_search_backtracks=self.line_search_backtracks,
                     continuations=self.continuations,
                     newton_residual_max=self.newton_residual_max,
                     newton_stagnations=self.newton_stagnations,
                     ordered_sweeps=self.ordered_sweeps)
        return d


@dataclass
class Segment:
    """States at the output times one integrator run reached."""

    t: np.ndarray
    y: np.ndarray
    stats: SolverStats = field(default_factory=SolverStats)
    t_end: float = math.nan          #: where the run ended (t_stop or the event) [s]
    y_end: np.ndarray | None = None
    yp_end: np.ndarray | None = None
    fired: tuple = ()                #: indices of the events that ended the run


class IntegrationError(RuntimeError):
    """An integrator could not continue; ``segment`` holds what it reached."""

    def __init__(self, message: str, t: float, segment: Segment):
        super().__init__(message)
        self.t = t
        self.segment = segment


class _Recorder:
    """What a run has reached: the states at output times, and how the run ended."""

    def __init__(self, t_out, t_stop, n: int, stats: SolverStats):
        t_out = np.asarray(t_out, dtype=float)
        self.t_end = float(t_out[-1]) if t_stop is None else float(t_stop)
        self.t_out = t_out[t_out <= self.t_end]
        self.n = n
        self.k = 0                    # next output to record
        self.ts, self.ys = [], []
        self.seg = Segment(np.empty(0), np.empty((0, n)), stats)
        self.clock = time.perf_counter()

    @property
    def pending(self) -> bool:
        return self.k < len(self.t_out)

    @property
    def next_output(self) -> float:
        return self.t_out[self.k]

    def add(self, y) -> None:
        """Record ``y`` as the state at the next output time."""
        self.ts.append(self.t_out[self.k])
        self.ys.append(np.array(y, dtype=float))
        self.k += 1

    def finish(self, failed_message=None, t_now=None, y_now=None, yp_now=None) -> Segment:
        """The segment (also on failure: then raised inside an IntegrationError)."""
        seg = self.seg
        seg.t_end, seg.y_end, seg.yp_end = t_now, y_now, yp_now
        seg.t = np.array(self.ts)
        seg.y = np.array(self.ys).reshape(len(self.ts), self.n)
        seg.stats.wall_time = time.perf_counter() - self.clock
        if failed_message is not None:
            raise IntegrationError(failed_message, t_now, seg)
        return seg


class _Guard(Exception):
    """Raised inside the residual to abort a solve that runs over its wall-time budget."""


class _NonFinite(Exception):
    """Raised inside the residual when it returns nan or inf (IDA would retry forever)."""


class _Stop(Exception):
    """Raised inside the residual when IDA has stalled or reached ``max_steps``."""


class _Refused(Exception):
    """Raised inside IDA's root function when an accepted step fails ``check_step``."""


class _StepWatch:
    """Accepted steps of IDA seen from the residual's times, and the stall detector.

    IDA evaluates the residual at the time of each step attempt; a rejected attempt is
    retried from the same point with a smaller step, so an attempt was accepted exactly
    when the next attempt lies beyond it (the last one: when the run ends well). From
    the accepted times come the step sizes, ``max_steps``, the progress, and two stall
    criteria:

    * collapse: ``stall_steps`` consecutive steps each shorter than 1e-13 of the time
      reached (steps shrinking towards zero while reported successful);
    * crawl: the last ``window`` accepted steps advanced the time by less than
      ``progress`` of the time elapsed since the run started. Over any 1000 steps the
      runs of the test suite advance by ≥ 0.48 of it, those of the extremes benchmark
      by ≥ 0.12; the default 0.02 fires on mean steps below 2e-5 of the elapsed time,
      i.e. runs that would need > 50 000 steps per e-fold of simulated time.

    Once a criterion fires the watch diagnoses for ``diagnose`` more attempts before
    the run is stopped: IDA's local error estimate is a multiple (the same for every
    unknown) of the corrector − predictor difference, and the predictor is the state of
    an attempt's first residual call, so the unknowns with the largest weighted
    difference ``(y_last − y_first)/(rtol |y| + atol)`` in the rejected attempts are
    the ones failing the error test (``y``: IDA's own unknowns, whose weights these
    are; ``describe(i)`` says where they sit).
    """

    def __init__(self, t_start, stall_steps, max_steps, report, window=1000,
                 progress=0.02, diagnose=200, rtol=1e-4, atol=1e-6, describe=None):
        self.t_start = t_start
        self.reached = t_start       # last accepted step [s]
        self.last = None             # time of the open attempt [s]
        self.steps = self.attempts = self.tiny = self.nfev = 0
        self.stall_steps, self.max_steps, self.report = stall_steps, max_steps, report
        self.window, self.progress = window, progress
        self.times = collections.deque(maxlen=window + 1)   # the last accepted times [s]
        self.times.append(t_start)
        self.slowest = 1.0           # least progress over any full window (fraction)
        self.rtol, self.atol, self.describe = rtol, atol, describe
        self.n_diagnose = diagnose
        self.stall = None            # what fired, once a criterion has
        self.diagnosing = False
        self._first = self._now = None
        self._t_prev = None

    def close(self) -> None:
        """The run ended well: its last attempt was accepted."""
        if self.last is not None and self.last > self.reached:
            self._accept()

    def attempt(self, t, y=None) -> None:
        """A residual evaluation at a new time ``t`` (state ``y``): a new attempt."""
        if self.diagnosing:
            self._score(t, y)
        if self.last is not None and t > self.last:        # the open attempt was accepted
            h = self._accept()
            self.tiny = self.tiny + 1 if h <= 1e-13 * max(abs(self.reached), 1e-300) else 0
            if self.stall is None:
                if self.tiny >= self.stall_steps:
                    self._fire(f"{self.tiny} consecutive steps shorter than 1e-13·t", h)
                elif len(self.times) > self.window:
                    advanced = self.reached - self.times[0]
                    share = advanced / (self.reached - self.t_start)
                    self.slowest = min(self.slowest, share)
                    if share < self.progress:
                        self._fire(f"its last {self.window} steps advanced t by "
                                   f"{advanced:.3g} s, {share:.2g} of the "
                                   f"{self.reached - self.t_start:.3g} s elapsed (a stall: "
                                   f"< {self.progress:g}; mean step "
                                   f"{advanced / self.window:.3g} s)", h)
            if self.steps >= self.max_steps:
                raise _Stop(f"IDA reached max_steps = {self.max_steps} at "
                            f"t = {self.reached:.6g} s")
        self.last = t
        self.attempts += 1
        if self.stall is not None and self.attempts >= self.stall[2] + self.n_diagnose:
            raise _Stop(self.stall_message())

    def iterate(self, y) -> None:
        """A further residual evaluation of the open attempt (a Newton iterate)."""
        self._now = y.copy()

    def _fire(self, why, h) -> None:
        self.stall = (why, h, self.attempts)
        self.diagnosing = self.n_diagnose > 0
        n = 0 if self._first is None else len(self._first)
        self._scores = {True: np.zeros(n), False: np.zeros(n)}
        self._counts = {True: 0, False: 0}
        self._first = None

    def _score(self, t, y) -> None:
        """Close the open attempt's record (rejected if the new attempt is not beyond
        it) and open one for the attempt at ``t``."""
        if self._first is not None:
            rejected = not t > self.last
            w = 1.0 / (self.rtol * np.abs(self._now) + self.atol)
            e = (self._now - self._first) * w
            scores = self._scores[rejected]
            if len(scores) != len(e):
                scores = self._scores[rejected] = np.zeros(len(e))
            scores += e * e
            self._counts[rejected] += 1
        if y is not None:
            self._first = y.copy()
            self._now = self._first

    def stall_message(self) -> str:
        """The stall, with the unknowns that fail IDA's error test and where they are."""
        why, h, _ = self.stall
        msg = f"IDA stalled at t = {self.reached:.6g} s: {why}; last step {h:.3g} s"
        if not self.diagnosing:
            return msg
        rejected = self._counts[True] > 0
        scores = self._scores[rejected]
        n_rej, n_all = self._counts[True], self._counts[True] + self._counts[False]
        msg += f"; {n_rej} of the next {n_all} attempts rejected"
        total = float(scores.sum())
        if total > 0:
            top = np.argsort(-scores)[:4]
            where = ", ".join(
                f"{self.describe(int(i)) if self.describe else f'unknown {i}'} "
                f"({100 * scores[i] / total:.0f} %)" for i in top if scores[i] > 0.01 * total)
            msg += (f". Largest weighted local error estimates in the "
                    f"{'rejected' if rejected else 'accepted'} attempts: {where}")
        return msg

    def _accept(self) -> float:
        """Accept the open attempt; its step size [s]."""
        h = self.last - self.reached
        self.reached = self.last
        self.steps += 1
        self.times.append(self.reached)
        if self.report is not None:
            self.report(self.reached, self.steps)
        return h


class _DeficitUnknowns:
    """IDA's unknowns: the system's ``y`` with one algebraic unknown per node interleaved,
    ``e_k = y[theta[k]] − offset[k] − Σ coef · y[cols]`` (the node's pore liquid deficit;
    ``cols``/``coef`` the fiber entries ``rows`` of that node adds back), placed right
    after the node's last unknown so that the Jacobian stays banded.

    The ``e_k`` enter no other equation; their rows ``e_k − deficit_k(y) = 0`` are linear,
    so IDA's local error estimate of ``e_k`` is the same combination of those of ``y``:
    its error test (which includes algebraic unknowns) then holds both the content θ
    (to ``atol`` where it is ≈ 0: a dry node) and the deficit (to ``atol`` where it is ≈ 0:
    a saturated node), while the equations and the integrated quantities stay those of
    ``y`` (the map is linear: the discrete conservation of BDF is exact).
    """

    def __init__(self, n: int, spec, pattern, algebraic):
        theta, offset, rows, cols, coef = spec
        theta = np.asarray(theta, int)
        m = len(theta)
        k_of = np.full(n, -1)
        k_of[theta] = np.arange(m)
        self.kf = k_of[np.asarray(rows, int)]            # deficits with fibers
        anchor = theta.copy()                              # the node's last unknown
        np.maximum.at(anchor, self.kf, np.asarray(cols, int))
        before = np.searchsorted(np.sort(anchor), np.arange(n), side="left")
        self.n, self.size = n, n + m
        self.pos = np.arange(n) + before                   # y[j] is z[pos[j]]
        self.epos = self.pos[anchor] + 1                   # e_k is z[epos[k]]
        self.ptheta, self.pcols = self.pos[theta], self.pos[np.asarray(cols, int)]
        self.offset, self.coef = np.asarray(offset, float), np.asarray(coef, float)
        self.theta, self.cols = theta, np.asarray(cols, int)
        self._y, self._yp, self._res = np.empty(n), np.empty(n), np.empty(n)
        self.algebraic = np.sort(np.concatenate(
            [self.pos[np.asarray(algebraic, int)], self.epos])).astype(int)
        # the rows of the e_k: 1 at e_k, −1 at θ_k, +coef at the fiber entries
        self._e_rows = np.concatenate([self.epos, self.epos, self.epos[self.kf]])
        self._e_cols = np.concatenate([self.epos, self.ptheta, self.pcols])
        self._e_vals = np.concatenate([np.ones(m), -np.ones(m), self.coef])
        pr, pc = pattern.nonzero()
        self.pattern = sparse.csr_matrix(
            (np.ones(len(pr) + len(self._e_rows), np.int8),
             (np.concatenate([self.pos[pr], self._e_rows]),
              np.concatenate([self.pos[pc], self._e_cols]))), shape=(self.size, self.size))
        rr, cc = self.pattern.nonzero()
        self.lband, self.uband = int(max(0, (rr - cc).max())), int(max(0, (cc - rr).max()))
        self._flat_key, self._flat = None, None

    def deficit(self, y) -> np.ndarray:
        """The deficits of the states ``y`` (last axis: the system's unknowns)."""
        d = y[..., self.theta] - self.offset
        d[..., self.kf] -= self.coef * y[..., self.cols]
        return d

    def state(self, z) -> np.ndarray:
        """y of ``z`` (a reused buffer)."""
        return np.take(z, self.pos, out=self._y)

    def rate(self, zp) -> np.ndarray:
        """ẏ of ``ż`` (a reused buffer)."""
        return np.take(zp, self.pos, out=self._yp)

    def of_state(self, y) -> np.ndarray:
        z = np.empty(self.size)
        z[self.pos] = y
        z[self.epos] = self.deficit(np.asarray(y, float))
        return z

    def of_rate(self, yp) -> np.ndarray:
        yp = np.asarray(yp, float)
        zp = np.empty(self.size)
        zp[self.pos] = yp
        d = yp[self.theta].copy()
        d[self.kf] -= self.coef * yp[self.cols]
        zp[self.epos] = d
        return zp

    def residual(self, residual, t, z, zp, res) -> None:
        """The system's residual at the positions of ``y``, and the deficit rows."""
        residual(t, self.state(z), self.rate(zp), self._res)
        res[self.pos] = self._res
        d = z[self.ptheta] - self.offset
        d[self.kf] -= self.coef * z[self.pcols]
        res[self.epos] = z[self.epos] - d

    def jacobian(self, entries, jac) -> None:
        """Place the system's entries ``(rows, cols, values)`` and the deficit rows in
        the 2-D template ``jac``."""
        rows, cols, vals = entries
        if self._flat_key is not rows:    # the system's structure is cached: one per phase
            self._flat_key = rows
            self._flat = self.pos[rows] * self.size + self.pos[cols]
        np.put(jac, self._flat, vals)
        jac[self._e_rows, self._e_cols] = self._e_vals

    def describe(self, describe):
        """``describe`` (of the system's indices) for IDA's indices."""
        which = np.full(self.size, -1)
        which[self.pos] = np.arange(self.n)
        node_of_e = dict(zip(self.epos.tolist(), self.theta.tolist(), strict=True))

        def of(i: int) -> str:
            if which[i] >= 0:
                return describe(int(which[i])) if describe else f"unknown {which[i]}"
            j = node_of_e[i]
            return "pore liquid deficit of " + (describe(j) if describe else f"unknown {j}")
        return of


@dataclass(frozen=True)
class IDA:
    """SUNDIALS IDA (variable-order, variable-step BDF) through scikit-sundae.

    Parameters
    ----------
    rtol : float
        Relative tolerance, in [1e-14, 1e-2].
    atol : float
        Absolute tolerance, in (0, 1e-2]. Every unknown of the discretisation is O(1)
        (generalised and fiber saturations, normalised liquid contents), so one
        scalar serves them all.
    linear_solver : {"band", "sparse", "dense"}
        Band (default; the unknowns are interleaved per node) and "dense" use the
        Jacobian chosen by ``jacobian`` (default analytic); "sparse" uses SuperLU_MT
        with scikit-sundae's sparsity-aware difference Jacobian.
    max_order : int
        Highest BDF order (1–5).
    max_steps : int
        Most accepted steps in one run (scikit-sundae's default of 500 per
        output interval is lifted: this is the limit of the whole run).
    max_wall_time : float
        Seconds after which the run is aborted with an error [s].
    jacobian : {"analytic", "difference"}
        With "band"/"dense": the discretisation's analytic Jacobian, or IDA's
        internal difference quotients. (IDA's quotients use increments of the
        size of the tolerance, which straddle the kinks of the regularised
        laws; on this problem they fail where the analytic one does not.)
    stall_steps : int
        A run whose last ``stall_steps`` accepted steps were each shorter than
        1e-13 of the time reached has stalled and is aborted.
    stall_window, stall_progress : int, float
        A run whose last ``stall_window`` accepted steps advanced the time by less
        than ``stall_progress`` (at rtol ≤ 1e-4: times (rtol/1e-4)^(1/3), see
        :attr:`stall_share`) of the time elapsed since its start crawls: it has
        stalled too and is aborted (at the default rtol, finished runs advance
        ≥ 0.12 of it per 1000 steps; ``stats["slowest_progress"]`` is a run's least
        share).

    Notes
    -----
    With a system ``deficits`` map (the discretisation's
    :meth:`~mol_paper.transport.dae.Discretisation.pore_deficits`) IDA integrates the
    state ``y`` with one algebraic unknown per node interleaved, ``e = deficit(y)``
    (rows ``e − deficit(y) = 0``, in no other equation). SUNDIALS includes algebraic
    unknowns in its local error test, and the error estimate of ``e`` is the same
    linear combination of those of ``y``: with weights ``1/(rtol |·| + atol)`` a dry
    node (content θ ≈ 0) and a saturated node (deficit ≈ 0, whose content moves its
    pressure by p_c,min/ε per unit) are both held to ``atol``. The map is linear, so
    BDF's discrete conservation of ``y`` is exact.

    The system's ``check_step`` runs on every accepted step through IDA's root
    function (evaluated at the end of each successful step; its other evaluations,
    at interpolated output and root-search times, are not checked), so what a
    check decides does not depend on the output times.

    A stalled run is stopped after 200 more attempts that diagnose it: the error
    names the time, the step size, and the unknowns with the largest weighted local
    error estimates in the rejected attempts, with their node, position and layer.
    """

    rtol: float = 1e-4
    atol: float = 1e-6
    linear_solver: Literal["band", "sparse", "dense"] = "band"
    max_order: int = 5
    max_steps: int = 500_000
    max_wall_time: float = 600.0
    stall_steps: int = 200
    stall_window: int = 1000
    stall_progress: float = 0.02
    jacobian: Literal["analytic", "difference"] = "analytic"

    def __post_init__(self) -> None:
        # Beyond 1e-2 the unknowns (saturations, O(1)) are not controlled at all: on plain
        # MondiCF/DW rtol = 0.05 gave S_p = −0.54, and rtol or atol ≥ 0.1 crawled through
        # 10⁴ steps to the wall-time guard (20 nodes, to 0.2 s).
        if not (1e-14 <= self.rtol <= 1e-2):
            raise ValueError(f"IDA.rtol = {self.rtol!r} is outside the allowed range "
                             "[1e-14, 0.01]")
        if not (0.0 < self.atol <= 1e-2):
            raise ValueError(f"IDA.atol = {self.atol!r} is outside the allowed range (0, 0.01]")
        if self.linear_solver not in ("band", "sparse", "dense"):
            raise ValueError(f"IDA.linear_solver = {self.linear_solver!r} must be 'band', "
                             "'sparse' or 'dense'")
        if self.max_order not in (1, 2, 3, 4, 5):
            raise ValueError(f"IDA.max_order = {self.max_order!r} must be 1..5")
        if not (isinstance(self.stall_window, int) and self.stall_window >= 1):
            raise ValueError(f"IDA.stall_window = {self.stall_window!r} must be a positive "
                             "integer")
        if not 0.0 <= self.stall_progress < 1.0:
            raise ValueError(f"IDA.stall_progress = {self.stall_progress!r} is outside the "
                             "allowed range [0, 1)")

    @property
    def stall_share(self) -> float:
        """The crawl threshold at this rtol: ``stall_progress · min(1, rtol/1e-4)^(1/3)``.

        IDA's steps per e-fold of time grow like rtol^(−1/(q+1)) at order q: a healthy
        run's least share per 1000 steps falls from ≥ 0.19 at rtol 1e-4 to 0.020 at
        1e-10 (plain MondiCF, 200 nodes), so the threshold falls with it (to 2e-4 there).
        """
        return self.stall_progress * min(1.0, self.rtol / 1e-4) ** (1.0 / 3.0)

    def run(self, system, t_start: float, y0, yp0, t_out, t_stop: float | None = None
            ) -> Segment:
        """Integrate from ``t_start`` to ``t_stop`` (or an event), recording the
        states at the increasing output times ``t_out`` on the way."""
        stats = SolverStats()
        rec = _Recorder(t_out, t_stop, len(y0), stats)
        t_end = rec.t_end
        deadline = rec.clock + self.max_wall_time
        spec = getattr(system, "deficits", None)
        aug = None if spec is None else _DeficitUnknowns(len(y0), spec, system.pattern,
                                                         system.algebraic)
        describe = getattr(system, "describe_unknown", None)
        watch = _StepWatch(t_start, self.stall_steps, self.max_steps,
                           getattr(system, "progress", None), self.stall_window,
                           self.stall_share, rtol=self.rtol, atol=self.atol,
                           describe=describe if aug is None else aug.describe(describe))
        if aug is None:
            def state(w):
                return w
            rate = state
            of_state = of_rate = state
            residual = system.residual
            algebraic, lband, uband = system.algebraic, system.lband, system.uband
            pattern = getattr(system, "pattern", None)
        else:
            state, rate, of_state, of_rate = aug.state, aug.rate, aug.of_state, aug.of_rate
            sys_residual = system.residual

            def residual(t, z, zp, res):
                aug.residual(sys_residual, t, z, zp, res)
            algebraic, lband, uband, pattern = aug.algebraic, aug.lband, aug.uband, aug.pattern

        def resfn(t, w, wp, res):
            watch.nfev += 1
            if t != watch.last:
                watch.attempt(t, w)   # IDA's own unknowns: its error weights
                if time.perf_counter() > deadline:
                    raise _Guard(t)
            elif watch.diagnosing:
                watch.iterate(w)
            residual(t, w, wp, res)
            if not np.isfinite(res).all():
                raise _NonFinite(t)

        options = dict(rtol=self.rtol, atol=self.atol, algebraic_idx=algebraic,
                       max_num_steps=self.max_steps + 1, max_order=self.max_order,
                       linsolver=self.linear_solver, max_nonlin_iters=4, max_conv_fails=20)
        if self.linear_solver == "band":
            options.update(lband=lband, uband=uband)
        if self.linear_solver in ("band", "dense") and self.jacobian == "analytic":
            if aug is None:
                def jacfn(t, w, wp, res, cj, jac):
                    system.jacobian(t, w, wp, res, cj, jac)
            else:
                def jacfn(t, w, wp, res, cj, jac):
                    aug.jacobian(system.jacobian_entries(t, state(w), rate(wp), cj), jac)
            options.update(jacfn=jacfn)
        elif self.linear_solver == "sparse":
            options.update(sparsity=pattern)
        n_events = getattr(system, "n_events", 0)
        check = getattr(system, "check_step", None)
        if n_events or check is not None:
            def eventsfn(t, w, wp, ev):
                if n_events:
                    system.events(t, state(w), rate(wp), ev)
                if check is not None:
                    ev[n_events] = 1.0   # never a root: the check is the side effect
                    # the root function at the time of the last attempt is the end of
                    # an accepted step; at other times it sees IDA's interpolant
                    if t == watch.last:
                        problem = check(t, state(w))
                        if problem is not None:
                            raise _Refused(t, problem)
            n_total = n_events + (check is not None)
            eventsfn.terminal = [True] * n_total
            eventsfn.direction = [0] * n_total
            options.update(eventsfn=eventsfn, num_events=n_total)
        solver = sksundae.ida.IDA(resfn, **options)

        def finish(failed_message=None, t_now=None, y_now=None, yp_now=None):
            if failed_message is None:
                watch.close()
            stats.steps = watch.steps
            stats.step_attempts = watch.attempts
            stats.residual_evaluations = watch.nfev
            stats.slowest_progress = watch.slowest
            return rec.finish(failed_message, t_now, y_now, yp_now)

        try:
            solver.init_step(t_start, of_state(y0), of_rate(yp0))
        except (RuntimeError, ValueError) as err:
            return finish(f"IDA could not start at t = {t_start:.6g} s: {err}", t_start)
        except _Refused as bad:
            return finish(bad.args[1], bad.args[0])
        while rec.pending and rec.next_output <= t_start:
            rec.add(y0)
        t_now = t_start
        y_new, yp_new = np.asarray(y0, float), np.asarray(yp0, float)
        try:
            # IDA's own stepping to each output time (one Python round trip per output,
            # not per step: per step that cost ~40 % of a run); the residual hook counts
            # the steps and watches for stalls
            while t_now < t_end:
                r = solver.step(rec.next_output if rec.pending else t_end, method="normal",
                                tstop=t_end)
                stats.jacobian_evaluations = int(r.njev)
                if r.status < 0:
                    return finish(f"IDA failed at t = {watch.reached:.6g} s after {watch.steps} "
                                  f"steps: {r.message} (status {r.status})", watch.reached)
                if watch.stall is not None:      # ended while diagnosing a stall
                    return finish(watch.stall_message(), watch.reached)
                t_new = float(np.atleast_1d(r.t)[-1])
                y_new = state(np.atleast_2d(r.y)[-1]).copy()
                yp_new = rate(np.atleast_2d(r.yp)[-1]).copy()
                if not np.all(np.isfinite(y_new)):
                    return finish(f"IDA produced a non-finite state at t = {t_new:.6g} s", t_new)
                while rec.pending and rec.next_output <= t_new:
                    if rec.next_output == t_new:
                        rec.add(y_new)
                    else:
                        w = solver.step(rec.next_output, method="normal").y
                        rec.add(state(np.atleast_2d(w)[-1]))
                t_now = t_new
                if r.status == 2:   # an event
                    rec.seg.fired = tuple(int(i) for i in
                                      np.flatnonzero(np.atleast_2d(r.i_events)[-1]))
                    break
        except _Guard:
            return finish(f"IDA exceeded max_wall_time = {self.max_wall_time:g} s at "
                          f"t = {watch.reached:.6g} s after {watch.steps} steps", watch.reached)
        except _NonFinite as bad:
            return finish(f"the residual became non-finite at t = {bad.args[0]:.6g} s "
                          f"(last accepted step t = {watch.reached:.6g} s)", watch.reached)
        except _Stop as stop:
            return finish(str(stop), watch.reached)
        except _Refused as bad:
            return finish(bad.args[1], bad.args[0])
        return finish(None, t_now, y_new, yp_new)


@dataclass(frozen=True)
class BackwardEuler:
    """Fixed-step backward Euler (thesis ch. 3): the accuracy and speed baseline.

    Each step solves ``F(t+Δt, y, (y − y_n)/Δt) = 0`` for ``y`` by Newton's
    method with the system's analytic Jacobian (``∂F/∂y + ∂F/∂ẏ / Δt``) in
    banded form (LAPACK ``gbsv`` through :func:`scipy.linalg.solve_banded`).
    The residual is the one IDA sees; its storage term is the change of the
    liquid content, so each step conserves liquid up to the Newton tolerance.

    Parameters
    ----------
    dt : float
        Step [s] (the first step, if ``growth`` > 1).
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
        continuation's included).
    max_wall_time : float
        Seconds after which the run is aborted with an error [s].

    Notes
    -----
    Newton iterates in generalised saturations u (smooth pressures and fluxes). When
    it stalls — a wetting front crossing many dry cells in one step (the linearisation
    at a dry node does not see its dry neighbour, so Newton moves the front one cell
    per iteration), or a wide zone near equilibrium whose pressures must shift together
    — the start is rebuilt by a continuation from the step's initial state, in
    capillary-pressure coordinates: a few iterations on the problem with a
    permeability floor δ K_sat (δ = 0.1, then 1e-3), then Newton on the step itself.
    Where Newton in both coordinates still finds no descent, one ordered nonlinear
    Gauss–Seidel sweep (each node's own rows solved in turn, in the direction liquid
    flows) restarts it. The accepted state always solves the requested step of the
    model (δ = 0) to ``newton_tol``; no step is split. ``stats`` counts the Newton
    iterations (total, mean and max per step solve; a sweep counts as one), line-search
    halvings, continuations, sweeps and the largest scaled residual a step was accepted
    with (docs/backward_euler.md).

    Outputs between two steps are interpolated linearly (the scheme's own
    order). An event (a dose absorbed) inside a step is located by Brent's
    method on the step fraction: each trial is a backward-Euler step of that
    fraction of Δt from the step's start, and the run ends at the root, so the
    absorbed volume at the switch matches the dose to the root tolerance
    (1e-12 Δt in time).
    """

    dt: float = 1e-4
    growth: float = 1.0
    dt_max: float = math.inf
    newton_tol: float = 1e-10
    max_newton: int = 50
    max_steps: int = 50_000_000
    max_wall_time: float = 600.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.dt) and 0.0 < self.dt):
            raise ValueError(f"BackwardEuler.dt = {self.dt!r} must be a positive finite step [s]")
        if not (math.isfinite(self.growth) and 1.0 <= self.growth <= 10.0):
            raise ValueError(f"BackwardEuler.growth = {self.growth!r} is outside the allowed "
                             "range [1, 10]")
        if not self.dt_max >= self.dt:
            raise ValueError(f"BackwardEuler.dt_max = {self.dt_max!r} must be ≥ dt = {self.dt!r}")
        if not (0.0 < self.newton_tol < 1e-2):
            raise ValueError(f"BackwardEuler.newton_tol = {self.newton_tol!r} is outside the "
                             "allowed range (0, 1e-2)")
        if not (isinstance(self.max_newton, int) and self.max_newton >= 1):
            raise ValueError(f"BackwardEuler.max_newton = {self.max_newton!r} must be a "
                             "positive integer")

    def run(self, system, t_start: float, y0, yp0, t_out, t_stop: float | None = None
            ) -> Segment:
        """Integrate from ``t_start`` to ``t_stop`` (or an event), recording the
        states at the increasing output times ``t_out`` on the way."""
        stats = SolverStats()
        n = len(y0)
        rec = _Recorder(t_out, t_stop, n, stats)
        t_end = rec.t_end
        lband, uband = system.lband, system.uband
        res = np.empty(n)
        ab = np.zeros((lband + uband + 1, n))
        n_events = getattr(system, "n_events", 0)
        g_out = np.empty(n_events)
        report = getattr(system, "progress", None)
        check = getattr(system, "check_step", None)   # on every accepted step

        def events(t, y, yp):
            system.events(t, y, yp, g_out)
            return g_out.copy()

        differential = np.ones(n, bool)
        differential[system.algebraic] = False
        coordinates = getattr(system, "coordinates", None)   # each read builds a new one

        last_scaled = [None]
        # w · (scaled residual) = the step's change of the liquid balance (what entered
        # minus what the domain holds, per domain capacity), if the system says so
        balance = getattr(system, "balance_weights", None)

        def balanced():
            """The last scaled residual keeps the liquid balance to round-off."""
            return balance is None or abs(float(balance @ last_scaled[0])) <= _BALANCE_TOL

        def at_floor(norm, rows, vals, h):
            """``norm`` is at the scaled residual's round-off floor (a few hundred ulps of
            its largest Jacobian entry, rows scaled like the residual, times O(1)
            unknowns; at least ``_STAGNATION_RESIDUAL``) and the step keeps the balance."""
            if norm > _STAGNATION_RESIDUAL:
                floor = 1e3 * np.finfo(float).eps * float(
                    np.abs(vals * np.where(differential[rows], h, 1.0)).max())
                if norm > floor:
                    return False
            return balanced()

        def scaled_residual(t1, y, y_old, h):
            """‖F(t1, y, (y − y_old)/h)‖₂ with the differential rows times h (every row
            is then a dimensionless content mismatch); F is left in ``res``."""
            system.residual(t1, y, (y - y_old) / h, res)
            stats.residual_evaluations += 1
            r = np.where(differential, h * res, res)
            last_scaled[0] = r
            with np.errstate(under="ignore"):   # tiny rows of a nearly dry sheet
                norm = float(np.sqrt(r @ r))
            if not math.isfinite(norm):
                raise _NewtonFailure("the residual became non-finite")
            return norm

        # the continuation needs a permeability floor and pressure coordinates
        regularise = (getattr(coordinates, "set_permeability_floor", None)
                      if hasattr(coordinates, "use") else None)

        def newton(t1, y, y_old, h, max_it, tol, give_up):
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
            stop when the line search finds no decrease at all, or full updates
            converge only linearly (``_LINEAR_STEPS``; the caller then changes
            coordinates); False: never stop early."""
            norm = scaled_residual(t1, y, y_old, h)
            slow = linear = 0
            box = coordinates is not None
            relaxed = getattr(coordinates, "relaxed_bounds", (-np.inf, np.inf))
            for it in range(1, max_it + 1):
                yp = (y - y_old) / h
                if coordinates is None:
                    x = y
                    rows, cols, vals = system.jacobian_entries(t1, y, yp, 1.0 / h)
                else:
                    x, rows, cols, vals = coordinates.jacobian_entries(t1, y, yp, 1.0 / h)
                stats.jacobian_evaluations += 1
                ab[:] = 0.0
                ab[uband + rows - cols, cols] = vals
                try:
                    dx = linalg.solve_banded((lband, uband), ab, res, overwrite_ab=True,
                                             check_finite=False)
                except (linalg.LinAlgError, ValueError) as err:
                    raise _NewtonFailure(f"singular Newton matrix ({err})") from None
                if not np.isfinite(dx).all():
                    raise _NewtonFailure("Newton produced a non-finite update")
                lam = 1.0
                for _ in range(12):
                    x_try = x - lam * dx
                    clipped = False
                    if box:
                        x_kept = np.clip(x_try, *coordinates.bounds)
                        clipped = not np.array_equal(x_kept, x_try)
                        y_try = coordinates.to_state(x_kept)
                    elif coordinates is not None:
                        x_try = np.clip(x_try, *relaxed)
                        y_try = coordinates.to_state(x_try)
                    else:
                        y_try = x_try
                    if lam == 1.0 and np.max(np.abs(y_try - y)) <= tol:
                        if not clipped:   # the full Newton update is below the tolerance
                            norm = scaled_residual(t1, y_try, y_old, h)
                            stats.newton_residual_max = max(stats.newton_residual_max, norm)
                            return y_try, True, it
                        # a point on the box is no solution: the step's solution lies just
                        # outside (e.g. S_p < 0 where fast fibers drain a node); go on unboxed
                        box = False
                    new_norm = scaled_residual(t1, y_try, y_old, h)
                    if new_norm <= (1.0 - 1e-4 * lam) * norm or new_norm == 0.0:
                        break
                    if clipped and lam == 1.0:
                        # the clipped step fails: the solution may lie just outside the
                        # box (see above); the full update, if it decreases the residual
                        y_free = coordinates.to_state(np.clip(x_try, *relaxed))
                        free_norm = scaled_residual(t1, y_free, y_old, h)
                        if free_norm <= (1.0 - 1e-4) * norm:
                            y_try, new_norm, clipped, box = y_free, free_norm, False, False
                            break
                    lam *= 0.5
                    stats.line_search_backtracks += 1
                else:
                    # no decrease even at λ = 1/4096: at the residual's round-off floor
                    # the iterate is converged (elsewhere the tiny step is taken)
                    if tol == self.newton_tol and norm <= _STAGNATION_RESIDUAL * 1e6:
                        scaled_residual(t1, y, y_old, h)   # the balance of y itself
                        if at_floor(norm, rows, vals, h):
                            stats.newton_stagnations += 1
                            stats.newton_residual_max = max(stats.newton_residual_max, norm)
                            return y, True, it
                    if give_up is not False:
                        # no descent along the Newton direction: the linearisation in
                        # these coordinates is not trustworthy here (a caller that can
                        # change the coordinates does; an ascent step would not help)
                        return y, False, it
                slow = slow + 1 if new_norm > 0.9 * norm else 0
                if give_up is None:
                    # linear convergence where the largest update sits at a degenerate
                    # column (|∂F_k/∂x_k| small: a node near a law's dry cut-off)
                    k_big = int(np.argmax(np.abs(dx)))
                    on_diag = (rows == k_big) & (cols == k_big)
                    degenerate = float(np.abs(vals[on_diag]).sum()) * (
                        h if differential[k_big] else 1.0) < _LINEAR_DIAGONAL
                    linear = linear + 1 if (lam == 1.0 and new_norm > _LINEAR_RATE * norm
                                            and new_norm < _LINEAR_BELOW
                                            and degenerate) else 0
                if give_up is None and linear >= _LINEAR_STEPS:
                    return y_try, False, it
                change = np.max(np.abs(y_try - y))
                if slow >= 2 and tol == self.newton_tol and at_floor(new_norm, rows, vals, h):
                    # two iterations in a row without a 10 % decrease, at the residual's
                    # round-off floor with the balance kept: the full update there is
                    # round-off amplified by the Newton matrix (saturated zones in
                    # pressure coordinates), further iterations cannot improve the step
                    stats.newton_stagnations += 1
                    stats.newton_residual_max = max(stats.newton_residual_max, new_norm)
                    return y_try, True, it
                y, norm = y_try, new_norm
                if change <= tol and tol == self.newton_tol and at_floor(norm, rows, vals, h):
                    # the line search stagnates at a point the full update does not improve
                    # (a residual floor): accepted as before, but counted and its residual
                    # reported
                    stats.newton_stagnations += 1
                    stats.newton_residual_max = max(stats.newton_residual_max, norm)
                    return y, True, it
                if give_up and (slow >= 2 or lam < 0.01 or change <= tol):
                    return y, False, it
            return y, False, max_it

        ordered = getattr(coordinates, "sweep_blocks", None) if regularise else None

        def sweep(t1, y, y_old, h):
            """One ordered nonlinear Gauss–Seidel sweep from ``y``: the new state.

            Node by node in the potential ordering of ``sweep_blocks`` (from the held
            faces into the sheet), each node's unknowns (θ, S_f) are solved on the
            node's own rows with every other unknown fixed: damped Newton in u on the
            node's 2×2 (1×1 without fibers) block of difference quotients, to a block
            residual of ``_SWEEP_TOL`` or ``_SWEEP_LOCAL`` iterations; then each
            absorbed volume on its own row."""
            stats.ordered_sweeps += 1
            kind = coordinates.kind
            coordinates.use("u")
            lo, hi = coordinates.bounds
            try:
                blocks = coordinates.sweep_blocks(y)
                scaled_residual(t1, y, y_old, h)
                r = last_scaled[0]
                x = coordinates.to_coordinates(y)
                for blk in blocks:
                    for _ in range(_SWEEP_LOCAL):
                        n_blk = float(np.sqrt(r[blk] @ r[blk]))
                        if n_blk <= _SWEEP_TOL:
                            break
                        a = np.empty((len(blk), len(blk)))
                        for j, c in enumerate(blk):
                            e = 1e-7 * max(1.0, abs(x[c]))
                            x_e = x.copy()
                            x_e[c] += e
                            scaled_residual(t1, coordinates.to_state(x_e), y_old, h)
                            a[:, j] = (last_scaled[0][blk] - r[blk]) / e
                        try:
                            d = np.linalg.solve(a, r[blk])
                        except np.linalg.LinAlgError:
                            break
                        lam = 1.0
                        for _ in range(6):
                            x_try = x.copy()
                            x_try[blk] = np.clip(x[blk] - lam * d, lo[blk], hi[blk])
                            y_try = coordinates.to_state(x_try)
                            scaled_residual(t1, y_try, y_old, h)
                            r_try = last_scaled[0]
                            if float(np.sqrt(r_try[blk] @ r_try[blk])) < n_blk:
                                x, y, r = x_try, y_try, r_try
                                break
                            lam *= 0.5
                        else:
                            break   # no decrease of this node's rows: leave it
            finally:
                coordinates.use(kind)
            return y

        def step(t0, y_old, h, y_guess):
            """One backward-Euler step of size h: (y, ẏ), or raise _NewtonFailure.

            Newton in the generalised saturations u from ``y_guess``. If it stalls (a
            wetting front crossing dry cells, where the linearisation moves it one
            cell per iteration; or a wide zone near equilibrium whose pressures must
            shift together, where the curvature of p_c(u) limits the step), a
            continuation builds a start from ``y_old`` instead, in pressure
            coordinates: Newton on the problem with δ K_sat added to every
            permeability, δ = 10⁻¹ then 10⁻³ (a few iterations each, to a loose
            tolerance), then Newton on the step itself (δ = 0) to ``newton_tol``; if
            that finds no descent or converges only linearly (nodes near a law's dry
            cut-off, where the content hardly depends on p_c), it goes on in u from
            where it stopped; if that stalls too, one ordered nonlinear Gauss–Seidel
            sweep (``sweep``, counted as one iteration) and Newton in p, then in u.
            Every iteration counts against ``max_newton``."""
            t1 = t0 + h
            fallback = regularise is not None
            used = 0
            ok = False
            try:
                y, ok, used = newton(t1, y_guess.copy(), y_old, h, self.max_newton,
                                     self.newton_tol, fallback)
                if not ok and fallback and used < self.max_newton:
                    stats.continuations += 1
                    coordinates.use("p")
                    y = y_old.copy()
                    for delta in _FLOORS:
                        regularise(delta)
                        y, _, k = newton(t1, y, y_old, h, min(_STAGE_ITERATIONS,
                                                              self.max_newton - used),
                                         _STAGE_TOL, False)
                        used += k
                    regularise(0.0)
                    y, ok, k = newton(t1, y, y_old, h, max(self.max_newton - used, 0),
                                      self.newton_tol, None)
                    used += k
                    if not ok and used < self.max_newton:
                        # no descent, or only linear convergence, in pressure
                        # coordinates: at nodes near the Brooks–Corey / van Genuchten
                        # dry cut-off the content hardly depends on p_c (dθ/dx ~ λ s_c
                        # with x = p_c/p_c,max), the Newton matrix is nearly singular
                        # there and the full update overshoots past the cut-off; in u
                        # the same nodes are well conditioned
                        coordinates.use("u")
                        y, ok, k = newton(t1, y, y_old, h, self.max_newton - used,
                                          self.newton_tol, ordered is not None)
                        used += k
                    if not ok and ordered is not None and used < self.max_newton:
                        # still no progress: an ordered sweep solves each node's own
                        # rows, which no global Newton direction lowered (e.g. a node
                        # whose content and inflow follow two layers' very different
                        # laws); one iteration; then Newton in p, and in u, to the end
                        norm = scaled_residual(t1, y, y_old, h)
                        y_swept = sweep(t1, y, y_old, h)
                        used += 1
                        if scaled_residual(t1, y_swept, y_old, h) < norm:
                            y = y_swept
                            coordinates.use("p")
                            y, ok, k = newton(t1, y, y_old, h, self.max_newton - used,
                                              self.newton_tol, None)
                            used += k
                        if not ok and used < self.max_newton:
                            coordinates.use("u")
                            y, ok, k = newton(t1, y, y_old, h, self.max_newton - used,
                                              self.newton_tol, False)
                            used += k
            finally:
                if fallback:
                    regularise(0.0)
                    coordinates.use("u")
                stats.newton_iterations += used
                stats.newton_solves += 1
                stats.newton_iterations_max = max(stats.newton_iterations_max, used)
            if not ok:
                raise _NewtonFailure(f"Newton did not converge in {self.max_newton} iterations")
            return y, (y - y_old) / h

        def finish(failed_message=None, t_now=None, y_now=None, yp_now=None):
            stats.step_attempts = stats.steps
            return rec.finish(failed_message, t_now, y_now, yp_now)

        y = np.asarray(y0, float).copy()
        yp = np.asarray(yp0, float).copy()
        t = float(t_start)
        while rec.pending and rec.next_output <= t:
            rec.add(y)
        g_old = events(t, y, yp) if n_events else None
        h = self.dt
        deadline = rec.clock + self.max_wall_time
        while t < t_end:
            h_now = min(h, t_end - t)
            if t_end - (t + h_now) <= 1e-12 * max(t_end, 1.0):
                h_now = t_end - t        # do not leave a sliver of a step
            try:
                y_new, yp_new = step(t, y, h_now, y)
            except _NewtonFailure as err:
                return finish(f"backward Euler failed at t = {t:.6g} s (step {h_now:.3g} s, "
                              f"after {stats.steps} steps): {err}", t, y, yp)
            t_new = t + h_now
            fired = ()
            if n_events:
                g_new = events(t_new, y_new, yp_new)
                crossed = np.flatnonzero((np.sign(g_new) != np.sign(g_old)) | (g_new == 0))
                if len(crossed):
                    try:
                        frac, y_new, yp_new, fired = self._locate(
                            events, step, t, y, h_now, g_old, g_new, crossed)
                    except _NewtonFailure as err:
                        return finish(f"backward Euler failed locating an event after "
                                      f"t = {t:.6g} s: {err}", t, y, yp)
                    t_new = t + frac * h_now
                g_old = g_new
            if check is not None and (problem := check(t_new, y_new)) is not None:
                return finish(problem, t_new, y_new, yp_new)
            stats.steps += 1
            if report is not None:
                report(t_new, stats.steps)
            while rec.pending and rec.next_output <= t_new:
                w = (rec.next_output - t) / (t_new - t)
                rec.add((1 - w) * y + w * y_new)
            t, y, yp = t_new, y_new, yp_new
            if fired:
                rec.seg.fired = fired
                break
            h = min(h * self.growth, self.dt_max)
            if stats.steps >= self.max_steps:
                return finish(f"backward Euler reached max_steps = {self.max_steps} at "
                              f"t = {t:.6g} s", t, y, yp)
            if time.perf_counter() > deadline:
                return finish(f"backward Euler exceeded max_wall_time = "
                              f"{self.max_wall_time:g} s at t = {t:.6g} s after "
                              f"{stats.steps} steps", t, y, yp)
        return finish(None, t, y, yp)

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


#: backward Euler's continuation: permeability floors δ (× K_sat), iterations per stage,
#: and the stage's loose tolerance (the largest update of an O(1) unknown)
_FLOORS = (0.1, 1e-3)
_STAGE_ITERATIONS = 4
_STAGE_TOL = 1e-3
#: the final Newton in pressure coordinates changes to u after this many successive full
#: updates that each left more than ``_LINEAR_RATE`` of the residual, once it is below
#: ``_LINEAR_BELOW`` (linear convergence: nodes near a law's dry cut-off, see above)
_LINEAR_STEPS = 2
_LINEAR_RATE = 0.3
_LINEAR_BELOW = 1e-2
_LINEAR_DIAGONAL = 1e-3   #: ... at a node whose scaled Jacobian diagonal is below this
#: largest change of the liquid balance (per domain capacity) a stagnated step may make
_BALANCE_TOL = 1e-12
#: largest scaled residual (per-node content mismatch) a stagnated Newton is accepted at
_STAGNATION_RESIDUAL = 1e-6
#: the ordered sweep's local Newton: iterations per node, and the node's residual at which
#: it stops (per-node content mismatch)
_SWEEP_LOCAL = 4
_SWEEP_TOL = 1e-8




class _NewtonFailure(Exception):
    """A backward-Euler step could not be solved."""


def default_output_times(t_end: float, per_decade: int = 20) -> np.ndarray:
    """0 plus ``per_decade`` log-spaced outputs per decade from 1e-5 s (or t_end/1e3 if
    smaller) to ``t_end`` [s], the last exactly at ``t_end``."""
    if not (isinstance(t_end, numbers.Real) and math.isfinite(t_end) and t_end > 0):
        raise ValueError(f"t_end = {t_end!r} must be a positive finite number of seconds")
    lo = min(1e-5, t_end * 1e-3)
    n = max(2, int(round(per_decade * math.log10(t_end / lo))) + 1)
    grid = np.logspace(math.log10(lo), math.log10(t_end), n)
    grid[-1] = t_end   # 10**log10(t_end) can round above t_end (and be dropped)
    return np.concatenate(([0.0], grid))
