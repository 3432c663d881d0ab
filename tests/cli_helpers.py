"""What the command-line tests share."""

from mol_paper.cli import main

#: a run small enough for a usage test
SMALL = ["--nodes", "12", "--t-end", "0.02", "--outputs-per-decade", "10"]


def usage_error(capsys, argv, *fragments) -> str:
    """``mol-paper argv`` fails with exit status 2 and one line on stderr (no traceback)
    holding every fragment; that line."""
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    for f in fragments:
        assert f in err, err
    return err
