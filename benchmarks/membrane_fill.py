"""Immersion of van Genuchten sheets without (or with a tiny) air entry, from the dry
start until ten times the filling time: which integrator settings finish.

Media given by their hydraulics (no fibers): a MondiCF-like sheet (MondiCF's thickness
89.4 µm, porosity and eq. D.12 permeability 1.35e-16 m², α of the law fitted to
MondiCF, r_α = 4.3 µm in DW), a membrane (120 µm, φ = 0.7, k = 3e-13 m², α = 2e-5 1/Pa)
and HF135 (135 µm, Buser 2016: k = 5.5e-13 m², φ = 0.8977, α = 2.6e-5 1/Pa), each with
n ∈ {1.5, 2, 2.5, 4} and (α h_s)^n ∈ {1e-12 (none for n ≥ 2), 1e-10, 1e-8, 1e-6, 1e-4};
for n = 1.5 the air entry 1e-3 Pa (raised to the floor (α h_s)^n = 1e-12) and 1 Pa as
well. Integrators: IDA at rtol 1e-4 (default) and 1e-6, backward Euler at Δt = 1e-4 …
1 s. Per case: whether it finished, steps, wall time [s] (noisy: a shared machine),
mass balance / absorbed volume, saturation range, the filling time t_fill (first output
with mean pore saturation ≥ 0.999) and the run's end (≥ 10 t_fill).

Usage: python benchmarks/membrane_fill.py [--nodes 200[,400,...]] [--solvers ida,ida6,be0.0001,...]
       [--media mondi,membrane,hf135] [--laws 2.5:0,1.5:1e-3Pa] [--t-end T]
       [--csv benchmarks/results/membrane_fill.csv] [--append]

The committed matrix (docs/decisions.md, table ``membrane_fill``) is four runs into one file:
    python benchmarks/membrane_fill.py --nodes 60,100,200,400,800
    python benchmarks/membrane_fill.py --solvers ida6 --append
    python benchmarks/membrane_fill.py --solvers be0.0001,be0.001,be0.01,be0.1,be1 \
        --media membrane,hf135 --append
    python benchmarks/membrane_fill.py --solvers be0.01,be0.1,be1 --media mondi --append
"""

from __future__ import annotations

import argparse
import csv
import pathlib
import time

import numpy as np
from _results import RESULTS, write_csv  # benchmarks/_results.py (this folder is on sys.path)

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.laws import young_laplace_constant
from mol_paper.laws.hydraulics import saturated_permeability

#: (thickness [m], porosity [-], permeability [m²], α [1/Pa], end of the run [s])
MEDIA = {
    "mondi": (P.MONDI_CF.thickness, P.MONDI_CF.porosity, saturated_permeability(P.MONDI_CF),
              4.3e-6 / young_laplace_constant(P.DW.surface_tension,
                                              P.MONDI_CF.contact_angle_deg), 15.0),
    "membrane": (120e-6, 0.7, 3e-13, 2e-5, 0.01),
    "hf135": (135e-6, 0.945 - 0.0473, 5.5e-13, 0.2555 / (1000.0 * 9.81), 0.01),
}
LAWS = ([(1.5, "1e-3Pa"), (1.5, "1Pa")] + [(1.5, a) for a in (1e-10, 1e-8, 1e-6, 1e-4)]
        + [(n, a) for n in (2.0, 2.5, 4.0) for a in (0.0, 1e-10, 1e-8, 1e-6, 1e-4)])
SOLVERS = {"ida": lambda: mp.IDA(), "ida6": lambda: mp.IDA(rtol=1e-6, atol=1e-8),
           **{f"be{dt:g}": (lambda dt=dt: mp.BackwardEuler(dt=dt))
              for dt in (1e-4, 1e-3, 1e-2, 0.1, 1.0)}}


def medium(name: str, n: float, entry) -> mp.Medium:
    """The medium ``name`` with van Genuchten n and air entry ``entry``: (α h_s)^n, 0 for
    none, or a pressure like "1Pa"."""
    h, phi, k, alpha, _ = MEDIA[name]
    if isinstance(entry, str):
        h_s = float(entry.removesuffix("Pa"))
    else:
        h_s = 0.0 if entry == 0.0 else entry ** (1.0 / n) / alpha
    law = mp.VanGenuchten(alpha=alpha, n=n, air_entry_pressure=h_s)
    return mp.Medium.from_hydraulics(h, phi, k, law, name=name)


def run_case(name: str, n: float, entry, nodes: int, solver: str,
             t_end: float | None = None) -> dict:
    """One immersion to ``t_end`` (default: the medium's, at least 5 steps of backward
    Euler): the row of the table."""
    if t_end is None:
        t_end = MEDIA[name][4]
        if solver.startswith("be"):
            t_end = max(t_end, 5.0 * float(solver[2:]))
    scene = mp.Immersion(mp.Sheet(medium(name, n, entry)), P.DW)
    t_eval = np.concatenate([[0.0], np.geomspace(1e-6 * t_end, t_end, 61)])
    row = {"medium": name, "n": n, "air_entry": entry, "nodes": nodes, "solver": solver,
           "t_end": t_end}
    t0 = time.perf_counter()
    try:
        sol = mp.simulate(scene, t_end, mesh=mp.Mesh(nodes), t_eval=t_eval,
                          solver=SOLVERS[solver]())
    except Exception as err:   # a refused or failed run is a row of the table
        return {**row, "ok": False, "wall_s": round(time.perf_counter() - t0, 2),
                "message": f"{type(err).__name__}: {err}"[:160]}
    row["wall_s"] = round(time.perf_counter() - t0, 2)
    row["ok"] = bool(sol.success)
    if not sol.success:
        return {**row, "message": sol.message[:160]}
    v = sol.absorbed_volume
    mean = sol.mean_pore_saturation()
    full = np.flatnonzero(mean >= 0.999)
    t_fill = float(sol.t[full[0]]) if len(full) else float("nan")
    return {**row, "steps": sol.stats["steps"], "failed": sol.stats.get("failed_steps", 0),
            "newton_max": sol.stats.get("newton_iterations_max", ""),
            "mass_balance": float(np.abs(sol.mass_balance_error).max() / v[-1]),
            "s_min": float(np.nanmin(sol.pore_saturation)),
            "s_max": float(np.nanmax(sol.pore_saturation)),
            "t_fill": t_fill, "ends_after_fill": t_end / t_fill if len(full) else 0.0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nodes", default="200", help="comma-separated meshes")
    ap.add_argument("--solvers", default="ida", help=f"comma-separated: {', '.join(SOLVERS)}")
    ap.add_argument("--media", default=",".join(MEDIA))
    ap.add_argument("--laws", default=None,
                    help="comma-separated n:entry pairs, e.g. 2.5:0,1.5:1e-3Pa (default all)")
    ap.add_argument("--t-end", type=float, default=None, help="end of every run [s]")
    ap.add_argument("--csv", default=str(RESULTS / "membrane_fill.csv"))
    ap.add_argument("--append", action="store_true",
                    help="add the rows to those already in --csv instead of replacing them")
    args = ap.parse_args()
    laws = LAWS
    if args.laws:
        laws = [(float(a), b if b.endswith("Pa") else float(b))
                for a, b in (x.split(":") for x in args.laws.split(","))]
    rows = []
    if args.append and pathlib.Path(args.csv).exists():
        with open(args.csv, newline="") as fh:
            rows = list(csv.DictReader(fh))
    first = len(rows)
    for name in args.media.split(","):
        for solver in args.solvers.split(","):
            for nodes in map(int, args.nodes.split(",")):
                for n, entry in laws:
                    row = run_case(name, n, entry, nodes, solver, args.t_end)
                    rows.append(row)
                    print(row, flush=True)
    write_csv(args.csv, rows)
    ok = sum(r["ok"] for r in rows[first:])
    print(f"{ok} of {len(rows) - first} cases finished")


if __name__ == "__main__":
    main()
