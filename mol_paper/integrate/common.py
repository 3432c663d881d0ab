"""What both integrators share: their statistics, the segment a run returns, its error,
the output recorder, IDA's step watch (accepted steps and the stall detector) and the
default output grid.

Nothing here knows what the unknowns mean: a system names them through
:meth:`~mol_paper.integrate.base.DAESystem.describe_unknown`.
"""

from __future__ import annotations

import collections
import math
import numbers
import time
from dataclasses import dataclass, field

import numpy as np

__all__ = ["SolverStats", "Segment", "IntegrationError", "OutputRecorder", "StepWatch",
           "StopRun", "default_output_times"]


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
    #: IDA's restarts from the last accepted state after a step out of the bounds
    restarts: int = 0
    # backward Euler's Newton (not reported for IDA)
    newton_iterations: int = 0        #: Newton iterations, all solves (continuation included)
    newton_solves: int = 0            #: backward-Euler step solves (event location included)
    newton_iterations_max: int = 0    #: most Newton iterations one step solve took
    line_search_backtracks: int = 0   #: halvings of a Newton update
    newton_residual_max: float = 0.0  #: largest scaled residual a step was accepted with
    newton_stagnations: int = 0       #: step solves accepted on a stall rule (round-off floor)
    balance_corrections: int = 0      #: stagnated steps whose balance was then made exact
    continuations: int = 0            #: step solves that needed the permeability continuation
    ordered_sweeps: int = 0           #: ordered nonlinear Gauss–Seidel sweeps (backward Euler)
    predictions: int = 0              #: step solves started from the similarity predictor

    @property
    def failed_steps(self) -> int:
        """Rejected step attempts (error-test or Newton failures)."""
        return max(0, self.step_attempts - self.steps)

    def add(self, other: "SolverStats") -> None:
        for name in ("steps", "step_attempts", "residual_evaluations",
                     "jacobian_evaluations", "wall_time", "newton_iterations",
                     "newton_solves", "line_search_backtracks", "continuations", "restarts",
                     "newton_stagnations", "balance_corrections", "ordered_sweeps",
                     "predictions"):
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
        if self.restarts:
            d.update(restarts=self.restarts)
        if self.newton_solves:
            d.update(newton_iterations=self.newton_iterations,
                     newton_solves=self.newton_solves,
                     newton_iterations_mean=self.newton_iterations / self.newton_solves,
                     newton_iterations_max=self.newton_iterations_max,
                     line_search_backtracks=self.line_search_backtracks,
                     continuations=self.continuations,
                     newton_residual_max=self.newton_residual_max,
                     newton_stagnations=self.newton_stagnations,
                     balance_corrections=self.balance_corrections,
                     ordered_sweeps=self.ordered_sweeps,
                     predictions=self.predictions)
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


class OutputRecorder:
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


class StopRun(Exception):
    """Raised by the :class:`StepWatch` (inside IDA's residual) when the run has stalled or
    reached ``max_steps``; the message says which."""


class StepWatch:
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
                raise StopRun(f"IDA reached max_steps = {self.max_steps} at "
                            f"t = {self.reached:.6g} s")
        self.last = t
        self.attempts += 1
        if self.stall is not None and self.attempts >= self.stall[2] + self.n_diagnose:
            raise StopRun(self.stall_message())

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


def output_count(t_end: float, per_decade: int = 20) -> int:
    """The number of times :func:`default_output_times` returns, counted without building
    them (a memory check comes first: 1e8 per decade would be gigabytes of times)."""
    if not (isinstance(t_end, numbers.Real) and math.isfinite(t_end) and t_end > 0):
        raise ValueError(f"t_end = {t_end!r} must be a positive finite number of seconds")
    lo = min(1e-5, t_end * 1e-3)
    return 1 + max(2, int(round(per_decade * math.log10(t_end / lo))) + 1)


def default_output_times(t_end: float, per_decade: int = 20) -> np.ndarray:
    """0 plus ``per_decade`` log-spaced outputs per decade from 1e-5 s (or t_end/1e3 if
    smaller) to ``t_end`` [s], the last exactly at ``t_end``."""
    n = output_count(t_end, per_decade) - 1
    lo = min(1e-5, t_end * 1e-3)
    grid = np.logspace(math.log10(lo), math.log10(t_end), n)
    grid[-1] = t_end   # 10**log10(t_end) can round above t_end (and be dropped)
    return np.concatenate(([0.0], grid))
