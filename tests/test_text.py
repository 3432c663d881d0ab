"""Messages count and name things grammatically: "1 case", "after 1 step", "an Immersion"."""

import pytest

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.cli import main
from mol_paper.studies.paths import ParameterPathError, apply
from mol_paper.text import count, with_article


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
