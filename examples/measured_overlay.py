"""Measured curl-test data over model curves, with the RMS misfit in log time.

The file ``data/curl_deflection_synthetic.csv`` is SYNTHETIC (made by this package's
own model, ML4 on top-coated MondiCF, 60 nodes, perturbed by 3 % noise; it is not a
measurement): it shows the format — time [s] and the deflection w [mm] at the distance
L [mm] from the support, turned into curvature by the thesis' eq. 4.2,
κ = −2w/(L² + w²). Replace it by your own measurement.

    python examples/measured_overlay.py [--nodes 60] [--data FILE.csv] [--out-dir DIR]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import mol_paper as mp  # noqa: E402
from mol_paper import plots  # noqa: E402
from mol_paper import presets as P  # noqa: E402
from mol_paper.analysis.measured import misfit_span  # noqa: E402
from mol_paper.studies.sweep import output_times  # noqa: E402

DATA = Path(__file__).parent / "data" / "curl_deflection_synthetic.csv"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nodes", type=int, default=60)
    ap.add_argument("--t-end", type=float, default=10.0)
    ap.add_argument("--data", default=str(DATA))
    ap.add_argument("--out-dir", default=str(Path(__file__).parent / "out"))
    args = ap.parse_args(argv)
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    data = mp.read_measured(args.data)
    t = output_times(args.t_end, 50)
    models = {}
    for label, liquid in (("ML4", P.ML4), ("ML1", P.ML1)):
        scene = mp.CurlTest(mp.Sheet(P.MONDI_CF, P.COATING, "top"), liquid)
        models[label] = mp.simulate(scene, args.t_end, t_eval=t, mesh=mp.Mesh(args.nodes))
    ax = plots.plot_measured(models, data)
    ax.set_title(f"curl test, top-coated MondiCF, model to {args.t_end:g} s: {data.name}",
                 fontsize="medium")
    ax.figure.savefig(out / "measured_overlay.png", dpi=100)
    # a run shorter than the data is scored on the span both cover, and says so
    misfits = {label: mp.misfit(sol, data, t_range="overlap") for label, sol in models.items()}
    lo, hi = misfit_span(models["ML4"], data)
    for label, m in misfits.items():
        rel = mp.misfit(models[label], data, relative=True, t_range="overlap")
        print(f"{label}: RMS misfit in log time over {lo:.3g}–{hi:.3g} s (data: "
              f"{data.t[0]:.3g}–{data.t[-1]:.3g} s): {m:.4g} 1/m ({rel:.2%} of the largest |κ|)")
    return misfits


if __name__ == "__main__":
    main()
