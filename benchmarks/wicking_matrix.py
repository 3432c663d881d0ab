"""The wicking runs a user makes, at default settings: MondiCF in DW and the HF135 membrane
of ``examples/wicking.py`` in water, horizontal and vertical strips of 5 cm, 20 cm and
1 m, to 60, 600 and 3600 s, on Mesh(60), Mesh(200) and Mesh(800), with IDA's defaults
and backward Euler (Δt = t_end/600). One JSON line per run: finished or the error, the
largest fiber saturation over the accepted steps, steps, IDA's restarts, wall time, mass
balance (the table of docs/wicking.md, "The runs a user makes").

    python benchmarks/wicking_matrix.py OUT.jsonl [IDA|BE]
"""

from __future__ import annotations

import itertools
import json
import sys
import time
from pathlib import Path

import numpy as np

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.transport.phase import Phase

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import wicking as example  # noqa: E402

_most = [0.0]          # largest fiber unknown over the accepted steps of the current run
_check = Phase.check_step


def _recording_check(self, t, y):
    """Phase.check_step, recording the fibers of the steps it accepts."""
    problem = _check(self, t, y)
    fiber = self.disc.layout.fiber
    if problem is None and len(fiber):
        _most[0] = max(_most[0], float(np.max(y[fiber])))
    return problem


def main(out: str, only: str | None = None) -> None:
    Phase.check_step = _recording_check
    media = {"MondiCF": (P.MONDI_CF, P.DW), "HF135": (example.hf135_medium(), example.WATER)}
    mp.simulate(mp.Wicking(P.MONDI_CF, P.DW, 0.05), 1.0, mesh=mp.Mesh(20))   # compile
    with open(out, "a") as f:
        for solver_name, med, length, beta, t_end, n in itertools.product(
                ("IDA", "BE"), media, (0.05, 0.2, 1.0), (0.0, 90.0), (60.0, 600.0, 3600.0),
                (60, 200, 800)):
            if only and solver_name != only:
                continue
            medium, liquid = media[med]
            solver = mp.IDA() if solver_name == "IDA" else mp.BackwardEuler(dt=t_end / 600)
            _most[0] = 0.0
            row = dict(solver=solver_name, medium=med, L=length, incl=beta, T=t_end, n=n)
            t0 = time.perf_counter()
            try:
                sol = mp.simulate(mp.Wicking(medium, liquid, length, beta), t_end,
                                  mesh=mp.Mesh(n), solver=solver)
                row.update(ok=True, steps=sol.stats["steps"],
                           restarts=sol.stats.get("restarts", 0),
                           mb=float(np.abs(sol.mass_balance_error).max()
                                    / sol.absorbed_volume[-1]),
                           front=float(sol.front_position(0.5)[-1]),
                           uptake=float(sol.absorbed_volume[-1]))
            except mp.SolverError as err:
                row.update(ok=False, err=str(err)[:160])
            row.update(wall=time.perf_counter() - t0, maxSf=_most[0])
            f.write(json.dumps(row) + "\n")
            f.flush()
            print(row, flush=True)
    Phase.check_step = _check


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else None)
