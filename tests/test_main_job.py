import mol_paper.__main__ as main_job


def test_readme_main_job_runs(tmp_path, capsys):
    out = tmp_path / "fig.png"
    assert main_job.main(["--nodes", "16", "--t-end", "0.5", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "onset delay" in text and "mass balance" in text
    assert out.stat().st_size > 10_000
