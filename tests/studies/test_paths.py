"""One parameter-path grammar for sweeps, calibration and the command line."""

import dataclasses

import numpy as np
import pytest

import mol_paper as mp
from mol_paper.analysis.calibration import with_parameters
from mol_paper.analysis.fitting import with_fitted_law
from mol_paper.cli import main
from mol_paper.problem import presets as P
from mol_paper.studies.paths import ParameterPathError, apply, apply_path, read_path

BC_PAPER = dataclasses.replace(P.MONDI_CF, retention=mp.BrooksCorey(2e-6, 1.1))
BC = mp.Immersion(mp.Sheet(BC_PAPER), P.DW)
LINEAR = mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW)


def test_a_retention_law_field_is_one_path_for_sweep_calibrate_and_apply():
    expected = mp.Immersion(mp.Sheet(dataclasses.replace(
        BC_PAPER, retention=mp.BrooksCorey(2e-6, 1.5))), P.DW)
    assert apply(BC, {"paper.retention.lambda_": 1.5})[0] == expected
    assert apply(BC, {"paper.retention.lambda_": "1.5"})[0] == expected   # text → float
    assert with_parameters(BC, {"paper.retention.lambda_": 1.5}) == expected
    assert read_path(expected, "paper.retention.lambda_") == 1.5
    mesh, t = mp.Mesh(16), np.geomspace(1e-4, 0.05, 8)
    study = mp.sweep(BC, {"paper.retention.lambda_": [1.5]}, t_end=0.05, t_eval=t,
                     mesh=mesh, quantities=["t_penetration", "strain_final"], workers=1)
    assert study.failed == [] and study.parameters == ("paper.retention.lambda_",)
    direct = mp.simulate(expected, 0.05, t_eval=t, mesh=mesh)
    assert study[0].quantities["strain_final"] == direct.strain[-1]


def test_a_law_path_on_a_linear_law_medium_is_refused_by_name():
    with pytest.raises(ParameterPathError, match="paper.retention.lambda_"):
        apply(LINEAR, {"paper.retention.lambda_": 1.5})
    with pytest.raises(ParameterPathError, match="paper.retention.lambda_"):
        with_parameters(LINEAR, {"paper.retention.lambda_": 1.5})


def test_the_command_line_set_reads_the_same_grammar(capsys):
    # the presets have the linear law: the path is understood and refused for it
    assert main(["run", "immersion", "--t-end", "0.01", "--nodes", "12",
                 "--set", "paper.retention.lambda_=1.5"]) == 2
    err = capsys.readouterr().err
    assert "--set paper.retention.lambda_=1.5" in err and "None" in err
    assert "at most one dot" not in err


def test_scene_fields_are_reached_bare_or_as_scene_fields():
    curl = mp.CurlTest(mp.Sheet(P.MONDI_CF), P.ML4)
    assert apply_path(curl, "dose", 5e-6) == apply_path(curl, "scene.dose", 5e-6) \
        == dataclasses.replace(curl, dose=5e-6)
    assert with_parameters(curl, {"scene.dose": 5e-6}).dose == 5e-6
    assert read_path(curl, "scene.dose") == curl.dose == read_path(curl, "dose")
    with pytest.raises(ParameterPathError, match="run setting"):
        apply_path(curl, "mesh.n_nodes", 40)


# ---------------------------------------------------------------- a wicking strip's medium

WICK = mp.Wicking(P.MONDI_CF, P.DW, 0.05)
BC_TABLE = '{kind = "BrooksCorey", bubbling_pressure = 3e4, lambda_ = 0.9}'


@pytest.mark.parametrize("path", ["paper.retention", "medium.retention"])
@pytest.mark.parametrize("value, law", [
    ("BrooksCorey", with_fitted_law(P.MONDI_CF, mp.BrooksCorey).retention),
    ("vangenuchten", with_fitted_law(P.MONDI_CF, mp.VanGenuchten).retention),
    ("linear", None),
    (BC_TABLE, mp.BrooksCorey(lambda_=0.9, bubbling_pressure=3e4)),
])
def test_a_wicking_strips_retention_law_reads_the_sheets_grammar(path, value, law):
    """``medium.retention`` (also ``paper.retention``) of a strip takes the law names and
    tables a sheet's ``paper.retention`` takes, and gives the same law."""
    got = apply_path(WICK, path, value)
    assert got == dataclasses.replace(WICK, medium=dataclasses.replace(
        P.MONDI_CF, retention=law))
    assert got.medium == apply_path(LINEAR, "paper.retention", value).sheet.paper


def test_a_sweep_of_a_strips_retention_law_runs_every_case():
    t = np.geomspace(1e-4, 0.02, 6)
    study = mp.sweep(WICK, {"medium.retention": ["linear", "BrooksCorey", "VanGenuchten"]},
                     t_end=0.02, t_eval=t, mesh=mp.Mesh(12), quantities=["uptake_final"],
                     workers=1)
    assert study.failed == []
    uptake = [case.quantities["uptake_final"] for case in study]
    assert len(set(uptake)) == 3 and all(u > 0 for u in uptake)


@pytest.mark.parametrize("scene, path", [(WICK, "medium.permeability"),
                                         (WICK, "paper.permeability"),
                                         (LINEAR, "paper.permeability"),
                                         (LINEAR, "coating.permeability")])
def test_text_for_a_number_field_whose_default_is_none_is_a_number(scene, path):
    """A ``float | None`` field at None (no current value to take the type from) reads
    text as a number, or ``none``; other text is refused as not a number."""
    got = apply_path(scene, path, "1e-13")
    medium = got.medium if hasattr(got, "medium") else getattr(got.sheet, path.split(".")[0])
    assert medium.permeability == 1e-13
    assert got == apply_path(scene, path, 1e-13)
    assert apply_path(got, path, "None") == scene
    with pytest.raises(ValueError, match="'abc' is not a number"):
        apply_path(scene, path, "abc")


def test_text_for_an_optional_law_field_is_a_number():
    law = mp.VanGenuchten(alpha=2e-5, n=2.5)   # air_entry_pressure: None
    scene = mp.Immersion(mp.Sheet(dataclasses.replace(P.MONDI_CF, retention=law)), P.DW)
    got = apply_path(scene, "paper.retention.air_entry_pressure", "5e3")
    assert got.sheet.paper.retention == dataclasses.replace(law, air_entry_pressure=5e3)
    assert isinstance(got.sheet.paper.retention.air_entry_pressure, float)
    got = apply_path(scene, "paper.retention.air_entry_pressure", 5000)   # int → float
    assert isinstance(got.sheet.paper.retention.air_entry_pressure, float)


@pytest.mark.parametrize("text, stop", [("0.001", 0.001), ("0.001,0.3", (0.001, 0.3)),
                                        ("(0.001, 0.3)", (0.001, 0.3)), ("none", None)])
def test_stop_at_text_is_a_position_or_a_pair(text, stop):
    assert apply_path(WICK, "stop_at", text).stop_at == mp.Wicking(
        P.MONDI_CF, P.DW, 0.05, stop_at=stop).stop_at


def test_coated_sides_on_an_uncoated_sheet_asks_for_a_coating_layer():
    scene = mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW)
    with pytest.raises(ValueError, match="'sheet.coated_sides'.*needs a coating layer.*"
                                         "parameter coating = a preset, Coating"):
        apply(scene, {"sheet.coated_sides": "top"})
    coated, *_ = apply(scene, {"coating": "Coating", "sheet.coated_sides": "top"})
    assert coated.sheet.coated_sides == "top" and coated.sheet.coating == P.COATING
    assert apply(scene, {"coated_sides": "none"})[0] == scene


@pytest.mark.parametrize("scene, path, value, fragment", [
    (LINEAR, "coating.hygro_coefficient", 0.25, "a coating layer has pores only"),
    (LINEAR, "coating.fiber_capacity", 0.1, "a coating layer has pores only"),
    (LINEAR, "coating.fiber_diffusivity", 1e-11, "a coating layer has pores only"),
    (LINEAR, "coating.fiber_half_thickness", 1e-6, "a coating layer has pores only"),
    (LINEAR, "coating.chi_E", 0.1, "a coating layer has pores only"),
    (LINEAR, "liquid.density", 1200.0, "does not enter a scene through a sheet's thickness"),
    (mp.CurlTest(mp.Sheet(P.MONDI_CF), P.ML4), "liquid.density", 1200.0,
     "the density acts only along an inclined wicking strip"),
    (mp.Wicking(P.MONDI_CF, P.DW, 0.05), "medium.thickness", 1e-3,
     "does not enter a wicking strip"),
    (mp.Wicking(P.MONDI_CF, P.DW, 0.05), "paper.thickness", 1e-3,
     "over its length (the parameter length [m])"),
])
def test_a_path_whose_value_would_never_enter_is_refused(scene, path, value, fragment):
    """Set and then ignored before (a sweep over such a path ran identical cases): these
    values can never reach the model of that scene, whatever else is changed."""
    with pytest.raises(ParameterPathError, match=rf"parameter '{path}' does not enter") as e:
        apply(scene, {path: value})
    assert fragment in str(e.value)


def test_the_paths_next_to_the_refused_ones_still_apply():
    strip = mp.Wicking(P.MONDI_CF, P.DW, 0.05, inclination_deg=90.0)
    assert apply(strip, {"liquid.density": 1200.0})[0].liquid.density == 1200.0
    assert apply(strip, {"medium.porosity": 0.5})[0].medium.porosity == 0.5
    assert apply(LINEAR, {"coating.elastic_modulus": 1e7})[0].sheet.coating.elastic_modulus \
        == 1e7
    assert apply(LINEAR, {"paper.hygro_coefficient": 0.3})[0].sheet.paper.hygro_coefficient \
        == 0.3


def test_a_coating_field_on_an_uncoated_sheet_says_how_to_give_a_coating():
    with pytest.raises(ParameterPathError, match="the base scene's sheet has no coating "
                       r"medium to change: give one first \(the parameter coating = a "
                       "preset, Coating, or a Medium, and sheet.coated_sides\\)"):
        apply(mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW), {"coating.thickness": 5e-6})


@pytest.mark.parametrize("changes", [
    {"coating.thickness": 5e-6, "coating": "Coating"},
    {"paper.porosity": 0.3, "paper": "MondiNF", "liquid.viscosity": 1e-2, "liquid": "DW"},
    {"paper.retention.lambda_": 2.0, "paper.retention": "BrooksCorey", "paper.r_min": 5e-8,
     "paper": "MondiNF"},
    {"initial.pore_saturation.coating": 0.4, "initial": "dry",
     "initial.pore_saturation": 0.2},
    {"coating": "none", "coated_sides": "none"},
])
def test_a_case_means_the_same_in_any_key_order(changes):
    """Whole objects first, then their fields, a retention law after its medium's other
    fields (fitted to the medium it ends up on): every order of the keys gives one scene."""
    import itertools
    results = {apply(LINEAR, dict(order))[0]
               for order in itertools.permutations(changes.items())}
    assert len(results) == 1
    (scene,) = results
    for path, value in changes.items():   # each field change is in the scene
        if "." in path and isinstance(value, float) and path != "initial.pore_saturation":
            assert read_path(scene, path) == value
    if "initial" in changes:   # the uniform value, then one layer's over it
        assert scene.initial.pore_saturation == {"paper": 0.2, "coating": 0.4}


def test_the_retention_law_is_fitted_to_the_medium_it_ends_up_on():
    scene, *_ = apply(LINEAR, {"paper.retention": "BrooksCorey", "paper.r_min": 5e-8})
    fitted = with_fitted_law(dataclasses.replace(P.MONDI_CF, r_min=5e-8), mp.BrooksCorey)
    assert scene.sheet.paper.retention == fitted.retention


@pytest.mark.parametrize("changes", [{"dose": 1e-6, "scene.dose": 2e-6},
                                     {"coated_sides": "top", "sheet.coated_sides": "both"}])
def test_two_spellings_of_one_parameter_are_refused(changes):
    with pytest.raises(ParameterPathError, match="name the same parameter"):
        apply(mp.CurlTest(LINEAR.sheet, P.ML4), changes)
