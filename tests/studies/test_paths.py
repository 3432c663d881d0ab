"""One parameter-path grammar for sweeps, calibration and the command line."""

import dataclasses

import numpy as np
import pytest

import mol_paper as mp
from mol_paper.analysis.calibration import with_parameters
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
