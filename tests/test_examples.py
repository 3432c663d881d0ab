"""Every example script runs (on coarse meshes and short times), with one number pinned each."""

import math
import runpy
import tomllib
from pathlib import Path

import pytest

from mol_paper.cli import main as cli_main

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _main(name):
    return runpy.run_path(str(EXAMPLES / name), run_name="example")["main"]


def test_every_example_is_tested():
    tested = {"immersion.py", "curl_test.py", "coating_study.py", "liquid_study.py",
              "measured_overlay.py", "wicking.py"}
    assert {p.name for p in EXAMPLES.glob("*.py")} == tested


def test_immersion_figures_6_1_to_6_5(tmp_path):
    sols = _main("immersion.py")(["--nodes", "12", "--t-end", "0.3", "--per-decade", "10",
                                  "--out-dir", str(tmp_path)])
    assert len(list(tmp_path.glob("fig6_*.png"))) == 5
    fs = {k: s.mean_fiber_saturation()[-1] for k, s in sols.items()}
    # plain S_f(0.3 s): 0.6079 on 200 nodes; these 12 nodes 1.3e-3 above
    assert fs["plain"] == pytest.approx(0.6079, rel=3e-3) and fs["coated"] < fs["plain"]


def test_curl_test_figures_6_6_to_6_10(tmp_path):
    sols = _main("curl_test.py")(["--nodes", "24", "--t-end", "0.3", "--per-decade", "10",
                                  "--out-dir", str(tmp_path)])
    assert len(list(tmp_path.glob("fig6_*.png"))) == 5
    # the dose time 0.02413 s on 200 nodes (docs/validation.md); these 24 nodes 0.9 % early
    assert sols["plain"].events["dose_absorbed"] == pytest.approx(0.02413, rel=0.02)
    assert sols["plain"].curvature.min() < 0          # the printed top swells: downward curl


def test_wicking_strips(tmp_path):
    sols = _main("wicking.py")(["--nodes", "40", "--length", "0.01", "--lateral-stop",
                                "0.005", "--klemm-time", "20", "--out-dir", str(tmp_path)])
    assert {p.name for p in tmp_path.glob("*.png")} == {"wicking_hf135.png",
                                                          "wicking_klemm.png"}
    # the front's √t law: 4 cm in 58.22 s (200 nodes, the printed number of the default
    # run) gives 0.5 cm in 0.9097 s; these 40 nodes on 1 cm: 0.9198 s (+1.1 %)
    assert sols["hf135"].events["front_reached"] == pytest.approx(58.22 / 64, rel=0.03)
    assert 0.0 < sols["klemm"].front_position()[-1] < 0.01


def test_coating_study_figure_6_11(tmp_path):
    study = _main("coating_study.py")(
        ["--nodes", "12", "--t-end", "0.05", "--thickness", "3e-6", "5e-6",
         "--contact-angle", "0", "60", "--workers", "2", "--out-dir", str(tmp_path)])
    t = study.column("t_penetration")
    assert len(study) == 4 and not study.failed and all(math.isfinite(x) for x in t)
    assert t[0] < t[1] < t[3] and t[0] < t[2]
    # 3 µm at 0°: 0.002511 s on 200 nodes; these 12 nodes 1.1 % late
    assert t[0] == pytest.approx(0.002511, rel=0.025)
    assert (tmp_path / "fig6_11_coating_study.png").exists()
    assert (tmp_path / "coating_study.csv").read_text().count("\n") == 5


def test_liquid_study_figure_6_12(tmp_path):
    pytest.importorskip("xarray")
    study = _main("liquid_study.py")(["--nodes", "12", "--t-end", "0.2", "--liquids", "DW",
                                      "ML1", "--workers", "1", "--out-dir", str(tmp_path)])
    s = study.column("strain_final")
    assert s[1] < s[0]                 # viscous, low surface tension ML1 swells later
    # DW strain at 0.2 s: 0.001840 on 200 nodes; these 12 nodes 4.4 % above
    assert s[0] == pytest.approx(0.001840, rel=0.1)
    assert (tmp_path / "fig6_12_liquids.png").exists()


def test_measured_overlay(tmp_path):
    misfits = _main("measured_overlay.py")(["--nodes", "24", "--t-end", "1",
                                            "--out-dir", str(tmp_path)])
    assert set(misfits) == {"ML4", "ML1"} and all(math.isfinite(m) for m in misfits.values())
    # the ML4 model against its own synthetic data (3 % noise): 1.431 1/m on 200 nodes,
    # 7 % more on these 24; ML1's parameters miss their data by 71 1/m
    assert misfits["ML4"] == pytest.approx(1.431, rel=0.15)
    assert (tmp_path / "measured_overlay.png").exists()


def test_study_toml_runs_from_the_command_line(tmp_path, capsys):
    text = (EXAMPLES / "study.toml").read_text()
    doc = tomllib.loads(text)
    assert set(doc["vary"]) == {"coating.thickness", "coating.contact_angle_deg"}
    assert len(doc["vary"]["coating.thickness"]) * len(doc["vary"]["coating.contact_angle_deg"]) \
        == 15
    small = (text.replace("t_end = 1.0", "t_end = 0.05").replace("nodes = 100", "nodes = 12")
             .replace("[5e-6, 10e-6, 15e-6]", "[3e-6]").replace("[0, 20, 40, 60, 80]", "[0, 60]"))
    (tmp_path / "out").mkdir()   # folders are not created
    (tmp_path / "study.toml").write_text(small + "workers = 1\n")
    assert cli_main(["sweep", str(tmp_path / "study.toml")]) == 0
    assert "2 ok, 0 failed" in capsys.readouterr().out
    assert (tmp_path / "out" / "fig6_11_study.png").exists()
