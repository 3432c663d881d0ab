"""IDA's callbacks, bound once per run, keep their guards: a nan or ±inf residual
entry at any position (with and without the deficit map) is refused, and the wall-time
guard stops a run."""

import numpy as np
import pytest
from scipy import sparse

from mol_paper.integrate import IDA, DAESystem, IntegrationError

BAD = (np.nan, np.inf, -np.inf)


class _Decays(DAESystem):
    """y_i' = −y_i, i < 3; from t > 0.2 entry ``bad_at`` of the residual is ``bad``."""

    algebraic = np.array([], int)
    lband = uband = 1

    def __init__(self, bad_at, bad, deficits=None):
        self.bad_at, self.bad, self.deficits = bad_at, bad, deficits
        if deficits is not None:
            self.pattern = sparse.identity(3, format="csr")

    def residual(self, t, y, yp, res):
        res[:] = yp + y
        if t > 0.2:
            res[self.bad_at] = self.bad


DEFICITS = (np.array([0, 1, 2]), np.zeros(3), np.array([1]), np.array([2]), np.array([0.5]))


@pytest.mark.parametrize("deficits", [None, DEFICITS], ids=["own unknowns", "deficit map"])
@pytest.mark.parametrize("bad", BAD, ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("bad_at", [0, 1, 2])
def test_a_non_finite_residual_entry_is_refused_at_any_position(bad_at, bad, deficits):
    y0 = np.ones(3)
    with pytest.raises(IntegrationError, match="the residual became non-finite") as info:
        IDA(jacobian="difference", max_wall_time=20).run(
            _Decays(bad_at, bad, deficits), 0.0, y0, -y0, np.array([0.0, 0.1, 1.0]))
    err = info.value
    assert 0.1 <= err.t <= 0.2 + 1e-12 and len(err.segment.t) == 2
    np.testing.assert_allclose(err.segment.y[1], np.exp(-0.1), rtol=1e-3)


def test_the_wall_time_guard_stops_the_run_at_its_first_attempt():
    # a wall time of 0 is refused (IDA's options); 1 ns has passed by the first attempt
    y0 = np.ones(3)
    with pytest.raises(IntegrationError, match="exceeded max_wall_time = 1e-09 s at "
                                               "t = 0 s after 0 steps") as info:
        IDA(jacobian="difference", max_wall_time=1e-9).run(
            _Decays(0, 0.0), 0.0, y0, -y0, np.array([0.0, 1.0]))
    assert info.value.t == 0.0 and len(info.value.segment.t) == 1
