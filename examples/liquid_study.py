"""Strain of coated MondiCF immersed in each liquid, vs log time (figure type 6.12).

Five cases (DW, ML1–ML4) in parallel, solutions kept (``keep_solutions=True``) for the
figure ``fig6_12_liquids.png``; prints the time to 95 % of the final strain per liquid.
Coarse: 60 nodes on the half sheet, t_end = 20 s (~15–30 s on 2 cores).

    python examples/liquid_study.py [--nodes 60] [--t-end 20] [--out-dir DIR]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import mol_paper as mp  # noqa: E402
from mol_paper import plots  # noqa: E402
from mol_paper import presets as P  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nodes", type=int, default=60)
    ap.add_argument("--t-end", type=float, default=20.0)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--liquids", nargs="+", default=list(P.LIQUIDS))
    ap.add_argument("--out-dir", default=str(Path(__file__).parent / "out"))
    args = ap.parse_args(argv)
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    base = mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW)
    study = mp.sweep(base, {"liquid": args.liquids}, t_end=args.t_end,
                     mesh=mp.Mesh(args.nodes), quantities=["strain_final"],
                     workers=args.workers, keep_solutions=True)
    ax = plots.plot_strain_by_liquid(study)
    ax.set_title("coated MondiCF, immersion")
    ax.figure.savefig(out / "fig6_12_liquids.png", dpi=100)
    for r in study:
        sol = r.solution
        t95 = sol.time_to(sol.strain, 0.95 * sol.strain[-1]) if r.ok else float("nan")
        print(f"{r.parameters['liquid']:>4}: 95 % of the final strain "
              f"{r.quantities['strain_final']:.4g} at {t95:.4g} s")
    return study


if __name__ == "__main__":
    main()
