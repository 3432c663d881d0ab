"""No stalls: thin coatings finish at the cost of the uncoated sheet, and a run whose
steps collapse or crawl is stopped within seconds with a diagnosis of where."""

from __future__ import annotations

import functools
import math
from dataclasses import replace

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.integrate import IDA, DAESystem, IntegrationError
from mol_paper.integrate.common import StepWatch, StopRun
from mol_paper.laws import BrooksCorey, LinearRetention, RegularisedLaw, VanGenuchten

# --- the cause: a layer holds the same liquid at a p_c whether or not it owns the node ---


def _regularised_laws():
    medium, liquid = P.MONDI_CF, P.DW
    yield "linear", RegularisedLaw(LinearRetention.of(medium, liquid))
    yield "brooks-corey", RegularisedLaw(BrooksCorey(2.0e-6, 1.1).law(medium, liquid))
    yield "van genuchten", RegularisedLaw(VanGenuchten(1.2244e-6, 2.712).law(medium, liquid))
    # air entry in van Genuchten's flat part: the saturated zone's slope relaxes (b > 0)
    yield "van genuchten, flat air entry", RegularisedLaw(
        VanGenuchten(1.2244e-6, 2.712, air_entry_radius=16 * 2.05e-6).law(medium, liquid))


@pytest.mark.parametrize("name,reg", list(_regularised_laws()), ids=lambda v: str(v)[:30])
def test_saturation_at_pressure_is_the_layers_own_rounded_saturation(name, reg):
    # the foreign half-cell of an interface node used the law without the rounding of
    # S(u) at full saturation: at its air entry it held S = 1 where the layer's own nodes
    # hold 1 − (1 − ε) w/e, and its content kinked there (what stalled IDA)
    u = np.concatenate([np.linspace(0.01, 0.85, 9), np.linspace(0.86, 1.6, 75),
                        [reg.u_wet - 1e-9]])
    for ui in u:
        p, dp = reg.pressure_scalar(float(ui))
        s_own, ds_own = reg.saturation_scalar(float(ui))
        s, ds = reg.saturation_at_pressure_scalar(p)
        assert s == pytest.approx(s_own, abs=1e-12), (name, ui)
        assert ds * dp == pytest.approx(ds_own, rel=1e-9), (name, ui)
    # C¹ across the air entry: dS/dp_c from both sides of pc_min agree with a difference
    pc = reg.pressure_scalar(1.0)[0]
    for p in (pc * (1 - 1e-6), pc, pc * (1 + 1e-6)):
        h = 1e-7 * pc
        fd = (reg.saturation_at_pressure_scalar(p + h)[0]
              - reg.saturation_at_pressure_scalar(p - h)[0]) / (2 * h)
        assert reg.saturation_at_pressure_scalar(p)[1] == pytest.approx(fd, rel=1e-4)
    assert reg.saturation_at_pressure_scalar(2.0 * reg.law.pc_max) == (0.0, 0.0)
    sv, dsv = reg.saturation_at_pressure(np.array([0.5 * pc, 2 * pc]))
    assert sv[1] == reg.saturation_at_pressure_scalar(2 * pc)[0]


def _run(kind, liquid, thickness, nodes):
    """The immersion (coated both faces) or curl test (coated on top) to 10 s."""
    if thickness is None:
        sheet = mp.Sheet(P.MONDI_CF)
    else:
        coat = replace(P.COATING, thickness=thickness)
        sheet = mp.Sheet(P.MONDI_CF, coat, "both" if kind == "immersion" else "top")
    scene = (mp.Immersion(sheet, liquid) if kind == "immersion"
             else mp.CurlTest(sheet, liquid, dose=8.7e-6))
    sol = mp.simulate(scene, 10.0, mesh=mp.Mesh(nodes), solver=mp.IDA(max_wall_time=60.0))
    assert sol.success and sol.t[-1] == 10.0
    return sol


@functools.cache
def _uncoated(kind, liquid, nodes):
    return _run(kind, liquid, None, nodes)


def _thin(kind, liquid, thickness, nodes):
    """The thin-coated scene and the same mesh without coating."""
    return _run(kind, liquid, thickness, nodes), _uncoated(kind, liquid, nodes)


def test_a_01_um_coating_no_longer_stalls_the_default_mesh():
    # before: > 160 000 steps to t = 0.10 s and the wall-time guard (the interface node
    # sat at the paper's air entry, where its foreign half-cell kinked)
    coated, plain = _thin("immersion", P.DW, 1e-7, 200)
    assert coated.stats["steps"] <= 3 * plain.stats["steps"]
    assert coated.stats["slowest_progress"] > 0.1
    # the coating is filled within microseconds and then the sheet fills as the plain one
    assert mp.quantities.penetration_time(coated) < 1e-3
    assert coated.mean_fiber_saturation()[-1] == pytest.approx(
        plain.mean_fiber_saturation()[-1], abs=2e-3)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["immersion", "curl"])
@pytest.mark.parametrize("liquid", [P.DW, P.ML1], ids=lambda m: m.name)
@pytest.mark.parametrize("nodes", [200, 800])
@pytest.mark.parametrize("thickness", [0.05e-6, 0.1e-6])
def test_thinnest_coatings_cost_at_most_three_times_the_uncoated_sheet(
        kind, liquid, nodes, thickness):
    coated, plain = _thin(kind, liquid, thickness, nodes)
    assert coated.stats["steps"] <= 3 * plain.stats["steps"]
    assert coated.stats["slowest_progress"] > 0.1


# --- the stall detector -----------------------------------------------------------------

class _Sliding(DAESystem):
    """y₀' = −sign(y₀ − ½), y₁' = 1: from y₀ = 1 the solution reaches ½ at t = ½ and
    stays there (a sliding mode); no BDF step across the switch passes the error test."""

    algebraic = np.array([], int)
    lband = uband = 1
    n_events = 0

    def residual(self, t, y, yp, res):
        res[0] = yp[0] + np.sign(y[0] - 0.5)
        res[1] = yp[1] - 1.0

    def describe_unknown(self, i):
        return ("the switching unknown", "the clock")[i]


def test_a_crawling_run_is_stopped_with_a_diagnosis_of_where():
    # the former test (200 steps < 1e-13 t) did not see it: the run crawled to max_steps
    solver = IDA(linear_solver="dense", jacobian="difference", max_steps=200_000,
                 max_wall_time=60.0)
    with pytest.raises(IntegrationError) as info:
        solver.run(_Sliding(), 0.0, np.array([1.0, 0.0]), np.array([-1.0, 1.0]), [10.0])
    msg = str(info.value)
    assert "stalled at t = 0.5" in msg
    assert "the switching unknown (100 %)" in msg and "the clock" not in msg
    stats = info.value.segment.stats
    # stopped after one window plus the diagnosis, not after max_steps
    assert stats.steps < 2 * solver.stall_window + 500
    assert stats.slowest_progress < solver.stall_progress


def test_step_watch_crawl_criterion_and_healthy_geometric_steps():
    # geometric steps (a healthy run) advance ~all of the elapsed time per window
    w = StepWatch(0.0, stall_steps=200, max_steps=10**6, report=None, window=100,
                   progress=0.02)
    t = 1e-12
    for _ in range(3000):
        t *= 1.01
        w.attempt(t)
    assert w.stall is None and w.slowest > 0.5
    # constant steps of 1e-4 of the time reached: 100 steps advance 1 % < 2 %
    w = StepWatch(0.0, stall_steps=200, max_steps=10**6, report=None, window=100,
                   progress=0.02, diagnose=0)
    for t in np.linspace(0.01, 1.0, 100):
        w.attempt(float(t))
    with pytest.raises(StopRun, match=r"stalled at t = 1\.00\d+ s: its last 100 steps advanced"):
        for k in range(1, 300):
            w.attempt(1.0 + 1e-4 * k)


def test_step_watch_names_the_unknowns_of_the_rejected_attempts():
    w = StepWatch(0.0, stall_steps=200, max_steps=10**6, report=None, window=10,
                   progress=0.5, diagnose=40, rtol=1e-4, atol=1e-6,
                   describe=lambda i: f"u{i}")
    y = np.zeros(3)
    for t in np.linspace(0.1, 1.0, 10):
        w.attempt(float(t), y)
    t = 1.0
    with pytest.raises(StopRun) as info:
        for _ in range(200):
            # each accepted step of 1e-6 s is preceded by a rejected try of 2e-6 s whose
            # Newton iterates move unknown 2 (by 1e-3) and unknown 0 (by 1e-4)
            w.attempt(t + 2e-6, y)
            w.iterate(y + np.array([1e-4, 0.0, 1e-3]))
            t += 1e-6
            w.attempt(t, y)
            w.iterate(y + np.array([0.0, 1e-5, 0.0]))
    msg = str(info.value)
    assert "stalled at t = 1" in msg and "rejected attempts: u2 (99 %), u0 (1 %)" in msg
    assert "u1" not in msg


def test_stall_settings_are_checked():
    with pytest.raises(ValueError, match="stall_progress"):
        IDA(stall_progress=1.5)
    with pytest.raises(ValueError, match="stall_window"):
        IDA(stall_window=0)
    assert math.isclose(IDA().stall_share, 0.02)
    assert math.isclose(IDA(rtol=1e-10).stall_share, 2e-4)
    assert math.isclose(IDA(rtol=1e-2).stall_share, 0.02)


@pytest.mark.slow
def test_tight_tolerances_are_not_taken_for_a_crawl():
    # at rtol 1e-10 IDA needs ~60 000 healthy steps on 800 nodes; their least share per
    # 1000 steps is 0.007, below the default-tolerance threshold 0.02 (which stopped it)
    sol = mp.simulate(mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW), 10.0, mesh=mp.Mesh(800),
                      solver=mp.IDA(rtol=1e-10, atol=1e-12, max_wall_time=300.0))
    assert sol.success and sol.t[-1] == 10.0
    assert IDA(rtol=1e-10).stall_share < sol.stats["slowest_progress"] < 0.02


# --- a sharp saturation kink: IDA refuses what it cannot follow ---------------------------

def test_ida_refuses_a_kink_sharper_than_it_can_follow():
    # kink_smoothing = 0 runs on 20 nodes, but crawls on the plain immersion on 200–800
    # nodes: refused up front for every mesh, naming the option, the value and the bound
    from mol_paper.transport.options import IDA_SHARPEST_SMOOTHING
    scene = mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW)
    for w in (0.0, 0.001, 0.002):
        with pytest.raises(ValueError, match=rf"kink_smoothing = {w!r} is below 0.003.*"
                                             r"BackwardEuler"):
            mp.simulate(scene, 1e-3, mesh=mp.Mesh(20),
                        options=mp.TransportOptions(kink_smoothing=w))
    assert IDA_SHARPEST_SMOOTHING == 0.003
    # the bound itself runs, and backward Euler takes the sharp kink
    mp.simulate(scene, 1e-3, mesh=mp.Mesh(20),
                options=mp.TransportOptions(kink_smoothing=IDA_SHARPEST_SMOOTHING))
    sol = mp.simulate(scene, 1e-3, mesh=mp.Mesh(20), solver=mp.BackwardEuler(dt=1e-4),
                      options=mp.TransportOptions(kink_smoothing=0.0))
    assert sol.absorbed_volume[-1] > 0


@pytest.mark.slow
def test_the_sharpest_allowed_kink_runs_the_plain_immersion_without_crawling():
    # the case that decides the bound: at 0.002 this run crawls near the face at 69 µs
    # (least progress share 0.019); at 0.003 its least share is 0.25 (crawl below 0.02)
    from mol_paper.transport.options import IDA_SHARPEST_SMOOTHING
    t = np.concatenate([[0.0], np.logspace(-5, 1, 121)])
    sol = mp.simulate(mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW), 10.0, t_eval=t,
                      mesh=mp.Mesh(400),
                      options=mp.TransportOptions(kink_smoothing=IDA_SHARPEST_SMOOTHING))
    assert sol.stats["slowest_progress"] > 0.1
    assert np.max(np.abs(sol.mass_balance_error)) < 1e-12 * sol.absorbed_volume[-1]
    assert 0.0 <= sol.pore_saturation.min() and sol.pore_saturation.max() <= 1.0
