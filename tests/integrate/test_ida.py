"""The IDA driver on toy DAEs: accuracy, output interpolation, statistics, and its guards."""

import numpy as np
import pytest

from mol_paper.integrate import IDA, DAESystem, IntegrationError, default_output_times


class Toy(DAESystem):
    """y0' = -k y0 (differential), y1 = 2 y0 (algebraic)."""

    algebraic = np.array([1])
    lband = uband = 1
    pattern = None

    def __init__(self, rhs):
        self.rhs = rhs

    def residual(self, t, y, yp, res):
        res[0] = yp[0] - self.rhs(t, y[0])
        res[1] = y[1] - 2.0 * y[0]


def test_decay_is_accurate_and_interpolated_outputs_are_exact_times():
    t_out = np.linspace(0, 2, 9)
    seg = IDA(rtol=1e-8, atol=1e-12, jacobian="difference").run(
        Toy(lambda t, y: -y), 0.0, [1.0, 2.0], [-1.0, -2.0], t_out)
    np.testing.assert_array_equal(seg.t, t_out)
    np.testing.assert_allclose(seg.y[:, 0], np.exp(-t_out), rtol=1e-6)
    np.testing.assert_allclose(seg.y[:, 1], 2 * np.exp(-t_out), rtol=1e-6)
    st = seg.stats
    assert st.steps > 0 and st.step_attempts >= st.steps and st.residual_evaluations > st.steps


def test_blow_up_raises_with_the_partial_segment():
    # y' = y², y(0) = 1 blows up at t = 1: the driver must stop with an error, not hang
    t_out = np.array([0.0, 0.5, 0.9, 2.0])
    with pytest.raises(IntegrationError) as info:
        IDA(rtol=1e-6, atol=1e-9, jacobian="difference", max_wall_time=20).run(
            Toy(lambda t, y: y * y), 0.0, [1.0, 2.0], [1.0, 2.0], t_out)
    err = info.value
    assert 0.9 <= err.t <= 1.0 + 1e-6
    np.testing.assert_array_equal(err.segment.t, t_out[:3])
    # (the error is amplified ~ 1/(1 − t)² on the way to the singularity)
    np.testing.assert_allclose(err.segment.y[1:, 0], 1 / (1 - t_out[1:3]), rtol=2e-3)


def test_non_finite_state_is_refused():
    def rhs(t, y):
        return np.nan if t > 0.3 else -y
    with pytest.raises(IntegrationError, match="non-finite") as info:
        IDA(jacobian="difference", max_wall_time=20).run(
            Toy(rhs), 0.0, [1.0, 2.0], [-1.0, -2.0], np.array([0.0, 0.2, 1.0]))
    assert info.value.t <= 0.3 + 1e-12 and len(info.value.segment.t) == 2


def test_default_output_grid():
    t = default_output_times(10.0)
    assert t[0] == 0 and t[1] == pytest.approx(1e-5) and t[-1] == pytest.approx(10.0)
    assert np.all(np.diff(t) > 0)
    assert default_output_times(1e-6)[1] == pytest.approx(1e-9)
