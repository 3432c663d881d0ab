"""Curl tests beyond 10 s, every retention law: how far the sheet curls at 300 s.

The plain and the top-coated curl test (ML4, 8.7 ml/m² on the top face; MondiCF, the
coating on top) to 300 s with each law of ``law_comparison.py`` (linear, and Brooks–Corey
Mualem / Burdine and van Genuchten–Mualem fitted to the linear law's S(p_c) of the same
medium), default mesh and IDA defaults: the largest |κ| and its time (plain), κ(100 s)
and κ(300 s) (top-coated). A run refused at the default rtol (its error estimate let the
solution leave its physical bounds) is recorded as such and repeated at rtol 1e-5.

Usage: python benchmarks/long_curl.py [--nodes 200] [--t-end 300]
Writes benchmarks/results/long_curl.csv (docs/validation.md's table ``long_curl`` is
generated from it by make_tables.py).
"""

from __future__ import annotations

import argparse

import numpy as np
from _results import RESULTS, write_csv  # benchmarks/_results.py (this folder is on sys.path)

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.fitting import with_fitted_law

# the row label of each law → (its class, None for the linear law; the permeability)
LAWS = {"linear": (None, None), "brooks_corey": (mp.BrooksCorey, None),
        "brooks_corey_burdine": (mp.BrooksCorey, "burdine"),
        "van_genuchten": (mp.VanGenuchten, None)}


def run(sheet, t_end: float, nodes: int, rtol: float) -> dict:
    """One curl test: κ_max and its time, κ(100 s), κ(t_end), or the refusal."""
    grid = np.logspace(-5, np.log10(t_end), 201)
    grid[-1] = t_end   # 10**log10(t_end) can round above t_end
    t = np.union1d(np.concatenate([[0.0], grid]), [10.0, 100.0])
    t = t[t <= t_end]
    solver = mp.IDA(rtol=rtol, atol=rtol / 100)
    try:
        sol = mp.simulate(mp.CurlTest(sheet, P.ML4, dose=8.7e-6), t_end, t_eval=t,
                          mesh=mp.Mesh(nodes), solver=solver)
    except mp.SolverError as err:
        return dict(rtol=rtol, status="refused", t_failed=err.t, message=str(err)[:200])
    k = int(np.argmax(np.abs(sol.curvature)))
    at = {s: float(sol.curvature[int(np.argmin(np.abs(sol.t - s)))]) for s in (10.0, 100.0)}
    return dict(rtol=rtol, status="ok", kappa_max=float(sol.curvature[k]),
                t_kappa_max=float(sol.t[k]), kappa_10s=at[10.0], kappa_100s=at[100.0],
                kappa_end=float(sol.curvature[-1]), t_end=float(sol.t[-1]),
                steps=sol.stats["steps"], failed_steps=sol.stats["failed_steps"],
                wall_time=sol.stats["wall_time"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nodes", type=int, default=200)
    ap.add_argument("--t-end", type=float, default=300.0)
    args = ap.parse_args()
    opts = mp.TransportOptions()
    rows = []
    for law, (cls, permeability) in LAWS.items():
        paper = with_fitted_law(P.MONDI_CF, cls, permeability=permeability)
        coating = with_fitted_law(P.COATING, cls, permeability=permeability)
        for coated in ("none", "top"):
            sheet = mp.Sheet(paper, coating, coated)
            for rtol in (1e-4, 1e-5):
                r = dict(law=law, coated=coated, nodes=args.nodes,
                         kink_smoothing=opts.kink_smoothing,
                         **run(sheet, args.t_end, args.nodes, rtol))
                rows.append(r)
                print({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()},
                      flush=True)
                if r["status"] == "ok":
                    break
    write_csv(RESULTS / "long_curl.csv", rows)


if __name__ == "__main__":
    main()
