"""What the reported calibration uncertainty means: the fiber diffusivity D fitted from a
noisy immersion strain history (plain MondiCF in demi water, 30 log-spaced samples from
1 ms to 0.5 s, 1 % noise of the history's range, 10 noise seeds), the fit on Mesh(20)
with IDA(rtol=1e-6, atol=1e-8), from D = 1e-11 m²/s, bounds (1e-13, 1e-10). The data are
made four ways:

- ``own model``: by the fit's own discretisation (Mesh(20), the same tolerance);
- ``finer data``: on Mesh(160) at rtol 1e-9 (what a converged model would give);
- ``finer data, c_perm +10 %``: as above with the paper's permeability constant 10 %
  higher than the fit assumes (a misjudged fixed parameter);
- ``finer data, weak-form exchange``: as above with the other exchange reading (thesis
  eq. 3.4b, fibers 1/(1 − φ_p) faster), which the fit does not know.

Per variant: the mean error of D, the scatter of the 10 estimates, the mean reported
σ (the covariance from the Jacobian at the optimum, s² (JᵀJ)⁻¹), the share of seeds
whose error lies within 2 reported σ, and the rms misfit against the noise.

Usage: python benchmarks/calibration_realism.py   → results/calibration_realism.csv
"""

from __future__ import annotations

import dataclasses
import sys

import numpy as np
from _results import RESULTS, write_csv  # benchmarks/_results.py (this folder is on sys.path)

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.calibration import model_curve, with_parameters

TRUE_D = P.MONDI_CF.fiber_diffusivity
KEY = "paper.fiber_diffusivity"
T = np.geomspace(1e-3, 0.5, 30)
SEEDS = range(10)
FIT = dict(mesh=mp.Mesh(20), solver=mp.IDA(rtol=1e-6, atol=1e-8))
FINE = dict(mesh=mp.Mesh(160), solver=mp.IDA(rtol=1e-9, atol=1e-11))


def variants():
    """Label → (scene, keyword arguments) that make the data."""
    plain = mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW)
    leaky = mp.Immersion(mp.Sheet(dataclasses.replace(P.MONDI_CF,
                                                      c_perm=1.1 * P.MONDI_CF.c_perm)), P.DW)
    return {"own model": (plain, FIT),
            "finer data": (plain, FINE),
            "finer data, c_perm +10 %": (leaky, FINE),
            "finer data, weak-form exchange": (plain, dict(
                FINE, options=mp.TransportOptions(exchange="weak_form")))}


def main() -> int:
    scene = mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW)
    start = with_parameters(scene, {KEY: 1e-11})
    rows = []
    for label, (data_scene, kw) in variants().items():
        truth, _ = model_curve(data_scene, T, "strain", **kw)
        noise = 0.01 * np.ptp(truth)
        errors, sigmas, misfits = [], [], []
        for seed in SEEDS:
            data = truth + np.random.default_rng(seed).normal(0.0, noise, len(T))
            fit = mp.calibrate(start, T, data, "strain", {KEY: (1e-13, 1e-10)}, **FIT)
            err, sd = fit.values[KEY] / TRUE_D - 1, fit.std[KEY] / TRUE_D
            errors.append(err)
            sigmas.append(sd)
            misfits.append(fit.rms / noise)
            rows.append(dict(variant=label, seed=seed, error=f"{err:.4e}", sigma=f"{sd:.4e}",
                             rms_over_noise=f"{fit.rms / noise:.3f}", nfev=fit.nfev))
        errors, sigmas = np.array(errors), np.array(sigmas)
        summary = dict(variant=label, seed="summary", mean_error=f"{errors.mean():.4e}",
                       scatter=f"{errors.std(ddof=1):.4e}", mean_sigma=f"{sigmas.mean():.4e}",
                       within_2_sigma=int(np.sum(np.abs(errors) <= 2 * sigmas)),
                       seeds=len(errors), rms_over_noise=f"{np.mean(misfits):.3f}")
        rows.append(summary)
        print(f"{label:34s} mean error {errors.mean():+.2%}, scatter {errors.std(ddof=1):.2%}, "
              f"mean σ {sigmas.mean():.2%}, within 2σ {summary['within_2_sigma']}/"
              f"{len(errors)}, rms/noise {np.mean(misfits):.2f}", flush=True)
    write_csv(RESULTS / "calibration_realism.csv", rows, first=("variant", "seed"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
