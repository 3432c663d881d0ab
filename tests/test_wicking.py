"""The wicking strip: a scene, and its anchors from outside this code.

* horizontal uptake of a fiber-free strip against the similarity solution that the
  ``fronts`` package (Gerlero et al.) computes for the same D(θ), for the linear,
  Brooks–Corey and van Genuchten laws: every law here has an air entry, so behind the
  front a saturated zone grows as √t too; it is fronts' moving boundary ``r_b = o_b √t``
  (held at θ_s), with ``o_b`` fixed by the saturated zone's Darcy flux
  ``K_s pc_min/(η o_b √t)`` equal to fronts' boundary flux S(o_b)/(2√t);
* capillary rise of a near-single-radius medium against Washburn's law with gravity
  (sharp front, Green–Ampt front pressure ``p_f = Φ(pc_max)/K_s``) and the horizontal
  Washburn (Lucas–Washburn) law, within 1 %;
* the equilibrium profile of a vertical strip, ``S_p(x) = S_p(p_c = ρ g x)``;
* the front event (IDA's root finding, backward Euler's own location), the inlet flux,
  mass balance and mesh convergence.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.fitting import with_fitted_law
from mol_paper.laws.linear import LinearRetention
from mol_paper.problem.scenes import GRAVITY
from mol_paper.problem.serialise import from_json, scene_from_dict, scene_to_dict, to_json
from mol_paper.transport.dae import Discretisation
from mol_paper.transport.options import TransportOptions
from mol_paper.transport.phase import Phase
from mol_paper.transport.stack import LayerStack

NO_FIBERS = dataclasses.replace(P.MONDI_CF, fiber_capacity=0.0, fiber_diffusivity=0.0)


def law_of(medium, liquid):
    return (LinearRetention.of(medium, liquid) if medium.retention is None
            else medium.retention.law(medium, liquid))


def _uniform(n):
    return mp.Mesh(n, grading=0.0)


# ---------------------------------------------------------------- the scene

def test_wicking_validates_and_normalises_its_fields():
    w = mp.Wicking(P.MONDI_CF, P.DW, 0.05, 90, stop_at=0.03)
    assert w.stop_at == (0.03, 0.5) and w.inclination_deg == 90.0
    assert w.sheet.thickness == 0.05 and w.conditions == (mp.Bath("bottom"),)
    assert not w.is_symmetric and not w.is_mirror_symmetric
    assert w.body_force == pytest.approx(998.0 * GRAVITY)
    assert mp.Wicking(P.MONDI_CF, P.DW, 0.05).body_force == 0.0
    assert mp.Wicking(P.MONDI_CF, P.DW, 0.05, stop_at=[0.05, 0.2]).stop_at == (0.05, 0.2)
    for kw, match in [(dict(length=0.0), "length"), (dict(length=2.0), "length"),
                      (dict(inclination_deg=-10.0), "inclination_deg"),
                      (dict(inclination_deg=91.0), "inclination_deg"),
                      (dict(stop_at=0.06), "stop_at position"),
                      (dict(stop_at=(0.01, 1.0)), "stop_at level"),
                      (dict(stop_at=(0.01, 0.5, 1)), "stop_at"),
                      (dict(length=float("nan")), "length")]:
        args = dict(medium=P.MONDI_CF, liquid=P.DW, length=0.05) | kw
        with pytest.raises(ValueError, match=match):
            mp.Wicking(**args)
    with pytest.raises(ValueError, match="medium"):
        mp.Wicking(mp.Sheet(P.MONDI_CF), P.DW, 0.05)


def test_liquid_density():
    assert P.DW.density == 998.0 and P.ML4.density == 1000.0
    with pytest.raises(ValueError, match="density"):
        mp.Liquid(1e-3, 0.07, density=0.0)


def test_wicking_round_trips_through_json():
    w = mp.Wicking(with_fitted_law(P.MONDI_CF, mp.VanGenuchten), P.ML1, 0.02, 30.0,
                   stop_at=(0.01, 0.25))
    assert scene_from_dict(from_json(to_json(scene_to_dict(w)))) == w


# ---------------------------------------------------------------- fronts: sorptivity

def _diffusivity(medium, liquid):
    """D(θ) = K(S) |dp_c/dθ|/η [m²/s] of a medium's law, θ = φ S_p, as a sympy expression
    written out from the laws' formulas (fronts differentiates it). With a residual
    saturation S_r the law is its own in ``S_e = (S_p − S_r)/(1 − S_r)`` (``s`` below)."""
    import sympy as sp
    th = sp.Symbol("theta")
    s_r = medium.residual_saturation
    s = (th / medium.porosity - s_r) / (1 - s_r)
    law = law_of(medium, liquid)
    if medium.retention is None:   # eq. 2.9, 2.13
        r0, r1 = medium.r_min, medium.r_max
        k = law.pc_max / law.pc_min - 1
        p = law.pc_max / (1 + s * k)
        perm = (medium.porosity / (24 * medium.c_perm)
                * ((r0 + s * (r1 - r0)) ** 3 - r0 ** 3) / (r1 - r0))
    elif isinstance(medium.retention, mp.BrooksCorey):   # eq. C.3, Mualem, cut off at s_c
        sc, lam, e = law.cutoff, law.lambda_, law.eta
        se = sc + (1 - sc) * s
        p = law.pc_min * se ** (-1 / lam)
        perm = law.k_sat * (se ** e - sc ** e) / (1 - sc ** e)
    else:   # eq. C.7 with the air entry h_s (Ippisch et al. 2006), cut off at s_c
        sc, n, a = law.cutoff, law.n, law.alpha
        m = 1 - 1 / n
        s_air = (1 + (a * law.air_entry_pressure) ** n) ** (-m)
        se = sc + (1 - sc) * s
        p = ((s_air * se) ** (-1 / m) - 1) ** (1 / n) / a

        def kr(x):
            def f(y):
                return 1 - (1 - y ** (1 / m)) ** m
            return sp.sqrt(x) * (f(s_air * x) / f(s_air)) ** 2
        perm = law.k_sat * (kr(se) - kr(sc)) / (1 - kr(sc))
    return -perm * sp.diff(p, th) / liquid.viscosity


def fronts_sorptivity(medium, liquid, initial=0.0) -> tuple[float, float]:
    """(sorptivity [m/√s], o_b [m/√s]) of horizontal uptake from a reservoir at p_c = 0
    into a strip at S_p = ``initial``, by fronts: the saturated zone ``x < o_b √t``
    carries the Darcy flux ``K_s pc_min/(η o_b √t)``, which must equal fronts' flux at
    its moving boundary."""
    fronts = pytest.importorskip("fronts")
    from scipy.optimize import brentq
    d = _diffusivity(medium, liquid)
    phi, s_r = medium.porosity, medium.residual_saturation
    law = law_of(medium, liquid)
    g = 2.0 * law.k_sat * law.pc_min / liquid.viscosity
    # initial θ: at least 1e-4 of the mobile θ above θ_r (fronts needs D(θ_i) > 0;
    # measured to move S by 6e-5 from dry)
    kw = dict(i=phi * max(initial, s_r + 1e-4 * (1 - s_r)), b=phi, itol=1e-6)

    def mismatch(ob):
        return fronts.solve(d, ob=ob, **kw).sorptivity() - g / ob

    # (scipy's ODE solver inside fronts underflows harmlessly: not this code's floats)
    with np.errstate(under="ignore"):
        hi = g / fronts.solve(d, **kw).sorptivity()
        lo = 0.5 * hi
        while mismatch(lo) > 0:
            hi, lo = lo, 0.5 * lo
        ob = brentq(mismatch, lo, hi, rtol=1e-7)
        return float(fronts.solve(d, ob=ob, **kw).sorptivity()), float(ob)


def fitted_sorptivity(sol, skip=10):
    """a of the least-squares fit I(t) = a √t + b (b: the face node's share at once)."""
    t, uptake = sol.t[skip:], sol.absorbed_volume[skip:]
    a, _ = np.linalg.lstsq(np.column_stack([np.sqrt(t), np.ones_like(t)]), uptake,
                           rcond=None)[0]
    return float(a)


@pytest.mark.slow
@pytest.mark.parametrize("law", [None, mp.BrooksCorey, mp.VanGenuchten],
                         ids=["linear", "brooks_corey", "van_genuchten"])
def test_horizontal_uptake_has_the_sorptivity_fronts_computes(law):
    """Measured: linear +2.4e-4, Brooks–Corey +2.1e-4, van Genuchten +1.9e-4 at 200
    nodes (the same at 800: the regularisation's saturated storage and rounding, not
    the mesh); held to 1e-3, sorptivity and inlet flux."""
    medium = with_fitted_law(NO_FIBERS, law)
    sorptivity, _ = fronts_sorptivity(medium, P.DW)
    t_end = 20.0
    length = 3.0 * sorptivity * math.sqrt(t_end) / medium.porosity   # front at ~L/3
    sol = mp.simulate(mp.Wicking(medium, P.DW, length), t_end, mesh=_uniform(200),
                      t_eval=np.linspace(0.0, t_end, 41))
    assert sol.front_position()[-1] < 0.5 * length          # still semi-infinite
    ours = fitted_sorptivity(sol)
    # 1e-3: ~4× the measured +1.9e-4…+2.6e-4, a floor set by the rounding, not the mesh
    assert abs(ours / sorptivity - 1.0) < 1e-3, (ours, sorptivity)
    # the inlet flux is the rate of uptake: S/(2√t)
    assert sol.inlet_flux[-1] == pytest.approx(0.5 * sorptivity / math.sqrt(t_end), rel=1e-3)
    assert np.abs(sol.mass_balance_error).max() <= 1e-12 * sol.absorbed_volume[-1]


@pytest.mark.slow
@pytest.mark.parametrize("law", [None, mp.BrooksCorey, mp.VanGenuchten],
                         ids=["linear", "brooks_corey", "van_genuchten"])
@pytest.mark.parametrize("residual, initial", [(0.2, 0.2), (0.1, 0.35)],
                         ids=["from_residual", "moist"])
def test_sorptivity_with_a_residual_saturation_and_an_initial_state(law, residual, initial):
    """As above with S_r > 0, from S_p0 = S_r (the immobile liquid in place) and from
    S_p0 = 0.35 > S_r = 0.1: uptake since t = 0 against fronts' sorptivity of the same
    D(θ) from θ_i = φ S_p0. Measured (200 nodes), from S_r: linear +3.6e-4, Brooks–Corey
    +2.6e-4, van Genuchten +2.5e-4; moist: +2.7e-4, +1.1e-4, +1.7e-4; held to 1e-3."""
    medium = dataclasses.replace(with_fitted_law(NO_FIBERS, law),
                                 residual_saturation=residual)
    sorptivity, _ = fronts_sorptivity(medium, P.DW, initial)
    t_end = 20.0
    mobile = medium.porosity * (1.0 - initial)
    length = 3.0 * sorptivity * math.sqrt(t_end) / mobile   # front at ~L/3
    scene = mp.Wicking(medium, P.DW, length, initial=mp.InitialState(pore_saturation=initial))
    sol = mp.simulate(scene, t_end, mesh=_uniform(200), t_eval=np.linspace(0.0, t_end, 41))
    assert sol.front_position(0.5)[-1] < 0.5 * length   # θ = (θ_i + θ_s)/2 at mid-strip
    ours = fitted_sorptivity(sol)
    # 1e-3: ~3× the largest measured +3.6e-4 (the same at 800 nodes: not the mesh)
    assert abs(ours / sorptivity - 1.0) < 1e-3, (ours, sorptivity)
    assert sol.inlet_flux[-1] == pytest.approx(0.5 * sorptivity / math.sqrt(t_end), rel=1e-3)
    assert np.abs(sol.mass_balance_error).max() <= 1e-12 * sol.absorbed_volume[-1]


# ---------------------------------------------------------------- Washburn

def single_radius(r=20e-6, spread=0.95):
    """A near-single-radius medium (r_min = 0.95 r_max): a sharp front, saturated behind."""
    return mp.Medium(thickness=1e-4, r_min=spread * r, r_max=r, porosity=0.5,
                     contact_angle_deg=0.0, c_perm=1.0)


def front_pressure(medium, liquid):
    """Green–Ampt front capillary pressure p_f = Φ(pc_max)/K_s [Pa] (→ 2γ/r as the
    radii close up) and K_s [m²]."""
    law = law_of(medium, liquid)
    return float(law.kirchhoff(law.pc_max) - law.kirchhoff(0.0)) / law.k_sat, law.k_sat


@pytest.mark.slow
def test_capillary_rise_follows_washburn_with_gravity():
    """``t(h) = (η φ/(K_s ρ g)) [−h − h_eq ln(1 − h/h_eq)]``, ``h_eq = p_f/(ρ g)``: at 20,
    40, 60, 80 % of the Jurin height (0.754 m). Measured (200 nodes): the rise within
    +2.0e-5…+5.1e-4 of it, the front (S_p = 0.5) within −2.2e-3…−1.5e-4. IDA rtol 1e-6:
    at the default 1e-4 a step undershoots a pore saturation ahead of this steep front
    to −1e-3 and the bounds check refuses the run."""
    medium, liquid = single_radius(), P.DW
    p_f, k_s = front_pressure(medium, liquid)
    rho_g = liquid.density * GRAVITY
    h_eq = p_f / rho_g
    tau = liquid.viscosity * medium.porosity / (k_s * rho_g)
    heights = np.array([0.2, 0.4, 0.6, 0.8]) * h_eq
    times = tau * (-heights - h_eq * np.log1p(-heights / h_eq))
    sol = mp.simulate(mp.Wicking(medium, liquid, 1.0, 90.0), times[-1],
                      t_eval=np.concatenate([[0.0], times]), mesh=_uniform(200),
                      solver=mp.IDA(rtol=1e-6, atol=1e-9))
    rise = sol.absorbed_volume[1:] / medium.porosity
    # 1.5e-3 and 5e-3: 3× and 2.3× the largest measured (5.1e-4; front −2.2e-3 at 0.2 h_eq,
    # where the 5 mm node spacing is 3 % of the height and the front is interpolated)
    assert np.abs(rise / heights - 1.0).max() < 1.5e-3
    assert np.abs(sol.front_position()[1:] / heights - 1.0).max() < 5e-3
    assert np.abs(sol.mass_balance_error).max() <= 1e-12 * sol.absorbed_volume[-1]


@pytest.mark.slow
def test_horizontal_uptake_follows_lucas_washburn():
    """Without gravity ``h² = 2 K_s p_f t/(η φ)``: measured +2.3e-4…+4.5e-4 (the front,
    S_p = 0.5: −3.8e-3…−4.4e-5)."""
    medium, liquid = single_radius(), P.DW
    p_f, k_s = front_pressure(medium, liquid)
    t = np.array([10.0, 40.0, 160.0])
    sol = mp.simulate(mp.Wicking(medium, liquid, 1.0), t[-1],
                      t_eval=np.concatenate([[0.0], t]), mesh=_uniform(200),
                      solver=mp.IDA(rtol=1e-6, atol=1e-9))
    h = np.sqrt(2.0 * k_s * p_f * t / (liquid.viscosity * medium.porosity))
    # 1.5e-3: 3.3× the largest measured; the front 1e-2: 2.6× its −3.8e-3 at 10 s (9 cm, 18 nodes)
    assert np.abs(sol.absorbed_volume[1:] / medium.porosity / h - 1.0).max() < 1.5e-3
    assert np.abs(sol.front_position()[1:] / h - 1.0).max() < 1e-2


# ---------------------------------------------------------------- equilibrium

@pytest.mark.slow
def test_a_vertical_strip_comes_to_the_hydrostatic_profile():
    """Long after the rise: ``S_p(x) = S_p(p_c = ρ g x)`` at the nodes (the gravity flux
    makes the hydrostatic profile an exact discrete steady state), and the uptake
    equals the profile's liquid. The model's S_p(p_c) is the law's with its rounding at
    full saturation (kink_smoothing; it differs from the raw law by up to 8e-3 next to
    pc_min). Measured: p_c within 1.0e-13 pc_max of ρ g x, S_p within 4.4e-16."""
    medium = dataclasses.replace(single_radius(spread=0.5), c_perm=1.0)
    liquid = P.DW
    law = law_of(medium, liquid)
    top = law.pc_max / (liquid.density * GRAVITY)
    scene = mp.Wicking(medium, liquid, min(1.0, 1.2 * top), 90.0)
    sol = mp.simulate(scene, 1e7, mesh=_uniform(100))
    hydrostatic = liquid.density * GRAVITY * sol.x
    wet = sol.pore_saturation[-1] > 0
    p_err = np.abs(sol.capillary_pressure[-1][wet] - hydrostatic[wet]) / law.pc_max
    model = LayerStack.of(scene).layers[0].retention
    # (the reported S_p is clipped to 1; the model's law holds up to ε more there)
    expected = np.minimum(model.saturation_at_pressure(hydrostatic)[0], 1.0)
    s_err = np.abs(sol.pore_saturation[-1] - expected)
    # round-off: p_c 5× the measured, S_p ~20 ulp of 1 (measured 2 ulp)
    assert p_err.max() < 5e-13 and s_err.max() < 5e-15
    assert np.abs(sol.mass_balance_error).max() <= 1e-12 * sol.absorbed_volume[-1]


# ---------------------------------------------------------------- the front event

@pytest.mark.parametrize("solver", [mp.IDA(), mp.BackwardEuler(dt=0.05)], ids=["IDA", "BE"])
def test_stop_at_ends_the_run_when_the_front_gets_there(solver):
    medium = dataclasses.replace(single_radius(spread=0.5), porosity=0.5)
    scene = mp.Wicking(medium, P.DW, 0.05, stop_at=(0.02, 0.3))
    sol = mp.simulate(scene, 1e3, mesh=_uniform(100), solver=solver)
    t_hit = sol.events["front_reached"]
    assert sol.t[-1] == t_hit and t_hit < 1e3
    # the last state has the front there, and none before it had
    assert sol.front_position(0.3)[-1] == pytest.approx(0.02, rel=1e-3)
    assert np.all(sol.front_position(0.3)[:-1] < 0.02)
    free = mp.simulate(dataclasses.replace(scene, stop_at=None), t_hit * 1.5,
                       t_eval=[0.0, t_hit], mesh=_uniform(100), solver=solver)
    tol = 1e-3 if isinstance(solver, mp.IDA) else 2e-2
    assert free.front_position(0.3)[-1] == pytest.approx(0.02, rel=tol)


@pytest.mark.parametrize("solver", [mp.IDA(), mp.BackwardEuler(dt=0.05)], ids=["IDA", "BE"])
def test_the_front_is_read_above_the_initial_state(solver):
    """With S_r = 0.2 and S_p0 = 0.6, above the default level 0.5 of the pore saturation:
    the front (and ``stop_at``) is at S_p = S_b + level (1 − S_b), S_b = max(S_p0, S_r),
    the effective saturation half-way from its initial value to full (S_p = 0.8). It
    starts inside the first cell, moves as √t (a horizontal strip from a uniform state is
    self-similar: x_f/√t measured constant to 1.1e-3), and the event fires where
    ``front_position`` gets to the position (a reading of the raw S_p put the front at the
    far end at t = 0 and fired the event at once)."""
    medium = dataclasses.replace(NO_FIBERS, residual_saturation=0.2)
    scene = mp.Wicking(medium, P.DW, 0.005, initial=mp.InitialState(pore_saturation=0.6),
                       stop_at=0.002)
    assert scene.front_saturation() == pytest.approx(0.8, abs=1e-15)
    assert scene.front_saturation(0.25) == pytest.approx(0.7, abs=1e-15)
    sol = mp.simulate(scene, 1e3, t_eval=np.linspace(0.0, 1e3, 2001), mesh=_uniform(100),
                      solver=solver)
    t_hit = sol.events["front_reached"]
    # docs/wicking.md's 65.43 s (IDA; rtol 1e-8 gives 65.4337, 2.7e-6 earlier) and 65.45 s
    # (BE, Δt = 0.05 s, its first-order error +2.4e-4): within IDA's default rtol 1e-4
    expected = 65.4339 if isinstance(solver, mp.IDA) else 65.4495
    assert t_hit == pytest.approx(expected, rel=1e-4) and sol.t[-1] == t_hit
    front = sol.front_position()
    assert front[0] < sol.x[1]
    assert front[-1] == pytest.approx(0.002, rel=1e-3) and np.all(front[:-1] < 0.002)
    similarity = front[1:] / np.sqrt(sol.t[1:])
    late = similarity[len(similarity) // 8:]
    # the spread is the linear reading of the front between nodes 50 µm apart (measured
    # 0.95e-3 IDA, 1.06e-3 BE), not a drift
    assert late.max() / late.min() - 1.0 < 1.5e-3
    # the front is where the pore saturation crosses 0.8
    k = len(sol.t) // 2
    assert np.interp(front[k], sol.x, sol.pore_saturation[k]) == pytest.approx(0.8, abs=1e-12)


def test_wetted_length_final_reads_the_front_at_the_scene_level():
    """``wetted_length_final`` (sweeps, the command line) is the front at ``stop_at``'s
    level, the level the run stopped at, else at 0.5."""
    from mol_paper.analysis.quantities import wetted_length_final
    scene = mp.Wicking(NO_FIBERS, P.DW, 0.003, stop_at=(0.001, 0.3))
    sol = mp.simulate(scene, 1e3, mesh=_uniform(60))
    assert wetted_length_final(sol) == pytest.approx(0.001, rel=1e-3)
    assert wetted_length_final(sol) > sol.front_position(0.5)[-1] * 1.01
    free = mp.simulate(dataclasses.replace(scene, stop_at=None), 10.0, mesh=_uniform(60))
    assert free.scene.front_level == 0.5
    assert wetted_length_final(free) == free.front_position(0.5)[-1]


def _strip_phase(scene, n=50):
    """The discretisation and phase of ``scene`` with its end held, as simulate builds them."""
    disc = Discretisation(LayerStack.of(scene), _uniform(n), scene.liquid.viscosity,
                          TransportOptions(), wettable_faces=("bottom",),
                          body_force=scene.body_force, domain=scene.domain)
    return disc, Phase(disc, ("bottom",), bounds=(1.0, 1e-3, 1e-5))


def test_messages_along_a_strip_name_x_and_the_strip():
    """Refusals on a strip name its coordinate x (in mm from the wetted end) and the strip,
    not a sheet's z and layers."""
    scene = mp.Wicking(P.MONDI_CF, P.DW, 0.05)
    disc, phase = _strip_phase(scene)
    lay = disc.layout
    y = disc.switch_faces(np.zeros(disc.n_unknowns), (), ("bottom",))
    bad = y.copy()
    bad[lay.content[10]] = -0.01        # a pore overdraw at node 10, x = 10.2 mm
    assert phase.check_step(1.0, bad).startswith(
        "the solution left its physical bounds at t = 1 s: pore saturation = ")
    assert "at x = 10.2 mm (allowed ≥ -0.001)" in phase.check_step(1.0, bad)
    assert disc.describe_unknown(lay.content[10]) == (
        "θ (liquid content) at node 10 (x = 10.2 mm, strip MondiCF)")
    full = y.copy()
    full[lay.content[1:5]] = 0.5
    full[lay.absorbed["bottom"]] += 0.5 * lay.capacity[1:5].sum() / disc.volume_scale
    assert phase.check_step(2.0, full) is None
    assert "back out through the wetted end" in phase.check_step(3.0, y)
    with pytest.raises(ValueError, match="fiber_saturation = 0.5: the strip has no fibers"):
        mp.Wicking(NO_FIBERS, P.DW, 0.05, initial=mp.InitialState(fiber_saturation=0.5))
    # through a sheet: z in µm and the layer
    sheet = mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW)
    with pytest.raises(ValueError, match="no layer of this sheet has fibers"):
        mp.Immersion(mp.Sheet(NO_FIBERS), P.DW, initial=mp.InitialState(fiber_saturation=0.5))
    sheet_disc = Discretisation(LayerStack.of(sheet), _uniform(50), P.DW.viscosity,
                                TransportOptions(), wettable_faces=("bottom",))
    assert "(z = 9.122 µm, paper MondiCF)" in sheet_disc.describe_unknown(   # the half sheet
        sheet_disc.layout.content[10])


def test_backward_euler_takes_a_geometric_grid_along_a_strip_by_default():
    """``BackwardEuler()`` along a strip: steps from 1e-4 s growing by 1.02 (475 steps
    to 60 s; uniform 1e-4 s steps, the sheet's default, would be 600 000), a fixed
    fraction of the time elapsed as suits a front moving as √t. Measured on the 5 cm
    MondiCF strip (default mesh) against IDA at rtol 1e-8: front −2.3e-3, uptake
    −4.4e-4 at 60 s. A sheet keeps uniform 1e-4 s steps; a given dt is kept."""
    scene = mp.Wicking(NO_FIBERS, P.DW, 0.005)
    t = np.linspace(0.0, 60.0, 13)
    sol = mp.simulate(scene, 60.0, t_eval=t, mesh=_uniform(50), solver=mp.BackwardEuler())
    assert (sol.settings["solver"]["dt"], sol.settings["solver"]["growth"]) == (1e-4, 1.02)
    assert sol.stats["steps"] == 475
    ref = mp.simulate(scene, 60.0, t_eval=t, mesh=_uniform(50),
                      solver=mp.IDA(rtol=1e-8, atol=1e-10))
    assert sol.front_position()[-1] == pytest.approx(ref.front_position()[-1], rel=5e-3)
    assert sol.absorbed_volume[-1] == pytest.approx(ref.absorbed_volume[-1], rel=1e-3)
    sheet = mp.simulate(mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW), 0.01, mesh=mp.Mesh(20),
                        solver=mp.BackwardEuler())
    assert (sheet.settings["solver"]["dt"], sheet.settings["solver"]["growth"]) == (1e-4, 1.0)
    assert sheet.stats["steps"] == 100


def test_the_scene_chooses_backward_eulers_default_grid():
    """The strip's grid is chosen where the scene is known (``scene_solver``, which
    ``simulate`` applies), not by the integrator: ``BackwardEuler`` itself knows no
    domain, and run directly its ``dt=None`` is uniform 1e-4 s steps. A given ``dt`` or
    ``growth`` is used as given."""
    from mol_paper.simulate import STRIP_GROWTH, scene_solver
    strip, sheet = mp.Wicking(NO_FIBERS, P.DW, 0.005), mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW)
    assert not hasattr(mp.BackwardEuler, "for_domain")
    assert scene_solver(mp.BackwardEuler(), strip) == mp.BackwardEuler(dt=1e-4,
                                                                       growth=STRIP_GROWTH)
    assert STRIP_GROWTH == 1.02
    assert scene_solver(mp.BackwardEuler(), sheet) == mp.BackwardEuler(dt=1e-4)
    assert scene_solver(mp.BackwardEuler(dt=0.1), strip) == mp.BackwardEuler(dt=0.1)
    assert scene_solver(mp.BackwardEuler(growth=1.1), strip) == mp.BackwardEuler(
        dt=1e-4, growth=1.1)
    assert scene_solver(None, strip) == mp.IDA()
    ida = mp.IDA(rtol=1e-6)
    assert scene_solver(ida, strip) is ida


def test_backward_euler_event_time_converges_with_order_one():
    """Backward Euler's ``front_reached`` is located on its own solution (Brent's method
    on the step fraction, each trial a backward-Euler step from the step's start), so
    the front there is at the position to the root tolerance; what moves with Δt is the
    scheme's first-order error. Measured (5 mm MondiCF strip, 50 nodes, front at 1 mm,
    IDA at rtol 1e-9: 42.784 s): +1.28e-2, +6.33e-3, +3.03e-3, +1.48e-3 at Δt = 2, 1,
    0.5, 0.25 s, halving with Δt (ratios 2.03, 2.09, 2.05)."""
    scene = mp.Wicking(P.MONDI_CF, P.DW, 0.005, stop_at=0.001)
    mesh = _uniform(50)
    ref = mp.simulate(scene, 200.0, mesh=mesh, solver=mp.IDA(rtol=1e-9, atol=1e-11))
    t_ref = ref.events["front_reached"]
    steps = np.array([2.0, 1.0, 0.5, 0.25])
    errors = []
    for dt in steps:
        sol = mp.simulate(scene, 200.0, mesh=mesh, solver=mp.BackwardEuler(dt=float(dt)))
        assert sol.front_position()[-1] == pytest.approx(0.001, rel=1e-9)
        errors.append(sol.events["front_reached"] / t_ref - 1.0)
    errors = np.array(errors)
    assert np.all(errors > 0)
    order = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert 0.95 < order < 1.1, (order, errors)
    assert errors[0] < 2e-2


def test_mass_balance_of_a_very_permeable_medium_is_limited_by_the_linear_solves():
    """At k = 1e-9 m² (7e6 times MondiCF's K_sat) the saturated zone's flux Jacobian
    entries reach 7.3e16 per unit content and second (9.9e9 at MondiCF's own K_sat):
    the round-off of a linear solve, ε_mach times that, enters the liquid balance
    through IDA's last Newton update, which IDA stops at its convergence test (not at
    a residual). Measured (immersion, 200 nodes, 10 s): IDA 6.2e-8 at the default
    rtol, 1.5e-9 at 1e-6, 1.8e-11 at 1e-8; backward Euler, which iterates to
    newton_tol = 1e-10, 9.2e-14 (Δt = 1e-2 s). A 5 cm strip of the same medium keeps
    1.9e-13 (its elements are ~1000 times longer, the Jacobian's entries 10⁶ times
    smaller). (Backward Euler's Newton does not converge at every step this stiff:
    Δt = 0.1 s and the geometric grids from 1e-6 s growing 1.1 or 1.2 fail between
    0.3 and 2.5 s; docs/backward_euler.md, "Limits".)"""
    medium = dataclasses.replace(P.MONDI_CF, permeability=1e-9)
    scene = mp.Immersion(mp.Sheet(medium), P.DW)

    def balance(sol):
        return np.abs(sol.mass_balance_error).max() / sol.absorbed_volume[-1]
    loose = balance(mp.simulate(scene, 10.0))
    tight = balance(mp.simulate(scene, 10.0, solver=mp.IDA(rtol=1e-6, atol=1e-8)))
    euler = balance(mp.simulate(scene, 10.0, solver=mp.BackwardEuler(dt=1e-2)))
    assert loose <= 1e-6 and tight < 0.2 * loose and tight <= 1e-8
    assert euler <= 1e-11


def test_inlet_flux_is_the_rate_of_uptake():
    scene = mp.Wicking(P.MONDI_CF, P.DW, 0.01, 90.0)   # fibers take up at the inlet too
    t = np.linspace(0.0, 4.0, 81)
    sol = mp.simulate(scene, t[-1], t_eval=t, mesh=mp.Mesh(100),
                      solver=mp.IDA(rtol=1e-7, atol=1e-10))
    rate = np.gradient(sol.absorbed_volume, sol.t)
    assert sol.inlet_flux[40] == pytest.approx(rate[40], rel=2e-3)
    assert np.all(sol.inlet_flux[1:] > 0) and np.all(np.diff(sol.inlet_flux[1:]) < 0)
    assert np.all(np.isnan(sol.curvature)) and np.array_equal(sol.x, sol.z)


def test_a_strip_has_no_penetration_time():
    """A strip has no coating/paper interface: ``t_penetration`` is nan there, as a
    sheet's strain is along a strip, not the ~0 of the inlet node wetting at once."""
    sol = mp.simulate(mp.Wicking(P.MONDI_CF, P.DW, 0.01), 0.1, mesh=mp.Mesh(20))
    assert sol.pore_saturation[-1, 0] > 0.5
    assert np.isnan(mp.quantities.penetration_time(sol))
    assert np.isnan(mp.quantities.evaluate(sol, ["t_penetration"])["t_penetration"])
    assert np.isnan(mp.quantities.strain_final(sol))


def test_a_sheet_has_no_wetted_length_and_no_inlet_flux():
    """``front_position`` measures from a strip's wetted end: a sheet (z through the
    thickness, liquid through either face) refuses it, naming what to read instead,
    rather than returning 0 (a dose on the top face left the bottom position dry);
    ``inlet_flux`` is None there, and the uptake's rate is that of absorbed_volume."""
    scene = mp.CurlTest(mp.Sheet(P.MONDI_CF), P.DW)
    sol = mp.simulate(scene, 0.05, mesh=mp.Mesh(20))
    assert sol.pore_saturation[-1, -1] > 0.5 and sol.pore_saturation[-1, 0] < 1e-3
    with pytest.raises(ValueError, match="wicking strip.*CurlTest.*t_penetration"):
        sol.front_position()
    assert sol.inlet_flux is None
    assert np.isnan(mp.quantities.wetted_length_final(sol))
    assert np.all(np.isfinite(sol.curvature))


def test_a_stop_at_not_reached_is_said_in_the_message():
    """A run that ends at t_end before the front gets to ``stop_at`` completes (status 0)
    and its message says so and where the front is; one that reaches it says "ok"."""
    far = mp.simulate(mp.Wicking(P.MONDI_CF, P.DW, 0.005, stop_at=0.004), 0.5,
                      mesh=mp.Mesh(20))
    assert far.status == 0 and "front_reached" not in far.events
    front = far.front_position(0.5)[-1]
    assert 5e-5 < front < 0.004
    assert far.message == (f"ok; stop_at not reached: the front (level 0.5) is at "
                           f"{front:.4g} m of 0.004 m at t_end = 0.5 s")
    near = mp.simulate(mp.Wicking(P.MONDI_CF, P.DW, 0.005, stop_at=5e-5), 0.5,
                       mesh=mp.Mesh(20))
    assert "front_reached" in near.events and near.message == "ok"


@pytest.mark.slow
def test_mesh_convergence_of_the_uptake():
    """Horizontal MondiCF-like strip (no fibers, 1 mm) to 2 s on 25…200 uniform nodes:
    the uptake's successive differences shrink with fitted orders 1.95 and 2.37
    (measured; 400 nodes add 1.93; the front position 2.09, 2.60, 2.09)."""
    scene = mp.Wicking(NO_FIBERS, P.DW, 1e-3)
    uptake = [mp.simulate(scene, 2.0, t_eval=[0.0, 2.0], mesh=_uniform(n),
                          solver=mp.IDA(rtol=1e-8, atol=1e-12)).absorbed_volume[-1]
              for n in (25, 50, 100, 200)]
    d = np.abs(np.diff(uptake))
    order = np.log2(d[:-1] / d[1:])
    assert order.min() > 1.8, (order, uptake)


# ---------------------------------------------------------------- CLI, paths, plots

def test_paths_reach_the_strip_and_refuse_a_sheet_path():
    from mol_paper.studies.paths import apply_path
    w = mp.Wicking(P.MONDI_CF, P.DW, 0.05)
    assert apply_path(w, "medium.porosity", "0.5").medium.porosity == 0.5
    assert apply_path(w, "paper.porosity", 0.4).medium.porosity == 0.4
    assert apply_path(w, "inclination_deg", "90").inclination_deg == 90.0
    assert apply_path(w, "stop_at", 0.02).stop_at == (0.02, 0.5)
    assert apply_path(w, "stop_at", "0.02, 0.3").stop_at == (0.02, 0.3)
    assert apply_path(w, "stop_at", "1e-2").stop_at == (0.01, 0.5)
    assert apply_path(w, "stop_at", "none").stop_at is None
    with pytest.raises(ValueError, match="stop_at"):
        apply_path(w, "stop_at", "end")
    assert apply_path(w, "paper", "MondiNF").medium == P.MONDI_NF
    with pytest.raises(ValueError, match="wicking strip"):
        apply_path(w, "coating.thickness", 1e-6)
    with pytest.raises(ValueError, match="wicking strip only"):
        apply_path(mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW), "medium.porosity", 0.5)


def test_cli_runs_a_strip_and_refuses_what_does_not_apply(tmp_path, capsys):
    from mol_paper.cli import main
    fig = tmp_path / "strip.png"
    assert main(["run", "wicking", "--length", "0.002", "--inclination", "90",
                 "--t-end", "5", "--stop-at", "0.0003", "--nodes", "40",
                 "--plot", str(fig)]) == 0
    out = capsys.readouterr().out
    assert "Wicking strip of MondiCF, 0.002 m at 90°" in out and "front reached" in out
    assert fig.stat().st_size > 0
    for argv, match in [(["run", "wicking", "--length", "3"], "--length"),
                        (["run", "curl", "--length", "0.01"], "wicking strip only"),
                        (["run", "wicking", "--coating", "top"], "one medium"),
                        (["run", "wicking", "--stop-at", "0.1"], "--stop-at")]:
        assert main(argv) == 2
        assert match in capsys.readouterr().err


def test_a_sweep_over_strips(tmp_path):
    sol_kw = dict(t_end=2.0, mesh=_uniform(30), workers=1)
    base = mp.Wicking(P.MONDI_CF, P.DW, 0.002)
    result = mp.sweep(base, {"inclination_deg": [0.0, 90.0], "medium.porosity": [0.4, 0.5]},
                      quantities=["wetted_length_final", "uptake_final"], **sol_kw)
    values = [r.quantities["uptake_final"] for r in result.records]
    assert len(values) == 4 and all(v > 0 for v in values)


@pytest.mark.slow
def test_hf135_lateral_flow_against_fronts_own_van_genuchten():
    """The HF135 strip of examples/wicking.py (Buser 2016: ``Medium.from_hydraulics``, S_r
    = θ_r/θ_s, no air entry) started from its residual saturation instead of Buser's θ_i,
    against fronts' own van Genuchten–Mualem diffusivity (``fronts.D.van_genuchten``, from
    1e-4 of the mobile range above θ_r, where D vanishes): the time for the front (level
    0.5: S_e = 0.5) to reach 4 cm. Measured: ours 61.78 s, fronts 61.85 s (−1.2e-3; the
    former set-up of the mobile pore space with a 14 Pa air entry gave 61.77 s)."""
    fronts = pytest.importorskip("fronts")
    from scipy.optimize import brentq
    example = __import__("runpy").run_path(
        str(__import__("pathlib").Path(__file__).parent.parent / "examples" / "wicking.py"),
        run_name="example")
    p = example["HF135"]
    with np.errstate(under="ignore"):
        d = fronts.D.van_genuchten(n=p["n"], alpha=p["alpha_head"], k=p["k"],
                                   theta_range=(p["theta_r"], p["theta_s"]))
        span = p["theta_s"] - p["theta_r"]
        sim = fronts.solve(d, i=p["theta_r"] + 1e-4 * span, b=p["theta_s"] - 1e-7)
        o = brentq(lambda o: sim(o=o) - (p["theta_r"] + 0.5 * span), 1e-9, 0.999999 * sim.oi)
    t_fronts = (0.04 / o) ** 2
    medium = example["hf135_medium"]()
    scene = mp.Wicking(medium, example["WATER"], 0.05, stop_at=0.04,
                       initial=mp.InitialState(pore_saturation=medium.residual_saturation))
    sol = mp.simulate(scene, 1e3, mesh=_uniform(200))
    assert sol.events["front_reached"] == pytest.approx(t_fronts, rel=5e-3)


def test_a_strip_saves_and_loads(tmp_path):
    pytest.importorskip("xarray")
    sol = mp.simulate(mp.Wicking(P.MONDI_CF, P.DW, 0.002, 90.0, stop_at=0.0003), 10.0,
                      mesh=mp.Mesh(30))
    sol.save(tmp_path / "strip.nc")
    back = mp.load(tmp_path / "strip.nc")
    assert back.scene == sol.scene and back.events == sol.events
    assert np.array_equal(back.inlet_flux, sol.inlet_flux)
    assert np.array_equal(back.front_position(), sol.front_position())
    sol.to_csv(tmp_path / "strip.csv")
    header = (tmp_path / "strip.csv").read_text().splitlines()[0]
    assert "inlet flux [m/s]" in header and "wetted length (front level 0.5) [m]" in header
    # the CSV names the layer as the NetCDF file and Solution.layer do ("strip" before)
    assert "mean pore saturation paper [-]" in header
    assert set(np.asarray(back.layer).astype(str)) == {"paper"}


def test_the_csv_wetted_length_is_read_at_the_scenes_front_level(tmp_path):
    """stop_at's level names and fills the column (it was the level-0.5 front under an
    "S_p = 0.5" header whatever the level and the initial state)."""
    scene = mp.Wicking(P.MONDI_CF, P.DW, 0.002, stop_at=(0.0003, 0.2),
                       initial=mp.InitialState(pore_saturation=0.3))
    sol = mp.simulate(scene, 10.0, mesh=mp.Mesh(30))
    sol.to_csv(tmp_path / "strip.csv")
    rows = np.genfromtxt(tmp_path / "strip.csv", delimiter=",", names=True,
                         deletechars="")
    names = (tmp_path / "strip.csv").read_text().splitlines()[0].split(",")
    column = names.index("wetted length (front level 0.2) [m]")
    values = np.array([r[column] for r in rows])
    np.testing.assert_allclose(values, sol.front_position(0.2), rtol=1e-12)
    assert not np.allclose(values, sol.front_position(0.5))


def test_a_study_of_strips_from_toml(tmp_path, capsys):
    from mol_paper.cli import main
    toml = tmp_path / "strips.toml"
    toml.write_text('[base]\nscene = "wicking"\nlength = 0.002\ninclination = 90\n'
                    't_end = 2.0\nnodes = 30\n\n[vary]\n"medium.porosity" = [0.4, 0.5]\n\n'
                    '[study]\nquantities = ["wetted_length_final", "uptake_final"]\n'
                    'out = "strips.jsonl"\ncsv = "strips.csv"\nworkers = 1\n')
    assert main(["sweep", str(toml)]) == 0
    rows = (tmp_path / "strips.csv").read_text().splitlines()
    assert len(rows) == 3 and "wetted_length_final" in rows[0]
    assert "2 cases of Wicking" in capsys.readouterr().out


def test_hf135_lateral_flow_from_buser_initial_state():
    """HF135 (Buser 2016) set up as a user would: the whole pore space (θ_s = 0.945), its
    residual θ_r = 0.0473 as S_r, the membrane's initial θ_i = 0.102755 (the value of
    fronts' HF135 example, from Buser's initial pressure) as S_p0, α in 1/Pa, k given,
    no air entry (n ≥ 2). The time for the front (level 0.5: θ half-way from θ_i to θ_s)
    to reach 4 cm against ``fronts.D.van_genuchten`` from the same θ_i: fronts 58.32 s;
    measured ours 58.22 s (200 nodes, −1.8e-3), 58.21 s (800, −1.9e-3). (At S_e = 0.5,
    level 0.467 from this θ_i: fronts 57.29 s, ours 57.19 s.)"""
    fronts = pytest.importorskip("fronts")
    from scipy.optimize import brentq
    theta_r, theta_s, theta_i, k, alpha_head, n = 0.0473, 0.945, 0.102755, 5.50e-13, 0.2555, 2.3521
    water = mp.Liquid(viscosity=1.0e-3, surface_tension=72e-3, density=1000.0)
    with np.errstate(under="ignore"):
        d = fronts.D.van_genuchten(n=n, alpha=alpha_head, k=k, theta_range=(theta_r, theta_s))
        sim = fronts.solve(d, i=theta_i, b=theta_s - 1e-7)
        half = theta_i + 0.5 * (theta_s - theta_i)   # the front at level 0.5
        o = brentq(lambda o: sim(o=o) - half, 1e-9, 0.999999 * sim.oi)
    t_fronts = (0.04 / o) ** 2
    s_r = theta_r / theta_s
    medium = mp.Medium.from_hydraulics(
        135e-6, theta_s, k, mp.VanGenuchten(alpha=alpha_head / (water.density * GRAVITY), n=n),
        residual_saturation=s_r)
    scene = mp.Wicking(medium, water, 0.05,
                       initial=mp.InitialState(pore_saturation=theta_i / theta_s),
                       stop_at=0.04)
    sol = mp.simulate(scene, 1e3, mesh=_uniform(200))
    assert sol.events["front_reached"] == pytest.approx(t_fronts, rel=5e-3)
    assert np.abs(sol.mass_balance_error).max() <= 1e-12 * sol.absorbed_volume[-1]


# HYDRUS-1D's test case 1INFILTR turned horizontal (Hydrus-1D 4.17, 1001 nodes over
# 600 cm, water-content tolerance 1e-6; the Nod_Inf.out of the examples of the fronts
# package, examples/1INFILTR): at t = 1, 2, 4, 5 h the inlet Darcy flux [cm/h], the
# uptake ∫(θ − θ_i) dx of the printed profile [cm] (trapezoidal) and where θ crosses
# (θ_s + θ_i)/2 [cm] (linear interpolation between its nodes).
HYDRUS_1INFILTR = dict(
    t_h=np.array([1.0, 2.0, 4.0, 5.0]), flux=np.array([6.591, 4.663, 3.298, 2.950]),
    uptake=np.array([13.22487, 18.68451, 26.40879, 29.52201]),
    front=np.array([61.925, 87.51538, 123.71, 138.28846]))


def hydrus_1infiltr_scene() -> mp.Wicking:
    """HYDRUS-1D's 1INFILTR column (loam, van Genuchten) as a horizontal 1 m strip of
    water from θ_i = 0.1003 (its printed initial content)."""
    rho_g = 1000.0 * GRAVITY
    water = mp.Liquid(viscosity=1.0e-3, surface_tension=72e-3, density=1000.0)
    theta_s, theta_i = 0.3308, 0.1003
    k = 25.0 / 100.0 / 3600.0 * water.viscosity / rho_g
    soil = mp.Medium.from_hydraulics(
        0.01, theta_s, k, mp.VanGenuchten(alpha=1.433 / rho_g, n=1.506,
                                          air_entry_pressure=1e-3))
    return mp.Wicking(soil, water, 1.0,
                      initial=mp.InitialState(pore_saturation=theta_i / theta_s))


def test_horizontal_infiltration_matches_hydrus_1infiltr():
    """Hydrus-1D's 1INFILTR soil (van Genuchten–Mualem θ_r = 0, θ_s = 0.3308,
    α = 0.01433 1/cm, n = 1.506, K_s = 25 cm/h) infiltrating horizontally from h = 0
    into θ_i = 0.1003, set up as a user would: k = K_s η/(ρ g), α/(ρ g) in 1/Pa, the
    initial state, an air entry of 1e-3 Pa (needed for n < 2; the floor 7.4e-5 Pa moves
    S by −2.6e-4, 1e-2 Pa by +7.7e-4, 1e-1 Pa by +3.3e-3). Hydrus' horizontal column is
    self-similar, so its sorptivity from the inlet flux (2 q √t: 13.182…13.193 cm/√h
    over 1…5 h) and from the profile (I/√t: 13.225…13.203) and its front (x/√t:
    61.93…61.84 cm/√h) are compared with ours from a 1 m strip to 15 min (front at
    0.15 m, our length limit is 1 m). Measured (200 nodes): S 13.147 cm/√h (flux and
    uptake agree to 6e-5), −2.7e-3…−5.9e-3 against Hydrus; front 61.55, −6e-3. The
    tolerance, 1 %, is Hydrus' own consistency: its two readings of one sorptivity
    differ by 3.3e-3 at 1 h, and its printed θ_i = 0.1003 is 4e-3 above van Genuchten's
    θ at its initial head −729.7 cm (0.09990; its tabulated hydraulic functions)."""
    h = HYDRUS_1INFILTR
    t_end = 900.0
    scene = hydrus_1infiltr_scene()
    sol = mp.simulate(scene, t_end, t_eval=np.linspace(0.0, t_end, 31), mesh=_uniform(200))
    per_sqrt_hour = 100.0 * math.sqrt(3600.0 / t_end)   # [m/√s at t_end] → [cm/√h]
    ours_flux = 2.0 * sol.inlet_flux[-1] * t_end * per_sqrt_hour
    ours_uptake = sol.absorbed_volume[-1] * per_sqrt_hour
    position = sol.front_position(0.5)[-1]   # where θ = (θ_s + θ_i)/2
    assert position < 0.5 * scene.length                        # still semi-infinite
    front = position * per_sqrt_hour
    sqrt_t = np.sqrt(h["t_h"])
    for ours in (ours_flux, ours_uptake):
        for hydrus in (2.0 * h["flux"] * sqrt_t, h["uptake"] / sqrt_t):
            assert np.abs(ours / hydrus - 1.0).max() < 1e-2, (ours, hydrus)
    assert np.abs(front / (h["front"] / sqrt_t) - 1.0).max() < 1e-2
    assert np.abs(sol.mass_balance_error).max() <= 1e-12 * sol.absorbed_volume[-1]


# MondiCF strips at IDA's default tolerances, as a user runs them. Before IDA restarted
# after a step out of the bounds (and before the fibers' distance to full entered its
# error test) the first, second, third and fifth were refused where a fiber at the toe
# of the front passed S_f = 1 (time, S_f): 1868.87 s (1.003), 2659.11 s (1.001),
# 263.93 s (1.069), 2663.73 s (1.026); with the distance to full but no restarts the
# fifth still was: 3476.32 s (1.049) (and on Mesh(800) to 600 s, 408.50 s (1.010): in
# the table of docs/wicking.md, too slow for a test with its reference)
DEFAULT_TOLERANCE_RUNS = {
    "5 cm, 1 h": (mp.Wicking(P.MONDI_CF, P.DW, 0.05), 3600.0, mp.Mesh()),
    "5 cm, 1 h, uniform mesh": (mp.Wicking(P.MONDI_CF, P.DW, 0.05), 3600.0,
                                mp.Mesh(200, grading=0.0)),
    "1 m vertical, 600 s": (mp.Wicking(P.MONDI_CF, P.DW, 1.0, 90.0), 600.0, mp.Mesh()),
    "1 m vertical, 600 s, uniform mesh": (mp.Wicking(P.MONDI_CF, P.DW, 1.0, 90.0), 600.0,
                                          mp.Mesh(200, grading=0.0)),
    "5 cm vertical, 1 h": (mp.Wicking(P.MONDI_CF, P.DW, 0.05, 90.0), 3600.0, mp.Mesh()),
}


@pytest.mark.slow
@pytest.mark.parametrize("case", DEFAULT_TOLERANCE_RUNS)
def test_wicking_runs_at_the_default_tolerance_finish_within_the_bounds(case):
    """IDA's modified Newton keeps its Jacobian for many steps and stops after one
    iteration when the root mean square of the correction over all unknowns is small:
    a fiber at the toe of the front, whose exchange changed by orders of magnitude since
    the Jacobian (its pores at S_p ~ 1e-3 … 1e-2), was accepted unconverged past S_f = 1
    (measured: one iteration, a Jacobian 5 steps old, the fiber row's residual 0.0245/s
    against a rate of −0.017/s). The fibers' distance to full in the error test makes
    such steps rarer; a step out of the bounds now restarts IDA from the last state
    within them (docs/wicking.md). Every run finishes, its fibers within
    [0, 1 + 1e-3] (the bounds' allowance) and its liquid conserved; the uptake and the
    front agree with rtol 1e-6's at every output (measured: 1 restart in the vertical
    5 cm strip, none in the others; the uptake within 4.3e-7 … 1.2e-5 relative, the
    front within 2.0e-7 … 1.4e-6 of the length)."""
    scene, t_end, mesh = DEFAULT_TOLERANCE_RUNS[case]
    t_eval = np.linspace(0.0, t_end, 13)
    sol = mp.simulate(scene, t_end, mesh=mesh, t_eval=t_eval)
    assert sol.success
    assert sol.fiber_saturation.max() <= 1.0 + 1e-3
    assert np.abs(sol.mass_balance_error).max() <= 1e-11 * sol.absorbed_volume[-1]
    ref = mp.simulate(scene, t_end, mesh=mesh, t_eval=t_eval,
                      solver=mp.IDA(rtol=1e-6, atol=1e-8))
    # the uptake to IDA's default rtol itself; the front to 3.6× its largest measured error
    np.testing.assert_allclose(sol.absorbed_volume[1:], ref.absorbed_volume[1:], rtol=1e-4)
    np.testing.assert_allclose(sol.front_position(0.5), ref.front_position(0.5),
                               atol=5e-6 * scene.length)
