"""van Genuchten's air entry h_s → 0: how the uptake depends on it, for n < 2 and n ≥ 2.

MondiCF without fiber uptake (pores only) immersed in DW, van Genuchten with the α of
the law fitted to MondiCF's linear law (r_α = 4.3 µm) and n = 1.5 or 2.5, the air
entry given as a pressure from the linear law's pc_min = 2γcosθ/r_max down to 1e-6 of
it, and for n ≥ 2 none (``air_entry_pressure=0``). Reported: the liquid taken up at
0.01 s and 0.1 s [m³/m²], the steps and the wall time (noisy: a shared machine).

Usage: python benchmarks/air_entry_limit.py [--nodes 100]
       [--csv benchmarks/results/air_entry_limit.csv]
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np
from _results import RESULTS, write_csv  # benchmarks/_results.py (this folder is on sys.path)

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.laws import young_laplace_constant

FRACTIONS = (1.0, 1e-1, 1e-2, 1e-3, 1e-4, 1e-6)
TIMES = (0.01, 0.1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nodes", type=int, default=100)
    ap.add_argument("--csv", default=str(RESULTS / "air_entry_limit.csv"))
    args = ap.parse_args()
    medium = dataclasses.replace(P.MONDI_CF, fiber_diffusivity=0.0)
    pc_min = young_laplace_constant(P.DW.surface_tension, medium.contact_angle_deg) / medium.r_max
    t_eval = np.array([0.0, *TIMES])
    rows = []
    for n in (1.5, 2.5):
        cases = [(f, f * pc_min) for f in FRACTIONS] + ([(0.0, 0.0)] if n >= 2 else [])
        for fraction, h_s in cases:
            law = mp.VanGenuchten(4.3e-6, n, air_entry_pressure=h_s)
            scene = mp.Immersion(mp.Sheet(dataclasses.replace(medium, retention=law)), P.DW)
            sol = mp.simulate(scene, TIMES[-1], t_eval=t_eval, mesh=mp.Mesh(args.nodes))
            row = {"n": n, "h_s_over_pc_min": fraction, "h_s_Pa": h_s,
                   **{f"absorbed_{t:g}s": float(sol.absorbed_volume[k + 1])
                      for k, t in enumerate(TIMES)},
                   "steps": sol.stats["steps"], "wall_s": round(sol.stats["wall_time"], 2)}
            rows.append(row)
            print(row, flush=True)
    write_csv(args.csv, rows)


if __name__ == "__main__":
    main()
