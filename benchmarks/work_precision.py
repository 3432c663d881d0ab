"""Work–precision of IDA against the backward-Euler baseline, and spatial convergence.

Part 1 (default): for three scenes — plain immersion (MondiCF, demi water), coated
immersion (coating on both faces) and the curl test (plain MondiCF, ML4) — the error of
the quantities of interest against a tight-tolerance IDA reference on the same mesh,
versus wall time and residual evaluations, for

* IDA with rtol = 1e-2 … 1e-9 (half decades down to 1e-5) and atol = rtol/100 (every
  unknown is O(1));
* uniform backward Euler, dt = 1 … 1e-6 s (half decades down to 1e-4; runs whose
  predicted wall time exceeds the per-run budget are skipped and recorded as such; the
  prediction is the measured cost per step of the previous, larger dt times the number
  of steps);
* geometric backward Euler, dt0 = 1e-6 s, growth 1.05 / 1.02 / 1.01 (dt_max 1e-2 s) and
  two finer grids (growth 1.005, dt_max 3e-3 s; growth 1.002, dt_max 1e-3 s).

Quantities: mean fiber saturation over time (max |error| on the common output grid),
mean strain at 1 s (relative error), for the curl test also the maximum |curvature|
and its time (relative errors; the time is refined by a parabola in log t through the
three outputs around the maximum) and the dose-absorption time (relative error).
The reference is IDA(rtol=1e-10, atol=1e-12) (falling back to looser tolerances if
that fails); it is checked against IDA(rtol=1e-9, atol=1e-11). All runs of a scene are
made side by side in one process, so the wall-time ratios are less noisy than the
absolute wall times on this shared machine; a run shorter than 2 s is repeated 5 times
and its median wall time used (all methods alike).

Part 2 (--spatial): plain immersion, IDA(rtol=1e-7, atol=1e-9), nodes 25 … 1600
(3200 with --max-nodes 3200): error of the times to 50 % / 95 % mean fiber saturation
and of the mean fiber saturation at 1 s against the finest mesh, with fitted orders;
and wall time versus nodes at the default tolerance with the fitted exponent.

Outputs (benchmarks/results/): work_precision.csv/.json/.png, the speed-ups at equal
error work_precision_speedups.csv (docs/validation.md's table is generated from it by
make_tables.py) and, with --spatial,
spatial_convergence.csv/.json/.png (a "_quick" suffix in --quick mode).

Usage:
    python benchmarks/work_precision.py                 # part 1, full
    python benchmarks/work_precision.py --spatial       # part 2 only
    python benchmarks/work_precision.py --all           # both
    python benchmarks/work_precision.py --quick --all   # smoke test (minutes)
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import platform
import time

import numpy as np
from _results import RESULTS, write_csv  # benchmarks/_results.py (this folder is on sys.path)

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.quantities import mass_balance, t_dose_absorbed
from mol_paper.integrate import default_output_times

# --------------------------------------------------------------------------- scenes, QoIs

def scenes() -> dict:
    return {
        "plain immersion": mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW),
        "coated immersion": mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW),
        "curl test": mp.CurlTest(mp.Sheet(P.MONDI_CF), P.ML4),
    }


def output_grid(t_end: float, per_decade: int = 40) -> np.ndarray:
    """0, a log grid from 1e-5 s to t_end, and 1 s exactly (for the strain at 1 s)."""
    t = default_output_times(t_end, per_decade)
    return np.union1d(t, [1.0]) if t_end >= 1.0 else t


def peak(t, y):
    """(value, time) of max |y|, refined by a parabola in log t through the three
    outputs around the discrete maximum."""
    a = np.abs(y)
    k = int(np.argmax(a))
    if 0 < k < len(t) - 1 and t[k - 1] > 0:
        x = np.log(t[k - 1:k + 2])
        c = np.polyfit(x, a[k - 1:k + 2], 2)
        if c[0] < 0:
            xm = -c[1] / (2 * c[0])
            if x[0] <= xm <= x[2]:
                return float(np.polyval(c, xm)) * np.sign(y[k]), float(np.exp(xm))
    return float(y[k]), float(t[k])


def quantities(sol, scene) -> dict:
    q = {"fiber": sol.mean_fiber_saturation(), "t": sol.t}
    strain = sol.strain
    q["strain_1s"] = float(np.interp(1.0, sol.t, strain)) if sol.t[-1] >= 1.0 else math.nan
    if isinstance(scene, mp.CurlTest):
        q["kappa_max"], q["t_kappa_max"] = peak(sol.t, sol.curvature)
        q["t_dose"] = float(t_dose_absorbed(sol))
    return q


def rel(a, b):
    return abs(a - b) / abs(b) if b != 0 and math.isfinite(b) else math.nan


def errors(q, ref) -> dict:
    e = {"err_fiber": float(np.max(np.abs(q["fiber"] - ref["fiber"]))),
         "rel_err_strain_1s": rel(q["strain_1s"], ref["strain_1s"])}
    for key in ("kappa_max", "t_kappa_max", "t_dose"):
        if key in ref:
            e[f"rel_err_{key}"] = rel(q[key], ref[key])
    return e


def values(q) -> dict:
    return {f"{k}": q[k] for k in ("strain_1s", "kappa_max", "t_kappa_max", "t_dose") if k in q}


# --------------------------------------------------------------------------- one run

def label(solver) -> str:
    if isinstance(solver, mp.IDA):
        return f"rtol={solver.rtol:.0e} atol={solver.atol:.0e}"
    if solver.growth == 1.0:
        return f"dt={solver.dt:.0e}"
    return f"dt0={solver.dt:.0e} growth={solver.growth:g} dt_max={solver.dt_max:.0e}"


def solve(scene, solver, mesh, t_end, t_eval):
    """(row, quantities or None). Failures (SolverError) are rows with status 'failed'."""
    row = dict(method=method_name(solver), settings=label(solver))
    t0 = time.perf_counter()
    try:
        sol = mp.simulate(scene, t_end, t_eval=t_eval, solver=solver, mesh=mesh)
    except mp.SolverError as err:
        st = err.solution.stats if err.solution is not None else {}
        row.update(status="failed", message=str(err), t_reached=err.t)
        row.update(_stats(st, time.perf_counter() - t0))
        return row, None
    if len(sol.t) != len(t_eval):
        raise RuntimeError(f"{label(solver)}: {len(sol.t)} outputs instead of {len(t_eval)}")
    row.update(status="ok", message="", t_reached=float(sol.t[-1]))
    row.update(_stats(sol.stats, time.perf_counter() - t0))
    row["mass_balance"] = float(mass_balance(sol))
    if sol.stats["wall_time"] < REPEAT_BELOW:
        # a short run is at the mercy of the machine's drift (±30 % within seconds): its
        # wall time is the median of REPEATS identical runs (same steps, same result)
        walls = [sol.stats["wall_time"]] + [
            mp.simulate(scene, t_end, t_eval=t_eval, solver=solver, mesh=mesh)
            .stats["wall_time"] for _ in range(REPEATS - 1)]
        row.update(wall_time=float(np.median(walls)), wall_times=walls)
    return row, quantities(sol, scene)


#: runs shorter than this [s] are repeated and their median wall time is used
REPEAT_BELOW = 2.0
REPEATS = 5


def _stats(st, elapsed):
    return dict(wall_time=st.get("wall_time", math.nan), elapsed=elapsed,
                steps=st.get("steps", 0), step_attempts=st.get("step_attempts", 0),
                failed_steps=st.get("step_attempts", 0) - st.get("steps", 0),
                residual_evaluations=st.get("residual_evaluations", 0),
                jacobian_evaluations=st.get("jacobian_evaluations", 0))


def method_name(solver) -> str:
    if isinstance(solver, mp.IDA):
        return "IDA"
    return "BE uniform" if solver.growth == 1.0 else "BE geometric"


# --------------------------------------------------------------------------- part 1

def work_precision(args) -> list[dict]:
    mesh = mp.Mesh(args.nodes)
    t_eval = output_grid(args.t_end)
    if args.quick:
        rtols = [1e-2, 1e-4, 1e-6]
        ref_rtols = [1e-8]
        dts = [1e-2, 1e-3, 1e-4]
        geometric = [(1e-6, 1.05, 1e-2), (1e-6, 1.01, 1e-2)]
    else:
        # half decades: the speed-ups at equal error are interpolated along the curves
        rtols = [1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9]
        ref_rtols = [1e-10, 3e-10]
        # the large steps too: backward Euler's Newton converges at any step
        dts = [1.0, 0.3, 0.1, 3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 1e-5, 1e-6]
        geometric = [(1e-6, 1.05, 1e-2), (1e-6, 1.02, 1e-2), (1e-6, 1.01, 1e-2),
                     (1e-6, 1.005, 3e-3), (1e-6, 1.002, 1e-3)]
    rtols = args.ida_rtols or rtols
    ref_rtols = args.ref_rtols or ref_rtols
    dts = args.uniform_dts or dts
    if args.no_geometric:
        geometric = []
    budget = args.budget
    guard = 1.5 * budget
    rows = []
    for name, scene in scenes().items():
        if args.scenes and name.split()[0] not in args.scenes:
            continue
        print(f"\n=== {name}: {args.nodes} nodes, t_end = {args.t_end:g} s, "
              f"{len(t_eval)} output times", flush=True)
        # reference: as tight as works
        ref = None
        for r in ref_rtols:
            solver = mp.IDA(rtol=r, atol=r / 100, max_wall_time=max(guard, 900.0))
            row, q = solve(scene, solver, mesh, args.t_end, t_eval)
            row.update(scene=name, role="reference")
            rows.append(row)
            _print(row)
            if q is not None:
                ref, ref_row = q, row
                break
        if ref is None:
            print(f"  no reference for {name}: every reference tolerance failed")
            continue
        ref_row.update(values(ref))
        runs = [mp.IDA(rtol=r, atol=r / 100, max_wall_time=guard) for r in rtols]
        runs += [mp.BackwardEuler(dt=d, growth=g, dt_max=m, max_wall_time=guard)
                 for d, g, m in geometric]
        for solver in runs:
            row, q = solve(scene, solver, mesh, args.t_end, t_eval)
            _finish(row, q, ref, name, rows)
        # uniform BE, largest dt first; skip a run predicted to exceed the budget
        cost_per_step = None
        for d in dts:
            solver = mp.BackwardEuler(dt=d, max_wall_time=guard)
            n_steps = args.t_end / d
            if cost_per_step is not None and cost_per_step * n_steps > budget:
                row = dict(method="BE uniform", settings=label(solver), status="skipped",
                           predicted_wall_time=cost_per_step * n_steps,
                           message=(f"predicted {cost_per_step * n_steps:.0f} s "
                                    f"({n_steps:.0f} steps × {1e3 * cost_per_step:.2f} ms "
                                    f"measured at the previous dt) > budget {budget:g} s"))
                row.update(scene=name, role="run")
                rows.append(row)
                _print(row)
                continue
            row, q = solve(scene, solver, mesh, args.t_end, t_eval)
            if row["steps"] > 0:
                cost_per_step = row["wall_time"] / row["steps"]
            _finish(row, q, ref, name, rows)
        check = [r for r in rows if r["scene"] == name and r["method"] == "IDA"
                 and r["role"] == "run" and r["status"] == "ok"]
        if check:
            tightest = min(check, key=lambda r: float(r["settings"].split()[0][5:]))
            print(f"  reference check: {ref_row['settings']} vs {tightest['settings']}: "
                  + ", ".join(f"{k} {tightest[k]:.2e}" for k in tightest if k.startswith(
                      ("err_", "rel_err_"))), flush=True)
    return rows


def _finish(row, q, ref, name, rows):
    row.update(scene=name, role="run")
    if q is not None:
        row.update(errors(q, ref))
        row.update(values(q))
    rows.append(row)
    _print(row)


def _print(row):
    err = row.get("err_fiber")
    extra = "" if err is None else f"  err_fiber {err:.2e}"
    for k in ("rel_err_strain_1s", "rel_err_kappa_max", "rel_err_t_kappa_max",
              "rel_err_t_dose"):
        if k in row:
            extra += f"  {k[8:]} {row[k]:.1e}"
    if row["status"] == "skipped":
        print(f"  {row['method']:12s} {row['settings']:38s} SKIPPED: {row['message']}",
              flush=True)
        return
    print(f"  {row['method']:12s} {row['settings']:38s} {row['status']:6s} "
          f"wall {row['wall_time']:8.2f} s  steps {row['steps']:7d}  "
          f"res {row['residual_evaluations']:8d}{extra}", flush=True)
    if row["status"] == "failed":
        print(f"      {row['message']}", flush=True)


def crossing(curve, target):
    """Wall time (and residual evaluations) at error ``target`` along a curve of
    (error, wall, residuals) ordered from loose to tight, interpolated log–log in the
    first segment that brackets the target; None if the curve never brackets it."""
    for (e0, w0, r0), (e1, w1, r1) in zip(curve, curve[1:], strict=False):
        if (e0 - target) * (e1 - target) <= 0 and e0 != e1:
            s = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return (math.exp(math.log(w0) + s * (math.log(w1) - math.log(w0))),
                    math.exp(math.log(r0) + s * (math.log(r1) - math.log(r0))))
    return None


def curves(rows, name):
    out = {}
    for method in ("IDA", "BE uniform", "BE geometric"):
        sel = [r for r in rows if r["scene"] == name and r["method"] == method
               and r["role"] == "run" and r["status"] == "ok"]
        pts = [(r["err_fiber"], r["wall_time"], r["residual_evaluations"])
               for r in sel if r["err_fiber"] > 0]
        # Pareto front: drop a run that another run beats in both error and wall time
        # (e.g. IDA at rtol 1e-2/1e-3, slower *and* less accurate than at 1e-4);
        # ordered from loose to tight
        front = [p for p in pts if not any(q[0] <= p[0] and q[1] < p[1] for q in pts)]
        out[method] = sorted(front, key=lambda p: -p[0])
    return out


def extrapolate(curve, target):
    """Wall time at ``target`` extrapolated log–log from the two tightest points."""
    if len(curve) < 2:
        return math.nan
    (e0, w0, _), (e1, w1, _) = curve[-2:]
    if e0 == e1:
        return math.nan
    s = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
    return math.exp(math.log(w0) + s * (math.log(w1) - math.log(w0)))


def cheapest(curve, target):
    """(wall, residuals) of the cheapest run whose error is ≤ target; None if none is."""
    ok = [(w, r) for e, w, r in curve if e <= target]
    return min(ok) if ok else None


def speedups(rows, targets=(1e-3, 1e-4)) -> list[dict]:
    """Per scene, target error and baseline: the speed-up interpolated along both curves
    (speedup_wall, speedup_residuals; nan where a curve does not bracket the target) and
    the ratio of the cheapest runs of each method that reach the target (no
    interpolation; speedup_cheapest_*)."""
    res = []
    for name in dict.fromkeys(r["scene"] for r in rows):
        cv = curves(rows, name)
        for target in targets:
            ida_c = cheapest(cv["IDA"], target)
            ida = crossing(cv["IDA"], target)
            ida_note = ""
            if ida is None and ida_c is not None:
                # the whole IDA front is below the target: use its cheapest run (IDA is
                # not faster at looser tolerances), so the speed-up is a lower bound
                ida, ida_note = ida_c, "IDA: cheapest run (front entirely below target); "
            for be in ("BE uniform", "BE geometric"):
                b = crossing(cv[be], target)
                b_c = cheapest(cv[be], target)
                row = dict(scene=name, error=target, baseline=be,
                           ida_wall=ida[0] if ida else math.nan,
                           be_wall=b[0] if b else math.nan,
                           speedup_wall=b[0] / ida[0] if (ida and b) else math.nan,
                           speedup_residuals=b[1] / ida[1] if (ida and b) else math.nan,
                           ida_wall_cheapest=ida_c[0] if ida_c else math.nan,
                           be_wall_cheapest=b_c[0] if b_c else math.nan,
                           speedup_cheapest_wall=(b_c[0] / ida_c[0] if (ida_c and b_c)
                                                  else math.nan),
                           speedup_cheapest_residuals=(b_c[1] / ida_c[1] if (ida_c and b_c)
                                                       else math.nan))
                row["be_wall_extrapolated"] = math.nan
                if not b:
                    errs = [c[0] for c in cv[be]]
                    if errs and min(errs) > target:
                        ext = extrapolate(cv[be], target)
                        row["be_wall_extrapolated"] = ext
                        row["speedup_wall_extrapolated"] = (ext / ida[0] if ida
                                                            else math.nan)
                        note = (f"BE does not reach this error (smallest {min(errs):.1e}); "
                                f"log–log extrapolation of its two tightest runs: BE "
                                f"{ext:.3g} s, speed-up ×{row['speedup_wall_extrapolated']:.3g}")
                    else:
                        note = ("BE curve does not bracket this error" if errs
                                else "no successful BE run")
                    row["note"] = ida_note + note
                elif not ida:
                    row["note"] = "IDA curve does not bracket this error"
                else:
                    row["note"] = ida_note
                res.append(row)
    return res


def plot_work_precision(rows, path, args):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter
    names = list(dict.fromkeys(r["scene"] for r in rows))
    fig, axes = plt.subplots(2, len(names), figsize=(5 * len(names), 8.5), squeeze=False)
    style = {"IDA": ("o-", "C0"), "BE uniform": ("s-", "C3"), "BE geometric": ("^-", "C2")}
    for j, name in enumerate(names):
        for i, (xkey, xlabel) in enumerate((("wall_time", "wall time [s]"),
                                            ("residual_evaluations",
                                             "residual evaluations"))):
            ax = axes[i, j]
            for method, (fmt, color) in style.items():
                sel = [r for r in rows if r["scene"] == name and r["method"] == method
                       and r["role"] == "run" and r["status"] == "ok"]
                if sel:
                    ax.loglog([r[xkey] for r in sel], [r["err_fiber"] for r in sel], fmt,
                              color=color, label=method)
                    if i == 0:
                        for r in sel:
                            ax.annotate(r["settings"].split()[0 if method != "BE geometric"
                                                               else 1],
                                        (r[xkey], r["err_fiber"]), fontsize=6,
                                        xytext=(3, 3), textcoords="offset points")
                failed = [r for r in rows if r["scene"] == name and r["method"] == method
                          and r["status"] == "failed"]
                for r in failed:
                    ax.annotate(f"{method}: {r['settings'].split()[0]} failed",
                                (0.02, 0.02 + 0.05 * failed.index(r)),
                                xycoords="axes fraction", fontsize=6, color=color)
            for target in (1e-3, 1e-4):
                ax.axhline(target, color="0.7", lw=0.8, ls=":")
            ax.set_xlabel(xlabel)
            ax.set_ylabel("max |error| of mean fiber saturation")
            ax.grid(True, which="both", lw=0.3)
            ax.xaxis.set_minor_formatter(NullFormatter())   # no crowded minor labels
            if i == 0:
                ax.set_title(f"{name} ({args.nodes} nodes, t_end {args.t_end:g} s)")
            ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


# --------------------------------------------------------------------------- part 2

def fiber_times(t, s, levels=(0.5, 0.95)):
    """Times at which the mean fiber saturation reaches each level: root of a cubic
    spline through the outputs (mesh-independent interpolation error ~h⁴)."""
    from scipy.interpolate import CubicSpline
    from scipy.optimize import brentq
    out = []
    for lev in levels:
        k = int(np.flatnonzero(s >= lev)[0]) if np.any(s >= lev) else -1
        if k <= 0:
            out.append(math.nan)
            continue
        lo, hi = max(0, k - 4), min(len(t), k + 4)
        cs = CubicSpline(t[lo:hi], s[lo:hi])
        out.append(float(brentq(lambda x, cs=cs, lev=lev: cs(x) - lev, t[k - 1], t[k])))
    return out


def spatial(args) -> tuple[list[dict], dict]:
    scene = scenes()["plain immersion"]
    t_end = args.spatial_t_end
    # log grid early, dense linear grid where the fibers fill (for the times)
    t_eval = np.union1d(output_grid(t_end, 20), np.linspace(0.0, t_end, 401))
    nodes = [n for n in (25, 50, 100, 200, 400, 800, 1600, 3200) if n <= args.max_nodes]
    if args.quick:
        nodes = [25, 50, 100, 200]
    budget = args.spatial_budget
    rows = []
    for tol_name, make in (("tight", lambda: mp.IDA(rtol=1e-7, atol=1e-9,
                                                    max_wall_time=1.5 * budget)),
                           ("default", lambda: mp.IDA(max_wall_time=1.5 * budget))):
        done = []
        for n in nodes:
            solver = make()
            row = dict(tolerance=tol_name, settings=label(solver), nodes=n)
            if len(done) >= 2:
                (n0, w0), (n1, w1) = done[-2:]
                p = max(1.0, math.log(w1 / w0) / math.log(n1 / n0))
                pred = w1 * (n / n1) ** p
                if pred > budget:
                    row.update(status="skipped", predicted_wall_time=pred,
                               message=f"predicted {pred:.0f} s (wall ∝ N^{p:.2f} from the "
                                       f"last two meshes) > budget {budget:g} s")
                    rows.append(row)
                    print(f"  {tol_name:7s} N={n:5d} SKIPPED: {row['message']}", flush=True)
                    continue
            try:
                sol = mp.simulate(scene, t_end, t_eval=t_eval, solver=solver, mesh=mp.Mesh(n))
            except mp.SolverError as err:
                st = err.solution.stats if err.solution is not None else {}
                row.update(status="failed", message=str(err), **_stats(st, math.nan))
                rows.append(row)
                print(f"  {tol_name:7s} N={n:5d} FAILED: {err}", flush=True)
                continue
            s = sol.mean_fiber_saturation()
            t50, t95 = fiber_times(sol.t, s)
            row.update(status="ok", message="", **_stats(sol.stats, math.nan),
                       t50=t50, t95=t95, fiber_1s=float(np.interp(1.0, sol.t, s)),
                       mass_balance=float(mass_balance(sol)))
            rows.append(row)
            done.append((n, row["wall_time"]))
            print(f"  {tol_name:7s} N={n:5d} wall {row['wall_time']:8.2f} s  steps "
                  f"{row['steps']:7d}  t50 {t50:.6f} s  t95 {t95:.6f} s  "
                  f"S_f(1 s) {row['fiber_1s']:.7f}", flush=True)
    summary = {}
    for tol_name in ("tight", "default"):
        ok = [r for r in rows if r["tolerance"] == tol_name and r["status"] == "ok"]
        if len(ok) < 2:
            continue
        finest = ok[-1]
        for r in ok:
            for key in ("t50", "t95"):
                r[f"rel_err_{key}"] = rel(r[key], finest[key])
            r["err_fiber_1s"] = abs(r["fiber_1s"] - finest["fiber_1s"])
        summary[tol_name] = {"finest": finest["nodes"]}
        coarse = ok[:-1]
        n_arr = np.array([r["nodes"] for r in coarse], float)
        for key in ("rel_err_t50", "rel_err_t95", "err_fiber_1s"):
            e = np.array([r[key] for r in coarse])
            good = e > 0
            fit = {}
            if good.sum() >= 2:
                fit["all"] = -np.polyfit(np.log(n_arr[good]), np.log(e[good]), 1)[0]
            sel = good & (n_arr >= 100)
            if sel.sum() >= 2:
                fit["N>=100"] = -np.polyfit(np.log(n_arr[sel]), np.log(e[sel]), 1)[0]
            # successive differences (do not use the finest mesh as the truth)
            vals = np.array([r[key.replace("rel_err_", "").replace("err_", "")]
                             for r in ok])
            d = np.abs(np.diff(vals))
            fit["successive"] = [float(np.log2(d[i] / d[i + 1])) if d[i + 1] > 0 else math.nan
                                 for i in range(len(d) - 1)]
            summary[tol_name][key] = fit
        n_all = np.array([r["nodes"] for r in ok], float)
        w_all = np.array([r["wall_time"] for r in ok])
        st_all = np.array([r["steps"] for r in ok], float)
        sel = n_all >= 100
        if sel.sum() >= 2:
            summary[tol_name]["wall_exponent_N>=100"] = float(
                np.polyfit(np.log(n_all[sel]), np.log(w_all[sel]), 1)[0])
            summary[tol_name]["steps_exponent_N>=100"] = float(
                np.polyfit(np.log(n_all[sel]), np.log(st_all[sel]), 1)[0])
        summary[tol_name]["wall_exponent_all"] = float(
            np.polyfit(np.log(n_all), np.log(w_all), 1)[0])
    return rows, summary


def plot_spatial(rows, summary, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.5))
    ok = [r for r in rows if r["tolerance"] == "tight" and r["status"] == "ok"
          and "rel_err_t50" in r][:-1]
    n = [r["nodes"] for r in ok]
    for key, lab, fmt in (("rel_err_t50", "t50 (relative)", "o-"),
                          ("rel_err_t95", "t95 (relative)", "s-"),
                          ("err_fiber_1s", "mean S_f at 1 s (absolute)", "^-")):
        e = [r[key] for r in ok]
        order = summary.get("tight", {}).get(key, {}).get("all", math.nan)
        a1.loglog(n, e, fmt, label=f"{lab}, order {order:.2f}")
    if n:
        a1.loglog(n, [0.5 * ok[0]["rel_err_t50"] * (n[0] / x) ** 2 for x in n], "k:",
                  lw=0.8, label="N^-2")
    a1.set_xlabel("nodes (half sheet)")
    a1.set_ylabel("error against the finest mesh")
    a1.set_title("plain immersion, IDA rtol 1e-7")
    a1.grid(True, which="both", lw=0.3)
    a1.legend(fontsize=8)
    for tol_name, fmt in (("default", "o-"), ("tight", "s--")):
        sel = [r for r in rows if r["tolerance"] == tol_name and r["status"] == "ok"]
        if sel:
            p = summary.get(tol_name, {}).get("wall_exponent_N>=100", math.nan)
            a2.loglog([r["nodes"] for r in sel], [r["wall_time"] for r in sel], fmt,
                      label=f"{sel[0]['settings']}: wall ∝ N^{p:.2f} (N ≥ 100)")
    a2.set_xlabel("nodes (half sheet)")
    a2.set_ylabel("wall time [s]")
    a2.set_title("cost")
    a2.grid(True, which="both", lw=0.3)
    a2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


# --------------------------------------------------------------------------- output

def write(rows, stem, extra=None):
    write_csv(RESULTS / f"{stem}.csv", rows)
    doc = dict(rows=rows, **(extra or {}))
    with open(RESULTS / f"{stem}.json", "w") as fh:
        json.dump(doc, fh, indent=1, default=float)


def print_table(rows):
    cols = ("method", "settings", "status", "wall_time", "steps", "failed_steps",
            "residual_evaluations",
            "err_fiber", "rel_err_strain_1s", "rel_err_kappa_max", "rel_err_t_kappa_max",
            "rel_err_t_dose")
    for name in dict.fromkeys(r["scene"] for r in rows):
        print(f"\n{name}")
        print(" | ".join(cols))
        for r in rows:
            if r["scene"] != name:
                continue
            cells = []
            for c in cols:
                v = r.get(c, "")
                if isinstance(v, float):
                    v = f"{v:.3g}" if c == "wall_time" else f"{v:.2e}"
                cells.append(str(v))
            if r["role"] == "reference":
                cells[2] = f"{cells[2]} (reference)"
            print(" | ".join(cells))


def report(rows, sp):
    print_table(rows)
    print("\nspeed-up of IDA over backward Euler at equal max |error| of the mean fiber "
          "saturation: interpolated (log–log, wall time along each curve) | cheapest run "
          "of each method that reaches the error")
    for s in sp:
        print(f"  {s['scene']:17s} error {s['error']:.0e}  vs {s['baseline']:12s}: "
              f"interp IDA {s['ida_wall']:.3g} s, BE {s['be_wall']:.3g} s, wall ×"
              f"{s['speedup_wall']:.3g}, residuals ×{s['speedup_residuals']:.3g} | "
              f"cheapest IDA {s['ida_wall_cheapest']:.3g} s, BE {s['be_wall_cheapest']:.3g} s, "
              f"wall ×{s['speedup_cheapest_wall']:.3g}, residuals "
              f"×{s['speedup_cheapest_residuals']:.3g}  {s['note']}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--nodes", type=int, default=100, help="mesh size of part 1 (Mesh(n))")
    ap.add_argument("--t-end", type=float, default=2.0,
                    help="end time of part 1 [s] (≥ 1 for the strain at 1 s)")
    ap.add_argument("--budget", type=float, default=200.0,
                    help="per-run wall-time budget of part 1 [s]: uniform BE runs predicted "
                         "to exceed it are skipped; max_wall_time = 1.5 × budget")
    ap.add_argument("--quick", action="store_true", help="few cases, small mesh")
    ap.add_argument("--spatial", action="store_true", help="run part 2 only")
    ap.add_argument("--all", action="store_true", help="run part 1 and part 2")
    ap.add_argument("--spatial-t-end", type=float, default=2.0)
    ap.add_argument("--max-nodes", type=int, default=1600)
    ap.add_argument("--spatial-budget", type=float, default=300.0,
                    help="per-run wall-time budget of part 2 [s]")
    ap.add_argument("--ida-rtols", type=float, nargs="+", help="override the IDA rtols")
    ap.add_argument("--ref-rtols", type=float, nargs="+",
                    help="override the reference rtols (first that works is used)")
    ap.add_argument("--uniform-dts", type=float, nargs="+",
                    help="override the uniform backward-Euler steps (largest first)")
    ap.add_argument("--no-geometric", action="store_true", help="no geometric BE runs")
    ap.add_argument("--scenes", nargs="+", choices=["plain", "coated", "curl"],
                    help="only these scenes of part 1")
    ap.add_argument("--tag", default="", help="suffix of the output files")
    ap.add_argument("--summarize", nargs="+", metavar="JSON",
                    help="only recompute and print the speed-ups (and redraw the plot) of "
                         "earlier part-1 results")
    args = ap.parse_args()
    if args.quick:
        args.nodes = min(args.nodes, 40)
        args.t_end = min(args.t_end, 1.0)
        args.budget = min(args.budget, 20.0)
        args.spatial_t_end = min(args.spatial_t_end, 1.5)
        args.spatial_budget = min(args.spatial_budget, 20.0)
    suffix = ("_quick" if args.quick else "") + args.tag
    meta = dict(args=vars(args), machine=platform.platform(), python=platform.python_version(),
                started=time.strftime("%Y-%m-%d %H:%M:%S"),
                atol_coupling="IDA atol = rtol / 100",
                output_times="0, 40 per decade log-spaced from 1e-5 s to t_end, plus 1 s")
    if args.summarize:
        for path in args.summarize:
            path = pathlib.Path(path)
            doc = json.loads(path.read_text())
            rows = doc["rows"]
            sp = speedups(rows)
            print(f"\n##### {path.name}")
            report(rows, sp)
            doc["speedups"] = sp
            path.write_text(json.dumps(doc, indent=1, default=float))
            write_csv(path.with_name(path.stem + "_speedups.csv"), sp)
            ns = argparse.Namespace(**doc["meta"]["args"])
            plot_work_precision(rows, path.with_suffix(".png"), ns)
        return
    if not args.spatial or args.all:
        rows = work_precision(args)
        sp = speedups(rows)
        report(rows, sp)
        write(rows, f"work_precision{suffix}", dict(meta=meta, speedups=sp))
        write_csv(RESULTS / f"work_precision_speedups{suffix}.csv", sp)
        plot_work_precision(rows, RESULTS / f"work_precision{suffix}.png", args)
    if args.spatial or args.all:
        print(f"\n=== spatial convergence: plain immersion, t_end = {args.spatial_t_end:g} s")
        rows, summary = spatial(args)
        for tol_name, s in summary.items():
            print(f"  {tol_name}: {json.dumps(s, default=float)}")
        write(rows, f"spatial_convergence{suffix}", dict(meta=meta, summary=summary))
        plot_spatial(rows, summary, RESULTS / f"spatial_convergence{suffix}.png")


if __name__ == "__main__":
    main()
