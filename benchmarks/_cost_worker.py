"""One timed run of a scene in its own process, printed as JSON (for immersion_cost.py).

Runs with whichever ``mol_paper`` is first on ``sys.path``, so the same worker times the
current code and an older copy (``PYTHONPATH=/path/to/old/checkout``); it uses only
names both have. After a warm-up run (the compiled kernels loaded), it times
``--repeat`` plain runs (wall and CPU time), then one run with timers around the
residual, the Jacobian, IDA's residual hook and Jacobian wrapper and the per-step
check, which splits the CPU time of a step into

* residual: the compiled residual call (the physics; with its numba dispatch), timed
  where the code binds it (``FieldEvaluator.residual_function``), else
  :meth:`Discretisation.residual`;
* Jacobian: :meth:`Discretisation.jacobian_entries`;
* Python overhead: the rest of the residual hook (step watch, deficit rows, the
  finiteness check), of the Jacobian wrapper (placing the entries) and the per-step
  bounds check;
* IDA internals: everything else (SUNDIALS' linear algebra and error control,
  scikit-sundae's wrapper, the root-function calls),

and records the time of every step attempt, for the steps and failed steps per decade.

Usage: python benchmarks/_cost_worker.py SCENE [--nodes 200] [--t-end 10] [--repeat 3]
       SCENE: plain, coated, curl or be_plain (backward Euler, plain immersion)
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

import mol_paper as mp
from mol_paper import presets as P


def scene_of(name: str):
    if name in ("plain", "be_plain"):
        return mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "none"), P.DW)
    if name == "coated":
        return mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW)
    if name == "curl":
        return mp.CurlTest(mp.Sheet(P.MONDI_CF, P.COATING, "none"), P.ML4)
    raise ValueError(f"scene {name!r} must be plain, coated, curl or be_plain")


def run(name: str, nodes: int, t_end: float):
    t = np.concatenate([[0.0], np.logspace(-5, math.log10(t_end), 121)])
    solver = mp.BackwardEuler(dt=t_end / 100) if name == "be_plain" else None
    return mp.simulate(scene_of(name), t_end, t_eval=t, mesh=mp.Mesh(nodes), solver=solver)


def instrument():
    """Timers (CPU time: the machine is shared) around the parts of a step."""
    from mol_paper.integrate import common, ida
    from mol_paper.transport import dae, fields, phase

    acc = dict(residual=0.0, jacobian=0.0, hook=0.0, jac_wrapper=0.0, check=0.0)
    attempts, accepted = [], []
    clock = time.process_time

    def timed(key, f):
        def g(*a):
            t0 = clock()
            try:
                return f(*a)
            finally:
                acc[key] += clock() - t0
        return g

    # the residual: the compiled call bound once per phase where the code has it
    # (FieldEvaluator.residual_function), else Discretisation.residual; the timers are
    # plain functions in place of the methods (no wrapper made per call)
    bound = getattr(getattr(fields, "FieldEvaluator", None), "residual_function", None)
    if bound is not None:
        fields.FieldEvaluator.residual_function = lambda self, wet: timed(
            "residual", bound(self, wet))
    else:
        dae.Discretisation.residual = timed("residual", dae.Discretisation.residual)
    dae.Discretisation.jacobian_entries = timed("jacobian", dae.Discretisation.jacobian_entries)
    phase.Phase.check_step = timed("check", phase.Phase.check_step)
    hook = ida._ResidualHook.__call__

    def hook_call(self, t, w, wp, r):   # scikit-sundae checks the signature
        t0 = clock()
        try:
            return hook(self, t, w, wp, r)
        finally:
            acc["hook"] += clock() - t0
    ida._ResidualHook.__call__ = hook_call
    wrap = ida._WithDeficits.jacobian

    def jac_call(self, t, w, wp, r, cj, j):
        t0 = clock()
        try:
            return wrap(self, t, w, wp, r, cj, j)
        finally:
            acc["jac_wrapper"] += clock() - t0
    ida._WithDeficits.jacobian = jac_call
    attempt, accept = common.StepWatch.attempt, common.StepWatch._accept

    def on_attempt(self, t, y=None):
        attempts.append(t)
        return attempt(self, t, y)

    def on_accept(self):
        accepted.append(self.last)
        return accept(self)
    common.StepWatch.attempt, common.StepWatch._accept = on_attempt, on_accept
    return acc, attempts, accepted


def per_decade(attempts, accepted, t_end):
    """Accepted and failed steps per decade of time (an attempt whose time was not
    accepted failed)."""
    edges = 10.0 ** np.arange(math.floor(math.log10(max(min(attempts), 1e-12))),
                              math.ceil(math.log10(t_end)) + 1)
    a = np.histogram(attempts, edges)[0]
    s = np.histogram(accepted, edges)[0]
    return [dict(decade=f"{lo:.0e}–{hi:.0e} s", steps=int(k), failed=int(m - k))
            for lo, hi, k, m in zip(edges[:-1], edges[1:], s, a, strict=True) if m]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene")
    ap.add_argument("--nodes", type=int, default=200)
    ap.add_argument("--t-end", type=float, default=10.0)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    run(args.scene, args.nodes, args.t_end)   # warm-up: the compiled kernels loaded
    walls, cpus = [], []
    for _ in range(args.repeat):
        w, c = time.perf_counter(), time.process_time()
        sol = run(args.scene, args.nodes, args.t_end)
        walls.append(time.perf_counter() - w)
        cpus.append(time.process_time() - c)
    st = sol.stats
    out = dict(scene=args.scene, nodes=args.nodes, wall=float(np.median(walls)),
               cpu=float(np.median(cpus)), steps=st["steps"], failed=st["failed_steps"],
               residuals=st["residual_evaluations"], jacobians=st["jacobian_evaluations"],
               mean_fiber_saturation_end=float(sol.mean_fiber_saturation()[-1]))
    if args.scene != "be_plain":
        acc, attempts, accepted = instrument()
        c = time.process_time()
        run(args.scene, args.nodes, args.t_end)
        total = time.process_time() - c
        n = len(accepted)
        overhead = (acc["hook"] - acc["residual"]) + (acc["jac_wrapper"] - acc["jacobian"]) \
            + acc["check"]
        out["per_step_us"] = {k: 1e6 * v / n for k, v in dict(
            residual=acc["residual"], jacobian=acc["jacobian"], python_overhead=overhead,
            ida_internals=total - acc["hook"] - acc["jac_wrapper"] - acc["check"],
            total=total).items()}
        out["per_decade"] = per_decade(attempts, accepted, args.t_end)
    else:
        out["newton_iterations"] = st.get("newton_iterations")
        out["per_step_us"] = dict(total=1e6 * out["cpu"] / st["steps"])
    print(json.dumps(out))


if __name__ == "__main__":
    main()
