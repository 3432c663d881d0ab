"""Wicking strips: lateral flow in a nitrocellulose membrane and the Klemm rise of MondiCF.

1. Lateral flow in a Hi-Flow Plus HF135 nitrocellulose membrane (horizontal, 5 cm): the
   van Genuchten parameters Buser fitted to the membrane (PhD thesis, University of
   Washington, 2016, http://hdl.handle.net/1773/38064; as used in the examples of the
   ``fronts`` package): k = 5.50e-13 m², α = 0.2555 1/m (of water head), n = 2.3521,
   θ_r = 0.0473, θ_s = 0.945, and the membrane's initial water content θ_i = 0.102755
   (from Buser's initial pressure, as in fronts' HF135 example). Set up from these as
   they are: ``Medium.from_hydraulics`` with porosity θ_s, permeability k, α in 1/Pa,
   residual saturation θ_r/θ_s, no air entry (n ≥ 2), and ``InitialState`` θ_i/θ_s. The
   HF135 grade's nominal capillary flow time is 135 s per 4 cm: the run stops when the
   front (level 0.5: θ half-way from θ_i to θ_s) reaches 4 cm.
2. The Klemm test (ISO 8787) of MondiCF paper with DW: a vertical 5 cm strip dipped at
   its lower end for 10 minutes, fibers taking up liquid as through the sheet.

Writes to ``--out-dir`` (default ``examples/out``) wicking_hf135.png and
wicking_klemm.png (profiles along the strip, wetted length and uptake vs √t) and
prints the front times and rises.

    python examples/wicking.py [--nodes 200] [--klemm-time 600] [--out-dir DIR]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import mol_paper as mp  # noqa: E402
from mol_paper import plots  # noqa: E402
from mol_paper import presets as P  # noqa: E402
from mol_paper.problem.scenes import GRAVITY  # noqa: E402

# Buser (2016) for HF135, in the units of the fit (head h [m] of water)
HF135 = dict(k=5.50e-13, alpha_head=0.2555, n=2.3521, theta_r=0.0473, theta_s=0.945,
             theta_i=0.102755)
WATER = mp.Liquid(viscosity=1.0e-3, surface_tension=72e-3, name="water", density=1000.0)


def hf135_medium(liquid: mp.Liquid = WATER) -> mp.Medium:
    """The HF135 membrane as a Medium given by its hydraulics: porosity θ_s, permeability
    k, van Genuchten α = α_h/(ρ g) [1/Pa] and n (n ≥ 2: no air entry needed), residual
    saturation θ_r/θ_s; the membrane 135 µm thick (it enters nothing along the strip)."""
    p = HF135
    law = mp.VanGenuchten(alpha=p["alpha_head"] / (liquid.density * GRAVITY), n=p["n"])
    return mp.Medium.from_hydraulics(135e-6, p["theta_s"], p["k"], law,
                                     residual_saturation=p["theta_r"] / p["theta_s"],
                                     name="HF135")


def hf135_initial() -> mp.InitialState:
    """Buser's initial water content θ_i as the pore saturation θ_i/θ_s."""
    return mp.InitialState(pore_saturation=HF135["theta_i"] / HF135["theta_s"])


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nodes", type=int, default=200)
    ap.add_argument("--length", type=float, default=0.05, help="strip length [m]")
    ap.add_argument("--lateral-stop", type=float, default=0.04,
                    help="HF135: stop when the front reaches this position [m]")
    ap.add_argument("--klemm-time", type=float, default=600.0, help="Klemm test time [s]")
    ap.add_argument("--out-dir", default=str(Path(__file__).parent / "out"))
    args = ap.parse_args(argv)
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    mesh = mp.Mesh(args.nodes, grading=0.0)
    sols = {}

    lateral = mp.Wicking(hf135_medium(), WATER, args.length, 0.0, initial=hf135_initial(),
                         stop_at=args.lateral_stop)
    t = np.concatenate([[0.0], np.geomspace(1e-2, 1e4, 300)])
    sol = mp.simulate(lateral, 1e4, t_eval=t, mesh=mesh)
    sols["hf135"] = sol
    t_front = sol.events.get("front_reached", math.nan)
    print(f"HF135, horizontal {args.length * 100:g} cm strip of water from θ_i: the front "
          f"(θ half-way from θ_i to θ_s) "
          f"reaches {args.lateral_stop * 100:g} cm at {t_front:.4g} s (nominal capillary "
          f"flow time of the grade: 135 s per 4 cm); uptake "
          f"{sol.absorbed_volume[-1] * 1e3:.4g} mm³/mm²; mass balance "
          f"{np.abs(sol.mass_balance_error).max() / sol.absorbed_volume[-1]:.1e}")
    plt.close(plots.wicking_summary(sol, out / "wicking_hf135.png"))

    klemm = mp.Wicking(P.MONDI_CF, P.DW, args.length, 90.0)
    t = np.concatenate([[0.0], np.geomspace(1e-3, args.klemm_time, 120)])
    sol = mp.simulate(klemm, args.klemm_time, t_eval=t, mesh=mp.Mesh(args.nodes))
    sols["klemm"] = sol
    rise = sol.front_position(0.5)
    k = int(np.searchsorted(sol.t, 60.0))
    print(f"Klemm test, MondiCF in DW: rise (front level 0.5) "
          f"{rise[min(k, len(rise) - 1)] * 1e3:.3g} mm at {sol.t[min(k, len(rise) - 1)]:.3g} s, {rise[-1] * 1e3:.3g} mm at "
          f"{sol.t[-1]:.3g} s; uptake {sol.absorbed_volume[-1] * 1e3:.3g} mm³/mm²; "
          f"mean fiber saturation behind the front "
          f"{np.nanmean(sol.fiber_saturation[-1][sol.x < rise[-1]]):.3f}")
    plt.close(plots.wicking_summary(sol, out / "wicking_klemm.png"))
    return sols


if __name__ == "__main__":
    main()
