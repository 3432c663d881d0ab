"""Measured data: reading, deflection → curvature (eq. 4.2), misfit in log time, overlay."""

import math

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import plots
from mol_paper import presets as P
from mol_paper.analysis.measured import Measurement, deflection_to_curvature, misfit_span
from mol_paper.studies.sweep import output_times


@pytest.fixture(scope="module")
def curl():
    scene = mp.CurlTest(mp.Sheet(P.MONDI_CF), P.ML4)
    return mp.simulate(scene, 0.1, t_eval=output_times(0.1, 20), mesh=mp.Mesh(16))


def test_deflection_to_curvature():
    # small deflection: κ ≈ −2w/L²; a circle of radius R through the support and the
    # point (L, w) has 1/R = 2w/(L² + w²) exactly
    assert deflection_to_curvature(1e-6, 0.1) == pytest.approx(-2e-4, rel=1e-9)
    R = 0.05
    L, w = R * math.sin(0.7), R * (1 - math.cos(0.7))
    assert deflection_to_curvature(w, L) == pytest.approx(-1 / R, rel=1e-12)


def test_read_strain_percent_and_ms(tmp_path):
    f = tmp_path / "strain.csv"
    f.write_text("# immersion, MondiCF\ntime [ms],strain [%]\n0,0\n10,0.5\n100,1.5\n")
    with pytest.warns(mp.analysis.measured.MeasuredDataWarning, match=r"1 row with t <= 0 "
                      r"dropped \(line 3\)"):
        m = mp.read_measured(f)
    assert m.quantity == "strain" and m.name == "strain"
    np.testing.assert_allclose(m.t, [0.01, 0.1])            # t = 0 dropped (log time)
    np.testing.assert_allclose(m.values, [0.005, 0.015])


def test_read_deflection_with_L_column_or_argument(tmp_path):
    f = tmp_path / "w.csv"
    f.write_text("t,w [mm],L [mm]\n0.1,1,50\n1,2,50\n")
    m = mp.read_measured(f)
    assert m.quantity == "curvature"
    np.testing.assert_allclose(m.values, deflection_to_curvature([1e-3, 2e-3], 0.05))
    g = tmp_path / "w2.csv"
    g.write_text("t [s],deflection [m]\n0.1,0.001\n")
    assert mp.read_measured(g, L=0.05).values[0] == pytest.approx(m.values[0])
    with pytest.raises(ValueError, match="distance L"):
        mp.read_measured(g)


@pytest.mark.parametrize("text, match", [
    ("x,strain\n1,2\n", "no time column"), ("t,foo\n1,2\n", "no strain, curvature"),
    ("t,strain\n1,abc\n", ":2: column 'strain': 'abc' is not a number"),
    ("t [h],strain\n1,2\n", ":1: column 't \\[h\\]': unit 'h'"),
    ("t,strain,kappa\n1,2,3\n", "more than one"),
    ("t,strain\n2,1\n1,1\n", r":3: the times must increase"),
    ("t,strain\n1,1\n1,2\n", r":3: the times must increase .*\(t = 1.0 s after 1.0 s\)"),
    # malformed headers: the file, the line and the header
    ("# c\nt [s,strain\n1,2\n", r":2: the column header 't \[s' is malformed"),
    ("Time [s] (elapsed),strain\n1,2\n", r":1: the column header 'Time \[s\] \(elapsed\)'"),
    ("t (s],strain\n1,2\n", "malformed"), ("[s],strain\n1,2\n", "malformed"),
    # nan, inf, a missing cell, a decimal comma: the line
    ("t,strain\n1,1\n2,nan\n", r":3: column 'strain': 'nan' is not a finite number"),
    ("t,strain\n1,-inf\n", r":2: column 'strain': '-inf' is not a finite number"),
    ("t,strain\n1,1\n2,\n", r":3: column 'strain' is missing"),
    ("t,strain\n1,1\n2\n", r":3: column 'strain' is missing"),
    ("t;strain\n0,5;1\n", r":2: column 't': '0,5' is not a number; decimal commas"),
    # no time > 0: the real reason, not an empty Measurement
    ("t,strain\n-2,1\n-1,1\n0,1\n", r"no row has a time t > 0"),
    ("t,strain\n", "no data rows"),
    ("t,w [mm],L [mm]\n1,1,50\n2,1,0\n", r":3: L = 0.0 m must be positive")])
def test_bad_files_name_the_problem(tmp_path, text, match):
    f = tmp_path / "bad.csv"
    f.write_text(text)
    with pytest.raises(ValueError, match=match) as err:
        mp.read_measured(f)
    assert str(err.value).startswith(str(f))


@pytest.mark.parametrize("header, sep", [("t [s],strain", ","), ("t [s]\tstrain", "\t"),
                                         ("t [s];strain", ";"), ("t [s]; strain", ";")])
def test_read_measured_reads_the_delimiters_read_mip_csv_reads(tmp_path, header, sep):
    f = tmp_path / "d.csv"
    f.write_text(f"# a comment; with, delimiters\t\n{header}\n0.1{sep}0.001\n0.2{sep}0.002\n")
    m = mp.read_measured(f)
    np.testing.assert_array_equal(m.t, [0.1, 0.2])
    np.testing.assert_array_equal(m.values, [0.001, 0.002])


def test_a_trailing_delimiter_is_no_column(tmp_path):
    f = tmp_path / "trail.csv"
    f.write_text("t [s];strain;\n0.1;0.001;\n0.2;0.002;\n")
    np.testing.assert_array_equal(mp.read_measured(f).values, [0.001, 0.002])


def test_read_measured_skips_a_utf8_byte_order_mark(tmp_path):
    f = tmp_path / "bom.csv"
    f.write_bytes("t [s],strain [%]\r\n0.1,1\r\n".encode("utf-8-sig"))   # Excel's CSV UTF-8
    m = mp.read_measured(f)
    assert m.quantity == "strain" and m.values[0] == pytest.approx(0.01)


def test_read_measured_warns_how_many_rows_at_t_le_0_it_drops(tmp_path):
    f = tmp_path / "neg.csv"
    f.write_text("t,kappa\n-0.2,0\n-0.1,0\n0,0\n0.1,-1\n")
    with pytest.warns(mp.analysis.measured.MeasuredDataWarning,
                      match=r"3 rows with t <= 0 dropped \(lines 2, 3, 4\)"):
        m = mp.read_measured(f)
    np.testing.assert_array_equal(m.t, [0.1])


def test_a_zero_deflection_is_a_curvature_of_plus_zero(tmp_path):
    f = tmp_path / "w0.csv"
    f.write_text("t,w [mm],L [mm]\n0.1,0,50\n0.2,1,50\n")
    m = mp.read_measured(f)
    assert m.values[0] == 0.0 and math.copysign(1.0, m.values[0]) == 1.0   # not -0.0


def test_misfit_is_rms_uniform_in_log_time(curl):
    k = curl.t > 0
    exact = Measurement(curl.t[k], curl.curvature[k], "curvature")
    assert mp.misfit(curl, exact) < 1e-12
    # a constant offset c is an RMS misfit of c, however the samples are spaced
    t = np.concatenate([np.logspace(-4, -3, 40), [1e-2, 1e-1]])
    model = np.interp(np.log(t), np.log(curl.t[k]), curl.curvature[k])
    assert mp.misfit(curl, Measurement(t, model + 3.0, "curvature")) == pytest.approx(3.0)
    # an offset only in the sparsely sampled late decades counts by its share of log time
    late = t > 1e-3
    off = Measurement(t, model + 3.0 * late, "curvature")
    lt = np.log(t)
    w = np.zeros(len(t))
    w[:-1] += np.diff(lt) / 2
    w[1:] += np.diff(lt) / 2
    assert mp.misfit(curl, off) == pytest.approx(3.0 * math.sqrt(w[late].sum() / w.sum()))
    rel = mp.misfit(curl, Measurement(t, model + 3.0, "curvature"), relative=True)
    assert rel == pytest.approx(3.0 / np.max(np.abs(model + 3.0)))
    with pytest.raises(ValueError, match="measured times span"):
        mp.misfit(curl, Measurement(np.array([50.0]), np.array([1.0]), "strain"))
    with pytest.raises(ValueError, match="no measured time"):
        mp.misfit(curl, Measurement(np.array([50.0]), np.array([1.0]), "strain"),
                  t_range="overlap")


def test_misfit_refuses_data_beyond_the_run_unless_a_span_is_chosen(curl):
    # data to 10× the run's end: a short run must not score on its own span silently
    k = curl.t > 0
    t = np.geomspace(curl.t[k][0], 10 * curl.t[-1], 30)
    late = np.interp(np.log(t), np.log(curl.t[k]), curl.curvature[k])
    data = Measurement(t, late + 5.0 * (t > curl.t[-1]), "curvature")
    with pytest.raises(ValueError, match=r"measured times span .* but the model covers"):
        mp.misfit(curl, data)
    lo, hi = misfit_span(curl, data)
    assert (lo, hi) == (t[0], curl.t[-1])
    # the part the run covers matches exactly; the explicit span is the same as "overlap"
    assert mp.misfit(curl, data, t_range="overlap") < 1e-12
    assert mp.misfit(curl, data, t_range=(lo, hi)) == mp.misfit(curl, data, t_range="overlap")
    with pytest.raises(ValueError, match="not within the model"):
        mp.misfit(curl, data, t_range=(lo, 2 * hi))
    with pytest.raises(ValueError, match="t_range"):
        mp.misfit(curl, data, t_range="all")


def test_overlay_legend_names_the_span_scored(curl):
    k = curl.t > 0
    t = np.geomspace(curl.t[k][0], 10 * curl.t[-1], 30)
    data = Measurement(t, np.ones(30), "strain", "lab")
    ax = plots.plot_measured(curl, data)
    label = ax.get_legend().get_texts()[0].get_text()
    assert f"over {t[0]:.3g}–{curl.t[-1]:.3g} s only" in label


def test_read_measured_refuses_L_given_twice(tmp_path):
    f = tmp_path / "w.csv"
    f.write_text("t [s],w [mm],L [mm]\n0.1,0.1,50\n1,0.2,50\n")
    with pytest.raises(ValueError, match="has an 'L' column and L = 0.05 was given"):
        mp.read_measured(f, L=0.05)
    assert mp.read_measured(f).values[1] == pytest.approx(-2 * 0.2e-3 / (0.05**2 + 0.2e-3**2))


def test_overlay_plot(curl, tmp_path):
    k = curl.t > 0
    data = Measurement(curl.t[k][::10], 1.05 * curl.strain[k][::10], "strain", "lab")
    ax = plots.plot_measured({"ML4": curl}, data, path=tmp_path / "o.png")
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[0].startswith("ML4 (RMS misfit") and labels[1] == "lab"
    assert (tmp_path / "o.png").stat().st_size > 10_000


def test_misfit_refuses_a_strip_which_has_no_strain_or_curvature():
    """A strip's strain and curvature are nan: scoring them would give "RMS misfit nan"
    without a reason, so misfit (and the overlay that prints it) refuses."""
    strip = mp.simulate(mp.Wicking(P.MONDI_CF, P.DW, 0.005), 1.0, mesh=mp.Mesh(20))
    data = Measurement(np.array([0.1, 0.5, 1.0]), np.zeros(3), "curvature")
    with pytest.raises(ValueError, match="Wicking has no curvature"):
        mp.misfit(strip, data)
    with pytest.raises(ValueError, match="Wicking has no curvature"):
        plots.plot_measured(strip, data)
