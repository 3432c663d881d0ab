"""Sweeps: parameter paths, cases, quantities, executors, failures, resume, tables, plots."""

import concurrent.futures as cf
import dataclasses
import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from tolerances import MASS_BALANCE

import mol_paper as mp
from mol_paper import plots, quantities
from mol_paper import presets as P
from mol_paper.studies import paths, sweep
from mol_paper.studies.paths import ParameterPathError, apply
from mol_paper.studies.sweep import cases, output_times

MESH = mp.Mesh(12)
T_END = 0.02
T_EVAL = output_times(T_END, 10)   # few outputs: observing them is most of a short run
COATED = mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW)
PLAIN = mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW)
CURL = mp.CurlTest(mp.Sheet(P.MONDI_CF, P.COATING, "top"), P.ML4)


@pytest.fixture(scope="module")
def coated_solution():
    return mp.simulate(COATED, 0.2, t_eval=output_times(0.2), mesh=MESH)


# ---------------------------------------------------------------- paths and cases

def test_product_and_zip_cases():
    grid = cases({"a": [1, 2, 3], "b": ["x", "y"]}, "product")
    assert len(grid) == 6 and grid[0] == {"a": 1, "b": "x"} and grid[1] == {"a": 1, "b": "y"}
    assert cases({"a": [1, 2], "b": [3, 4]}, "zip") == [{"a": 1, "b": 3}, {"a": 2, "b": 4}]
    with pytest.raises(ValueError, match="equal length"):
        cases({"a": [1, 2], "b": [3]}, "zip")
    with pytest.raises(ValueError, match="mode"):
        cases({"a": [1]}, "grid")
    with pytest.raises(ValueError, match="'a'.*list"):
        cases({"a": 1.0})
    with pytest.raises(ValueError, match="'a'.*empty"):
        cases({"a": []})


@pytest.mark.parametrize("grid, mode, match", [
    ({"paper.porosity": [0.5, 0.5]}, "product", "'paper.porosity' lists 0.5 twice"),
    ({"dose": [0, 0.0], "face": ["top"]}, "product", "'dose' lists 0 twice"),
    ({"liquid": [P.DW, "DW"]}, "product", "'liquid' lists 'DW' twice"),
    # preset names are read in any case: "dw" is DW (ran twice before)
    ({"liquid": ["dw", "DW"]}, "product", "'liquid' lists 'dw' twice"),
    ({"paper": ["mondicf", P.MONDI_CF]}, "product", "'paper' lists 'mondicf' twice"),
    ({"a": [1, 1], "b": [2, 2]}, "zip", r"cases 0 and 1 are the same, \{'a': 1, 'b': 2\}"),
])
def test_a_case_listed_twice_is_refused(grid, mode, match):
    """A repeated case would be run twice (and its second run would replace the first
    in the results file): refused, naming the value."""
    with pytest.raises(ValueError, match=match):
        cases(grid, mode)
    assert len(cases({"a": [1, 1], "b": [2, 3]}, "zip")) == 2   # repeats in zip are fine


def test_apply_paths():
    scene, mesh, solver, options = apply(
        CURL, {"paper.porosity": 0.5, "coating.contact_angle_deg": 30, "liquid": "DW",
               "liquid.viscosity": 2e-3, "dose": 5e-6, "mesh.n_nodes": 40, "solver.rtol": 1e-5,
               "options.exchange": "weak_form"})
    assert scene.sheet.paper.porosity == 0.5 and scene.sheet.coating.contact_angle_deg == 30.0
    assert isinstance(scene.sheet.coating.contact_angle_deg, float)   # int made float
    assert scene.liquid == dataclasses.replace(P.DW, viscosity=2e-3)
    assert scene.dose == 5e-6 and mesh.n_nodes == 40 and solver.rtol == 1e-5
    assert options.exchange == "weak_form"
    s2, *_ = apply(COATED, {"sheet.coated_sides": "top", "paper": "MondiNF", "liquid": P.ML1})
    assert s2.sheet.coated_sides == "top" and s2.sheet.paper == P.MONDI_NF
    assert s2.liquid == P.ML1
    assert COATED.sheet.coated_sides == "both"   # the base is untouched


@pytest.mark.parametrize("path, match", [
    ("paper.porositty", "paper.porositty"), ("coating.thickness.x", "coating.thickness.x"),
    ("dose", "Immersion"), ("foo", "unknown parameter 'foo'"), ("liquid.eta", "liquid.eta")])
def test_unknown_paths_name_the_path(path, match):
    with pytest.raises(ParameterPathError, match=match):
        apply(COATED, {path: 1.0})
    with pytest.raises(ParameterPathError):   # the study stops before running anything
        mp.sweep(COATED, {path: [1.0]}, t_end=T_END, workers=1)
    with pytest.raises(ParameterPathError, match="no coating"):
        apply(PLAIN, {"coating.thickness": 1e-5})


def test_bad_values_raise_value_error():
    with pytest.raises(ValueError, match="contact_angle_deg"):
        apply(COATED, {"coating.contact_angle_deg": 95})
    with pytest.raises(ValueError, match="unknown liquid"):
        apply(COATED, {"liquid": "Milk"})


# ---------------------------------------------------------------- quantities

def test_quantities_are_pure_functions_of_a_solution(coated_solution):
    sol = coated_solution
    q = quantities.evaluate(sol, list(quantities.QUANTITIES))
    assert set(q) == set(quantities.QUANTITIES) == set(quantities.UNITS)
    paper_max = np.max(sol.pore_saturation[:, sol.layer == "paper"], axis=1)
    assert q["t_penetration"] == sol.time_to(paper_max, 1e-3) > 0
    assert math.isnan(q["t_fiber_50"])               # not within 0.2 s
    assert quantities.fiber_time(sol, 0.02) == sol.time_to(sol.mean_fiber_saturation(), 0.02)
    assert q["strain_final"] == sol.strain[-1] and q["strain_max"] == sol.strain.max()
    # mirror-symmetric: no curl at all, not round-off
    assert q["curvature_extreme"] == q["curvature_abs_max"] == 0.0
    assert np.all(sol.curvature == 0.0) and math.isnan(q["t_curvature_max"])
    assert math.isnan(q["t_dose_absorbed"])          # no dose in an immersion
    assert q["mass_balance"] <= MASS_BALANCE   # the round-off floor (measured 1.5e-15)
    with pytest.raises(ValueError, match="unknown quantity 'tpen'"):
        quantities.check_names(["tpen"])
    with pytest.raises(ValueError, match="'curvature_max' was renamed: use curvature_extreme"):
        quantities.check_names(["curvature_max"])


@pytest.mark.parametrize("kw, match", [
    (dict(t_end=-1.0), "t_end = -1.0 must be a positive finite"),
    (dict(t_end=math.inf), "t_end = inf"),
    (dict(solver="ida"), "solver = 'ida' must be IDA or BackwardEuler"),
    (dict(workers=0), "workers = 0 must be a positive integer"),
    (dict(workers=1.5), "workers = 1.5"),
    # settings every case would fail with the same way: the study's error, raised once
    (dict(t_eval=[0.0, 0.01, 0.05]), r"t_eval .*\[0, t_end\]: its last time 0.05 s is "
                                     r"beyond t_end = 0.02 s"),
    (dict(t_eval=[0.0, 0.01, 0.005]), "t_eval .*do not increase strictly"),
    (dict(options=mp.TransportOptions(kink_smoothing=0.001)),
     "kink_smoothing = 0.001 is below 0.003"),
    (dict(executor=object()), "executor = <object object at .*> must be a concurrent"),
    (dict(resume="no"), "resume = 'no' must be True or False"),
])
def test_sweep_settings_are_checked_before_anything_runs(kw, match, tmp_path):
    """Refused before any case runs or the results file is touched (a bad executor
    with resume=False emptied the file first; a t_eval beyond t_end failed every case)."""
    out = tmp_path / "s.jsonl"
    out.write_text("kept\n")
    with pytest.raises(ValueError, match=match):
        mp.sweep(PLAIN, {"paper.porosity": [0.4, 0.5]},
                 **{"t_end": T_END, "workers": 1, "mesh": MESH, "out": out, "resume": False,
                    **kw})
    assert out.read_text() == "kept\n"
    with pytest.raises(ValueError, match="base"):
        mp.sweep(PLAIN.sheet, {"paper.porosity": [0.4]}, t_end=T_END)


# ---------------------------------------------------------------- running studies

def test_a_setting_a_case_changes_is_checked_per_case():
    """A kink smoothing IDA cannot follow is the study's error only when no case
    changes the solver or the options; else it is the failure of the cases it is."""
    r = mp.sweep(PLAIN, {"options.kink_smoothing": [0.001, 0.01]}, t_end=T_END,
                 t_eval=T_EVAL, mesh=MESH, workers=1, quantities=["strain_final"])
    assert [rec.ok for rec in r] == [False, True] and "0.001 is below" in r[0].error


def test_serial_study_equals_direct_runs():
    r = mp.sweep(PLAIN, {"liquid": [P.DW, "ML4"]}, mode="zip", t_end=T_END, t_eval=T_EVAL,
                 mesh=MESH, workers=1, quantities=["t_fiber_50", "strain_final"])
    assert [rec.parameters for rec in r] == [{"liquid": "DW"}, {"liquid": "ML4"}]
    for rec, liquid in zip(r, (P.DW, P.ML4), strict=True):
        sol = mp.simulate(dataclasses.replace(PLAIN, liquid=liquid), T_END, t_eval=T_EVAL,
                          mesh=MESH)
        assert rec.ok and rec.quantities["strain_final"] == sol.strain[-1]
    assert r.column("strain_final")[1] < r.column("strain_final")[0]   # ML4 is slower


@pytest.mark.parametrize("base, grid, scenes, name", [
    (COATED, {"coating.thickness": [5e-6, 15e-6], "coating": ["Coating"]},
     [mp.Immersion(mp.Sheet(P.MONDI_CF, dataclasses.replace(P.COATING, thickness=h),
                            "both"), P.DW) for h in (5e-6, 15e-6)], "t_penetration"),
    (PLAIN, {"paper.porosity": [0.3, 0.6], "paper": ["MondiNF"], "liquid.viscosity": [2e-3],
             "liquid": ["DW"]},
     [mp.Immersion(mp.Sheet(dataclasses.replace(P.MONDI_NF, porosity=e)),
                   dataclasses.replace(P.DW, viscosity=2e-3)) for e in (0.3, 0.6)],
     "strain_final"),
])
def test_a_whole_medium_listed_after_its_field_does_not_undo_it(base, grid, scenes, name):
    """A case means "this medium with this field value" in either key order: a whole
    medium (liquid) is applied before its fields. Applied in the order given, the
    coating preset put its 15 µm back over 5 µm (both cases 0.0853 s at 30 nodes,
    labelled 5 and 15 µm) and MondiNF its own porosity over 0.3 and 0.6."""
    kw = dict(t_end=0.2, t_eval=output_times(0.2, 10), mesh=MESH, workers=1,
              quantities=[name])
    given = mp.sweep(base, grid, **kw)
    backwards = mp.sweep(base, dict(reversed(grid.items())), **kw)
    direct = [mp.simulate(s, 0.2, t_eval=output_times(0.2, 10), mesh=MESH) for s in scenes]
    want = [quantities.evaluate(sol, [name])[name] for sol in direct]
    assert np.all(np.isfinite(want)) and want[0] != want[1]   # the field matters
    assert list(given.column(name)) == want                   # exact: the same runs
    assert sorted(backwards.column(name)) == sorted(want)     # (another case order)


def test_a_results_file_from_before_the_order_rule_is_not_resumed(tmp_path):
    """A results file written when the paths were applied in the order given holds
    wrong numbers for a study that gives a field before its whole medium: it is refused
    (with why), not resumed; a study whose order did not matter resumes as before."""
    out = tmp_path / "s.jsonl"
    kw = dict(t_end=T_END, t_eval=T_EVAL, mesh=MESH, workers=1, out=out,
              quantities=["strain_final"])
    grid = {"coating.thickness": [5e-6], "coating": ["Coating"]}
    old = sweep._fingerprint(COATED, T_END, T_EVAL, mp.IDA(), MESH, mp.TransportOptions())
    new = mp.sweep(COATED, grid, **kw)
    assert new.fingerprint != old
    # as written then: the old fingerprint, the case's labels in the order given
    row = json.loads(out.read_text())
    labels = {p: row["parameters"][p] for p in grid}
    row.update(study=old, parameters=labels, key=sweep._case_key(labels))
    out.write_text(json.dumps(row) + "\n")
    with pytest.raises(sweep.OtherStudyFile, match="applied in the order given.*wrong"):
        mp.sweep(COATED, grid, **kw)
    kept = mp.sweep(COATED, {"coating": ["Coating"], "coating.thickness": [5e-6]},
                    **{**kw, "out": tmp_path / "t.jsonl"})
    assert kept.fingerprint == old    # the order given is the order applied: unchanged


def test_a_results_file_of_today_resumes_in_either_key_order(tmp_path):
    """A file written under the whole-object-first rule is not mistaken for one of
    before it: the same study with its keys in the other order, and another study of
    the same settings whose cases no order changes, share the file (their cases are
    kept or added), in either order of running; only a case that gives a field before
    its whole medium, under the fingerprint of the order given, is refused."""
    kw = dict(t_end=T_END, t_eval=T_EVAL, mesh=MESH, workers=1,
              quantities=["strain_final"])
    whole_first = {"coating": ["Coating"], "coating.thickness": [5e-6]}
    field_first = {"coating.thickness": [5e-6], "coating": ["Coating"]}
    other = {"paper.porosity": [0.5]}
    for first, second in ((whole_first, field_first), (field_first, whole_first),
                          (other, field_first), (field_first, other)):
        out = tmp_path / f"{len(list(tmp_path.iterdir()))}.jsonl"
        a = mp.sweep(COATED, first, out=out, **kw)
        b = mp.sweep(COATED, second, out=out, **kw)
        assert a[0].ok and b[0].ok
        again = mp.sweep(COATED, second, out=out, **kw)    # resumed, not recomputed
        assert again[0].resumed
        assert again.column("strain_final") == b.column("strain_final")
    assert (mp.sweep(COATED, whole_first, **kw).column("strain_final")
            == mp.sweep(COATED, field_first, **kw).column("strain_final"))


def test_a_study_varies_the_coated_face():
    """``sheet.coated_sides`` takes "bottom" too: the coating and the dose moved together
    to the bottom face are the mirror image of the top-coated curl test: the same dose
    time and the opposite curvature, to IDA's tolerance (rtol 1e-6: tolerance 1e-6 on
    both; measured 3.4e-10 and 3.2e-11 on these 40 nodes)."""
    r = mp.sweep(CURL, {"sheet.coated_sides": ["top", "bottom"], "face": ["top", "bottom"]},
                 mode="zip", t_end=3.0, mesh=mp.Mesh(40), solver=mp.IDA(rtol=1e-6),
                 workers=1, quantities=["t_dose_absorbed", "curvature_extreme"])
    assert [rec.parameters for rec in r] == [{"sheet.coated_sides": "top", "face": "top"},
                                             {"sheet.coated_sides": "bottom",
                                              "face": "bottom"}]
    assert all(rec.ok for rec in r)
    t_dose, kappa = r.column("t_dose_absorbed"), r.column("curvature_extreme")
    assert t_dose[1] == pytest.approx(t_dose[0], rel=1e-6) and t_dose[0] < 3.0
    assert kappa[0] < 0 < kappa[1] and kappa[1] == pytest.approx(-kappa[0], rel=1e-6)


def test_failures_are_recorded_and_the_study_goes_on():
    # a value out of range (case 1) and a solver failure in the worker (case 2)
    r = mp.sweep(COATED, {"coating.contact_angle_deg": [45, 95, 45],
                          "solver.max_steps": [500_000, 500_000, 3]},
                 mode="zip", t_end=T_END, t_eval=T_EVAL, mesh=MESH, workers=2,
                 quantities=["t_penetration"])
    assert [rec.status for rec in r] == ["ok", "failed", "failed"]
    assert "contact_angle_deg = 95" in r[1].error and r[1].parameters[
        "coating.contact_angle_deg"] == 95
    assert r[2].error.startswith("SolverError") and math.isnan(r[2].quantities["t_penetration"])
    assert len(r.failed) == 2 and r[0].ok


def test_any_executor_is_accepted():
    with cf.ThreadPoolExecutor(2) as ex:
        r = mp.sweep(PLAIN, {"paper.porosity": [0.4, 0.5]}, t_end=T_END, t_eval=T_EVAL,
                     mesh=MESH, executor=ex, quantities=["strain_final"])
    assert [rec.ok for rec in r] == [True, True]
    with pytest.raises(ValueError, match="executor"):
        mp.sweep(PLAIN, {"paper.porosity": [0.4]}, t_end=T_END, mesh=MESH, executor=object())


def test_resume_skips_finished_cases(tmp_path):
    out = tmp_path / "study.jsonl"
    kw = dict(t_end=T_END, t_eval=T_EVAL, mesh=MESH, workers=1, out=out,
              quantities=["strain_final", "t_fiber_50"])
    grid = {"paper.porosity": [0.40, 0.45, 0.50]}
    first = mp.sweep(PLAIN, grid, **kw)
    lines = out.read_text().splitlines()
    assert len(lines) == 3 and all(json.loads(x)["status"] == "ok" for x in lines)
    # interrupted: the last case lost, the one before torn in the middle of its write
    out.write_text(lines[0] + "\n" + lines[1][: len(lines[1]) // 2])
    again = mp.sweep(PLAIN, grid, **kw)
    assert [r.wall_time for r in again][0] == first[0].wall_time       # read, not rerun
    assert [r.quantities["strain_final"] for r in again] == [
        r.quantities["strain_final"] for r in first]
    assert "NaN" not in out.read_text() and '"t_fiber_50": null' in out.read_text()
    assert len(out.read_text().splitlines()) == 3
    # a different study in the same file is refused
    with pytest.raises(ValueError, match="different study.*use another file, or "
                                         "resume=False, which discards the 3 cases in it"):
        mp.sweep(PLAIN, grid, **{**kw, "t_end": 2 * T_END})
    fresh = mp.sweep(PLAIN, {"paper.porosity": [0.4]}, **{**kw, "resume": False})
    assert len(fresh) == 1 and len(out.read_text().splitlines()) == 1


def test_tables_and_figure_6_11(tmp_path):
    grid = {"coating.thickness": [3e-6, 5e-6], "coating.contact_angle_deg": [0, 60]}
    r = mp.sweep(COATED, grid, t_end=T_END, t_eval=T_EVAL, mesh=MESH, workers=2,
                 quantities=["t_penetration", "wall_time"])
    t = r.column("t_penetration")
    assert t[1] > t[0] and t[2] > t[0]                    # larger angle, thicker: later
    r.to_csv(tmp_path / "r.csv")
    text = (tmp_path / "r.csv").read_text().splitlines()
    assert text[0].startswith("case,coating.thickness,coating.contact_angle_deg,t_penetration")
    assert len(text) == 5
    pd = pytest.importorskip("pandas")
    df = r.to_dataframe()
    assert isinstance(df, pd.DataFrame) and list(df["t_penetration"]) == list(t)
    fig = plots.plot_sweep(r, "t_penetration", path=tmp_path / "f611.png")
    assert len(fig.axes) == 2 and (tmp_path / "f611.png").stat().st_size > 10_000


def test_solutions_on_request_and_figure_6_12(tmp_path):
    pytest.importorskip("xarray")
    out = tmp_path / "liq.jsonl"
    kw = dict(t_end=T_END, t_eval=T_EVAL, mesh=MESH, workers=1, out=out, keep_solutions=True,
              quantities=["strain_final"])
    r = mp.sweep(PLAIN, {"liquid": ["DW", "ML1"]}, **kw)
    assert all(isinstance(s, mp.Solution) for s in r.solutions)
    assert len(list((tmp_path / "liq.jsonl.solutions").glob("*.nc"))) == 2
    again = mp.sweep(PLAIN, {"liquid": ["DW", "ML1"]}, **kw)     # loaded from disk
    assert np.array_equal(again[1].solution.strain, r[1].solution.strain)
    ax = plots.plot_strain_by_liquid(again, path=tmp_path / "f612.png")
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["DW", "ML1"]


def test_progress_bar_only_when_asked(capsys):
    pytest.importorskip("tqdm")
    mp.sweep(PLAIN, {"paper.porosity": [0.4]}, t_end=T_END, t_eval=T_EVAL, mesh=MESH,
             workers=1)
    assert capsys.readouterr().err == ""               # not a terminal: quiet
    mp.sweep(PLAIN, {"paper.porosity": [0.4]}, t_end=T_END, t_eval=T_EVAL, mesh=MESH,
             workers=1, progress=True)
    err = capsys.readouterr().err
    assert "sweep" in err and "1/1" in err and "failed=0" in err


def test_dask_local_cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        kw = dict(t_end=T_END, t_eval=T_EVAL, mesh=MESH, quantities=["strain_final"])
        r = mp.sweep(PLAIN, {"liquid": ["DW", "ML4"]}, executor=client, **kw)
        r2 = mp.sweep(PLAIN, {"liquid": ["DW", "ML4"]}, executor=client.get_executor(), **kw)
    assert [x.ok for x in r] == [True, True]
    assert [x.quantities for x in r] == [x.quantities for x in r2]


# ---------------------------------------------------------------- results file, workers

def _lines(out):
    return [json.loads(x) for x in out.read_text().splitlines()]


def test_a_results_file_loads_as_the_study_it_holds(tmp_path):
    """``SweepResult.load(out)`` reads back what the study returned: parameters,
    quantities (nan where null), status, error, wall time, in case order."""
    out = tmp_path / "s.jsonl"
    study = mp.sweep(PLAIN, {"paper.porosity": [0.4, 0.5], "solver.max_steps": [500000, 3]},
                     t_end=T_END, t_eval=T_EVAL, mesh=MESH, workers=1, out=out,
                     quantities=["strain_final", "t_fiber_50"])
    loaded = mp.SweepResult.load(out)
    assert loaded.parameters == study.parameters and loaded.quantities == study.quantities
    assert loaded.fingerprint == study.fingerprint and len(loaded) == 4
    assert (loaded.to_csv(tmp_path / "a.csv").read_text()
            == study.to_csv(tmp_path / "b.csv").read_text())   # the same table
    assert [r.ok for r in loaded] == [True, False, True, False]
    np.testing.assert_array_equal(loaded.column("t_fiber_50"), study.column("t_fiber_50"))
    assert np.isnan(loaded.column("t_fiber_50")).all()   # null in the file
    assert all(r.resumed for r in loaded) and not any(r.resumed for r in study)
    out.write_text(out.read_text()[:-20])   # torn last line: left out, as on resume
    assert len(mp.SweepResult.load(out)) == 3
    (tmp_path / "t.csv").write_text("case,x\n0,1\n")
    with pytest.raises(ValueError, match="line 1 is not JSON"):
        mp.SweepResult.load(tmp_path / "t.csv")


def test_results_file_holds_one_line_per_case_the_latest(tmp_path):
    # case 1 fails in its worker (3 steps are too few) and is run again on every resume
    out = tmp_path / "s.jsonl"
    grid = {"paper.porosity": [0.40, 0.45, 0.50], "solver.max_steps": [500_000, 3, 500_000]}
    kw = dict(mode="zip", t_end=T_END, t_eval=T_EVAL, mesh=MESH, workers=1, out=out,
              quantities=["strain_final"])
    for _ in range(3):
        r = mp.sweep(PLAIN, grid, **kw)
        rows = _lines(out)
        assert len(rows) == 3 and len({row["key"] for row in rows}) == 3
        assert [row["status"] for row in rows] == ["ok", "failed", "ok"]
        failed = next(row for row in rows if row["status"] == "failed")
        assert failed["wall_time"] == r[1].wall_time          # this run's, the latest
    assert not (tmp_path / "s.jsonl.tmp").exists()


def test_a_file_with_repeated_cases_is_compacted_on_resume(tmp_path):
    out = tmp_path / "s.jsonl"
    kw = dict(t_end=T_END, t_eval=T_EVAL, mesh=MESH, workers=1, out=out,
              quantities=["strain_final"])
    mp.sweep(PLAIN, {"paper.porosity": [0.4, 0.5]}, **kw)
    first, second = out.read_text().splitlines()
    stale = json.loads(first)
    stale["status"], stale["error"] = "failed", "RuntimeError: an older attempt"
    out.write_text("\n".join([json.dumps(stale), first, second]) + "\n")   # older layout
    again = mp.sweep(PLAIN, {"paper.porosity": [0.4, 0.5]}, **kw)
    assert [r.ok for r in again] == [True, True]
    assert out.read_text().splitlines() == [first, second]


def test_an_interrupted_rewrite_leaves_the_old_file(tmp_path, monkeypatch):
    out = tmp_path / "s.jsonl"
    grid = {"paper.porosity": [0.4, 0.45], "solver.max_steps": [500_000, 3]}
    kw = dict(mode="zip", t_end=T_END, t_eval=T_EVAL, mesh=MESH, workers=1, out=out,
              quantities=["strain_final"])
    mp.sweep(PLAIN, grid, **kw)
    before = out.read_text()

    def crash(*args):
        raise KeyboardInterrupt   # the process dies between writing the copy and moving it
    monkeypatch.setattr(sweep.os, "replace", crash)
    with pytest.raises(KeyboardInterrupt):
        mp.sweep(PLAIN, grid, **kw)                           # reruns the failed case
    assert out.read_text() == before


@pytest.mark.parametrize("name", ["s.csv", "s.nc", "s.json", "s"])
def test_a_results_file_is_named_for_json_lines(tmp_path, name):
    """``out`` ends in .jsonl or .ndjson (what it holds), a table in .csv: refused
    before anything runs (a .csv results file was written as JSON lines)."""
    with pytest.raises(ValueError, match=f"out = .*{name}'.*use .jsonl"):
        mp.sweep(PLAIN, {"paper.porosity": [0.4]}, t_end=T_END, workers=1,
                 out=tmp_path / name)
    assert list(tmp_path.iterdir()) == []
    r = mp.sweep(PLAIN, {"paper.porosity": [0.4]}, t_end=T_END, t_eval=T_EVAL, mesh=MESH,
                 workers=1, out=tmp_path / "s.NDJSON", quantities=["strain_final"])
    with pytest.raises(ValueError, match="path = .*t.nc'.*use .csv"):
        r.to_csv(tmp_path / "t.nc")


def test_out_in_a_missing_folder_is_refused_before_running(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        mp.sweep(PLAIN, {"paper.porosity": [0.4]}, t_end=T_END, mesh=MESH, workers=1,
                 out=tmp_path / "no" / "such" / "x.jsonl")
    assert not (tmp_path / "no").exists()


def _children(pid):
    """PIDs of the live (not zombie) processes whose parent is ``pid`` (Linux /proc)."""
    out = []
    for d in pathlib.Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            state, ppid = stat.rsplit(")", 1)[1].split()[:2]
            if int(ppid) == pid and state != "Z":
                out.append(int(d.name))
    return out


def _alive(pid):
    try:
        stat = pathlib.Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_pool_workers_exit_when_the_study_is_killed(tmp_path):
    script = tmp_path / "study.py"
    script.write_text(
        "import mol_paper as mp\nfrom mol_paper import presets as P\n"
        "base = mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW)\n"
        "mp.sweep(base, {'paper.porosity': [0.3 + 0.01 * k for k in range(40)]}, t_end=10.0,"
        " mesh=mp.Mesh(100), workers=2, quantities=['t_fiber_50'])\n")
    env = {**os.environ, "PYTHONPATH": str(pathlib.Path(__file__).parents[2])}   # the repository
    proc = subprocess.Popen([sys.executable, str(script)], env=env)
    try:
        deadline = time.monotonic() + 60
        while len(_children(proc.pid)) < 2 and time.monotonic() < deadline:
            time.sleep(0.1)
        workers = _children(proc.pid)
        assert len(workers) >= 2, "the pool did not start"
        time.sleep(1.0)                                      # the workers are running cases
        assert all(_alive(w) for w in workers)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
        deadline = time.monotonic() + 5
        while any(_alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.05)
        left = [w for w in workers if _alive(w)]
        assert not left, f"workers {left} outlived their killed parent"
    finally:
        if proc.poll() is None:
            proc.kill()
        for w in _children(proc.pid) + [w for w in locals().get("workers", []) if _alive(w)]:
            os.kill(w, signal.SIGKILL)   # only the workers this test started


# ---------------------------------------------------------------- figure 6.11

@pytest.fixture(scope="module")
def coating_study():
    grid = {"coating.thickness": [3e-6, 5e-6], "coating.contact_angle_deg": [0, 30, 60]}
    return mp.sweep(COATED, grid, t_end=T_END, t_eval=T_EVAL, mesh=MESH, workers=1,
                    quantities=["t_penetration"])


def _with_failed(result, index):
    records = [dataclasses.replace(r) for r in result.records]
    records[index] = dataclasses.replace(records[index], status="failed",
                                         quantities={"t_penetration": math.nan})
    return mp.SweepResult(records, result.parameters, result.quantities)


def _lines_of(ax):
    return [(line.get_label(), line.get_color()) for line in ax.get_lines()
            if not line.get_label().startswith(("failed", "ran,"))]


def test_plot_sweep_tells_a_case_without_a_value_from_a_failed_one(coating_study):
    """A case that ran but whose quantity is nan (not reached by t_end) is not drawn as
    failed: it gets its own marker and legend entry."""
    import matplotlib.pyplot as plt
    records = [dataclasses.replace(r) for r in coating_study.records]
    records[1] = dataclasses.replace(records[1], quantities={"t_penetration": math.nan})
    fig = plots.plot_sweep(_with_failed(mp.SweepResult(records, coating_study.parameters,
                                                       coating_study.quantities), 0),
                           "t_penetration")
    ax_angle = fig.axes[1]
    labels = [ln.get_label() for ln in ax_angle.get_lines()]
    assert "failed (1, no value)" in labels
    assert "ran, t_penetration not reached (1)" in labels
    plt.close("all")


def test_plot_sweep_refuses_a_quantity_the_study_did_not_compute(coating_study):
    """The default quantity, t_penetration, of a study that computed other ones is
    refused naming them (it was drawn as "ran, t_penetration not reached" for every
    case), as ``column`` refuses it."""
    study = mp.SweepResult(
        [dataclasses.replace(r, quantities={"strain_final": 0.01}) for r in coating_study],
        coating_study.parameters, ["strain_final"])
    for call in (lambda: plots.plot_sweep(study), lambda: study.column("t_penetration")):
        with pytest.raises(ValueError, match="'t_penetration'.*strain_final"):
            call()
    with pytest.raises(ValueError, match=r"did not compute 't_fiber_50'; its quantities "
                                         r"are \['t_penetration'\]"):
        plots.plot_sweep(coating_study, "t_fiber_50")


def test_plot_sweep_keeps_order_and_colours_and_marks_failed_cases(coating_study):
    import matplotlib.pyplot as plt
    assert all(r.ok for r in coating_study)
    full = plots.plot_sweep(coating_study, "t_penetration")
    broken = plots.plot_sweep(_with_failed(coating_study, 0), "t_penetration")  # 3 µm, 0°
    for a, b in zip(full.axes, broken.axes, strict=True):
        assert _lines_of(a) == _lines_of(b)                   # same legend, same colours
    ax_t, ax_angle = broken.axes
    # the failed case is a visible marker at its x, labelled in the legend
    marks = [ln for ln in ax_angle.get_lines() if ln.get_label().startswith("failed")]
    assert len(marks) == 1 and list(marks[0].get_xdata()) == [0]
    assert "failed" in [t.get_text().split(" ")[0] for t in ax_angle.get_legend().get_texts()]
    # the 3 µm line in the angle panel lost its point at 0°
    three = next(ln for ln in ax_angle.get_lines() if ln.get_label() == "thickness = 3 µm")
    assert list(three.get_xdata()) == [30, 60]
    # units from the parameter's field
    assert ax_t.get_xlabel() == "coating.thickness [µm]"
    assert ax_angle.get_xlabel() == "coating.contact_angle_deg [°]"
    assert ax_angle.get_ylabel() == "t_penetration [s]"
    plt.close("all")


def test_plot_sweep_of_a_preset_parameter_is_categorical():
    import matplotlib.pyplot as plt
    r = mp.sweep(PLAIN, {"liquid": ["ML4", "DW", P.ML1], "paper.porosity": [0.4, 0.5]},
                 t_end=T_END, t_eval=T_EVAL, mesh=MESH, workers=1,
                 quantities=["strain_final"])
    fig = plots.plot_sweep(r, "strain_final")
    ax_liquid, ax_por = fig.axes
    assert [t.get_text() for t in ax_liquid.get_xticklabels()] == ["ML4", "DW", "ML1"]
    line = next(ln for ln in ax_liquid.get_lines() if ln.get_label() == "porosity = 0.4")
    np.testing.assert_array_equal(line.get_ydata(), [
        rec.quantities["strain_final"] for rec in r
        if rec.parameters["paper.porosity"] == 0.4])
    assert ax_por.get_xlabel() == "paper.porosity [-]"
    assert [ln.get_label() for ln in ax_por.get_lines()] == [
        "liquid = ML4", "liquid = DW", "liquid = ML1"]
    plt.close("all")


def test_parameter_units():
    from mol_paper.problem.parameters import LIQUID_UNITS, MEDIUM_UNITS
    numeric = {f.name for f in dataclasses.fields(mp.Medium)
               if f.type in ("float", "float | None")}
    assert set(MEDIUM_UNITS) == numeric
    assert set(LIQUID_UNITS) == {f.name for f in dataclasses.fields(mp.Liquid)
                                 if f.type == "float"}
    unit = paths.parameter_unit
    assert unit("coating.contact_angle_deg") == "°" and unit("liquid.viscosity") == "Pa s"
    assert unit("paper.fiber_diffusivity") == "m²/s" and unit("dose") == "m³/m²"


# ---------------------------------------------------------------- text values

def test_parse_bool_accepts_the_documented_words_only():
    from mol_paper.studies.paths import parse_bool
    for words, value in ((("true", "YES", " 1 ", "True"), True), (("false", "No", "0"), False)):
        for w in words:
            assert parse_bool(w) is value
    for bad in ("maybe", "", "2", "t", "none"):
        with pytest.raises(ValueError, match="is not a boolean"):
            parse_bool(bad)


def test_text_values_are_converted_to_the_field_type():
    scene, mesh, solver, options = apply(
        PLAIN, {"exploit_symmetry": "no", "paper.porosity": "0.5", "mesh.n_nodes": "30",
                "solver.rtol": "1e-6", "options.exchange": "weak_form"})
    assert scene.exploit_symmetry is False and scene.sheet.paper.porosity == 0.5
    assert mesh.n_nodes == 30 and solver.rtol == 1e-6 and options.exchange == "weak_form"
    for changes, msg in (({"exploit_symmetry": "maybe"}, "'maybe' is not a boolean"),
                         ({"exploit_symmetry": 1}, "must be True or False"),
                         ({"paper.porosity": "abc"}, "'abc' is not a number"),
                         ({"mesh.n_nodes": "3.5"}, "'3.5' is not an integer")):
        with pytest.raises(ValueError, match=msg):
            apply(PLAIN, changes)


def test_results_file_is_strict_json(tmp_path):
    # a medium that is not a preset is recorded by its fields, chi_E = inf among them
    soft = dataclasses.replace(P.COATING, name="soft coating", elastic_modulus=1e7)
    out = tmp_path / "s.jsonl"
    mp.sweep(COATED, {"coating": [soft]}, t_end=T_END, t_eval=T_EVAL, mesh=MESH, workers=1,
             out=out, quantities=["strain_final"])

    def refuse(constant):
        raise ValueError(f"non-standard JSON constant {constant}")
    row = json.loads(out.read_text(), parse_constant=refuse)
    assert row["parameters"]["coating"]["chi_E"] == "inf"
    again = mp.sweep(COATED, {"coating": [soft]}, t_end=T_END, t_eval=T_EVAL, mesh=MESH,
                     workers=1, out=out, quantities=["strain_final"])
    assert again[0].wall_time == row["wall_time"]                   # resumed, not rerun
