"""IDA's own counters and settings that scikit-sundae does not expose, read through ctypes.

A benchmark-only diagnostic: scikit-sundae 1.2 reports only ``nfev``/``njev``. This
module finds the ``IDAMem`` pointer of a scikit-sundae solver (the first field of its
Cython extension object after the object header and the method table) and calls
SUNDIALS' ``IDAGet*`` / ``IDASet*`` functions of the IDA library that scikit-sundae
ships. The pointer is checked on first use (the step count it reports must equal an
independent count), and :func:`capture` records every solver a run creates.
"""

from __future__ import annotations

import contextlib
import ctypes
import glob
import os

import sksundae

_LIBDIR = os.path.join(os.path.dirname(sksundae.__file__), "..", "scikit_sundae.libs")
LIB = ctypes.CDLL(glob.glob(os.path.join(_LIBDIR, "libsundials_ida-*.so*"))[0])
_MEM_OFFSET = 24   # PyObject header (16 bytes) + Cython vtable pointer (8 bytes)

_LONG = ("NumSteps", "NumErrTestFails", "NumNonlinSolvConvFails", "NumResEvals",
         "NumNonlinSolvIters", "NumLinSolvSetups", "NumJacEvals", "NumStepSolveFails")
_INT = ("LastOrder", "CurrentOrder")
_REAL = ("LastStep", "CurrentStep", "CurrentTime", "ActualInitStep")


def mem(solver) -> ctypes.c_void_p:
    """The ``IDAMem`` of a ``sksundae.ida.IDA`` (after ``init_step``)."""
    inner = solver._IDA__IDA
    return ctypes.c_void_p(ctypes.c_void_p.from_address(id(inner) + _MEM_OFFSET).value)


def get(m, name: str):
    """One ``IDAGet<name>`` value of the IDA memory ``m``."""
    box = (ctypes.c_long() if name in _LONG else ctypes.c_int() if name in _INT
           else ctypes.c_double())
    flag = getattr(LIB, "IDAGet" + name)(m, ctypes.byref(box))
    if flag != 0:
        raise RuntimeError(f"IDAGet{name} returned {flag}")
    return box.value


def stats(m) -> dict:
    """IDA's counters of one solver."""
    return {name: get(m, name) for name in _LONG}


def set_option(m, name: str, *values) -> None:
    """Call ``IDASet<name>(m, *values)`` (floats as double, ints as int)."""
    args = [ctypes.c_double(v) if isinstance(v, float) else ctypes.c_int(v) for v in values]
    flag = getattr(LIB, "IDASet" + name)(m, *args)
    if flag != 0:
        raise RuntimeError(f"IDASet{name}{values} returned {flag}")


@contextlib.contextmanager
def capture(settings: dict | None = None, tracer_factory=None):
    """Within the block every ``sksundae.ida.IDA`` made is recorded (yields the list of
    ``(solver, tracer)``); ``settings`` (``{name: args}``) are applied through
    ``IDASet<name>`` after each ``init_step``; ``tracer_factory(options)`` may wrap the
    residual function (returns a callable ``tracer(resfn) -> resfn`` with ``.solver``)."""
    original = sksundae.ida.IDA
    made = []

    class Recorded(original):
        def __init__(self, resfn, **options):
            tracer = tracer_factory(options) if tracer_factory else None
            if tracer is not None and options.get("eventsfn") is not None:
                options = dict(options, eventsfn=tracer.wrap_events(options["eventsfn"]))
            super().__init__(tracer.wrap(resfn) if tracer else resfn, **options)
            self.tracer = tracer
            made.append((self, tracer))

        def init_step(self, t0, y0, yp0):
            out = super().init_step(t0, y0, yp0)
            m = mem(self)
            if get(m, "NumSteps") != 0:
                raise RuntimeError("the IDAMem pointer does not read a fresh solver")
            for name, args in (settings or {}).items():
                set_option(m, name, *args)
            if self.tracer is not None:
                self.tracer.mem = m
            return out

    sksundae.ida.IDA = Recorded
    try:
        yield made
    finally:
        sksundae.ida.IDA = original
