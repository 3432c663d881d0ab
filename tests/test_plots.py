"""Figures say what they show: profiles at the final time and not at times the run did not
reach, the floors of the log p_c axis, the coating in ε_h profiles, labels inside the
figure, units of misfits, and which case a panel shows."""


import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest

import mol_paper as mp
from mol_paper import plots
from mol_paper import presets as P
from mol_paper.analysis import fitting
from mol_paper.analysis.measured import Measurement
from mol_paper.studies.sweep import output_times


@pytest.fixture(scope="module")
def coated():
    scene = mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW)
    return mp.simulate(scene, 0.3, t_eval=output_times(0.3, 10), mesh=mp.Mesh(16))


@pytest.fixture(scope="module")
def curl():
    scene = mp.CurlTest(mp.Sheet(P.MONDI_CF, P.COATING, "top"), P.ML4)
    return mp.simulate(scene, 0.5, t_eval=output_times(0.5, 10), mesh=mp.Mesh(20))


def _labels(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def test_profiles_show_the_final_time_and_say_which_times_were_not_reached(coated):
    ax = plots.plot_profiles(coated, [1e-3, 0.1, 1.0, 10.0])
    labels = _labels(ax)
    assert labels[-1] == "t = 0.3 s (final)" and len(labels) == 3
    assert "not reached (the run ends at 0.3 s): t = 1, 10 s" in ax.get_title()
    ax = plots.plot_profiles(coated, [1e-3, 0.3])        # the final time asked for: once
    assert _labels(ax)[-1] == "t = 0.3 s (final)" and len(_labels(ax)) == 2
    assert ax.get_title() == ""
    plt.close("all")


def test_capillary_pressure_axis_says_what_it_floors(coated):
    ax = plots.plot_capillary_pressure(coated, [1e-3, 1.0])
    # p_c = 0 at the bath faces and dry pores in the paper at early times
    assert np.any(coated.capillary_pressure[-1] < 1.0)
    title = ax.get_title()
    assert "p_c < 1 Pa (0 at a wetted face) drawn at 1 Pa" in title
    assert "dry pores (S_p = 0): p_c ≥ pc_max, drawn at pc_max" in title
    assert "not reached" in title and _labels(ax)[-1].endswith("(final)")
    plt.close("all")


def test_hygro_strain_profile_marks_the_coating_and_a_maximum_at_the_end(curl):
    ax = plots.plot_hygro_strain_profile(curl)
    labels = _labels(ax)
    assert "coating (does not swell)" in labels
    assert int(np.argmax(np.abs(curl.curvature))) == len(curl.t) - 1   # still curling
    assert "largest |κ| at the last output: it may still grow" in labels[0]
    plt.close("all")


def test_hygro_strain_profile_shades_a_coating_on_either_face():
    """The coating's span is shaded where it is: at z = 0 for a bottom-coated sheet, at
    the top for a top-coated one (the bottom-coated one is the mirror image)."""
    spans = {}
    for sides in ("top", "bottom"):
        scene = mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, sides), P.DW)
        sol = mp.simulate(scene, 0.05, t_eval=output_times(0.05, 5), mesh=mp.Mesh(16))
        ax = plots.plot_hygro_strain_profile(sol)
        (patch,) = ax.patches
        x = patch.get_path().transformed(patch.get_patch_transform()).vertices[:, 0]
        spans[sides] = np.array([x.min(), x.max()]) * 1e-6   # [m]
        plt.close("all")
    h, hp = mp.Sheet(P.MONDI_CF, P.COATING, "top").thickness, P.MONDI_CF.thickness
    np.testing.assert_allclose(spans["bottom"], [0.0, h - hp], rtol=0, atol=1e-12 * h)
    np.testing.assert_allclose(spans["top"], [hp, h], rtol=0, atol=1e-12 * h)


def test_retention_fit_labels_lie_inside_the_saved_figure(tmp_path):
    r = np.geomspace(0.01e-6, 10e-6, 40)
    c = 2 * fitting.MERCURY_SURFACE_TENSION * abs(np.cos(np.radians(130.0)))
    s = 1 / (1 + (1e-6 / r) ** 2.5) ** 0.6
    fit = mp.fit_retention(c / r, 1 - s, law=mp.VanGenuchten)
    ax = fitting.plot_retention_fits(fit)
    fig = ax.figure
    fig.savefig(tmp_path / "f.png")
    box = fig.bbox
    for label in (ax.xaxis.label, ax.yaxis.label):
        ext = label.get_window_extent(fig.canvas.get_renderer())
        assert ext.y0 >= box.y0 and ext.x0 >= box.x0, label.get_text()
    plt.close("all")


def test_measured_overlay_misfit_has_its_unit(curl):
    k = curl.t > 0
    data = Measurement(curl.t[k], curl.curvature[k] + 1.0, "curvature", "lab")
    ax = plots.plot_measured(curl, data)
    assert _labels(ax)[0] == "model (RMS misfit 1 1/m)"
    plt.close("all")


def test_transport_figures_name_the_case(coated, tmp_path, monkeypatch):
    titles = []
    save = matplotlib.figure.Figure.savefig

    def record(fig, path, **kw):
        titles.append(fig._suptitle.get_text() if fig._suptitle else "")
        return save(fig, path, **kw)
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", record)
    plots.save_transport_figures(coated, [1e-3, 0.1], tmp_path / "a.png", tmp_path / "b.png",
                                 "coated MondiCF")
    assert titles == ["coated MondiCF: saturation profiles",
                      "coated MondiCF: mean saturations and capillary pressure"]


def test_curl_example_says_its_strain_panel_is_the_coated_case(tmp_path, monkeypatch):
    import runpy
    from pathlib import Path
    titles = {}
    save = matplotlib.figure.Figure.savefig

    def record(fig, path, **kw):
        titles[Path(path).name] = [ax.get_title() for ax in fig.axes]
        return save(fig, path, **kw)
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", record)
    main = runpy.run_path(str(Path(__file__).parents[1] / "examples" / "curl_test.py"),
                          run_name="example")["main"]
    main(["--nodes", "20", "--t-end", "0.3", "--per-decade", "5", "--out-dir", str(tmp_path)])
    assert titles["fig6_10_curvature.png"][1] == "top-coated MondiCF: ε_h at the largest |κ|"
    assert "plain and top-coated" in titles["fig6_10_curvature.png"][0]


def test_summary_shows_the_final_profile(coated, tmp_path):
    fig = plots.summary(coated)   # default times 1e-3 … 1 s, the run ends at 0.3 s
    assert _labels(fig.axes[0])[-1] == "t = 0.3 s (final)"
    assert "not reached" in fig.axes[0].get_title()
    plt.close("all")


def test_one_composer_draws_the_three_composite_figures(coated, tmp_path):
    import matplotlib.pyplot as plt
    fig = plots.compose(coated, ["strain", "curvature"], path=tmp_path / "c.png")
    assert len(fig.axes) == 2 and (tmp_path / "c.png").stat().st_size > 0
    assert [ax.get_ylabel() for ax in fig.axes] == \
        [ax.get_ylabel() for ax in plots.summary(coated).axes[2:]]
    assert len(plots.overview(coated).axes) == 3
    plt.close("all")
    with pytest.raises(ValueError, match="'colour'"):
        plots.compose(coated, ["colour"])


def test_every_figure_function_saves_to_path(coated, tmp_path):
    """``path=`` saves the figure of every public plotting function (the axes-level
    ones too), so a panel is written the same way as a composed figure."""
    import inspect
    drawers = [n for n in plots.__all__ if n.startswith(("plot_", "overview", "summary",
                                                          "wicking_summary"))]
    assert [n for n in drawers if "path" not in inspect.signature(getattr(plots, n)).parameters
            ] == []
    strip = mp.simulate(mp.Wicking(P.MONDI_CF, P.DW, 0.005), 1.0, mesh=mp.Mesh(20))
    calls = {"wetted.png": lambda p: plots.plot_wetted_length(strip, path=p),
             "uptake.png": lambda p: plots.plot_uptake(strip, path=p),
             "strip.png": lambda p: plots.plot_strip_profiles(strip, path=p),
             "profiles.png": lambda p: plots.plot_profiles(coated, [0.1], path=p),
             "means.png": lambda p: plots.plot_mean_saturations(coated, path=p),
             "strain.svg": lambda p: plots.plot_strain(coated, path=p)}
    for name, draw in calls.items():
        ax = draw(tmp_path / name)
        assert isinstance(ax, matplotlib.axes.Axes) and (tmp_path / name).stat().st_size > 0
        plt.close("all")


def test_a_panel_of_the_other_kind_of_scene_is_refused(coated):
    """A sheet's panels (thickness, strain, curvature) on a strip and a strip's profile
    on a sheet are refused, naming the panel to use, instead of drawing mislabelled or
    empty axes."""
    strip = mp.simulate(mp.Wicking(P.MONDI_CF, P.DW, 0.005), 0.1, mesh=mp.Mesh(20))
    for draw, instead in ((lambda: plots.plot_profiles(strip, [0.05]), "plot_strip_profiles"),
                          (lambda: plots.plot_strain(strip), "plot_wetted_length"),
                          (lambda: plots.plot_curvature(strip), "plot_wetted_length"),
                          (lambda: plots.plot_hygro_strain_profile(strip), "plot_strip"),
                          (lambda: plots.plot_strip_profiles(coated), "plot_profiles")):
        with pytest.raises(ValueError, match=instead):
            draw()
    plt.close("all")
