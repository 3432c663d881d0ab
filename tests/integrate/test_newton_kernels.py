"""Backward Euler's compiled Newton pieces against straightforward references: the
banded solve against scipy's LAPACK, the safeguarded Newton step and the damped
update against the numpy code they replaced, to_state's contents against
``fiber_state``, and whole runs with the reference pieces swapped in."""

import numpy as np
import pytest
from scipy import linalg

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.integrate import backward_euler as be
from mol_paper.integrate.newton_kernels import (
    banded_solve,
    damped_update,
    safeguarded_newton_step,
)
from mol_paper.laws.fibers import fiber_state
from mol_paper.transport import newton as coordinates_module
from mol_paper.transport.dae import Discretisation, TransportOptions
from mol_paper.transport.mesh import Mesh
from mol_paper.transport.stack import LayerStack

EPS = np.finfo(float).eps


def _banded(rng, n, kl, ku, pivoting):
    """A random n×n matrix of bands (kl, ku) and its entries; ``pivoting``: a weak
    diagonal (partial pivoting swaps rows), else a dominant one."""
    a = np.zeros((n, n))
    for d in range(-kl, ku + 1):
        i = np.arange(max(0, -d), min(n, n - d))
        a[i, i + d] = rng.uniform(-1.0, 1.0, len(i))
    i = np.arange(n)
    a[i, i] = 0.01 * a[i, i] if pivoting else a[i, i] + np.sign(a[i, i]) * (kl + ku + 1)
    rows, cols = np.nonzero(a)
    return a, rows, cols, a[rows, cols]


def _solve(rows, cols, vals, b, kl, ku, solver=banded_solve):
    n = len(b)
    x = np.empty(n)
    info = solver(rows, cols, vals, b, kl, ku, np.zeros((n, 2 * kl + ku + 1)),
                  np.zeros(n, np.int64), x)
    return x, info


@pytest.mark.parametrize("kl, ku", [(0, 0), (0, 3), (2, 0), (1, 1), (1, 2), (2, 4), (4, 3)])
def test_banded_solve_matches_lapack(kl, ku):
    """The compiled gbsv against scipy's ``solve_banded`` (LAPACK) on random banded
    systems, with and without row interchanges: the same solution to round-off (the
    error bound of a backward-stable solve, ε · cond(A) · ‖x‖)."""
    rng = np.random.default_rng(kl * 10 + ku)
    for trial in range(40):
        n = int(rng.integers(1, 300))
        # a weak diagonal of a triangular band makes it ill-conditioned, not pivoted
        a, rows, cols, vals = _banded(rng, n, kl, ku, pivoting=trial % 2 == 1 and kl * ku > 0)
        b = rng.standard_normal(n)
        ab = np.zeros((kl + ku + 1, n))
        ab[ku + rows - cols, cols] = vals
        ref = linalg.solve_banded((kl, ku), ab, b)
        x, info = _solve(rows, cols, vals, b, kl, ku)
        assert info == 0
        bound = 1e3 * EPS * np.linalg.cond(a) * np.abs(ref).max()
        np.testing.assert_allclose(x, ref, rtol=0, atol=bound)
        np.testing.assert_allclose(a @ x, b, rtol=0, atol=1e3 * EPS * np.abs(a).sum(1).max()
                                   * np.abs(x).max())


def test_banded_solve_python_source_agrees():
    """``MOL_PAPER_JIT=0`` runs the same source: the uncompiled function gives the
    compiled one's solution to round-off (its multiply-adds round twice before
    Python 3.13)."""
    rng = np.random.default_rng(7)
    a, rows, cols, vals = _banded(rng, 60, 2, 4, pivoting=True)
    b = rng.standard_normal(60)
    x, _ = _solve(rows, cols, vals, b, 2, 4)
    x_py, info = _solve(rows, cols, vals, b, 2, 4, banded_solve.py_func)
    assert info == 0
    np.testing.assert_allclose(x_py, x, rtol=0,
                               atol=1e3 * EPS * np.linalg.cond(a) * np.abs(x).max())


def test_banded_solve_reports_a_zero_pivot_an_entry_outside_the_bands_and_nan():
    rows, cols = np.array([0, 1, 1, 2]), np.array([0, 0, 1, 2])
    b = np.ones(3)
    assert _solve(rows, cols, np.array([1.0, 2.0, 3.0, 1.0]), b, 1, 0)[1] == 0
    assert _solve(rows, cols, np.array([0.0, 0.0, 1.0, 1.0]), b, 1, 0)[1] == 1   # column 1
    assert _solve(rows, cols, np.array([1.0, 2.0, 1.0, 1.0]), b, 0, 0)[1] == -1  # kl = 0
    assert _solve(rows, cols, np.array([1.0, np.nan, 1.0, 1.0]), b, 1, 0)[1] == -2


def _numpy_safeguarded_newton(g, x, target, lo, hi):
    """The numpy iteration that :func:`safeguarded_newton_step` replaced."""
    for _ in range(100):
        f, df = g(x)
        f = f - target
        done = (np.abs(f) <= 1e-14 * np.abs(target)) | (np.abs(f) <= 1e-15 * np.abs(df))
        if done.all():
            break
        hi = np.where(f < 0.0, x, hi)
        lo = np.where(f > 0.0, x, lo)
        with np.errstate(divide="ignore", invalid="ignore"):
            xn = x - f / df
        xn = np.where((xn > lo) & (xn < hi), xn, 0.5 * (lo + hi))
        x = np.where(done, x, xn)
    return x


def test_safeguarded_newton_step_is_the_numpy_iteration():
    """Solving a strictly decreasing g(x) = target entry by entry (with a flat stretch,
    g' = 0, where the bracket's midpoint must take over): the compiled step gives the
    numpy iteration's iterates bit for bit, and roots to round-off."""
    def g(x):
        flat = np.abs(x - 0.5) < 0.05
        return (np.where(flat, 0.0, -(x - 0.5) ** 3) - x,
                np.where(flat, -1.0, -3.0 * (x - 0.5) ** 2 - 1.0))

    rng = np.random.default_rng(3)
    target = g(rng.uniform(-0.9, 1.9, 500))[0]
    target[:5] = g(np.array([-1.0, 0.5, 2.0, 0.0, 1.0]))[0]   # on the bracket, exact
    ref = _numpy_safeguarded_newton(g, np.full(500, 0.3), target, np.full(500, -1.0),
                                    np.full(500, 2.0))
    x, lo, hi = np.full(500, 0.3), np.full(500, -1.0), np.full(500, 2.0)
    for _ in range(100):
        if safeguarded_newton_step(x, *g(x), target, lo, hi):
            break
    np.testing.assert_array_equal(x, ref)
    np.testing.assert_allclose(g(x)[0], target, rtol=1e-14, atol=1e-15)


def test_damped_update_clips_as_numpy():
    """x − λ dx and its clip, against numpy's (NaN, ±0 and ±inf included, bit for bit,
    signs of zero too), and whether the clip changed an entry."""
    rng = np.random.default_rng(5)
    special = np.array([-np.inf, -1.0, -0.0, 0.0, 1e-300, 0.5, 1.0, np.inf, np.nan])
    x = rng.choice(special, 2000)
    dx = rng.choice(np.array([0.0, -0.0, 1.0, -2.0]), 2000)
    lo = rng.choice(np.array([-np.inf, -0.0, 0.0, 1.0]), 2000)
    hi = rng.choice(np.array([np.inf, 0.0, 1.0, 2.0]), 2000)
    for lam in (1.0, 0.5):
        with np.errstate(invalid="ignore"):
            ref_try = x - lam * dx
        ref_kept = np.clip(ref_try, lo, hi)
        x_try, x_kept = np.empty(2000), np.empty(2000)
        changed = damped_update(x, dx, lam, lo, hi, x_try, x_kept)
        for got, ref in ((x_try, ref_try), (x_kept, ref_kept)):
            np.testing.assert_array_equal(got, ref)
            np.testing.assert_array_equal(np.signbit(got), np.signbit(ref))
        assert changed == (not (ref_kept == ref_try).all())
    inside = np.array([0.2, 0.4])
    assert not damped_update(inside, np.zeros(2), 1.0, np.zeros(2), np.ones(2),
                             np.empty(2), np.empty(2))


def test_to_state_contents_are_those_of_fiber_state():
    """to_state's compiled contents: the pore liquid plus each fiber's liquid
    (``fiber_state``) over the capacity, as the numpy formula gives them, bit for bit."""
    scene = mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW)
    disc = Discretisation(LayerStack.of(scene), Mesh(30), P.DW.viscosity,
                          TransportOptions(), wettable_faces=("bottom",))
    lay, wet = disc.layout, ("bottom",)
    rng = np.random.default_rng(11)
    x = rng.uniform(0.0, 1.0, lay.n_unknowns)
    y = disc.newton.to_state(x, wet)
    pore = disc.fields.pore_liquid(x[lay.content])[0]
    pore[lay.fiber_node] += lay.fiber_content_coef * fiber_state(
        x[lay.fiber], disc.options.fiber_floor)[0]
    ref = x.copy()
    ref[lay.content] = pore / lay.capacity
    ref[lay.content[lay.face_node["bottom"]]] = x[lay.content[lay.face_node["bottom"]]]
    np.testing.assert_array_equal(y, ref)


def _reference_solve(self, rows, cols, vals, rhs):
    """The Newton update by scipy's ``solve_banded`` (the code before the compiled
    solve), None where it is not finite."""
    ab = np.zeros((self.lband + self.uband + 1, len(rhs)))
    ab[self.uband + rows - cols, cols] = vals
    dx = linalg.solve_banded((self.lband, self.uband), ab, rhs, check_finite=False)
    return dx if np.isfinite(dx).all() else None


def _reference_damped_update(x, dx, lam, lo, hi, x_try, x_kept):
    x_try[:] = x - lam * dx
    x_kept[:] = np.clip(x_try, lo, hi)
    return not (x_kept == x_try).all()


def _reference_newton_step(x, f, df, target, lo, hi):
    r = f - target
    done = (np.abs(r) <= 1e-14 * np.abs(target)) | (np.abs(r) <= 1e-15 * np.abs(df))
    if done.all():
        return True
    hi[:] = np.where(r < 0.0, x, hi)
    lo[:] = np.where(r > 0.0, x, lo)
    xn = x - r / df
    x[:] = np.where(done, x, np.where((xn > lo) & (xn < hi), xn, 0.5 * (lo + hi)))
    return False


COUNTS = ("steps", "newton_iterations", "newton_iterations_max", "residual_evaluations",
          "jacobian_evaluations", "line_search_backtracks", "continuations",
          "newton_stagnations", "balance_corrections")


def _run():
    sol = mp.simulate(mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW), 0.05, mesh=mp.Mesh(60),
                      solver=mp.BackwardEuler(dt=0.01), t_eval=[0.0, 0.05])
    return {k: sol.stats[k] for k in COUNTS}, sol


def test_backward_euler_with_the_reference_pieces_takes_the_same_iterations(monkeypatch):
    """Plain immersion, 60 nodes, 5 steps of 0.01 s (a continuation, two stagnated
    steps): with scipy's banded solve and the numpy update, clip and inversion swapped
    in, Newton takes the same iterations, residuals and halvings, and ends at the same
    state to round-off (on the OpenBLAS that scipy ships, bit for bit). The counts are
    those measured before the compiled pieces (f6c8d28), except that since the residual
    no longer depends on earlier calls the second stagnated step ends with its balance
    residual below an ulp of the liquid's sum (no correction: 105 residuals, not 106)."""
    fast, sol = _run()
    assert fast == dict(steps=5, newton_iterations=46, newton_iterations_max=22,
                        residual_evaluations=105, jacobian_evaluations=46,
                        line_search_backtracks=41, continuations=1, newton_stagnations=2,
                        balance_corrections=0)
    monkeypatch.setattr(be._Newton, "_solve", _reference_solve)
    monkeypatch.setattr(be, "damped_update", _reference_damped_update)
    monkeypatch.setattr(coordinates_module, "safeguarded_newton_step", _reference_newton_step)
    slow, ref = _run()
    assert slow == fast
    for field in ("pore_saturation", "fiber_saturation", "capillary_pressure"):
        np.testing.assert_allclose(getattr(sol, field), getattr(ref, field), rtol=1e-10,
                                   atol=1e-12)
    assert sol.absorbed_volume[-1] == pytest.approx(ref.absorbed_volume[-1], rel=1e-12)
