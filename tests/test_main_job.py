import re

import pytest
from tolerances import MASS_BALANCE

import mol_paper.__main__ as main_job


def _number(pattern, text):
    match = re.search(pattern, text)
    assert match, (pattern, text)
    return float(match.group(1))


def test_readme_main_job_prints_the_converged_numbers(tmp_path, capsys):
    """The printed summary on 24 nodes to 4 s against the same job on the default 200
    nodes (measured: liquid enters the paper at 0.08614 s, fibers 50 % / 95 % at 1.115 /
    3.159 s, 31.03 ml/m² absorbed). 24 nodes are within 1.5e-3 (the onset) and the
    4-digit print (the others) of that; the tolerances are 2× that."""
    out = tmp_path / "fig.png"
    assert main_job.main(["--nodes", "24", "--t-end", "4", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    onset = _number(r"liquid enters the paper at ([0-9.e+-]+) s", text)
    assert _number(r"plain paper: ([0-9.e+-]+) s", text) == 0.0
    assert _number(r"onset delay ([0-9.e+-]+) s", text) == onset
    assert onset == pytest.approx(0.08614, rel=3e-3)
    assert _number(r"50 % at ([0-9.e+-]+) s", text) == pytest.approx(1.115, rel=1e-3)
    assert _number(r"95 % at ([0-9.e+-]+) s", text) == pytest.approx(3.159, rel=1e-3)
    assert _number(r"absorbed ([0-9.e+-]+) ml/m²", text) == pytest.approx(31.03, rel=1e-3)
    assert _number(r"/ absorbed = ([0-9.e+-]+)", text) <= MASS_BALANCE
    assert _number(r"IDA: ([0-9]+) steps", text) > 0
    assert out.stat().st_size > 10_000


@pytest.mark.parametrize("argv, fragments", [
    (["--nodes", "2"], ["error: --nodes: Mesh.n_nodes = 2 must be an integer ≥ 4"]),
    (["--nodes", "abc"], ["--nodes", "abc"]),
    (["--out", "x.txt"], ["--out", "'.txt'", ".png"]),
    (["--out", "no/such/fig.png"], ["--out", "does not exist"]),
    (["--t-end", "nan"], ["--t-end", "finite"]),
    (["--t-end", "0"], ["error: --t-end = 0 must be a finite time > 1e-05 s"]),
])
def test_main_job_refuses_bad_arguments_in_one_line_before_running(
        argv, fragments, capsys, monkeypatch):
    def no_run(*a, **k):
        raise AssertionError("simulated despite a bad argument")
    monkeypatch.setattr(main_job.mp, "simulate", no_run)
    assert main_job.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("python -m mol_paper: error: "), err
    for f in fragments:
        assert f in err, err


def test_main_job_help_gives_the_defaults_in_plain_text(capsys):
    """``python -m mol_paper --help``: a usage line with named values, the defaults, and
    no reStructuredText markup from the module docstring."""
    with pytest.raises(SystemExit) as e:
        main_job.main(["--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: python -m mol_paper [-h] [--nodes N] [--t-end SECONDS] "
                          "[--out FILE]")
    text = " ".join(out.split())
    assert "(default 200)" in text and "(default 10)" in text
    assert "(default immersion_coated_mondicf.png)" in text and "``" not in text


def test_main_job_says_which_times_a_short_run_did_not_reach(tmp_path, capsys):
    """To 0.05 s the liquid has not crossed the coating and the fibers are far from
    half full: the summary says "not reached", never "nan s"."""
    assert main_job.main(["--nodes", "20", "--t-end", "0.05",
                          "--out", str(tmp_path / "o.png")]) == 0
    text = capsys.readouterr().out
    assert "nan" not in text
    assert "enters the paper at – (not reached)" in text
    assert "50 % at – (not reached), 95 % at – (not reached)" in text
