"""Optional compilation of the hot constitutive kernels (extra ``fast``: numba).

The residual evaluates a handful of small vectorised laws thousands of times per
simulation on arrays of a few hundred entries; in numpy each costs ~10 ufunc calls of
~1–2 µs, which is most of a residual. With numba installed (``pip install
mol_paper[fast]``), :func:`kernel` compiles such a function once (cached on disk), so
that each costs one call. The source is the same numpy code either way, and the
Python function stays the reference: ``f.py_func`` is always the uncompiled one, and
the tests compare the two.

Set the environment variable ``MOL_PAPER_JIT=0`` (before importing mol_paper) to use
plain numpy even when numba is installed.
"""

from __future__ import annotations

import os
from collections.abc import Callable

__all__ = ["kernel", "JIT"]

try:
    if os.environ.get("MOL_PAPER_JIT", "1").strip() in ("0", "false", "no", "off"):
        raise ImportError("disabled by MOL_PAPER_JIT")
    import numba
except ImportError:
    numba = None

#: True when the kernels are compiled (numba importable and not disabled)
JIT: bool = numba is not None


def kernel(func: Callable) -> Callable:
    """``func`` compiled by numba for 1-D float64 arrays (its first argument), or
    ``func`` itself without numba.

    The compiled function is called for 1-D first arguments only; 0-d inputs (a law
    evaluated at a scalar) take the Python function, which numba does not index.
    Division follows numpy's rules (inf/nan, no exception) in both.
    """
    if numba is None:
        func.py_func = func
        return func
    compiled = numba.njit(cache=True, error_model="numpy")(func)

    def call(x, *args):
        return compiled(x, *args) if x.ndim == 1 else func(x, *args)

    call.__name__, call.__qualname__, call.__doc__ = func.__name__, func.__qualname__, func.__doc__
    call.__module__ = func.__module__
    call.py_func = func
    return call
