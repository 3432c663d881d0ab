"""How well sweeps scale on this machine.

1. Parallel ceiling: the same case run in two worker processes at once vs one after
   the other in one worker (both pools warmed up first): ceiling = t(2 in sequence) /
   t(2 at once). 2.0 would be perfect on 2 cores.
2. The §6.3 coating study (coating thickness × contact angle, immersion of MondiCF
   coated on both sides in DW, 60 nodes, t_end 1 s): in one process
   (``workers=1``) vs the local pool (``workers`` = cores); speed-up side by side with
   the ceiling.
3. Per-case overhead of the executor path: N tiny cases (plain MondiCF, 8 nodes, to
   1e-4 s) run by a plain loop of ``simulate``, by ``sweep(workers=1)`` (in process)
   and by ``sweep`` on a 1-worker ProcessPoolExecutor (pool start-up included, and
   separately); overhead per case = (sweep time − loop time) / N.

The machine may be shared: the 1-minute load average before and after is printed and
stored with the results. Writes benchmarks/results/sweep_scaling.csv.

Usage: python benchmarks/sweep_scaling.py [--nodes 60] [--t-end 1] [--angles 0 20 40 60 80]
       [--thickness 5e-6 10e-6 15e-6] [--tiny 40]
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import dataclasses
import os
import time

import numpy as np
from _results import RESULTS, write_csv  # benchmarks/_results.py (this folder is on sys.path)

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.sweep import output_times

BASE = mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW)


def one_case(nodes: int, t_end: float) -> float:
    """The ceiling's case; returns its wall time inside the worker [s]."""
    t0 = time.perf_counter()
    mp.simulate(BASE, t_end, t_eval=output_times(t_end), mesh=mp.Mesh(nodes))
    return time.perf_counter() - t0


def spin(n: int = 6_000_000) -> float:
    """A pure-Python CPU loop (no memory traffic): the machine's ceiling without mol_paper."""
    t0 = time.perf_counter()
    x = 0
    for i in range(n):
        x += i & 7
    return time.perf_counter() - t0


def tiny_case(_=None) -> float:
    t0 = time.perf_counter()
    mp.simulate(mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW), 1e-4, t_eval=[0.0, 1e-4],
                mesh=mp.Mesh(8))
    return time.perf_counter() - t0


def ceiling(nodes, t_end, repeats=2):
    rows = []
    with cf.ProcessPoolExecutor(1) as one, cf.ProcessPoolExecutor(2) as two:
        one.submit(one_case, nodes, t_end).result()                      # warm up
        list(two.map(one_case, [nodes] * 2, [t_end] * 2))
        for kind, fn, args in (("spin", spin, ()), ("case", one_case, (nodes, t_end))):
            for _ in range(repeats):
                t0 = time.perf_counter()
                seq = [one.submit(fn, *args).result() for _ in range(2)]
                t_seq = time.perf_counter() - t0
                t0 = time.perf_counter()
                par = [f.result() for f in [two.submit(fn, *args) for _ in range(2)]]
                t_par = time.perf_counter() - t0
                rows.append(dict(kind=kind, t_seq=t_seq, t_par=t_par,
                                 case_seq=float(np.mean(seq)), case_par=float(np.mean(par)),
                                 ceiling=t_seq / t_par))
    return rows


def study(nodes, t_end, thickness, angles, workers):
    grid = {"coating.thickness": thickness, "coating.contact_angle_deg": angles}
    t0 = time.perf_counter()
    r = mp.sweep(BASE, grid, t_end=t_end, mesh=mp.Mesh(nodes), workers=workers,
                 quantities=["t_penetration"], progress=False)
    wall = time.perf_counter() - t0
    case = [x.wall_time for x in r]
    return wall, r, case


def overhead(n):
    grid = {"paper.porosity": list(np.linspace(0.40, 0.45, n))}
    kw = dict(t_end=1e-4, t_eval=[0.0, 1e-4], mesh=mp.Mesh(8), quantities=["strain_final"],
              progress=False)
    tiny_case()
    t0 = time.perf_counter()
    for p in grid["paper.porosity"]:
        scene = dataclasses.replace(
            mp.Immersion(mp.Sheet(dataclasses.replace(P.MONDI_CF, porosity=p)), P.DW))
        mp.simulate(scene, 1e-4, t_eval=[0.0, 1e-4], mesh=mp.Mesh(8))
    t_loop = time.perf_counter() - t0
    base = mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW)
    t0 = time.perf_counter()
    mp.sweep(base, grid, workers=1, **kw)
    t_serial = time.perf_counter() - t0
    t0 = time.perf_counter()
    with cf.ProcessPoolExecutor(1) as ex:
        ex.submit(int, 0).result()
        t_start = time.perf_counter() - t0
        t1 = time.perf_counter()
        mp.sweep(base, grid, executor=ex, **kw)
        t_pool_warm = time.perf_counter() - t1
    t_pool = time.perf_counter() - t0
    return dict(n=n, t_loop=t_loop, t_serial=t_serial, t_pool=t_pool, t_pool_start=t_start,
                t_pool_warm=t_pool_warm)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--nodes", type=int, default=60)
    ap.add_argument("--t-end", type=float, default=1.0)
    ap.add_argument("--thickness", type=float, nargs="+", default=[5e-6, 10e-6, 15e-6])
    ap.add_argument("--angles", type=float, nargs="+", default=[0, 20, 40, 60, 80])
    ap.add_argument("--tiny", type=int, default=40, help="cases of the overhead test")
    args = ap.parse_args()
    cores = os.cpu_count() or 1
    load0 = os.getloadavg()[0]
    out = []
    print(f"{cores} cores; 1-min load average before: {load0:.2f}")

    print("\n1. parallel ceiling (same job, 2 in sequence vs 2 at once; spin = pure-Python "
          "loop, case = the study's case)")
    print(f"   {'job':>5} {'2 in seq [s]':>13} {'2 at once [s]':>14} {'each, seq [s]':>14} "
          f"{'each, par [s]':>14} {'ceiling':>8}")
    for r in ceiling(args.nodes, args.t_end):
        print(f"   {r['kind']:>5} {r['t_seq']:>13.2f} {r['t_par']:>14.2f} {r['case_seq']:>14.2f} "
              f"{r['case_par']:>14.2f} {r['ceiling']:>8.2f}")
        out.append(dict(test="ceiling", **r))
    ceil = float(np.mean([r["ceiling"] for r in out if r["kind"] == "case"]))

    n_cases = len(args.thickness) * len(args.angles)
    print(f"\n2. §6.3 coating study: {n_cases} cases, {args.nodes} nodes, t_end {args.t_end} s")
    w1, r1, c1 = study(args.nodes, args.t_end, args.thickness, args.angles, 1)
    wn, rn, cn = study(args.nodes, args.t_end, args.thickness, args.angles, cores)
    same = np.allclose(r1.column("t_penetration"), rn.column("t_penetration"), rtol=0,
                       atol=0, equal_nan=True)
    print(f"   {'run':>18} {'wall [s]':>9} {'Σ case [s]':>11} {'mean case [s]':>14}")
    print(f"   {'1 process':>18} {w1:>9.2f} {sum(c1):>11.2f} {np.mean(c1):>14.3f}")
    print(f"   {f'pool, {cores} workers':>18} {wn:>9.2f} {sum(cn):>11.2f} {np.mean(cn):>14.3f}")
    print(f"   speed-up {w1 / wn:.2f} (ceiling {ceil:.2f}); identical results: {same}")
    out.append(dict(test="study_serial", cases=n_cases, wall=w1, sum_case=sum(c1)))
    out.append(dict(test="study_pool", cases=n_cases, workers=cores, wall=wn, sum_case=sum(cn),
                    speedup=w1 / wn, ceiling=ceil))

    print(f"\n3. per-case overhead, {args.tiny} tiny cases")
    o = overhead(args.tiny)
    n = o["n"]
    print(f"   loop of simulate          {o['t_loop']:.3f} s ({o['t_loop'] / n * 1e3:.1f} ms/case)")
    print(f"   sweep, in process         {o['t_serial']:.3f} s "
          f"(+{(o['t_serial'] - o['t_loop']) / n * 1e3:.1f} ms/case)")
    print(f"   sweep, 1-worker pool      {o['t_pool']:.3f} s incl. start-up "
          f"{o['t_pool_start']:.3f} s; warm: +{(o['t_pool_warm'] - o['t_loop']) / n * 1e3:.1f}"
          " ms/case over the loop")
    out.append(dict(test="overhead", **o))
    load1 = os.getloadavg()[0]
    print(f"\n1-min load average after: {load1:.2f}")
    for row in out:
        row.update(load_before=load0, load_after=load1, cores=cores)
    print(f"wrote {write_csv(RESULTS / 'sweep_scaling.csv', out, sort=True)}")


if __name__ == "__main__":
    main()
