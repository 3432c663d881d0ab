"""SUNDIALS IDA (variable-order, variable-step BDF) through scikit-sundae.

:class:`IDA` integrates a :class:`~mol_paper.integrate.base.DAESystem`; its pieces:
the unknowns IDA sees (the system's own, or with the deficits interleaved:
``_DeficitUnknowns``), the residual hook that counts steps and guards the run
(``_ResidualHook``), the root function that checks every accepted step and holds
the events (``_root_function``), and the stepping to the output times
(``IDA._advance``).
"""

from __future__ import annotations

import contextlib
import inspect
import math
import time
from dataclasses import dataclass
from typing import Literal

import numpy as np
import sksundae
from scipy import sparse

from ..laws.kernels import pointwise
from ..text import count
from .base import DAESystem, check_system
from .common import OutputRecorder, Segment, SolverStats, StepWatch, StopRun

__all__ = ["IDA"]


#: Restarts of IDA from the last accepted state after a step that left the physical
#: bounds: at most this many before the run passes the time first refused, else the run
#: is refused.
#: IDA's modified Newton keeps a Jacobian for many steps and stops after one iteration
#: when the root mean square of the correction over all unknowns is small, so one node
#: whose exchange changed by orders of magnitude since (a fiber filling at the toe of a
#: wicking front) can be accepted unconverged; a restart re-evaluates the Jacobian and
#: starts at order 1, as IDA does after a failed step (docs/wicking.md).
RESTARTS = 3
#: the largest step count IDA's options take (2³¹ − 2: the step limit + 1 fits a C long
#: of 32 bits)
MAX_COUNT = 2**31 - 2


class _Guard(Exception):
    """Raised inside the residual to abort a solve that runs over its wall-time budget."""


class _NonFinite(Exception):
    """Raised inside the residual when it returns nan or inf (IDA would retry forever)."""


class _Refused(Exception):
    """Raised inside IDA's root function when an accepted step fails ``check_step``."""


@contextlib.contextmanager
def _small_pages():
    """Arrays allocated meanwhile get ordinary pages, not numpy's huge pages.

    scikit-sundae allocates a dense n × n Jacobian template (on IDA's first step) of which
    only the band is written; backed by 2 MB pages, each row's first write zeroes the
    rows around it, and the whole template became resident (plain immersion, 5000 nodes:
    3.3 GB, the first Jacobian 42 s on a loaded machine). With 4 KB pages it costs the
    band's pages. (numpy's own switch; without it nothing changes.)
    """
    try:
        from numpy._core.multiarray import _set_madvise_hugepage
    except ImportError:
        try:
            from numpy.core.multiarray import _set_madvise_hugepage
        except ImportError:
            _set_madvise_hugepage = None
    if _set_madvise_hugepage is None:
        yield
        return
    before = _set_madvise_hugepage(False)
    try:
        yield
    finally:
        _set_madvise_hugepage(before)


class _OwnUnknowns:
    """IDA's unknowns are the system's own ``y`` (no deficit map)."""

    def __init__(self, system):
        self.system = system
        self.algebraic, self.pattern = system.algebraic, system.pattern
        self.lband, self.uband = system.lband, system.uband
        sys_residual = system.residual

        def residual(t, w, wp, res) -> bool:
            """The system's residual into ``res``; whether it is finite."""
            sys_residual(t, w, wp, res)
            return bool(np.isfinite(res).all())
        self.residual = residual

    @staticmethod
    def state(w):
        return w

    rate = of_state = of_rate = state

    @staticmethod
    def stage(w, wp, w_to, wp_to):
        """Copy ``w``, ``ẇ`` into ``w_to``, ``wp_to`` (one compiled call); y of ``w``."""
        _copy_pair(w, wp, w_to, wp_to)
        return w

    def atol(self, atol: float):
        """IDA's absolute tolerance: ``atol`` times the system's ``atol_scale``."""
        scale = self.system.atol_scale
        return atol if scale is None else atol * np.asarray(scale, float)

    def jacobian(self, t, w, wp, res, cj, jac):
        self.system.jacobian(t, w, wp, res, cj, jac)

    def describe(self, describe):
        return describe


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
        # e_k is z[epos[k]]: after its anchor and the deficits before it on that anchor
        order = np.lexsort((np.arange(m), anchor))
        rank = np.empty(m, int)
        rank[order] = np.arange(m) - np.searchsorted(anchor[order], anchor[order], "left")
        self.epos = self.pos[anchor] + 1 + rank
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

    def state_and_rate(self, z, zp) -> tuple[np.ndarray, np.ndarray]:
        """y of ``z`` and ẏ of ``ż`` (the reused buffers; one compiled call)."""
        _gather_pair(z, zp, self.pos, self._y, self._yp)
        return self._y, self._yp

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

    def residual_function(self, residual):
        """``f(t, z, ż, res)``: the system's ``residual`` at the positions of ``y``, and
        the deficit rows; whether all of it is finite (one gather, the residual, one
        placement, its arguments bound once: IDA calls it about twice per step)."""
        gather, place = _gather_pair, _place_with_deficits
        pos, y, yp, res_y = self.pos, self._y, self._yp, self._res
        ptheta, offset, kf, coef, pcols, epos = (self.ptheta, self.offset, self.kf,
                                                 self.coef, self.pcols, self.epos)

        def deficit_residual(t, z, zp, res) -> bool:
            gather(z, zp, pos, y, yp)
            residual(t, y, yp, res_y)
            return place(res_y, z, pos, ptheta, offset, kf, coef, pcols, epos, res)
        return deficit_residual

    def stage(self, z, zp, z_to, zp_to) -> np.ndarray:
        """Copy ``z``, ``ż`` into ``z_to``, ``zp_to`` and gather y of ``z`` (a reused
        buffer; one compiled call)."""
        _gather_and_copy(z, zp, self.pos, self._y, z_to, zp_to)
        return self._y

    def jacobian(self, entries, jac) -> None:
        """Place the system's entries ``(rows, cols, values)`` and the deficit rows in
        the 2-D template ``jac``."""
        rows, cols, vals = entries
        if self._flat_key is not rows:    # the system's structure is cached: one per phase
            self._flat_key = rows
            self._flat = (self.pos[rows], self.pos[cols])
        _place_jacobian(jac, *self._flat, vals, self._e_rows, self._e_cols, self._e_vals)

    def describe(self, describe):
        """``describe`` (of the system's indices) for IDA's indices."""
        which = np.full(self.size, -1)
        which[self.pos] = np.arange(self.n)
        node_of_e = dict(zip(self.epos.tolist(), self.theta.tolist(), strict=True))

        def of(i: int) -> str:
            if which[i] >= 0:
                return describe(int(which[i])) if describe else f"unknown {which[i]}"
            j = node_of_e[i]
            # the deficit from full of that unknown (a node's pores, or a fiber)
            return "deficit from full of " + (describe(j) if describe else f"unknown {j}")
        return of


@pointwise
def _gather_pair(z, zp, pos, y, yp):
    """``y = z[pos]``, ``yp = zp[pos]`` (one compiled call for both)."""
    for j in range(pos.size):
        y[j] = z[pos[j]]
        yp[j] = zp[pos[j]]
    return 0


@pointwise
def _gather_and_copy(z, zp, pos, y, z_to, zp_to):
    """``y = z[pos]``, ``z_to[:] = z``, ``zp_to[:] = zp`` (one compiled call)."""
    for j in range(pos.size):
        y[j] = z[pos[j]]
    for i in range(z.size):
        z_to[i] = z[i]
        zp_to[i] = zp[i]
    return 0


@pointwise
def _copy_pair(w, wp, w_to, wp_to):
    """``w_to[:] = w``, ``wp_to[:] = wp`` (one compiled call)."""
    for i in range(w.size):
        w_to[i] = w[i]
        wp_to[i] = wp[i]
    return 0


@pointwise
def _place_with_deficits(res_y, z, pos, ptheta, offset, kf, coef, pcols, epos, res):
    """The system's residual ``res_y`` at the positions ``pos`` of ``res``, and the rows
    ``e_k − (θ_k − offset_k − Σ coef · v)`` of the deficits (one compiled loop: the
    numpy scatter cost ~10 µs per residual); whether all of ``res`` is finite."""
    for j in range(pos.size):
        res[pos[j]] = res_y[j]
    for k in range(epos.size):
        res[epos[k]] = z[ptheta[k]] - offset[k]
    for r in range(kf.size):
        res[epos[kf[r]]] -= coef[r] * z[pcols[r]]
    for k in range(epos.size):
        res[epos[k]] = z[epos[k]] - res[epos[k]]
    for i in range(res.size):
        if not math.isfinite(res[i]):
            return False
    return True


@pointwise
def _place_jacobian(jac, rows, cols, vals, e_rows, e_cols, e_vals):
    """``jac[rows, cols] = vals``, then ``jac[e_rows, e_cols] = e_vals`` (the 2-D dense
    template; one compiled loop instead of numpy's scatters)."""
    for m in range(vals.size):
        jac[rows[m], cols[m]] = vals[m]
    for m in range(e_vals.size):
        jac[e_rows[m], e_cols[m]] = e_vals[m]
    return 0


class _WithDeficits:
    """IDA's unknowns are ``y`` with the system's deficits interleaved."""

    def __init__(self, system, n: int):
        self.aug = aug = _DeficitUnknowns(n, system.deficits, system.pattern,
                                          system.algebraic)
        self.system = system
        self.algebraic, self.pattern = aug.algebraic, aug.pattern
        self.lband, self.uband = aug.lband, aug.uband
        self.state, self.rate = aug.state, aug.rate
        self.of_state, self.of_rate = aug.of_state, aug.of_rate
        self._scale = system.atol_scale
        self.describe, self.stage = aug.describe, aug.stage
        self.residual = aug.residual_function(system.residual)

    def atol(self, atol: float):
        """IDA's absolute tolerance: ``atol`` times the system's ``atol_scale`` for
        ``y``, ``atol`` for the deficits (they hold saturated nodes to ``atol``)."""
        if self._scale is None:
            return atol
        out = np.full(self.aug.size, float(atol))
        out[self.aug.pos] = atol * np.asarray(self._scale, float)
        return out

    def jacobian(self, t, w, wp, res, cj, jac):
        aug = self.aug
        aug.jacobian(self.system.jacobian_entries(t, *aug.state_and_rate(w, wp), cj), jac)


class _ResidualHook:
    """IDA's residual function: counts the evaluations, tells the watch of each new
    attempt (and of the Newton iterates while it diagnoses a stall), guards the wall
    time and refuses a non-finite residual."""

    def __init__(self, residual, watch: StepWatch, deadline: float):
        self.residual, self.watch, self.deadline = residual, watch, deadline

    def __call__(self, t, w, wp, res):
        watch = self.watch
        watch.nfev += 1
        if t != watch.last:
            watch.attempt(t, w)   # IDA's own unknowns: its error weights
            if time.perf_counter() > self.deadline:
                raise _Guard(t)
        elif watch.diagnosing:
            watch.iterate(w)
        if not self.residual(t, w, wp, res):   # the unknowns' residual: whether finite
            raise _NonFinite(t)


def _checks_steps(system) -> bool:
    """The system has its own ``check_step`` (the neutral one accepts every step, so
    IDA needs no root function for it)."""
    return inspect.getattr_static(system, "check_step") is not DAESystem.check_step


class _LastGood:
    """The last accepted step that passed ``check_step``: (t, IDA's w, ẇ), or None; a
    refused step restarts IDA from there (:data:`RESTARTS`).

    Two pairs of buffers: the root function copies each accepted step into the
    ``spare`` pair (with the gather of its y, one compiled call) before checking it,
    and :meth:`take` makes that pair the last good state once the check passed."""

    def __init__(self):
        self.state = None
        self.spare = None

    def keep(self, t, w, wp) -> None:
        """Copy ``(t, w, ẇ)`` in as the last good state."""
        if self.state is None:
            self.state = (t, np.array(w, float), np.array(wp, float))
            self.spare = (np.empty_like(self.state[1]), np.empty_like(self.state[2]))
        else:
            _, w0, wp0 = self.state
            np.copyto(w0, w)
            np.copyto(wp0, wp)
            self.state = (t, w0, wp0)

    def take(self, t) -> None:
        """The ``spare`` buffers hold the state at ``t``, which passed the check: it is
        the last good state, and the previous one's buffers become the spare."""
        _, w0, wp0 = self.state
        self.state = (t, *self.spare)
        self.spare = (w0, wp0)


def _root_function(system, unknowns, watch: StepWatch, last_good: _LastGood):
    """IDA's root function: the system's events, and (last, never a root) the check of
    every accepted step; None if there is neither."""
    n_events, check = system.n_events, _checks_steps(system)
    if not (n_events or check):
        return None, 0
    events, check_step = system.events, system.check_step
    state, rate, stage = unknowns.state, unknowns.rate, unknowns.stage

    # the root function at the time of the last attempt is the end of an accepted
    # step; at other times it sees IDA's interpolant. The check's entry is never a
    # root: the check is the side effect.
    def checked(t, w, wp, ev):
        ev[n_events] = 1.0
        if t == watch.last:
            problem = check_step(t, stage(w, wp, *last_good.spare))
            if problem is not None:
                raise _Refused(t, problem)
            last_good.take(t)

    if not n_events:
        eventsfn = checked
    elif not check:
        def eventsfn(t, w, wp, ev):
            events(t, state(w), rate(wp), ev)
    else:
        def eventsfn(t, w, wp, ev):
            events(t, state(w), rate(wp), ev)
            checked(t, w, wp, ev)
    n_total = n_events + check
    eventsfn.terminal = [True] * n_total
    eventsfn.direction = [0] * n_total
    return eventsfn, n_total


@dataclass(frozen=True)
class IDA:
    """SUNDIALS IDA (variable-order, variable-step BDF) through scikit-sundae.

    Parameters
    ----------
    rtol : float
        Relative tolerance, in [1e-14, 1e-2]. The error weights are
        ``1/(rtol |y| + atol)`` on unknowns of order 1, so with the default
        ``atol = 1e-6`` a rtol below ~1e-6 no longer tightens the result (the absolute
        tolerance dominates: plain immersion on ``Mesh(60)`` keeps its largest S_p error
        at ~2e-5 from rtol 1e-6 to 1e-10); lower ``atol`` with it (rtol 1e-8 with
        atol 1e-11: 8.5e-9).
    atol : float
        Absolute tolerance, in (0, 1e-2]. One scalar: a system's unknowns are O(1)
        (:mod:`~mol_paper.integrate.base`); a system's ``atol_scale`` multiplies it
        per unknown (the deficits are held to ``atol`` itself).
    linear_solver : {"band", "sparse", "dense"}
        Band (default; the unknowns are interleaved per node) and "dense" use the
        Jacobian chosen by ``jacobian`` (default analytic); "sparse" uses SuperLU_MT
        with scikit-sundae's sparsity-aware difference Jacobian.
    max_order : int
        Highest BDF order (1–5).
    max_steps : int
        Most accepted steps in one run, 1 … 2³¹ − 2 (scikit-sundae's default of
        500 per output interval is lifted: this is the limit of the whole run).
    max_wall_time : float
        Seconds after which the run is aborted with an error [s], > 0
        (``math.inf``: no limit).
    jacobian : {"analytic", "difference"}
        With "band"/"dense": the system's analytic Jacobian, or IDA's
        internal difference quotients. (IDA's quotients use increments of the
        size of the tolerance, which straddle the kinks of the regularised
        laws; on this problem they fail where the analytic one does not.)
    stall_steps : int
        A run whose last ``stall_steps`` accepted steps (1 … 2³¹ − 2) were each
        shorter than 1e-13 of the time reached has stalled and is aborted.
    stall_window, stall_progress : int, float
        A run whose last ``stall_window`` accepted steps (1 … 2³¹ − 2; progress in
        [0, 1)) advanced the time by less
        than ``stall_progress`` (at rtol ≤ 1e-4: times (rtol/1e-4)^(1/3), see
        :attr:`stall_share`) of the time elapsed since its start crawls: it has
        stalled too and is aborted (at the default rtol, finished runs advance
        ≥ 0.12 of it per 1000 steps; ``stats["slowest_progress"]`` is a run's least
        share).

    Notes
    -----
    With a system :attr:`~mol_paper.integrate.base.DAESystem.deficits` map (the paper
    model's pore liquid deficits) IDA integrates the state ``y`` with one algebraic
    unknown per deficit interleaved, ``e = deficit(y)``
    (rows ``e − deficit(y) = 0``, in no other equation). SUNDIALS includes algebraic
    unknowns in its local error test, and the error estimate of ``e`` is the same
    linear combination of those of ``y``: with weights ``1/(rtol |·| + atol)`` a dry
    node (content θ ≈ 0) and a saturated node (deficit ≈ 0, whose content moves its
    pressure by p_c,min/ε per unit) are both held to ``atol``. The map is linear, so
    BDF's discrete conservation of ``y`` is exact.

    The system's ``check_step`` runs on every accepted step through IDA's root
    function (evaluated at the end of each successful step; its other evaluations,
    at interpolated output and root-search times, are not checked), so what a
    check decides does not depend on the output times. A step it refuses is not
    returned: IDA restarts from the last accepted state that passed it (a fresh
    Jacobian, order 1 and IDA's own first step: ``IDAReInit`` of the same solver), and
    the run is refused only after
    :data:`RESTARTS` restarts that did not get past the time first refused
    (``stats.restarts`` counts them).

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
        if not 0.0 <= self.stall_progress < 1.0:
            raise ValueError(f"IDA.stall_progress = {self.stall_progress!r} is outside the "
                             "allowed range [0, 1)")
        # scikit-sundae refuses max_steps < 1 with its own words ("'max_num_steps' must be
        # > 0."), max_steps = 0 put SUNDIALS' C message on stderr, and a wall time or
        # stall_steps of 0 aborted every run at its start
        # (at most MAX_COUNT: SUNDIALS takes the step limit as a C long, 32 bits on
        # Windows, and a larger count overflowed inside scikit-sundae with a traceback)
        for name in ("max_steps", "stall_steps", "stall_window"):
            value = getattr(self, name)
            if not (isinstance(value, int) and not isinstance(value, bool)
                    and 1 <= value <= MAX_COUNT):
                raise ValueError(f"IDA.{name} = {value!r} must be an integer in "
                                 f"[1, {MAX_COUNT}]")
        if not (isinstance(self.max_wall_time, (int, float))
                and not isinstance(self.max_wall_time, bool) and self.max_wall_time > 0):
            raise ValueError(f"IDA.max_wall_time = {self.max_wall_time!r} must be a positive "
                             "time [s] (math.inf: no limit)")
        if self.jacobian not in ("analytic", "difference"):
            raise ValueError(f"IDA.jacobian = {self.jacobian!r} must be 'analytic' or "
                             "'difference'")

    @property
    def stall_share(self) -> float:
        """The crawl threshold at this rtol: ``stall_progress · min(1, rtol/1e-4)^(1/3)``.

        IDA's steps per e-fold of time grow like rtol^(−1/(q+1)) at order q: a healthy
        run's least share per 1000 steps falls from ≥ 0.19 at rtol 1e-4 to 0.020 at
        1e-10 (plain MondiCF, 200 nodes), so the threshold falls with it (to 2e-4 there).
        """
        return self.stall_progress * min(1.0, self.rtol / 1e-4) ** (1.0 / 3.0)

    def run(self, system: DAESystem, t_start: float, y0, yp0, t_out,
            t_stop: float | None = None, *, progress=None) -> Segment:
        """Integrate ``system`` from ``t_start`` [s] to ``t_stop`` [s] (or an event),
        recording the states at the increasing output times ``t_out`` [s] on the way.

        ``y0``, ``yp0``: consistent initial state and derivative, ``(n,)``;
        ``progress(t, steps)``, if given, is called on every accepted step.
        """
        check_system(system, "IDA")
        stats = SolverStats()
        rec = OutputRecorder(t_out, t_stop, len(y0), stats)
        unknowns = (_OwnUnknowns(system) if system.deficits is None
                    else _WithDeficits(system, len(y0)))
        watch = StepWatch(t_start, self.stall_steps, self.max_steps, progress,
                          self.stall_window, self.stall_share, rtol=self.rtol,
                          atol=unknowns.atol(self.atol),
                          describe=unknowns.describe(system.describe_unknown))
        hook = _ResidualHook(unknowns.residual, watch, rec.clock + self.max_wall_time)
        last_good = _LastGood()
        options = self._options(system, unknowns, watch, last_good)
        solver = sksundae.ida.IDA(hook, **options)

        def finish(failed_message=None, t_now=None, y_now=None, yp_now=None):
            if failed_message is None:
                watch.close()
            stats.steps = watch.steps
            stats.step_attempts = watch.attempts
            stats.residual_evaluations = watch.nfev
            stats.slowest_progress = watch.slowest
            return rec.finish(failed_message, t_now, y_now, yp_now)

        try:
            with _small_pages():     # the dense Jacobian template is allocated here
                solver.init_step(t_start, unknowns.of_state(y0), unknowns.of_rate(yp0))
        except (RuntimeError, ValueError) as err:
            return finish(f"IDA could not start at t = {t_start:.6g} s: {err}", t_start)
        except _Refused as bad:
            return finish(bad.args[1], bad.args[0])
        while rec.pending and rec.next_output <= t_start:
            rec.add(y0)
        last_good.keep(t_start, unknowns.of_state(y0), unknowns.of_rate(yp0))
        barrier, tries, njev = None, 0, 0
        while True:
            try:
                return finish(*self._advance(solver, rec, watch, unknowns, stats, t_start,
                                             y0, yp0, njev))
            except _Refused as bad:
                # restart from the last accepted state within the bounds, as IDA retries
                # a rejected step: a fresh Jacobian, order 1, a short first step
                good = last_good.state
                if good is None or not good[0] < bad.args[0]:
                    return finish(bad.args[1], bad.args[0])
                # one episode until the run passes the time first refused in it
                tries = tries + 1 if barrier is not None and good[0] < barrier else 1
                if tries == 1:
                    barrier = bad.args[0]
                if tries > RESTARTS:
                    return finish(bad.args[1], bad.args[0])
                njev = stats.jacobian_evaluations   # the re-initialised IDA counts from 0
                t_start = good[0]
                y0, yp0 = unknowns.state(good[1]).copy(), unknowns.rate(good[2]).copy()
                try:
                    # IDAReInit on the same solver (no second dense Jacobian template)
                    solver.init_step(good[0], good[1].copy(), good[2].copy())
                except (RuntimeError, ValueError) as err:
                    return finish(f"IDA could not restart at t = {good[0]:.6g} s: {err}",
                                  good[0])
                stats.restarts += 1
            except _Guard:
                return finish(f"IDA exceeded max_wall_time = {self.max_wall_time:g} s at "
                              f"t = {watch.reached:.6g} s after {count(watch.steps, 'step')}",
                              watch.reached)
            except _NonFinite as bad:
                return finish(f"the residual became non-finite at t = {bad.args[0]:.6g} s "
                              f"(last accepted step t = {watch.reached:.6g} s)",
                              watch.reached)
            except StopRun as stop:
                return finish(str(stop), watch.reached)

    def _options(self, system, unknowns, watch: StepWatch, last_good: _LastGood) -> dict:
        """scikit-sundae's options for this run: tolerances, linear solver, Jacobian,
        the root function."""
        options = dict(rtol=self.rtol, atol=unknowns.atol(self.atol),
                       algebraic_idx=unknowns.algebraic,
                       max_num_steps=self.max_steps + 1, max_order=self.max_order,
                       linsolver=self.linear_solver, max_nonlin_iters=4, max_conv_fails=20)
        if self.linear_solver == "band":
            options.update(lband=unknowns.lband, uband=unknowns.uband)
        if self.linear_solver in ("band", "dense") and self.jacobian == "analytic":
            options.update(jacfn=unknowns.jacobian)
        elif self.linear_solver == "sparse":
            options.update(sparsity=unknowns.pattern)
        eventsfn, n_total = _root_function(system, unknowns, watch, last_good)
        if eventsfn is not None:
            options.update(eventsfn=eventsfn, num_events=n_total)
        return options

    @staticmethod
    def _advance(solver, rec: OutputRecorder, watch: StepWatch, unknowns, stats,
                 t_start, y0, yp0, njev: int = 0) -> tuple:
        """IDA's own stepping to each output time (one Python round trip per output,
        not per step: per step that cost ~40 % of a run; the residual hook counts the
        steps and watches for stalls): the arguments of ``finish``."""
        t_now, t_end = t_start, rec.t_end
        y_new, yp_new = np.asarray(y0, float), np.asarray(yp0, float)
        while t_now < t_end:
            r = solver.step(rec.next_output if rec.pending else t_end, method="normal",
                            tstop=t_end)
            stats.jacobian_evaluations = njev + int(r.njev)
            if r.status < 0:
                return (f"IDA failed at t = {watch.reached:.6g} s after "
                        f"{count(watch.steps, 'step')}: {r.message} (status {r.status})",
                        watch.reached)
            if watch.stall is not None:      # ended while diagnosing a stall
                return watch.stall_message(), watch.reached
            t_new = float(np.atleast_1d(r.t)[-1])
            y_new = unknowns.state(np.atleast_2d(r.y)[-1]).copy()
            yp_new = unknowns.rate(np.atleast_2d(r.yp)[-1]).copy()
            if not np.all(np.isfinite(y_new)):
                return f"IDA produced a non-finite state at t = {t_new:.6g} s", t_new
            while rec.pending and rec.next_output <= t_new:
                if rec.next_output == t_new:
                    rec.add(y_new)
                else:
                    w = solver.step(rec.next_output, method="normal").y
                    rec.add(unknowns.state(np.atleast_2d(w)[-1]))
            t_now = t_new
            if r.status == 2:   # an event
                rec.seg.fired = tuple(int(i) for i in
                                      np.flatnonzero(np.atleast_2d(r.i_events)[-1]))
                break
        return None, t_now, y_new, yp_new
