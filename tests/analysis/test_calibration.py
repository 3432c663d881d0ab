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
    with pytest.raises(ValueError, match="at least one"):
        calibrate(scene, t, t, "strain", {})
    with pytest.raises(ValueError, match="quantity"):
        calibrate(scene, t, t, "colour", {"paper.porosity": (0.3, 0.6)})
    with pytest.raises(ValueError, match="bounds"):
        calibrate(scene, t, t, "strain", {"paper.porosity": (0.6, 0.3)})
    with pytest.raises(ValueError, match="increasing"):
        calibrate(scene, t[::-1], t, "strain", {"paper.porosity": (0.3, 0.6)})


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
    assert _starting_values(scene, far, {"paper.contact_angle_deg": 50.0})[1] == 20.0
    assert _residual_weights(np.geomspace(1e-3, 1.0, 7), True)[1:-1] == pytest.approx(
        np.full(5, np.sqrt(7 / 6)))
    assert list(_residual_weights(np.geomspace(1e-3, 1.0, 7), False)) == [1.0] * 7
    with pytest.raises(ValueError, match="lower < upper"):
        _Coordinates.from_bounds({"paper.porosity": (0.5, 0.5)})
