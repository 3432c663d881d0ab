"""The mol-paper command line: run, sweep, presets; one-line errors with status 2."""

import dataclasses
import json
import re
import shutil
import subprocess
import sys
from importlib.metadata import entry_points

import numpy as np
import pytest
from cli_helpers import SMALL, usage_error

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.fitting import with_fitted_law
from mol_paper.cli import main
from mol_paper.studies.sweep import output_times


def test_console_script_is_declared():
    eps = entry_points(group="console_scripts")
    assert any(ep.name == "mol-paper" and ep.value == "mol_paper.cli:main" for ep in eps)


def test_help_on_every_command(capsys):
    for argv in ([], ["run"], ["sweep"], ["presets"]):
        with pytest.raises(SystemExit) as e:
            main([*argv, "--help"])
        assert e.value.code == 0
        assert "usage: mol-paper" in capsys.readouterr().out


def test_presets_lists_media_liquids_and_quantities(capsys):
    assert main(["presets"]) == 0
    out = capsys.readouterr().out
    for word in ("MondiCF", "MondiNF", "Coating", "porosity", "0.4518", "ML4", "0.0705",
                 "t_penetration"):
        assert word in out


def test_presets_tables_have_units_and_aligned_columns(capsys):
    from mol_paper.problem.parameters import MEDIUM_UNITS
    main(["presets"])
    media, liquids, quantities = (b.splitlines()[1:] for b in
                                  capsys.readouterr().out.split("\n\n"))

    def ends_at(line, end):   # a cell ends at column `end`
        return line[end - 1] != " " and (len(line) == end or line[end] == " ")

    def starts_at(line, start):
        return line[start] != " " and line[start - 1] == " "
    liquid_columns = ["viscosity [Pa s]", "surface_tension [N/m]"]
    for table, numbers in ((media, media[0].split()[2:]), (liquids, liquid_columns)):
        for name in numbers:
            end = table[0].index(name) + len(name)
            assert all(ends_at(line, end) for line in table), (name, table)
    start = quantities[0].index("meaning")
    assert all(starts_at(line, start) for line in quantities)
    units = {line.split()[0]: line.split()[1] for line in media[1:]
             if line.split()[0] in MEDIUM_UNITS}
    assert units == MEDIUM_UNITS
    assert units["contact_angle_deg"] == "°" and units["fiber_diffusivity"] == "m²/s"


def test_run_curl_saves_netcdf_csv_and_figure(tmp_path, capsys):
    pytest.importorskip("xarray")
    nc, png = tmp_path / "r.nc", tmp_path / "r.png"
    argv = ["run", "curl", "--paper", "MondiCF", "--coating", "top", "--liquid", "ML4",
            "--dose", "8.7e-6", "--set", "coating.thickness=5e-6", "--rtol", "1e-4", *SMALL]
    assert main([*argv, "--out", str(nc), "--plot", str(png)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("CurlTest of MondiCF (coated: top) in ML4") and "steps" in out
    assert "dose absorbed at" in out
    sol = mp.load(nc)
    assert sol.scene.sheet.coating.thickness == 5e-6 and sol.scene.dose == 8.7e-6
    assert sol.settings["mesh"]["n_nodes"] == 12 and png.stat().st_size > 10_000
    csv = tmp_path / "r.csv"
    assert main([*argv, "--out", str(csv)]) == 0
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    np.testing.assert_allclose(data[:, -1], sol.curvature, rtol=1e-9, atol=1e-12)


def test_run_a_bottom_coated_curl_test(tmp_path, capsys):
    """``--coating bottom`` puts the coating on the bottom face (z = 0), the dose on the
    uncoated top: the run the Python API gives, which curls down (κ < 0), where its
    mirror image, the top-coated sheet dosed on the bottom, curls up."""
    pytest.importorskip("xarray")
    nc = tmp_path / "b.nc"
    assert main(["run", "curl", "--coating", "bottom", *SMALL, "--out", str(nc)]) == 0
    assert capsys.readouterr().out.startswith("CurlTest of MondiCF (coated: bottom) in ML4")
    got = mp.load(nc)
    expected = _api_run(mp.CurlTest(mp.Sheet(P.MONDI_CF, P.COATING, "bottom"), P.ML4))
    assert got.scene == expected.scene
    assert [r for r, _ in got.scene.sheet.layers] == ["coating", "paper"]
    np.testing.assert_array_equal(got.pore_saturation, expected.pore_saturation)
    mirror = _api_run(mp.CurlTest(TOP, P.ML4, face="bottom"))
    assert got.curvature[-1] < 0 < mirror.curvature[-1]


def test_run_backward_euler(capsys):
    assert main(["run", "immersion", "--solver", "be", "--dt", "1e-3", *SMALL]) == 0
    out = capsys.readouterr().out
    assert "Immersion of MondiCF (uncoated) in DW" in out
    assert "dose" not in out       # an immersion has no dose time to report


@pytest.mark.parametrize("argv, fragments", [
    (["run", "curl", "--set", "paper.porositty=0.5"], ["--set", "paper.porositty"]),
    (["run", "curl", "--set", "porosity"], ["--set", "PATH=VALUE"]),
    (["run", "curl", "--liquid", "Milk"], ["--liquid", "Milk"]),
    (["run", "immersion", "--dose", "1e-6"], ["--dose", "curl test only"]),
    (["run", "curl", "--rtol", "1e-3", "--solver", "be"], ["--rtol"]),
    (["run", "curl", "--dt", "1e-3"], ["--dt"]),
    (["run", "curl", "--nodes", "x"], ["--nodes"]),
    (["run", "curl", "--nodes", "2"], ["n_nodes"]),
    (["run", "curl", "--t-end", "-1"], ["--t-end"]),
    (["run", "curl", "--out", "r.txt"], ["--out", ".nc"]),
    (["run", "curl", "--set", "coating.thickness=1e-5"], ["coating"]),
    (["run", "splash"], ["splash"]),
    (["sweep"], ["study"]),
    (["frobnicate"], ["frobnicate"]),
])
def test_command_line_errors_are_one_line_with_status_2(capsys, argv, fragments):
    usage_error(capsys, argv, *fragments)


def _study(tmp_path, text):
    path = tmp_path / "study.toml"
    path.write_text(text)
    return str(path)


BASE = """
[base]
scene = "immersion"
coating = "both"
t_end = 0.02
nodes = 12
outputs_per_decade = 10
"""


def test_sweep_from_toml(tmp_path, capsys):
    toml = _study(tmp_path, BASE + """
[base.set]
"coating.thickness" = 5e-6

[vary]
"coating.contact_angle_deg" = [0, 60]

[study]
quantities = ["t_penetration"]
out = "res/s.jsonl"
csv = "res/s.csv"
workers = 1
""")
    (tmp_path / "res").mkdir()
    assert main(["sweep", toml]) == 0
    out = capsys.readouterr().out
    assert "2 cases of Immersion" in out and "2 ok, 0 failed" in out
    rows = [json.loads(x) for x in (tmp_path / "res" / "s.jsonl").read_text().splitlines()]
    assert [r["parameters"] for r in rows] == [{"coating.contact_angle_deg": 0},
                                              {"coating.contact_angle_deg": 60}]
    t = [r["quantities"]["t_penetration"] for r in rows]
    assert 0 < t[0] < t[1]
    assert (tmp_path / "res" / "s.csv").read_text().startswith("case,coating.contact_angle_deg")
    assert main(["sweep", toml]) == 0                        # resumed: nothing to run
    assert len((tmp_path / "res" / "s.jsonl").read_text().splitlines()) == 2
    assert "2 ok, 0 failed (2 read from the results file, 0 run now)" in \
        capsys.readouterr().out


def test_the_summary_counts_the_wall_time_of_failed_cases(tmp_path, capsys):
    """The total is the sum of the cases' wall times in the results file, failed ones
    too (it counted only the ok ones: "0.0 s" when every case failed)."""
    toml = _study(tmp_path, BASE + """
[vary]
"solver.max_steps" = [2, 3]

[study]
quantities = ["t_penetration"]
workers = 1
""")
    assert main(["sweep", toml]) == 1
    line = next(x for x in capsys.readouterr().out.splitlines() if "wall time total" in x)
    assert line.startswith("  0 ok, 2 failed; ")
    rows = [json.loads(x) for x in (tmp_path / "study.jsonl").read_text().splitlines()]
    total = sum(r["wall_time"] for r in rows)
    assert total > 0 and line.endswith(f"case wall time total {total:.3g} s")


def test_a_value_listed_twice_in_vary_is_a_usage_error(tmp_path, capsys):
    toml = _study(tmp_path, BASE + "[vary]\n'paper.porosity' = [0.5, 0.5]\n")
    usage_error(capsys, ["sweep", toml], "[vary]: parameter 'paper.porosity' lists 0.5 twice")
    assert not (tmp_path / "study.jsonl").exists()


def test_a_whole_medium_after_its_field_does_not_undo_it(tmp_path, capsys):
    """``--set`` and ``[vary]`` apply a whole medium before its fields, as ``sweep``
    does: ``--set coating.thickness=5e-6 --set coating=Coating`` is a 5 µm coating
    (applied in the order given the preset put 15 µm back: paper wet at 0.07995 s
    instead of 0.008497 s), and a [vary] case of MondiNF with porosity 0.3 has that
    porosity."""
    run = ["run", "immersion", "--coating", "both", "--nodes", "12", "--t-end", "0.2",
           "--outputs-per-decade", "10"]

    def line(*items):
        assert main(run + [x for item in items for x in ("--set", item)]) == 0
        return capsys.readouterr().out.split(": ", 1)[1].rsplit(";", 1)[0]   # no wall time
    thin = line("coating.thickness=5e-6")
    assert line("coating.thickness=5e-6", "coating=Coating") == thin
    assert line("coating=Coating", "coating.thickness=5e-6") == thin
    assert line() != thin and "paper wets at 0.008497 s" in thin
    toml = _study(tmp_path, """
[base]
t_end = 0.02
nodes = 12
outputs_per_decade = 10

[vary]
"paper.porosity" = [0.3, 0.6]
"paper" = ["MondiNF"]

[study]
quantities = ["strain_final"]
workers = 1
""")
    assert main(["sweep", toml, "--quiet"]) == 0
    rows = [json.loads(x) for x in (tmp_path / "study.jsonl").read_text().splitlines()]
    for row, porosity in zip(rows, (0.3, 0.6), strict=True):
        sol = mp.simulate(mp.Immersion(mp.Sheet(dataclasses.replace(P.MONDI_NF,
                                                                    porosity=porosity)), P.DW),
                          0.02, t_eval=output_times(0.02, 10), mesh=mp.Mesh(12))
        assert row["quantities"]["strain_final"] == sol.strain[-1]


def test_a_results_file_of_another_study_names_the_command_line_way_out(tmp_path, capsys):
    """The refusal to resume from another study's results file names --no-resume and
    study.out, not the Python API's resume=False, and that --no-resume discards the
    other study's cases."""
    vary = "[vary]\n'paper.porosity' = [0.4]\n[study]\nworkers = 1\n"
    assert main(["sweep", _study(tmp_path, BASE + vary), "--quiet"]) == 0
    other = _study(tmp_path, BASE.replace("t_end = 0.02", "t_end = 0.03") + vary)
    err = usage_error(capsys, ["sweep", other, "--quiet"], "holds cases of a different study",
                 "use another file (study.out), or --no-resume (study.resume = false), "
                 "which discards the 1 case in it")
    assert "resume=False" not in err
    assert main(["sweep", other, "--quiet", "--no-resume"]) == 0


def test_ctrl_c_says_what_is_kept_only_for_a_sweep(tmp_path, capsys, monkeypatch):
    """Interrupted: status 130; a sweep's message says its finished cases are kept, a
    single run's says only that it was interrupted."""
    import mol_paper.studies.sweep as sweep_module

    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt
    monkeypatch.setattr(mp, "simulate", interrupt)
    monkeypatch.setattr(sweep_module, "sweep", interrupt)
    assert main(["run", "curl", *SMALL]) == 130
    assert capsys.readouterr().err.strip() == "mol-paper: interrupted"
    toml = _study(tmp_path, BASE + "[vary]\n'paper.porosity' = [0.4]\n")
    assert main(["sweep", toml, "--quiet"]) == 130
    assert capsys.readouterr().err.strip() == (
        "mol-paper: interrupted (finished cases are kept in the results file)")


def test_sweep_quiet_prints_errors_only(tmp_path, capsys):
    # case 1 fails (3 solver steps): its line goes to stderr, nothing else is printed
    toml = _study(tmp_path, BASE + """
[vary]
"paper.porosity" = [0.4, 0.5]
"solver.max_steps" = [500000, 3]

[study]
mode = "zip"
quantities = ["t_penetration"]
csv = "s.csv"
workers = 1
""")
    main(["sweep", toml, "--quiet"])
    captured = capsys.readouterr()
    assert captured.out == ""
    err = captured.err.splitlines()
    assert len(err) == 1 and err[0].startswith("  failed case 1") and "SolverError" in err[0]
    assert (tmp_path / "s.csv").exists()


def test_sweep_refuses_output_folders_that_do_not_exist(tmp_path, capsys):
    toml = _study(tmp_path, BASE + """
[vary]
"paper.porosity" = [0.4]

[study]
out = "no/such/s.jsonl"
""")
    usage_error(capsys, ["sweep", toml], "study.out", "does not exist")
    assert not (tmp_path / "no").exists()


@pytest.mark.parametrize("text, fragments", [
    (BASE + "nodez = 3\n[vary]\n'paper.porosity' = [0.4]\n", ["base.nodez"]),
    (BASE + "[vary]\n'paper.porosity' = [0.4]\n[study]\nworker = 2\n", ["study.worker"]),
    (BASE + "[vary]\n'paper.porositty' = [0.4]\n", ["vary.paper.porositty"]),
    (BASE + "[vary]\n'paper.porosity' = 0.4\n", ["vary.paper.porosity", "list"]),
    (BASE + "[vary]\n", ["[vary]"]),
    (BASE + "[vary]\n'paper.porosity' = [0.4]\n[study]\nquantities = ['tpen']\n",
     ["study.quantities", "tpen"]),
    (BASE + "[vary]\n'paper.porosity' = [0.4]\n[study]\nmode = 'grid'\n", ["study.mode"]),
    (BASE.replace('"immersion"', '"curl"') + "liquid = 'X'\n[vary]\n'dose' = [1e-5]\n",
     ["base.liquid"]),
    (BASE + "[vary]\n'paper.porosity' = [0.4]\n[extra]\n", ["extra"]),
    (BASE + "[vary]\n'paper.porosity' = [0.4]\n[study]\nresume = 3\n",
     ["study.resume", "true or false"]),
    (BASE + "[vary]\n'paper.porosity' = [0.4]\n[study]\nresume = 'perhaps'\n",
     ["study.resume"]),
    (BASE + "[vary]\n'paper.porosity' = [0.4]\n[study]\nplot = 'f.xyz'\n",
     ["study.plot", ".xyz"]),
    (BASE + "[vary]\n'paper.porosity' = [0.4]\n[study]\ncsv = 'nope/t.csv'\n",
     ["study.csv", "does not exist"]),
    # the results file holds JSON lines, the table CSV: names that say otherwise, or
    # one file for both (the table overwrote the results; the next run failed), refused
    (BASE + "[vary]\n'paper.porosity' = [0.4]\n[study]\nout = 'r.csv'\n",
     ["study.out", "'.csv'", "use .jsonl"]),
    (BASE + "[vary]\n'paper.porosity' = [0.4]\n[study]\ncsv = 't.nc'\n",
     ["study.csv", "'.nc'", "use .csv"]),
    (BASE + "[vary]\n'paper.porosity' = [0.4]\n[study]\nout = 's.csv'\ncsv = 's.csv'\n",
     ["study.out and study.csv are the same file 's.csv'"]),
    ("[base\nx=1", ["not valid TOML"]),
])
def test_study_file_errors_name_the_key(tmp_path, capsys, text, fragments):
    usage_error(capsys, ["sweep", _study(tmp_path, text)], *fragments)


def test_missing_study_file(capsys, tmp_path):
    usage_error(capsys, ["sweep", str(tmp_path / "nope.toml")], "no such file")


def test_real_console_script_exit_status():
    exe = shutil.which("mol-paper")
    cmd = [exe] if exe else [sys.executable, "-m", "mol_paper.cli"]
    p = subprocess.run([*cmd, "run", "curl", "--liquid", "Milk"], capture_output=True,
                       text=True, timeout=60)
    assert p.returncode == 2 and p.stdout == ""
    assert p.stderr.strip().splitlines() == [
        "mol-paper: error: --liquid: unknown liquid 'Milk'; known: DW, ML1, ML2, ML3, ML4"]


# ---------------------------------------------------------------- every parameter path

def _small_times():
    from mol_paper.studies.sweep import output_times
    return output_times(0.02, 10)


R = dataclasses.replace
PLAIN, BOTH, TOP = (mp.Sheet(P.MONDI_CF), mp.Sheet(P.MONDI_CF, P.COATING, "both"),
                    mp.Sheet(P.MONDI_CF, P.COATING, "top"))
IMM, CURL = mp.Immersion(PLAIN, P.DW), mp.CurlTest(PLAIN, P.ML4)
MESH12 = mp.Mesh(12)

# family → (CLI args, TOML [base] keys, --set items, the run the Python API gives:
#           (scene, mesh, solver, options))
PATH_CASES = {
    "paper.<field>": (["immersion"], {}, ["paper.porosity=0.5"],
                      (mp.Immersion(mp.Sheet(R(P.MONDI_CF, porosity=0.5)), P.DW),)),
    "coating.<field>": (["immersion", "--coating", "both"], {"coating": "both"},
                        ["coating.thickness=5e-6"],
                        (mp.Immersion(R(BOTH, coating=R(P.COATING, thickness=5e-6)), P.DW),)),
    "liquid.<field>": (["immersion"], {}, ["liquid.viscosity=2e-3"],
                       (mp.Immersion(PLAIN, R(P.DW, viscosity=2e-3)),)),
    "paper": (["curl"], {"scene": "curl"}, ["paper=MondiNF"],
              (mp.CurlTest(mp.Sheet(P.MONDI_NF), P.ML4),)),
    "coating": (["curl", "--coating", "top"], {"scene": "curl", "coating": "top"},
                ["sheet.coated_sides=none", "coating=none"], (CURL,)),
    "liquid": (["curl"], {"scene": "curl"}, ["liquid=ML1"], (mp.CurlTest(PLAIN, P.ML1),)),
    "sheet.coated_sides": (["immersion", "--coating", "both"], {"coating": "both"},
                           ["sheet.coated_sides=top"], (mp.Immersion(TOP, P.DW),)),
    "dose": (["curl"], {"scene": "curl"}, ["dose=3e-6"],
             (mp.CurlTest(PLAIN, P.ML4, dose=3e-6),)),
    "face": (["curl"], {"scene": "curl"}, ["face=bottom"],
             (mp.CurlTest(PLAIN, P.ML4, face="bottom"),)),
    "exploit_symmetry": (["immersion"], {}, ["exploit_symmetry=No"],
                         (mp.Immersion(PLAIN, P.DW, exploit_symmetry=False),)),
    "medium.<field>": (["wicking"], {"scene": "wicking"}, ["medium.porosity=0.5"],
                       (mp.Wicking(R(P.MONDI_CF, porosity=0.5), P.DW, 0.05),)),
    "length": (["wicking"], {"scene": "wicking"}, ["length=0.02"],
               (mp.Wicking(P.MONDI_CF, P.DW, 0.02),)),
    "inclination_deg": (["wicking"], {"scene": "wicking"}, ["inclination_deg=90"],
                        (mp.Wicking(P.MONDI_CF, P.DW, 0.05, 90.0),)),
    # inside the first cell, which the wetted end fills at once: the run stops at t = 0
    "stop_at": (["wicking"], {"scene": "wicking"}, ["stop_at=1e-4"],
                (mp.Wicking(P.MONDI_CF, P.DW, 0.05, stop_at=1e-4),)),
    "mesh.<field>": (["immersion"], {}, ["mesh.grading=0.5"],
                     (IMM, mp.Mesh(12, grading=0.5))),
    "solver.<field>": (["curl"], {"scene": "curl"}, ["solver.rtol=1e-6"],
                       (CURL, MESH12, mp.IDA(rtol=1e-6))),
    "options.<field>": (["immersion"], {}, ["options.exchange=weak_form"],
                        (IMM, MESH12, mp.IDA(), mp.TransportOptions(exchange="weak_form"))),
    # a law by its class name (fitted to the linear law), then one of its fields
    "paper.retention": (["immersion"], {}, ["paper.retention=BrooksCorey",
                                            "paper.retention.lambda_=2"],
                        (mp.Immersion(mp.Sheet(R(P.MONDI_CF, retention=R(
                            with_fitted_law(P.MONDI_CF, mp.BrooksCorey).retention,
                            lambda_=2.0))), P.DW),)),
    "initial.<field>": (["curl"], {"scene": "curl"}, ["initial.fiber_saturation=0.3"],
                        (mp.CurlTest(PLAIN, P.ML4,
                                     initial=mp.InitialState(fiber_saturation=0.3)),)),
}


def _api_run(scene, mesh=MESH12, solver=None, options=None):
    return mp.simulate(scene, 0.02, t_eval=_small_times(), mesh=mesh, solver=solver,
                       options=options)


def test_every_path_family_the_help_lists_has_a_case():
    from mol_paper.studies.paths import PATH_FAMILIES
    assert set(PATH_CASES) == set(PATH_FAMILIES)
    with pytest.raises(SystemExit):
        main(["run", "--help"])


@pytest.mark.parametrize("family", list(PATH_CASES))
def test_every_parameter_path_reaches_the_run(tmp_path, capsys, family):
    """--set PATH=VALUE and a TOML [base] set = {PATH = "VALUE"} give the run the Python
    API gives for that change (scene, settings and fields alike), and it differs from
    the unchanged run."""
    pytest.importorskip("xarray")
    cli, base_keys, items, api = PATH_CASES[family]
    expected = _api_run(*api)
    unchanged = mp.load(_cli_run(tmp_path / "u.nc", cli, []))
    got = mp.load(_cli_run(tmp_path / "r.nc", cli, items))
    assert got.scene == expected.scene and got.settings == expected.settings
    for name in ("t", "z", "pore_saturation", "fiber_saturation", "absorbed_volume"):
        np.testing.assert_array_equal(getattr(got, name), getattr(expected, name))
    assert (got.scene != unchanged.scene or got.settings != unchanged.settings)
    assert got.pore_saturation.shape != unchanged.pore_saturation.shape or not np.array_equal(
        got.pore_saturation, unchanged.pore_saturation)
    # the same change as a TOML [base] set table
    table = ", ".join(f'"{k}" = {_toml_value(v)}' for k, v in (i.split("=", 1) for i in items))
    base = "".join(f'{k} = "{v}"\n' for k, v in base_keys.items())
    toml = _study(tmp_path, f"""[base]
{base}t_end = 0.02
nodes = 12
outputs_per_decade = 10
set = {{{table}}}
[vary]
"solver.max_wall_time" = [600.0]
[study]
quantities = ["mass_balance", "strain_final", "t_dose_absorbed", "t_penetration"]
workers = 1
""")
    assert main(["sweep", toml, "--quiet"]) == 0, capsys.readouterr()
    row = json.loads((tmp_path / "study.jsonl").read_text())
    got_q = {k: np.nan if v is None else v for k, v in row["quantities"].items()}
    assert got_q == pytest.approx(mp.quantities.evaluate(expected, got_q), rel=0, abs=0,
                                  nan_ok=True)


def _toml_value(text):
    """A TOML number where the text is one, else a TOML string."""
    try:
        float(text)
        return text
    except ValueError:
        return f'"{text}"'


def _cli_run(path, cli, items):
    argv = ["run", *cli, *SMALL, "--out", str(path)]
    for item in items:
        argv += ["--set", item]
    assert main(argv) == 0
    return path


# ---------------------------------------------------------------- failures: early, one line

@pytest.mark.parametrize("argv, line", [
    (["--nodes", "2"], "--nodes: Mesh.n_nodes = 2 must be an integer ≥ 4"),
    (["--nodes", "0"], "--nodes: Mesh.n_nodes = 0 must be an integer ≥ 4"),
    (["--grading", "-0.5"],
     "--grading: Mesh.grading = -0.5 is outside the allowed range [0, 1)"),
    (["--rtol", "1"], "--rtol: IDA.rtol = 1.0 is outside the allowed range [1e-14, 0.01]"),
    (["--atol", "0"], "--atol: IDA.atol = 0.0 is outside the allowed range (0, 0.01]"),
    (["--solver", "be", "--dt", "0"],
     "--dt: BackwardEuler.dt = 0.0 must be a positive finite step [s]"),
    (["--set", "paper.porosity=abc"], "--set paper.porosity=abc: 'abc' is not a number"),
    (["--set", "mesh.n_nodes=12.5"], "--set mesh.n_nodes=12.5: '12.5' is not an integer"),
    (["--t-end", "inf"], "--t-end = inf must be finite"),
    (["--t-end", "0"], "--t-end = 0.0 must be > 0"),
    (["--dose", "-1"],
     "--dose: Dose.volume = -1.0 must be a positive finite volume per area [m³/m²]"),
    (["--out", "x.h5"], "--out 'x.h5': unknown file type '.h5'; give one of .nc, .csv"),
])
def test_messages_name_the_option_typed_and_the_real_constraint(capsys, argv, line):
    err = usage_error(capsys, ["run", "curl", *argv])
    assert err == f"mol-paper: error: {line}"


def test_toml_messages_name_the_key(tmp_path, capsys):
    toml = _study(tmp_path, BASE.replace("nodes = 12", "nodes = 2")
                  + "[vary]\n'paper.porosity' = [0.4]\n")
    assert usage_error(capsys, ["sweep", toml]) == (
        "mol-paper: error: base.nodes: Mesh.n_nodes = 2 must be an integer ≥ 4")
    toml = _study(tmp_path, BASE + 'set = {"paper.porosity" = "abc"}\n'
                  "[vary]\n'paper.porosity' = [0.4]\n")
    assert usage_error(capsys, ["sweep", toml]) == (
        "mol-paper: error: base.set.\"paper.porosity\" = 'abc': 'abc' is not a number")


@pytest.mark.parametrize("argv, fragments", [
    (["--dose", "1e-9"], ["--dose: dose 'dose_absorbed' = 1e-09", "smaller than",
                          "refine the mesh"]),
    (["--plot", "x.foo"], ["--plot 'x.foo': unknown file type '.foo'", ".png", ".pdf"]),
    (["--plot", "fig"], ["--plot 'fig': no file type (the name has no suffix); give one "
                          "of", ".png"]),
    (["--out", "/nonexistent/dir/x.nc"], ["--out", "folder '/nonexistent/dir' does not exist"]),
    (["--plot", "/nonexistent/dir/x.png"], ["--plot", "does not exist"]),
])
def test_bad_inputs_and_outputs_fail_before_the_run(capsys, argv, fragments):
    """One line, status 2, and nothing run (no summary line printed)."""
    assert main(["run", "curl", *SMALL, *argv]) == 2
    cap = capsys.readouterr()
    assert cap.out == "" and len(cap.err.strip().splitlines()) == 1
    assert "Traceback" not in cap.err
    for f in fragments:
        assert f in cap.err, cap.err


def test_upper_case_suffixes_are_accepted(tmp_path, capsys):
    out, fig = tmp_path / "R.CSV", tmp_path / "F.PNG"
    assert main(["run", "curl", *SMALL, "--out", str(out), "--plot", str(fig)]) == 0
    assert out.read_text().startswith("t [s],") and fig.stat().st_size > 10_000


def test_a_mesh_too_large_for_the_memory_is_refused_before_the_run(monkeypatch, capsys):
    """The dense Jacobian template of IDA's analytic band Jacobian (8 n² bytes for IDA's
    n = unknowns + a deficit per node and per fiber; the 100 000-node curl test's 200 001
    unknowns alone need 298 GiB) and the outputs, against the
    available memory: refused by simulate itself, so the Python API is protected too."""
    import importlib
    sim = importlib.import_module("mol_paper.simulate")   # (mp.simulate is the function)
    n = 200_001   # unknowns of a 100 000-node plain curl test
    assert sim.memory_estimate(mp.IDA(), n, 0, 0) / 2**30 == pytest.approx(298.0, abs=0.1)
    assert sim.memory_estimate(mp.IDA(jacobian="difference"), n, 0, 0) == 0.0
    assert sim.memory_estimate(mp.BackwardEuler(), n, 10, 100) == 8.0 * 10 * (n + 800)
    avail = sim.available_memory()
    assert avail is None or avail > 0
    monkeypatch.setattr(sim, "available_memory", lambda: 50e6)   # 50 MB left
    assert sim.memory_estimate(mp.IDA(), n, 0, 0, 100_000) / 2**30 == pytest.approx(
        8.0 * 300_001**2 / 2**30)
    with pytest.raises(ValueError, match=r"Mesh.n_nodes = 3000 needs about 1.09 GiB "
                       r"\(6001 unknowns, 62 outputs, a dense 12001² Jacobian template "
                       r"\(the unknowns and a deficit per node and per fiber\)\), "
                       r"more than the 0.0466 GiB of memory available now; at most about "
                       r"(\d+) nodes fit") as err:
        mp.simulate(CURL, 0.01, mesh=mp.Mesh(3000))
    n_fit = int(re.search(r"about (\d+) nodes fit", str(err.value)).group(1))
    # the stated limit: that mesh fits (2 unknowns per node + 1, a position per node,
    # 2 deficits per node)
    assert sim.memory_estimate(mp.IDA(), 2 * n_fit + 1, 62, n_fit, 2 * n_fit) <= 50e6
    assert sim.memory_estimate(mp.IDA(), 2 * n_fit + 41, 62, n_fit + 20,
                               2 * n_fit + 40) > 50e6
    mp.simulate(CURL, 0.01, mesh=mp.Mesh(12), solver=mp.IDA(jacobian="difference"))
    with pytest.raises(ValueError, match=r"^t_eval: 300000 output times need about 0.2\d GiB "
                       r".* at most about \d{5} output times fit on this mesh$"):
        mp.simulate(CURL, 1.0, mesh=mp.Mesh(12), t_eval=np.linspace(0.0, 1.0, 300_000))
    usage_error(capsys, ["run", "curl", *SMALL, "--outputs-per-decade", "100000"],
           "--outputs-per-decade: t_eval: ")
    err = usage_error(capsys, ["run", "curl", "--nodes", "3000"], "--nodes: Mesh.n_nodes = 3000")
    assert "nodes fit" in err


def test_warnings_are_one_line(capsys):
    """The modulus floor (χ_f beyond χ_E) is reported as one line, without a source path."""
    assert main(["run", "immersion", *SMALL, "--set", "paper.chi_E=0.001"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(
        "mol-paper: warning: ModulusFloorWarning: MondiCF: the fiber moisture content")
    assert ".py" not in err[0]


def test_a_sweep_with_a_failed_case_exits_1(tmp_path, capsys):
    # case 1 fails in the solver (3 steps allowed)
    toml = _study(tmp_path, BASE + """
[vary]
"solver.max_steps" = [500000, 3]
[study]
quantities = ["t_penetration"]
workers = 1
""")
    assert main(["sweep", toml]) == 1
    captured = capsys.readouterr()
    assert "1 ok, 1 failed" in captured.out and "failed case 1" in captured.err
    with pytest.raises(SystemExit):
        main(["sweep", "--help"])
    assert "1 at least one case failed" in " ".join(capsys.readouterr().out.split())


# ---------------------------------------------------------------- booleans, curl, nodes

@pytest.mark.parametrize("text, whole", [("no", True), ("FALSE", True), ("0", True),
                                         ("Yes", False), ("true", False), ("1", False)])
def test_boolean_text_on_the_command_line(tmp_path, capsys, text, whole):
    pytest.importorskip("xarray")
    argv = ["run", "immersion", *SMALL, "--set", f"exploit_symmetry={text}"]
    assert main([*argv, "--out", str(tmp_path / "r.nc")]) == 0
    out = capsys.readouterr().out
    assert ("on the half sheet" in out) is not whole
    sol = mp.load(tmp_path / "r.nc")
    assert sol.scene.exploit_symmetry is (not whole)
    assert len(sol.z) == (12 if whole else 23)


def test_boolean_text_in_toml(tmp_path, capsys):
    toml = _study(tmp_path, BASE + """
[vary]
exploit_symmetry = ["no", true]
[study]
quantities = ["strain_final"]
workers = 1
resume = "no"
""")
    assert main(["sweep", toml]) == 0
    assert "2 ok, 0 failed" in capsys.readouterr().out
    rows = [json.loads(x) for x in (tmp_path / "study.jsonl").read_text().splitlines()]
    by = {r["parameters"]["exploit_symmetry"]: r for r in rows}
    assert by["no"]["status"] == by[True]["status"] == "ok"
    # the whole thickness and its mirrored half agree to the solver's tolerance
    assert by["no"]["quantities"]["strain_final"] == pytest.approx(
        by[True]["quantities"]["strain_final"], rel=1e-3)
    # text that is no boolean is refused before anything runs
    bad = _study(tmp_path, BASE + '[vary]\nexploit_symmetry = ["no", "maybe"]\n')
    usage_error(capsys, ["sweep", bad], 'vary."exploit_symmetry" = \'maybe\'', "not a boolean")


def test_curl_summary_gives_the_signed_extreme_and_a_symmetric_scene_zero(capsys):
    assert main(["run", "curl", *SMALL]) == 0
    out = capsys.readouterr().out
    assert "κ extreme -" in out and "12 mesh nodes:" in out   # swollen top: κ < 0
    assert main(["run", "immersion", *SMALL]) == 0
    out = capsys.readouterr().out
    assert "curvature 0 (mirror-symmetric scene)" in out and "κ" not in out
    assert "12 mesh nodes on the half sheet, mirrored to 23 output points" in out


@pytest.mark.parametrize("argv_tail, study_line, name", [
    (["--workers=0"], "", "--workers = 0"),
    (["--workers", "-3"], "workers = 2\n", "--workers = -3"),
    ([], "workers = 0\n", "study.workers = 0"),
])
def test_sweep_worker_count_below_one_is_refused_naming_the_option_as_typed(
        tmp_path, capsys, argv_tail, study_line, name):
    # 0 is not "all cores" (that is: leave study.workers out); nothing runs or prints
    toml = _study(tmp_path, BASE + "[vary]\n'paper.porosity' = [0.4]\n[study]\n" + study_line)
    err = usage_error(capsys, ["sweep", toml, *argv_tail], name, "must be > 0")
    assert "--workers" not in err or name.startswith("--workers")
    assert not (tmp_path / "study.jsonl").exists()


def test_a_kink_too_sharp_for_ida_is_a_usage_error_naming_the_change(tmp_path, capsys):
    """kink_smoothing below IDA's sharpest (0.003) is refused before anything runs, as
    other out-of-range values are (status 2): on the command line naming the --set change
    and offering --solver be, in a study file naming the key (base or vary) and offering
    base.solver = "be" (a study's cases all failed with status 1 before); the Python
    message keeps solver=BackwardEuler(...)."""
    err = usage_error(capsys, ["run", "immersion", "--set", "options.kink_smoothing=0.001"],
                 "is below 0.003", "or --solver be,")
    assert err.startswith("mol-paper: error: --set options.kink_smoothing=0.001: "
                          "TransportOptions.kink_smoothing = 0.001 is below"), err
    assert "BackwardEuler" not in err
    base = _study(tmp_path, BASE + 'set = {"options.kink_smoothing" = 0.001}\n'
                  "[vary]\n'paper.porosity' = [0.4]\n")
    usage_error(capsys, ["sweep", base], 'base.set."options.kink_smoothing" = 0.001: ',
           'or base.solver = "be",')
    vary = _study(tmp_path, BASE + "[vary]\n'options.kink_smoothing' = [0.1, 0.001]\n")
    usage_error(capsys, ["sweep", vary], 'vary."options.kink_smoothing" = 0.001: ')
    assert not (tmp_path / "study.jsonl").exists()
    with pytest.raises(ValueError, match=r"or solver=BackwardEuler\(\.\.\.\),"):
        mp.simulate(CURL, 1e-3, options=mp.TransportOptions(kink_smoothing=0.001))


@pytest.mark.parametrize("vary, fragments", [
    ("'paper.porsity' = [0.4]", ["vary.paper.porsity", "unknown parameter"]),
    ("'paper.porosity' = [0.4, 1.4]", ['vary."paper.porosity" = 1.4', "porosity", "(0.0, 1.0)"]),
    ("'coating.contact_angle_deg' = [0, 95]", ['vary."coating.contact_angle_deg" = 95']),
])
def test_sweep_bad_vary_is_one_line_before_the_header_or_any_run(tmp_path, capsys,
                                                                 vary, fragments):
    toml = _study(tmp_path, BASE + f"[vary]\n{vary}\n[study]\nworkers = 1\n")
    assert main(["sweep", toml]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""                                   # no header
    err = captured.err.strip()
    assert len(err.splitlines()) == 1 and all(f in err for f in fragments), err
    assert not (tmp_path / "study.jsonl").exists()


def test_the_memory_numbers_of_the_cli_page(monkeypatch):
    """docs/cli.md, "Memory": a plain curl test at 100 000 nodes needs 8 × 400 001² bytes =
    1192 GiB; with 23 GiB available the default IDA fits about 13 800 nodes (50 outputs
    per decade to 10 s). Exact arithmetic of the estimate: the tolerances are the page's
    rounding."""
    import importlib
    sim = importlib.import_module("mol_paper.simulate")   # (mp.simulate is the function)
    from mol_paper.integrate import default_output_times
    assert sim.memory_estimate(mp.IDA(), 200_001, 0, 0, 200_000) / 2**30 == pytest.approx(
        1192.0, abs=0.5)
    monkeypatch.setattr(sim, "available_memory", lambda: 23 * 2**30)
    with pytest.raises(ValueError, match=r"at most about (\d+) nodes fit") as err:
        mp.simulate(CURL, 10.0, mesh=mp.Mesh(100_000), t_eval=default_output_times(10.0, 50))
    fit = int(re.search(r"about (\d+) nodes fit", str(err.value)).group(1))
    assert fit == pytest.approx(13_800, abs=50)


def test_output_count_is_checked_against_memory_before_the_times_are_built(
        capsys, monkeypatch):
    # `--outputs-per-decade 100000000` once built all the times (t_end 10 s: 6e8, ~5 GiB)
    # before refusing them
    import importlib

    import mol_paper.studies.sweep as sw
    sim = importlib.import_module("mol_paper.simulate")   # (mp.simulate is the function)
    from mol_paper.integrate import default_output_times, output_count
    for t_end, per_decade in ((10.0, 50), (0.02, 10), (1e-3, 7), (1e-9, 1)):
        assert output_count(t_end, per_decade) == len(default_output_times(t_end, per_decade))
    monkeypatch.setattr(sim, "available_memory", lambda: 50e6)   # 50 MB left

    def no_grid(*a, **k):
        raise AssertionError("output times built before the memory check")
    monkeypatch.setattr(sw, "output_times", no_grid)
    err = usage_error(capsys, ["run", "curl", *SMALL, "--outputs-per-decade", "100000000"],
                 # 0, then 1e8 × log10(0.02 s / 1e-5 s) + 1 times
                 "--outputs-per-decade: t_eval: 330103002 output times need about")
    assert "output times fit on this mesh" in err
    usage_error(capsys, ["run", "curl", *SMALL, "--set", "mesh.n_nodes=3000"],
           "--set mesh.n_nodes=3000: Mesh.n_nodes = 3000 needs about", "nodes fit")


# ---------------------------------------------------------------- retention laws

def test_a_law_given_by_its_fields_on_the_command_line_and_in_toml(tmp_path, capsys):
    """``--set 'paper.retention={kind = "VanGenuchten", …}'`` (a TOML inline table, the
    layout of a saved scene) and the same table in a study file's [base.set] give the
    Python API's run; [vary] can compare laws by name."""
    pytest.importorskip("xarray")
    law = mp.VanGenuchten(alpha=2e-5, n=2.5, l=1.0)
    table = '{kind = "VanGenuchten", alpha = 2e-5, n = 2.5, l = 1.0}'
    expected = _api_run(mp.Immersion(mp.Sheet(R(P.MONDI_CF, retention=law)), P.DW))
    got = mp.load(_cli_run(tmp_path / "r.nc", ["immersion"], [f"paper.retention={table}"]))
    assert got.scene == expected.scene
    np.testing.assert_array_equal(got.absorbed_volume, expected.absorbed_volume)
    toml = _study(tmp_path, BASE.replace('coating = "both"\n', "") + f"""
[base.set]
"paper.retention" = {table}

[vary]
"paper.retention.n" = [2.5, 3.0]

[study]
quantities = ["t_penetration"]
workers = 1
""")
    assert main(["sweep", toml, "--quiet"]) == 0, capsys.readouterr()
    rows = [json.loads(x) for x in (tmp_path / "study.jsonl").read_text().splitlines()]
    assert rows[0]["quantities"]["t_penetration"] == pytest.approx(
        mp.quantities.evaluate(expected, ["t_penetration"])["t_penetration"], rel=1e-12)
    toml = _study(tmp_path, BASE.replace('coating = "both"\n', "") + """
[vary]
"paper.retention" = ["linear", "BrooksCorey", "vangenuchten"]

[study]
quantities = ["strain_final"]
out = "laws.jsonl"
workers = 1
""")
    assert main(["sweep", toml, "--quiet"]) == 0, capsys.readouterr()
    rows = [json.loads(x) for x in (tmp_path / "laws.jsonl").read_text().splitlines()]
    assert [r["parameters"]["paper.retention"] for r in rows] == [
        "linear", "BrooksCorey", "vangenuchten"]
    strain = [r["quantities"]["strain_final"] for r in rows]
    assert len(set(strain)) == 3 and all(v > 0 for v in strain)


@pytest.mark.parametrize("item, fragments", [
    ("paper.retention.lambda_=2", ["'paper.retention' is None (the linear law): set it to "
                                   "BrooksCorey or VanGenuchten first"]),
    ("paper.retention=Gardner", ["'Gardner' is not a retention law: give linear, "
                                 "BrooksCorey or VanGenuchten"]),
    ("paper.retention={kind = \"BrooksCorey\", lambda = 2}",
     ["BrooksCorey has no field 'lambda'"]),
    ("paper.retention={kind = \"VanGenuchten\", alpha = 1e-4, n = 1.5, "
     "air_entry_pressure = 0}", ["air_entry_pressure = 0 (no air entry) needs n ≥ 2"]),
    ("initial.pore_saturation=1", ["InitialState.pore_saturation = 1.0 is outside the "
                                   "allowed range [0.0, 1.0)"]),
])
def test_law_and_initial_state_errors_name_the_path(capsys, item, fragments):
    usage_error(capsys, ["run", "immersion", *SMALL, "--set", item], f"--set {item}", *fragments)


# ---------------------------------------------------------------- the wicking strip

WICK_TABLE = '{kind = "BrooksCorey", bubbling_pressure = 3e4, lambda_ = 0.9}'
WICK_LAWS = {"BrooksCorey": with_fitted_law(P.MONDI_CF, mp.BrooksCorey).retention,
             "VanGenuchten": with_fitted_law(P.MONDI_CF, mp.VanGenuchten).retention,
             "linear": None, WICK_TABLE: mp.BrooksCorey(lambda_=0.9, bubbling_pressure=3e4)}


def _wick(**medium):
    return mp.Wicking(R(P.MONDI_CF, **medium), P.DW, 0.05)


@pytest.mark.parametrize("path", ["paper", "medium"])
@pytest.mark.parametrize("value", list(WICK_LAWS))
def test_a_strips_retention_law_is_set_on_the_command_line(tmp_path, path, value):
    """``run wicking --set medium.retention=…`` (also ``paper.retention``) takes the law
    names and tables ``run immersion`` takes, and runs the Python API's strip."""
    pytest.importorskip("xarray")
    expected = _api_run(_wick(retention=WICK_LAWS[value]))
    got = mp.load(_cli_run(tmp_path / "w.nc", ["wicking"], [f"{path}.retention={value}"]))
    assert got.scene == expected.scene
    np.testing.assert_array_equal(got.pore_saturation, expected.pore_saturation)


WICK_BASE = """
[base]
scene = "wicking"
t_end = 0.02
nodes = 12
outputs_per_decade = 10
"""


def test_a_strips_retention_law_and_permeability_in_a_study_file(tmp_path, capsys):
    """[base.set] and [vary] of a wicking study take law names, law tables and a
    permeability given as text; every case runs."""
    toml = _study(tmp_path, WICK_BASE + f"""
[base.set]
"medium.retention" = {WICK_TABLE}
"medium.permeability" = "1e-13"

[vary]
"medium.retention.lambda_" = [0.9, 1.2]

[study]
quantities = ["uptake_final"]
workers = 1
""")
    assert main(["sweep", toml, "--quiet"]) == 0, capsys.readouterr()
    rows = [json.loads(x) for x in (tmp_path / "study.jsonl").read_text().splitlines()]
    expected = _api_run(_wick(retention=WICK_LAWS[WICK_TABLE], permeability=1e-13))
    assert rows[0]["quantities"]["uptake_final"] == pytest.approx(
        mp.quantities.evaluate(expected, ["uptake_final"])["uptake_final"], rel=1e-12)
    toml = _study(tmp_path, WICK_BASE + """
[vary]
"medium.retention" = ["linear", "BrooksCorey", "VanGenuchten"]
"medium.permeability" = ["1e-13"]

[study]
quantities = ["uptake_final"]
out = "laws.jsonl"
workers = 1
""")
    assert main(["sweep", toml, "--quiet"]) == 0, capsys.readouterr()
    rows = [json.loads(x) for x in (tmp_path / "laws.jsonl").read_text().splitlines()]
    assert [r["status"] for r in rows] == ["ok"] * 3
    uptake = [r["quantities"]["uptake_final"] for r in rows]
    assert len(set(uptake)) == 3 and all(u > 0 for u in uptake)


@pytest.mark.parametrize("item", ["paper.permeability=1e-13", "medium.permeability=1e-13"])
def test_a_strips_permeability_is_a_number_on_the_command_line(tmp_path, item):
    """A field whose default is None (no value to take the type from) reads the text as
    a number: the run is the Python API's with permeability = 1e-13 m²."""
    pytest.importorskip("xarray")
    expected = _api_run(_wick(permeability=1e-13))
    got = mp.load(_cli_run(tmp_path / "w.nc", ["wicking"], [item]))
    assert got.scene == expected.scene
    np.testing.assert_array_equal(got.pore_saturation, expected.pore_saturation)


def test_a_coating_medium_is_refused_for_a_strip(tmp_path, capsys):
    usage_error(capsys, ["run", "wicking", *SMALL, "--coating-medium", "Coating"],
           "--coating-medium applies to a coated sheet only")
    toml = _study(tmp_path, WICK_BASE + 'coating_medium = "Coating"\n[vary]\n'
                  '"length" = [0.02]\n')
    usage_error(capsys, ["sweep", toml], "base.coating_medium applies to a coated sheet only")


@pytest.mark.parametrize("text, stop", [("0.001,0.3", (0.001, 0.3)), ("2e-3", 2e-3)])
def test_stop_at_takes_a_position_or_a_position_and_level(text, stop):
    """``--stop-at X,LEVEL`` is the pair ``--set stop_at=X,LEVEL`` gives (the front at
    S_p = LEVEL); ``--stop-at X`` the position alone."""
    from mol_paper.cli import build_run
    where = {"stop_at": "--stop-at"}.get
    flag = build_run({"scene": "wicking", "stop_at": text}, where, None).scene
    via_set = build_run({"scene": "wicking", "set": {"stop_at": text}}, where, None).scene
    assert flag == via_set == mp.Wicking(P.MONDI_CF, P.DW, 0.05, stop_at=stop)
    toml = build_run({"scene": "wicking", "stop_at": [0.001, 0.3]}, where, None).scene
    assert toml.stop_at == (0.001, 0.3)


def test_stop_at_errors_are_one_line(capsys):
    usage_error(capsys, ["run", "wicking", *SMALL, "--stop-at", "0.1,0.2,0.3"],
           "--stop-at '0.1,0.2,0.3'", "is not a position or 'position, level'")
    usage_error(capsys, ["run", "wicking", *SMALL, "--stop-at", "0.001,2"],
           "--stop-at", "Wicking.stop_at level = 2.0 is outside")


def test_the_plot_help_says_what_each_scene_draws(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    plot = text[text.index("--plot"):text.index("exit status")]
    assert "curvature" in plot and "wicking: profiles along the strip, wetted length" \
        in plot


def test_the_rtol_help_says_a_tight_rtol_needs_a_lower_atol(capsys):
    """With the default atol 1e-6 the absolute tolerance dominates the error weights of
    O(1) unknowns once rtol < 1e-6: the help says to lower --atol with it."""
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    start = text.index("--rtol RTOL IDA")
    rtol = text[start:text.index("--atol ATOL", start)]
    assert "1e-6" in rtol and "--atol" in rtol


def test_the_summary_names_ida_restarts(capsys):
    """A run that IDA restarted from an in-bounds state says so (the coated immersion at
    rtol 1e-2 restarts once on the default mesh); one that never restarted does not."""
    assert main(["run", "immersion", "--coating", "both", "--rtol", "1e-2"]) == 0
    assert "(1 IDA restart after a step out of bounds)" in capsys.readouterr().out
    assert main(["run", "immersion", "--coating", "both", "--t-end", "1"]) == 0
    assert "restart" not in capsys.readouterr().out


def test_coated_sides_without_a_coating_says_how_to_give_one(tmp_path, capsys):
    """An uncoated base has no coating layer to put on a side: the refusal says that
    one is needed and how to give it, here and in a study file; given first, it runs."""
    usage_error(capsys, ["run", "immersion", *SMALL, "--set", "sheet.coated_sides=top"],
           "--set sheet.coated_sides=top", "needs a coating layer",
           "--coating top|bottom|both [--coating-medium NAME]", "--set coating=Coating")
    assert main(["run", "immersion", *SMALL, "--set", "coating=Coating",
                 "--set", "sheet.coated_sides=top"]) == 0
    assert "Immersion of MondiCF (coated: top)" in capsys.readouterr().out
    toml = _study(tmp_path, BASE.replace('coating = "both"\n', "")
                  + '[base.set]\n"sheet.coated_sides" = "top"\n[vary]\n"paper.porosity" = [0.4]\n')
    usage_error(capsys, ["sweep", toml], "needs a coating layer", "base.coating top|bottom|both",
           "base.set.\"coating\" = 'Coating'")


def test_the_coating_presets_are_listed_in_the_help_and_the_error(capsys):
    """One coating preset exists (``presets.COATINGS``): the help and the refusal of
    another name list it and say how to make another coating (its fields)."""
    assert list(P.COATINGS) == ["Coating"]
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--coating-medium NAME coating preset: Coating (default Coating; another " \
        "coating: its fields with --set coating.<field>=VALUE)" in text
    usage_error(capsys, ["run", "immersion", *SMALL, "--coating", "top", "--coating-medium", "Foo"],
           "--coating-medium: unknown coating 'Foo'; known: Coating",
           "--set coating.thickness=5e-06")
    assert main(["run", "immersion", *SMALL, "--coating", "top",
                 "--coating-medium", "coating"]) == 0   # any case


def test_the_summary_says_a_stop_at_was_not_reached(capsys):
    argv = ["run", "wicking", "--length", "0.005", "--t-end", "0.5", "--nodes", "20"]
    assert main([*argv, "--stop-at", "0.004"]) == 0
    assert "; stop_at 0.004 m not reached by t_end; " in capsys.readouterr().out
    assert main([*argv, "--stop-at", "5e-5"]) == 0
    out = capsys.readouterr().out
    assert "front reached 5e-05 m at" in out and "not reached" not in out
