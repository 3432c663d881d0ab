"""Compilation of the hot constitutive functions and of the residual (numba).

The residual evaluates the laws at a few hundred nodes thousands of times per
simulation. Each law is written once, as a pointwise function of floats with its
analytic derivative beside it in the law's module (:func:`pointwise`); the vectorised
methods of the laws and the transport residual and Jacobian are loops over those
functions (:func:`kernel`). numba (a runtime dependency) compiles both, cached on disk,
so that a residual is one call. The source is the same Python either way, and the
Python function stays the reference: ``f.py_func`` is always the uncompiled one, and
the tests compare the two.

Set the environment variable ``MOL_PAPER_JIT=0`` (before importing mol_paper) to run
the same source as plain Python (for debugging: a residual then costs milliseconds).
"""

from __future__ import annotations

import os
from collections.abc import Callable

import numpy as np

__all__ = ["kernel", "pointwise", "entry", "JIT"]

try:
    if os.environ.get("MOL_PAPER_JIT", "1").strip() in ("0", "false", "no", "off"):
        raise ImportError("disabled by MOL_PAPER_JIT")
    import numba
except ImportError:
    numba = None

#: True when the kernels are compiled (numba importable and not disabled)
JIT: bool = numba is not None


def pointwise(func: Callable | None = None, *, inline: bool = False) -> Callable:
    """``func`` (a function of floats and parameter arrays, called from compiled loops)
    compiled by numba, or ``func`` itself without numba. Division follows numpy's
    rules (inf/nan, no exception) in the compiled code.

    ``@pointwise(inline=True)``: numba copies the function into each compiled caller
    instead of compiling it on its own (for small functions with few callers: a
    function of its own costs ~0.05–0.1 s of compilation, an inlined copy the typing
    of its body once per call site)."""
    if func is None:
        return lambda f: pointwise(f, inline=inline)
    if numba is None:
        func.py_func = func
        return func
    options = dict(inline="always") if inline else {}
    return numba.njit(cache=True, error_model="numpy", **options)(func)


def kernel(func: Callable | None = None, *, scalar: Callable | None = None) -> Callable:
    """``func`` compiled by numba for 1-D float64 arrays (its first argument), or
    ``func`` itself without numba.

    The compiled function is called on 1-D arrays: other inputs (a law evaluated on a
    grid) are raveled to 1-D, with every array argument of the same shape, and the
    results reshaped. A single value (a 0-d input) goes to ``scalar`` if given, the
    pointwise function that ``func`` loops over with ``func``'s arguments (what the
    set-up of a run evaluates: one value each, the same compiled code as the loop's,
    without compiling the loop).
    Division follows numpy's rules (inf/nan, no exception) in both.
    """
    if func is None:
        return lambda f: kernel(f, scalar=scalar)
    compiled = func if numba is None else numba.njit(cache=True, error_model="numpy")(func)

    def call(x, *args):
        x = np.asarray(x, dtype=float)
        if x.ndim == 1:
            return compiled(x, *args)
        if x.ndim == 0 and scalar is not None:
            out = scalar(float(x), *(float(a) if isinstance(a, np.ndarray) and a.ndim == 0
                                     else a for a in args))
            if isinstance(out, tuple):
                return tuple(np.asarray(o, dtype=float) for o in out)
            return np.asarray(out, dtype=float)
        args = tuple(np.ravel(a).astype(float) if isinstance(a, np.ndarray)
                     and a.shape == x.shape else a for a in args)
        out = compiled(np.ravel(x), *args)
        if isinstance(out, tuple):
            return tuple(o.reshape(x.shape) if o.ndim else o for o in out)
        return out.reshape(x.shape)

    call.__name__, call.__qualname__, call.__doc__ = func.__name__, func.__qualname__, func.__doc__
    call.__module__ = func.__module__
    call.py_func = func
    call.compiled = compiled
    return call


def entry(table, j):
    """``table[j]``, or None when ``table`` is None.

    In compiled code a None argument is a type of its own: a function called with it
    is compiled for that case alone, and numba drops the branches an ``x is None``
    test rules out before it types them (the kernels do not compile what a None
    table switches off)."""
    return None if table is None else table[j]


if numba is not None:
    @numba.extending.overload(entry, jit_options=dict(error_model="numpy"))
    def _entry(table, j):
        if isinstance(table, numba.types.NoneType):
            return lambda table, j: None
        return lambda table, j: table[j]
