"""Numbers that docs/validation.md and docs/method.md state about the present code and
that no other test or generated table produces, each pinned at the precision the page
prints it (the ledger "What holds each published number" in docs/validation.md lists
every published number with what holds it)."""

import csv
import dataclasses
import math
import pathlib

import numpy as np
import pytest
from scipy.integrate import quad

import mol_paper as mp
from mol_paper import mechanics
from mol_paper import presets as P
from mol_paper.analysis.fitting import fit_to_linear
from mol_paper.laws import RegularisedLaw, fibers
from mol_paper.laws.linear import LinearRetention

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _half_unit(published: str) -> float:
    """Half a unit of the last printed digit of ``published`` ("2.015" → 5e-4)."""
    mantissa, _, exp = published.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 0.5 * 10.0 ** (-decimals + (int(exp) if exp else 0))


def _same_digits(value: float, published: str) -> None:
    assert abs(value - float(published)) <= _half_unit(published) * (1 + 1e-9), \
        (value, published)


# the fits converge to ~1e-8 relative (`test_recovers_known_parameters`): the page's
# digits are the only tolerance
@pytest.mark.parametrize("medium, law, published", [
    (P.MONDI_CF, mp.BrooksCorey, ("2.015e-6", "1.086", "0.009")),
    (P.MONDI_CF, mp.VanGenuchten, ("4.291e-6", "2.145", "0.007")),
    (P.COATING, mp.BrooksCorey, ("0.0960e-6", "1.322", "0.021")),
    (P.COATING, mp.VanGenuchten, ("0.1179e-6", "2.542", "0.014")),
], ids=["paper_bc", "paper_vg", "coating_bc", "coating_vg"])
def test_the_laws_fitted_to_the_linear_one_have_the_published_parameters(medium, law,
                                                                         published):
    fit = fit_to_linear(medium, law)
    radius = fit.parameters["bubbling_radius" if law is mp.BrooksCorey else "alpha_radius"]
    shape = fit.parameters["lambda_" if law is mp.BrooksCorey else "n"]
    for value, text in zip((radius, shape, fit.rms), published, strict=True):
        _same_digits(value, text)


def _fitted_law(law, **changes):
    ret = dataclasses.replace(fit_to_linear(P.MONDI_CF, law).retention, **changes)
    return ret.law(P.MONDI_CF, P.DW)


def test_the_dry_cut_off_pressures_of_the_fitted_laws():
    """pc_max = S_e⁻¹(s_c) at s_c = 1e-6 for MondiCF/DW: 1.0e10 Pa (BC), 5.6e9 Pa (VG);
    closed forms of the fitted parameters, so the printed digits are the tolerance (the
    page gave 8.7e9 / 5.3e9, from the laws of an earlier fit)."""
    _same_digits(_fitted_law(mp.BrooksCorey).pc_max, "1.0e10")
    _same_digits(_fitted_law(mp.VanGenuchten).pc_max, "5.6e9")
    # and Brooks–Corey–Mualem's K_r = S_e^{5/2+2/λ} = S_e^4.3 with the fitted λ
    _same_digits(_fitted_law(mp.BrooksCorey).eta, "4.3")


def test_the_van_genuchten_saturation_lengths():
    """L₀ = pc_min/|dp_c/dS(1)|: 0.950 for the fitted VG of MondiCF (< 1: the relaxed
    saturated zone); with the air entry at 16 r_max |dp_c/dS(1)| = 69 h_s, L₀ = 0.014."""
    _same_digits(RegularisedLaw(_fitted_law(mp.VanGenuchten)).saturation_length, "0.950")
    far = _fitted_law(mp.VanGenuchten, air_entry_radius=16 * P.MONDI_CF.r_max)
    _same_digits(abs(float(far.pressure_derivative(1.0))) / far.pc_min, "69")
    _same_digits(RegularisedLaw(far).saturation_length, "0.014")
    assert RegularisedLaw(far).u_wet == pytest.approx(2.0, abs=1e-12)   # one unit of u


def test_the_rounded_linear_law_at_pc_min_and_at_zero_pressure():
    """S_p = 0.989 at p_c = pc_min (kink_smoothing 0.03), and on the saturated line
    1 + ε (u − 1) at p_c = 0 to round-off (one unit in the last place of 1)."""
    lin = LinearRetention.of(P.MONDI_CF, P.DW)
    law = RegularisedLaw(lin, smoothing=mp.TransportOptions().kink_smoothing)
    _same_digits(law.saturation_at_pressure_scalar(lin.pc_min)[0], "0.989")
    s0 = law.saturation_at_pressure_scalar(0.0)[0]
    assert abs(s0 - (1 + law.slope * (law.u_wet - 1))) <= np.spacing(1.0)


def test_the_closed_form_fiber_times_behind_the_thesis_comparison():
    """A fiber wetted at t = 0 (A_w/V_f = 1/d, eq. 2.18 integrated) reaches S_f = 0.25
    after 0.046 s and 0.334 after 0.081 s; the weak-form reading fills 1.82× faster."""
    m = P.MONDI_CF
    t = fibers.time_to_fiber_saturation([0.25, 0.334], 1 / m.fiber_half_thickness,
                                        m.fiber_diffusivity, m.fiber_half_thickness,
                                        m.fiber_capacity)
    _same_digits(t[0], "0.046")
    _same_digits(t[1], "0.081")
    _same_digits(0.1 - t[0], "0.054")
    _same_digits(1 / (1 - m.porosity), "1.82")


def test_the_sharp_front_estimate_of_the_dose_time():
    """ML4's η/γ is 1.95× water's; 8.7 ml/m² fills 19.3 µm of MondiCF's pores; the
    half sheet is 44.7 µm, full at the generated 0.072 s; so t ≈ 0.026 s."""
    ratio = (P.ML4.viscosity / P.ML4.surface_tension) / (P.DW.viscosity / P.DW.surface_tension)
    _same_digits(ratio, "1.95")
    depth = 8.7e-6 / P.MONDI_CF.porosity
    _same_digits(depth * 1e6, "19.3")
    _same_digits(P.MONDI_CF.thickness / 2 * 1e6, "44.7")
    with (ROOT / "benchmarks" / "results" / "thesis_immersion.csv").open() as fh:
        full = float(next(csv.DictReader(fh))["plain_pores_099"])
    _same_digits(full, "0.072")
    _same_digits(full * ratio * (depth / (P.MONDI_CF.thickness / 2)) ** 2, "0.026")


def test_the_wet_modulus_of_mondicf():
    """E = E0 (1 − χ_f/χ_E) at S_f = 1: 0.44 E0, far from the floor 1e-3 E0."""
    rel = mechanics.elastic_modulus(np.array([1.0]), P.MONDI_CF)[0] / P.MONDI_CF.elastic_modulus
    _same_digits(rel, "0.44")


def test_the_default_grading_spacing_at_the_faces_and_in_the_middle():
    """Mesh(200, grading=0.8): spacing 0.2× uniform at the faces, 1.8× mid-layer."""
    z = mp.Mesh(200).layer_nodes([1.0])[0]
    h = np.diff(z) * (len(z) - 1)
    _same_digits(h[0], "0.2")
    _same_digits(h[len(h) // 2], "1.8")


def test_the_kirchhoff_table_against_quadrature_at_400_pressures():
    """Van Genuchten's tabulated Φ (4001 nodes in ln p_c, Hermite spline) against adaptive
    quadrature at 400 pressures from pc_min to pc_max, n = 1.5–2.5, paper and coating:
    measured ≤ 1.2e-11 of Φ(pc_max); tolerance 2e-11 (the table's O(h⁴) error: half the
    table's resolution would move it 16×)."""
    worst = 0.0
    for medium, radius in ((P.MONDI_CF, 4.3e-6), (P.COATING, 1.2e-7)):
        for n in (1.5, 2.0, 2.5):
            law = mp.VanGenuchten(radius, n).law(medium, P.DW)

            def integrand(x, law=law):
                return float(law.kirchhoff_derivative(math.exp(x))) * math.exp(x)

            total = float(law.kirchhoff(law.pc_max))
            prev, acc = math.log(law.pc_min), 0.0
            for p in np.geomspace(law.pc_min * 1.0001, law.pc_max, 400):
                acc += quad(integrand, prev, math.log(p), limit=200, epsabs=0,
                            epsrel=1e-13)[0]
                prev = math.log(p)
                worst = max(worst, abs(float(law.kirchhoff(p)) - acc) / total)
    assert worst <= 2e-11, worst
    _same_digits(worst, "1.2e-11")


def test_behind_a_coating_the_paper_pores_reach_one_percent_at_0_137_s():
    """Coated MondiCF in DW, defaults (200 nodes): the mean paper pore saturation reaches
    1 % at 0.137 s (IDA's time error at the default tolerance is ~1e-5 relative,
    `test_event_time_at_the_default_tolerance`: the three digits are the tolerance)."""
    sol = mp.simulate(mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW), 0.2,
                      t_eval=np.linspace(0.1, 0.2, 201))
    _same_digits(sol.time_to(sol.mean_pore_saturation("paper"), 0.01), "0.137")


def test_the_dose_time_under_the_weak_form_exchange():
    """Plain curl test (ML4, 8.7 ml/m²), 200 nodes, weak-form exchange: 0.02385 s (the
    event time at default tolerance is within 1e-6 relative of a tight run)."""
    sol = mp.simulate(mp.CurlTest(mp.Sheet(P.MONDI_CF), P.ML4, dose=8.7e-6), 0.05,
                      options=mp.TransportOptions(exchange="weak_form"))
    _same_digits(sol.events["dose_absorbed"], "0.02385")


@pytest.mark.slow
def test_the_trapezoid_rule_on_the_curl_test_converges_at_second_order():
    """Plain curl test (ML4) to 3 s, defaults: the largest |κ_trapezoid − κ_exact| over
    time, relative to max |κ|, is 6.44e-4 / 2.66e-5 / 1.66e-6 on 40 / 200 / 800 nodes
    (tolerance 5e-3 relative: the difference of two quadratures of one profile, which
    moves ~1e-4 relative with IDA's step sequence), and κ_max moves 0.27 % from 40 to
    800 nodes."""
    diffs, peaks = [], []
    for n in (40, 200, 800):
        sol = mp.simulate(mp.CurlTest(mp.Sheet(P.MONDI_CF), P.ML4, dose=8.7e-6), 3.0,
                          mesh=mp.Mesh(n), t_eval=np.linspace(0, 3, 601))
        _, kappa = mp.sheet_response(sol.scene.sheet, sol.z, sol.layer, sol.fiber_saturation,
                                     integration="trapezoid")
        peaks.append(np.max(np.abs(sol.curvature)))
        diffs.append(np.max(np.abs(kappa - sol.curvature)) / peaks[-1])
    np.testing.assert_allclose(diffs, [6.44e-4, 2.66e-5, 1.66e-6], rtol=5e-3)
    assert math.log(diffs[1] / diffs[2]) / math.log(4) == pytest.approx(2.0, abs=0.05)
    _same_digits(100 * (peaks[2] / peaks[0] - 1), "0.27")
