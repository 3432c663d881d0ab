"""How well sweeps scale on this machine.

1. Parallel ceiling: the same case run in two worker processes at once vs one after
   the other in one worker (both pools warmed up first): ceiling = t(in sequence) /
   t(two at once). 2.0 would be perfect on 2 cores. Measured as a burst (the case
   twice, ~1 s) and sustained (the case as many times as the study has cases, as long
   as the study): this machine runs a 2-core burst at nearly full speed (ceiling
   1.8–2.4) but slows both cores under sustained 2-core load (1.5–1.7), so the study is
   compared with the sustained ceiling.
2. The §6.3 coating study (coating thickness × contact angle, 5 × 8 = 40 cases,
   immersion of MondiCF coated on both sides in DW, 100 nodes, t_end 1 s): in one
   process (``workers=1``) vs the local pool (``workers`` = cores); speed-up side by
   side with the ceiling. (40 cases rather than 15: with 15 on 2 workers the last case
   runs alone, which caps the speed-up at 15/16 of the ceiling by itself.)

The machine's speed drifts by ±30 % within seconds (other tenants), so the ceiling and
the study are each measured ``--repeats`` times, interleaved (ceiling, one process,
pool, ceiling, ...), and the ratio is taken of the medians.
3. Per-case overhead of the executor path: N tiny cases (plain MondiCF, 8 nodes, to
   1e-4 s) run by a plain loop of ``simulate``, by ``sweep(workers=1)`` (in process)
   and by ``sweep`` on a 1-worker ProcessPoolExecutor (pool start-up included, and
   separately); overhead per case = (sweep time − loop time) / N.

The machine may be shared: the 1-minute load average before and after is printed and
stored with the results. Writes benchmarks/results/sweep_scaling.csv.

Usage: python benchmarks/sweep_scaling.py [--nodes 100] [--t-end 1] [--angles 0 10 ... 70]
       [--thickness 5e-6 7.5e-6 10e-6 12.5e-6 15e-6] [--repeats 3] [--tiny 40]
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import dataclasses
import os
import time

import numpy as np
from _results import RESULTS, spin, write_csv  # benchmarks/_results.py (this folder is on sys.path)

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.studies.sweep import output_times

BASE = mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW)


def one_case(nodes: int, t_end: float) -> float:
    """The ceiling's case; returns its wall time inside the worker [s]."""
    t0 = time.perf_counter()
    mp.simulate(BASE, t_end, t_eval=output_times(t_end), mesh=mp.Mesh(nodes))
    return time.perf_counter() - t0


def ceiling(one, two, nodes, t_end, sustained):
    """One measurement of the ceiling on warm 1- and 2-worker pools: a pure-Python spin
    and the study's case each twice (a burst), and the study's case ``sustained`` times
    (as long as the study itself)."""
    rows = []
    for kind, fn, args, n in (("spin", spin, (), 2), ("case", one_case, (nodes, t_end), 2),
                              (f"case ×{sustained}", one_case, (nodes, t_end), sustained)):
        t0 = time.perf_counter()
        seq = [one.submit(fn, *args).result() for _ in range(n)]
        t_seq = time.perf_counter() - t0
        t0 = time.perf_counter()
        par = [f.result() for f in [two.submit(fn, *args) for _ in range(n)]]
        t_par = time.perf_counter() - t0
        rows.append(dict(kind=kind, repeats=n, t_seq=t_seq, t_par=t_par,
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
    base = mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW)
    mp.simulate(base, kw["t_end"], t_eval=kw["t_eval"], mesh=kw["mesh"])   # warm-up
    t0 = time.perf_counter()
    for p in grid["paper.porosity"]:
        scene = mp.Immersion(mp.Sheet(dataclasses.replace(P.MONDI_CF, porosity=p)), P.DW)
        mp.simulate(scene, kw["t_end"], t_eval=kw["t_eval"], mesh=kw["mesh"])
    t_loop = time.perf_counter() - t0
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
    ap.add_argument("--nodes", type=int, default=100)
    ap.add_argument("--t-end", type=float, default=1.0)
    ap.add_argument("--thickness", type=float, nargs="+",
                    default=[5e-6, 7.5e-6, 10e-6, 12.5e-6, 15e-6])
    ap.add_argument("--angles", type=float, nargs="+", default=[0, 10, 20, 30, 40, 50, 60, 70])
    ap.add_argument("--repeats", type=int, default=3, help="interleaved rounds")
    ap.add_argument("--tiny", type=int, default=40, help="cases of the overhead test")
    args = ap.parse_args()
    cores = os.cpu_count() or 1
    load0 = os.getloadavg()[0]
    out = []
    print(f"{cores} cores; 1-min load average before: {load0:.2f}")

    n_cases = len(args.thickness) * len(args.angles)
    print(f"\n1.–2. parallel ceiling (same job in sequence vs 2 at once; spin = pure-Python "
          f"loop, case = the study's case, as a burst and sustained) and the §6.3 coating "
          f"study ({n_cases} cases, {args.nodes} nodes, t_end {args.t_end} s), "
          f"interleaved, {args.repeats} rounds")
    print(f"   {'round':>5} {'job':>14} {'in seq [s]':>13} {'2 at once [s]':>14} "
          f"{'ceiling':>8}")
    ceilings, speedups, same = [], [], True
    with cf.ProcessPoolExecutor(1) as one, cf.ProcessPoolExecutor(2) as two:
        one.submit(one_case, args.nodes, args.t_end).result()                # warm up
        list(two.map(one_case, [args.nodes] * 2, [args.t_end] * 2))
        for k in range(args.repeats):
            for r in ceiling(one, two, args.nodes, args.t_end, n_cases):
                print(f"   {k:>5} {r['kind']:>14} {r['t_seq']:>13.2f} {r['t_par']:>14.2f} "
                      f"{r['ceiling']:>8.2f}")
                out.append(dict(test="ceiling", round=k, **r))
                if r["repeats"] == n_cases:
                    ceilings.append(r["ceiling"])
            w1, r1, c1 = study(args.nodes, args.t_end, args.thickness, args.angles, 1)
            wn, rn, cn = study(args.nodes, args.t_end, args.thickness, args.angles, cores)
            same &= bool(np.array_equal(r1.column("t_penetration"),
                                        rn.column("t_penetration"), equal_nan=True))
            speedups.append(w1 / wn)
            print(f"   {k:>5} {'study':>14} {w1:>13.2f} {wn:>14.2f} {w1 / wn:>8.2f}   "
                  f"(1 process vs pool of {cores}; mean case {np.mean(c1):.3f} s vs "
                  f"{np.mean(cn):.3f} s)")
            out.append(dict(test="study", round=k, cases=n_cases, workers=cores, wall_serial=w1,
                            wall_pool=wn, sum_case_serial=sum(c1), sum_case_pool=sum(cn),
                            speedup=w1 / wn))
    ceil, speed = float(np.median(ceilings)), float(np.median(speedups))
    print(f"   median sustained ceiling {ceil:.2f} (range {min(ceilings):.2f}–"
          f"{max(ceilings):.2f}); median speed-up {speed:.2f} "
          f"(range {min(speedups):.2f}–{max(speedups):.2f}): "
          f"{100 * speed / ceil:.0f} % of the ceiling; identical results: {same}")
    out.append(dict(test="summary", cases=n_cases, workers=cores, ceiling=ceil, speedup=speed,
                    fraction_of_ceiling=speed / ceil))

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
