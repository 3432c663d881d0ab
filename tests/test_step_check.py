"""The per-step check of a phase (the physical bounds and the uptake guard, run on every
accepted step) is one compiled call; it must decide exactly as the plain Python check it
replaced, which is kept here as the reference: the bounds test of
:meth:`Discretisation.bounds_violation`, then the liquid taken up (the sum of
:meth:`Discretisation.absorbed`) against the most taken up so far.

The states are the accepted steps of real runs, and copies of them built to break each
bound (an overpressure, a pore overdraw, a fiber beyond full or below empty, an outflow
through a held face), some just inside and just outside the allowances.
"""

from __future__ import annotations

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.transport.bounds import BoundsCheck
from mol_paper.transport.options import TransportOptions
from mol_paper.transport.phase import Phase


class _PythonCheck:
    """The per-step check as plain Python (the code before the compiled check, its
    decision of the bounds in numpy as well)."""

    def __init__(self, phase: Phase):
        self.disc, self.wet, self.bounds = phase.disc, phase.wet, phase.bounds
        self.top = -np.inf

    def breached(self, y, p_tol, tol) -> bool:
        """The bounds test in numpy: the pore liquid per node C θ − coef S_f within the
        cached (most, least), each fiber's S_f within [−tol, 1 + tol]."""
        disc, lay = self.disc, self.disc.layout
        hi, lo = BoundsCheck(disc).ranges(self.wet, p_tol, tol)
        v = y[lay.fiber]
        s_f = v if disc.options.fiber_floor > 0 else np.sqrt(np.maximum(v, 0.0))
        pore = lay.capacity * y[lay.content]
        pore[lay.fiber_node] -= lay.fiber_content_coef * s_f
        return bool((s_f < -tol).any() or (s_f > 1.0 + tol).any() or (pore > hi).any()
                    or (pore < lo).any())

    def __call__(self, t, y):
        disc, (p_tol, tol, allowed) = self.disc, self.bounds[:3]
        held = self.bounds[3] if len(self.bounds) > 3 else 0.0
        problem = disc.bounds_violation(y, self.wet, p_tol, tol)
        assert (problem is not None) == self.breached(y, p_tol, tol)
        if problem is None:
            absorbed = sum(disc.absorbed(y, self.wet).values())
            top = self.top
            if absorbed >= top:
                self.top = absorbed
            elif top - absorbed > allowed * (top + held) + 1e-13 * disc.volume_scale:
                problem = (f"the liquid taken up fell from {top:.6g} to {absorbed:.6g} m³/m² "
                           f"(by {(top - absorbed) / (top + held):.2g} of the liquid held; "
                           f"allowed {allowed:g}): liquid flowed back out through a wetted face")
        if problem is None:
            return None
        return (f"the solution left its physical bounds at t = {t:.6g} s: {problem}; the "
                "solver's error estimate was fooled: tighten rtol (or atol) or refine the mesh")


def _accepted_states(monkeypatch, sheet, options):
    """(phase, [(t, y)]) of every step the check saw in a short immersion run."""
    seen = []
    check = Phase.check_step

    def recording(self, t, y):
        seen.append((self, t, np.array(y)))
        return check(self, t, y)
    monkeypatch.setattr(Phase, "check_step", recording)
    mp.simulate(mp.Immersion(sheet, P.DW), 0.05, mesh=mp.Mesh(30), options=options)
    monkeypatch.undo()
    phase = seen[-1][0]
    return phase, [(t, y) for p, t, y in seen if p is phase]


def _broken(phase, y):
    """(kind, state) copies of ``y`` built to break each bound, or to come close."""
    disc, lay = phase.disc, phase.disc.layout
    tol = phase.bounds[1]
    capped = disc.options.fiber_floor > 0
    held = {lay.face_node[f] for f in phase.wet}
    inner = [i for i in range(lay.n_nodes) if i not in held]
    out = []
    for i in (inner[0], inner[len(inner) // 2], inner[-1]):
        for kind, theta in (("overpressure", 1.5), ("overdraw", -0.01),
                            ("overdraw", -0.1 * tol)):
            z = y.copy()
            z[lay.content[i]] = theta
            out.append((kind, z))
    for f in phase.wet:                  # a held face node is full by its equation
        z = y.copy()
        z[lay.content[lay.face_node[f]]] = 1.5
        out.append(("held", z))
    for k in (0, len(lay.fiber) // 2, len(lay.fiber) - 1):
        for s in (1.0 + 2 * tol, 1.0 + tol, 1.0 + tol * (1 + 1e-9), -2 * tol, -tol):
            z = y.copy()
            z[lay.fiber[k]] = s if capped else np.sign(s) * s * s
            out.append(("fiber", z))
    taken = sum(disc.absorbed(y, phase.wet).values())   # the most taken up: y's
    for ia in lay.absorbed.values():
        for fall in (1e-9, 1e-6, 0.9e-5, 1.1e-5, 1e-4, 0.5):
            z = y.copy()
            z[ia] -= fall * taken / disc.volume_scale
            out.append(("uptake", z))
    return out


@pytest.mark.parametrize("coating", ["none", "both"])
@pytest.mark.parametrize("fiber_floor", [1e-4, 0.0])
def test_the_compiled_check_refuses_what_the_python_check_refused(monkeypatch, coating,
                                                                   fiber_floor):
    sheet = mp.Sheet(P.MONDI_CF, P.COATING, coating)
    options = TransportOptions(fiber_floor=fiber_floor)
    run_phase, states = _accepted_states(monkeypatch, sheet, options)
    assert len(states) > 20
    phase = Phase(run_phase.disc, run_phase.wet, bounds=run_phase.bounds)
    reference = _PythonCheck(phase)
    for t, y in states:                  # the run's own steps, in order
        assert phase.check_step(t, y) == reference(t, y)
        assert phase._absorbed_max[0] == reference.top   # the same most taken up
    refused = {}
    for t, y in (states[len(states) // 4], states[len(states) // 2], states[-1]):
        for kind, z in _broken(phase, y):
            # each after its own accepted state: the most taken up is that of y
            fresh = Phase(run_phase.disc, run_phase.wet, bounds=run_phase.bounds)
            reference = _PythonCheck(fresh)
            assert fresh.check_step(t, y) is None and reference(t, y) is None
            got, want = fresh.check_step(t, z), reference(t, z)
            assert got == want, kind
            assert fresh._absorbed_max[0] == reference.top
            refused.setdefault(kind, []).append(want is not None)
    # each way of breaking a bound was refused, and only some near the allowances
    assert all(refused["overpressure"]) and not any(refused["held"])
    assert any(refused["overdraw"]) and not all(refused["overdraw"])
    assert any(refused["fiber"]) and not all(refused["fiber"])
    assert any(refused["uptake"]) and not all(refused["uptake"])
