"""The quantities of interest of the main scenes pinned: immersion of plain and coated
MondiCF, the curl test of plain and top-coated MondiCF, each with every retention law,
and the fibers alone against the closed form of eq. 2.18 (scenes, values and tolerances:
``tests/pins.py``). Tight enough that +0.3 % of any physical parameter moves pins of at
least two scenes outside their tolerance (``benchmarks/sensitivity_audit.py``, table in
``docs/validation.md``)."""

import pytest
from pins import BASE, PINS, cases, run

_RUNS: dict = {}


def _quantities(scene, law):
    # each (scene, law) simulated once per test session, shared by its pins
    if (scene, law) not in _RUNS:
        _RUNS[(scene, law)] = run(BASE, scene, law)
    return _RUNS[(scene, law)]


def _param(key):
    scene, law, name = key
    marks = () if law == "linear" else (pytest.mark.slow,)
    return pytest.param(key, id=f"{scene}-{law}-{name}", marks=marks)


def test_every_case_is_pinned():
    assert {(s, law) for s, law, _ in PINS} == set(cases())


@pytest.mark.parametrize("key", [_param(k) for k in PINS])
def test_pinned_quantity(key):
    value, tol = PINS[key]
    got = _quantities(*key[:2])[key[2]]
    assert got == pytest.approx(value, rel=tol), (key, got, value, got / value - 1)
