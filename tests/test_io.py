"""NetCDF round trip and CSV export of solutions."""

import csv
import dataclasses
import json
import math
import pathlib

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import io
from mol_paper import presets as P
from mol_paper.studies.sweep import output_times

xr = pytest.importorskip("xarray")

MESH = mp.Mesh(12)
ARRAYS = ("t", "z", "layer", "capillary_pressure", "pore_saturation", "fiber_saturation",
          "absorbed_volume", "liquid_volume", "mass_balance_error", "strain", "curvature",
          "hygro_strain")


@pytest.fixture(scope="module")
def curl():
    coating = dataclasses.replace(P.COATING, thickness=5e-6)
    scene = mp.CurlTest(mp.Sheet(P.MONDI_CF, coating, "top"), P.ML4, dose=4e-6)
    return mp.simulate(scene, 0.2, t_eval=output_times(0.2, 10), mesh=MESH)


@pytest.fixture(scope="module")
def duplex():
    scene = mp.Scene(mp.Sheet(P.MONDI_NF), P.ML1,
                     (mp.Dose("top", 2e-6), mp.Dose("bottom", 2e-6, start=0.01, name="back")))
    return mp.simulate(scene, 0.05, t_eval=output_times(0.05, 10), mesh=MESH,
                       solver=mp.IDA(rtol=1e-5))


def _assert_equal(a, b):
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape and np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), name
    assert a.events == b.events and a.stats == b.stats and a.settings == b.settings
    assert a.scene == b.scene and type(a.scene) is type(b.scene)
    assert (a.status, a.message) == (b.status, b.message)
    assert np.array_equal(a.mean_pore_saturation("paper"), b.mean_pore_saturation("paper"))
    assert np.array_equal(a.mean_fiber_saturation(), b.mean_fiber_saturation())


@pytest.mark.parametrize("which", ["curl", "duplex"])
def test_netcdf_round_trip(which, request, tmp_path):
    sol = request.getfixturevalue(which)
    path = mp.save(sol, tmp_path / "sol.nc")
    back = mp.load(path)
    _assert_equal(sol, back)
    assert back.curvature[-1] < 0 if which == "curl" else back.events["back"] > 0.01


def test_round_trip_of_a_symmetric_immersion(tmp_path):
    sol = mp.simulate(mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW), 0.02,
                      t_eval=output_times(0.02, 10), mesh=MESH)
    _assert_equal(sol, mp.load(mp.save(sol, tmp_path / "imm.nc")))


def test_dataset_has_units_long_names_and_attributes(curl):
    ds = io.to_dataset(curl)
    assert ds["t"].attrs["units"] == "s" and ds["z"].attrs["units"] == "m"
    assert ds["pore_saturation"].dims == ("t", "node")
    for name in ("capillary_pressure", "pore_saturation", "strain", "curvature",
                 "absorbed_volume"):
        assert ds[name].attrs["units"] and ds[name].attrs["long_name"]
    assert ds.attrs["mol_paper_version"] == mp.__version__
    scene = io.scene_from_dict(io.from_json(ds.attrs["scene"]))
    assert scene == curl.scene
    assert "steps" in ds.attrs["stats"] and "rtol" in ds.attrs["settings"]


def test_load_refuses_other_netcdf(tmp_path):
    xr.Dataset({"x": ("t", np.arange(3.0))}).to_netcdf(tmp_path / "x.nc", engine="scipy")
    with pytest.raises(ValueError, match="not a mol_paper solution"):
        mp.load(tmp_path / "x.nc")


def test_csv_time_series(curl, tmp_path):
    path = mp.save_csv(curl, tmp_path / "sol.csv")
    with path.open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["t [s]", "mean pore saturation paper [-]",
                       "mean pore saturation coating [-]", "mean fiber saturation [-]",
                       "absorbed volume [m3/m2]", "strain [-]", "curvature [1/m]"]
    data = np.array(rows[1:], dtype=float)
    assert data.shape == (len(curl.t), 7)
    assert np.array_equal(data[:, 0], curl.t) and np.array_equal(data[:, 6], curl.curvature)
    assert np.array_equal(data[:, 2], curl.mean_pore_saturation("coating"))


def test_plain_sheet_csv_has_no_coating_column(duplex, tmp_path):
    header = mp.save_csv(duplex, tmp_path / "d.csv").read_text().splitlines()[0]
    assert "coating" not in header and header.endswith("curvature [1/m]")


def test_solution_methods_write_the_same_files(tmp_path):
    sol = mp.simulate(mp.CurlTest(mp.Sheet(P.MONDI_CF), P.ML4), 0.05, mesh=mp.Mesh(20))
    sol.to_csv(tmp_path / "a.csv")
    mp.save_csv(sol, tmp_path / "b.csv")
    assert (tmp_path / "a.csv").read_text() == (tmp_path / "b.csv").read_text()
    sol.save(tmp_path / "a.nc")
    back = mp.load(tmp_path / "a.nc")
    np.testing.assert_array_equal(back.curvature, sol.curvature)
    np.testing.assert_array_equal(back.weights, sol.weights)


def test_round_trip_of_media_with_retention_laws(tmp_path):
    """Brooks–Corey and van Genuchten media survive the scene's plain-data form (JSON)
    and a NetCDF round trip (they used to come back as dicts that Medium refused)."""
    paper = dataclasses.replace(P.MONDI_CF, retention=mp.VanGenuchten(2e-6, 2.5))
    coating = dataclasses.replace(P.COATING, retention=mp.BrooksCorey(2e-7, 1.5, "burdine"))
    scene = mp.Immersion(mp.Sheet(paper, coating, "top"), P.DW)
    assert io.scene_from_dict(json.loads(json.dumps(io.scene_to_dict(scene)))) == scene
    sol = mp.simulate(scene, 1e-3, t_eval=output_times(1e-3, 5), mesh=MESH)
    path = tmp_path / "laws.nc"
    sol.save(path)
    _assert_equal(sol, mp.load(path))


# ---------------------------------------------------------------- file layout and names

def test_profiles_are_on_a_node_dimension_and_selectable_by_z(curl, tmp_path):
    """z has a duplicate at the coating–paper interface: it is a coordinate of the node
    dimension, not its index, so selection by z works as the docs show."""
    ds = xr.open_dataset(mp.save(curl, tmp_path / "c.nc"))
    assert np.any(np.diff(ds.z.values) == 0)                    # the interface, twice
    assert ds.pore_saturation.dims == ("t", "node")
    assert set(ds.coords) >= {"t", "z", "layer", "weight"}
    f = ds.pore_saturation
    # nearest position (the docs' recipe), and interpolation within one layer
    k = int(abs(ds.z - 5e-5).argmin("node"))
    np.testing.assert_array_equal(f.isel(node=k).values, curl.pore_saturation[:, k])
    paper = f.where(ds.layer == "paper", drop=True).swap_dims(node="z")
    z0 = 0.5 * (curl.z[3] + curl.z[4])
    np.testing.assert_allclose(paper.interp(z=z0).values, 0.5 * (
        curl.pore_saturation[:, 3] + curl.pore_saturation[:, 4]), rtol=1e-12, atol=1e-15)
    # the thickness average of the docs is the Solution's
    mean = (f * ds.weight).where(ds.layer == "paper").sum("node") / \
        ds.weight.where(ds.layer == "paper").sum()
    np.testing.assert_allclose(mean.values, curl.mean_pore_saturation("paper"), rtol=1e-13)


def test_attributes_are_strict_json(curl, tmp_path):
    ds = xr.open_dataset(mp.save(curl, tmp_path / "c.nc"))

    def refuse(constant):
        raise ValueError(f"non-standard JSON constant {constant}")
    for name in ("scene", "settings", "stats", "events"):
        json.loads(ds.attrs[name], parse_constant=refuse)      # strict parsers accept it
    scene = json.loads(ds.attrs["scene"])
    assert scene["sheet"]["coating"]["chi_E"] == "inf"          # documented encoding
    assert io.from_json(ds.attrs["scene"])["sheet"]["coating"]["chi_E"] == float("inf")
    assert mp.load(tmp_path / "c.nc").scene == curl.scene


def test_files_of_the_first_layout_still_load():
    """tests/data/solution_format1.nc was written by the first layout (z as the profiles'
    dimension, Infinity in the JSON attributes): a curl test, MondiCF with 5 µm coating
    on top, ML4, 4 ml/m², 12 nodes, to 0.2 s."""
    old = mp.load(pathlib.Path(__file__).parent / "data" / "solution_format1.nc")
    assert old.pore_saturation.shape == (24, 14) and old.scene.dose == 4e-6
    assert old.curvature[-1] == pytest.approx(-91.55215075894813, rel=1e-12)
    assert old.strain[-1] == pytest.approx(0.0018847575430045991, rel=1e-12)


@pytest.mark.parametrize("name", ["x.h5", "x.nc4", "x.txt", "x"])
def test_save_refuses_suffixes_it_does_not_write(curl, tmp_path, name):
    with pytest.raises(ValueError, match=r"\.nc: NetCDF.*\.csv: CSV"):
        curl.save(tmp_path / name)
    with pytest.raises(ValueError, match="suffix"):
        mp.save(curl, tmp_path / name)
    assert not (tmp_path / name).exists()


def test_suffixes_are_case_insensitive_and_pick_the_format(curl, tmp_path):
    curl.save(tmp_path / "a.CSV")
    assert (tmp_path / "a.CSV").read_text().startswith("t [s],")
    mp.save(curl, tmp_path / "b.csv")
    assert (tmp_path / "b.csv").read_text() == (tmp_path / "a.CSV").read_text()
    curl.save(tmp_path / "a.NC")
    assert (tmp_path / "a.NC").read_bytes()[:3] == b"CDF"
    _assert_equal(curl, mp.load(tmp_path / "a.NC"))
    assert set(io.SAVE_SUFFIXES) == {".nc", ".csv"}
    with pytest.raises(ValueError, match="suffix"):
        mp.save_csv(curl, tmp_path / "a.nc")


def test_save_refuses_a_missing_folder(curl, tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        curl.save(tmp_path / "no" / "such" / "x.nc")
    assert not (tmp_path / "no").exists()


def test_load_says_what_it_reads(curl, tmp_path):
    curl.save(tmp_path / "r.csv")
    with pytest.raises(ValueError, match="load reads the NetCDF files that save writes"):
        mp.load(tmp_path / "r.csv")
    (tmp_path / "junk.nc").write_text("not a netcdf file")
    with pytest.raises(ValueError, match="not a NetCDF file"):
        mp.load(tmp_path / "junk.nc")
    with pytest.raises(FileNotFoundError, match="no such file"):
        mp.load(tmp_path / "missing.nc")


def _one_line_naming(err, path):
    text = str(err.value)
    assert text.startswith(str(path)) and "\n" not in text, text
    return text


def test_load_names_the_file_and_what_is_wrong_in_one_line(curl, tmp_path, monkeypatch):
    good = curl.save(tmp_path / "good.nc")
    ds = xr.load_dataset(good)
    cases = {}
    ds.drop_vars("fiber_saturation").to_netcdf(tmp_path / "novar.nc", engine="scipy")
    cases["novar.nc"] = "without the variable fiber_saturation"
    ds2 = ds.copy()
    ds2.attrs = {k: v for k, v in ds.attrs.items() if k not in ("scene", "stats")}
    ds2.to_netcdf(tmp_path / "noattr.nc", engine="scipy")
    cases["noattr.nc"] = "without the attributes stats, scene"
    ds3 = ds.copy()
    ds3.attrs["format"] = "mol_paper.solution/9"
    ds3.to_netcdf(tmp_path / "future.nc", engine="scipy")
    cases["future.nc"] = (r"layout 'mol_paper.solution/9', which this version of mol_paper "
                          r"\(.*\) does not know \(a newer one\?\); it reads "
                          r"mol_paper.solution/2 and mol_paper.solution/1")
    ds4 = ds.copy()
    ds4.attrs["scene"] = "{not json"
    ds4.to_netcdf(tmp_path / "badjson.nc", engine="scipy")
    cases["badjson.nc"] = "the attribute 'scene' is not valid JSON"
    data = good.read_bytes()
    (tmp_path / "trunc.nc").write_bytes(data[: len(data) // 2])
    cases["trunc.nc"] = f"cannot be read, truncated or damaged \\({len(data) // 2} bytes"
    (tmp_path / "garbage.nc").write_bytes(b"hello world\n")
    cases["garbage.nc"] = r"not a NetCDF file \(it starts with b'hello wo'\)"
    (tmp_path / "study.jsonl").write_text('{"case": 0}\n')
    cases["study.jsonl"] = (r"not a NetCDF file .*a study's results file\? JSON lines: "
                            r"read it with mol_paper.SweepResult.load")
    for name, match in cases.items():
        with pytest.raises(ValueError, match=match) as err:
            mp.load(tmp_path / name)
        text = _one_line_naming(err, tmp_path / name)
        assert "install" not in text and "dtype" not in text, text
    monkeypatch.setattr(io, "_netcdf4_reader", lambda: False)
    (tmp_path / "h5.nc").write_bytes(b"\x89HDF\r\n\x1a\n" + bytes(100))
    with pytest.raises(ValueError, match=r"NetCDF 4 \(HDF5\) file; reading it needs h5netcdf"
                       ) as err:
        mp.load(tmp_path / "h5.nc")
    _one_line_naming(err, tmp_path / "h5.nc")


def test_csv_writes_no_negative_zero(curl, tmp_path):
    """The dry start's curvature is −0.0 (−(…)·0); the CSV wrote "-0.0"."""
    assert math.copysign(1.0, curl.curvature[0]) == -1.0 and curl.curvature[0] == 0.0
    text = curl.to_csv(tmp_path / "c.csv").read_text()
    assert "-0.0," not in text and not any(ln.endswith(",-0.0") for ln in text.splitlines())
    assert text.splitlines()[1].endswith(",0.0")


def test_writers_return_the_path_they_wrote(tmp_path):
    """``Solution.save``/``to_csv`` return the path written, as ``SweepResult.to_csv``
    does, so a script can hand it on."""
    sol = mp.simulate(mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW), 0.01, mesh=mp.Mesh(20))
    for write, name in ((sol.to_csv, "a.csv"), (sol.save, "b.csv")):
        out = write(tmp_path / name)
        assert out == tmp_path / name and out.stat().st_size > 0
