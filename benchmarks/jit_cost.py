"""What the compiled residual and Jacobian save: the same run compiled and as plain Python.

The plain MondiCF immersion in demi water (200 nodes, to ``--t-end``, default 1e-4 s: the
first ~600 steps, so that the plain-Python run stays short), timed by
``_cost_worker.py`` in its own process with ``MOL_PAPER_JIT=1`` (numba) and
``MOL_PAPER_JIT=0`` (the same source as plain Python), ``--rounds`` interleaved rounds;
per call the CPU time of the residual and of the Jacobian (medians over the rounds).
Writes benchmarks/results/jit_cost.csv (docs/performance.md's numbers are generated
from it by make_tables.py).

Usage: python benchmarks/jit_cost.py [--t-end 1e-4] [--rounds 2]
"""

from __future__ import annotations

import argparse
import os

import numpy as np
from _results import RESULTS, write_csv  # benchmarks/_results.py (this folder is on sys.path)
from immersion_cost import HERE, worker


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--t-end", type=float, default=1e-4)
    ap.add_argument("--rounds", type=int, default=2)
    args = ap.parse_args()
    runs = {"compiled": [], "python": []}
    for _ in range(args.rounds):   # interleaved: the machine's speed drifts
        for name, jit in (("compiled", "1"), ("python", "0")):
            env = dict(os.environ, MOL_PAPER_JIT=jit)
            runs[name].append(worker("plain", args.t_end, HERE.parent, repeat=1, env=env))
    rows = []
    for name, rs in runs.items():
        per_call = {}
        for part, count in (("residual", "residuals"), ("jacobian", "jacobians")):
            per_call[part] = float(np.median([r["per_step_us"][part] * r["steps"] / r[count]
                                              for r in rs]))
        rows.append(dict(version=name, nodes=rs[-1]["nodes"], t_end=args.t_end,
                         steps=rs[-1]["steps"], residuals=rs[-1]["residuals"],
                         jacobians=rs[-1]["jacobians"],
                         cpu_s=float(np.median([r["cpu"] for r in rs])),
                         residual_us_per_call=per_call["residual"],
                         jacobian_us_per_call=per_call["jacobian"]))
        print(rows[-1], flush=True)
    write_csv(RESULTS / "jit_cost.csv", rows)


if __name__ == "__main__":
    main()
