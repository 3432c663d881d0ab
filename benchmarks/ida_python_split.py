"""CPU time per IDA step of mol_paper's own Python around scikit-sundae, this code against
an older copy, side by side.

For the plain and coated MondiCF immersion in DW (200 nodes, to 10 s, 122 output times)
each code runs in its own process (interleaved rounds: the machine's speed drifts) three
ways, each the median of ``--repeat`` runs after a warm-up:

* ``full``: ``simulate`` as it is;
* ``no_root``: without IDA's root function (no per-step check, no copy of the last
  accepted state; these scenes have no events and no step is refused, so the steps are
  the same);
* ``trivial_hook``: also with a residual hook that only calls the unknowns' residual (no
  step watch, wall-time guard or finiteness test).

The differences per accepted step are the root function's path (scikit-sundae's call,
the check, the copy) and the hook's; the last way is the rest (SUNDIALS, scikit-sundae's
wrapping, the residual and Jacobian with their gathers and placements). The steps and
evaluation counts of each way are printed: they must agree between the codes.

Usage: python benchmarks/ida_python_split.py --before PATH [--rounds 4] [--repeat 3]
       (PATH: a checkout of the older code, e.g. ``git archive main | tar -x -C PATH``)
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

HERE = pathlib.Path(__file__).parent
CASES = ("plain", "coated")
WAYS = ("full", "no_root", "trivial_hook")


def child(repeat: int) -> dict:
    """The three ways of each case with the mol_paper first on sys.path."""
    import mol_paper as mp
    from mol_paper import presets as P
    from mol_paper.integrate import ida

    t_eval = np.concatenate([[0.0], np.logspace(-5, 1, 121)])

    def run(case):
        sheet = mp.Sheet(P.MONDI_CF, P.COATING, "both" if case == "coated" else "none")
        c = time.process_time()
        sol = mp.simulate(mp.Immersion(sheet, P.DW), 10.0, t_eval=t_eval, mesh=mp.Mesh(200))
        st = sol.stats
        return (time.process_time() - c, st["steps"], st["failed_steps"],
                st["residual_evaluations"], st["jacobian_evaluations"])

    root, call = ida._root_function, ida._ResidualHook.__call__

    def no_root(system, unknowns, watch, last_good):
        return None, 0

    def trivial(self, t, w, wp, res):   # scikit-sundae checks the signature
        self.residual(t, w, wp, res)

    out = {}
    for case in CASES:
        run(case)                            # warm-up: the compiled kernels loaded
        for way in WAYS:
            ida._root_function = root if way == "full" else no_root
            ida._ResidualHook.__call__ = trivial if way == "trivial_hook" else call
            try:
                runs = [run(case) for _ in range(repeat)]
            finally:
                ida._root_function, ida._ResidualHook.__call__ = root, call
            out[f"{case}|{way}"] = dict(cpu=float(np.median([r[0] for r in runs])),
                                        counts=list(runs[-1][1:]))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--before", type=pathlib.Path)
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        print(json.dumps(child(args.repeat)))
        return
    if args.before is None:
        ap.error("--before PATH is required")
    codes = (("before", args.before.resolve()), ("after", HERE.parent.resolve()))
    runs: dict = {}
    for _ in range(args.rounds):
        for version, code in codes:
            out = subprocess.run([sys.executable, __file__, "--child", "--repeat",
                                  str(args.repeat)], env=dict(os.environ, PYTHONPATH=str(code)),
                                 capture_output=True, text=True, check=True, timeout=1800)
            for key, r in json.loads(out.stdout.strip().splitlines()[-1]).items():
                runs.setdefault((version, key), []).append(r)
    print(f"CPU µs per accepted step, medians of {args.rounds} interleaved rounds "
          f"(each the median of {args.repeat} runs)")
    for case in CASES:
        per = {}
        for version, _ in codes:
            cpu = {w: float(np.median([r["cpu"] for r in runs[version, f"{case}|{w}"]]))
                   for w in WAYS}
            counts = runs[version, f"{case}|full"][-1]["counts"]
            n = counts[0]
            per[version] = dict(total=cpu["full"] / n, root=(cpu["full"] - cpu["no_root"]) / n,
                                hook=(cpu["no_root"] - cpu["trivial_hook"]) / n,
                                rest=cpu["trivial_hook"] / n)
            print(f"{case:>7} {version:>6}: steps (failed), residuals, Jacobians {counts}; "
                  f"CPU {cpu['full']:.3f} s; " + ", ".join(
                      f"{k} {1e6 * v:.1f}" for k, v in per[version].items()))
        print(f"{case:>7}  after/before: " + ", ".join(
            f"{k} {per['after'][k] / per['before'][k]:.2f}" for k in per["after"]))


if __name__ == "__main__":
    main()
