"""Messages count and name things grammatically: "1 case", "after 1 step", "an Immersion"."""

import pytest

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.cli import main
from mol_paper.studies.paths import ParameterPathError, apply
from mol_paper.text import brief, count, with_article


def test_count_and_article():
    assert [count(n, "step") for n in (0, 1, 2)] == ["0 steps", "1 step", "2 steps"]
    assert count(1, "output time") == "1 output time"
    assert count(3, "matrix", "matrices") == "3 matrices"
    assert with_article("Immersion") == "an Immersion"
    assert with_article("CurlTest") == "a CurlTest"


def test_a_one_case_study_and_a_field_another_scene_has(tmp_path, capsys):
    study = tmp_path / "one.toml"
    study.write_text('[base]\nscene = "immersion"\nt_end = 0.02\nnodes = 12\n'
                     "outputs_per_decade = 10\n[vary]\n'paper.porosity' = [0.4]\n"
                     "[study]\nworkers = 1\n")
    assert main(["sweep", str(study)]) == 0
    assert "one.toml: 1 case of Immersion (" in capsys.readouterr().out
    with pytest.raises(ParameterPathError, match="does not apply to an Immersion scene"):
        apply(mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW), {"dose": 1e-6})


def test_a_newton_failure_counts_one_iteration():
    """Backward Euler with one Newton iteration allowed fails in its first step: "in 1
    iteration", "after 0 steps"."""
    scene = mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW)
    with pytest.raises(mp.SolverError) as err:
        mp.simulate(scene, 1e-2, mesh=mp.Mesh(12),
                    solver=mp.BackwardEuler(dt=1e-3, max_newton=1))
    assert "Newton did not converge in 1 iteration" in str(err.value), err.value
    assert "after 0 steps" in str(err.value)


@pytest.mark.parametrize("make, message", [
    (lambda: mp.Wicking(mp.Sheet(P.MONDI_CF), P.DW, 0.05),
     "Wicking.medium = Sheet must be a Medium"),
    (lambda: mp.Immersion(mp.Sheet(P.MONDI_CF), P.MONDI_CF),
     "Immersion.liquid = Medium 'MondiCF' must be a Liquid"),
    (lambda: mp.Immersion(P.MONDI_CF, P.DW), "Immersion.sheet = Medium 'MondiCF' must be a Sheet"),
    (lambda: mp.sweep(mp.Sheet(P.MONDI_CF), {"paper.porosity": [0.4]}, t_end=1.0),
     "base = Sheet is not an Immersion, CurlTest, Scene or Wicking"),
    (lambda: apply(mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW), {"liquid": P.MONDI_CF}),
     "unknown liquid Medium 'MondiCF'; known: DW, ML1, ML2, ML3, ML4"),
])
def test_a_wrong_object_is_named_by_its_type_not_its_repr(make, message):
    """A Medium or Sheet in the wrong place is named by type and name in one short line
    (the message held the whole repr, ~400 characters of fields)."""
    with pytest.raises(ValueError) as err:
        make()
    assert str(err.value) == message


def test_brief():
    assert brief(P.MONDI_CF) == "Medium 'MondiCF'" and brief(mp.Sheet(P.MONDI_CF)) == "Sheet"
    assert brief("Milk") == "'Milk'" and brief(None) == "None" and brief(1.5) == "1.5"
    assert brief(list(range(100))).endswith("…") and len(brief(list(range(100)))) == 60
