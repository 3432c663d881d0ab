"""MIP fitting: synthetic curves from known parameters are recovered (exactly, and
with noise), malformed files give clear errors, the plot draws."""

import math

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis import fitting as F

C_HG = 2 * F.MERCURY_SURFACE_TENSION * abs(math.cos(math.radians(F.MERCURY_CONTACT_ANGLE)))
R = np.geomspace(0.01e-6, 10e-6, 80)
LAW = {"linear": None, "brooks_corey": mp.BrooksCorey, "van_genuchten": mp.VanGenuchten}
TRUE = {
    "linear": ((0.05e-6, 2.05e-6), lambda r, q: F.linear_saturation(r, *q)),
    "brooks_corey": ((1.5e-6, 0.7), lambda r, q: F.brooks_corey_saturation(r, *q)),
    "van_genuchten": ((1.0e-6, 1.6), lambda r, q: F.van_genuchten_saturation(r, *q)),
}


def _values(fit):
    q = list(fit.parameters.values())
    return np.array(q[:2])


def _mip(law, noise=0.0, seed=0):
    q, f = TRUE[law]
    s = f(R, q)
    if noise:
        s = s + np.random.default_rng(seed).normal(0, noise, len(s))
    return C_HG / R, 1.0 - s      # mercury pressure [Pa], intruded fraction


@pytest.mark.parametrize("method", ["least_squares", "thesis"])
@pytest.mark.parametrize("law", list(TRUE))
def test_recovers_known_parameters(law, method):
    p, f = _mip(law)
    fit = mp.fit_retention(p, f, law=LAW[law], method=method)
    # exact up to the solver's tolerance (measured ≤ 5e-15), except the thesis' VG, whose
    # slope at S = 1/2 is itself a local fit: r_α 0.55 %, n 0.17 % (measured) within the
    # published 0.6 % / 0.2 %
    exact = method == "least_squares" or law != "van_genuchten"
    tol = 1e-8 if exact else np.array([6e-3, 2e-3])
    np.testing.assert_array_less(np.abs(_values(fit) / TRUE[law][0] - 1), tol)
    assert fit.rms < (1e-10 if exact else 1e-3)


@pytest.mark.parametrize("law", list(TRUE))
def test_recovers_parameters_from_noisy_data(law):
    # σ = 0.005 in saturation; each of 5 seeds within 5 % (r_min of the linear law within 10 %:
    # it is set by the few points near S = 0)
    for seed in range(5):
        p, f = _mip(law, 0.005, seed)
        fit = mp.fit_retention(p, f, law=LAW[law])
        tol = np.array([0.10, 0.02]) if law == "linear" else np.array([0.05, 0.05])
        assert np.all(np.abs(_values(fit) / TRUE[law][0] - 1) < tol), (seed, fit.parameters)
        assert 0.003 < fit.rms < 0.007


def test_mercury_constants_are_configurable():
    p, f = _mip("brooks_corey")
    fit = mp.fit_retention(p * math.cos(math.radians(140)) / math.cos(math.radians(130)), f,
                           law=mp.BrooksCorey, contact_angle_deg=140.0)
    np.testing.assert_allclose(_values(fit), TRUE["brooks_corey"][0], rtol=1e-8)
    assert fit.parameters["bubbling_pressure"] == pytest.approx(C_HG / 1.5e-6 * math.cos(
        math.radians(140)) / math.cos(math.radians(130)), rel=1e-8)
    with pytest.raises(ValueError, match="mercury must not wet"):
        mp.fit_retention(p, f, contact_angle_deg=60.0)


def test_fit_to_the_linear_law_and_apply():
    vg = F.fit_to_linear(P.MONDI_CF, mp.VanGenuchten)
    assert vg.air_entry_radius == P.MONDI_CF.r_max
    assert vg.rms < 0.01
    med = vg.apply(P.MONDI_CF)
    assert med.retention == mp.VanGenuchten(vg.parameters["alpha_radius"], vg.parameters["n"],
                                            P.MONDI_CF.r_max)
    lin = F.fit_to_linear(P.MONDI_CF, None)
    assert lin.apply(P.MONDI_CF).r_max == pytest.approx(P.MONDI_CF.r_max, rel=1e-10)
    with pytest.raises(ValueError, match="law"):
        mp.fit_retention(*_mip("linear"), law="gardner")


def _write(tmp_path, text, name="mip.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_read_mip_csv_round_trip(tmp_path):
    p, f = _mip("linear")       # (it ends at S = 0, so V/V_total is the intruded fraction)
    p, f = p[::-1], f[::-1]        # an export lists increasing pressure
    psia = p / 6894.757293168
    rows = "\n".join(f"{a:.10g},{0.8 * b:.10g}" for a, b in zip(psia, f, strict=True))
    path = _write(tmp_path, "# AutoPore export\nPressure (psia),Cumulative Intrusion (mL/g)\n"
                  + rows + "\n")
    data = mp.read_mip_csv(path)
    np.testing.assert_allclose(data.pressure, p, rtol=1e-9)
    np.testing.assert_allclose(data.intruded_fraction, f / f[-1], rtol=1e-9)
    fit = mp.fit_retention(data.pressure, data.intruded_fraction, law=None)
    np.testing.assert_allclose(_values(fit), TRUE["linear"][0], rtol=1e-8)
    semi = _write(tmp_path, "pressure [MPa];volume\n" + "\n".join(
        f"{a / 1e6};{b}" for a, b in zip(p, f, strict=True)), "semi.csv")
    np.testing.assert_allclose(mp.read_mip_csv(semi).pressure, p, rtol=1e-12)


@pytest.mark.parametrize("text, message", [
    ("", "empty"),
    ("a,b\n1,2\n", "pressure column"),
    ("Pressure (kPa),Intrusion\n1,0\n2,x\n3,1\n4,1\n5,1\n", "not a number"),
    ("Pressure (kPa),Intrusion\n1,0\n2\n3,1\n4,1\n5,1\n", "columns"),
    ("Pressure (kPa),Intrusion\n1,0\n2,1\n", "at least 5"),
    ("Pressure (kPa),Intrusion\n1,0\n3,1\n2,1\n4,1\n5,1\n", "increase"),
    ("Pressure (kPa),Intrusion\n-1,0\n2,1\n3,1\n4,1\n5,1\n", "positive"),
    ("Pressure (kPa),Intrusion\n1,0\n2,2\n3,1\n4,1\n5,1\n", "non-decreasing"),
    ("Pressure (kPa),Intrusion\n1,0\n2,0\n3,0\n4,0\n5,0\n", "no intrusion"),
    ("Pressure (torr),Intrusion\n1,0\n2,1\n3,1\n4,1\n5,1\n", "unknown pressure unit"),
    ("Pressure (kPa),Intrusion\n1,0\n2,nan\n3,1\n4,1\n5,1\n", "finite"),
    ("Pressure (kPa);Intrusion\n1;0\n2,5;1\n3;1\n4;1\n5;1\n", ":3: not a number.*decimal"),
    ("Pressure (kPa),Intrusion\n1,0\n3,1\n2,1\n4,1\n5,1\n", r":4: pressures must increase"),
    # a unit not in parentheses is not read: Pa, and 9 Pa is no MIP pressure
    ("Pressure psia,Intrusion\n9,0\n20,1\n30,1\n40,1\n50,1\n",
     r":2: the lowest pressure is 9 Pa \(unit 'Pa', from no unit in parentheses in the "
     r"header 'Pressure psia': Pa assumed\).*'Pressure \(psia\)', or pass pressure_unit"),
    ("Pressure (Pa),Intrusion\n9,0\n20,1\n30,1\n40,1\n50,1\n",
     r"9 Pa \(unit 'Pa', from the header 'Pressure \(Pa\)'\)"),
])
def test_read_mip_csv_malformed(tmp_path, text, message):
    path = _write(tmp_path, text)
    with pytest.raises(ValueError, match=message) as err:
        mp.read_mip_csv(path)
    assert str(path) in str(err.value)


def test_read_mip_csv_with_a_unit_declared_reads_what_the_trial_read_as_pa(tmp_path):
    # "Pressure psia" (no parentheses) was read as Pa: r_alpha 5.8 mm instead of 0.84 um
    rows = "9.0432,0\n20,0.1\n100,0.5\n1000,0.9\n10000,1\n"
    bare = _write(tmp_path, "Pressure psia,Cumulative Intrusion (mL/g)\n" + rows, "bare.csv")
    with pytest.raises(ValueError, match="lowest pressure is 9.0432 Pa"):
        mp.read_mip_csv(bare)
    good = mp.read_mip_csv(bare, pressure_unit="psia")
    assert good.pressure[0] == pytest.approx(9.0432 * 6894.757293168, rel=1e-12)
    bom = tmp_path / "bom.csv"
    bom.write_bytes(("Pressure (psia)\tIntrusion\n" + rows.replace(",", "\t"))
                    .encode("utf-8-sig"))
    np.testing.assert_array_equal(mp.read_mip_csv(bom).pressure, good.pressure)


def test_missing_file_and_bad_arrays(tmp_path):
    with pytest.raises(ValueError, match="cannot read"):
        mp.read_mip_csv(tmp_path / "nope.csv")
    with pytest.raises(ValueError, match="same"):
        mp.fit_retention([1.0, 2.0, 3.0], [0.0, 0.5])
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        mp.fit_retention([1.0, 2.0, 3.0, 4.0], [0.0, 5.0, 10.0, 20.0])


def test_plot(tmp_path):
    p, f = _mip("linear", 0.01)
    fits = [mp.fit_retention(p, f, law=LAW[law]) for law in TRUE]
    ax = F.plot_retention_fits(fits)
    assert len(ax.lines) == 4
    ax.figure.savefig(tmp_path / "fits.png")


def test_a_law_is_named_by_its_class_and_the_old_strings_are_deprecated():
    p, f = _mip("van_genuchten")
    fit = mp.fit_retention(p, f, law=mp.VanGenuchten)
    assert fit.law is mp.VanGenuchten and isinstance(fit.retention, mp.VanGenuchten)
    with pytest.warns(DeprecationWarning, match="by its class"):
        old = mp.fit_retention(p, f, law="van_genuchten")
    assert old.law is fit.law and old.parameters == fit.parameters and old.rms == fit.rms
    with pytest.warns(DeprecationWarning):
        burdine = F.with_fitted_law(P.MONDI_CF, "brooks_corey_burdine")
    assert burdine == F.with_fitted_law(P.MONDI_CF, mp.BrooksCorey, permeability="burdine")
    assert burdine.retention.permeability == "burdine"
    assert F.with_fitted_law(P.MONDI_CF, None) == P.MONDI_CF
