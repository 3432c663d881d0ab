"""Options and parameter changes that would not enter the run are usage errors.

Each option of ``mol-paper run`` that matters only together with another one (or for
one scene kind) is refused, in one line with exit status 2, where the combination
would be ignored; so are parameter changes (``--set``, ``[base.set]``) that the scene
built from them would not read. Each case below ran silently before, unless noted.
"""

import pytest
from cli_helpers import SMALL, usage_error

from mol_paper.cli import main

BASE = """
[base]
scene = "immersion"
t_end = 0.02
nodes = 12
outputs_per_decade = 10
"""


def _study(tmp_path, text):
    path = tmp_path / "study.toml"
    path.write_text(text)
    return str(path)


# every option that applies only with another one (or to one scene kind), in each
# context where it would not apply: all but the first three (--coating-medium without
# coated sides) were refused already; they are listed to hold the whole set
DEPENDENT = [
    (["immersion", "--coating-medium", "Coating"], "--coating-medium applies to a coated "
     "sheet only, and without --coating top|bottom|both the sheet is uncoated"),
    (["curl", "--coating-medium", "Coating"], "--coating-medium applies to a coated sheet"),
    (["curl", "--coating", "none", "--coating-medium", "Coating"],
     "give --coating top|bottom|both, or leave --coating-medium out"),
    (["wicking", "--coating-medium", "Coating"], "--coating-medium applies to a coated "
     "sheet only: a wicking strip is one medium"),
    (["wicking", "--coating", "top"], "a wicking strip is one medium"),
    (["immersion", "--dose", "1e-6"], "--dose applies to the curl test only"),
    (["wicking", "--dose", "1e-6"], "--dose applies to the curl test only"),
    (["immersion", "--length", "0.02"], "--length applies to the wicking strip only"),
    (["curl", "--inclination", "90"], "--inclination applies to the wicking strip only"),
    (["curl", "--stop-at", "0.001"], "--stop-at applies to the wicking strip only"),
    (["curl", "--dt", "1e-4"], "--dt applies to --solver be only"),
    (["curl", "--solver", "be", "--rtol", "1e-4"], "--rtol applies to --solver ida only"),
    (["curl", "--solver", "be", "--atol", "1e-8"], "--atol applies to --solver ida only"),
]


@pytest.mark.parametrize("argv, fragment", DEPENDENT, ids=[" ".join(a) for a, _ in DEPENDENT])
def test_an_option_that_would_not_apply_is_a_usage_error(capsys, argv, fragment):
    usage_error(capsys, ["run", *argv, *SMALL], fragment)


def test_a_coating_medium_without_coated_sides_in_a_study_file(tmp_path, capsys):
    toml = _study(tmp_path, BASE + 'coating_medium = "Coating"\n[vary]\n'
                  '"paper.porosity" = [0.4]\n')
    usage_error(capsys, ["sweep", toml], "base.coating_medium applies to a coated sheet only",
           "give base.coating top|bottom|both")


def test_a_coating_medium_with_coated_sides_runs(capsys):
    assert main(["run", "immersion", "--coating", "top", "--coating-medium", "Coating",
                 *SMALL]) == 0
    assert "Immersion of MondiCF (coated: top)" in capsys.readouterr().out


# --set changes that the run would not read
IGNORED_SETS = [
    # a coating field on an uncoated base: refused before, now with how to coat it
    (["immersion", "--set", "coating.thickness=5e-6"],
     ["--set coating.thickness=5e-6: the base scene's sheet has no coating medium",
      "here: --coating top|bottom|both [--coating-medium NAME] coats the sheet"]),
    # a coating medium or field that no face carries in the end
    (["immersion", "--set", "coating=Coating"],
     ["--set coating=Coating: the sheet is uncoated (coated sides none)",
      "coat a face: --coating top|bottom|both, or set sheet.coated_sides"]),
    (["curl", "--coating", "both", "--set", "sheet.coated_sides=none", "--set",
      "coating.thickness=5e-6"], ["--set coating.thickness=5e-6: the sheet is uncoated"]),
    (["curl", "--coating", "both", "--set", "coating.thickness=5e-6", "--set",
      "coated_sides=none"], ["--set coating.thickness=5e-6: the sheet is uncoated"]),
    # a coating's fiber and swelling fields: a coating has no fibers
    (["curl", "--coating", "top", "--set", "coating.hygro_coefficient=0.25"],
     ["parameter 'coating.hygro_coefficient' does not enter: a coating layer has pores "
      "only"]),
    (["curl", "--coating", "top", "--set", "coating.fiber_diffusivity=1e-11"],
     ["'coating.fiber_diffusivity' does not enter"]),
    (["curl", "--coating", "top", "--set", "coating.chi_E=0.1"],
     ["'coating.chi_E' does not enter"]),
    # the liquid's density: gravity acts only along an inclined strip
    (["immersion", "--set", "liquid.density=1200"],
     ["'liquid.density' does not enter a scene through a sheet's thickness"]),
    (["wicking", "--set", "liquid.density=1200"],
     ["--set liquid.density=1200: the strip is horizontal (inclination 0°)",
      "incline it: --inclination ANGLE"]),
    # a strip's thickness: the 1-D flow runs along it
    (["wicking", "--set", "medium.thickness=1e-3"],
     ["'medium.thickness' does not enter a wicking strip", "the parameter length [m]"]),
    (["wicking", "--set", "paper.thickness=1e-3"],
     ["'paper.thickness' does not enter a wicking strip"]),
]


@pytest.mark.parametrize("argv, fragments", IGNORED_SETS,
                         ids=[" ".join(a) for a, _ in IGNORED_SETS])
def test_a_change_the_run_would_not_read_is_a_usage_error(capsys, argv, fragments):
    usage_error(capsys, ["run", *argv, *SMALL], *fragments)


@pytest.mark.parametrize("argv", [
    ["immersion", "--set", "coating=Coating", "--set", "sheet.coated_sides=top"],
    ["curl", "--coating", "both", "--set", "coating.thickness=5e-6"],
    ["curl", "--coating", "both", "--set", "sheet.coated_sides=none", "--set",
     "coating=none"],
    ["wicking", "--inclination", "90", "--set", "liquid.density=1200"],
    ["wicking", "--set", "liquid.density=1200", "--set", "inclination_deg=45"],
])
def test_the_same_changes_where_they_enter_run(capsys, argv):
    assert main(["run", *argv, *SMALL]) == 0, capsys.readouterr().err


def test_an_uncoated_sheets_coating_change_in_a_study_file(tmp_path, capsys):
    """[base.set] as --set; a [vary] coating field on an uncoated base names the way to a
    coating in study-file terms."""
    toml = _study(tmp_path, BASE + '[base.set]\n"coating" = "Coating"\n[vary]\n'
                  '"paper.porosity" = [0.4]\n')
    usage_error(capsys, ["sweep", toml], "base.set.\"coating\" = 'Coating': the sheet is "
           "uncoated", "coat a face: base.coating top|bottom|both")
    toml = _study(tmp_path, BASE + '[vary]\n"coating.thickness" = [5e-6]\n')
    usage_error(capsys, ["sweep", toml], "vary.coating.thickness: parameter 'coating.thickness': "
           "the base scene's sheet has no coating medium",
           "here: base.coating top|bottom|both [base.coating_medium NAME]")


def test_an_overflowing_dose_warns_in_one_line_and_runs(capsys):
    """A dose beyond what the sheet holds runs (the rest stays on the face) with a
    one-line DoseOverflowWarning, before the summary."""
    assert main(["run", "curl", "--dose", "1e-4", *SMALL]) == 0
    captured = capsys.readouterr()
    (line,) = captured.err.strip().splitlines()
    assert line.startswith("mol-paper: warning: DoseOverflowWarning: dose 'dose_absorbed' = "
                           "0.0001 m³/m² is more than the sheet can take up from its initial "
                           "state, 4.84e-05 m³/m²")
    assert "dose absorbed at –" in captured.out
