"""Immersion numbers of the thesis (§6.1) side by side with mol_paper's, at the defaults,
and the mean strain of plain and coated MondiCF and MondiNF in demi water at 0.1, 1 and
10 s (written to benchmarks/results/thesis_immersion.csv and thesis_strain.csv, the tables
of docs/validation.md).

Usage: python benchmarks/thesis_comparison.py [--nodes 200]
"""

from __future__ import annotations

import argparse

import numpy as np
from _results import RESULTS, write_csv  # benchmarks/_results.py (this folder is on sys.path)

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.quantities import entry_time

STRAIN_TIMES = (0.1, 1.0, 10.0)   # [s], output times (exactly on the grid below)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--nodes", type=int, default=200)
    args = ap.parse_args()
    t = np.concatenate([[0.0], np.logspace(-6, 1, 561)])
    sols = {}
    for coated in ("none", "both"):
        scene = mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, coated), P.DW)
        sols[coated] = mp.simulate(scene, 10.0, t_eval=t, mesh=mp.Mesh(args.nodes))
    plain, coated = sols["none"], sols["both"]
    sp, fs = plain.mean_pore_saturation(), plain.mean_fiber_saturation()
    print(f"plain MondiCF, DW ({args.nodes} nodes on the half sheet)")
    print(f"  mean pore saturation 0.99 at {plain.time_to(sp, 0.99):.4g} s   (thesis: full ~0.1 s)")
    print(f"  mean fiber saturation at 0.1 s: {np.interp(0.1, plain.t, fs):.3f}   "
          "(thesis: ~0.25)")
    print(f"  mean fiber saturation 0.95 at {plain.time_to(fs, 0.95):.4g} s, 0.99 at "
          f"{plain.time_to(fs, 0.99):.4g} s   (thesis: full ~2 s)")
    print("coated (both sides) MondiCF, DW")
    sc = coated.mean_pore_saturation("paper")
    print(f"  liquid enters the paper (max paper S_p > 1e-3) at {entry_time(coated):.4g} s")
    print(f"  mean paper pore saturation 0.01 at {coated.time_to(sc, 0.01):.4g} s, 0.5 at "
          f"{coated.time_to(sc, 0.5):.4g} s   (thesis: onset delayed by ~0.084 s)")
    fc = coated.mean_fiber_saturation()
    print(f"  mean fiber saturation 0.5 at {coated.time_to(fc, 0.5):.4g} s, 0.95 at "
          f"{coated.time_to(fc, 0.95):.4g} s")
    sco = coated.mean_pore_saturation("coating")
    print(f"  mean coating pore saturation 0.99 at {coated.time_to(sco, 0.99):.4g} s")
    write_csv(RESULTS / "thesis_immersion.csv", [dict(
        nodes=args.nodes, plain_pores_099=plain.time_to(sp, 0.99),
        plain_fiber_at_0_1s=float(np.interp(0.1, plain.t, fs)),
        plain_fiber_095=plain.time_to(fs, 0.95), plain_fiber_099=plain.time_to(fs, 0.99),
        coated_enters_paper=entry_time(coated), coated_fiber_050=coated.time_to(fc, 0.5),
        coated_fiber_095=coated.time_to(fc, 0.95))])
    rows = []
    for name, paper in (("MondiCF", P.MONDI_CF), ("MondiNF", P.MONDI_NF)):
        for sides in ("none", "both"):
            sol = sols[sides] if paper is P.MONDI_CF else mp.simulate(
                mp.Immersion(mp.Sheet(paper, P.COATING, sides), P.DW), 10.0, t_eval=t,
                mesh=mp.Mesh(args.nodes))
            rows.append(dict(paper=name, coating=sides, nodes=args.nodes,
                             **{f"strain_{x:g}s": float(np.interp(x, sol.t, sol.strain))
                                for x in STRAIN_TIMES}))
            print(f"  {name} coating={sides}: mean strain "
                  + ", ".join(f"{rows[-1][f'strain_{x:g}s']:.4g} at {x:g} s"
                              for x in STRAIN_TIMES))
    print("wrote", write_csv(RESULTS / "thesis_strain.csv", rows))


if __name__ == "__main__":
    main()
