"""The main job: immersion of coated MondiCF in demi water, a summary and a figure.

Run ``python -m mol_paper [--nodes N] [--out FILE.png]``.
"""

from __future__ import annotations

import argparse

import numpy as np

import mol_paper as mp
from mol_paper import plots
from mol_paper import presets as P


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m mol_paper", description=__doc__)
    ap.add_argument("--nodes", type=int, default=60, help="mesh nodes on the half sheet")
    ap.add_argument("--t-end", type=float, default=10.0, help="simulated time [s]")
    ap.add_argument("--out", default="immersion_coated_mondicf.png", help="figure path")
    args = ap.parse_args(argv)

    coated = mp.Sheet(P.MONDI_CF, P.COATING, "both")
    plain = mp.Sheet(P.MONDI_CF)
    mesh = mp.Mesh(args.nodes)
    sol = mp.simulate(mp.Immersion(coated, P.DW), args.t_end, mesh=mesh)
    ref = mp.simulate(mp.Immersion(plain, P.DW), args.t_end, mesh=mesh)
    onset = sol.time_to(sol.mean_pore_saturation("paper"), 0.01)
    onset_plain = ref.time_to(ref.mean_pore_saturation("paper"), 0.01)
    fs = sol.mean_fiber_saturation()
    print("Immersion of MondiCF coated on both sides, demi water")
    print(f"  paper pores reach 1 % saturation at {onset:.4g} s "
          f"(plain paper: {onset_plain:.3g} s; onset delay {onset - onset_plain:.4g} s)")
    print(f"  mean fiber saturation 50 % at {sol.time_to(fs, 0.5):.4g} s, "
          f"95 % at {sol.time_to(fs, 0.95):.4g} s")
    rel = np.abs(sol.mass_balance_error).max() / sol.absorbed_volume[-1]
    print(f"  absorbed {sol.absorbed_volume[-1] * 1e6:.4g} ml/m², "
          f"max |mass balance error| / absorbed = {rel:.2e}")
    st = sol.stats
    print(f"  IDA: {st['steps']} steps, {st['residual_evaluations']} residual and "
          f"{st['jacobian_evaluations']} Jacobian evaluations, {st['wall_time']:.2f} s wall")
    plots.overview(sol, args.out)
    print(f"  figure: {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
