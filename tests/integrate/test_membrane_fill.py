"""A van Genuchten membrane without an air entry (or with a tiny one) filled by immersion
from the dry start to well past saturation, with IDA and with backward Euler at the
default mesh: the run finishes within a budget of steps, conserves liquid and reports
saturations in [0, 1].

Before the flat-law saturated zone (:class:`~mol_paper.laws.regularisation.
GenericPressureInU`), the zone of such a law began at its air entry (α h_s)^n ≥ 1e-12,
where p_c(S_p) falls by ~1e10 Pa per unit S_p: IDA stalled on 200 nodes when the nodes
behind the faces crossed the air entry (n = 2 without one at t = 2.0e-4 s, n = 3 with
(α h_s)^n = 1e-8 at 1.3e-4 s, n = 1.5 with 1e-3 Pa: the error test failing on the pore
liquid deficits there), and backward Euler failed on 200 nodes in the step where the
sheet fills (Δt = 1e-4 s at t = 7.7e-3 s: no Newton coordinate lowered the residual below
6.6e-5, where the state resolves 1 − u only to 1e-4 of itself).
"""

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.integrate import BackwardEuler

ALPHA = 2e-5   # [1/Pa]


def _immersion(n, entry, permeability=3e-13):
    """A 120 µm membrane (φ = 0.7) with van Genuchten α = 2e-5 1/Pa, n and
    (α h_s)^n = ``entry`` (0: none; a string: h_s in Pa), immersed in DW."""
    h_s = (float(entry) if isinstance(entry, str)
           else 0.0 if entry == 0.0 else entry ** (1.0 / n) / ALPHA)
    law = mp.VanGenuchten(alpha=ALPHA, n=n, air_entry_pressure=h_s)
    return mp.Immersion(mp.Sheet(mp.Medium.from_hydraulics(120e-6, 0.7, permeability, law,
                                                           name="membrane")), P.DW)


def _check(sol, steps):
    assert sol.success, sol.message
    assert sol.stats["steps"] <= steps, sol.stats
    v = sol.absorbed_volume
    assert np.abs(sol.mass_balance_error).max() <= 1e-11 * v[-1]
    s = sol.pore_saturation
    assert s.min() >= 0.0 and s.max() <= 1.0
    # full: the sheet's pore volume, and the saturated zone's excess beside it
    assert sol.mean_pore_saturation()[-1] == pytest.approx(1.0, abs=1e-9)
    assert v[-1] == pytest.approx(120e-6 * 0.7, rel=1.01e-3)


# (α h_s)^n: none, and the range where IDA stalled; n = 1.5 with the smallest air entry
@pytest.mark.parametrize("n,entry", [(2.0, 0.0), (3.0, 1e-8), (4.0, 1e-10), (1.5, "1e-3")])
def test_ida_fills_a_membrane_without_air_entry(n, entry):
    """Fills in ~2e-4 s (n = 2) … 4e-4 s (n = 1.5); run to 1e-2 s. Measured: 2600–3300
    steps (IDA defaults, 200 nodes; the same membrane with the linear law of its radii
    takes ~2500); the budget 4000."""
    t = np.concatenate([[0.0], np.geomspace(1e-8, 1e-2, 41)])
    sol = mp.simulate(_immersion(n, entry), 1e-2, t_eval=t)
    _check(sol, 4000)


@pytest.mark.slow
def test_ida_fills_a_membrane_without_air_entry_at_tight_tolerance():
    t = np.concatenate([[0.0], np.geomspace(1e-8, 1e-2, 41)])
    sol = mp.simulate(_immersion(2.5, 0.0), 1e-2, t_eval=t, solver=mp.IDA(rtol=1e-6, atol=1e-8))
    _check(sol, 15000)


def test_pressure_coordinates_round_trip_to_round_off_near_saturation():
    """Backward Euler's pressure coordinates x = p_c/p_c(u = 0) of a van Genuchten law
    with n = 1.5 (p_c(u = 0) ~ 1e16 Pa at the cut-off): the state of x holds the
    pressures of the saturated zone to round-off. The inversion stopped at |Δp_c| ≤ 1e-14
    p_c(u = 0), i.e. hundreds of Pa: a backward-Euler step of 1 s on the filled
    membrane below was accepted with a residual of 15 (a content update below the
    tolerance) and a liquid balance off by 5e-6 per step."""
    from mol_paper.transport.dae import Discretisation
    from mol_paper.transport.options import TransportOptions
    from mol_paper.transport.stack import LayerStack

    scene = _immersion(1.5, 1e-4)
    disc = Discretisation(LayerStack.of(scene), mp.Mesh(20), P.DW.viscosity,
                          TransportOptions())
    wet = ("bottom", "top")
    dry, _ = disc.initial_state(wet)
    law = disc.stack.layers[0].retention
    assert law.pressure(0.0)[0] > 1e15
    # interior nodes through the wet end and the saturated zone, p_c from 2 kPa to 0
    u = np.linspace(0.999, law.u_wet, disc.n_nodes)
    x, _, _ = disc.newton.coordinates(dry, wet, "u")
    x[disc.layout.content[1:-1]] = u[1:-1]
    y = disc.newton.to_state(x, wet, "u")
    xp, _, _ = disc.newton.coordinates(y, wet, "p")
    back = disc.newton.to_state(xp, wet, "p")
    p = law.pressure(u[1:-1])[0]
    p_back = disc.fields.evaluate(back, wet).pressure[1:-1]
    np.testing.assert_allclose(p_back, p, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(back, y, rtol=0, atol=1e-15)


@pytest.mark.parametrize("entry", [1e-4, 1e-6])
def test_backward_euler_long_steps_keep_the_balance_of_a_membrane_with_n_1_5(entry):
    """Δt = 1 s on a membrane that fills in 4e-4 s: 5 steps, liquid conserved (the
    mass balance was 2.1e-5 of the uptake with the pressure coordinates' loose inversion)."""
    sol = mp.simulate(_immersion(1.5, entry), 5.0, t_eval=np.linspace(0.0, 5.0, 6),
                      solver=BackwardEuler(dt=1.0))
    _check(sol, 5)
    assert sol.stats["newton_iterations_max"] <= 30, sol.stats


@pytest.mark.parametrize("dt", [1e-3, pytest.param(1e-4, marks=pytest.mark.slow)])
def test_backward_euler_fills_a_membrane_without_air_entry(dt):
    """The membrane of the backward-Euler tests (k = 3e-14 m², n = 2.5, no air entry)
    that failed in the step where it fills; run to 0.05 s (it fills at ~7e-3 s).
    Measured: at most 19 (Δt = 1e-3 s) and 27 (1e-4 s) Newton iterations in a step."""
    sol = mp.simulate(_immersion(2.5, 0.0, 3e-14), 0.05, t_eval=np.linspace(0.0, 0.05, 11),
                      solver=BackwardEuler(dt=dt))
    _check(sol, round(0.05 / dt) + 1)
    assert sol.stats["newton_iterations_max"] <= 30, sol.stats


def _quantities(n, entry, options):
    t = np.concatenate([[0.0], np.geomspace(1e-7, 2e-3, 300)])
    sol = mp.simulate(_immersion(n, entry), 2e-3, t_eval=t, mesh=mp.Mesh(60),
                      solver=mp.IDA(rtol=1e-6, atol=1e-8), options=options)
    mean = sol.mean_pore_saturation()
    return np.array([np.interp(1e-5, sol.t, sol.absorbed_volume),
                     np.interp(5e-5, sol.t, sol.absorbed_volume),
                     sol.time_to(mean, 0.5), sol.time_to(mean, 0.99)])


@pytest.mark.parametrize("n,entry", [(2.0, 0.0), (4.0, 1e-8), (1.5, "1e-3")])
def test_a_flat_laws_quantities_barely_see_the_regularisation(n, entry):
    """Uptake at 1e-5 s and 5e-5 s and the times to 50 % and 99 % mean pore saturation:
    10× smaller saturated storage moves them by < 1e-4 (measured ≤ 7.0e-5 on 60 nodes:
    n = 4 with (α h_s)^n = 1e-8), 10× smaller rounding by < 1e-6 (it shapes only the
    coordinate u: the law S_p(p_c) the equations see does not depend on it; measured
    ≤ 1.5e-7, a different step sequence at rtol 1e-6)."""
    base = _quantities(n, entry, mp.TransportOptions())
    storage = _quantities(n, entry, mp.TransportOptions(saturated_storage=1e-4))
    rounding = _quantities(n, entry, mp.TransportOptions(kink_smoothing=0.003))
    # the storage's own effect on the model (docs/decisions.md: ≤ 0.007 %)
    assert np.abs(storage / base - 1).max() < 1e-4, storage / base - 1
    # exact arithmetic gives 0; IDA's rtol 1e-6 is the floor of the difference
    assert np.abs(rounding / base - 1).max() < 1e-6, rounding / base - 1
