import pytest

import mol_paper.__main__ as main_job


def test_readme_main_job_runs(tmp_path, capsys):
    out = tmp_path / "fig.png"
    assert main_job.main(["--nodes", "16", "--t-end", "0.5", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "onset delay" in text and "mass balance" in text
    assert out.stat().st_size > 10_000


@pytest.mark.parametrize("argv, fragments", [
    (["--nodes", "2"], ["--nodes 2", "Mesh.n_nodes"]),
    (["--nodes", "abc"], ["--nodes", "abc"]),
    (["--out", "x.txt"], ["--out", "'.txt'", ".png"]),
    (["--out", "no/such/fig.png"], ["--out", "does not exist"]),
    (["--t-end", "nan"], ["--t-end", "finite"]),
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
