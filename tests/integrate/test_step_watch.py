"""IDA's step accounting seen from the residual's times: accepted and rejected attempts,
the collapse stall and ``max_steps``."""

import numpy as np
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


def test_the_output_times_do_not_change_idas_steps():
    """IDA steps past each output time and interpolates back (``method="normal"`` with
    ``tstop`` only at the end), so the outputs cost a round trip each but no steps: two
    outputs or 400 give the same step sequence (plain immersion: 2452 steps either way
    at 200 nodes, benchmarks/step_levers.py) and the same final state."""
    scene = mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW)
    few = mp.simulate(scene, 0.5, t_eval=[0.0, 0.5], mesh=mp.Mesh(30))
    many = mp.simulate(scene, 0.5, t_eval=np.linspace(0.0, 0.5, 400), mesh=mp.Mesh(30))
    assert few.success and many.success
    assert few.stats["steps"] == many.stats["steps"]
    assert few.stats["residual_evaluations"] == many.stats["residual_evaluations"]
    np.testing.assert_allclose(few.pore_saturation[-1], many.pore_saturation[-1],
                               rtol=0, atol=1e-12)
    assert few.absorbed_volume[-1] == pytest.approx(many.absorbed_volume[-1], rel=1e-12)
