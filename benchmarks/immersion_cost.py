"""Wall time and solver statistics of plain and coated MondiCF immersion (DW) to t_end.

Usage: python benchmarks/immersion_cost.py [--nodes 25 50 100] [--t-end 10]
Prints a table and writes benchmarks/results/immersion_cost.csv.
"""

from __future__ import annotations

import argparse
import csv
import pathlib

import mol_paper as mp
from mol_paper import presets as P


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--nodes", type=int, nargs="+", default=[25, 50, 100])
    ap.add_argument("--t-end", type=float, default=10.0)
    args = ap.parse_args()
    rows = []
    for coated in ("none", "both"):
        scene = mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, coated), P.DW)
        for n in args.nodes:
            sol = mp.simulate(scene, args.t_end, mesh=mp.Mesh(n))
            st = sol.stats
            rows.append(dict(coating=coated, nodes=n, wall_s=round(st["wall_time"], 3),
                             steps=st["steps"], failed=st["failed_steps"],
                             residuals=st["residual_evaluations"],
                             jacobians=st["jacobian_evaluations"],
                             fiber_sat_end=round(float(sol.mean_fiber_saturation()[-1]), 6)))
            print(rows[-1], flush=True)
    out = pathlib.Path(__file__).parent / "results"
    out.mkdir(exist_ok=True)
    with open(out / "immersion_cost.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


if __name__ == "__main__":
    main()
