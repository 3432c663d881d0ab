"""Where IDA's steps go: a census of accepted and failed steps against time and front.

For the plain and coated MondiCF immersion in demi water and the plain curl test (ML4,
8.7 ml/m²), to 10 s at default tolerances:

* ``--log``: one traced run per scene (``--log-nodes``, default 200): every step attempt
  with its time, step size, order and outcome (accepted, error-test failure,
  nonlinear-convergence failure, read from IDA's own counters through ctypes,
  ``benchmarks/_idastats.py``), and for a failure the unknown with the largest
  weighted corrector − predictor difference (the one failing the error test) and the
  wetting front's depth at that time. Printed per decade of time; written to
  ``benchmarks/results/step_census_log.csv``.
* the series (``--nodes``): steps, error-test and convergence failures, residual
  calls and wall time per scene and mesh for each configuration in ``--configs``,
  the configurations interleaved per mesh so that wall-time ratios see the same
  machine load; the fitted exponents of steps and wall time in N; written to
  ``benchmarks/results/step_census.csv``.

A configuration is a name of :data:`CONFIGS`: IDA settings (``mp.IDA`` fields) and,
for experiments, IDA options that scikit-sundae does not expose (``IDASet*``).

Usage: python benchmarks/step_census.py [--log] [--nodes 100 200 ...]
       [--configs after "theta atol 1e-5"] [--repeats 1] [--accuracy]
"""

from __future__ import annotations

import argparse
import collections
import re
import time

import _idastats as ids  # benchmarks/_idastats.py (this folder is on sys.path)
import numpy as np
from _results import RESULTS, spin, write_csv

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.integrate import ida as ida_module

SCENES = {
    "plain immersion": mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW),
    "coated immersion": mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW),
    "plain curl": mp.CurlTest(mp.Sheet(P.MONDI_CF), P.ML4, 8.7e-6),
}
T_END = 10.0

#: name → (mp.IDA keyword arguments, IDASet* options applied through ctypes after
#: ``init_step``, per-kind atol {"deficit"|"pore deficit"|"fiber to full"|"fiber"|
#: "absorbed"|"theta": atol} replacing the defaults' for those unknowns; "deficit" is
#: all of IDA's extra algebraic copies, "pore deficit" and "fiber to full" each half).
#: "after" = the defaults; "before" = the defaults spelled out (4 Newton iterations,
#: θ held to atol = 1e-6 like every unknown: the same runs); the others are the
#: experiments on top of them (docs/performance.md). The "after + ..." entries date
#: from when "after" was θ × 10 with 3 Newton iterations; they are now the defaults
#: plus that setting, like the entries without the prefix.
_OLD_NEWTON = {"MaxNonlinIters": (4,)}
_OLD_THETA = {"theta": 1e-6}
CONFIGS = {
    "after": ({}, {}, {}),
    "before": ({}, _OLD_NEWTON, _OLD_THETA),
    "tight": ({"rtol": 1e-8, "atol": 1e-11}, {}, {}),
    "max order 3": ({"max_order": 3}, _OLD_NEWTON, _OLD_THETA),
    "max order 4": ({"max_order": 4}, _OLD_NEWTON, _OLD_THETA),
    "nonlin coef 0.1": ({}, {**_OLD_NEWTON, "NonlinConvCoef": (0.1,)}, _OLD_THETA),
    "nonlin coef 0.05": ({}, {**_OLD_NEWTON, "NonlinConvCoef": (0.05,)}, _OLD_THETA),
    "nonlin coef 0.5": ({}, {**_OLD_NEWTON, "NonlinConvCoef": (0.5,)}, _OLD_THETA),
    "step kept below 1.5x": ({}, {**_OLD_NEWTON, "EtaFixedStepBounds": (1.0, 1.5)},
                             _OLD_THETA),
    "step kept below 1.2x": ({}, {**_OLD_NEWTON, "EtaFixedStepBounds": (1.0, 1.2)},
                             _OLD_THETA),
    "eps lin 0.01": ({}, {**_OLD_NEWTON, "EpsLin": (0.01,)}, _OLD_THETA),
    "newton 3": ({}, {"MaxNonlinIters": (3,)}, _OLD_THETA),
    "after + newton 3": ({}, {"MaxNonlinIters": (3,)}, {}),
    "newton 5": ({}, {"MaxNonlinIters": (5,)}, _OLD_THETA),
    "newton 2": ({}, {"MaxNonlinIters": (2,)}, _OLD_THETA),
    "deficit atol 1e-5": ({}, _OLD_NEWTON, {**_OLD_THETA, "deficit": 1e-5}),
    "deficit atol 3e-7": ({}, _OLD_NEWTON, {**_OLD_THETA, "deficit": 3e-7}),
    "fiber atol 3e-6": ({}, _OLD_NEWTON, {**_OLD_THETA, "fiber": 3e-6}),
    "fiber atol 1e-5": ({}, _OLD_NEWTON, {**_OLD_THETA, "fiber": 1e-5}),
    "absorbed atol 1e-4": ({}, _OLD_NEWTON, {**_OLD_THETA, "absorbed": 1e-4}),
    "theta atol 1e-5": ({}, _OLD_NEWTON, {"theta": 1e-5}),
    "theta atol 1e-4": ({}, _OLD_NEWTON, {"theta": 1e-4}),
    "after + fiber atol 3e-6": ({}, {}, {"fiber": 3e-6}),
    "after + step kept below 1.5x": ({}, {"EtaFixedStepBounds": (1.0, 1.5)}, {}),
    # the candidate of the θ × 10 experiments and its combinations (docs/performance.md)
    "theta atol 1e-5 + newton 3": ({}, {"MaxNonlinIters": (3,)}, {"theta": 1e-5}),
    "theta atol 1e-5 + newton 3 + fiber atol 3e-6": ({}, {"MaxNonlinIters": (3,)},
                                                     {"theta": 1e-5, "fiber": 3e-6}),
    "theta atol 1e-5 + newton 3 + step kept below 1.5x": (
        {}, {"MaxNonlinIters": (3,), "EtaFixedStepBounds": (1.0, 1.5)}, {"theta": 1e-5}),
}

_original_options = ida_module.IDA._options


def _kinds_atol(per_kind):
    """``IDA._options`` with the atol of IDA's unknowns set per kind."""
    def options(self, system, unknowns, *args):
        opt = _original_options(self, system, unknowns, *args)
        if not per_kind:
            return opt
        lay = system.disc.layout
        pos = unknowns.aug.pos
        atol = np.full(unknowns.aug.size, float(self.atol))
        to_full = np.isin(unknowns.aug.theta, lay.fiber)   # the fibers' copies
        where = {"deficit": unknowns.aug.epos, "fiber": pos[lay.fiber],
                 "absorbed": pos[list(lay.absorbed.values())], "theta": pos[lay.content],
                 "pore deficit": unknowns.aug.epos[~to_full],
                 "fiber to full": unknowns.aug.epos[to_full]}
        for kind, value in per_kind.items():
            atol[where[kind]] = value
        opt["atol"] = atol
        return opt
    return options


def t_eval(t_end):
    return np.concatenate([[0.0], np.logspace(-5, np.log10(t_end), 121)])


class Tracer:
    """Wraps IDA's residual function: classifies every attempt by IDA's counters."""

    def __init__(self, options):
        self.rtol = options["rtol"]
        self.atol = np.asarray(options["atol"], float)
        self.mem = None
        self.attempts = []          # dicts, one per attempt
        self._t = None
        self._first = self._last = None
        self._counts = None

    def wrap(self, resfn):
        def traced(t, y, yp, res):
            if t != self._t:
                self._new_attempt(t, y)
            else:
                self._last = y.copy()
            return resfn(t, y, yp, res)
        return traced

    def wrap_events(self, eventsfn):
        """The root function, which IDA calls at the end of every accepted step: there
        it sees the corrected state (an attempt whose Newton iteration converged in one
        residual call shows no other)."""
        def traced(t, y, yp, ev):
            if t == self._t:
                self._last = y.copy()
            return eventsfn(t, y, yp, ev)
        traced.terminal, traced.direction = eventsfn.terminal, eventsfn.direction
        return traced

    def _counters(self):
        m = self.mem
        return (ids.get(m, "NumSteps"), ids.get(m, "NumErrTestFails"),
                ids.get(m, "NumStepSolveFails"))

    def _close(self, counts):
        """Classify the open attempt by how IDA's counters moved since it began."""
        if not self.attempts:
            return
        a = self.attempts[-1]
        if a["outcome"] is not None:
            return
        d_st, d_etf, d_cf = (c1 - c0 for c1, c0 in zip(counts, self._counts, strict=True))
        a["outcome"] = ("accepted" if d_st else "error test" if d_etf
                        else "convergence" if d_cf else "unknown")
        if self._last is not None:
            w = 1.0 / (self.rtol * np.abs(self._first) + self.atol)
            score = np.abs(self._last - self._first) * w
            a["culprit"] = int(np.argmax(score))
            a["culprit_score"] = float(score.max())
            # how many unknowns carry the estimate: (Σ s²)² / Σ s⁴ (1 if one does)
            s2 = score * score
            a["carriers"] = float(s2.sum() ** 2 / max((s2 * s2).sum(), 1e-300))

    def _new_attempt(self, t, y):
        if self.mem is None:        # calc_initcond or before init_step: not an attempt
            self._t = t
            return
        counts = self._counters()
        self._close(counts)
        self._counts = counts
        self._t, self._first, self._last = t, y.copy(), None
        self.attempts.append(dict(t=float(t), h=ids.get(self.mem, "CurrentStep"),
                                  order=ids.get(self.mem, "CurrentOrder"), outcome=None))

    def finish(self):
        if self.mem is not None and self.attempts:
            self._close(self._counters())


def front_depth(sol):
    """Depth [m] of the wetting front (first node from a wetted face with S_p < 0.5) at
    the output times: an interpolant of time."""
    z, H = sol.z, sol.z[-1]
    dist = np.minimum(z, H - z) if isinstance(sol.scene, mp.Immersion) else H - z
    depth = []
    for s in sol.pore_saturation:
        dry = s < 0.5
        depth.append(dist[dry].min() if dry.any() else dist.max())
    return np.asarray(sol.t), np.asarray(depth)


class _Described(ida_module.StepWatch):
    """The step watch, keeping the description of IDA's unknowns of each phase."""
    made = []

    def __init__(self, *args, describe=None, **kwargs):
        super().__init__(*args, describe=describe, **kwargs)
        _Described.made.append(describe)


def run_one(scene, n, config, tracer=False, t_out=None, options=None):
    kwargs, settings, per_kind = CONFIGS[config]
    _Described.made = []
    ida_module.StepWatch = _Described
    ida_module.IDA._options = _kinds_atol(per_kind)
    with ids.capture(settings, Tracer if tracer else None) as made:
        t0 = time.perf_counter()
        cpu0 = time.process_time()
        sol = mp.simulate(scene, T_END, t_eval=t_eval(T_END) if t_out is None else t_out,
                          mesh=mp.Mesh(n), options=options,
                          solver=mp.IDA(**kwargs))
        wall, cpu = time.perf_counter() - t0, time.process_time() - cpu0
    ida_module.StepWatch = _Described.__mro__[1]
    ida_module.IDA._options = _original_options
    for (_, tr), describe in zip(made, _Described.made, strict=True):
        if tr is not None:
            tr.describe = describe
    counts = collections.Counter()
    for solver, tr in made:
        counts.update(ids.stats(ids.mem(solver)))
        if tr is not None:
            tr.finish()
    # a restart after a refused step re-initialises IDA, whose counters start again
    if counts["NumSteps"] != sol.stats["steps"] and not sol.stats.get("restarts"):
        raise RuntimeError(f"IDA counts {counts['NumSteps']} steps, the watch "
                           f"{sol.stats['steps']}: the IDAMem pointer is not read right")
    return sol, dict(counts), wall, cpu, made


def census_log(nodes, config):
    rows = []
    for name, scene in SCENES.items():
        sol, counts, wall, _, made = run_one(scene, nodes, config, tracer=True)
        tf, depth = front_depth(sol)
        print(f"\n{name}, {nodes} nodes, config {config}: {counts['NumSteps']} steps, "
              f"{counts['NumErrTestFails']} error-test and {counts['NumStepSolveFails']} "
              f"convergence failures ({counts['NumNonlinSolvConvFails']} Newton failures "
              f"in all, the others recovered with a new Jacobian), "
              f"{counts['NumResEvals']} residuals, wall {wall:.2f} s")
        print(f"  {'decade':>14s} {'steps':>6s} {'etf':>5s} {'cf':>4s} {'mean order':>10s} "
              f"{'h/t median':>10s}  unknown with the largest weighted error: failed; "
              "accepted")
        attempts = []
        for phase, (_, tr) in enumerate(made):
            for a in tr.attempts:
                a = dict(a, phase=phase)
                if "culprit" in a:
                    a["culprit_what"] = tr.describe(a["culprit"])
                attempts.append(a)
        height = float(sol.z[-1]) * 1e6
        for a in attempts:
            a["front_depth_um"] = float(np.interp(a["t"], tf, depth) * 1e6)
            where = re.search(r"z = ([0-9.e+-]+) µm", a.get("culprit_what") or "")
            if where:   # depth of the culprit below the wetted face, minus the front's
                z = float(where.group(1))
                a["behind"] = ((z if isinstance(scene, mp.Immersion) else height - z)
                               - a["front_depth_um"])
        edges = 10.0 ** np.arange(-9, 2)
        t = np.array([a["t"] for a in attempts])
        for lo, hi in zip(edges[:-1], edges[1:], strict=True):
            sel = [a for a, ti in zip(attempts, t, strict=True) if lo < ti <= hi]
            if not sel:
                continue
            acc = [a for a in sel if a["outcome"] == "accepted"]
            etf = [a for a in sel if a["outcome"] == "error test"]
            cf = [a for a in sel if a["outcome"] == "convergence"]
            kinds = collections.Counter(_kind(a.get("culprit_what")) for a in etf + cf)
            limit = collections.Counter(_kind(a.get("culprit_what")) for a in acc)
            hrel = np.median([a["h"] / a["t"] for a in acc]) if acc else np.nan
            offset = {k: float(np.median(v)) for k, v in _group(acc).items()}
            order = np.mean([a["order"] for a in acc]) if acc else np.nan
            print(f"  {lo:6.0e}–{hi:6.0e} {len(acc):6d} {len(etf):5d} {len(cf):4d} "
                  f"{order:10.2f} {hrel:10.3g}  failed: {dict(kinds)}; accepted: "
                  f"{dict(limit.most_common(3))}")
            rows.append(dict(scene=name, nodes=nodes, config=config, t_from=lo, t_to=hi,
                             accepted=len(acc), error_test_fails=len(etf),
                             conv_fails=len(cf), mean_order=round(float(order), 3),
                             median_h_over_t=float(hrel),
                             failed_by=dict(kinds), accepted_limited_by=dict(limit),
                             front_depth_um=float(np.median([a["front_depth_um"]
                                                             for a in sel])),
                             culprit_depth_minus_front_um=offset))
    write_csv(RESULTS / "step_census_log.csv", rows)


def _group(attempts) -> dict:
    """Kind → the culprits' depths below the front [µm] (negative: behind it)."""
    out = collections.defaultdict(list)
    for a in attempts:
        if "behind" in a:
            out[_kind(a["culprit_what"])].append(a["behind"])
    return out


def _kind(what):
    """A coarse name of a described unknown: its kind and layer."""
    if what is None:
        return "?"
    if what.startswith("deficit from full of"):   # IDA's extra algebraic unknowns
        kind = "fiber to full" if "fiber state" in what else "deficit"
    else:
        kind = ("deficit" if what.startswith("pore liquid deficit") else "absorbed"
                if what.startswith("absorbed") else "fiber" if "fiber state" in what else "θ")
    return kind + (" interface" if "interface" in what else " coating"
                   if "coating" in what.split("µm, ")[-1].split("|")[0] else "")


def series(nodes, configs, repeats):
    rows = []
    run_one(SCENES["plain immersion"], 20, "after")   # load the compiled kernels first
    for n in nodes:
        for _ in range(repeats):
            for config in configs:
                for name, scene in SCENES.items():
                    spin0 = spin(1_000_000)
                    try:
                        sol, counts, wall, cpu, _ = run_one(scene, n, config)
                    except mp.SolverError as err:
                        print(f"{name} {n} {config}: FAILED {err}", flush=True)
                        rows.append(dict(scene=name, nodes=n, config=config, failed=str(err)))
                        continue
                    rows.append(dict(scene=name, nodes=n, config=config,
                                     steps=counts["NumSteps"],
                                     error_test_fails=counts["NumErrTestFails"],
                                     conv_fails=counts["NumStepSolveFails"],
                                     newton_fails=counts["NumNonlinSolvConvFails"],
                                     residuals=counts["NumResEvals"],
                                     newton_iters=counts["NumNonlinSolvIters"],
                                     lin_setups=counts["NumLinSolvSetups"],
                                     jacobians=counts["NumJacEvals"],
                                     wall_s=round(wall, 4), cpu_s=round(cpu, 4),
                                     spin_s=round(spin0, 4)))
                    print(rows[-1], flush=True)
    print()
    for config in configs:
        for name in SCENES:
            sel = [r for r in rows if r["config"] == config and r["scene"] == name
                   and "steps" in r]
            by_n = collections.defaultdict(list)
            for r in sel:
                by_n[r["nodes"]].append(r)
            ns = sorted(by_n)
            if len(ns) < 2:
                continue
            ln = np.log(ns)
            out = []
            for key in ("steps", "cpu_s", "wall_s"):
                v = [np.median([r[key] for r in by_n[k]]) for k in ns]
                out.append(f"{key} ∝ N^{np.polyfit(ln, np.log(v), 1)[0]:.2f}")
            print(f"{config:10s} {name:18s} " + ", ".join(out))
    if len(configs) > 1:
        print()
        for config in configs[1:]:
            for name in SCENES:
                for n in nodes:
                    print(f"{config} / {configs[0]} {name:18s} {n:5d}: " + ", ".join(
                        f"{key} {ratio:.3f}" for key, ratio in
                        _ratios(rows, configs[0], config, name, n).items()))
    write_csv(RESULTS / "step_census.csv", rows)


def qoi(sol, name):
    """The quantities of interest of one run (times [s], saturations, strain, curvature)."""
    from mol_paper.analysis import quantities as q
    t = np.asarray(sol.t)
    at = {tt: int(np.argmin(abs(t - tt))) for tt in (0.01, 0.1, 1.0, 10.0)}
    sf = sol.mean_fiber_saturation()
    out = {f"S_f({tt:g} s)": float(sf[k]) for tt, k in at.items()}
    out.update(t_fiber_50=q.t_fiber_50(sol), t_fiber_95=q.t_fiber_95(sol))
    if "coated" in name:
        out["t_penetration"] = q.penetration_time(sol)
    if "curl" in name:
        out.update({f"kappa({tt:g} s)": float(sol.curvature[k]) for tt, k in at.items()})
        out["t_dose"] = q.t_dose_absorbed(sol)
        out["kappa_extreme"] = q.curvature_extreme(sol)
    else:
        out.update({f"strain({tt:g} s)": float(sol.strain[k]) for tt, k in at.items()})
    return out, sf


def accuracy(nodes, configs):
    """Every quantity of interest of each configuration against the tight reference
    (dense outputs, so interpolated times are not limited by the output grid)."""
    t_out = np.concatenate([[0.0], np.logspace(-5, 1, 1201)])
    rows = []
    for name, scene in SCENES.items():
        ref, ref_sf = qoi(run_one(scene, nodes, "tight", t_out=t_out)[0], name)
        for config in configs:
            try:
                sol, counts, wall, cpu, _ = run_one(scene, nodes, config, t_out=t_out)
            except mp.SolverError as err:
                print(f"{name} {config}: FAILED {err}")
                continue
            val, sf = qoi(sol, name)
            rel = {k: (val[k] - ref[k]) / abs(ref[k]) for k in ref
                   if ref[k] != 0 and np.isfinite(ref[k])}
            worst = max(rel, key=lambda k: abs(rel[k]))
            err_sf = float(np.abs(sf - ref_sf).max())
            rows.append(dict(scene=name, nodes=nodes, config=config, steps=counts["NumSteps"],
                             failed=counts["NumErrTestFails"] + counts["NumStepSolveFails"],
                             residuals=counts["NumResEvals"], jacobians=counts["NumJacEvals"],
                             cpu_s=round(cpu, 3),
                             max_err_mean_Sf=err_sf, worst_qoi=worst,
                             worst_rel=rel[worst], **{f"rel {k}": v for k, v in rel.items()}))
            print(f"{name:17s} {config:13s} steps {counts['NumSteps']:5d} failed "
                  f"{rows[-1]['failed']:4d} res {counts['NumResEvals']:5d} jac "
                  f"{counts['NumJacEvals']:4d} cpu {cpu:6.2f}  "
                  f"max|ΔS_f| {err_sf:.1e}  worst {worst} {100 * rel[worst]:+.4f} %", flush=True)
    write_csv(RESULTS / "step_census_accuracy.csv", rows)


def _ratios(rows, base, config, scene, n) -> dict:
    """Medians of ``config`` over medians of ``base`` (steps, residuals, CPU, wall)."""
    def med(c, key):
        v = [r[key] for r in rows if r["config"] == c and r["scene"] == scene
             and r["nodes"] == n and key in r]
        return np.median(v) if v else np.nan
    return {key: med(config, key) / med(base, key)
            for key in ("steps", "residuals", "cpu_s", "wall_s")}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--log", action="store_true")
    ap.add_argument("--log-nodes", type=int, default=200)
    ap.add_argument("--log-config", default="after")
    ap.add_argument("--nodes", type=int, nargs="*", default=[])
    # the defaults against the candidate θ × 10 (docs/performance.md's mesh series)
    ap.add_argument("--configs", nargs="+", default=["after", "theta atol 1e-5"])
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--accuracy", action="store_true",
                    help="the quantities of interest of --configs against the tight reference")
    ap.add_argument("--accuracy-nodes", type=int, default=200)
    args = ap.parse_args()
    if args.accuracy:
        accuracy(args.accuracy_nodes, args.configs)
    if args.log:
        census_log(args.log_nodes, args.log_config)
    if args.nodes:
        series(args.nodes, args.configs, args.repeats)


if __name__ == "__main__":
    main()
