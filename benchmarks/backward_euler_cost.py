"""Where a backward-Euler step's CPU time goes: the `be_plain` case of immersion_cost.py.

Plain MondiCF immersion in demi water, 200 nodes, ``BackwardEuler(dt=0.01)``, 100 steps
to 1 s (121 outputs). Each code version runs in its own process (this file with
``PYTHONPATH`` at the version); after a warm-up run (the compiled kernels loaded) it
times ``--repeat`` plain runs (CPU time, the median), then one run with timers around
the pieces of a step, each piece's time exclusive of the pieces it calls:

* residual: ``Discretisation.residual`` (the compiled physics);
* Jacobian: ``Discretisation.jacobian_entries``;
* banded solve: scipy's ``solve_banded`` (LAPACK, the older code) or the compiled
  ``banded_solve`` (filling the band included);
* coordinates: ``NewtonMap.coordinates`` and ``to_state`` (u or p ↔ the state), without
  the pressure inversion ``u_of_pressure`` (the continuation's, its own line);
* predictor: ``NewtonMap.stretched`` (the similarity stretch), without the above;
* the rest: the run's CPU time less these (the Newton loop, its line search and norms,
  the continuation's bookkeeping, the Jacobian's chain rule, the output recorder, the
  step check, ``simulate``'s assembly of the solution; the timers' own cost, ~1 µs
  per timed call, lands here too).

``--before PATH [PATH ...]`` runs the same measurement with the code at each PATH (a
checkout with ``mol_paper/``) too, interleaved over ``--rounds`` rounds, and prints them
side by side (medians; the ratio against the last PATH). Per step and per Newton
iteration [µs].

Usage: python benchmarks/backward_euler_cost.py [--before PATH ...] [--rounds 3]
       [--repeat 3]
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys
import time

import numpy as np

PIECES = ("residual", "Jacobian", "banded solve", "coordinates", "pressure inversion",
          "predictor")


def _measure(repeat: int) -> dict:
    import mol_paper as mp
    from mol_paper import presets as P
    from mol_paper.integrate import backward_euler as be
    from mol_paper.transport import dae, newton

    def run():
        t = np.concatenate([[0.0], np.logspace(-5, 0, 121)])
        return mp.simulate(mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "none"), P.DW), 1.0,
                           t_eval=t, mesh=mp.Mesh(200), solver=mp.BackwardEuler(dt=0.01))

    run()
    cpus = []
    for _ in range(repeat):
        c = time.process_time()
        sol = run()
        cpus.append(time.process_time() - c)
    acc = dict.fromkeys(PIECES, 0.0)
    stack = []   # [piece, time of the pieces it called] of the timed calls in progress
    clock = time.process_time

    def timed(piece, f):
        def g(*a, **k):
            stack.append([piece, 0.0])
            t0 = clock()
            try:
                return f(*a, **k)
            finally:
                dt = clock() - t0
                _, inner = stack.pop()
                acc[piece] += dt - inner
                if stack:
                    stack[-1][1] += dt
        return g

    dae.Discretisation.residual = timed("residual", dae.Discretisation.residual)
    dae.Discretisation.jacobian_entries = timed("Jacobian", dae.Discretisation.jacobian_entries)
    for name in ("coordinates", "to_state"):
        setattr(newton.NewtonMap, name, timed("coordinates", getattr(newton.NewtonMap, name)))
    newton.NewtonMap.u_of_pressure = timed("pressure inversion", newton.NewtonMap.u_of_pressure)
    newton.NewtonMap.stretched = timed("predictor", newton.NewtonMap.stretched)
    if hasattr(be, "banded_solve"):
        be.banded_solve = timed("banded solve", be.banded_solve)
    else:
        be.linalg.solve_banded = timed("banded solve", be.linalg.solve_banded)
    c = clock()
    run()
    timed_cpu = clock() - c
    st = sol.stats
    return dict(cpu=float(np.median(cpus)), timed_cpu=timed_cpu, steps=st["steps"],
                iterations=st["newton_iterations"], residuals=st["residual_evaluations"],
                jacobians=st["jacobian_evaluations"],
                mean_fiber_saturation_end=float(sol.mean_fiber_saturation()[-1]),
                pieces=acc)


def _worker(code: pathlib.Path, repeat: int) -> dict:
    env = dict(os.environ, PYTHONPATH=str(code))
    out = subprocess.run([sys.executable, __file__, "--worker", "--repeat", str(repeat)],
                         env=env, capture_output=True, text=True, check=True, timeout=1800)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _split(m: dict) -> dict:
    """Per step [µs] of each piece and the rest (of the plain runs' CPU time)."""
    per = {k: 1e6 * v / m["steps"] for k, v in m["pieces"].items()}
    per["the rest"] = 1e6 * m["cpu"] / m["steps"] - sum(per.values())
    per["total"] = 1e6 * m["cpu"] / m["steps"]
    return per


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--before", type=pathlib.Path, nargs="+", default=[])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        print(json.dumps(_measure(args.repeat)))
        return
    here = pathlib.Path(__file__).resolve().parent.parent
    versions = {"after": here} | {p.name: p.resolve() for p in args.before}
    runs = {v: [] for v in versions}
    for _ in range(args.rounds):
        for v in reversed(list(versions)):
            runs[v].append(_worker(versions[v], args.repeat))
    med = {}
    for v, rs in runs.items():
        splits = [_split(m) for m in rs]
        med[v] = {k: float(np.median([s[k] for s in splits])) for k in splits[0]}
        m = rs[-1]
        print(f"{v}: {m['steps']} steps, {m['iterations']} Newton iterations, "
              f"{m['residuals']} residuals, {m['jacobians']} Jacobians, mean S_f at 1 s "
              f"{m['mean_fiber_saturation_end']!r}")
    its = {v: rs[-1]["iterations"] / rs[-1]["steps"] for v, rs in runs.items()}
    cols = list(versions)[::-1]
    print(f"\nCPU µs per step (per Newton iteration), medians of {args.rounds} rounds:")
    print(f"{'piece':20s}" + "".join(f"{c:>22s}" for c in cols)
          + (f"   after/{cols[0]}" if len(cols) > 1 else ""))
    for k in (*PIECES, "the rest", "total"):
        line = f"{k:20s}" + "".join(f"{med[c][k]:14.0f} ({med[c][k] / its[c]:5.0f})"
                                    for c in cols)
        if len(cols) > 1 and med[cols[0]][k] > 0:
            line += f"   {med['after'][k] / med[cols[0]][k]:10.2f}"
        print(line)


if __name__ == "__main__":
    main()
