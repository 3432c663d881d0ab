"""numba's first-run compile time, in total and per compiled function, this code against
an older checkout, side by side.

The first run is :func:`immersion_cost.compile_time`'s: import mol_paper and a 20-node
coated immersion to 0.01 s in its own process with an empty numba cache
(``NUMBA_CACHE_DIR`` a fresh folder), then the same with that cache filled; ``--rounds``
interleaved rounds of this code and of ``--before`` (the medians are written). The
per-function table comes from one more cold run of each, in which a listener on numba's
``numba:compile`` events charges each compiled function the CPU time of its compilation
less that of the functions compiled inside it (its callees: numba compiles a callee
while it types the caller), with how often it was compiled (one per signature).

Writes benchmarks/results/compile_cost.csv (docs/performance.md's compile-time table is
generated from it by make_tables.py).

Usage: python benchmarks/compile_cost.py --before PATH [--rounds 3]
       (PATH: e.g. ``git archive f6c8d28 | tar -x -C /tmp/before``)
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile

import numpy as np
from _results import RESULTS, write_csv  # benchmarks/_results.py (this folder is on sys.path)
from immersion_cost import HERE, compile_time

PROBE = r"""
import collections, json, time
from numba.core import event
stack, own, count = [], collections.Counter(), collections.Counter()

class Charge(event.Listener):
    def on_start(self, ev):
        stack.append([time.process_time(), 0.0])

    def on_end(self, ev):
        t0, inner = stack.pop()
        dt = time.process_time() - t0
        f = ev.data["dispatcher"].py_func
        name = f"{f.__module__.removeprefix('mol_paper.')}.{f.__qualname__}"
        own[name] += dt - inner
        count[name] += 1
        if stack:
            stack[-1][1] += dt

event.register("numba:compile", Charge())
t0 = time.process_time()
import mol_paper as mp
from mol_paper import presets as P
mp.simulate(mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW), 0.01,
            mesh=mp.Mesh(20))
print(json.dumps(dict(total=time.process_time() - t0, own=own, count=count)))
"""


def per_function(code) -> dict:
    """One cold first run of the code at ``code`` with the compile listener."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, PYTHONPATH=str(code), NUMBA_CACHE_DIR=cache)
        # run in the cache folder: ``python -c`` puts the working directory first on
        # sys.path, so from a checkout's root it would import that checkout, not ``code``
        out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True,
                             text=True, check=True, timeout=900, cwd=cache)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--before", type=pathlib.Path, required=True,
                    help="a checkout of the code to compare with (its folder with mol_paper/)")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    versions = (("before", args.before), ("after", HERE.parent))
    runs = {v: [] for v, _ in versions}
    for _ in range(args.rounds):   # interleaved: the machine's speed drifts
        for version, code in versions:
            runs[version].append(compile_time(code))
            (cold, cold_cpu), (cached, cached_cpu) = runs[version][-1]
            print(f"{version}: cold {cold_cpu:.2f} s CPU ({cold:.2f} s wall), cached "
                  f"{cached_cpu:.2f} s CPU ({cached:.2f} s wall)", flush=True)
    rows = []
    for version, _ in versions:
        r = np.array(runs[version])   # rounds × (cold, cached) × (wall, CPU)
        rows.append(dict(version=version, function="(first run)", rounds=args.rounds,
                         cold_cpu_s=float(np.median(r[:, 0, 1])),
                         cold_wall_s=float(np.median(r[:, 0, 0])),
                         cached_cpu_s=float(np.median(r[:, 1, 1])),
                         cached_wall_s=float(np.median(r[:, 1, 0])),
                         cold_cpu_all_s=" ".join(f"{x:.2f}" for x in r[:, 0, 1]),
                         cached_cpu_all_s=" ".join(f"{x:.2f}" for x in r[:, 1, 1])))
    for version, code in versions:
        pf = per_function(code)
        rows.append(dict(version=version, function="(all compiled functions)",
                         compile_cpu_s=sum(pf["own"].values()), compiles=sum(pf["count"].values()),
                         functions=len(pf["own"]), run_cpu_s=pf["total"]))
        for name, sec in sorted(pf["own"].items(), key=lambda kv: -kv[1]):
            rows.append(dict(version=version, function=name, compile_cpu_s=sec,
                             compiles=pf["count"][name]))
        print(f"{version}: {len(pf['own'])} functions, {sum(pf['count'].values())} compiles, "
              f"{sum(pf['own'].values()):.2f} s CPU compiling", flush=True)
    write_csv(RESULTS / "compile_cost.csv", rows)


if __name__ == "__main__":
    main()
