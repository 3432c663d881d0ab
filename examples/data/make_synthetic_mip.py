"""Write ``mip_synthetic.csv``: a SYNTHETIC mercury-intrusion export made by mol_paper's
own retention model, for the README's fitting example (no MIP export ships with the thesis).

The "measured" medium is MondiCF (thesis table 5.1) with a van Genuchten law of
r_α = 1.0 µm, n = 2.5 and its air entry at MondiCF's r_max = 2.05 µm (the law the
simulations use, :class:`mol_paper.VanGenuchten`). At 60 log-spaced pore radii from
0.01 to 10 µm the law gives the wetting saturation S(r); the export holds mercury's
pressure P = 2 γ_Hg |cos θ_Hg| / r (γ_Hg = 0.485 N/m, θ_Hg = 130°) in psia and the
cumulative intrusion V = 0.35 mL/g × (1 − S) with Gaussian noise σ = 0.003 mL/g
(seed 1), kept non-decreasing, rounded to 5 significant digits.

Usage: python examples/data/make_synthetic_mip.py [--out examples/data/mip_synthetic.csv]
"""

from __future__ import annotations

import argparse
import math
import pathlib

import numpy as np

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis import fitting

PSIA = 6894.757293168   # Pa
LAW = mp.VanGenuchten(alpha_radius=1.0e-6, n=2.5)   # air entry: the medium's r_max
TOTAL = 0.35            # mL/g
NOISE = 0.003           # mL/g


def export_text() -> str:
    radius = np.geomspace(10e-6, 0.01e-6, 60)      # mercury enters wide pores first
    liquid = P.DW                                   # any wetting liquid: α p_c = r_α / r
    c_liquid = 2 * liquid.surface_tension * math.cos(math.radians(P.MONDI_CF.contact_angle_deg))
    saturation = LAW.law(P.MONDI_CF, liquid).saturation(c_liquid / radius)
    c_hg = 2 * fitting.MERCURY_SURFACE_TENSION * abs(
        math.cos(math.radians(fitting.MERCURY_CONTACT_ANGLE)))
    pressure = c_hg / radius / PSIA
    volume = TOTAL * (1 - saturation) + np.random.default_rng(1).normal(0, NOISE, len(radius))
    volume = np.maximum.accumulate(np.clip(volume, 0, None))
    lines = ["# SYNTHETIC MIP export, not a measurement: made by examples/data/"
             "make_synthetic_mip.py", "# from mol_paper's van Genuchten law (MondiCF, "
             "r_alpha = 1.0 um, n = 2.5, air entry at r_max = 2.05 um), noise 0.003 mL/g",
             "Pressure (psia),Cumulative Intrusion (mL/g)"]
    lines += [f"{p:.5g},{v:.5g}" for p, v in zip(pressure, volume, strict=True)]
    return "\n".join(lines) + "\n"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=pathlib.Path(__file__).with_name("mip_synthetic.csv"))
    args = ap.parse_args(argv)
    pathlib.Path(args.out).write_text(export_text())
    print(f"written {args.out}")


if __name__ == "__main__":
    main()
