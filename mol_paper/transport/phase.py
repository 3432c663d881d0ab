"""One phase of a run: the DAE of a discretisation with a fixed set of held faces, and
the dose events that end it — the system the integrators see (residual, Jacobian,
bands and pattern, algebraic unknowns, events, the physical-bounds check, backward
Euler's Newton coordinates and liquid balance)."""

from __future__ import annotations

import numpy as np

from ..integrate import DAESystem
from .dae import Discretisation
from .newton import NewtonCoordinates

__all__ = ["Phase"]


class Phase(DAESystem):
    """The DAE of one discretisation with a fixed set of held faces, and the dose
    events that end it (the :class:`~mol_paper.integrate.DAESystem` integrators see)."""

    def __init__(self, disc: Discretisation, wet, dose_targets: dict | None = None,
                 bounds: tuple[float, float] | None = None, front: tuple | None = None):
        self.disc = disc
        self.wet = tuple(wet)
        self.algebraic = disc.algebraic_indices(self.wet)
        self._residual = disc.residual_function(self.wet)   # the compiled call, bound
        self.lband, self.uband, self.pattern = disc.lband, disc.uband, disc.pattern
        self.deficits = _with_fiber_deficits(disc)
        # face → liquid [m] it must have taken up (from t = 0) when its doses are absorbed
        self.dose_targets = dict(dose_targets or {})
        self.event_faces = tuple(self.dose_targets)
        # the front event (last): (entry, weight, level) of disc.front_probe, or None
        self.front = front
        self.front_index = len(self.event_faces) if front is not None else None
        self.n_events = len(self.event_faces) + (front is not None)
        # (allowed overpressure [Pa], saturation excursion [-], relative uptake decrease [-]
        # and, optionally, the liquid the domain held at t = 0 [m]: the decrease is
        # relative to all the liquid held)
        self.bounds = bounds
        # most liquid taken up at an accepted step so far [m] (updated by the check)
        self._absorbed_max = np.array([-np.inf])
        self._checker = None           # the compiled check (built on first use)
        # backward Euler's scaled residual (balance rows × Δt) weighted by these sums to
        # the step's change of liquid held minus liquid absorbed, per domain capacity:
        # free nodes' balance rows by C_i/V, absorbed-volume rows by −1 (a held face
        # node's row fixes its content, which counts on both sides)
        w = np.zeros(disc.n_unknowns)
        lay = disc.layout
        w[lay.content] = lay.capacity / disc.volume_scale
        for f in self.wet:
            w[lay.content[lay.face_node[f]]] = 0.0
        for ia in lay.absorbed.values():
            w[ia] = -1.0
        self.balance_weights = w

    def check_step(self, t, y):
        """Refusal message if accepted state ``y`` leaves its physical bounds, else None.

        IDA controls the local error only; a step that breaks a bound by more than
        the tolerance scale means its error estimate was fooled, and such a
        solution is refused rather than returned.
        """
        checker = self._checker
        if checker is None:
            if self.bounds is None:
                return None
            checker = self._checker = self.disc.step_checker(
                self.wet, *self.bounds[:3], self._held(), self._absorbed_max)
        # one compiled call decides (the bounds, then the uptake); only a refusal runs
        # the same tests in Python, for the message
        code = checker(y)
        if code == 0:
            return None
        held = self._held()
        if code == 1:
            problem = self.disc.bounds_violation(y, self.wet, *self.bounds[:2])
        else:
            problem = self._uptake_decrease(y, self.bounds[2], held)
        return (f"the solution left its physical bounds at t = {t:.6g} s: {problem}; the "
                "solver's error estimate was fooled: tighten rtol (or atol) or refine the mesh")

    def _held(self) -> float:
        """The liquid the domain held at t = 0 [m] (0 unless the bounds give it)."""
        return self.bounds[3] if len(self.bounds) > 3 else 0.0

    def _uptake_decrease(self, y, allowed: float, held: float = 0.0):
        """What flowed back out, if the liquid taken up fell by more than ``allowed``
        of the liquid the domain holds at most so far (``held`` [m] at t = 0 plus the
        most taken up), else None.

        Liquid only enters: a face is held at p_c = 0 and the sheet inside has p_c ≥ 0
        (any initial state has p_c > 0, and fibers only take up), so the flux through a
        held face points inwards. An outflow means an overpressure that the error test
        let through (seen at rtol = 1e-2). The allowance is relative to the liquid
        held, not to the uptake alone: the integrators hold the liquid contents to
        their tolerance, and from a nearly full start (S_p0 = 0.99) the uptake is 1 %
        of the liquid or less; IDA's approach to the saturated equilibrium overshoots
        it by ~1e-5 of the uptake there (measured 2.4e-5, S_p0 = 0.99 on Mesh(60)),
        ~1e-7 of the liquid held.
        """
        absorbed = sum(self.disc.absorbed(y, self.wet).values())
        top = float(self._absorbed_max[0])
        if absorbed >= top:
            self._absorbed_max[0] = absorbed
            return None
        # round-off floor: the liquid counts of a full domain are summed to ~1e-13
        if top - absorbed <= allowed * (top + held) + 1e-13 * self.disc.volume_scale:
            return None
        face = "the wetted end" if self.disc.layout.domain == "strip" else "a wetted face"
        return (f"the liquid taken up fell from {top:.6g} to {absorbed:.6g} m³/m² "
                f"(by {(top - absorbed) / (top + held):.2g} of the liquid held; allowed "
                f"{allowed:g}): "
                f"liquid flowed back out through {face}")

    def residual(self, t, y, yp, res):
        self._residual(y, yp, res)

    def jacobian(self, t, y, yp, res, cj, jac):
        self.disc.jacobian(t, y, yp, cj, jac, self.wet)

    def jacobian_entries(self, t, y, yp, cj):
        return self.disc.jacobian_entries(y, cj, self.wet)

    @property
    def coordinates(self):
        """Backward Euler's Newton coordinates (a new object at each read)."""
        return NewtonCoordinates(self.disc, self.wet)

    def describe_unknown(self, i: int) -> str:
        return self.disc.describe_unknown(i)

    def events(self, t, y, yp, out):
        # outstanding dose, normalised like the absorbed-volume unknowns (O(1))
        if self.event_faces:
            absorbed = self.disc.absorbed(y, self.wet)
            for k, f in enumerate(self.event_faces):
                out[k] = (self.dose_targets[f] - absorbed[f]) / self.disc.volume_scale
        if self.front is not None:
            # the front's level less the pore saturation at the probed position
            out[self.front_index] = self.front[2] - self.disc.probe_saturation(
                y, self.wet, *self.front[:2])


def _with_fiber_deficits(disc: Discretisation) -> tuple:
    """The pore deficits of ``disc`` and each fiber unknown's distance to full,
    ``v − 1`` (S_f − 1 for the capped law; S_f² − 1 for the exact one).

    IDA's error test is a root mean square over all unknowns, so one fiber that a
    step carries past S_f = 1 is diluted by the many others (on a 1 m strip of 800
    nodes most are dry and contribute nothing): the BDF extrapolation of its rising
    history overshot 1 by 16 rtol and the step passed. Held to ``rtol |v − 1| +
    atol`` as well, a fiber close to full is held to atol there, as a saturated
    node's pores are by its pore deficit. In a sheet the fibers of every node approach
    full together, and held to ``rtol S_f`` only their errors added up in the mean
    fiber saturation (coated MondiCF immersion: 1.05e-4 at t = 4.4 s, S_f = 0.99;
    with the distance to full 3.1e-5).
    """
    theta, offset, rows, cols, coef = disc.pore_deficits()
    fiber = disc.layout.fiber
    return (np.concatenate([theta, fiber]), np.concatenate([offset, np.ones(len(fiber))]),
            rows, cols, coef)
