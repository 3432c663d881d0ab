"""Curl test of plain and top-coated MondiCF with ML4, 8.7 ml/m² (figure types 6.6–6.10).

Writes to ``--out-dir`` (default ``examples/out``):
  fig6_6_plain_profiles.png, fig6_7_plain_means_pc.png     plain paper
  fig6_8_coated_profiles.png, fig6_9_coated_means_pc.png   coated on the printed (top) face
  fig6_10_curvature.png      curvature vs log time (both) and the hygro-expansive
                             strain through the thickness at maximum curl
and prints the dose absorption time, entry into the paper and the largest curl.
Default mesh: 100 nodes over the whole thickness (~10 s).

    python examples/curl_test.py [--nodes 100] [--t-end 10] [--out-dir DIR]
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
    times = [x for x in (1e-3, 1e-2, 0.1, 1.0, 10.0) if x <= args.t_end]
    sols = {}
    for label, sheet, n in (("plain", mp.Sheet(P.MONDI_CF), (6, 7)),
                            ("coated", mp.Sheet(P.MONDI_CF, P.COATING, "top"), (8, 9))):
        sol = mp.simulate(mp.CurlTest(sheet, P.ML4), args.t_end, t_eval=t, mesh=mesh)
        sols[label] = sol
        plots.save_transport_figures(sol, times, out / f"fig6_{n[0]}_{label}_profiles.png",
                                     out / f"fig6_{n[1]}_{label}_means_pc.png",
                                     f"curl test, {label} MondiCF, ML4")
        q = quantities.evaluate(sol, ["t_dose_absorbed", "t_penetration", "curvature_extreme",
                                      "t_curvature_max"])
        print(f"{label:>6}: dose absorbed at {q['t_dose_absorbed']:.4g} s, paper wets at "
              f"{q['t_penetration']:.4g} s, extreme κ {q['curvature_extreme']:.4g} 1/m at "
              f"{q['t_curvature_max']:.4g} s")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for label, sol in sols.items():
        plots.plot_curvature(sol, axes[0], label=label)
    axes[0].set_title("curl test, MondiCF, ML4: plain and top-coated", fontsize="medium")
    plots.plot_hygro_strain_profile(sols["coated"], axes[1])
    axes[1].set_title("top-coated MondiCF: ε_h at the largest |κ|", fontsize="medium")
    fig.subplots_adjust(wspace=0.3, bottom=0.14)
    fig.savefig(out / "fig6_10_curvature.png", dpi=100)
    plt.close("all")
    return sols


if __name__ == "__main__":
    main()
