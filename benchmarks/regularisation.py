"""What the regularisations cost in accuracy and buy in speed.

1. Sorptivity: for every retention law (fitted to MondiCF and to the coating, and
   variants across the parameter ranges) the sorptivity of the regularised equation
   the model solves, from the independent similarity solver
   (:mod:`mol_paper.analysis.similarity`), against the regularisation-free law.
2. The finite-volume model against it: V/√t of a fiber-free 2 mm van Genuchten sheet
   (n = 2.5, α-radius 1 µm, air entry at 1 cm) on 200 and 400 nodes.
3. Cost side by side: steps, failed steps, residual calls and wall time of plain and
   coated MondiCF immersion (DW, to 10 s), the plain and top-coated curl tests (ML4,
   8.7 ml/m², to 10 s) and the van Genuchten sheet (to 1 s), 200 nodes, for
   kink_smoothing ∈ {0.1 (the former default), 0.03 (the default), 0.01, 0.003 (the
   sharpest IDA is run with; the sorptivities also at 0)}. The candidates run
   interleaved, so the
   wall-time ratios are measured under the same machine load.

Usage: python benchmarks/regularisation.py [--repeats 3] [--skip-sorptivity]
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np
from _results import RESULTS, write_csv  # benchmarks/_results.py (this folder is on sys.path)

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis import similarity as sim
from mol_paper.analysis.fitting import with_fitted_law
from mol_paper.laws import BrooksCorey, VanGenuchten
from mol_paper.transport.stack import LayerStack

VG_SHEET = dataclasses.replace(P.MONDI_CF, thickness=2e-3, fiber_capacity=0.0,
                               fiber_diffusivity=0.0,
                               retention=VanGenuchten(1e-6, 2.5, air_entry_radius=1e-2))
CANDIDATES = (0.1, 0.03, 0.01, 0.003)   # simulate refuses IDA below 0.003


def media():
    """Name → medium: the fitted laws of both presets and variants across the ranges."""
    out = {}
    for law, cls, permeability in (("linear", None, None), ("brooks_corey", BrooksCorey, None),
                                   ("brooks_corey_burdine", BrooksCorey, "burdine"),
                                   ("van_genuchten", VanGenuchten, None)):
        out[f"MondiCF {law}"] = with_fitted_law(P.MONDI_CF, cls, permeability=permeability)
        out[f"Coating {law}"] = with_fitted_law(P.COATING, cls, permeability=permeability)
    out["VG n=2.5, air entry 1 cm"] = VG_SHEET
    for n in (1.1, 1.5, 4.0, 10.0):
        out[f"VG n={n}"] = dataclasses.replace(P.MONDI_CF, retention=VanGenuchten(1e-6, n))
    for n in (1.1, 1.5):
        out[f"VG n={n}, air entry 1 cm"] = dataclasses.replace(
            P.MONDI_CF, retention=VanGenuchten(1e-6, n, air_entry_radius=1e-2))
    for lam in (0.1, 0.3, 1.0, 5.0, 30.0):
        for kind in ("mualem", "burdine"):
            out[f"BC λ={lam} {kind}"] = dataclasses.replace(
                P.MONDI_CF, retention=BrooksCorey(2.05e-6, lam, permeability=kind))
    for ratio in (1.01, 1.1, 3.0, 1000.0):
        out[f"linear r_max/r_min={ratio}"] = dataclasses.replace(P.MONDI_CF,
                                                                 r_min=2.05e-6 / ratio)
    return out


def regularised(medium, liquid, **options):
    """The layer law of ``medium`` as the model builds it with ``TransportOptions(**options)``."""
    opt = mp.TransportOptions(**options)
    scene = mp.Immersion(mp.Sheet(medium), liquid)
    return LayerStack.of(scene, opt.saturated_storage, opt.kink_smoothing).layers[0].retention


def sorptivity_table():
    rows = []
    print("sorptivity of the regularised equation vs the regularisation-free law "
          "(similarity solutions), [%]:")
    print(f"{'medium':32s} {'L0':>9s} {'defaults':>9s} {'w=0.01':>9s} {'w=0':>9s} "
          f"{'eps=1e-4':>9s}")
    for name, medium in media().items():
        reg = regularised(medium, P.DW)
        law, phi, eta = reg.law, medium.porosity, P.DW.viscosity
        s0 = sim.sorptivity(law, phi, eta)
        dev = {}
        for label, kw in (("defaults", {}), ("w=0.01", dict(kink_smoothing=0.01)),
                          ("w=0", dict(kink_smoothing=0.0)),
                          ("eps=1e-4", dict(saturated_storage=1e-4))):
            s = sim.sorptivity(law, phi, eta,
                               states=sim.regularised_states(regularised(medium, P.DW, **kw)))
            dev[label] = 100 * (s / s0 - 1)
        print(f"{name:32s} {reg.saturation_length:9.2e} "
              + " ".join(f"{v:+9.4f}" for v in dev.values()), flush=True)
        rows.append(dict(medium=name, L0=reg.saturation_length, rounding=reg.rounding,
                         sorptivity=s0, **{f"dev_{k}_pct": v for k, v in dev.items()}))
    return rows


def fv_against_similarity():
    rows = []
    scene = mp.Immersion(mp.Sheet(VG_SHEET), P.DW)
    law = regularised(VG_SHEET, P.DW).law
    s0 = sim.sorptivity(law, VG_SHEET.porosity, P.DW.viscosity)
    print(f"\nVG sheet: similarity sorptivity {s0:.7e} m/√s (per face); finite volumes, "
          "V/√t per face at t = 1 s:")
    t = np.array([0.0, 1e-3, 0.01, 0.1, 1.0])
    for w in CANDIDATES:
        for n, rtol in ((200, 1e-4), (400, 1e-6)):
            sol = mp.simulate(scene, 1.0, t_eval=t, mesh=mp.Mesh(n),
                              solver=mp.IDA(rtol=rtol, atol=1e-2 * rtol),
                              options=mp.TransportOptions(kink_smoothing=w))
            v = 0.5 * sol.absorbed_volume[-1]   # two faces
            print(f"  kink_smoothing={w:<5} {n} nodes rtol {rtol:g}: {v:.7e} "
                  f"({100 * (v / s0 - 1):+.4f} %), {sol.stats['steps']} steps", flush=True)
            rows.append(dict(kink_smoothing=w, nodes=n, rtol=rtol, v_sqrt_t=v,
                             similarity=s0, steps=sol.stats["steps"]))
    return rows


def cost_table(repeats):
    coated = mp.Sheet(P.MONDI_CF, P.COATING, "both")
    top = mp.Sheet(P.MONDI_CF, P.COATING, "top")
    scenes = {
        "immersion plain": (mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW), 10.0),
        "immersion coated": (mp.Immersion(coated, P.DW), 10.0),
        "curl plain": (mp.CurlTest(mp.Sheet(P.MONDI_CF), P.ML4, 8.7e-6), 10.0),
        "curl top-coated": (mp.CurlTest(top, P.ML4, 8.7e-6), 10.0),
        "VG sheet": (mp.Immersion(mp.Sheet(VG_SHEET), P.DW), 1.0),
    }
    rows = {}
    for _ in range(repeats):
        for name, (scene, t_end) in scenes.items():
            t = np.concatenate([[0.0], np.logspace(-5, np.log10(t_end), 121)])
            for w in CANDIDATES:
                try:
                    sol = mp.simulate(scene, t_end, t_eval=t, mesh=mp.Mesh(200),
                                      options=mp.TransportOptions(kink_smoothing=w))
                except mp.SolverError as err:   # a candidate that fails is a result too
                    rows.setdefault((name, w), dict(scene=name, kink_smoothing=w,
                                                    failure=str(err)[:120], walls=[]))
                    continue
                st = sol.stats
                r = rows.setdefault((name, w), dict(scene=name, kink_smoothing=w,
                                                    steps=st["steps"],
                                                    failed=st["failed_steps"],
                                                    residuals=st["residual_evaluations"],
                                                    jacobians=st["jacobian_evaluations"],
                                                    walls=[]))
                r["walls"].append(st["wall_time"])
    print("\ncost at 200 nodes (wall: median over repeats; ratio to the default in the "
          "same rounds):")
    out = []
    for (name, w), r in rows.items():
        if "failure" in r:
            print(f"  {name:18s} kink_smoothing={w:<5} FAILED: {r['failure']}")
            out.append({k: v for k, v in r.items() if k != "walls"})
            continue
        base = rows[(name, CANDIDATES[0])]
        ratio = np.median(np.array(r["walls"]) / np.array(base["walls"]))
        wall = float(np.median(r["walls"]))
        print(f"  {name:18s} kink_smoothing={w:<5} steps {r['steps']:5d} (failed "
              f"{r['failed']:4d}) residuals {r['residuals']:6d} wall {wall:.2f} s "
              f"(× {ratio:.2f})")
        out.append(dict({k: v for k, v in r.items() if k != "walls"}, wall_median=wall,
                        wall_ratio=float(ratio)))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--skip-sorptivity", action="store_true")
    args = ap.parse_args()
    if not args.skip_sorptivity:
        write_csv(RESULTS / "regularisation_sorptivity.csv", sorptivity_table())
        write_csv(RESULTS / "regularisation_fv.csv", fv_against_similarity())
    write_csv(RESULTS / "regularisation_cost.csv", cost_table(args.repeats))


if __name__ == "__main__":
    main()
