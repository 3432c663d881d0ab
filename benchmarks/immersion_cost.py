"""Cost of plain and coated MondiCF immersion in demi water to t_end, against mesh size.

Prints a table, the fitted exponent of wall time and steps in N, the accuracy of the
mean fiber saturation at default tolerances against a tight-tolerance reference on the
same mesh, and the analytic band Jacobian against scikit-sundae's sparse difference
Jacobian; writes benchmarks/results/immersion_cost.csv.

``--before PATH`` (a checkout of older code, e.g. ``git worktree add /tmp/before main``)
adds the cost breakdown and the before/after table, measured side by side: the plain
and coated immersion and the plain curl test (200 nodes, to 10 s) and backward Euler
(plain immersion, 100 steps to 1 s), each timed in its own process
(``_cost_worker.py``) with this code and with the code at PATH, interleaved, the
medians of ``--rounds`` rounds; per step the CPU time of IDA's internals, the residual,
the Jacobian and the Python overhead, and the steps and failed steps per decade of
time; and the first-run compile time, cold (empty numba cache) and cached; written to
benchmarks/results/immersion_cost_breakdown.csv.

Usage: python benchmarks/immersion_cost.py [--nodes 50 100 ... 3200] [--t-end 10]
       [--before PATH [--rounds 3] [--only-breakdown]]
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np
from _results import RESULTS, spin, write_csv  # benchmarks/_results.py (this folder is on sys.path)

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.quantities import mass_balance


def run(scene, t_end, n, solver=None):
    t = np.concatenate([[0.0], np.logspace(-5, np.log10(t_end), 121)])
    return mp.simulate(scene, t_end, t_eval=t, mesh=mp.Mesh(n), solver=solver)


HERE = pathlib.Path(__file__).parent
WORKER = HERE / "_cost_worker.py"
CASES = (("plain", 10.0), ("coated", 10.0), ("curl", 10.0), ("be_plain", 1.0))
PARTS = ("ida_internals", "residual", "jacobian", "python_overhead")


def worker(case, t_end, code, repeat=3, env=None):
    """One :mod:`_cost_worker` run of ``case`` with the mol_paper at ``code``."""
    env = dict(os.environ if env is None else env, PYTHONPATH=str(code))
    out = subprocess.run([sys.executable, str(WORKER), case, "--t-end", str(t_end),
                          "--repeat", str(repeat)], env=env, capture_output=True,
                         text=True, check=True, timeout=1800)
    return json.loads(out.stdout.strip().splitlines()[-1])


def compile_time(code) -> list[tuple[float, float]]:
    """(wall, CPU) time of a first run (import, a 20-node coated immersion to 0.01 s)
    with an empty numba cache, and then with that cache filled [s]."""
    import resource
    probe = ("import mol_paper as mp; from mol_paper import presets as P; "
             "mp.simulate(mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, 'both'), P.DW), "
             "0.01, mesh=mp.Mesh(20))")
    out = []
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, PYTHONPATH=str(code), NUMBA_CACHE_DIR=cache)
        for _ in range(2):
            t0 = time.perf_counter()
            r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
            # in the cache folder: ``python -c`` puts the working directory first on
            # sys.path, so from a checkout's root it would import that checkout
            subprocess.run([sys.executable, "-c", probe], env=env, check=True, timeout=900,
                           cwd=cache)
            r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
            out.append((time.perf_counter() - t0,
                        r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime))
    return out


def breakdown(before, rounds: int) -> list[dict]:
    """The before/after table and the cost breakdown, side by side (module notes)."""
    after = HERE.parent
    runs = {(c, v): [] for c, _ in CASES for v in ("before", "after")}
    for _ in range(rounds):                 # interleaved: the machine's speed drifts
        for case, t_end in CASES:
            for version, code in (("before", before), ("after", after)):
                runs[case, version].append(worker(case, t_end, code))
    rows = []
    print(f"\nbefore ({before}) / after ({after}), medians of {rounds} interleaved rounds "
          "(each the median of 3 runs); CPU µs per step:")
    print(f"{'case':>9} {'version':>7} {'wall [s]':>9} {'CPU [s]':>8} {'steps':>6} "
          f"{'failed':>6} " + " ".join(f"{p:>15}" for p in PARTS) + f" {'total':>8}")
    for case, _ in CASES:
        med = {}
        for version in ("before", "after"):
            rs = runs[case, version]
            m = dict(rs[-1], wall=float(np.median([r["wall"] for r in rs])),
                     cpu=float(np.median([r["cpu"] for r in rs])))
            m["per_step_us"] = {k: float(np.median([r["per_step_us"][k] for r in rs]))
                                for k in rs[-1]["per_step_us"]}
            med[version] = m
            ps = m["per_step_us"]
            print(f"{case:>9} {version:>7} {m['wall']:9.3f} {m['cpu']:8.3f} {m['steps']:6d} "
                  f"{m['failed']:6d} " + " ".join(f"{ps.get(p, float('nan')):15.1f}"
                                                  for p in PARTS) + f" {ps['total']:8.1f}")
            rows.append(dict(case=case, version=version, wall_s=m["wall"], cpu_s=m["cpu"],
                             steps=m["steps"], failed=m["failed"],
                             residuals=m["residuals"], jacobians=m["jacobians"],
                             **{f"{k}_us_per_step": v for k, v in ps.items()},
                             steps_failed_per_decade="; ".join(
                                 f"{d['decade']}: {d['steps']} ({d['failed']})"
                                 for d in m.get("per_decade", []))))
        b, a = med["before"], med["after"]
        ratio = {k: a[k] / b[k] for k in ("wall", "cpu")}
        step = a["per_step_us"]["total"] / b["per_step_us"]["total"]
        print(f"{case:>9}   after/before: wall {ratio['wall']:.2f}, CPU {ratio['cpu']:.2f}, "
              f"CPU per step {step:.2f}" + "".join(
                  f", {p} {a['per_step_us'][p] / b['per_step_us'][p]:.2f}" for p in PARTS
                  if p in b["per_step_us"]))
        rows.append(dict(case=case, version="after/before", wall_s=ratio["wall"],
                         cpu_s=ratio["cpu"], total_us_per_step=step))
        if "per_decade" in a:
            print(f"{'':>9}   steps (failed) per decade, after: " + ", ".join(
                f"{d['decade']}: {d['steps']} ({d['failed']})" for d in a["per_decade"]))
    for version, code in (("before", before), ("after", after)):
        (cold, cold_cpu), (cached, cached_cpu) = compile_time(code)
        print(f"first run ({version}): {cold:.1f} s wall ({cold_cpu:.1f} s CPU) with an "
              f"empty numba cache, {cached:.1f} s ({cached_cpu:.1f} s CPU) cached")
        rows.append(dict(case="first_run", version=version, compile_cold_s=cold,
                         compile_cold_cpu_s=cold_cpu, compile_cached_s=cached,
                         compile_cached_cpu_s=cached_cpu))
    write_csv(RESULTS / "immersion_cost_breakdown.csv", rows)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--nodes", type=int, nargs="+",
                    default=[50, 100, 200, 400, 800, 1600, 3200])
    ap.add_argument("--t-end", type=float, default=10.0)
    ap.add_argument("--accuracy-nodes", type=int, default=200)
    ap.add_argument("--before", type=pathlib.Path, default=None,
                    help="a checkout of the code to compare with (its folder with mol_paper/)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--only-breakdown", action="store_true",
                    help="with --before: the before/after table only")
    args = ap.parse_args()
    if args.before is not None:
        breakdown(args.before.resolve(), args.rounds)
        if args.only_breakdown:
            return
    rows = []
    scenes = {c: mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, c), P.DW) for c in ("none", "both")}
    for coated, scene in scenes.items():
        for n in args.nodes:
            cpu = time.process_time()
            sol = run(scene, args.t_end, n)
            cpu = time.process_time() - cpu   # the machine is shared: CPU time is steadier
            st = sol.stats
            rows.append(dict(coating=coated, nodes=n, wall_s=round(st["wall_time"], 3),
                             cpu_s=round(cpu, 3),
                             steps=st["steps"], failed=st["failed_steps"],
                             residuals=st["residual_evaluations"],
                             jacobians=st["jacobian_evaluations"],
                             us_per_residual=round(1e6 * st["wall_time"]
                                                   / st["residual_evaluations"], 1),
                             mass_balance=float(mass_balance(sol))))
            print(rows[-1], flush=True)
        sel = [r for r in rows if r["coating"] == coated and r["nodes"] >= 100]
        if len(sel) >= 2:
            ln = np.log([r["nodes"] for r in sel])
            for key in ("wall_s", "cpu_s", "steps"):
                slope = np.polyfit(ln, np.log([r[key] for r in sel]), 1)[0]
                print(f"coating={coated}: {key} ∝ N^{slope:.2f} (N ≥ 100)")
    print("\naccuracy of the mean fiber saturation at default tolerances "
          f"({args.accuracy_nodes} nodes) against IDA(rtol=1e-8, atol=1e-11):")
    for coated, scene in scenes.items():
        ref = run(scene, args.t_end, args.accuracy_nodes, mp.IDA(rtol=1e-8, atol=1e-11))
        sol = run(scene, args.t_end, args.accuracy_nodes)
        err = np.abs(sol.mean_fiber_saturation() - ref.mean_fiber_saturation()).max()
        # the target's wall time: the median of 7 runs (the machine drifts ±30 %), with
        # the machine's speed just before and after (a fixed pure-Python loop)
        spin0 = spin()
        walls = [sol.stats["wall_time"]] + [run(scene, args.t_end, args.accuracy_nodes)
                                            .stats["wall_time"] for _ in range(6)]
        spin1 = spin()
        print(f"  coating={coated}: max |error| {err:.2e}; default: wall median "
              f"{np.median(walls):.2f} s (range {min(walls):.2f}–{max(walls):.2f} s, 7 runs; "
              f"speed reference loop {spin0:.2f} s before, {spin1:.2f} s after), "
              f"reference {ref.stats['wall_time']:.1f} s")
        rows.append(dict(coating=coated, nodes=args.accuracy_nodes, test="target",
                         wall_median=float(np.median(walls)), wall_min=min(walls),
                         wall_max=max(walls), error_mean_fiber_saturation=float(err),
                         spin_before=spin0, spin_after=spin1))
    print("\nJacobian (plain, 100 nodes): analytic band vs sparse difference quotients")
    for label, solver in (("analytic band", mp.IDA()),
                          ("sparse difference", mp.IDA(linear_solver="sparse"))):
        try:
            st = run(scenes["none"], args.t_end, 100, solver).stats
            print(f"  {label:18s} wall {st['wall_time']:.2f} s, steps {st['steps']}, "
                  f"residuals {st['residual_evaluations']}")
        except mp.SolverError as err:
            print(f"  {label:18s} failed: {err}")
    write_csv(RESULTS / "immersion_cost.csv", rows)


if __name__ == "__main__":
    main()
