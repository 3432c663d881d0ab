"""Run time of a 5 cm MondiCF strip in DW to 60 s (horizontal and vertical) at 200 and 800
nodes, IDA (default tolerances) and backward Euler (Δt = 0.1 s, and its default grid along
a strip: from 1e-4 s growing 1.02 per step), in one process after a warm-up run (numba
compiles once): wall time, steps, uptake, wetted length and mass balance.

    python benchmarks/wicking_cost.py   # → benchmarks/results/wicking_cost.csv
"""

from __future__ import annotations

import time

import numpy as np
from _results import RESULTS, write_csv  # benchmarks/_results.py (this folder is on sys.path)

import mol_paper as mp
from mol_paper import presets as P


def main() -> list[dict]:
    rows = []
    mp.simulate(mp.Wicking(P.MONDI_CF, P.DW, 0.05), 1.0, mesh=mp.Mesh(50))   # warm-up
    for beta in (0.0, 90.0):
        scene = mp.Wicking(P.MONDI_CF, P.DW, 0.05, beta)
        for n in (200, 800):
            for name, solver in (("IDA", mp.IDA()), ("BE 0.1 s", mp.BackwardEuler(dt=0.1)),
                                 ("BE()", mp.BackwardEuler())):
                t0 = time.perf_counter()
                sol = mp.simulate(scene, 60.0, t_eval=np.linspace(0.0, 60.0, 61),
                                  mesh=mp.Mesh(n), solver=solver)
                wall = time.perf_counter() - t0
                row = dict(inclination=beta, nodes=n, solver=name, wall=wall,
                           steps=sol.stats["steps"], uptake=sol.absorbed_volume[-1],
                           front=sol.front_position()[-1],
                           mass_balance=float(np.abs(sol.mass_balance_error).max()
                                              / sol.absorbed_volume[-1]))
                rows.append(row)
                print(f"{beta:4g}° {n:4d} nodes {name:9s} {wall:7.2f} s {row['steps']:6d} steps"
                      f"  uptake {row['uptake'] * 1e3:.5g} mm³/mm²  front "
                      f"{row['front'] * 1e3:.5g} mm  mass balance {row['mass_balance']:.1e}")
    return rows


if __name__ == "__main__":
    write_csv(RESULTS / "wicking_cost.csv", main())
