"""Calibration: synthetic measurements made by the model itself (coarse mesh, known
parameters, noise) are fitted back."""

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.calibration import calibrate, model_curve, with_parameters

MESH = mp.Mesh(20)
SOLVER = mp.IDA(rtol=1e-6, atol=1e-8)


def test_recovers_the_fiber_diffusivity_from_a_noisy_strain_history():
    scene = mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW)        # D = 0.4e-11 m²/s
    t = np.geomspace(1e-3, 0.5, 30)
    truth, _ = model_curve(scene, t, "strain", mesh=MESH, solver=SOLVER)
    noise = 0.01 * np.ptp(truth)
    data = truth + np.random.default_rng(3).normal(0, noise, len(t))
    start = with_parameters(scene, {"paper.fiber_diffusivity": 1e-11})
    fit = calibrate(start, t, data, "strain", {"paper.fiber_diffusivity": (1e-13, 1e-10)},
                    mesh=MESH, solver=SOLVER)
    d, sd = fit.values["paper.fiber_diffusivity"], fit.std["paper.fiber_diffusivity"]
    assert fit.success
    assert fit.initial["paper.fiber_diffusivity"] == 1e-11
    assert abs(d - 0.4e-11) < 3 * sd and abs(d / 0.4e-11 - 1) < 0.03
    assert 0.0 < sd < 0.05 * d
    assert fit.log_std["paper.fiber_diffusivity"] == pytest.approx(sd / d)
    assert fit.rms == pytest.approx(noise, rel=0.4)          # the misfit is the noise
    assert fit.fitted.shape == t.shape and fit.solution.success
    assert fit.nfev < 20
    assert fit.at_bound == {}


def test_noise_free_curvature_fit_is_exact_and_linear_parameters_work():
    scene = mp.CurlTest(mp.Sheet(P.MONDI_CF), P.ML4)
    t = np.geomspace(1e-3, 0.1, 12)
    truth, _ = model_curve(scene, t, "curvature", mesh=MESH, solver=SOLVER)
    start = with_parameters(scene, {"paper.contact_angle_deg": 55.0})
    fit = calibrate(start, t, truth, "curvature", {"paper.contact_angle_deg": (0.0, 80.0)},
                    mesh=MESH, solver=SOLVER)
    assert fit.values["paper.contact_angle_deg"] == pytest.approx(65.0, abs=0.05)
    assert np.isnan(fit.log_std["paper.contact_angle_deg"])


def test_with_parameters_and_errors():
    scene = mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW)
    s = with_parameters(scene, {"coating.porosity": 0.3, "liquid.viscosity": 2e-3})
    assert s.sheet.coating.porosity == 0.3 and s.liquid.viscosity == 2e-3
    assert s.sheet.paper == scene.sheet.paper
    vg = mp.Sheet(P.MONDI_CF.__class__(**{**P.MONDI_CF.__dict__,
                                           "retention": mp.VanGenuchten(4e-6, 2.1)}))
    s = with_parameters(mp.Immersion(vg, P.DW), {"paper.retention.n": 1.8})
    assert s.sheet.paper.retention.n == 1.8
    with pytest.raises(ValueError, match="unknown parameter 'paper.nonsense'"):
        with_parameters(scene, {"paper.nonsense": 1.0})
    with pytest.raises(ValueError, match="unknown parameter 'sheet.porosity'"):
        with_parameters(scene, {"sheet.porosity": 1.0})
    t = np.geomspace(1e-3, 1.0, 5)
    y = 0.01 * t
    with pytest.raises(ValueError, match="at least one"):
        calibrate(scene, t, y, "strain", {})
    with pytest.raises(ValueError, match="quantity"):
        calibrate(scene, t, y, "colour", {"paper.porosity": (0.3, 0.6)})
    with pytest.raises(ValueError, match="bounds"):
        calibrate(scene, t, y, "strain", {"paper.porosity": (0.6, 0.3)})
    with pytest.raises(ValueError, match="increasing"):
        calibrate(scene, t[::-1], y, "strain", {"paper.porosity": (0.3, 0.6)})


def test_calibrate_refuses_before_any_simulation_what_it_cannot_fit():
    """Inputs the trial found fitted silently or failing inside scipy: each is a
    ValueError naming the problem, raised before the first simulation."""
    curl = mp.CurlTest(mp.Sheet(P.MONDI_CF), P.ML4)
    t = np.geomspace(1e-2, 1.0, 6)
    kappa = -np.linspace(1.0, 60.0, 6)                  # curvature data [1/m]
    D = {"paper.fiber_diffusivity": (1e-13, 1e-10)}
    cases = [
        # an initial value for a parameter not fitted was ignored
        (dict(quantity="curvature", parameters=D, initial={"paper.c_perm": 1.0}),
         r"initial names paper.c_perm, which is not fitted; the fitted parameters are "
         r"paper.fiber_diffusivity"),
        (dict(quantity="curvature", parameters=D, initial={"paper.fiber_diffusivity": 1e-9}),
         r"initial\['paper.fiber_diffusivity'\] = 1e-09 is outside its bounds"),
        # bounds outside the parameter's range were not checked
        (dict(quantity="curvature", parameters={"paper.porosity": (0.5, 1.5)}),
         r"the upper bound of paper.porosity \(1.5\) is not a valid value.*\(0.0, 1.0\)"),
        (dict(quantity="curvature", parameters={"paper.fiber_diffusivity": (-1e-12, 1e-10)}),
         r"the lower bound of paper.fiber_diffusivity \(-1e-12\) is not a valid value"),
        # curvature data passed as strain fitted without complaint
        (dict(quantity="strain", parameters=D), r"\|strain\| = 60.*quantity='curvature'"),
    ]
    for kwargs, match in cases:
        with pytest.raises(ValueError, match=match):
            calibrate(curl, t, kappa, **kwargs)
    bad_data = [
        (t, np.r_[kappa[:2], np.nan, kappa[3:]], r"data_values\[2\] = nan is not finite"),
        (np.r_[0.0, t[1:]], kappa, r"data_t\[0\] = 0.0: the times must be > 0"),
        (t[::-1], kappa, r"strictly increasing \(data_t\[1\] = 0.3"),
        (t[:1], kappa[:1], "1 data point\\(s\\) for 1 parameter"),
        (t, kappa[:-1], r"data_t \(shape \(6,\)\) and data_values \(shape \(5,\)\)"),
    ]
    for data_t, data_values, match in bad_data:
        with pytest.raises(ValueError, match=match):
            calibrate(curl, data_t, data_values, "curvature", D)
    with pytest.raises(ValueError, match=r"calibrate: parameters: unknown parameter "
                       r"'paper.fibre_diffusivity'"):
        calibrate(curl, t, kappa, "curvature", {"paper.fibre_diffusivity": (1e-13, 1e-10)})
    # all-zero data: rms 0, σ nan and success were reported
    with pytest.raises(ValueError, match="every data value is 0"):
        calibrate(curl, t, np.zeros(6), "curvature", D)
    # a strip has no curvature: scipy's "Residuals are not finite in the initial point."
    strip = mp.Wicking(P.MONDI_CF, P.DW, length=0.02)
    with pytest.raises(ValueError, match="a Wicking has no curvature"):
        calibrate(strip, t, kappa, "curvature", D)


def test_calibrate_takes_a_measurement_and_refuses_a_quantity_that_contradicts_it():
    curl = mp.CurlTest(mp.Sheet(P.MONDI_CF), P.ML4)
    t = np.geomspace(1e-3, 0.05, 6)
    truth, _ = model_curve(curl, t, "curvature", mesh=MESH, solver=SOLVER)
    meas = mp.Measurement(t, truth, "curvature", "synthetic")
    D = {"paper.fiber_diffusivity": (1e-13, 1e-10)}
    with pytest.raises(ValueError, match="quantity = 'strain' contradicts the Measurement "
                       "'synthetic', which is 'curvature' data"):
        calibrate(curl, meas, quantity="strain", parameters=D)
    with pytest.raises(ValueError, match="carries its values"):
        calibrate(curl, meas, truth, parameters=D)
    start = with_parameters(curl, {"paper.fiber_diffusivity": 1e-11})
    fit = calibrate(start, meas, parameters=D, mesh=MESH, solver=SOLVER)
    arrays = calibrate(start, t, truth, "curvature", D, mesh=MESH, solver=SOLVER)
    assert fit.values == arrays.values and fit.at_bound == {}
    assert fit.values["paper.fiber_diffusivity"] == pytest.approx(4e-12, rel=1e-3)


def test_a_fit_that_ends_at_a_bound_says_so():
    """Noise-free curvature of D = 4e-12 fitted within (1e-13, 2e-12): the optimum lies
    beyond the upper bound, the fit stops there (scipy reports success); the result
    names the parameter and a CalibrationWarning says so."""
    from mol_paper.analysis.calibration import CalibrationWarning
    curl = mp.CurlTest(mp.Sheet(P.MONDI_CF), P.ML4)
    t = np.geomspace(1e-3, 0.05, 6)
    truth, _ = model_curve(curl, t, "curvature", mesh=MESH, solver=SOLVER)
    start = with_parameters(curl, {"paper.fiber_diffusivity": 1e-12})
    with pytest.warns(CalibrationWarning, match=r"ended at a bound \(paper.fiber_diffusivity "
                      r"= 2e-12 at its upper bound 2e-12\)"):
        fit = calibrate(start, t, truth, "curvature", {"paper.fiber_diffusivity": (1e-13, 2e-12)},
                        mesh=MESH, solver=SOLVER)
    assert fit.at_bound == {"paper.fiber_diffusivity": "upper"}
    assert fit.values["paper.fiber_diffusivity"] == pytest.approx(2e-12, rel=1e-6)


def test_fitting_coordinates_starting_values_and_weights():
    """The pieces of a calibration that need no simulation: the scaled coordinates
    (ln θ for a positive lower bound, [0, 1] otherwise) invert each other, the
    linearised σ is dθ/dz σ_z, a start outside the bounds is the (geometric) mean of
    the bounds, and log-spaced times get equal weights."""
    from mol_paper.analysis.calibration import (
        _Coordinates,
        _residual_weights,
        _starting_values,
    )
    coords = _Coordinates.from_bounds({"paper.fiber_diffusivity": (1e-13, 1e-10),
                                       "paper.contact_angle_deg": (-10.0, 80.0)})
    assert list(coords.is_log) == [True, False]
    theta = np.array([4e-12, 35.0])
    z = coords.to_z(theta)
    assert z == pytest.approx([np.log(4e-12), 0.5], rel=1e-15)
    assert coords.from_z(z) == pytest.approx(theta, rel=1e-14)
    h = 1e-6
    slope = (coords.from_z(z + h) - coords.from_z(z - h)) / (2 * h)
    assert coords.std(theta, np.array([0.1, 0.01])) == pytest.approx(
        slope * [0.1, 0.01], rel=1e-8)
    scene = mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW)          # D = 0.4e-11, θ = 65°
    assert _starting_values(scene, coords, None) == pytest.approx([4e-12, 65.0])
    far = _Coordinates.from_bounds({"paper.fiber_diffusivity": (1e-9, 1e-7),
                                    "paper.contact_angle_deg": (0.0, 20.0)})
    assert _starting_values(scene, far, None) == pytest.approx([1e-8, 10.0])
    assert _starting_values(scene, far, {"paper.contact_angle_deg": 15.0})[1] == 15.0
    with pytest.raises(ValueError, match="outside its bounds"):      # was clipped to 20
        _starting_values(scene, far, {"paper.contact_angle_deg": 50.0})
    assert _residual_weights(np.geomspace(1e-3, 1.0, 7), True)[1:-1] == pytest.approx(
        np.full(5, np.sqrt(7 / 6)))
    assert list(_residual_weights(np.geomspace(1e-3, 1.0, 7), False)) == [1.0] * 7
    with pytest.raises(ValueError, match="lower < upper"):
        _Coordinates.from_bounds({"paper.porosity": (0.5, 0.5)})
    with pytest.raises(ValueError, match=r"'paper.fiber_diffusivity' has bounds "
                       r"\(1e-10, 1e-13\); give \(lower, upper\) with lower < upper"):
        _Coordinates.from_bounds({"paper.porosity": (0.3, 0.6),
                                  "paper.fiber_diffusivity": (1e-10, 1e-13)})
