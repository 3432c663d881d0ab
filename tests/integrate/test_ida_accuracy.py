"""IDA's global error on the transport model: proportional to rtol, and the event time
as accurate as the solution (the published error at the default tolerance)."""

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import presets as P

PLAIN = mp.Sheet(P.MONDI_CF)
TIGHT = mp.IDA(rtol=1e-10, atol=1e-12)


def test_error_falls_in_proportion_to_rtol_over_two_decades():
    """Plain immersion, 20 nodes, to 2 s: the largest error of the mean fiber saturation
    against rtol 1e-10 on the same mesh, at rtol 1e-4 (the default), 1e-5, 1e-6 with
    atol = rtol/100, each the geometric mean over nine runs at rtol (1 + k·1e-9),
    k = −4…4.

    One run's error is one draw of its step sequence, which a change of rtol by 1e-12
    of itself, or of the residual by round-off, redraws: over these nine runs one run's
    fitted slope scattered over 0.77–1.07 and its error over 0.31–0.93 rtol (measured at
    f6c8d28; the unperturbed run there gave 5.5e-5, 7.7e-6, 5.3e-7, slope 1.01). The
    means: 0.46, 0.52, 0.70 rtol, slope 0.91 (f6c8d28); 0.38, 0.76, 0.68 rtol, slope
    0.875 with the history-free residual."""
    scene = mp.Immersion(PLAIN, P.DW)
    t = np.concatenate([[0.0], np.geomspace(1e-5, 2.0, 200)])
    ref = mp.simulate(scene, 2.0, t_eval=t, mesh=mp.Mesh(20), solver=TIGHT)
    rtols = np.array([1e-4, 1e-5, 1e-6])
    log_errors = np.array([[np.log(np.abs(
        mp.simulate(scene, 2.0, t_eval=t, mesh=mp.Mesh(20),
                    solver=mp.IDA(rtol=r * (1.0 + k * 1e-9), atol=r / 100))
        .mean_fiber_saturation() - ref.mean_fiber_saturation()).max())
        for r in rtols] for k in range(-4, 5)])
    errors = np.exp(log_errors.mean(axis=0))
    slope = np.polyfit(np.log(rtols), np.log(errors), 1)[0]
    # slope: the means' 0.875–0.91 less 3× their scatter (one run's slopes scatter by
    # ~0.1, nine runs' mean by ~0.035), up to 1.05; each mean error within 0.35–1.0
    # rtol: the target rtol above, ~1.1× below the smallest mean, 0.38 rtol
    assert 0.8 <= slope <= 1.05, (errors, slope)
    assert np.all((0.35 * rtols <= errors) & (errors <= rtols)), errors


@pytest.mark.parametrize("sheet", [PLAIN, mp.Sheet(P.MONDI_CF, P.COATING, "top")],
                         ids=["plain", "top-coated"])
def test_event_time_at_the_default_tolerance(sheet):
    """The dose time at the default rtol 1e-4 against rtol 1e-10, 40 nodes: measured
    9.5e-7 (plain, 0.024066 s) and 1.1e-5 (top-coated, 2.0239 s) relative; within rtol."""
    scene = mp.CurlTest(sheet, P.ML4)
    t_end = 0.05 if sheet.coating is None else 2.5
    default, tight = (mp.simulate(scene, t_end, mesh=mp.Mesh(40), solver=s)
                      .events["dose_absorbed"] for s in (mp.IDA(), TIGHT))
    assert default == pytest.approx(tight, rel=mp.IDA().rtol)


@pytest.mark.slow
def test_below_the_default_atol_a_smaller_rtol_does_not_tighten_the_result():
    """The error weights are 1/(rtol |y| + atol) on O(1) unknowns: with the default
    atol 1e-6, atol dominates once rtol < 1e-6, and rtol 1e-6, 1e-8, 1e-10 give the same
    error (plain immersion, 60 nodes, to 1 s, largest S_p error against rtol 1e-12 /
    atol 1e-14; measured 2.3e-5, 1.7e-5, 2.3e-5); atol 1e-11 with rtol 1e-8 takes it to
    8.5e-9. What the IDA docstring and the --rtol help say."""
    scene = mp.Immersion(PLAIN, P.DW)
    t = np.geomspace(1e-4, 1.0, 60)

    def run(rtol, atol):
        return mp.simulate(scene, 1.0, t_eval=t, mesh=mp.Mesh(60),
                           solver=mp.IDA(rtol=rtol, atol=atol)).pore_saturation

    ref = run(1e-12, 1e-14)
    err = {(r, a): np.abs(run(r, a) - ref).max()
           for r, a in ((1e-6, 1e-6), (1e-10, 1e-6), (1e-8, 1e-11))}
    # within a factor 3 of each other (no decade gained from four decades of rtol) ...
    assert err[1e-10, 1e-6] > err[1e-6, 1e-6] / 3, err
    # ... and a lower atol gains >100× (measured 2700×)
    assert err[1e-8, 1e-11] < err[1e-6, 1e-6] / 100, err
