"""The backward-Euler baseline: order, conservation, events, failures — on the same residual."""

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.integrators import BackwardEuler, IntegrationError

PLAIN = mp.Sheet(P.MONDI_CF)
COATED = mp.Sheet(P.MONDI_CF, P.COATING, "both")
MESH = mp.Mesh(24)


class Decay:
    """y' = −y as a 1-unknown DAE with its Jacobian (no Newton coordinates)."""

    algebraic = np.array([], dtype=int)
    lband = uband = 0

    def residual(self, t, y, yp, res):
        res[0] = yp[0] + y[0]

    def jacobian_entries(self, t, y, yp, cj):
        return np.array([0]), np.array([0]), np.array([1.0 + cj])


def test_first_order_on_a_linear_ode():
    """Backward Euler's global error is O(Δt): halving Δt halves it."""
    errors = []
    for dt in (0.02, 0.01, 0.005):
        seg = BackwardEuler(dt=dt).run(Decay(), 0.0, [1.0], [-1.0], np.array([0.0, 1.0]))
        assert seg.t[-1] == 1.0
        errors.append(abs(seg.y[-1, 0] - np.exp(-1.0)))
    order = np.polyfit(np.log([0.02, 0.01, 0.005]), np.log(errors), 1)[0]
    assert 0.95 < order < 1.05


def test_geometric_grid_reaches_the_end_exactly():
    seg = BackwardEuler(dt=1e-3, growth=1.5, dt_max=0.2).run(
        Decay(), 0.0, [1.0], [-1.0], np.array([0.0, 0.3, 3.0]))
    np.testing.assert_array_equal(seg.t, [0.0, 0.3, 3.0])
    assert seg.t_end == 3.0
    assert seg.stats.steps < 40


@pytest.fixture(scope="module")
def reference():
    return mp.simulate(mp.Immersion(PLAIN, P.DW), 0.5, mesh=MESH,
                       solver=mp.IDA(rtol=1e-9, atol=1e-11))


def test_immersion_converges_to_ida_at_first_order(reference):
    errors = []
    for dt in (4e-3, 2e-3, 1e-3):
        sol = mp.simulate(mp.Immersion(PLAIN, P.DW), 0.5, mesh=MESH, t_eval=reference.t,
                          solver=BackwardEuler(dt=dt))
        errors.append(np.abs(sol.mean_fiber_saturation()
                             - reference.mean_fiber_saturation()).max())
    order = np.polyfit(np.log([4e-3, 2e-3, 1e-3]), np.log(errors), 1)[0]
    assert 0.8 < order < 1.3, (errors, order)


@pytest.mark.parametrize("scene", [mp.Immersion(PLAIN, P.DW), mp.Immersion(COATED, P.DW),
                                   mp.CurlTest(PLAIN, P.ML4)], ids=["plain", "coated", "curl"])
def test_backward_euler_conserves_liquid_in_every_scene(scene):
    sol = mp.simulate(scene, 0.3, mesh=MESH, solver=BackwardEuler(dt=2e-3))
    assert sol.success
    assert np.abs(sol.mass_balance_error).max() <= 1e-6 * sol.absorbed_volume[-1]
    assert np.all(np.diff(sol.absorbed_volume) >= -1e-12 * sol.absorbed_volume[-1])
    # S_p may exceed 1 by the saturated zone's pseudo-compressible excess ε/k₁ (< 1.3e-3)
    assert sol.pore_saturation.min() >= -1e-9 and sol.pore_saturation.max() <= 1 + 1.3e-3
    fs = sol.fiber_saturation
    assert np.nanmin(fs) >= 0.0 and np.nanmax(fs) <= 1.0


def test_dose_event_is_located_inside_the_step():
    """The switch lies between steps of the fixed grid and is found there: the absorbed
    volume equals the dose afterwards, and the time approaches IDA's as Δt → 0."""
    ida = mp.simulate(mp.CurlTest(PLAIN, P.ML4), 0.1, mesh=MESH,
                      solver=mp.IDA(rtol=1e-8, atol=1e-10)).events["dose_absorbed"]
    gaps = []
    for dt in (2e-3, 1e-3):
        sol = mp.simulate(mp.CurlTest(PLAIN, P.ML4), 0.1, mesh=MESH, solver=BackwardEuler(dt=dt))
        t_ev = sol.events["dose_absorbed"]
        assert t_ev / dt != pytest.approx(round(t_ev / dt), abs=1e-6)   # not on the grid
        assert sol.absorbed_volume[-1] == pytest.approx(8.7e-6, rel=1e-9)
        gaps.append(abs(t_ev - ida))
    assert gaps[1] < 0.7 * gaps[0]


def test_newton_failure_raises_with_the_partial_solution():
    """Δt = 1 s from a dry sheet is beyond Newton (the front crosses the sheet in one
    step): a clear error naming the time, and the partial solution."""
    with pytest.raises(mp.SolverError, match="backward Euler failed at t = 0") as info:
        mp.simulate(mp.Immersion(PLAIN, P.DW), 2.0, mesh=MESH,
                    solver=BackwardEuler(dt=1.0, max_newton=5))
    assert info.value.solution is not None and info.value.t == 0.0


def test_wall_time_guard():
    with pytest.raises(IntegrationError, match="max_wall_time"):
        BackwardEuler(dt=1e-7, max_wall_time=0.2).run(Decay(), 0.0, [1.0], [-1.0],
                                                      np.array([0.0, 10.0]))


@pytest.mark.parametrize("bad", [dict(dt=0.0), dict(dt=float("inf")), dict(growth=0.5),
                                 dict(dt=1e-3, dt_max=1e-4), dict(newton_tol=0.0),
                                 dict(max_newton=0)])
def test_invalid_settings_are_refused(bad):
    with pytest.raises(ValueError):
        BackwardEuler(**bad)
