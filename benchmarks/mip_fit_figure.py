"""Data and fits of the three retention laws on an MIP curve (cf. thesis figures C.1–C.3).

The "measurement" is synthetic (no MIP export ships with the thesis): a van Genuchten
curve through MondiCF's pore range (r_α = 1 µm, n = 2.5) on 60 log-spaced mercury
pressures, intruded fraction with noise σ = 0.01. Each law is fitted by the thesis'
procedure (appendix C) and by least squares.

Usage: python benchmarks/mip_fit_figure.py [--out benchmarks/results/mip_fits.png]
       [--csv path/to/export.csv]   (fit a real export instead)
"""

from __future__ import annotations

import argparse
import math
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from _results import RESULTS  # noqa: E402  # benchmarks/_results.py (this folder is on sys.path)

import mol_paper as mp  # noqa: E402
from mol_paper.analysis import fitting as F  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default=RESULTS / "mip_fits.png")
    ap.add_argument("--csv", default=None, help="an MIP export (read_mip_csv)")
    args = ap.parse_args()
    if args.csv:
        data = F.read_mip_csv(args.csv)
        p, f = data.pressure, data.intruded_fraction
    else:
        c = 2 * F.MERCURY_SURFACE_TENSION * abs(math.cos(math.radians(F.MERCURY_CONTACT_ANGLE)))
        r = np.geomspace(0.02e-6, 10e-6, 60)[::-1]
        s = F.van_genuchten_saturation(r, 1.0e-6, 2.5)
        p = c / r
        f = np.clip(1 - s + np.random.default_rng(0).normal(0, 0.01, len(r)), 0, 1)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2), sharey=True)
    laws = {"linear": None, "brooks_corey": mp.BrooksCorey, "van_genuchten": mp.VanGenuchten}
    for ax, (law, cls) in zip(axes, laws.items(), strict=True):
        fits = [F.fit_retention(p, f, law=cls, method=m) for m in ("thesis", "least_squares")]
        F.plot_retention_fits(fits, ax=ax)
        for fit in fits:
            print(law, fit.method, {k: f"{v:.4g}" for k, v in fit.parameters.items()},
                  f"rms {fit.rms:.4f}")
    fig.tight_layout()
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    print(f"written {out}")


if __name__ == "__main__":
    main()
