"""Wall time of one calibration: the curl test (plain MondiCF, ML4) on Mesh(30), its
curvature history to 3 s (40 log-spaced samples) made by the model itself with
D = 0.4e-11 m²/s and c_perm = 600, plus 1 % noise; both fitted back from
D = 1e-12, c_perm = 2000.

Usage: python benchmarks/calibration_demo.py      # writes results/calibration_demo.csv
"""

from __future__ import annotations

import numpy as np
from _results import RESULTS, write_csv  # benchmarks/_results.py (this folder is on sys.path)

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.calibration import model_curve, with_parameters


def main() -> None:
    scene = mp.CurlTest(mp.Sheet(P.MONDI_CF), P.ML4)
    t = np.geomspace(1e-3, 3.0, 40)
    mesh = mp.Mesh(30)
    truth, sol = model_curve(scene, t, "curvature", mesh=mesh,
                             solver=mp.IDA(rtol=1e-6, atol=1e-8))
    print(f"one simulation: {sol.stats['wall_time']:.2f} s, {sol.stats['steps']} steps")
    noise = 0.01 * np.ptp(truth)
    data = truth + np.random.default_rng(1).normal(0, noise, len(t))
    start = with_parameters(scene, {"paper.fiber_diffusivity": 1e-12, "paper.c_perm": 2000.0})
    fit = mp.calibrate(start, t, data, "curvature",
                       {"paper.fiber_diffusivity": (1e-13, 1e-10), "paper.c_perm": (50.0, 1e4)},
                       mesh=mesh)
    rows = []
    for k, true in (("paper.fiber_diffusivity", 0.4e-11), ("paper.c_perm", 600.0)):
        rows.append(dict(parameter=k, true=true, fitted=fit.values[k], std=fit.std[k],
                         log_std=fit.log_std[k], correlation=fit.correlation[0, 1],
                         rms=fit.rms, noise=noise, nfev=fit.nfev, wall_time=fit.wall_time))
        print(f"{k:24} fitted {fit.values[k]:.5g} ± {fit.std[k]:.2g} "
              f"(true {true:g}, error {fit.values[k] / true - 1:+.2%}, "
              f"σ/θ {fit.log_std[k]:.2%})")
    print(f"correlation {fit.correlation[0, 1]:+.2f}; rms misfit {fit.rms:.3g} 1/m "
          f"(noise {noise:.3g}); {fit.nfev} simulations; wall time {fit.wall_time:.1f} s; "
          f"{fit.message}")
    write_csv(RESULTS / "calibration_demo.csv", rows)


if __name__ == "__main__":
    main()
