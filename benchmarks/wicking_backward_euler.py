"""Backward Euler along a wicking strip: its default step grid (from 1e-4 s growing 1.02
per step) and other grids against IDA at rtol 1e-8, and the convergence of its
``front_reached`` time with Δt (docs/wicking.md, "Backward Euler along a strip").

    python benchmarks/wicking_backward_euler.py   # → benchmarks/results/wicking_backward_euler.csv

Rows: ``kind`` "grid" (a 5 cm MondiCF strip, 200 graded nodes: the front and uptake at
t_end relative to IDA at rtol 1e-8, and for the horizontal strip the time the front
reaches 1 mm), "hf135" (the HF135 membrane of ``examples/wicking.py`` from Buser's θ_i
to 4 cm, 200 uniform nodes: the event time), "event" (a 5 mm strip, 50 uniform nodes:
the event time at 1 mm for uniform steps Δt against IDA at rtol 1e-9) and "event_default"
(the default 5 cm strip: the event time at 1 mm for uniform steps Δt).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import mol_paper as mp
from mol_paper import presets as P

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import wicking as example  # noqa: E402
from _results import RESULTS, write_csv  # noqa: E402  (benchmarks/ is on sys.path)

TIGHT = mp.IDA(rtol=1e-8, atol=1e-10)
GRIDS = {"IDA": mp.IDA(), "BE()": mp.BackwardEuler(), "BE dt=0.1": mp.BackwardEuler(dt=0.1),
         "BE growth=1.05": mp.BackwardEuler(growth=1.05),
         "BE growth=1.1": mp.BackwardEuler(growth=1.1)}


def _stop(length=0.05, at=0.001):
    return mp.Wicking(P.MONDI_CF, P.DW, length, stop_at=at)


def grids() -> list[dict]:
    """Front and uptake at the end, and the event time, per step grid."""
    rows = []
    for beta, t_end in ((0.0, 60.0), (90.0, 600.0)):
        scene = mp.Wicking(P.MONDI_CF, P.DW, 0.05, beta)
        t = np.linspace(0.0, t_end, 61)
        ref = mp.simulate(scene, t_end, t_eval=t, solver=TIGHT)
        t_hit = mp.simulate(_stop(), t_end, solver=TIGHT).events["front_reached"] \
            if beta == 0.0 else None
        for name, solver in GRIDS.items():
            sol = mp.simulate(scene, t_end, t_eval=t, solver=solver)
            row = dict(kind="grid", inclination_deg=beta, t_end_s=t_end, solver=name,
                       steps=sol.stats["steps"],
                       front_err=sol.front_position()[-1] / ref.front_position()[-1] - 1.0,
                       uptake_err=sol.absorbed_volume[-1] / ref.absorbed_volume[-1] - 1.0)
            if t_hit is not None:
                event = mp.simulate(_stop(), t_end, solver=solver).events["front_reached"]
                row.update(t_ref_s=t_hit, t_event_s=event, event_err=event / t_hit - 1.0)
            rows.append(row)
            print(row, flush=True)
    return rows


def hf135() -> list[dict]:
    """HF135 from Buser's θ_i to 4 cm: the event time of the default grid and IDA."""
    scene = mp.Wicking(example.hf135_medium(), example.WATER, 0.05, 0.0,
                       initial=example.hf135_initial(), stop_at=0.04)
    mesh = mp.Mesh(200, grading=0.0)
    t_ref = mp.simulate(scene, 1e3, mesh=mesh, solver=TIGHT).events["front_reached"]
    rows = []
    for name in ("IDA", "BE()"):
        sol = mp.simulate(scene, 1e3, mesh=mesh, solver=GRIDS[name])
        event = sol.events["front_reached"]
        rows.append(dict(kind="hf135", inclination_deg=0.0, solver=name,
                         steps=sol.stats["steps"], t_ref_s=t_ref, t_event_s=event,
                         event_err=event / t_ref - 1.0))
        print(rows[-1], flush=True)
    return rows


def event_convergence() -> list[dict]:
    """The event time of uniform steps Δt against IDA (5 mm strip, 50 uniform nodes), and
    on the default 5 cm strip."""
    rows = []
    mesh = mp.Mesh(50, grading=0.0)
    t_ref = mp.simulate(_stop(0.005), 200.0, mesh=mesh,
                        solver=mp.IDA(rtol=1e-9, atol=1e-11)).events["front_reached"]
    for dt in (10.0, 4.0, 2.0, 1.0, 0.5, 0.25, 0.125, 0.0625):
        sol = mp.simulate(_stop(0.005), 200.0, mesh=mesh, solver=mp.BackwardEuler(dt=dt))
        event = sol.events["front_reached"]
        rows.append(dict(kind="event", solver=f"BE dt={dt:g}", dt_s=dt,
                         steps=sol.stats["steps"], t_ref_s=t_ref, t_event_s=event,
                         event_err=event / t_ref - 1.0))
        print(rows[-1], flush=True)
    t_ref = mp.simulate(_stop(), 200.0, solver=mp.IDA()).events["front_reached"]
    for dt in (10.0, 1.0, 0.1):
        sol = mp.simulate(_stop(), 200.0, solver=mp.BackwardEuler(dt=dt))
        event = sol.events["front_reached"]
        rows.append(dict(kind="event_default", solver=f"BE dt={dt:g}", dt_s=dt,
                         steps=sol.stats["steps"], t_ref_s=t_ref, t_event_s=event,
                         event_err=event / t_ref - 1.0))
        print(rows[-1], flush=True)
    return rows


if __name__ == "__main__":
    out = grids() + hf135() + event_convergence()
    write_csv(RESULTS / "wicking_backward_euler.csv", out,
              first=("kind", "solver", "inclination_deg", "t_end_s", "dt_s", "steps",
                     "front_err", "uptake_err", "t_ref_s", "t_event_s", "event_err"))
