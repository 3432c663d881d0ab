"""Cost of plain and coated MondiCF immersion in demi water to t_end, against mesh size.

Prints a table, the fitted exponent of wall time and steps in N, the accuracy of the
mean fiber saturation at default tolerances against a tight-tolerance reference on the
same mesh, and the analytic band Jacobian against scikit-sundae's sparse difference
Jacobian; writes benchmarks/results/immersion_cost.csv.

Usage: python benchmarks/immersion_cost.py [--nodes 50 100 ... 3200] [--t-end 10]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from _results import RESULTS, spin, write_csv  # benchmarks/_results.py (this folder is on sys.path)

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.quantities import mass_balance


def run(scene, t_end, n, solver=None):
    t = np.concatenate([[0.0], np.logspace(-5, np.log10(t_end), 121)])
    return mp.simulate(scene, t_end, t_eval=t, mesh=mp.Mesh(n), solver=solver)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--nodes", type=int, nargs="+",
                    default=[50, 100, 200, 400, 800, 1600, 3200])
    ap.add_argument("--t-end", type=float, default=10.0)
    ap.add_argument("--accuracy-nodes", type=int, default=200)
    args = ap.parse_args()
    rows = []
    scenes = {c: mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, c), P.DW) for c in ("none", "both")}
    for coated, scene in scenes.items():
        for n in args.nodes:
            cpu = time.process_time()
            sol = run(scene, args.t_end, n)
            cpu = time.process_time() - cpu   # the machine is shared: CPU time is steadier
            st = sol.stats
            rows.append(dict(coating=coated, nodes=n, wall_s=round(st["wall_time"], 3),
                             cpu_s=round(cpu, 3),
                             steps=st["steps"], failed=st["failed_steps"],
                             residuals=st["residual_evaluations"],
                             jacobians=st["jacobian_evaluations"],
                             us_per_residual=round(1e6 * st["wall_time"]
                                                   / st["residual_evaluations"], 1),
                             mass_balance=float(mass_balance(sol))))
            print(rows[-1], flush=True)
        sel = [r for r in rows if r["coating"] == coated and r["nodes"] >= 100]
        if len(sel) >= 2:
            ln = np.log([r["nodes"] for r in sel])
            for key in ("wall_s", "cpu_s", "steps"):
                slope = np.polyfit(ln, np.log([r[key] for r in sel]), 1)[0]
                print(f"coating={coated}: {key} ∝ N^{slope:.2f} (N ≥ 100)")
    print("\naccuracy of the mean fiber saturation at default tolerances "
          f"({args.accuracy_nodes} nodes) against IDA(rtol=1e-8, atol=1e-11):")
    for coated, scene in scenes.items():
        ref = run(scene, args.t_end, args.accuracy_nodes, mp.IDA(rtol=1e-8, atol=1e-11))
        sol = run(scene, args.t_end, args.accuracy_nodes)
        err = np.abs(sol.mean_fiber_saturation() - ref.mean_fiber_saturation()).max()
        # the target's wall time: the median of 7 runs (the machine drifts ±30 %), with
        # the machine's speed just before and after (a fixed pure-Python loop)
        spin0 = spin()
        walls = [sol.stats["wall_time"]] + [run(scene, args.t_end, args.accuracy_nodes)
                                            .stats["wall_time"] for _ in range(6)]
        spin1 = spin()
        print(f"  coating={coated}: max |error| {err:.2e}; default: wall median "
              f"{np.median(walls):.2f} s (range {min(walls):.2f}–{max(walls):.2f} s, 7 runs; "
              f"speed reference loop {spin0:.2f} s before, {spin1:.2f} s after), "
              f"reference {ref.stats['wall_time']:.1f} s")
        rows.append(dict(coating=coated, nodes=args.accuracy_nodes, test="target",
                         wall_median=float(np.median(walls)), wall_min=min(walls),
                         wall_max=max(walls), error_mean_fiber_saturation=float(err),
                         spin_before=spin0, spin_after=spin1))
    print("\nJacobian (plain, 100 nodes): analytic band vs sparse difference quotients")
    for label, solver in (("analytic band", mp.IDA()),
                          ("sparse difference", mp.IDA(linear_solver="sparse"))):
        try:
            st = run(scenes["none"], args.t_end, 100, solver).stats
            print(f"  {label:18s} wall {st['wall_time']:.2f} s, steps {st['steps']}, "
                  f"residuals {st['residual_evaluations']}")
        except mp.SolverError as err:
            print(f"  {label:18s} failed: {err}")
    write_csv(RESULTS / "immersion_cost.csv", rows)


if __name__ == "__main__":
    main()
