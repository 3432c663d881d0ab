"""Time integrators for the semi-discrete DAE ``F(t, y, ẏ) = 0``.

Rules for an integrator (both implementations are final; no subclassing):

1. It is a frozen dataclass of settings with a method
   ``run(system, t_start, y0, yp0, t_out) -> Segment``.
2. ``system`` provides ``residual(t, y, yp, res)`` (the one residual of the code
   base), ``algebraic`` (indices), ``lband``/``uband`` and ``pattern`` (sparsity),
   and optionally ``event(t, y, yp) -> float`` whose sign change ends the run.
3. It returns the states at every reached output time, and its statistics; on
   failure it raises :class:`IntegrationError` carrying the partial segment.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import sksundae

__all__ = ["IDA", "Segment", "IntegrationError", "SolverStats"]


@dataclass
class SolverStats:
    """Work counters of a solve."""

    steps: int = 0                 #: accepted time steps
    step_attempts: int = 0         #: attempted steps (accepted + rejected)
    residual_evaluations: int = 0  #: calls of the residual, difference Jacobians included
    jacobian_evaluations: int = 0  #: Jacobian (re)evaluations
    wall_time: float = 0.0         #: seconds

    @property
    def failed_steps(self) -> int:
        """Rejected step attempts (error-test or Newton failures)."""
        return max(0, self.step_attempts - self.steps)

    def add(self, other: "SolverStats") -> None:
        for name in ("steps", "step_attempts", "residual_evaluations",
                     "jacobian_evaluations", "wall_time"):
            setattr(self, name, getattr(self, name) + getattr(other, name))

    def as_dict(self) -> dict:
        return dict(steps=self.steps, step_attempts=self.step_attempts,
                    failed_steps=self.failed_steps,
                    residual_evaluations=self.residual_evaluations,
                    jacobian_evaluations=self.jacobian_evaluations,
                    wall_time=self.wall_time)


@dataclass
class Segment:
    """States at the output times one integrator run reached."""

    t: np.ndarray
    y: np.ndarray
    stats: SolverStats = field(default_factory=SolverStats)
    t_event: float | None = None
    y_event: np.ndarray | None = None
    yp_event: np.ndarray | None = None


class IntegrationError(RuntimeError):
    """An integrator could not continue; ``segment`` holds what it reached."""

    def __init__(self, message: str, t: float, segment: Segment):
        super().__init__(message)
        self.t = t
        self.segment = segment


class _Guard(Exception):
    """Raised inside the residual to abort a solve that runs over its wall-time budget."""


class _NonFinite(Exception):
    """Raised inside the residual when it returns nan or inf (IDA would retry forever)."""


@dataclass(frozen=True)
class IDA:
    """SUNDIALS IDA (variable-order, variable-step BDF) through scikit-sundae.

    Parameters
    ----------
    rtol : float
        Relative tolerance.
    atol : float
        Absolute tolerance. Every unknown of the discretisation is O(1)
        (generalised and fiber saturations, normalised liquid contents), so one
        scalar serves them all.
    linear_solver : {"band", "sparse", "dense"}
        Band (default; the unknowns are interleaved per node) uses IDA's
        column-grouped difference Jacobian; "sparse" uses SuperLU_MT with
        scikit-sundae's sparsity-aware difference Jacobian.
    max_order : int
        Highest BDF order (1–5).
    max_steps : int
        Most accepted steps in one run (scikit-sundae's default of 500 per
        output interval is lifted: the loop below takes one step at a time).
    max_wall_time : float
        Seconds after which the run is aborted with an error [s].
    jacobian : {"analytic", "difference"}
        With "band"/"dense": the discretisation's analytic Jacobian, or IDA's
        internal difference quotients. (IDA's quotients use increments of the
        size of the tolerance, which straddle the kinks of the regularised
        laws; on this problem they fail where the analytic one does not.)
    stall_steps : int
        A run whose last ``stall_steps`` accepted steps were each shorter than
        1e-13 of the time reached has stalled (SPEC §8) and is aborted.
    """

    rtol: float = 1e-4
    atol: float = 1e-6
    linear_solver: Literal["band", "sparse", "dense"] = "band"
    max_order: int = 5
    max_steps: int = 500_000
    max_wall_time: float = 600.0
    stall_steps: int = 200
    jacobian: Literal["analytic", "difference"] = "analytic"

    def __post_init__(self) -> None:
        if not (1e-14 <= self.rtol <= 0.5):
            raise ValueError(f"IDA.rtol = {self.rtol!r} is outside the allowed range [1e-14, 0.5]")
        if not (0.0 < self.atol <= 1.0):
            raise ValueError(f"IDA.atol = {self.atol!r} is outside the allowed range (0, 1]")
        if self.linear_solver not in ("band", "sparse", "dense"):
            raise ValueError(f"IDA.linear_solver = {self.linear_solver!r} must be 'band', "
                             "'sparse' or 'dense'")
        if self.max_order not in (1, 2, 3, 4, 5):
            raise ValueError(f"IDA.max_order = {self.max_order!r} must be 1..5")

    def run(self, system, t_start: float, y0, yp0, t_out) -> Segment:
        """Integrate from ``t_start`` through the increasing output times ``t_out``."""
        t_out = np.asarray(t_out, dtype=float)
        stats = SolverStats()
        counters = {"nfev": 0, "last_t": None, "attempts": 0}
        clock = time.perf_counter()
        deadline = clock + self.max_wall_time
        residual = system.residual

        def resfn(t, y, yp, res):
            counters["nfev"] += 1
            if t != counters["last_t"]:
                counters["last_t"] = t
                counters["attempts"] += 1
                if time.perf_counter() > deadline:
                    raise _Guard(t)
            residual(t, y, yp, res)
            if not np.isfinite(res).all():
                raise _NonFinite(t)

        options = dict(rtol=self.rtol, atol=self.atol, algebraic_idx=system.algebraic,
                       max_num_steps=100_000, max_order=self.max_order,
                       linsolver=self.linear_solver, max_nonlin_iters=4, max_conv_fails=20)
        if self.linear_solver == "band":
            options.update(lband=system.lband, uband=system.uband)
        if self.linear_solver in ("band", "dense") and self.jacobian == "analytic":
            options.update(jacfn=system.jacobian)
        elif self.linear_solver == "sparse":
            options.update(sparsity=system.pattern)
        event = getattr(system, "event", None)
        if event is not None:
            def eventsfn(t, y, yp, ev):
                ev[0] = event(t, y, yp)
            eventsfn.terminal = [True]
            eventsfn.direction = [0]
            options.update(eventsfn=eventsfn, num_events=1)
        solver = sksundae.ida.IDA(resfn, **options)

        ts, ys = [], []
        seg = Segment(np.empty(0), np.empty((0, len(y0))), stats)

        def finish(failed_message=None, t_now=None):
            seg.t = np.array(ts)
            seg.y = np.array(ys).reshape(len(ts), len(y0))
            stats.residual_evaluations = counters["nfev"]
            stats.step_attempts = counters["attempts"]
            stats.wall_time = time.perf_counter() - clock
            if failed_message is not None:
                raise IntegrationError(failed_message, t_now, seg)
            return seg

        try:
            solver.init_step(t_start, np.asarray(y0, float), np.asarray(yp0, float))
        except (RuntimeError, ValueError) as err:
            return finish(f"IDA could not start at t = {t_start:.6g} s: {err}", t_start)
        k = 0
        while k < len(t_out) and t_out[k] <= t_start:
            ts.append(t_out[k])
            ys.append(np.array(y0, float))
            k += 1
        t_now, t_end = t_start, t_out[-1]
        tiny = 0
        try:
            while k < len(t_out):
                r = solver.step(t_end, method="onestep", tstop=t_end)
                stats.jacobian_evaluations = int(r.njev)
                if r.status < 0:
                    return finish(f"IDA failed at t = {t_now:.6g} s after {stats.steps} steps: "
                                  f"{r.message} (status {r.status})", t_now)
                t_new = float(np.atleast_1d(r.t)[-1])
                # after an interpolated output IDA first hands back the step it had
                # already taken (t_new == t_now): that is not a new step
                fresh = t_new != t_now
                stats.steps += fresh
                y_new = np.atleast_2d(r.y)[-1]
                if not np.all(np.isfinite(y_new)):
                    return finish(f"IDA produced a non-finite state at t = {t_new:.6g} s", t_new)
                h = t_new - t_now
                if fresh:
                    tiny = tiny + 1 if h <= 1e-13 * max(abs(t_new), 1e-300) else 0
                if tiny >= self.stall_steps:
                    return finish(f"IDA stalled at t = {t_new:.6g} s: {tiny} consecutive "
                                  f"steps shorter than 1e-13·t", t_new)
                if stats.steps >= self.max_steps:
                    return finish(f"IDA reached max_steps = {self.max_steps} at "
                                  f"t = {t_new:.6g} s", t_new)
                event_hit = r.status == 2 or (r.t_events is not None and len(r.t_events) > 0)
                while k < len(t_out) and t_out[k] <= t_new:
                    if t_out[k] == t_new:
                        ts.append(t_new)
                        ys.append(y_new.copy())
                    else:
                        ri = solver.step(t_out[k], method="normal")
                        ts.append(t_out[k])
                        ys.append(np.atleast_2d(ri.y)[-1].copy())
                    k += 1
                t_now = t_new
                if event_hit:
                    seg.t_event = t_new
                    seg.y_event = y_new.copy()
                    seg.yp_event = np.atleast_2d(r.yp)[-1].copy()
                    break
        except _Guard:
            return finish(f"IDA exceeded max_wall_time = {self.max_wall_time:g} s at "
                          f"t = {t_now:.6g} s after {stats.steps} steps", t_now)
        except _NonFinite as bad:
            return finish(f"the residual became non-finite at t = {bad.args[0]:.6g} s "
                          f"(last accepted step t = {t_now:.6g} s)", t_now)
        return finish()


def default_output_times(t_end: float) -> np.ndarray:
    """0 plus a log-spaced grid from 1e-5 s (or t_end/1e3 if smaller) to ``t_end`` [s]."""
    lo = min(1e-5, t_end * 1e-3)
    n = max(2, int(round(20 * math.log10(t_end / lo))) + 1)
    return np.concatenate(([0.0], np.logspace(math.log10(lo), math.log10(t_end), n)))
