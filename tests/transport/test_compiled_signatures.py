"""Each compiled function is compiled for one signature per kind of run.

numba compiles a function once per distinct tuple of argument types: a call site that
passes an int where the others pass a float, or a literal where the others pass a
variable, costs a second compilation of the function and of everything inlined into it
on a first run (an empty cache). The standard scenes (plain, coated, curl test,
wicking, backward Euler; run with an empty numba cache), whose laws are all linear,
must leave every compiled function with exactly one signature; a stack with other laws
adds at most one more, which differs only in the ``kinds`` table (None for an
all-linear stack, see :mod:`mol_paper.transport.compiled`).
"""

import json
import os
import subprocess
import sys

import pytest

from mol_paper.laws import kernels

SCRIPT = r"""
import dataclasses, json, sys
import mol_paper as mp
from mol_paper import presets as P
from numba.core.registry import CPUDispatcher

def signatures():
    out = {}
    for name, m in list(sys.modules.items()):
        if not name.startswith("mol_paper"):
            continue
        for v in list(vars(m).values()):
            d = v if isinstance(v, CPUDispatcher) else getattr(v, "compiled", None)
            if isinstance(d, CPUDispatcher) and d.py_func.__module__ == name:
                out[f"{name}.{d.py_func.__qualname__}"] = [[str(a) for a in s]
                                                          for s in d.signatures]
    return out

mesh = mp.Mesh(20)
paper = mp.Sheet(P.MONDI_CF, P.COATING, "none")
mp.simulate(mp.Immersion(paper, P.DW), 0.05, mesh=mesh)
mp.simulate(mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW), 0.05, mesh=mesh)
mp.simulate(mp.CurlTest(paper, P.ML4), 0.05, mesh=mesh)
mp.simulate(mp.Wicking(P.MONDI_CF, P.DW, 0.05), 0.05, mesh=mesh)
mp.simulate(mp.Wicking(P.MONDI_CF, P.DW, 0.05, 90.0), 0.05, mesh=mesh)
mp.simulate(mp.Immersion(paper, P.DW), 0.01, mesh=mesh, solver=mp.BackwardEuler(dt=0.005))
linear = signatures()
vg = dataclasses.replace(P.MONDI_CF, retention=mp.VanGenuchten(2e-6, 2.5))
bc = dataclasses.replace(P.COATING, retention=mp.BrooksCorey(2e-7, 1.5, "burdine"))
mp.simulate(mp.Immersion(mp.Sheet(vg, bc, "top"), P.DW), 0.05, mesh=mesh)
print(json.dumps(dict(linear=linear, mixed=signatures())))
"""


@pytest.mark.slow
@pytest.mark.skipif(not kernels.JIT, reason="numba not installed or disabled")
def test_one_signature_per_compiled_function(tmp_path):
    # an empty cache: every function compiles (code loaded from the cache is compiled
    # only for its callers' signatures, and its callees not at all)
    env = dict(os.environ, MOL_PAPER_JIT="1", NUMBA_CACHE_DIR=str(tmp_path))
    out = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True,
                         text=True, check=True, timeout=900)
    got = json.loads(out.stdout.strip().splitlines()[-1])
    linear, mixed = got["linear"], got["mixed"]
    assert len(linear) > 10   # the enumeration finds the compiled functions
    many = {name: sigs for name, sigs in linear.items() if len(sigs) > 1}
    assert not many, f"compiled for more than one signature by the standard scenes: {many}"
    for name, sigs in mixed.items():
        assert len(sigs) <= 2, (name, sigs)
        if len(sigs) == 2:
            differ = [(a, b) for a, b in zip(*sigs, strict=True) if a != b]
            assert differ and all("none" in (a, b) for a, b in differ), (name, sigs)
