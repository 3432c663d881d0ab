"""The three retention laws side by side: linear (thesis), Brooks–Corey, van Genuchten.

Brooks–Corey and van Genuchten are least-squares fits to the linear law's S(p_c) of the
same medium (paper and coating each; :func:`mol_paper.analysis.fitting.fit_to_linear`), so the
comparison is like for like; K_sat is the linear model's (eq. D.12) for all.

Immersion in DW (plain and coated MondiCF, both faces) and the curl test (ML4,
8.7 ml/m² on the top, plain and top-coated) to 10 s, default mesh and tolerances.
Then the effect of van Genuchten's air-entry value (α, n fixed, r_s varied).

Usage: python benchmarks/law_comparison.py [--nodes 200]
       [--csv benchmarks/results/law_comparison.csv]
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np
from _results import RESULTS, write_csv  # benchmarks/_results.py (this folder is on sys.path)

import mol_paper as mp
from mol_paper import presets as P
from mol_paper import quantities
from mol_paper.analysis.fitting import fit_to_linear, with_fitted_law
from mol_paper.analysis.quantities import entry_time

# the row label of each law → (its class, None for the linear law; the permeability)
LAWS = {"linear": (None, None), "brooks_corey": (mp.BrooksCorey, None),
        "brooks_corey_burdine": (mp.BrooksCorey, "burdine"),
        "van_genuchten": (mp.VanGenuchten, None)}


def mid_plane_time(sol, level=0.5):
    """First time the pore saturation at the sheet's mid-plane reaches ``level`` [s]."""
    k = int(np.argmin(np.abs(sol.z - 0.5 * sol.z[-1])))
    return sol.time_to(sol.pore_saturation[:, k], level)


def immersion(sheet, nodes, t):
    sol = mp.simulate(mp.Immersion(sheet, P.DW), 10.0, t_eval=t, mesh=mp.Mesh(nodes))
    mb = quantities.mass_balance(sol)
    return dict(penetration=mid_plane_time(sol), enters_paper=entry_time(sol),
                pores_099=sol.time_to(sol.mean_pore_saturation("paper"), 0.99),
                fiber_50=quantities.t_fiber_50(sol), fiber_95=quantities.t_fiber_95(sol),
                mass_balance=mb, wall=sol.stats["wall_time"], steps=sol.stats["steps"],
                failed=sol.stats["failed_steps"])


def curl(sheet, nodes, t):
    sol = mp.simulate(mp.CurlTest(sheet, P.ML4, dose=8.7e-6), 10.0, t_eval=t,
                      mesh=mp.Mesh(nodes))
    k = int(np.argmax(np.abs(sol.curvature)))
    mb = quantities.mass_balance(sol)
    return dict(dose_absorbed=quantities.t_dose_absorbed(sol),
                kappa_max=sol.curvature[k], t_kappa_max=sol.t[k],
                kappa_10=sol.curvature[-1], mass_balance=mb, wall=sol.stats["wall_time"],
                steps=sol.stats["steps"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--nodes", type=int, default=200)
    ap.add_argument("--csv", default=RESULTS / "law_comparison.csv")
    ap.add_argument("--air-entry-only", action="store_true", help="only the air-entry study")
    args = ap.parse_args()
    t = np.concatenate([[0.0], np.logspace(-6, 1, 1401)])
    rows = []
    print("fitted parameters (least squares to the linear law's S(r)):")
    for med in (P.MONDI_CF, P.COATING):
        for law in ("brooks_corey", "van_genuchten"):
            f = fit_to_linear(med, LAWS[law][0])
            print(f"  {med.name:8} {law:14} {f.parameters}  rms {f.rms:.4f}")
    for law, (cls, permeability) in () if args.air_entry_only else LAWS.items():
        paper = with_fitted_law(P.MONDI_CF, cls, permeability=permeability)
        coating = with_fitted_law(P.COATING, cls, permeability=permeability)
        for coated in ("none", "both"):
            r = immersion(mp.Sheet(paper, coating, coated), args.nodes, t)
            rows.append(dict(case=f"immersion_{coated}", law=law, **r))
            print(law, "immersion", coated, {k: f"{v:.4g}" for k, v in r.items()})
        for coated in ("none", "top"):
            r = curl(mp.Sheet(paper, coating, coated), args.nodes, t)
            rows.append(dict(case=f"curl_{coated}", law=law, **r))
            print(law, "curl", coated, {k: f"{v:.4g}" for k, v in r.items()})
    # air entry: α and n of the fit, r_s varied; and a soft n = 1.5 (infinite Mualem slope
    # at S = 1 without the air entry)
    vg = fit_to_linear(P.MONDI_CF, mp.VanGenuchten).retention
    for n in (vg.n, 1.5):
        for factor in (0.5, 1.0, 2.0, 4.0, 16.0):
            ret = dataclasses.replace(vg, n=n, air_entry_radius=factor * P.MONDI_CF.r_max)
            sheet = mp.Sheet(dataclasses.replace(P.MONDI_CF, retention=ret))
            r = immersion(sheet, args.nodes, t)
            rows.append(dict(case="air_entry", law=f"vg_n{n:.3g}_rs{factor:g}rmax", **r))
            print(f"air entry n={n:.3g} r_s={factor:g} r_max",
                  {k: f"{v:.4g}" for k, v in r.items()})
    # air entry with α, n refitted to the linear law for each r_s (the retention curve
    # kept as close as the law allows)
    for factor in (1.0, 2.0, 4.0, 16.0):   # (r_s < r_max cannot match S < 1 up to r_max)
        fit = fit_to_linear(P.MONDI_CF, mp.VanGenuchten,
                            air_entry_radius=factor * P.MONDI_CF.r_max)
        sheet = mp.Sheet(fit.apply(P.MONDI_CF))
        r = immersion(sheet, args.nodes, t)
        rows.append(dict(case="air_entry_refit", law=f"vg_rs{factor:g}rmax",
                         n=fit.parameters["n"], alpha_radius=fit.parameters["alpha_radius"],
                         fit_rms=fit.rms, **r))
        print(f"air entry refitted r_s={factor:g} r_max n={fit.parameters['n']:.4g} "
              f"r_α={fit.parameters['alpha_radius']:.4g} rms={fit.rms:.4f}",
              {k: f"{v:.4g}" for k, v in r.items()})
    print(f"written {write_csv(args.csv, rows, first=('case', 'law'), sort=True)}")


if __name__ == "__main__":
    main()
