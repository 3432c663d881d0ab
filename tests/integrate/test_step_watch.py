"""IDA's step accounting seen from the residual's times: accepted and rejected attempts,
the collapse stall and ``max_steps``."""

import pytest

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.integrate.common import StepWatch, StopRun


def test_step_watch_counts_accepted_and_rejected_attempts():
    seen = []
    w = StepWatch(0.0, stall_steps=5, max_steps=100, report=lambda t, n: seen.append((t, n)))
    # attempts: 1 (ok), 3 (rejected), 2 (ok), 4 (ok), and 6 open at the end
    for t in (1.0, 3.0, 2.0, 4.0, 6.0):
        w.attempt(t)
    assert (w.steps, w.attempts, w.reached) == (3, 5, 4.0)
    w.close()
    assert (w.steps, w.reached) == (4, 6.0)
    assert seen == [(1.0, 1), (2.0, 2), (4.0, 3), (6.0, 4)]


def test_step_watch_detects_a_stall_and_max_steps():
    w = StepWatch(1.0, stall_steps=5, max_steps=10**6, report=None, diagnose=0)
    t = 1.0
    with pytest.raises(StopRun, match="stalled at t = 1 s: 5 consecutive steps shorter"):
        for _ in range(10):
            t += 1e-15
            w.attempt(t)
    w = StepWatch(0.0, stall_steps=5, max_steps=3, report=None)
    with pytest.raises(StopRun, match="max_steps = 3"):
        for t in (1.0, 2.0, 3.0, 4.0, 5.0):
            w.attempt(t)


def test_ida_max_steps_is_a_clear_error_with_the_partial_solution():
    scene = mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW)
    with pytest.raises(mp.SolverError, match="max_steps = 50") as info:
        mp.simulate(scene, 10.0, mesh=mp.Mesh(40), solver=mp.IDA(max_steps=50))
    partial = info.value.solution
    assert partial.stats["steps"] == 50 and partial.t[0] == 0.0 and partial.t[-1] < 10.0
