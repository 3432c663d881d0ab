"""Curl test and immersion strain (thesis §6.1.3 and §6.2) side by side with mol_paper.

Also the cost of the curl test to 10 s, with the dose switch (event + restart) and
without it (the top face held wet for good), at the default settings.

Usage: python benchmarks/curl_comparison.py [--nodes 200]
       [--csv benchmarks/results/curl_comparison.csv]
"""

from __future__ import annotations

import argparse

import numpy as np
from _results import RESULTS, write_csv  # benchmarks/_results.py (this folder is on sys.path)

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.quantities import entry_time, t_dose_absorbed


def curl_numbers(sol) -> dict:
    k = int(np.argmax(np.abs(sol.curvature)))
    return dict(dose_absorbed=t_dose_absorbed(sol),
                enters_paper=entry_time(sol),
                kappa_max=sol.curvature[k], t_kappa_max=sol.t[k],
                kappa_1s=np.interp(1.0, sol.t, sol.curvature),
                kappa_10s=np.interp(10.0, sol.t, sol.curvature))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--nodes", type=int, default=200, help="nodes through the whole sheet")
    ap.add_argument("--csv", default=RESULTS / "curl_comparison.csv")
    args = ap.parse_args()
    t = np.concatenate([[0.0], np.logspace(-6, 1, 701)])
    rows = []
    print(f"Curl test, ML4, 8.7 ml/m² on the top face ({args.nodes} nodes, whole thickness)")
    print(f"{'sheet':>8} {'dose abs. [s]':>13} {'enters paper [s]':>16} {'κ_max [1/m]':>12} "
          f"{'t(κ_max) [s]':>12} {'κ(1 s)':>9} {'κ(10 s)':>9} {'wall [s]':>8} {'steps':>6}")
    for coated in ("none", "top"):
        sheet = mp.Sheet(P.MONDI_CF, P.COATING, coated)
        sol = mp.simulate(mp.CurlTest(sheet, P.ML4), 10.0, t_eval=t, mesh=mp.Mesh(args.nodes))
        c = curl_numbers(sol)
        st = sol.stats
        print(f"{coated:>8} {c['dose_absorbed']:13.4g} {c['enters_paper']:16.4g} "
              f"{c['kappa_max']:12.4g} {c['t_kappa_max']:12.4g} {c['kappa_1s']:9.4g} "
              f"{c['kappa_10s']:9.4g} {st['wall_time']:8.2f} {st['steps']:6d}")
        rows.append(dict(case=f"curl_{coated}", **c, wall_time=st["wall_time"],
                         steps=st["steps"], failed_steps=st["failed_steps"],
                         residuals=st["residual_evaluations"],
                         jacobians=st["jacobian_evaluations"]))
        # the same scene without the switch: top face wet for good
        wet = mp.Scene(sheet, P.ML4, (mp.Bath("top"),))
        ref = mp.simulate(wet, 10.0, t_eval=t, mesh=mp.Mesh(args.nodes))
        rs = ref.stats
        print(f"{'':>8} without the switch (top wet for good): wall {rs['wall_time']:.2f} s, "
              f"{rs['steps']} steps, {rs['failed_steps']} failed; with it: "
              f"{st['failed_steps']} failed")
        rows.append(dict(case=f"top_bath_{coated}", wall_time=rs["wall_time"],
                         steps=rs["steps"], failed_steps=rs["failed_steps"],
                         residuals=rs["residual_evaluations"],
                         jacobians=rs["jacobian_evaluations"]))

    print("\nImmersion in DW: mean strain ε0 (fibers full: β φ_f = "
          f"{P.MONDI_CF.hygro_coefficient * P.MONDI_CF.fiber_capacity:.4g} MondiCF, "
          f"{P.MONDI_NF.hygro_coefficient * P.MONDI_NF.fiber_capacity:.4g} MondiNF)")
    print(f"{'paper':>8} {'coating':>8} {'ε0(0.1 s)':>10} {'ε0(1 s)':>10} {'ε0(10 s)':>10}")
    for paper in (P.MONDI_CF, P.MONDI_NF):
        for coated in ("none", "both"):
            sol = mp.simulate(mp.Immersion(mp.Sheet(paper, P.COATING, coated), P.DW), 10.0,
                              t_eval=t, mesh=mp.Mesh(args.nodes // 2))
            e = [np.interp(x, sol.t, sol.strain) for x in (0.1, 1.0, 10.0)]
            print(f"{paper.name:>8} {coated:>8} {e[0]:10.4g} {e[1]:10.4g} {e[2]:10.4g}")
            rows.append(dict(case=f"immersion_{paper.name}_{coated}", strain_0p1=e[0],
                             strain_1=e[1], strain_10=e[2], wall_time=sol.stats["wall_time"]))
    print(f"\nwritten {write_csv(args.csv, rows, sort=True)}")


if __name__ == "__main__":
    main()
