"""Physical fields by construction, and checks that see every accepted step.

* Reported pore and fiber saturations lie in [0, 1]; the saturated zone's
  pseudo-compressed liquid is reported as ``excess_liquid_volume`` and closes the mass
  balance to round-off.
* No liquid overpressure: the only prescribed pressure is p_c = 0 (held faces) and
  sheets start dry, so p_c ≥ 0 (maximum principle); at default tolerances every
  accepted step keeps p_c ≥ −1e-4 × the stack's largest pc_max.
* The bounds guard runs on every accepted step (both integrators): the verdict and the
  reported numbers do not depend on the output times.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import presets as P
from mol_paper import quantities as Q
from mol_paper.integrate import (
    IDA,
    BackwardEuler,
    DAESystem,
    IntegrationError,
    default_output_times,
)
from mol_paper.integrate import ida as ida_module
from mol_paper.laws import LinearRetention, RegularisedLaw
from mol_paper.transport.phase import Phase

COATED = mp.Sheet(P.MONDI_CF, P.COATING, "both")
THIN = dataclasses.replace(P.COATING, thickness=5e-6, contact_angle_deg=20)


def _pc_max(sheet, liquid) -> float:
    from mol_paper.laws.linear import LinearRetention
    return max(LinearRetention.of(m, liquid).pc_max for _, m in sheet.layers)


@pytest.mark.parametrize("scene", [
    mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW),
    mp.Immersion(COATED, P.DW),
    mp.CurlTest(mp.Sheet(P.MONDI_CF), P.ML4),
    mp.CurlTest(mp.Sheet(P.MONDI_CF, P.COATING, "top"), P.ML4),
], ids=["plain", "coated", "curl", "top-coated curl"])
def test_reported_saturations_are_physical_and_the_excess_closes_the_balance(scene):
    sol = mp.simulate(scene, 2.0, mesh=mp.Mesh(40))
    sp, sf = sol.pore_saturation, sol.fiber_saturation
    assert sp.min() >= 0.0 and sp.max() <= 1.0
    assert np.nanmin(sf) >= 0.0 and np.nanmax(sf) <= 1.0
    # the pseudo-compressed excess: ≥ 0 up to tolerance-level excursions, at most ε of
    # the pore volume
    pore_volume = sum(m.thickness * m.porosity for _, m in scene.sheet.layers)
    eps = mp.TransportOptions().saturated_storage
    assert sol.excess_liquid_volume.max() <= eps * pore_volume
    assert sol.excess_liquid_volume.min() >= -1e-6 * sol.absorbed_volume[-1]
    # measured ≤ 3e-15 of the absorbed volume: the scheme conserves the state's content
    assert np.abs(sol.mass_balance_error).max() <= 1e-12 * sol.absorbed_volume[-1]
    assert np.isclose(Q.mass_balance(sol), np.abs(sol.mass_balance_error).max()
                      / sol.absorbed_volume[-1])


def test_saturated_immersion_reports_full_pores_and_the_excess_separately():
    """Both faces in liquid to 10 s: the pores are full; reported S_p = 1 (not 1 + ε),
    and the excess (ε-level, stored by the pseudo-compressibility) is what the reported
    liquid volume misses of the absorbed volume."""
    sol = mp.simulate(mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW), 10.0, mesh=mp.Mesh(40))
    np.testing.assert_allclose(sol.pore_saturation[-1], 1.0, atol=1e-6)
    pore_volume = P.MONDI_CF.thickness * P.MONDI_CF.porosity
    eps = mp.TransportOptions().saturated_storage
    # at p_c between 0 and pc_min the pores hold between 1 and 1 + ε of their volume, and
    # up to the content at the overpressure the bounds guard lets through (1e-4 pc_max at
    # default rtol): measured 1.000145 ε, the 0.03-wide rounding leaving no margin below ε
    law = RegularisedLaw(LinearRetention.of(P.MONDI_CF, P.DW), eps)
    most = law.saturation_at_pressure_scalar(-1e-4 * law.law.pc_max)[0] - 1.0
    assert eps < most < 1.005 * eps
    assert 0.5 * eps * pore_volume < sol.excess_liquid_volume[-1] <= most * pore_volume
    missing = sol.absorbed_volume[-1] - sol.liquid_volume[-1]
    assert missing == pytest.approx(sol.excess_liquid_volume[-1], rel=1e-9)


def _step_states(monkeypatch):
    """Record (y, wet, disc) of every accepted step that the bounds guard sees."""
    seen = []
    original = Phase.check_step

    def spy(self, t, y):
        seen.append((np.array(y), self.wet, self.disc))
        return original(self, t, y)

    monkeypatch.setattr(Phase, "check_step", spy)
    return seen


@pytest.mark.parametrize("sheet,mesh,t_end", [
    (COATED, mp.Mesh(), 1.0),                                        # the default mesh
    (mp.Sheet(P.MONDI_CF, dataclasses.replace(P.COATING, thickness=5e-6,
                                              contact_angle_deg=0), "both"), mp.Mesh(60), 1.0),
], ids=["coated, 200 nodes", "5 um coating at 0 deg, 60 nodes"])
def test_no_liquid_overpressure_at_default_tolerances(monkeypatch, sheet, mesh, t_end):
    """Before, IDA integrated the contents θ ≈ 1 of saturated nodes to rtol, and a content
    error δθ is a pressure error pc_min δθ/ε: the coated immersion reported p_c = −3.2e5 Pa
    in the coating at t = 0.04 s, and on the 60-node mesh accepted steps reached
    −5.3e-3 pc_max next to the held face. Now every accepted step and every output keep
    p_c ≥ −1e-4 pc_max (measured: min p_c = 0 to round-off)."""
    seen = _step_states(monkeypatch)
    sol = mp.simulate(mp.Immersion(sheet, P.DW), t_end, mesh=mesh,
                      t_eval=default_output_times(t_end, 50))
    bound = -1e-4 * _pc_max(sheet, P.DW)
    assert len(seen) == sol.stats["steps"]       # the guard saw every accepted step
    assert min(float(d.observe(y, w)["capillary_pressure"].min())
               for y, w, d in seen) >= bound
    assert sol.capillary_pressure.min() >= bound


def test_verdict_and_quantities_do_not_depend_on_the_output_grid():
    """The 5 µm coating at 20° on 60 nodes: before, the same 901-step trajectory passed
    with 20 outputs per decade and was refused with 50 (an interpolated output had
    S_p = 1.002). Now both pass with the same steps; quantities agree to the
    interpolation accuracy of the coarser grid, fields at common times exactly."""
    scene = mp.Immersion(mp.Sheet(P.MONDI_CF, THIN, "both"), P.DW)
    a = mp.simulate(scene, 1.0, mesh=mp.Mesh(60), t_eval=default_output_times(1.0, 20))
    b = mp.simulate(scene, 1.0, mesh=mp.Mesh(60), t_eval=default_output_times(1.0, 50))
    assert a.success and b.success
    assert a.stats["steps"] == b.stats["steps"]
    # t_penetration: the paper S_p jumps from 0 within one output interval; linear
    # interpolation between outputs is then good to that interval (12 % of t at 20
    # per decade; measured: 20 → 0.00710 s, 50 → 0.00759 s, 1000 → 0.00761 s)
    spacing = 10 ** (1 / 20) - 1
    assert Q.penetration_time(a) == pytest.approx(Q.penetration_time(b), rel=spacing)
    assert Q.t_fiber_50(a) == pytest.approx(Q.t_fiber_50(b), rel=2e-3)   # measured 1.0e-3
    common, ia, ib = np.intersect1d(a.t, b.t, return_indices=True)
    assert len(common) >= 20
    np.testing.assert_allclose(a.mean_fiber_saturation()[ia], b.mean_fiber_saturation()[ib],
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.mean_pore_saturation()[ia], b.mean_pore_saturation()[ib],
                               rtol=0, atol=1e-12)


def test_a_violating_step_is_not_returned_ida_restarts_before_it():
    """atol = 3e-3 lets saturated nodes' contents (hence pressures: ×pc_min/ε) err: an
    accepted step breaks p_c ≥ −1e-4 pc_max or lets the overpressure push liquid back
    out through the face (before the restarts, this run was refused at t = 2.5e-4 s with
    p_c = −6.0 MPa, not at an output time; at atol = 1e-2 too, until the fibers'
    distance to full entered IDA's error test). IDA now restarts from the last state
    within the bounds (measured: 4 restarts) and every accepted step is within them; the
    uptake at 0.1 / 0.2 s is within 9.1e-4 / 3.5e-4 of rtol 1e-8's (atol 1e-2, no
    restart: 2.1e-3 / 9.8e-4), inside the 3e-3 that atol asks."""
    scene = mp.Immersion(COATED, P.DW)
    t_eval = [0.0, 0.1, 0.2]
    sol = mp.simulate(scene, 0.2, mesh=mp.Mesh(40), solver=IDA(atol=3e-3), t_eval=t_eval)
    assert sol.stats["restarts"] >= 1
    ref = mp.simulate(scene, 0.2, mesh=mp.Mesh(40), solver=IDA(rtol=1e-8, atol=1e-10),
                      t_eval=t_eval)
    np.testing.assert_allclose(sol.absorbed_volume, ref.absorbed_volume, rtol=3e-3)


class _Ramp(DAESystem):
    """ẏ = 1 from y = 0: a check refuses y > 0.35 (not at an output time); with
    ``once``, only the first state beyond it (``refusals``: the first that many)."""

    algebraic = np.zeros(0, int)
    lband = uband = 0
    n_events = 0

    def __init__(self, once=False, refusals=None):
        self.checked, self.refused = [], []
        self.refusals = 1 if once else refusals

    def residual(self, t, y, yp, res):
        res[0] = yp[0] - 1.0

    def jacobian(self, t, y, yp, res, cj, jac):
        jac[0, 0] = cj

    def jacobian_entries(self, t, y, yp, cj):
        return np.array([0]), np.array([0]), np.array([cj])

    def check_step(self, t, y):
        self.checked.append(t)
        if y[0] > 0.35 and (self.refusals is None or len(self.refused) < self.refusals):
            self.refused.append(t)
            return f"y = {y[0]:.3g} > 0.35"
        return None


@pytest.mark.parametrize("solver", [IDA(), BackwardEuler(dt=0.1)], ids=["IDA", "backward Euler"])
def test_both_integrators_check_every_accepted_step(solver):
    """A step out of the bounds is never returned. Backward Euler refuses the run at
    it; IDA restarts from the last state within them (a fresh Jacobian, order 1, its
    own first step) and refuses the run when it was
    refused ``RESTARTS + 1`` times before passing the time first refused."""
    system = _Ramp()
    with pytest.raises(IntegrationError, match="0.35") as err:
        solver.run(system, 0.0, np.zeros(1), np.ones(1), [0.0, 1.0])
    assert err.value.t == system.checked[-1] == system.refused[-1] > 0.35
    good = [t for t in system.checked if t not in system.refused]
    assert all(t <= 0.35 + 1e-12 for t in good)
    if isinstance(solver, BackwardEuler):
        np.testing.assert_allclose(system.checked, [0.1, 0.2, 0.3, 0.4])
    else:
        # the ramp never passes 0.35: one episode of RESTARTS restarts, then refused
        assert len(system.refused) == ida_module.RESTARTS + 1


def test_ida_restarts_from_the_last_good_state_and_finishes():
    """Refused once, IDA restarts from the last accepted state within the bounds and
    finishes: the output at t = 1 is that of the ramp, the restart is counted, and no
    output was recorded twice or out of order."""
    system = _Ramp(once=True)
    seg = IDA().run(system, 0.0, np.zeros(1), np.ones(1), np.linspace(0.0, 1.0, 11))
    assert len(system.refused) == 1 and seg.stats.restarts == 1
    np.testing.assert_allclose(seg.t, np.linspace(0.0, 1.0, 11))
    np.testing.assert_allclose(seg.y[:, 0], seg.t, atol=1e-9)


def test_a_refused_state_never_becomes_the_restart_state():
    """Refused twice in a row (each accepted step is staged into spare buffers before it
    is checked), IDA restarts both times from the last state that passed, not from a
    refused one: the ramp stays y = t to the end."""
    system = _Ramp(refusals=2)
    seg = IDA().run(system, 0.0, np.zeros(1), np.ones(1), np.linspace(0.0, 1.0, 11))
    assert len(system.refused) == 2 and seg.stats.restarts == 2
    np.testing.assert_allclose(seg.y[:, 0], seg.t, atol=1e-9)
    np.testing.assert_allclose(seg.y_end, [1.0], atol=1e-9)


def test_liquid_flowing_back_out_is_refused_at_its_step(monkeypatch):
    """Liquid only enters through a face held at p_c = 0, so the liquid taken up never
    falls; a step at which it falls by more than 1e-6 of it (an overpressure
    the error test let through: seen at rtol = 1e-2 when IDA held only the contents) is
    refused at that step. Here the outflow is made by hand: from the 200th accepted step
    on, the absorbed volume of the state the check reads is lowered by 1 %."""
    sheet = mp.Sheet(P.MONDI_CF, P.COATING, "both")
    calls = []
    original = Phase.check_step

    def leaking(self, t, y):
        calls.append(1)
        if len(calls) > 200:
            y = np.array(y)
            disc = self.disc
            for f, v in disc.absorbed(y, self.wet).items():
                y[disc.layout.absorbed[f]] -= 0.01 * v / disc.volume_scale
        return original(self, t, y)

    monkeypatch.setattr(Phase, "check_step", leaking)
    with pytest.raises(mp.SolverError, match="flowed back out"):
        mp.simulate(mp.Immersion(sheet, P.DW), 0.2, mesh=mp.Mesh(20))
    monkeypatch.setattr(Phase, "check_step", original)
    # unlowered, the same run's uptake never falls
    sol = mp.simulate(mp.Immersion(sheet, P.DW), 0.2, mesh=mp.Mesh(20))
    assert np.diff(sol.absorbed_volume).min() >= 0.0


@pytest.mark.parametrize("sheet", [mp.Sheet(P.MONDI_CF), COATED], ids=["plain", "coated"])
def test_the_uptake_from_dry_does_not_fall_at_default_tolerances(monkeypatch, sheet):
    """The liquid taken up, read off every accepted step as the uptake guard reads it,
    never falls by more than IDA's tolerance floor (measured at default tolerances, 200
    nodes, to 10 s: 4.8e-9 of the liquid held, plain, at the last step; 0, coated). The
    guard's allowance is 1e-5: an outflow is an overpressure, not a tolerance."""
    seen = _step_states(monkeypatch)
    sol = mp.simulate(mp.Immersion(sheet, P.DW), 10.0)
    assert sol.success and len(seen) == sol.stats["steps"]
    taken = np.array([sum(d.absorbed(y, w).values()) for y, w, d in seen])
    most = np.maximum.accumulate(taken)
    # IDA holds a node's content to atol = 1e-6 of its capacity, 1/200 of the sheet's:
    # 5e-9 of the liquid held; 4× that
    assert np.max((most - taken) / most[-1]) <= 2e-8


def _raw_min_pore_saturation(seen) -> float:
    """Least pore saturation of the raw states (before the reported clip) over the
    accepted steps, held face nodes excluded (their content is set by their equation)."""
    least = np.inf
    for y, wet, d in seen:
        sat = d.fields.evaluate(y, wet).pore_saturation
        held = np.isin(d.layout.ln_node, [d.layout.face_node[f] for f in wet])
        least = min(least, float(sat[~held].min()))
    return least


@pytest.mark.parametrize("s_p0,nodes", [(0.99, 40), (0.99, 60), (0.995, 100), (0.999, 40)])
def test_a_nearly_full_start_is_not_refused_for_its_tolerance_level_overshoot(s_p0, nodes):
    """From S_p0 ≥ 0.99, S_f0 = 1 the sheet takes up (1 − S_p0) of its pore space plus
    the saturated storage at p_c = 0, φ_p H (1 − S_p0 + ε) with ε = 1e-3, on any mesh.
    IDA's approach to that equilibrium overshoots it at the tolerance of the liquid
    contents: measured 1e-5 and 1.1e-5 of the uptake (S_p0 = 0.995 on Mesh(100), 0.999
    on Mesh(40); before the fiber unknowns' error weights 2.4e-5 at 0.99 on Mesh(60)),
    7e-8 and 3e-8 of the liquid held, which the guard refused while its allowance was
    1e-5 of the uptake alone. The allowance is 1e-5 of the liquid held (initial plus
    taken up), the scale the integrator holds the contents to; a dry start is judged
    exactly as before."""
    initial = mp.InitialState(pore_saturation=s_p0, fiber_saturation=1.0)
    sol = mp.simulate(mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW, initial=initial), 60.0,
                      mesh=mp.Mesh(nodes))
    room = P.MONDI_CF.porosity * P.MONDI_CF.thickness * (1.0 - s_p0 + 1e-3)
    assert sol.absorbed_volume[-1] == pytest.approx(room, rel=1e-9)
    held = sol.initial_liquid_volume + sol.absorbed_volume
    fall = np.maximum.accumulate(sol.absorbed_volume) - sol.absorbed_volume
    assert np.max(fall / held) < 1e-5
    assert np.abs(sol.mass_balance_error).max() <= 1e-10 * sol.absorbed_volume[-1]


@pytest.mark.parametrize("scene,nodes,t_end", [
    # 10 × 1e-6 as benchmarks/extremes.py builds it (its last bit differs from 10e-6; the
    # failure before was that sensitive: with 10e-6 the same run passed)
    (mp.Immersion(mp.Sheet(P.MONDI_CF, dataclasses.replace(P.COATING, thickness=10 * 1e-6),
                           "both"), P.ML1), 800, 10.0),
    (mp.CurlTest(mp.Sheet(P.MONDI_CF, dataclasses.replace(P.COATING, thickness=0.05e-6),
                          "top"), P.ML1, dose=8.7e-6), 100, 10.0),
], ids=["immersion, 10 um coating, ML1, 800 nodes", "curl, 0.05 um top coat, ML1, 100 nodes"])
def test_dry_nodes_stay_at_zero_while_saturated_nodes_stay_tight(monkeypatch, scene, nodes,
                                                                  t_end):
    """With the pore liquid deficit as IDA's only unknown per node, a dry node (deficit
    ≈ −0.84) was held to rtol instead of atol, and the foot of the front was emptied
    below zero: these runs were refused at t = 0.4495 s (S_p = −1.56e-3) and 8.68 s
    (S_p = −1.06e-3). Now IDA's error test holds both the content (≈ 0 when dry) and
    the deficit (≈ 0 when saturated), each to atol near zero: measured min S_p
    −8.9e-19 and −3.1e-22 over every accepted step, and min p_c = 0."""
    seen = _step_states(monkeypatch)
    sol = mp.simulate(scene, t_end, mesh=mp.Mesh(nodes))
    assert sol.success and len(seen) == sol.stats["steps"]
    # a dry node's content is held to atol = 1e-6 (of the node's capacity): allow 10×
    assert _raw_min_pore_saturation(seen) >= -1e-5
    bound = -1e-4 * _pc_max(scene.sheet, scene.liquid)
    assert min(float(d.observe(y, w)["capillary_pressure"].min()) for y, w, d in seen) >= bound
    assert np.abs(sol.mass_balance_error).max() <= 1e-12 * sol.absorbed_volume[-1]


def test_a_slow_dry_front_into_fast_fibers_is_not_overdrawn(monkeypatch):
    """Curl test, ML4, 10 µm top coating, 200 nodes: after the dose the front creeps
    into the paper with its pores at S_p ~ 1e-3 while the fibers behind it take up fast.
    With the wetted area continued linearly below S_p = 0 (restoring an overdraw only at
    the fibers' draining rate) two accepted steps overdrew the front node to
    S_p = −1.41e-3 and the run was refused at t = 3.43 s; with the steeper, C²
    continuation the overdrawn trial steps fail IDA's error test (measured min raw
    S_p −1.1e-18 over every accepted step to 10 s)."""
    coat = dataclasses.replace(P.COATING, thickness=10 * 1e-6)
    scene = mp.CurlTest(mp.Sheet(P.MONDI_CF, coat, "top"), P.ML4, dose=8.7e-6)
    seen = _step_states(monkeypatch)
    sol = mp.simulate(scene, 4.0, mesh=mp.Mesh(200))
    assert sol.success and len(seen) == sol.stats["steps"]
    assert _raw_min_pore_saturation(seen) >= -1e-5
    assert np.abs(sol.mass_balance_error).max() <= 1e-12 * sol.absorbed_volume[-1]


@pytest.mark.slow
def test_coated_immersion_on_3200_nodes_passes_its_dry_side():
    """The coated MondiCF immersion in DW on 3200 nodes was refused at t = 0.0228 s
    (pore saturation −1.1e-3 ahead of the front) when IDA held only the deficit; now it
    passes that time with the dry side at zero (measured min S_p ≈ −1e-17)."""
    sol = mp.simulate(mp.Immersion(COATED, P.DW), 0.03, mesh=mp.Mesh(3200))
    assert sol.success
