"""Stability at the extremes: one parameter at a time pushed to the edge of its range
(and beyond), plus random valid parameter sets.

Every case either completes with the invariants of a sound solution, recomputed from
its raw fields (liquid conserved to 1e-8 of the absorbed volume, saturations in
[0, 1] to round-off, cumulative uptake non-decreasing, everything finite) or fails
with a clear exception (``ValueError`` naming the parameter, ``mp.SolverError`` saying
what failed) -- never a hang, a NaN or a silently wrong answer. The cases, the harness
and the checks are in ``tests/extreme_cases.py`` (``benchmarks/stress_matrix.py``
tabulates them in ``docs/stress_tests.md``).

Each case runs in a forked child process under a hard wall-clock limit (on top of the
solver's own ``max_wall_time`` of at most 30 s), so that even a hang inside compiled
code fails the test instead of the test run.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from extreme_cases import (
    CAPACITY,
    COATING,
    MATRIX,
    MAX_WALL,
    PAPER,
    RANDOM_SEED,
    RANDOM_SETTINGS,
    UPTAKE_DROP,
    Case,
    _p,
    random_cases,
    random_verdict,
    run_case,
    uptake_allowance,
    verdict,
)
from hypothesis import example, given, seed, settings

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.integrate import default_output_times

SLOW = pytest.mark.slow


@pytest.mark.parametrize("name", [pytest.param(k, marks=(SLOW,) if v[2] else ())
                                  for k, v in MATRIX.items()])
def test_extreme_case(name):
    case, expect, _ = MATRIX[name]
    out = run_case(case)
    assert verdict(out, expect) == "as expected", out.get("traceback", out)


def test_dose_beyond_capacity_saturates_the_sheet():
    """The excess of a dose stays on the surface: the sheet ends full, no event."""
    out = run_case(Case("curl", dose=3 * CAPACITY, nodes=40, t_end=4.0))
    assert out["outcome"] == "ok" and "dose_absorbed" not in out["events"]
    assert out["absorbed"] == pytest.approx(CAPACITY, rel=2e-3)


def test_narrow_pore_size_distribution_does_not_inflate_the_uptake():
    """The pseudo-compressible excess is 0.1 % of the pore volume whatever r_max/r_min
    (it was 10 % at r_max/r_min = 1.01, and the sheet took up 8.6 % more liquid)."""
    base = run_case(Case(t_end=1.0))
    narrow = run_case(Case(paper=_p(r_min=2.05e-6 / 1.01), t_end=1.0))
    assert narrow["absorbed"] == pytest.approx(base["absorbed"], rel=1e-3)
    assert narrow["sp_max"] <= 1 + 1e-3 + 1e-4


@pytest.mark.parametrize("theta", [90.0, 90.0 + 1e-9, 120.0, 180.0, -1e-9, math.nan])
def test_contact_angle_90_or_more_is_refused(theta):
    with pytest.raises(ValueError, match="contact_angle_deg"):
        dataclasses.replace(PAPER, contact_angle_deg=theta)
    with pytest.raises(ValueError, match="contact_angle_deg"):
        dataclasses.replace(COATING, contact_angle_deg=theta)


@pytest.mark.parametrize("field,value", [
    ("r_min", 0.0), ("r_max", 1e-10), ("porosity", 0.0), ("porosity", 1.0),
    ("thickness", 0.0), ("fiber_diffusivity", -1e-12), ("fiber_capacity", 1.5)])
def test_invalid_medium_is_refused(field, value):
    with pytest.raises(ValueError, match=field if field != "r_max" else "r_m"):
        dataclasses.replace(PAPER, **{field: value})


@pytest.mark.parametrize("field,value", [("viscosity", 0.0), ("surface_tension", 0.0),
                                         ("viscosity", math.inf)])
def test_invalid_liquid_is_refused(field, value):
    with pytest.raises(ValueError, match=field):
        dataclasses.replace(P.DW, **{field: value})


@pytest.mark.parametrize("t_end", [3.2, 4.9, 5.0, 42.0])
def test_default_output_grid_ends_at_t_end(t_end):
    """The default output grid ends at t_end exactly. For ~30 % of t_end values
    (3.2, 4.9, 5.0, …) 10**log10(t_end) is t_end + 1 ulp, which IDA.run dropped: the
    solution silently ended one output early (at 4.456 s for t_end = 5 s). Fixed."""
    assert default_output_times(t_end)[-1] == t_end


def test_solution_reaches_t_end_with_default_outputs():
    sol = mp.simulate(mp.Immersion(mp.Sheet(PAPER), P.DW), 5.0, mesh=mp.Mesh(10))
    assert sol.t[-1] == 5.0


def test_underflow_ahead_of_a_dry_front_is_not_an_error():
    """The suite raises on every floating-point exception; gradual underflow of the
    contents ahead of a dry front (here a top-coated sheet on backward Euler, 23 nodes:
    a random case) is exact to the subnormal range, so ``simulate`` lets it through."""
    case = Case(scene="top-coated",
                paper=(("contact_angle_deg", 46.956809042871804),
                       ("r_min", 1.7219796812807885e-07), ("r_max", 1.7391994780935965e-07),
                       ("porosity", 0.22829488692900446),
                       ("fiber_diffusivity", 3.818001597753169e-10),
                       ("thickness", 0.001045687228661614)),
                coating=(("thickness", 1.727299205467905e-05), ("r_min", 1.8690218641033037e-09),
                         ("r_max", 1.642330907525974e-06), ("contact_angle_deg", 65.0),
                         ("porosity", 0.7986844625761974)),
                liquid=(("viscosity", 0.00034808716815083594), ("surface_tension", 0.08)),
                dose=8.7e-06, nodes=23, grading=0.8, rtol=1e-4, atol=1e-6, t_end=1.0,
                wall=20.0, euler=(("dt", 0.013157894736842105),))
    assert np.geterr()["under"] == "raise"
    out = run_case(case)
    assert random_verdict(case, out) == "as expected", out
    assert out["outcome"] == "ok" and out["reached"] == 1.0


def test_a_hang_is_caught_by_the_hard_limit():
    """The harness itself: a case that does not answer in time is reported as a hang."""
    # 2000 nodes to 10 s take ~5 s of CPU: far beyond the 0.5 s limit
    out = run_case(Case(nodes=2000, t_end=10.0, wall=MAX_WALL), hard_limit=0.5)
    assert out["outcome"] == "hang" and out["elapsed"] < 5.0


def test_weights_cover_the_whole_sheet():
    """The positions' control-volume widths add up to the sheet, also when the scene is
    solved on a mirrored half: the mid-plane node's volume spans both halves (it counted
    once, and the liquid recomputed from the fields missed 0.28 % of a full sheet)."""
    for sheet in (mp.Sheet(PAPER), mp.Sheet(PAPER, COATING, "both"),
                  mp.Sheet(PAPER, COATING, "top")):
        sol = mp.simulate(mp.Immersion(sheet, P.DW), 2.0, mesh=mp.Mesh(20))
        assert sol.weights.sum() == pytest.approx(sheet.thickness, rel=1e-12)
        media = dict(sheet.layers)
        phi = np.array([media[r].porosity for r in sol.layer])
        phi_f = np.array([media[r].fiber_volume_fraction for r in sol.layer])
        fibers = np.where(np.isfinite(sol.fiber_saturation), sol.fiber_saturation, 0.0)
        liquid = (sol.pore_saturation * phi + fibers * phi_f) @ sol.weights
        np.testing.assert_allclose(liquid, sol.liquid_volume, rtol=1e-12, atol=1e-20)


# --- random valid parameter sets -----------------------------------------------------------
# (tests/extreme_cases.py draws them: every field of the matrix over its whole range, 181
# of the 500 on backward Euler; benchmarks/stress_matrix.py runs the same 500)

@settings(max_examples=25, **RANDOM_SETTINGS)
@seed(RANDOM_SEED)
@given(random_cases())
def test_random_valid_parameters(case):
    out = run_case(case)
    assert random_verdict(case, out) == "as expected", out


# a random set that a run found beyond the seeded sequence: once the 1 µm sheet is full,
# IDA at atol 1e-4 leaves its fibers overfull by 1.2e-5, which flows back out through
# the held faces (the absorbed volume falls by 1.3e-6 of its final value between two
# outputs: within uptake_allowance, beyond the UPTAKE_DROP of tight tolerances)
LOOSE_FULL_SHEET = Case(
    scene="immersion",
    paper=(("contact_angle_deg", 0.0), ("r_min", 1e-05), ("r_max", 5e-05), ("porosity", 0.25),
           ("fiber_diffusivity", 1e-08), ("thickness", 1e-06)),
    liquid=(("viscosity", 0.1), ("surface_tension", 0.021484375)),
    dose=8.7e-06, nodes=12, grading=0.8, rtol=0.01, atol=0.0001, t_end=1.0, wall=20.0)


@SLOW
def test_uptake_decrease_is_the_fibers_overshoot_within_atol():
    """The absorbed volume of a full sheet falls only by what IDA's error test lets the
    fibers overshoot full: with the loosest tolerances by less than 0.1 atol of the final
    uptake, with atol 1e-6 (the same rtol 1e-2) by no more than the tight-tolerance
    ``UPTAKE_DROP``, and with backward Euler (which cannot overshoot a stable state)
    by round-off."""
    loose = run_case(LOOSE_FULL_SHEET)
    assert loose["outcome"] == "ok"
    assert 0 < loose["uptake_drop"] <= uptake_allowance(LOOSE_FULL_SHEET) == 1e-5
    tight_atol = run_case(dataclasses.replace(LOOSE_FULL_SHEET, atol=1e-6))
    assert tight_atol["uptake_drop"] <= UPTAKE_DROP
    euler = dataclasses.replace(LOOSE_FULL_SHEET, euler=(("dt", 0.01),))
    assert uptake_allowance(euler) == UPTAKE_DROP
    assert run_case(euler)["uptake_drop"] <= 1e-12
    # the sheet is full either way: the decrease is not liquid missing at the end
    assert loose["absorbed"] == pytest.approx(tight_atol["absorbed"], rel=1e-9)


@SLOW
@settings(max_examples=500, **RANDOM_SETTINGS)
@seed(RANDOM_SEED)
@given(random_cases())
@example(LOOSE_FULL_SHEET)
def test_random_valid_parameters_many(case):
    out = run_case(case)
    assert random_verdict(case, out) == "as expected", out
