"""The backward-Euler baseline: order, conservation, events, failures — on the same residual."""

from dataclasses import replace

import numpy as np
import pytest
from tolerances import MASS_BALANCE

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.integrate import BackwardEuler, DAESystem, IntegrationError

PLAIN = mp.Sheet(P.MONDI_CF)
COATED = mp.Sheet(P.MONDI_CF, P.COATING, "both")
MESH = mp.Mesh(24)


class Decay(DAESystem):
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
    assert np.abs(sol.mass_balance_error).max() <= MASS_BALANCE * sol.absorbed_volume[-1]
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
    """Δt = 1 s from a dry sheet needs the continuation (the front crosses the sheet in
    one step), more than max_newton = 5 iterations: a clear error naming the time, and
    the partial solution."""
    with pytest.raises(mp.SolverError, match="backward Euler failed at t = 0") as info:
        mp.simulate(mp.Immersion(PLAIN, P.DW), 2.0, mesh=MESH,
                    solver=BackwardEuler(dt=1.0, max_newton=5))
    assert info.value.solution is not None and info.value.t == 0.0


def test_a_failure_after_the_first_phase_says_when_its_phase_began():
    """A run counts its steps from its own start (a phase after a dose began or was
    absorbed): the message names that time, so "after 0 steps" is not read as the
    simulation's first step; a run from t = 0 says nothing more."""
    with pytest.raises(IntegrationError) as later:
        BackwardEuler(dt=0.1, max_newton=1).run(Decay(), 5.8683, [1.0], [-1.0],
                                                np.array([5.8683, 10.0]))
    assert ("failed at t = 5.8683 s (step 0.1 s, after 0 steps since this phase began "
            "at t = 5.8683 s): Newton did not converge in 1 iteration") in str(later.value)
    with pytest.raises(IntegrationError) as first:
        BackwardEuler(dt=0.1, max_newton=1).run(Decay(), 0.0, [1.0], [-1.0],
                                                np.array([0.0, 1.0]))
    assert "(step 0.1 s, after 0 steps): Newton" in str(first.value)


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


@pytest.mark.parametrize("dt", [1e-3, 1e-2, 1.0, 10.0])
def test_large_steps_from_the_dry_start_converge(dt):
    """The front crosses many dry cells in the first step, where Newton's linearisation
    moves it one cell per iteration: the permeability-floor continuation builds the start,
    and the step is solved to the Newton tolerance on the model itself (δ = 0)."""
    sol = mp.simulate(mp.Immersion(PLAIN, P.DW), 3 * dt, mesh=mp.Mesh(100),
                      t_eval=[0.0, 3 * dt], solver=BackwardEuler(dt=dt))
    st = sol.stats
    assert sol.success and st["steps"] == 3
    assert st["newton_iterations_max"] <= 30
    assert st["continuations"] >= 1      # the first step needed the continuation
    assert np.abs(sol.mass_balance_error).max() <= 2e-12 * sol.absorbed_volume[-1]


def _bc_sheet():
    from dataclasses import replace
    return mp.Sheet(replace(P.MONDI_CF, retention=mp.BrooksCorey(bubbling_radius=1.0e-6,
                                                                 lambda_=1.32)))


@pytest.mark.parametrize("nodes,dt", [(200, 1e-3), pytest.param(800, 1e-4,
                                                                marks=pytest.mark.slow)])
def test_brooks_corey_front_past_the_cut_off_converges(nodes, dt):
    """Brooks–Corey front from the dry start: in pressure coordinates the nodes ahead of
    the front sit at the law's dry cut-off, where the content hardly depends on p_c; the
    final Newton's full update there overshot the cut-off, no damping of it lowered the
    residual, and ascent steps were taken until 50 iterations had passed (failed at
    t = 0 / 3e-4 s). Newton now changes to u there and converges on the step itself."""
    sol = mp.simulate(mp.Immersion(_bc_sheet(), P.DW), 5 * dt, mesh=mp.Mesh(nodes),
                      t_eval=[0.0, 5 * dt], solver=BackwardEuler(dt=dt))
    assert sol.success and sol.stats["steps"] == 5
    assert sol.stats["newton_residual_max"] <= 1e-4
    assert np.abs(sol.mass_balance_error).max() <= 1e-9 * sol.absorbed_volume[-1]


def test_brooks_corey_dry_start_hands_linear_convergence_to_u_early():
    """Brooks–Corey, Mesh(800), Δt = 1e-2 s, the first step from the dry start: after the
    continuation the final Newton in pressure coordinates converges only linearly
    (‖F‖ about halved per full update) where the largest update sits at nodes near the
    law's dry cut-off; it handed over to u only below ‖F‖ = 1e-2 (32 iterations in the
    step), now below 0.1 (29); the step is solved on the model itself as before."""
    sol = mp.simulate(mp.Immersion(_bc_sheet(), P.DW), 5e-2, mesh=mp.Mesh(800),
                      t_eval=[0.0, 5e-2], solver=BackwardEuler(dt=1e-2))
    assert sol.success and sol.stats["steps"] == 5
    assert sol.stats["newton_iterations_max"] <= 30, sol.stats
    assert np.abs(sol.mass_balance_error).max() <= 1e-11 * sol.absorbed_volume[-1]


def _vg_sheet():
    from dataclasses import replace
    return mp.Sheet(replace(P.MONDI_CF, retention=mp.VanGenuchten(alpha_radius=4.29e-6,
                                                                  n=2.145)))


@pytest.mark.parametrize("sheet,nodes,solver", [
    (_bc_sheet, 800, BackwardEuler(dt=1e-3)),
    (_vg_sheet, 100, BackwardEuler(dt=1e-6, growth=1.2, dt_max=10.0))],
    ids=["brooks-corey-800-uniform", "van-genuchten-100-geometric"])
def test_similarity_predictor_keeps_every_step_within_30_iterations(sheet, nodes, solver):
    """Immersion fronts advance as (distance from the face)/√t. From the last state
    Newton carried the front one cell per iteration (or the continuation smeared it
    over the sheet and the final Newton dried it back one cell per iteration): 46
    (Brooks–Corey, Mesh(800), Δt = 1e-3 s) and 41 (van Genuchten, Mesh(100), growth 1.2)
    iterations in the worst step. Started from the last state stretched by
    √(t_{n+1}/t_n), every step after the first takes at most 30, and the step is still
    solved to the Newton tolerance (liquid conserved as before)."""
    t_end = 5e-3 if solver.growth == 1.0 else 10.0
    sol = mp.simulate(mp.Immersion(sheet(), P.DW), t_end, mesh=mp.Mesh(nodes),
                      t_eval=[0.0, t_end], solver=solver)
    st = sol.stats
    assert sol.success
    assert st["newton_iterations_max"] <= 30, st
    assert st["predictions"] >= 4     # the steps after the dry start, while a front moves
    assert np.abs(sol.mass_balance_error).max() <= 1e-9 * sol.absorbed_volume[-1]



_MONDI_NF_CURL = mp.CurlTest(mp.Sheet(P.MONDI_NF), P.ML4)


@pytest.mark.parametrize("nodes,dt,most", [(200, 10.0, 26),
                                           pytest.param(800, 1.0, 30, marks=pytest.mark.slow)])
def test_stalled_final_newton_stops_at_the_round_off_floor(nodes, dt, most):
    """MondiNF curl test at large steps: the final Newton in pressure coordinates reaches
    the scaled residual's round-off floor (the saturated zone's p_c columns are ~1/ε
    stiffer than the contents) and then creeps, the full update being round-off
    amplified by the Newton matrix. It now stops after two iterations without a 10 %
    decrease there (balance kept) instead of creeping on: at most 24 / 30 iterations in
    a step (33 / 32 before); the liquid balance is kept as before. These counts were
    measured at kink_smoothing 0.1, pinned here; at the default 0.03 the 200-node case
    takes at most 31 (mean 15.9 against 15.4 per Newton solve)."""
    sol = mp.simulate(_MONDI_NF_CURL, 5 * dt, mesh=mp.Mesh(nodes), t_eval=[0.0, 5 * dt],
                      solver=BackwardEuler(dt=dt),
                      options=mp.TransportOptions(kink_smoothing=0.1))
    assert sol.success and sol.stats["steps"] >= 5
    assert sol.stats["newton_iterations_max"] <= most, sol.stats
    assert np.abs(sol.mass_balance_error).max() <= 1e-11 * sol.absorbed_volume[-1]



@pytest.mark.parametrize("sheet,before", [
    (PLAIN, 62), pytest.param(mp.Sheet(P.MONDI_NF), 42, marks=pytest.mark.slow)],
    ids=["plain", "mondi-nf"])
def test_redistribution_after_a_dose_has_a_third_permeability_floor(sheet, before):
    """Curl test, Mesh(800), Δt = 10 s: the first step after the dose is absorbed has no
    face held (no similarity predictor). The δ = 1e-3 floor stage left liquid on every
    node and the front ~40 cells short, which the exact Newton carried one cell per
    iteration (62 / 42 iterations in that step). A third floor, δ = 1e-6, used only when
    no face is held, places the front within a few cells: at most 30 iterations in any
    step, the step still solved on the model itself (δ = 0), liquid conserved."""
    sol = mp.simulate(mp.CurlTest(sheet, P.ML4), 50.0, mesh=mp.Mesh(800),
                      t_eval=[0.0, 50.0], solver=BackwardEuler(dt=10.0))
    assert sol.success and sol.stats["steps"] >= 5
    assert sol.stats["newton_iterations_max"] <= 30 < before, sol.stats
    assert np.abs(sol.mass_balance_error).max() <= 1e-11 * sol.absorbed_volume[-1]


_VG_PAPER = replace(P.MONDI_CF, retention=mp.VanGenuchten(alpha_radius=4.29e-6, n=2.145))
_BC_COATING = replace(P.COATING, retention=mp.BrooksCorey(bubbling_radius=9.6e-8,
                                                          lambda_=1.32))


@pytest.mark.parametrize("dt, t_end", [(10.0, 16.0), (1.0, 13.0)])
def test_a_saturated_coating_drained_after_the_dose_is_solved_from_the_last_state(dt, t_end):
    """Curl test of van Genuchten paper under a Brooks–Corey coating, Mesh(200): after
    the dose is absorbed (no face held) the coating stays saturated (its air entry is
    ~1e6 Pa) while the paper drains it, so its pressures must rise together by ~1e5 Pa
    in a step. The floors wetted all 200 nodes (93–95 are wet) and the final Newton
    from there stalled at the interface node (‖F‖ ≈ 3.7 at Δt = 10 s, 0.25 at 1 s):
    Newton failed at 100 iterations (Δt = 10 s in the step after the switch, 1 s at
    t = 11.5 s). The final Newton again from the last state solves them: the run
    finishes, liquid conserved, the coating saturated with a uniform pressure."""
    sol = mp.simulate(mp.CurlTest(mp.Sheet(_VG_PAPER, _BC_COATING, "top"), P.ML4), t_end,
                      mesh=mp.Mesh(200), t_eval=[0.0, t_end], solver=BackwardEuler(dt=dt))
    assert sol.success, sol.message
    assert np.abs(sol.mass_balance_error).max() <= MASS_BALANCE * sol.absorbed_volume[-1]
    coating = np.asarray(sol.layer) == "coating"
    s_p, p_c = np.asarray(sol.pore_saturation)[-1], np.asarray(sol.capillary_pressure)[-1]
    assert s_p[coating].min() == pytest.approx(1.0, abs=1e-12)
    p_coat = p_c[coating]
    assert 1e5 < p_coat.min() and np.ptp(p_coat) < 1e-3 * p_coat.min()


def test_redistribution_front_that_crawls_unevenly_is_handed_to_the_continuation():
    """MondiNF curl test, Mesh(800), Δt = 1 s: in the steps after the dose (no face
    held) Newton in u from the last state carries the front one node in some iterations
    and none in others (wetted 700 → 701, 702, 702, 703, 704, 705), which the rule
    "exactly one node in each of 3 iterations" missed: 6 iterations before it gave up,
    31 in the step. With "at most one in each, two since the start" it hands over after
    3: at most 30 in any step (28), liquid conserved."""
    sol = mp.simulate(_MONDI_NF_CURL, 5.0, mesh=mp.Mesh(800), t_eval=[0.0, 5.0],
                      solver=BackwardEuler(dt=1.0))
    assert sol.success and sol.stats["steps"] >= 5
    assert sol.stats["newton_iterations_max"] <= 30, sol.stats
    assert np.abs(sol.mass_balance_error).max() <= 1e-11 * sol.absorbed_volume[-1]


def test_continuation_keeps_fibers_at_their_start_after_the_first_floor(monkeypatch):
    """Plain curl test, Mesh(200), Δt = 10 s, the first step after the dose is absorbed:
    the δ = 0.1 floor stage drains the dosed side through its floor and clips the fibers
    there from S_f ≈ 0.13 to 0; from S_f ≈ 0 the uptake term b/(S_f + s₀) lets Newton
    only double S_f + s₀ per iteration (12 iterations, 31 in the step). From the δ = 1e-3
    stage on the fibers are kept at least at their value at the step's start (their
    uptake is one-way): at most 30 in every step, and the same backward-Euler solution
    as without the bound (only the continuation's start changed)."""
    from mol_paper.integrate import backward_euler as be

    def run():
        return mp.simulate(mp.CurlTest(PLAIN, P.ML4), 50.0, mesh=mp.Mesh(200),
                           t_eval=[0.0, 50.0], solver=BackwardEuler(dt=10.0))

    sol = run()
    monkeypatch.setattr(be, "_MONOTONE_FROM_STAGE", len(be._FLOORS) + 1)   # no bound
    old = run()
    assert sol.success and old.success and sol.stats["steps"] == old.stats["steps"] >= 5
    assert sol.stats["newton_iterations_max"] <= 30 < old.stats["newton_iterations_max"]
    assert np.abs(sol.mass_balance_error).max() <= 1e-11 * sol.absorbed_volume[-1]
    for name in ("pore_saturation", "fiber_saturation"):
        assert np.abs(getattr(sol, name)[-1] - getattr(old, name)[-1]).max() <= 1e-8, name


_MEMBRANE_NO_AIR_ENTRY = mp.Immersion(mp.Sheet(mp.Medium.from_hydraulics(
    120e-6, 0.7, 3e-14, mp.VanGenuchten(alpha=1e-4, n=2.5, air_entry_pressure=0.0), 0.05,
    name="membrane")), P.DW)


@pytest.mark.parametrize("nodes,t_end", [(40, 2e-3),
                                           pytest.param(200, 1.5e-3, marks=pytest.mark.slow)])
def test_final_newton_without_progress_in_pressure_goes_on_in_u(nodes, t_end):
    """A van Genuchten membrane without an air entry (S = 1 at (α h_s)^n = 1e-12):
    where p_c(u) bends from ~1e11 Pa to ~0.1 Pa per unit u at u = 1, the final Newton
    in pressure coordinates found a "descent" only at λ = 2^-11 in every iteration
    (scaled residual 6.2e-8 at Mesh(40), t = 1.4e-3 s; 5.7e-6 at Mesh(200),
    t = 6e-4 s, both unchanged to four digits) and spent the rest of the 100 iterations
    there. Two such iterations (λ < 1 %, < 0.1 % decrease) now hand it to Newton in
    u, which converges: at most 21 / 27 iterations in a step, liquid conserved."""
    sol = mp.simulate(_MEMBRANE_NO_AIR_ENTRY, t_end, mesh=mp.Mesh(nodes),
                      solver=BackwardEuler(dt=1e-4),
                      options=mp.TransportOptions(kink_smoothing=0.1))
    assert sol.success and sol.stats["steps"] >= 15
    assert sol.stats["newton_iterations_max"] <= 30, sol.stats
    assert np.abs(sol.mass_balance_error).max() <= 1e-9 * sol.absorbed_volume[-1]


@pytest.mark.slow
@pytest.mark.parametrize("growth", [1.05, 1.2])
def test_coated_immersion_on_a_geometric_grid(growth):
    """The coated sheet to 10 s on a geometric grid: the saturated coating feeds the
    unsaturated paper across the interface element, where Newton in u crawled (λ = 1/64;
    it failed at t = 3.26 s / 2.09 s); the continuation in p_c solves every step."""
    sol = mp.simulate(mp.Immersion(COATED, P.DW), 10.0, mesh=mp.Mesh(100),
                      t_eval=[0.0, 1.0, 10.0],
                      solver=BackwardEuler(dt=1e-6, growth=growth, dt_max=10.0))
    assert sol.success
    assert sol.stats["newton_iterations_max"] <= 30
    assert np.abs(sol.mass_balance_error).max() <= 1e-10 * sol.absorbed_volume[-1]


@pytest.mark.slow
def test_first_order_in_dt_for_the_mean_fiber_saturation():
    """Fitted slope of the max error of the mean fiber saturation on [0.05, 2] s against
    a tight IDA reference, dt = 0.02 … 0.0025 s: 1 within ±0.15."""
    mesh = mp.Mesh(60)
    t = np.linspace(0.05, 2.0, 40)
    ref = mp.simulate(mp.Immersion(PLAIN, P.DW), 2.0, mesh=mesh, t_eval=t,
                      solver=mp.IDA(rtol=1e-9, atol=1e-11)).mean_fiber_saturation()
    dts = (0.02, 0.01, 0.005, 0.0025)
    errors = []
    for dt in dts:
        sol = mp.simulate(mp.Immersion(PLAIN, P.DW), 2.0, mesh=mesh, t_eval=t,
                          solver=BackwardEuler(dt=dt))
        errors.append(np.abs(sol.mean_fiber_saturation() - ref).max())
    slope = np.polyfit(np.log(dts), np.log(errors), 1)[0]
    assert abs(slope - 1.0) <= 0.15, (errors, slope)


_MATRIX_DTS = (1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 0.1, 1.0, 10.0)


def _matrix_cases():
    from dataclasses import replace
    vg = replace(P.MONDI_CF, retention=mp.VanGenuchten(alpha_radius=4.29e-6, n=2.145))
    bc = replace(P.MONDI_CF, retention=mp.BrooksCorey(bubbling_radius=1.0e-6, lambda_=1.32))
    duplex = mp.Scene(PLAIN, P.ML4, (mp.Dose("top", 8.7e-6), mp.Dose("bottom", 8.7e-6,
                                                                       start=1.0)))
    every = _MATRIX_DTS
    return [("plain immersion", mp.Immersion(PLAIN, P.DW), 60, every),
            ("plain immersion", mp.Immersion(PLAIN, P.DW), 800, every),
            ("coated immersion", mp.Immersion(COATED, P.DW), 60, every),
            ("coated immersion", mp.Immersion(COATED, P.DW), 200, every),
            ("plain curl", mp.CurlTest(PLAIN, P.ML4), 60, every),
            ("top-coated curl", mp.CurlTest(mp.Sheet(P.MONDI_CF, P.COATING, "top"), P.ML4), 60,
             every),
            ("MondiNF curl", mp.CurlTest(mp.Sheet(P.MONDI_NF), P.ML4), 60, every),
            ("duplex", duplex, 60, every),
            ("Brooks-Corey immersion", mp.Immersion(mp.Sheet(bc), P.DW), 60, every),
            ("van Genuchten immersion", mp.Immersion(mp.Sheet(vg), P.DW), 60, every)]


@pytest.mark.slow
@pytest.mark.parametrize("name,scene,nodes,dts", _matrix_cases(),
                         ids=[f"{c[0]}-{c[2]}" for c in _matrix_cases()])
def test_backward_euler_matrix_subset(name, scene, nodes, dts):
    """Uniform steps 1e-6 … 10 s from the dry start (3 steps each; from 0.1 s on the first
    step carries the front through the sheet into its saturated zone): every run
    finishes, no step solve takes more than 30 Newton iterations (continuation included),
    and liquid is conserved."""
    for dt in dts:
        sol = mp.simulate(scene, 3 * dt, mesh=mp.Mesh(nodes), t_eval=[0.0, 3 * dt],
                          solver=BackwardEuler(dt=dt))
        assert sol.success, (name, dt)
        assert sol.stats["newton_iterations_max"] <= 30, (name, dt, sol.stats)
        assert (np.abs(sol.mass_balance_error).max()
                <= 1e-9 * max(sol.absorbed_volume[-1], 1e-30)), (name, dt)


def test_interface_node_without_descent_is_solved_by_an_ordered_sweep():
    """A 0.05 µm, nearly non-wetting coating (p_c,max 1.1e3 Pa) on both faces of 1 cm
    of fine-pored paper (2.1e6 Pa), one step of 3.6 ms from the dry start (a set drawn
    by the random property test): at the interface node no Newton direction in p or u
    lowers the residual (‖F‖ crept 0.94 → 1.8 and the step failed after 50 iterations).
    One ordered sweep, solving each node's own rows in turn, lowers it to 3e-2, and
    Newton in p then converges quadratically (17 iterations in all); the step is solved
    to the full-update tolerance with the liquid balance kept."""
    from extreme_cases import Case
    case = Case("coated",
                paper=(("contact_angle_deg", 67.0914352556888), ("r_min", 1.7833094848636892e-08),
                       ("r_max", 5.311785892889858e-07), ("porosity", 0.7721636322542486),
                       ("fiber_diffusivity", 0.0), ("thickness", 0.01)),
                coating=(("thickness", 5e-08), ("r_min", 1.0755140061608176e-06),
                         ("r_max", 8.208923927579826e-06),
                         ("contact_angle_deg", 89.29410761566523),
                         ("porosity", 0.25830165438957525)),
                liquid=(("viscosity", 0.013507460078405713),
                        ("surface_tension", 0.04898295007602807)),
                nodes=27, t_end=0.003624808276036244, euler=(("dt", 0.003624808276036244),))
    scene, solver, mesh = case.build()
    sol = mp.simulate(scene, case.t_end, solver=solver, mesh=mesh, t_eval=[0.0, case.t_end])
    assert sol.success and sol.stats["steps"] == 1
    assert sol.stats["ordered_sweeps"] == 1
    assert sol.stats["newton_iterations_max"] <= 20, sol.stats
    assert sol.stats["newton_residual_max"] <= 1e-8
    assert np.abs(sol.mass_balance_error).max() <= 1e-12 * sol.absorbed_volume[-1]


def test_sweep_blocks_follow_the_capillary_potential():
    """The ordered sweep's blocks: held face nodes first, then the free nodes by
    increasing p_c (the direction liquid flows), each block a node's θ and S_f; every
    unknown exactly once, the absorbed volumes last."""
    from mol_paper.transport.dae import Discretisation
    from mol_paper.transport.options import TransportOptions
    from mol_paper.transport.stack import LayerStack

    scene = mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "top"), P.DW)
    disc = Discretisation(LayerStack.of(scene), mp.Mesh(20), P.DW.viscosity,
                          TransportOptions())
    wet = ("bottom", "top")
    y, _ = disc.initial_state(wet)
    rng = np.random.default_rng(3)
    content = disc.layout.content
    y[content] = np.maximum(y[content], rng.uniform(0.0, 0.6, disc.n_nodes))
    blocks = disc.newton.sweep_blocks(y, wet)
    flat = np.concatenate(blocks)
    assert np.array_equal(np.sort(flat), np.arange(disc.n_unknowns))
    assert [int(b[0]) for b in blocks[-2:]] == list(disc.layout.absorbed.values())
    nodes = [int(np.flatnonzero(content == b[0])[0]) for b in blocks[:-2]]
    assert set(nodes[:2]) == {0, disc.n_nodes - 1}
    p = disc.newton.coordinates(y, wet, "p")[0][content]
    assert np.all(np.diff(p[nodes[2:]]) >= 0.0)
    for b, i in zip(blocks, nodes, strict=False):
        fiber = disc.layout.fiber[disc.layout.fiber_node == i]
        assert list(b) == [content[i], *fiber]


def test_stretched_state_carries_a_profile_from_the_held_face():
    """The predictor's stretch of a single-layer sheet held at the bottom face: ratio 1
    is the identity; ratio 2 puts u(ξ) of the stretched state at u(ξ/2) of the original
    (to interpolation), doubles the absorbed volume and keeps the face node's content."""
    from mol_paper.transport.dae import Discretisation
    from mol_paper.transport.options import TransportOptions
    from mol_paper.transport.stack import LayerStack

    scene = mp.Immersion(PLAIN, P.DW)
    disc = Discretisation(LayerStack.of(scene), mp.Mesh(81, 0.0), P.DW.viscosity,
                          TransportOptions())
    lay = disc.layout
    wet = ("bottom",)
    y, _ = disc.initial_state(wet)
    xi = lay.z - lay.z[0]
    u_of = lambda s: 0.8 * np.clip(1.0 - s / (0.3 * xi[-1]), 0.0, 1.0)   # noqa: E731
    x, _, _ = disc.newton.coordinates(y, wet, "u")
    x[lay.content[1:]] = u_of(xi[1:])
    x[lay.absorbed["bottom"]] = 0.25
    y = disc.newton.to_state(x, wet, "u")
    assert np.allclose(disc.newton.stretched(y, wet, 1.0), y, rtol=0.0, atol=1e-14)
    y2 = disc.newton.stretched(y, wet, 2.0)
    u2 = disc.newton.coordinates(y2, wet, "u")[0][lay.content]
    h = xi[2] - xi[1]
    assert np.abs(u2[1:] - u_of(xi[1:] / 2.0)).max() <= 0.8 * h / (0.3 * xi[-1])
    assert y2[lay.absorbed["bottom"]] == pytest.approx(2.0 * y[lay.absorbed["bottom"]])
    assert y2[lay.content[0]] == y[lay.content[0]]


def _hf135_strip():
    example = __import__("runpy").run_path(
        str(__import__("pathlib").Path(__file__).parents[2] / "examples" / "wicking.py"),
        run_name="example")
    return mp.Wicking(example["hf135_medium"](), example["WATER"], 0.05, 0.0)


@pytest.mark.parametrize("dt,most", [(0.5, 30), (1.0, 30), (2.0, 32)])
def test_first_step_along_a_strip_is_built_from_its_self_similarity(dt, most):
    """The HF135 strip of examples/wicking.py (van Genuchten, 5 cm, lateral), Mesh(800),
    uniform steps to 60 s. The first step from the dry start must carry the front ~200
    cells: Newton in u found no descent, the continuation's floors wetted all 800 nodes
    and the final Newton dried them back one node per iteration at λ = 1/64: Δt = 0.5 s
    and 1 s failed (100 iterations), 2 s took 45. The first step's solution is a profile
    of x/√Δt, so it is started from the same step 64 times shorter, stretched by 8, down
    to a step whose front stays within a cell: 30, 30, 32 iterations at most per step.
    The steps' solutions are unchanged (Δt = 2 s: the front at 60 s as before to 1e-14)
    and liquid is conserved."""
    sol = mp.simulate(_hf135_strip(), 60.0, t_eval=[0.0, 60.0], mesh=mp.Mesh(800),
                      solver=BackwardEuler(dt=dt))
    st = sol.stats
    assert sol.success
    assert st["newton_iterations_max"] <= most, st
    assert st["continuations"] == 0, st
    assert np.abs(sol.mass_balance_error).max() <= MASS_BALANCE * sol.absorbed_volume[-1]
    if dt == 2.0:   # before: 0.03807935324540534 m, with the continuation
        assert sol.front_position()[-1] == pytest.approx(0.03807935324540534, rel=1e-12)


def test_the_cascade_stretches_the_cells_next_to_the_inlet_in_pressure():
    """The HF135 strip, Mesh(800), one step of Δt = 6 s from the dry start (the first
    step of the wicking matrix's runs to 1 h): the cascade's levels 64 times shorter,
    each stretched by 8, took 34 iterations in all when the stretch interpolated u
    between the face node's content and its neighbours (the stretched start's residual
    next to the inlet 10³–10⁴ node capacities); interpolating p_c (0 at the face) over
    the first two cells instead takes at most 30 (27 when written). The step's solution
    is unchanged (front and uptake as before to 1e-12) and liquid is conserved."""
    sol = mp.simulate(_hf135_strip(), 6.0, t_eval=[0.0, 6.0], mesh=mp.Mesh(800),
                      solver=BackwardEuler(dt=6.0))
    st = sol.stats
    assert sol.success
    assert st["newton_iterations_max"] <= 30, st
    assert st["continuations"] == 0, st
    assert sol.front_position(0.5)[-1] == pytest.approx(0.01153829057691382, rel=1e-12)
    assert sol.absorbed_volume[-1] == pytest.approx(0.01039895576945056, rel=1e-12)
    assert np.abs(sol.mass_balance_error).max() <= MASS_BALANCE * sol.absorbed_volume[-1]


def test_first_step_along_a_strip_with_fibers_hands_a_crawling_front_over():
    """MondiCF strip in DW (fibers: no cascade), 5 cm, vertical, Mesh(800), one step of
    Δt = 1 s from the dry start (the wicking matrix's run to 600 s): Newton in u from
    the dry state carried the front one cell per iteration for 24 iterations (22 cells
    to cross) before the 10 % rule handed it to the continuation, 43 in all. The crawl
    rule of a predicted start (3 iterations that each wet exactly one more node) now
    applies to a strip's first step too: at most 30 (22 when written). The step's
    solution is unchanged (front and uptake as before to 1e-12)."""
    sol = mp.simulate(mp.Wicking(P.MONDI_CF, P.DW, 0.05, 90.0), 1.0, t_eval=[0.0, 1.0],
                      mesh=mp.Mesh(800), solver=BackwardEuler(dt=1.0))
    st = sol.stats
    assert sol.success
    assert st["newton_iterations_max"] <= 30, st
    assert sol.front_position(0.5)[-1] == pytest.approx(0.0001382281526471334, rel=1e-12)
    assert sol.absorbed_volume[-1] == pytest.approx(7.904552323152957e-05, rel=1e-12)
    assert np.abs(sol.mass_balance_error).max() <= MASS_BALANCE * sol.absorbed_volume[-1]


@pytest.mark.parametrize("nodes,dt,t_end", [(200, 1.0, 100.0), (800, 1e-2, 2.0)])
def test_stagnated_steps_keep_the_liquid_balance_exact(nodes, dt, t_end):
    """MondiNF curl test: nearly every step is accepted by a stall rule at the residual's
    round-off floor, which allows a balance residue of 1e-12 of the capacity (5.5 doses)
    per step; these residues had one sign and added up, to 1.8e-11 / 1.9e-11 of the
    absorbed volume over the 101 / 201 steps. Each such step is now moved (by ≤ the
    Newton tolerance) so that its discrete balance is exact: the error stays at the
    round-off of the liquid's sum (1.6e-14 / 3.3e-14), and the correction goes into the
    liquid held, not into what entered (the absorbed volume is the dose)."""
    scene = mp.CurlTest(mp.Sheet(P.MONDI_NF), P.ML4)
    sol = mp.simulate(scene, t_end, mesh=mp.Mesh(nodes), solver=BackwardEuler(dt=dt))
    assert sol.success
    steps = sol.stats["steps"]
    assert sol.stats["newton_stagnations"] >= 0.9 * steps, sol.stats
    # the bound is steps × ≈ 3e-16: a per-step residue of 1e-14 of the capacity fails
    assert np.abs(sol.mass_balance_error).max() <= 1e-13 * sol.absorbed_volume[-1]
    assert abs(sol.absorbed_volume[-1] - scene.dose) <= 1e-14 * scene.dose
    # the residues above the liquid sum's round-off were corrected (74 / 207 steps)
    assert sol.stats["balance_corrections"] >= 0.2 * steps, sol.stats
