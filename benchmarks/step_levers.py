"""Where IDA's steps go, by experiment: one mechanism changed at a time, side by side.

For the plain and coated MondiCF immersion in demi water and the plain curl test (ML4,
8.7 ml/m²), 200 nodes (``--nodes``), to 10 s, each lever of :data:`LEVERS` against the
defaults: accepted steps, failed steps (error test + nonlinear convergence, IDA's own
counters through ctypes, ``benchmarks/_idastats.py``), residual calls, CPU time, the
largest |error| of the mean fiber saturation over 1201 outputs against the tight
reference IDA(rtol=1e-8, atol=1e-11) of the default model (as ``step_census.py
--accuracy`` measures it), the bounds (least S_p, largest S_p and S_f over the outputs),
the mass balance and the restarts after a refused step. The levers run interleaved per
round (``--repeats``), so CPU ratios see the same machine load; the table prints the
medians. Written to ``benchmarks/results/step_levers.csv``.

A lever is IDA settings (``mp.IDA`` fields), ``IDASet*`` options applied through ctypes
(experiments only: scikit-sundae does not expose them), per-kind absolute tolerances of
IDA's unknowns (``step_census._kinds_atol``), the transport options (the saturation
rounding), or the output times (``t_eval``).

``--mesh 100 200 ...``: instead, the mesh series of ``--levers`` (steps, failed steps,
residual calls, CPU, the fitted exponents in N) with, per accepted step, the kind of
unknown that set IDA's error estimate, counted per decade of time
(``benchmarks/results/step_levers_mesh.csv``).

``--rounding``: instead, the saturation rounding's width (kink_smoothing 0.01 … 0.1)
against the quantities of interest, per law and sheet
(``benchmarks/results/step_levers_rounding.csv``).

Usage: python benchmarks/step_levers.py [--levers NAME ...] [--nodes 200] [--repeats 1]
       [--mesh 100 200 ... [--scenes "plain immersion" ...]] [--rounding]
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import dataclasses
import time

import numpy as np
import step_census as sc  # benchmarks/step_census.py (this folder is on sys.path)
from _results import RESULTS, write_csv

import mol_paper as mp
from mol_paper.analysis.quantities import mass_balance
from mol_paper.transport import stack

OFF = 1e3   # an absolute tolerance so large that the unknown leaves IDA's error test

#: name → (step_census configuration tuple (mp.IDA kwargs, IDASet* options, per-kind
#: atol), TransportOptions keyword arguments, output times: "dense" (1201) or "ends"
#: (t = 0 and 10 s only; its error is read at 10 s alone))
LEVERS = {
    "defaults": (({}, {}, {}), {}, "dense"),
    "outputs: t = 0 and 10 s only": (({}, {}, {}), {}, "ends"),
    "pore deficits out of the error test": (({}, {}, {"pore deficit": OFF}), {}, "dense"),
    "pore deficit atol × 3": (({}, {}, {"pore deficit": 3e-6}), {}, "dense"),
    "fibers' distances to full out of the error test": (
        ({}, {}, {"fiber to full": OFF}), {}, "dense"),
    "fibers' distances to full atol × 10": (({}, {}, {"fiber to full": 1e-5}), {},
                                            "dense"),
    "every algebraic unknown out of the error test (IDASetSuppressAlg)": (
        ({}, {"SuppressAlg": (1,)}, {}), {}, "dense"),
    "θ atol × 10": (({}, {}, {"theta": 1e-5}), {}, "dense"),
    "θ atol × 3": (({}, {}, {"theta": 3e-6}), {}, "dense"),
    "θ and fiber atol × 3": (({}, {}, {"theta": 3e-6, "fiber": 3e-6}), {}, "dense"),
    "atol 2e-6": (({"atol": 2e-6}, {}, {}), {}, "dense"),
    "atol 3e-6, pore deficits at 1e-6": (({"atol": 3e-6}, {}, {"pore deficit": 1e-6}), {},
                                          "dense"),
    "rtol 2e-4": (({"rtol": 2e-4}, {}, {}), {}, "dense"),
    "atol 3e-6": (({"atol": 3e-6}, {}, {}), {}, "dense"),
    "atol 3e-7": (({"atol": 3e-7}, {}, {}), {}, "dense"),
    "rtol 2e-4, atol 3e-7": (({"rtol": 2e-4, "atol": 3e-7}, {}, {}), {}, "dense"),
    "first step 1e-9 s": (({}, {"InitStep": (1e-9,)}, {}), {}, "dense"),
    "max step 0.01 s": (({}, {"MaxStep": (0.01,)}, {}), {}, "dense"),
    "max order 2": (({"max_order": 2}, {}, {}), {}, "dense"),
    "3 Newton iterations": (({}, {"MaxNonlinIters": (3,)}, {}), {}, "dense"),
    "5 Newton iterations": (({}, {"MaxNonlinIters": (5,)}, {}), {}, "dense"),
    "kink_smoothing 0.05": (({}, {}, {}), {"kink_smoothing": 0.05}, "dense"),
    "kink_smoothing 0.1": (({}, {}, {}), {"kink_smoothing": 0.1}, "dense"),
    "paper's rounding 0.05, the coating's 0.03": (({}, {}, {}),
                                                   {"paper_kink_smoothing": 0.05}, "dense"),
}

@contextlib.contextmanager
def paper_rounding(width):
    """Within the block the paper's saturation rounding has ``width`` (kink_smoothing)
    and every other layer the run's own (an experiment: the model has one width for all
    layers; ``LayerStack.of`` patched, the same construction per layer)."""
    if width is None:
        yield
        return
    original = stack.LayerStack.of

    def of(cls, scene, saturated_storage=stack.DEFAULT_STORAGE,
           smoothing=stack.DEFAULT_SMOOTHING):
        built = original.__func__(cls, scene, saturated_storage, smoothing)
        layers = tuple(
            dataclasses.replace(layer, retention=stack.RegularisedLaw(
                stack.medium_law(layer.medium, scene.liquid), saturated_storage, width))
            if layer.role == "paper" else layer for layer in built.layers)
        return dataclasses.replace(built, layers=layers)
    stack.LayerStack.of = classmethod(of)
    try:
        yield
    finally:
        stack.LayerStack.of = original


DENSE = np.concatenate([[0.0], np.logspace(-5, 1, 1201)])
ENDS = np.array([0.0, sc.T_END])


def _run(scene, n, lever):
    config, transport, outputs = LEVERS[lever]
    sc.CONFIGS["lever: " + lever] = config
    transport = dict(transport)
    paper = transport.pop("paper_kink_smoothing", None)
    options = mp.TransportOptions(**transport) if transport else None
    with paper_rounding(paper):
        return sc.run_one(scene, n, "lever: " + lever,
                          t_out=DENSE if outputs == "dense" else ENDS, options=options)


def _row(name, n, lever, sol, counts, cpu, ref_sf):
    sf = sol.mean_fiber_saturation()
    err = (np.abs(sf - ref_sf).max() if len(sf) == len(ref_sf)
           else abs(sf[-1] - ref_sf[-1]))
    sp = np.asarray(sol.pore_saturation)
    # IDA's counters restart with a restart after a refused step; the step watch's
    # counts span the run (error-test / convergence split: IDA's, of its last start)
    steps = int(sol.stats["steps"])
    return dict(scene=name, nodes=n, lever=lever, steps=steps,
                failed=int(sol.stats["step_attempts"]) - steps,
                error_test_fails=counts["NumErrTestFails"],
                conv_fails=counts["NumStepSolveFails"],
                residuals=int(sol.stats["residual_evaluations"]),
                jacobians=int(sol.stats["jacobian_evaluations"]), cpu_s=round(cpu, 4),
                max_err_mean_Sf=float(err), min_Sp=float(sp.min()), max_Sp=float(sp.max()),
                max_Sf=float(np.nanmax(np.asarray(sol.fiber_saturation))),
                mass_balance=float(mass_balance(sol)),
                restarts=int(sol.stats.get("restarts", 0)))


def mesh_series(nodes, levers, scenes) -> None:
    """Steps, failed steps, residual calls and CPU per mesh for ``levers`` (interleaved per
    mesh), and per accepted step the kind of unknown that set IDA's error estimate (the
    largest weighted corrector − predictor difference, ``step_census.Tracer``), counted
    per decade of time: ``benchmarks/results/step_levers_mesh.csv``."""
    rows = []
    sc.run_one(sc.SCENES["plain immersion"], 20, "after")
    for n in nodes:
        for lever in levers:
            config, transport, _ = LEVERS[lever]
            sc.CONFIGS["lever: " + lever] = config
            options = mp.TransportOptions(**transport) if transport else None
            for name in scenes:
                sol, counts, _, cpu, made = sc.run_one(
                    sc.SCENES[name], n, "lever: " + lever, tracer=True, options=options)
                kinds, carriers, h_t = (collections.Counter(), collections.defaultdict(list),
                                        collections.defaultdict(list))
                for _, tr in made:
                    for a in tr.attempts:
                        if a["outcome"] != "accepted":
                            continue
                        decade = max(int(np.floor(np.log10(max(a["t"], 1e-9)))), -7)
                        what = tr.describe(a["culprit"]) if "culprit" in a else None
                        kind = sc._kind(what) if what else "?"
                        kind = kind if kind.startswith("fiber to") else kind.split(" ")[0]
                        kinds[(decade, kind)] += 1
                        h_t[decade].append(a["h"] / a["t"])
                        if "carriers" in a:
                            carriers[decade].append(a["carriers"])
                steps = int(sol.stats["steps"])
                row = dict(scene=name, nodes=n, lever=lever, steps=steps,
                           failed=int(sol.stats["step_attempts"]) - steps,
                           residuals=counts["NumResEvals"], cpu_s=round(cpu, 3),
                           **{f"{k} 1e{d}": v for (d, k), v in sorted(kinds.items())},
                           **{f"median h/t 1e{d}": float(np.median(v))
                              for d, v in sorted(h_t.items())},
                           **{f"median carriers 1e{d}": float(np.median(v))
                              for d, v in sorted(carriers.items())})
                rows.append(row)
                print(row, flush=True)
    write_csv(RESULTS / "step_levers_mesh.csv", rows, first=("scene", "nodes", "lever"))
    for lever in levers:
        for name in scenes:
            sel = sorted((r for r in rows if r["lever"] == lever and r["scene"] == name),
                         key=lambda r: r["nodes"])
            if len(sel) > 1:
                ln = np.log([r["nodes"] for r in sel])
                fit = {k: np.polyfit(ln, np.log([r[k] for r in sel]), 1)[0]
                       for k in ("steps", "residuals", "cpu_s")}
                print(f"{lever:40s} {name:17s} " + ", ".join(
                    f"{k} ∝ N^{v:.2f}" for k, v in fit.items()))


ROUNDING_WIDTHS = (0.01, 0.03, 0.05, 0.1)


def rounding(nodes: int = 200, t_end: float = 5.0) -> None:
    """The saturation rounding's width against its effect on the quantities of interest:
    per law (each fitted to MondiCF and the coating, ``with_fitted_law``) and sheet
    (plain, coated on both faces), IDA(rtol=1e-7, atol=1e-9), 1501 outputs, to 5 s, at
    each of :data:`ROUNDING_WIDTHS`; the relative change against the narrowest width
    (the proxy of the regularisation-free limit: the changes grow ∝ w^2–2.5):
    ``benchmarks/results/step_levers_rounding.csv``."""
    from mol_paper import presets as P
    from mol_paper.analysis import quantities as q
    from mol_paper.analysis.fitting import with_fitted_law
    from mol_paper.laws.brooks_corey import BrooksCorey
    from mol_paper.laws.van_genuchten import VanGenuchten
    laws = {"linear": (None, None), "Brooks–Corey": (BrooksCorey, None),
            "Brooks–Corey–Burdine": (BrooksCorey, "burdine"),
            "van Genuchten": (VanGenuchten, None)}
    t_out = np.concatenate([[0.0], np.logspace(-5, np.log10(t_end), 1501)])
    rows = []
    for law, (cls, perm) in laws.items():
        paper = with_fitted_law(P.MONDI_CF, cls, permeability=perm)
        coat = with_fitted_law(P.COATING, cls, permeability=perm)
        for sheet_name, sheet in (("plain", mp.Sheet(paper)),
                                  ("coated", mp.Sheet(paper, coat, "both"))):
            values = {}
            # the widths; on coated paper also the paper's 0.05 with the coating's 0.03
            widths = [*ROUNDING_WIDTHS] + (["paper 0.05"] if sheet_name == "coated" else [])
            for w in widths:
                with paper_rounding(0.05 if w == "paper 0.05" else None):
                    sol = mp.simulate(
                        mp.Immersion(sheet, P.DW), t_end, t_eval=t_out, mesh=mp.Mesh(nodes),
                        solver=mp.IDA(rtol=1e-7, atol=1e-9),
                        options=mp.TransportOptions(
                            kink_smoothing=0.03 if w == "paper 0.05" else w))
                sp = sol.mean_pore_saturation()
                v = {"t_fiber_50": q.t_fiber_50(sol), "t_fiber_95": q.t_fiber_95(sol)}
                if sheet_name == "plain":
                    v.update(tp50=sol.time_to(sp, 0.5), tp90=sol.time_to(sp, 0.9),
                             **{f"S_p({tt:g} s)": float(np.interp(tt, sol.t, sp))
                                for tt in (0.01, 0.03)})
                else:
                    v.update(t_penetration=q.penetration_time(sol),
                             **{f"S_p({tt:g} s)": float(np.interp(tt, sol.t, sp))
                                for tt in (1.0, 5.0)})
                values[w] = v
            ref = values[ROUNDING_WIDTHS[0]]
            for w in widths[1:]:
                rel = {k: values[w][k] / ref[k] - 1 for k in ref}
                worst = max(rel, key=lambda k: abs(rel[k]))
                rows.append(dict(law=law, sheet=sheet_name, kink_smoothing=w,
                                 reference=ROUNDING_WIDTHS[0], worst=worst, worst_rel=rel[worst],
                                 **{f"rel {k}": v for k, v in rel.items()}))
                print(f"{law:22s} {sheet_name:6s} w = {w!s:10s} worst {worst} "
                      f"{100 * rel[worst]:+.3f} %  " + ", ".join(
                          f"{k} {100 * v:+.3f} %" for k, v in rel.items()), flush=True)
    write_csv(RESULTS / "step_levers_rounding.csv", rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--levers", nargs="+", default=list(LEVERS))
    ap.add_argument("--nodes", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--mesh", type=int, nargs="*", default=[],
                    help="instead: the mesh series of --levers on these node counts")
    ap.add_argument("--scenes", nargs="+", default=list(sc.SCENES))
    ap.add_argument("--rounding", action="store_true",
                    help="instead: the rounding's width against the quantities of interest")
    args = ap.parse_args()
    if args.rounding:
        rounding()
        return
    levers = list(dict.fromkeys(["defaults", *args.levers]))
    if args.mesh:
        mesh_series(args.mesh, levers, args.scenes)
        return
    sc.run_one(sc.SCENES["plain immersion"], 20, "after")   # compile / load the kernels
    refs = {}
    for name, scene in sc.SCENES.items():
        t0 = time.process_time()
        sol = sc.run_one(scene, args.nodes, "tight", t_out=DENSE)[0]
        refs[name] = sol.mean_fiber_saturation()
        print(f"reference {name}: {sol.stats['steps']} steps, "
              f"{time.process_time() - t0:.1f} s CPU", flush=True)
    rows = []
    for rnd in range(args.repeats):
        for lever in levers:
            for name, scene in sc.SCENES.items():
                try:
                    sol, counts, _, cpu, _ = _run(scene, args.nodes, lever)
                except mp.SolverError as err:
                    rows.append(dict(scene=name, nodes=args.nodes, lever=lever, round=rnd,
                                     refused=str(err)[:200]))
                    print(f"{name:17s} {lever}: REFUSED {err}", flush=True)
                    continue
                rows.append(dict(_row(name, args.nodes, lever, sol, counts, cpu,
                                      refs[name]), round=rnd))
                r = rows[-1]
                print(f"{name:17s} {lever[:48]:48s} steps {r['steps']:5d} ({r['failed']:3d}) "
                      f"res {r['residuals']:5d} cpu {cpu:6.2f} max|ΔS_f| "
                      f"{r['max_err_mean_Sf']:.1e} S_p [{r['min_Sp']:.1e}, "
                      f"{r['max_Sp']:.4f}] S_f ≤ {r['max_Sf']:.5f} mb "
                      f"{r['mass_balance']:.0e}", flush=True)
    write_csv(RESULTS / "step_levers.csv", rows, first=("scene", "nodes", "lever", "round"))
    summary(rows)


def summary(rows) -> None:
    """Per lever and scene: medians over the rounds, CPU and steps relative to the
    defaults of the same rounds."""
    by = collections.defaultdict(list)
    for r in rows:
        if "steps" in r:
            by[(r["lever"], r["scene"])].append(r)
    print()
    for (lever, name), sel in by.items():
        base = by[("defaults", name)]
        med = {k: float(np.median([r[k] for r in sel])) for k in ("steps", "failed",
                                                                   "cpu_s", "residuals")}
        b = {k: float(np.median([r[k] for r in base])) for k in ("steps", "cpu_s")}
        err = max(r["max_err_mean_Sf"] for r in sel)
        print(f"{lever[:48]:48s} {name:17s} steps {med['steps']:6.0f} × "
              f"{med['steps'] / b['steps']:.3f}  failed {med['failed']:4.0f}  CPU × "
              f"{med['cpu_s'] / b['cpu_s']:.3f}  max|ΔS_f| {err:.1e}")


if __name__ == "__main__":
    main()
