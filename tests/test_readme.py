"""README's first Python example runs as written (and says what it claims)."""

import pathlib
import re

import numpy as np
import pytest

README = pathlib.Path(__file__).parents[1] / "README.md"


@pytest.mark.slow
def test_readme_quick_example_runs():
    block = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)[0]
    env = {}
    exec(compile(block, "README.md", "exec"), env)   # noqa: S102 -- our own README
    assert env["curl"].events["dose_absorbed"] == pytest.approx(0.0242, abs=5e-5)
    np.testing.assert_allclose(env["strain"], env["sol"].strain)
