"""IDA on sharp roundings of the saturation kink: which kink_smoothing runs every scene.

Plain and coated MondiCF immersion (DW, to 10 s) and the plain and top-coated curl tests
(ML4, 8.7 ml/m², to 10 s) on 200, 400 and 800 nodes at IDA's defaults (121 log-spaced
outputs), for each kink_smoothing given: steps (failed), the least progress share of
any 1000-step window (``slowest_progress``; the crawl criterion fires below 0.02), CPU
time, the mass-balance error relative to the absorbed volume, the lowest and highest
reported pore saturation, or the refusal (the stall detector's, or simulate's
ValueError below ``IDA_SHARPEST_SMOOTHING``). One process, cases one after another.

Usage: python benchmarks/sharp_rounding.py [--smoothing 0 0.001 0.002 0.003 0.01 0.03]
       [--nodes 200 400 800] [--scenes "immersion plain" ...] [--max-order 5]
       [--out regularisation_sharp.csv] [--append]
"""

from __future__ import annotations

import argparse
import csv
import time

import numpy as np
from _results import RESULTS, write_csv  # benchmarks/_results.py (this folder is on sys.path)

import mol_paper as mp
from mol_paper import presets as P


def scenes() -> dict:
    coated = mp.Sheet(P.MONDI_CF, P.COATING, "both")
    top = mp.Sheet(P.MONDI_CF, P.COATING, "top")
    return {"immersion plain": mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW),
            "immersion coated": mp.Immersion(coated, P.DW),
            "curl plain": mp.CurlTest(mp.Sheet(P.MONDI_CF), P.ML4, 8.7e-6),
            "curl top-coated": mp.CurlTest(top, P.ML4, 8.7e-6)}


def run(scene, nodes: int, w: float, t_end: float = 10.0, max_order: int = 5) -> dict:
    """One case: its statistics, or its refusal."""
    t = np.concatenate([[0.0], np.logspace(-5, np.log10(t_end), 121)])
    row = dict(nodes=nodes, kink_smoothing=w, max_order=max_order)
    cpu = time.process_time()
    try:
        sol = mp.simulate(scene, t_end, t_eval=t, mesh=mp.Mesh(nodes),
                          solver=mp.IDA(max_order=max_order),
                          options=mp.TransportOptions(kink_smoothing=w))
    except mp.SolverError as err:
        msg = str(err)
        return dict(row, cpu=time.process_time() - cpu, failure=msg.split(";")[0][:160])
    except ValueError as err:   # refused before it runs
        return dict(row, cpu=time.process_time() - cpu,
                    failure="ValueError: " + str(err).split(",")[0][:120])
    st = sol.stats
    mb = float(np.max(np.abs(sol.mass_balance_error)) / sol.absorbed_volume[-1])
    return dict(row, steps=st["steps"], failed=st["failed_steps"],
                slowest_progress=st["slowest_progress"], cpu=time.process_time() - cpu,
                mass_balance=mb, min_sp=float(sol.pore_saturation.min()),
                max_sp=float(sol.pore_saturation.max()))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--smoothing", type=float, nargs="+",
                    default=[0.0, 0.001, 0.002, 0.003, 0.01, 0.03])
    ap.add_argument("--nodes", type=int, nargs="+", default=[200, 400, 800])
    ap.add_argument("--scenes", nargs="+", default=list(scenes()))
    ap.add_argument("--max-order", type=int, default=5)
    ap.add_argument("--out", default="regularisation_sharp.csv")
    ap.add_argument("--append", action="store_true", help="add the rows to --out")
    args = ap.parse_args()
    path = RESULTS / args.out
    rows = []
    if args.append and path.exists():
        with path.open(newline="") as fh:
            rows = list(csv.DictReader(fh))
    for name in args.scenes:
        scene = scenes()[name]
        for n in args.nodes:
            for w in args.smoothing:
                r = dict(scene=name, **run(scene, n, w, max_order=args.max_order))
                print(r, flush=True)
                rows.append(r)
    write_csv(path, rows, first=("scene", "nodes", "kink_smoothing", "max_order"))


if __name__ == "__main__":
    main()
