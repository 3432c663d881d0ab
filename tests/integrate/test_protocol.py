"""The integrators' contract: the paper model's phase is a ``DAESystem`` (its Newton
coordinates a ``NewtonCoordinates``), a system that is none is refused by name, and a
DAE that is not about paper at all is integrated by both integrators through the
protocol alone, to its known solution."""

from dataclasses import dataclass, field

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.integrate import (
    IDA,
    BackwardEuler,
    DAESystem,
    NewtonCoordinates,
    Segment,
)
from mol_paper.integrate.base import missing_members

SEEN = []


@dataclass(frozen=True)
class _Recording:
    """IDA, recording the systems ``simulate`` hands it."""

    inner: IDA = field(default_factory=IDA)

    def run(self, system, *args, **kwargs) -> Segment:
        SEEN.append(system)
        return self.inner.run(system, *args, **kwargs)


def test_the_paper_phase_is_a_dae_system_with_newton_coordinates():
    SEEN.clear()
    scene = mp.Scene(mp.Sheet(P.MONDI_CF), P.ML4, (mp.Dose("top", 8.7e-6),))
    sol = mp.simulate(scene, 0.05, mesh=mp.Mesh(20), solver=_Recording())
    assert sol.success and len(SEEN) >= 2          # the dose phase, then the dry phase
    for phase in SEEN:
        assert isinstance(phase, DAESystem) and missing_members(phase) == []
        assert isinstance(phase.coordinates, NewtonCoordinates)
        # the adapter's own members, not the protocol's neutral ones
        for name in ("residual", "jacobian", "jacobian_entries", "events", "check_step",
                     "describe_unknown", "coordinates"):
            assert getattr(type(phase), name) is not getattr(DAESystem, name), name
        for name in dir(NewtonCoordinates):
            if not name.startswith("_") and callable(getattr(NewtonCoordinates, name)):
                assert (getattr(type(phase.coordinates), name)
                        is not getattr(NewtonCoordinates, name)), name
        assert phase.describe_unknown(0) != "unknown 0"   # says where it sits
    assert SEEN[0].n_events == 1 and SEEN[-1].n_events == 0
    assert SEEN[0].deficits is not None
    assert SEEN[0].balance_weights.shape == (sol.stats["n_unknowns"],)


class _Linear(DAESystem):
    """Not paper: a' = −a + c, b' = −2 b, 0 = c − b, from (a, b, c) = (1, 1, 1).

    Exact: b = c = e^(−2t), a = 2 e^(−t) − e^(−2t). One event: b = 1/2, at t = ln 2 / 2.
    Only the required members and the events are its own; the rest is the protocol's.
    """

    algebraic = np.array([2])
    lband, uband = 1, 2

    def __init__(self, with_event: bool = False):
        self.n_events = int(with_event)

    def residual(self, t, y, yp, res):
        res[0] = yp[0] + y[0] - y[2]
        res[1] = yp[1] + 2.0 * y[1]
        res[2] = y[2] - y[1]

    def jacobian_entries(self, t, y, yp, cj):
        return (np.array([0, 0, 1, 2, 2]), np.array([0, 2, 1, 2, 1]),
                np.array([1.0 + cj, -1.0, 2.0 + cj, 1.0, -1.0]))

    def jacobian(self, t, y, yp, res, cj, jac):
        rows, cols, vals = self.jacobian_entries(t, y, yp, cj)
        jac[rows, cols] = vals

    def events(self, t, y, yp, out):
        out[0] = y[1] - 0.5


def _exact(t):
    t = np.asarray(t, float)
    b = np.exp(-2.0 * t)
    return np.stack([2.0 * np.exp(-t) - b, b, b], axis=-1)


Y0, YP0 = np.ones(3), np.array([0.0, -2.0, -2.0])


@pytest.mark.parametrize("jacobian", ["analytic", "difference"])
def test_ida_integrates_a_non_paper_dae_to_its_tolerance(jacobian):
    t_out = np.linspace(0.0, 2.0, 11)
    reported = []
    seg = IDA(rtol=1e-8, atol=1e-10, jacobian=jacobian).run(
        _Linear(), 0.0, Y0, YP0, t_out, progress=lambda t, n: reported.append((t, n)))
    np.testing.assert_array_equal(seg.t, t_out)
    err = np.abs(seg.y - _exact(t_out)).max()
    assert err < 1e-6, err
    assert seg.y_end is not None and seg.t_end == 2.0 and seg.fired == ()
    # progress: every accepted step, in order, the last one the step count
    assert [n for _, n in reported] == list(range(1, seg.stats.steps + 1))
    assert reported[-1][0] == 2.0


def test_backward_euler_is_first_order_on_a_non_paper_dae():
    dts = (0.02, 0.01, 0.005)
    errors = []
    for dt in dts:
        seg = BackwardEuler(dt=dt).run(_Linear(), 0.0, Y0, YP0, [0.0, 1.0])
        assert seg.t[-1] == 1.0 and seg.stats.steps == round(1.0 / dt)
        errors.append(np.abs(seg.y[-1] - _exact(1.0)).max())
    order = np.polyfit(np.log(dts), np.log(errors), 1)[0]
    assert 0.95 < order < 1.05, (order, errors)
    assert seg.stats.continuations == 0 and seg.stats.ordered_sweeps == 0  # no coordinates


@pytest.mark.parametrize("solver", [IDA(rtol=1e-8, atol=1e-10), BackwardEuler(dt=1e-3)],
                         ids=["IDA", "backward Euler"])
def test_an_event_of_a_non_paper_dae_ends_the_run_at_its_root(solver):
    seg = solver.run(_Linear(with_event=True), 0.0, Y0, YP0, [0.0, 2.0])
    assert seg.fired == (0,)
    assert abs(seg.t_end - np.log(2.0) / 2.0) < (1e-6 if isinstance(solver, IDA) else 1e-3)
    assert abs(seg.y_end[1] - 0.5) < 1e-6   # at the root of the scheme's own solution


def test_the_protocols_neutral_members():
    system = _Linear()
    assert (system.n_events, system.deficits, system.coordinates,
            system.balance_weights, system.pattern) == (0, None, None, None, None)
    assert system.check_step(0.0, Y0) is None
    assert system.describe_unknown(2) == "unknown 2"


class _NoProtocol:
    """A residual and bands, but not the optional members."""

    algebraic = np.zeros(0, int)
    lband = uband = 0

    def residual(self, t, y, yp, res):
        res[0] = yp[0] + y[0]


@pytest.mark.parametrize("solver", [IDA(), BackwardEuler()], ids=["IDA", "backward Euler"])
def test_a_system_that_is_no_dae_system_is_refused_naming_what_it_lacks(solver):
    with pytest.raises(TypeError, match="_NoProtocol is not a DAESystem: it lacks "
                                        "atol_scale, balance_weights, check_step, coordinates"):
        solver.run(_NoProtocol(), 0.0, [1.0], [-1.0], [0.0, 1.0])
