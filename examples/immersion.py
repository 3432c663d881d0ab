"""Immersion of plain and coated MondiCF in demi water (thesis figure types 6.1–6.5).

Writes to ``--out-dir`` (default ``examples/out``):
  fig6_1_plain_profiles.png     pore and fiber saturation through the thickness (plain)
  fig6_2_plain_means_pc.png     mean saturations and capillary pressure (plain)
  fig6_3_coated_profiles.png    the same for paper coated on both sides
  fig6_4_coated_means_pc.png
  fig6_5_strain.png             mean strain vs log time, plain and coated
and prints the time scales. Default mesh: 100 nodes on the half sheet (~10 s); the
README's 200 nodes change the times by < 1 %.

    python examples/immersion.py [--nodes 100] [--t-end 10] [--out-dir DIR]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import mol_paper as mp  # noqa: E402
from mol_paper import plots, quantities  # noqa: E402
from mol_paper import presets as P  # noqa: E402
from mol_paper.studies.sweep import output_times  # noqa: E402


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nodes", type=int, default=100)
    ap.add_argument("--t-end", type=float, default=10.0)
    ap.add_argument("--per-decade", type=int, default=100, help="output times per decade")
    ap.add_argument("--out-dir", default=str(Path(__file__).parent / "out"))
    args = ap.parse_args(argv)
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    mesh, t = mp.Mesh(args.nodes), output_times(args.t_end, args.per_decade)
    times = [x for x in (1e-3, 1e-2, 0.05, 0.1, 1.0) if x <= args.t_end]
    sols = {}
    for label, sheet, n in (("plain", mp.Sheet(P.MONDI_CF), (1, 2)),
                            ("coated", mp.Sheet(P.MONDI_CF, P.COATING, "both"), (3, 4))):
        sol = mp.simulate(mp.Immersion(sheet, P.DW), args.t_end, t_eval=t, mesh=mesh)
        sols[label] = sol
        plots.save_transport_figures(sol, times, out / f"fig6_{n[0]}_{label}_profiles.png",
                                     out / f"fig6_{n[1]}_{label}_means_pc.png",
                                     f"{label} MondiCF in DW")
        q = quantities.evaluate(sol, ["t_penetration", "t_fiber_50", "t_fiber_95",
                                      "strain_final"])
        print(f"{label:>6}: paper wets at {q['t_penetration']:.4g} s, fibers 50 % at "
              f"{q['t_fiber_50']:.4g} s, 95 % at {q['t_fiber_95']:.4g} s, final strain "
              f"{q['strain_final']:.4g}")
    fig, ax = plt.subplots(figsize=(6, 4))
    for label, sol in sols.items():
        plots.plot_strain(sol, ax, label=label)
    ax.set_title("MondiCF in DW: plain and coated on both sides", fontsize="medium")
    fig.tight_layout()
    fig.savefig(out / "fig6_5_strain.png", dpi=100)
    plt.close("all")
    return sols


if __name__ == "__main__":
    main()
