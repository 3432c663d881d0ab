"""The wicking runs a user makes, at default settings: MondiCF in DW and the HF135 membrane
of ``examples/wicking.py`` in water, horizontal and vertical strips of 5 cm, 20 cm and
1 m, to 60, 600 and 3600 s, on Mesh(60), Mesh(200) and Mesh(800), with IDA's defaults
and backward Euler (Δt = t_end/600). One CSV row per run: finished or the error (the time
and the message), the largest fiber saturation over the accepted steps, steps, IDA's
restarts, backward Euler's most Newton iterations in a step, wall time, mass balance,
front and uptake (the table of docs/wicking.md, "The runs a user makes").

    python benchmarks/wicking_matrix.py [IDA|BE]   # → benchmarks/results/wicking_matrix.csv

Given one solver, only its rows are re-run; the other's rows already in the CSV are kept.
The CSV is rewritten after every run.
"""

from __future__ import annotations

import csv
import itertools
import sys
import time
from pathlib import Path

import numpy as np

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.transport.phase import Phase

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import wicking as example  # noqa: E402
from _results import RESULTS, write_csv  # noqa: E402  (benchmarks/ is on sys.path)

OUT = RESULTS / "wicking_matrix.csv"
COLUMNS = ("solver", "medium", "length_m", "inclination_deg", "t_end_s", "nodes", "ok",
           "t_failed_s", "error", "steps", "restarts", "newton_max", "max_fiber_saturation",
           "mass_balance", "front_m", "uptake_m", "wall_s")

_most = [0.0]          # largest fiber unknown over the accepted steps of the current run
_check = Phase.check_step


def _recording_check(self, t, y):
    """Phase.check_step, recording the fibers of the steps it accepts."""
    problem = _check(self, t, y)
    fiber = self.disc.layout.fiber
    if problem is None and len(fiber):
        _most[0] = max(_most[0], float(np.max(y[fiber])))
    return problem


def run(solver_name: str, med: str, length: float, beta: float, t_end: float,
        n: int) -> dict:
    """One run of the matrix as a CSV row."""
    medium, liquid = {"MondiCF": (P.MONDI_CF, P.DW),
                      "HF135": (example.hf135_medium(), example.WATER)}[med]
    solver = mp.IDA() if solver_name == "IDA" else mp.BackwardEuler(dt=t_end / 600)
    _most[0] = 0.0
    row = dict(solver=solver_name, medium=med, length_m=length, inclination_deg=beta,
               t_end_s=t_end, nodes=n)
    t0 = time.perf_counter()
    try:
        sol = mp.simulate(mp.Wicking(medium, liquid, length, beta), t_end,
                          mesh=mp.Mesh(n), solver=solver)
        balance = np.abs(sol.mass_balance_error).max() / sol.absorbed_volume[-1]
        row.update(ok=True, steps=sol.stats["steps"],
                   restarts=sol.stats.get("restarts", 0),
                   newton_max=sol.stats.get("newton_iterations_max", ""),
                   mass_balance=f"{balance:.3e}",
                   front_m=f"{sol.front_position(0.5)[-1]:.6e}",
                   uptake_m=f"{sol.absorbed_volume[-1]:.6e}")
    except mp.SolverError as err:
        row.update(ok=False, t_failed_s=f"{err.t:.6g}",
                   error=" ".join(str(err).split())[:300])
    row.update(wall_s=f"{time.perf_counter() - t0:.3g}",
               max_fiber_saturation=f"{_most[0]:.6f}" if med == "MondiCF" else "")
    return row


def main(only: str | None = None) -> list[dict]:
    keep = []
    if only and OUT.exists():
        with OUT.open(newline="") as fh:
            keep = [r for r in csv.DictReader(fh) if r["solver"] != only]
    Phase.check_step = _recording_check
    rows = []
    try:
        mp.simulate(mp.Wicking(P.MONDI_CF, P.DW, 0.05), 1.0, mesh=mp.Mesh(20))   # compile
        for case in itertools.product(("IDA", "BE"), ("MondiCF", "HF135"), (0.05, 0.2, 1.0),
                                      (0.0, 90.0), (60.0, 600.0, 3600.0), (60, 200, 800)):
            if only and case[0] != only:
                continue
            rows.append(run(*case))
            print(rows[-1], flush=True)
            write_csv(OUT, sorted(keep + rows, key=lambda r: r["solver"] != "IDA"),
                      first=COLUMNS)
    finally:
        Phase.check_step = _check
    return rows


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
