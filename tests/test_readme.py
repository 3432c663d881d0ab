"""Docs that run: every Python snippet of README.md and docs/*.md is executed (in a fresh
folder holding the example data files), the numbers their comments claim are checked,
the README's command lines are run (or parsed, where a run is long), and the API's
docstrings name what they hold."""

import os
import pathlib
import re
import shlex
import shutil

import numpy as np
import pytest

import mol_paper as mp

ROOT = pathlib.Path(__file__).parents[1]
README = ROOT / "README.md"
DOCS = sorted((ROOT / "docs").glob("*.md"))


def _blocks(path, lang="python"):
    """The fenced code blocks of ``path`` in language ``lang`` ("": unlabelled)."""
    blocks, current, fence = [], [], None
    for line in path.read_text().splitlines(keepends=True):
        if line.startswith("```"):
            if fence is None:
                fence, current = line[3:].strip(), []
            else:
                if fence == lang:
                    blocks.append("".join(current))
                fence = None
        elif fence is not None:
            current.append(line)
    assert fence is None, f"{path.name}: a code block is not closed"
    return blocks


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """A fresh folder with the examples' data files where the snippets expect them."""
    shutil.copytree(ROOT / "examples" / "data", tmp_path / "examples" / "data")
    shutil.copy(ROOT / "examples" / "study.toml", tmp_path / "examples" / "study.toml")
    monkeypatch.chdir(tmp_path)
    import matplotlib
    matplotlib.use("Agg")
    return tmp_path


def _run(path, blocks):
    env = {}
    for k, block in enumerate(blocks):
        exec(compile(block, f"{path.name} python block {k + 1}", "exec"), env)  # noqa: S102
    return env


def test_every_readme_and_docs_page_is_covered():
    assert len(_blocks(README)) >= 3
    assert DOCS and all(_blocks(p) for p in DOCS if p.name == "output_files.md")


@pytest.mark.slow
def test_readme_python_snippets_run_and_say_what_they_claim(workdir):
    env = _run(README, _blocks(README))
    # "0.02413 s" (kink_smoothing 0.03; 0.02418 at the former 0.1, 0.02413 at no rounding)
    assert env["curl"].events["dose_absorbed"] == pytest.approx(0.02413, abs=5e-6)
    np.testing.assert_allclose(env["strain"], env["sol"].strain)
    fit = env["fit"]                                    # "r_α ≈ 1.00 µm, n ≈ 2.47"
    assert fit.parameters["alpha_radius"] == pytest.approx(1.00e-6, abs=0.005e-6)
    assert fit.parameters["n"] == pytest.approx(2.47, abs=0.005)
    d = env["cal"].values["paper.fiber_diffusivity"]   # "D ≈ 4.0e-12 m²/s"
    assert d == pytest.approx(4.0e-12, abs=0.05e-12)
    assert len(env["res"]) == 15 and not env["res"].failed
    assert (workdir / "study.jsonl").exists() and (workdir / "fig6_11.png").exists()
    assert (workdir / "run.nc").exists() and (workdir / "run.csv").exists()


@pytest.mark.parametrize("page", DOCS, ids=lambda p: p.name)
def test_docs_python_snippets_run(page, workdir):
    _run(page, _blocks(page))


def test_output_files_snippets_print_what_the_page_says(workdir):
    """docs/output_files.md: "0.016 here; the mean reaches 0.020" (a 40-node curl test to
    1 s at IDA's defaults)."""
    page = ROOT / "docs" / "output_files.md"
    env = _run(page, _blocks(page))
    # printed to two significant digits: half a unit of the last digit (the run itself is
    # reproducible to IDA's tolerance, ~1e-6 of these numbers)
    assert float(abs(env["plain_mean"] - env["mean_paper"]).max()) == pytest.approx(0.016,
                                                                                    abs=5e-4)
    assert float(env["mean_paper"].max()) == pytest.approx(0.020, abs=5e-4)


def _commands(path):
    """The ``mol-paper ...`` command lines of the unlabelled blocks, continuations joined,
    as argument lists (comments dropped)."""
    out = []
    for block in _blocks(path, ""):
        for line in block.replace("\\\n", " ").splitlines():
            args = shlex.split(line, comments=True)
            if args and args[0] == "mol-paper":
                out.append(args[1:])
    return out


@pytest.mark.slow
def test_readme_command_lines_run(workdir, capsys):
    from mol_paper import cli
    commands = _commands(README)
    assert [c[0] for c in commands] == ["presets", "run", "sweep"]
    for args in commands:
        if args[0] == "sweep":
            # parsed and its study file read and built; the 15 cases run in test_examples
            ns = cli._parser().parse_args(args)
            doc = cli._read_study(pathlib.Path(ns.study))
            cli.build_run(doc["base"], lambda k: f"base.{k}")
            assert ns.workers == 2
        else:
            assert cli.main(args) == 0, capsys.readouterr().err
    assert (workdir / "result.nc").exists() and (workdir / "fig.png").exists()


def test_package_docstring_maps_the_api():
    doc = mp.__doc__
    missing = [n for n in mp.__all__ if n != "__version__" and n not in doc]
    assert not missing, f"mol_paper's docstring does not mention {missing}"
    assert len(doc.splitlines()) > 30


def test_solution_docstring_names_every_attribute():
    sol = mp.simulate(mp.Immersion(mp.Sheet(mp.presets.MONDI_CF), mp.presets.DW), 1e-3,
                      mesh=mp.Mesh(8))
    public = [n for n in dir(sol) if not n.startswith("_")
              and not callable(getattr(type(sol), n, None))]
    doc = mp.Solution.__doc__
    missing = [n for n in public if not re.search(rf"\b{n}\b", doc)]
    assert not missing, f"Solution's docstring does not list {missing}"
    assert {"scene", "settings", "success"} <= set(public)


def test_example_data_files_are_what_their_generator_writes():
    import importlib.util
    spec = importlib.util.spec_from_file_location(
        "make_synthetic_mip", ROOT / "examples" / "data" / "make_synthetic_mip.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.export_text() == (ROOT / "examples" / "data" / "mip_synthetic.csv").read_text()


def test_examples_readme_lists_the_data_files():
    text = (ROOT / "examples" / "README.md").read_text()
    for f in (ROOT / "examples" / "data").iterdir():
        if f.suffix in (".csv", ".py"):
            assert f.name in text, f.name
    assert os.path.exists(ROOT / "examples" / "data" / "curl_deflection_synthetic.csv")
