"""Backward Euler along a wicking strip: its default step grid (from 1e-4 s growing 1.02
per step) and other grids against IDA at rtol 1e-8, and the convergence of its
``front_reached`` time with Δt (docs/wicking.md, "Backward Euler along a strip").

    python benchmarks/wicking_backward_euler.py
"""

from __future__ import annotations

import numpy as np

import mol_paper as mp
from mol_paper import presets as P

TIGHT = mp.IDA(rtol=1e-8, atol=1e-10)


def grids() -> None:
    """Front and uptake at the end, and the event time, per step grid."""
    for beta, t_end in ((0.0, 60.0), (90.0, 600.0)):
        scene = mp.Wicking(P.MONDI_CF, P.DW, 0.05, beta)
        t = np.linspace(0.0, t_end, 61)
        ref = mp.simulate(scene, t_end, t_eval=t, solver=TIGHT)
        hit = dict(solver=TIGHT) if beta == 0.0 else None
        if hit:
            t_hit = mp.simulate(mp.Wicking(P.MONDI_CF, P.DW, 0.05, stop_at=0.001), t_end,
                                **hit).events["front_reached"]
        for solver in (mp.IDA(), mp.BackwardEuler(), mp.BackwardEuler(dt=0.1),
                       mp.BackwardEuler(growth=1.05), mp.BackwardEuler(growth=1.1)):
            sol = mp.simulate(scene, t_end, t_eval=t, solver=solver)
            front = sol.front_position()[-1] / ref.front_position()[-1] - 1.0
            uptake = sol.absorbed_volume[-1] / ref.absorbed_volume[-1] - 1.0
            line = (f"{beta:3g}° to {t_end:g} s  {solver!s:.45s}  front {front:+.2e}  "
                    f"uptake {uptake:+.2e}  {sol.stats['steps']} steps")
            if hit:
                event = mp.simulate(mp.Wicking(P.MONDI_CF, P.DW, 0.05, stop_at=0.001), t_end,
                                    solver=solver).events["front_reached"]
                line += f"  event at 1 mm {event / t_hit - 1.0:+.2e}"
            print(line, flush=True)


def event_convergence() -> None:
    """The event time of uniform steps Δt against IDA (5 mm strip, 50 uniform nodes)."""
    scene = mp.Wicking(P.MONDI_CF, P.DW, 0.005, stop_at=0.001)
    mesh = mp.Mesh(50, grading=0.0)
    ref = mp.simulate(scene, 200.0, mesh=mesh, solver=mp.IDA(rtol=1e-9, atol=1e-11))
    t_ref = ref.events["front_reached"]
    print(f"IDA rtol 1e-9: front at 1 mm at {t_ref:.6f} s")
    last = None
    for dt in (10.0, 4.0, 2.0, 1.0, 0.5, 0.25, 0.125, 0.0625):
        sol = mp.simulate(scene, 200.0, mesh=mesh, solver=mp.BackwardEuler(dt=dt))
        err = sol.events["front_reached"] / t_ref - 1.0
        ratio = "" if last is None else f"  ratio {last / err:.2f}"
        print(f"Δt {dt:7.4g} s  event {err:+.3e}  {sol.stats['steps']} steps{ratio}")
        last = err


if __name__ == "__main__":
    grids()
    event_convergence()
