"""The §6.3 coating study: penetration time vs coating thickness × contact angle (fig. 6.11).

Immersion of MondiCF coated on both sides in demi water; 3 thicknesses × 5 contact
angles = 15 cases, run in parallel (one process per core), written case by case
to ``coating_study.jsonl`` (run again: finished cases are not recomputed), then
``coating_study.csv`` and ``fig6_11_coating_study.png``.

Coarse on purpose: 100 nodes on the half sheet and t_end = 1 s (the penetration
time is ≤ 0.3 s here). Against 200 nodes the penetration time differs by 0.005 %
(5 µm, 0°) to 0.29 % (15 µm, 80°). (At 60 nodes, 2 of the 15 cases — 5 µm at 10° and
20° — overshoot the saturated-zone bound at the coating–paper interface by ~1e-3 at
t ≈ 1 ms and are refused with a SolverError; 100 nodes resolve them.)

    python examples/coating_study.py [--nodes 100] [--workers N] [--out-dir DIR]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import mol_paper as mp  # noqa: E402
from mol_paper import plots  # noqa: E402
from mol_paper import presets as P  # noqa: E402

THICKNESS = [5e-6, 10e-6, 15e-6]
CONTACT_ANGLE = [0, 20, 40, 60, 80]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nodes", type=int, default=100)
    ap.add_argument("--t-end", type=float, default=1.0)
    ap.add_argument("--workers", type=int, default=None, help="default: one per core")
    ap.add_argument("--thickness", type=float, nargs="+", default=THICKNESS)
    ap.add_argument("--contact-angle", type=float, nargs="+", default=CONTACT_ANGLE)
    ap.add_argument("--out-dir", default=str(Path(__file__).parent / "out"))
    ap.add_argument("--fresh", action="store_true", help="recompute every case")
    args = ap.parse_args(argv)
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)

    base = mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW)
    t0 = time.perf_counter()
    study = mp.sweep(base, {"coating.thickness": args.thickness,
                            "coating.contact_angle_deg": args.contact_angle},
                     t_end=args.t_end, mesh=mp.Mesh(args.nodes),
                     quantities=["t_penetration", "t_fiber_50", "wall_time"],
                     workers=args.workers, out=out / "coating_study.jsonl",
                     resume=not args.fresh)
    wall = time.perf_counter() - t0
    study.to_csv(out / "coating_study.csv")
    plots.plot_sweep(study, "t_penetration", path=out / "fig6_11_coating_study.png")
    print(f"{len(study)} cases ({len(study.failed)} failed) in {wall:.1f} s")
    print(" thickness [µm]  angle [°]  penetration [s]")
    for r in study:
        print(f"{r.parameters['coating.thickness'] * 1e6:>15.3g}  "
              f"{r.parameters['coating.contact_angle_deg']:>9.3g}  "
              f"{r.quantities['t_penetration']:>15.4g}")
    return study


if __name__ == "__main__":
    main()
