"""Regenerate the tables of docs/ from the benchmark results in benchmarks/results/.

Each table lives in its page between two marker comments; this script replaces what
lies between them with the table built from the committed CSV file(s), so the numbers in
the docs are those the benchmark wrote, never typed by hand:

==========================  ==========================  =================================
table                       page                        from
==========================  ==========================  =================================
immersion_cost_targets      docs/performance.md         immersion_cost.csv (rows "target")
immersion_cost              docs/performance.md         immersion_cost.csv (mesh series)
extremes                    docs/extremes.md            extremes.csv (extremes.py)
stress_matrix               docs/stress_tests.md        stress_matrix.csv, stress_random.csv,
                                                        stress_seconds.json (stress_matrix.py)
thesis_immersion            docs/validation.md          thesis_immersion.csv
                                                        (thesis_comparison.py)
curl_comparison             docs/validation.md          curl_comparison.csv
                                                        (curl_comparison.py)
curl_cost                   docs/validation.md          curl_comparison.csv
thesis_strain               docs/validation.md          thesis_strain.csv
                                                        (thesis_comparison.py)
law_comparison              docs/validation.md          law_comparison.csv
                                                        (law_comparison.py)
air_entry                   docs/validation.md          law_comparison.csv (rows
                                                        "air_entry", "air_entry_refit")
work_precision              docs/validation.md          work_precision_speedups.csv,
                                                        work_precision.csv
                                                        (work_precision.py)
work_precision_uniform      docs/validation.md          work_precision.csv
long_curl                   docs/validation.md          long_curl.csv (long_curl.py)
curl_top_now_extremes       docs/extremes.md            curl_comparison.csv
curl_top_now_bounds         docs/physical_bounds.md     curl_comparison.csv
sensitivity_audit           docs/validation.md          sensitivity_audit.csv
                                                        (sensitivity_audit.py audit)
pins                        docs/validation.md          pins.csv (sensitivity_audit.py pins)
calibration_realism         docs/validation.md          calibration_realism.csv
                                                        (calibration_realism.py)
immersion_cost_breakdown    docs/performance.md         immersion_cost_breakdown.csv
                                                        (immersion_cost.py --before)
jit_cost                    docs/performance.md         jit_cost.csv (jit_cost.py)
compile_cost                docs/performance.md         compile_cost.csv (compile_cost.py)
readme_cost                 README.md                   immersion_cost_breakdown.csv,
                                                        step_census.csv
readme_speedup              README.md                   work_precision_speedups.csv
readme_headline             README.md                   immersion_cost.csv,
                                                        step_census_accuracy.csv,
                                                        backward_euler_matrix.csv
step_census_log             docs/performance.md         step_census_log.csv
                                                        (step_census.py --log)
step_census_accuracy        docs/performance.md         step_census_accuracy.csv
                                                        (step_census.py --accuracy)
step_census                 docs/performance.md         step_census.csv
                                                        (step_census.py --nodes)
step_levers                 docs/performance.md         step_levers.csv (step_levers.py)
step_levers_mesh            docs/performance.md         step_levers_mesh.csv
                                                        (step_levers.py --mesh)
step_levers_rounding        docs/performance.md         step_levers_rounding.csv
                                                        (step_levers.py --rounding)
spatial_convergence         docs/validation.md          spatial_convergence.json
                                                        (work_precision.py --spatial)
air_entry_limit             docs/decisions.md           air_entry_limit.csv
                                                        (air_entry_limit.py)
membrane_fill               docs/decisions.md           membrane_fill.csv (membrane_fill.py)
wicking_matrix              docs/wicking.md             wicking_matrix.csv
                                                        (wicking_matrix.py)
wicking_cost                docs/wicking.md             wicking_cost.csv (wicking_cost.py)
wicking_backward_euler      docs/wicking.md             wicking_backward_euler.csv
                                                        (wicking_backward_euler.py)
wicking_anchors             docs/wicking.md             wicking_anchors.csv
                                                        (wicking_anchors.py)
stress_invariants           docs/stress_tests.md        stress_matrix.csv, stress_random.csv
                                                        (stress_matrix.py)
backward_euler_matrix       docs/backward_euler.md      backward_euler_matrix.csv
                                                        (backward_euler_matrix.py)
backward_euler_grids        docs/backward_euler.md      backward_euler_matrix.csv
backward_euler_summary      docs/backward_euler.md      backward_euler_matrix.csv
regularisation_fv           docs/regularisation.md      regularisation_fv.csv
                                                        (regularisation.py)
regularisation_cost         docs/regularisation.md      regularisation_cost.csv
                                                        (regularisation.py)
regularisation_sharp        docs/regularisation.md      regularisation_sharp.csv
                                                        (sharp_rounding.py)
==========================  ==========================  =================================

Usage: python benchmarks/make_tables.py            # rewrite the pages
       python benchmarks/make_tables.py --check    # exit 1 if a page is stale
"""

from __future__ import annotations

import argparse
import ast
import collections
import csv
import dataclasses
import json
import pathlib
import sys
from collections.abc import Callable

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results"
DOCS = ROOT / "docs"


def read_csv(path: pathlib.Path) -> list[dict]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


# ---------------------------------------------------------------- immersion_cost.py

_CASE = {"none": "plain MondiCF, DW", "both": "coated MondiCF, DW"}
# the 200-node wall-time targets of the immersion to 10 s (requirements, not results)
_TARGET_S = {"none": 0.5, "both": 1.0}


def _mesh_rows(results: pathlib.Path) -> list[dict]:
    return [r for r in read_csv(results / "immersion_cost.csv") if r["test"] == ""]


def exponent(rows: list[dict], key: str, n_min: int = 100) -> float:
    """Least-squares slope of log(key) against log(nodes) for nodes ≥ n_min."""
    sel = [r for r in rows if int(r["nodes"]) >= n_min]
    return float(np.polyfit(np.log([float(r["nodes"]) for r in sel]),
                            np.log([float(r[key]) for r in sel]), 1)[0])


def immersion_cost_targets(results: pathlib.Path) -> str:
    rows = read_csv(results / "immersion_cost.csv")
    series = {(r["coating"], r["nodes"]): r for r in rows if r["test"] == ""}
    lines = ["| 200 nodes, to 10 s | wall, median of 7 (range) | target | steps (failed) "
             "| max \\|error\\| of mean S_f vs rtol 1e-8 | reference loop before / after |",
             "|---|---|---|---|---|---|"]
    for r in (r for r in rows if r["test"] == "target"):
        s = series.get((r["coating"], r["nodes"]))
        steps = f"{s['steps']} ({s['failed']})" if s else "–"
        lines.append(
            f"| {_CASE[r['coating']]} | **{float(r['wall_median']):.2f} s** "
            f"({float(r['wall_min']):.2f}–{float(r['wall_max']):.2f}) | "
            f"≤ {_TARGET_S[r['coating']]:.1f} s | {steps} | "
            f"{float(r['error_mean_fiber_saturation']):.1e} | "
            f"{float(r['spin_before']):.2f} / {float(r['spin_after']):.2f} s |")
    return "\n".join(lines)


def immersion_cost(results: pathlib.Path) -> str:
    rows = _mesh_rows(results)
    lines = ["| case | nodes (half sheet) | CPU [s] | wall [s] | steps | failed steps | "
             "residual / Jacobian evals | µs per residual | mass balance / absorbed |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(
            f"| {_CASE[r['coating']].split(',')[0]} | {r['nodes']} | "
            f"{float(r['cpu_s']):.3g} | {float(r['wall_s']):.3g} | {r['steps']} | "
            f"{r['failed']} | {r['residuals']} / {r['jacobians']} | "
            f"{float(r['us_per_residual']):.0f} | {float(r['mass_balance']):.1e} |")
    fits = []
    for coating in dict.fromkeys(r["coating"] for r in rows):
        sel = [r for r in rows if r["coating"] == coating]
        fits.append(f"{_CASE[coating].split(',')[0]}: wall ∝ N^{exponent(sel, 'wall_s'):.2f}, "
                    f"CPU ∝ N^{exponent(sel, 'cpu_s'):.2f}, "
                    f"steps ∝ N^{exponent(sel, 'steps'):.2f}")
    lines += ["", "Fitted for N ≥ 100 (least squares in log–log): " + "; ".join(fits) + "."]
    return "\n".join(lines)


_BREAKDOWN_CASES = {"plain": "plain MondiCF immersion", "coated": "coated MondiCF immersion",
                    "curl": "plain curl test (ML4)", "be_plain": "backward Euler, plain"}
_BREAKDOWN_PARTS = ("ida_internals", "residual", "jacobian", "python_overhead")


def _merge_early_decades(text: str, t_from: float = 1e-6) -> str:
    """"1e-12–1e-11 s: 3 (0); ..." with the decades before ``t_from`` merged into one."""
    early, late = [0, 0], []
    for item in text.split("; "):
        decade, counts = item.split(": ")
        steps, failed = counts.rstrip(")").split(" (")
        if float(decade.split("–")[1].rstrip(" s")) <= t_from:
            early[0] += int(steps)
            early[1] += int(failed)
        else:
            late.append(f"{decade.replace('e-0', 'e-').replace('e+0', 'e')}: {counts}")
    head = [f"< {_short_e(t_from, 0)} s: {early[0]} ({early[1]})"] if early[0] else []
    return ", ".join(head + late)


def immersion_cost_breakdown(results: pathlib.Path) -> str:
    """Before/after CPU and the cost per step, side by side (immersion_cost.py --before)."""
    rows = read_csv(results / "immersion_cost_breakdown.csv")
    at = {(r["case"], r["version"]): r for r in rows}

    def us(r, part):
        return f"{float(r[f'{part}_us_per_step']):.0f}"

    lines = ["| case | steps (failed), before → after | CPU before [s] | CPU after [s] | "
             "after/before | CPU µs per step, before → after: total; IDA internals / "
             "residual / Jacobian / Python overhead |", "|---|---|---|---|---|---|"]
    decades = []
    for case, label in _BREAKDOWN_CASES.items():
        if (case, "after") not in at:
            continue
        b, a, ratio = at[case, "before"], at[case, "after"], at[case, "after/before"]
        per = f"{us(b, 'total')} → {us(a, 'total')}"
        if b.get("residual_us_per_step"):
            per += "; " + " / ".join(f"{us(b, p)} → {us(a, p)}" for p in _BREAKDOWN_PARTS)
        lines.append(f"| {label} | {b['steps']} ({b['failed']}) → {a['steps']} ({a['failed']}) "
                     f"| {float(b['cpu_s']):.3f} | {float(a['cpu_s']):.3f} | "
                     f"**{float(ratio['cpu_s']):.2f}** | {per} |")
        if a.get("steps_failed_per_decade"):
            decades.append(f"{label}: {_merge_early_decades(a['steps_failed_per_decade'])}")
    if decades:
        lines += ["", "Steps (failed) per decade of time, after: " + "; ".join(decades) + "."]
    first = [(v, r) for v in ("before", "after")
             if (r := at.get(("first_run", v))) and r.get("compile_cold_cpu_s")]
    if first:
        lines += ["", "First run (import and a 20-node coated immersion to 0.01 s, its own "
                  "process), empty numba cache → cached: " + "; ".join(
                      f"{v} {float(r['compile_cold_cpu_s']):.1f} s CPU "
                      f"({float(r['compile_cold_s']):.1f} s wall) → "
                      f"{float(r['compile_cached_cpu_s']):.1f} s CPU "
                      f"({float(r['compile_cached_s']):.1f} s wall)"
                      for v, r in first) + "."]
    return "\n".join(lines)


def jit_cost(results: pathlib.Path) -> str:
    """A residual and a Jacobian compiled and as plain Python (jit_cost.py)."""
    r = {row["version"]: row for row in read_csv(results / "jit_cost.csv")}
    c, p = r["compiled"], r["python"]
    res_c, res_p = float(c["residual_us_per_call"]), float(p["residual_us_per_call"])
    jac_c, jac_p = float(c["jacobian_us_per_call"]), float(p["jacobian_us_per_call"])
    return (f"At {c['nodes']} nodes (plain immersion, its first {c['steps']} steps to "
            f"{float(c['t_end']):g} s) a residual costs {res_p / 1e3:.2g} ms CPU as plain "
            f"Python and {res_c:.2g} µs compiled ({res_p / res_c:.0f}×), a Jacobian "
            f"{jac_p / 1e3:.2g} ms and {jac_c:.2g} µs ({jac_p / jac_c:.0f}×; "
            "`python benchmarks/jit_cost.py`, `benchmarks/results/jit_cost.csv`).")


def compile_cost(results: pathlib.Path) -> str:
    """numba's first-run compile time, in total and per compiled function, before and
    after (compile_cost.py)."""
    rows = read_csv(results / "compile_cost.csv")
    first = {r["version"]: r for r in rows if r["function"] == "(first run)"}
    total = {r["version"]: r for r in rows if r["function"] == "(all compiled functions)"}
    own = {v: {r["function"]: r for r in rows if r["version"] == v and r["compiles"]
               and not r["function"].startswith("(")} for v in ("before", "after")}
    b, a = first["before"], first["after"]
    lines = [f"First run (import and a 20-node coated immersion to 0.01 s, its own process; "
             f"medians of {b['rounds']} interleaved rounds), empty numba cache → cached: "
             f"before {float(b['cold_cpu_s']):.1f} s CPU → {float(b['cached_cpu_s']):.1f} s, "
             f"after {float(a['cold_cpu_s']):.1f} s CPU → {float(a['cached_cpu_s']):.1f} s "
             f"(cold rounds [s CPU]: before {b['cold_cpu_all_s']}, after "
             f"{a['cold_cpu_all_s']}). Compiling (one more cold run each, the listener's "
             f"sum): before {int(total['before']['functions'])} functions, "
             f"{int(total['before']['compiles'])} compilations, "
             f"{float(total['before']['compile_cpu_s']):.1f} s CPU; after "
             f"{int(total['after']['functions'])} functions, "
             f"{int(total['after']['compiles'])} compilations, "
             f"{float(total['after']['compile_cpu_s']):.1f} s CPU. A function's own compile "
             "CPU excludes its callees'; — : not compiled on its own (inlined into its "
             "callers, or not needed by the run).", "",
             "| compiled function | before: s CPU (compilations) | after: s CPU "
             "(compilations) |", "|---|---|---|"]

    def cell(v, name):
        r = own[v].get(name)
        return f"{float(r['compile_cpu_s']):.2f} ({r['compiles']})" if r else "—"

    names = sorted(set(own["before"]) | set(own["after"]),
                   key=lambda n: -max(float(own[v][n]["compile_cpu_s"]) if n in own[v]
                                      else 0.0 for v in own))
    lines += [f"| `{n}` | {cell('before', n)} | {cell('after', n)} |" for n in names]
    return "\n".join(lines)


def readme_cost(results: pathlib.Path) -> str:
    """README's cost sentence: the breakdown's CPU times and the step census' exponents."""
    at = {(r["case"], r["version"]): r for r in read_csv(results / "immersion_cost_breakdown.csv")}
    rows = [r for r in read_csv(results / "step_census.csv")
            if not r.get("failed") and r["config"] == _SERIES_BASE]
    slopes = [exponent([r for r in rows if r["scene"] == s], "steps", 0) for s in _CENSUS_SCENES]
    nodes = sorted({int(r["nodes"]) for r in rows})
    plain, coated = (float(at[c, "after"]["cpu_s"]) for c in ("plain", "coated"))
    return (f"At 200 nodes a plain immersion to 10 s takes {plain:.2f} s CPU and a coated one "
            f"{coated:.2f} s "
            f"({float(at['plain', 'after/before']['cpu_s']):.2f}× and "
            f"{float(at['coated', 'after/before']['cpu_s']):.2f}× the numpy code's, measured "
            "side by side in one run; [docs/performance.md](docs/performance.md)); "
            f"steps grow ∝ N^{min(slopes):.2f}–{max(slopes):.2f} ({nodes[0]}–{nodes[-1]} nodes).")


def readme_speedup(results: pathlib.Path) -> str:
    """README's headline speed-up: IDA against uniform backward Euler at error 1e-4."""
    sp = [r for r in read_csv(results / "work_precision_speedups.csv")
          if r["baseline"] == "BE uniform" and float(r["error"]) == 1e-4]
    v = []
    for r in sp:
        x = _float(r["speedup_wall"])
        v.append(x if np.isfinite(x) else _float(r["speedup_wall_extrapolated"]))
    span = f"{min(v):.0f}" if f"{min(v):.0f}" == f"{max(v):.0f}" else f"{min(v):.0f}–{max(v):.0f}"
    return (f"IDA is {span}× faster than uniform backward Euler at equal "
            "error 1e-4 (wall time, side by side; docs/validation.md).")


def readme_headline(results: pathlib.Path) -> str:
    """README's headline bounds: conservation over the mesh series, the mean fiber
    saturation's error at the defaults, and backward Euler's dt × scene matrix."""
    mesh = read_csv(results / "immersion_cost.csv")
    balance = max(float(r["mass_balance"]) for r in mesh if r["mass_balance"])
    nodes = max(int(r["nodes"]) for r in mesh)
    acc = {r["scene"]: float(r["max_err_mean_Sf"])
           for r in read_csv(results / "step_census_accuracy.csv")
           if r["config"] == "after" and int(r["nodes"]) == 200}
    be = read_csv(results / "backward_euler_matrix.csv")
    done = sum(r["success"] == "True" for r in be)
    worst = max(int(r["newton_max"]) for r in be if r["success"] == "True")
    within = sum(r["success"] == "True" and int(r["newton_max"]) <= 30 for r in be)
    return (f"Headline numbers: liquid conserved to ≤ {_short_e(balance, 1)} of the absorbed "
            f"volume up to {nodes} nodes; mean fiber saturation within "
            f"{_short_e(acc['plain immersion'], 1)} (plain) / "
            f"{_short_e(acc['coated immersion'], 1)} (coated) of a tight reference at default "
            f"tolerances; backward Euler converges in {done} of the {len(be)} cases of its "
            f"dt × scene matrix (at most {worst} Newton iterations in a step, {within} within "
            "30).")


# ---------------------------------------------------------------- thesis_comparison.py

def _sig(x: float, digits: int = 4) -> str:
    """``x`` to ``digits`` significant digits, positional (0.04100, 0.00002608)."""
    return np.format_float_positional(x, precision=digits, unique=False, fractional=False,
                                      trim="k")


def _pct(x: float, ref: float) -> str:
    return f"{100 * (x / ref - 1):+.2g} %".replace("-", "−")


def thesis_immersion(results: pathlib.Path) -> str:
    r = {k: float(v) for k, v in read_csv(results / "thesis_immersion.csv")[0].items()}
    # what the thesis reports (§6.1, read off its text and figures): ~0.25 and ~0.084 s
    fiber_thesis, onset_thesis = 0.25, 0.084
    fiber, onset = r["plain_fiber_at_0_1s"], r["coated_enters_paper"]
    return "\n".join([
        "| quantity | thesis (as it reports) | mol_paper | difference |",
        "|---|---|---|---|",
        f"| plain MondiCF: pores full | ~0.1 s | mean S_p 0.99 at "
        f"{_sig(r['plain_pores_099'], 2)} s | within reading accuracy |",
        f"| plain MondiCF: mean fiber saturation at 0.1 s | ~{fiber_thesis:g} | "
        f"{fiber:.3f} | {_pct(fiber, fiber_thesis)}, see below |",
        f"| plain MondiCF: fibers full | ~2 s | 0.95 at {_sig(r['plain_fiber_095'], 3)} s, "
        f"0.99 at {_sig(r['plain_fiber_099'], 3)} s | agrees |",
        f"| coated MondiCF: onset of paper-pore saturation | delayed ~{onset_thesis:g} s | "
        f"liquid enters the paper at {_sig(onset, 2)} s | {_pct(onset, onset_thesis)} |",
        f"| coated MondiCF: fiber saturation 50 % / 95 % | – | "
        f"{_sig(r['coated_fiber_050'], 3)} s / {_sig(r['coated_fiber_095'], 3)} s | |"])


def _curl_rows(results: pathlib.Path) -> dict[str, dict]:
    return {r["case"]: r for r in read_csv(results / "curl_comparison.csv")}


def curl_comparison(results: pathlib.Path) -> str:
    r = _curl_rows(results)
    plain, top = r["curl_none"], r["curl_top"]
    # what the thesis reports (§6.2, read off its figures): ~0.02 s and ~0.0165 s
    dose_thesis, entry_thesis = 0.02, 0.0165
    dose, entry = float(plain["dose_absorbed"]), float(top["enters_paper"])

    def k(row, key):
        return f"{float(row[key]):.0f}".replace("-", "−")

    return "\n".join([
        "| quantity | thesis (as it reports) | plain MondiCF | MondiCF coated on top "
        "| difference |",
        "|---|---|---|---|---|",
        f"| dose absorbed | ~{dose_thesis:g} s (plain) | {_sig(dose, 4)} s | "
        f"{_sig(float(top['dose_absorbed']), 3)} s | plain {_pct(dose, dose_thesis)}, "
        "see below |",
        f"| liquid enters the paper | ~{entry_thesis:g} s (coated) | – (wetted directly) | "
        f"{_sig(entry, 3)} s | {entry / entry_thesis:.0f}×, see below |",
        f"| maximum curvature κ_max | coated curls more than plain | {k(plain, 'kappa_max')}"
        f" 1/m at {float(plain['t_kappa_max']):.3g} s | {k(top, 'kappa_max')} 1/m at "
        f"{float(top['t_kappa_max']):.3g} s | agrees qualitatively |",
        f"| κ(1 s), κ(10 s) | – | {k(plain, 'kappa_1s')}, {k(plain, 'kappa_10s')} 1/m | "
        f"{k(top, 'kappa_1s')}, {k(top, 'kappa_10s')} 1/m | |"])


def curl_cost(results: pathlib.Path) -> str:
    r = _curl_rows(results)

    def run(row):
        return (f"{float(row['wall_time']):.2f} s wall, {row['steps']} steps "
                f"({row['failed_steps']} failed)")

    return (f"plain curl test {run(r['curl_none'])}, versus {run(r['top_bath_none'])} for "
            f"the same scene with the top face wet for good; coated {run(r['curl_top'])} "
            f"versus {run(r['top_bath_top'])}.")


def thesis_strain(results: pathlib.Path) -> str:
    rows = read_csv(results / "thesis_strain.csv")
    times = [k for k in rows[0] if k.startswith("strain_")]
    head = " | ".join(f"ε0({k[len('strain_'):-1]} s)" for k in times)
    lines = [f"| paper | coating | {head} |", "|---|---|" + "---|" * len(times)]
    for r in rows:
        lines.append(f"| {r['paper']} | {r['coating']} | "
                     + " | ".join(_sig(float(r[k])) for k in times) + " |")
    return "\n".join(lines)


# ---------------------------------------------------------------- law_comparison.py

_LAWS = {"linear": "linear", "brooks_corey": "Brooks–Corey–Mualem",
         "brooks_corey_burdine": "Brooks–Corey–Burdine",
         "van_genuchten": "van Genuchten–Mualem"}


def _time(x: str, digits: int = 3, t_end: float = 10.0) -> str:
    """A time [s] to ``digits`` significant digits; "> t_end" when it was not reached."""
    v = float(x) if x not in ("", None) else float("nan")
    return _sig(v, digits) if np.isfinite(v) else f"> {t_end:g}"


def law_comparison(results: pathlib.Path) -> str:
    rows = read_csv(results / "law_comparison.csv")
    at = {(r["case"], r["law"]): r for r in rows if r["law"] in _LAWS}
    laws = [law for law in _LAWS if ("immersion_none", law) in at]

    def cells(case, cell):
        return " | ".join(cell(at[(case, law)]) for law in laws)

    def kappa(r):
        return f"{abs(float(r['kappa_max'])):.0f} ({float(r['t_kappa_max']):.3g})"

    spec = [
        ("plain immersion: penetration [s]", "immersion_none",
         lambda r: _time(r["penetration"])),
        ("plain immersion: mean S_p = 0.99 [s]", "immersion_none",
         lambda r: _time(r["pores_099"])),
        ("plain immersion: fibers 95 % [s]", "immersion_none",
         lambda r: _time(r["fiber_95"], 4)),
        ("coated immersion: enters paper [s]", "immersion_both",
         lambda r: _time(r["enters_paper"])),
        ("coated immersion: fibers 50 % / 95 % [s]", "immersion_both",
         lambda r: f"{_time(r['fiber_50'])} / {_time(r['fiber_95'])}"),
        ("coated immersion: penetration [s]", "immersion_both",
         lambda r: _time(r["penetration"])),
        ("plain curl: dose absorbed [s]", "curl_none", lambda r: _time(r["dose_absorbed"], 4)),
        ("plain curl: max \\|κ\\| to 10 s [1/m] (at t [s])", "curl_none", kappa),
        ("top-coated curl: dose absorbed [s]", "curl_top", lambda r: _time(r["dose_absorbed"])),
        ("top-coated curl: max \\|κ\\| to 10 s [1/m] (at t [s])", "curl_top", kappa),
    ]
    lines = ["| quantity | " + " | ".join(_LAWS[law] for law in laws) + " |",
             "|---|" + "---|" * len(laws)]
    lines += [f"| {label} | {cells(case, cell)} |" for label, case, cell in spec]
    lines.append("| plain / coated immersion: IDA steps | " + " | ".join(
        f"{at[('immersion_none', law)]['steps']} / {at[('immersion_both', law)]['steps']}"
        for law in laws) + " |")
    worst = max(abs(float(r["mass_balance"])) for r in at.values())
    lines += ["", f"Mass balance ≤ {worst:.1e} of the absorbed volume in every run of the "
              "table."]
    return "\n".join(lines)


def air_entry(results: pathlib.Path) -> str:
    rows = read_csv(results / "law_comparison.csv")
    refit = {r["law"]: r for r in rows if r["case"] == "air_entry_refit"}
    fixed = [r for r in rows if r["case"] == "air_entry"]
    n_fit = float(refit["vg_rs1rmax"]["n"])   # r_s = r_max: the fit of the comparison

    def times(r):
        return f"{_time(r['penetration'])} / {_time(r['fiber_95'], 4)}"

    def at(n_label, factor):
        return next(r for r in fixed if r["law"] == f"vg_n{n_label}_rs{factor}rmax")

    n_label = f"{n_fit:.3g}"   # law_comparison.py's row label
    factors = [r["law"][len(f"vg_n{n_label}_rs"):-len("rmax")] for r in fixed
               if r["law"].startswith(f"vg_n{n_label}_rs")]
    lines = [f"| r_s / r_max | α, n fixed (n = {n_fit:.4g}): penetration / fibers 95 % [s] | "
             "n = 1.5: penetration / fibers 95 % [s] | α, n refitted: n, fit rms, "
             "penetration / fibers 95 % [s] |", "|---|---|---|---|"]
    for f in factors:
        r = refit.get(f"vg_rs{f}rmax")
        fit = (f"{_sig(float(r['n']), 4)}, {float(r['fit_rms']):.3f}, {times(r)}" if r else
               "– (S < 1 up to r_max cannot be matched)")
        label = "1 (default)" if f == "1" else f
        lines.append(f"| {label} | {times(at(n_label, f))} | {times(at('1.5', f))} | {fit} |")
    # the table sits in a list item: indented, and so is the closing marker
    return "\n" + "\n".join("  " + line for line in lines) + "\n  "


# ---------------------------------------------------------------- work_precision.py

_WP_SCENES = ("plain immersion", "coated immersion", "curl test")


def _float(x) -> float:
    return float(x) if x not in ("", None) else float("nan")


def _two(x: float) -> str:
    """Two significant digits, no exponent (0.048, 5.7, 51, 133 → 130)."""
    return f"{x:.2g}" if x < 10 else f"{float(f'{x:.2g}'):.0f}"


def _best_error(runs: list[dict], scene: str, method: str) -> float:
    errs = [_float(r["err_fiber"]) for r in runs if r["scene"] == scene
            and r["method"] == method and r["role"] == "run" and r["status"] == "ok"]
    return min(errs) if errs else float("nan")


def work_precision(results: pathlib.Path) -> str:
    sp = read_csv(results / "work_precision_speedups.csv")
    runs = read_csv(results / "work_precision.csv")
    at = {(r["scene"], float(r["error"]), r["baseline"]): r for r in sp}

    def wall(x: float) -> str:
        return f"{_two(x)} s"

    def be(scene, error, baseline):
        r = at[(scene, error, baseline)]
        if np.isfinite(_float(r["be_wall"])):
            return wall(_float(r["be_wall"])), f"{_two(_float(r['speedup_wall']))}×"
        ext = _float(r["be_wall_extrapolated"])
        best = _best_error(runs, scene, baseline)
        if np.isfinite(ext):
            return (f"not reached (best {best:.1e}); extrapolated {wall(ext)}",
                    f"~{_two(_float(r['speedup_wall_extrapolated']))}×")
        if best <= error and np.isfinite(_float(r["be_wall_cheapest"])):
            # reached, but the wall times along the curve (a loaded machine) do not
            # bracket the error: the cheapest run that reaches it
            return (f"{wall(_float(r['be_wall_cheapest']))} (cheapest run reaching it)",
                    f"{_two(_float(r['speedup_cheapest_wall']))}×")
        return f"not reached (best {best:.1e})", "–"

    lines = ["| scene | error | IDA | uniform BE | speed-up | geometric BE | speed-up |",
             "|---|---|---|---|---|---|---|"]
    for scene in _WP_SCENES:
        for error in (1e-3, 1e-4):
            if (scene, error, "BE uniform") not in at:
                continue
            r = at[(scene, error, "BE uniform")]
            ida = wall(_float(r["ida_wall"]))
            if r["note"].startswith("IDA: cheapest"):
                ida += " (cheapest run)"
            uni, uni_x = be(scene, error, "BE uniform")
            geo, geo_x = be(scene, error, "BE geometric")
            lines.append(f"| {scene} | {error:.0e} | {ida} | {uni} | {uni_x} | {geo} | "
                         f"{geo_x} |")
    # the reference against the next looser one (IDA at rtol 1e-9)
    check = {r["scene"]: _float(r["err_fiber"]) for r in runs
             if r["method"] == "IDA" and r["role"] == "run" and r["status"] == "ok"
             and r["settings"].startswith("rtol=1e-09")}
    ref = {r["scene"]: r["settings"].split()[0][len("rtol="):] for r in runs
           if r["role"] == "reference" and r["status"] == "ok"}
    lines += ["", "Reference: IDA at rtol " + ", ".join(
        f"{ref[sc]} ({sc})" for sc in _WP_SCENES if sc in ref)
        + "; IDA at rtol 1e-9 differs from it by " + ", ".join(
        f"{check[sc]:.1e} ({sc})" for sc in _WP_SCENES if sc in check) + "."]
    return "\n".join(lines)


def work_precision_uniform(results: pathlib.Path) -> str:
    """Uniform backward Euler at every step size run: error and wall time per scene."""
    runs = [r for r in read_csv(results / "work_precision.csv")
            if r["method"] == "BE uniform" and r["role"] == "run"]
    scenes = [s for s in _WP_SCENES if any(r["scene"] == s for r in runs)]
    dts = sorted({float(r["settings"].split("=")[1]) for r in runs}, reverse=True)
    cell = {(r["scene"], float(r["settings"].split("=")[1])): r for r in runs}

    def text(r):
        if r is None:
            return "–"
        if r["status"] == "skipped":
            return f"skipped (predicted {_float(r['predicted_wall_time']):.0f} s)"
        if r["status"] != "ok":
            return f"{r['status']} at t = {_float(r['t_reached']):.3g} s"
        return f"{_float(r['err_fiber']):.1e} / {_two(_float(r['wall_time']))} s"

    lines = ["| Δt [s] | " + " | ".join(f"{s}: error / wall" for s in scenes) + " |",
             "|---|" + "---|" * len(scenes)]
    for dt in dts:
        lines.append(f"| {dt:g} | " + " | ".join(text(cell.get((s, dt))) for s in scenes)
                     + " |")
    return "\n".join(lines)


# ---------------------------------------------------------------- long_curl.py

def _long_curl_rows(results: pathlib.Path) -> dict[tuple[str, str], dict]:
    """(law, coated) → the run that finished (the last one of each pair)."""
    out = {}
    for r in read_csv(results / "long_curl.csv"):
        out.setdefault((r["law"], r["coated"]), []).append(r)
    return {k: v[-1] for k, v in out.items()}


def long_curl(results: pathlib.Path) -> str:
    at = _long_curl_rows(results)
    laws = [law for law in _LAWS if (law, "none") in at]

    def k(x) -> str:
        return f"{abs(_float(x)):.1f}"

    def note(r):
        return "" if _float(r["rtol"]) == 1e-4 else f" (rtol {_float(r['rtol']):g})"

    lines = ["| law | plain: max \\|κ\\| [1/m] (at t [s]) | top-coated: \\|κ\\| at 10 / 100 / "
             "300 s [1/m] | steps plain / top-coated |", "|---|---|---|---|"]
    for law in laws:
        p, c = at[(law, "none")], at[(law, "top")]
        lines.append(f"| {_LAWS[law]} | {k(p['kappa_max'])} ({_float(p['t_kappa_max']):.3g})"
                     f"{note(p)} | {k(c['kappa_10s'])} / {k(c['kappa_100s'])} / "
                     f"{k(c['kappa_end'])}{note(c)} | {p['steps']} / {c['steps']} |")
    refused = [f"{_LAWS[r['law']]} {'plain' if r['coated'] == 'none' else 'top-coated'}"
               for r in read_csv(results / "long_curl.csv") if r["status"] != "ok"]
    smoothing = {r["kink_smoothing"] for r in at.values()}
    lines += ["", f"kink_smoothing {', '.join(sorted(smoothing))}; runs refused at the "
              f"default rtol 1e-4 and repeated at 1e-5: {', '.join(refused) or 'none'}."]
    return "\n".join(lines)


def curl_top_now(results: pathlib.Path) -> str:
    """The plain and top-coated curl tests at the default kink_smoothing
    (curl_comparison.csv)."""
    r = _curl_rows(results)
    plain, top = r["curl_none"], r["curl_top"]

    def k(row):
        return f"{float(row['kappa_10s']):.2f}".replace("-", "−")

    return (f"At the default kink_smoothing 0.03 (`benchmarks/curl_comparison.py`, ML4, "
            f"200 nodes, IDA defaults, to 10 s), plain / top-coated curl test: κ(10 s) = "
            f"{k(plain)} / {k(top)} 1/m, dose absorbed at "
            f"{float(plain['dose_absorbed']):.6f} / {float(top['dose_absorbed']):.5f} s, "
            f"{plain['steps']} ({plain['failed_steps']}) / {top['steps']} "
            f"({top['failed_steps']}) steps (failed).")


# ---------------------------------------------------------------- step_census.py

# step_census_accuracy.csv's configurations (benchmarks/step_census.py's CONFIGS) → the
# setting, against the defaults ("after"). The table's rows, in this order.
_CENSUS_SETTINGS = {
    "after": "defaults",
    "theta atol 1e-5": "θ atol × 10 (the candidate)",
    "theta atol 1e-5 + newton 3": "θ atol × 10 and 3 Newton iterations",
    "theta atol 1e-4": "θ atol × 100",
    "newton 3": "3 Newton iterations alone",
    "newton 2": "2 Newton iterations",
    "fiber atol 3e-6": "fiber atol × 3",
    "fiber atol 1e-5": "fiber atol × 10",
    "theta atol 1e-5 + newton 3 + fiber atol 3e-6": "θ atol × 10, 3 Newton iterations, "
                                                    "fiber atol × 3",
    "theta atol 1e-5 + newton 3 + step kept below 1.5x": "θ atol × 10, 3 Newton iterations, "
                                                         "step kept unless it may grow 1.5×",
    "deficit atol 1e-5": "deficit atol × 10 (pore deficits and fibers' distances to full)",
    "deficit atol 3e-7": "deficit atol / 3",
    "absorbed atol 1e-4": "absorbed-volume atol × 100",
    "step kept below 1.5x": "step kept unless it may grow 1.5× "
                            "(`IDASetEtaFixedStepBounds(1, 1.5)`, default 2)",
    "nonlin coef 0.1": "nonlinear convergence coefficient 0.1 (`IDASetNonlinConvCoef`, "
                       "default 0.33)",
    "nonlin coef 0.5": "nonlinear convergence coefficient 0.5",
    "max order 4": "max order 4",
    "max order 3": "max order 3",
}
# the mesh series of step_census.csv: the defaults against the candidate θ × 10
_SERIES_BASE, _SERIES_CANDIDATE = "after", "theta atol 1e-5"
_CENSUS_SCENES = ("plain immersion", "coated immersion", "plain curl")
_CENSUS_COLUMNS = {"plain immersion": "plain immersion", "coated immersion":
                   "coated immersion", "plain curl": "plain curl test"}
# the rows of the census table: the decades of step_census_log.csv, the first three
# and the last two merged (few steps each)
_CENSUS_DECADES = ((1e-9, 1e-6), (1e-6, 1e-5), (1e-5, 1e-4), (1e-4, 1e-3), (1e-3, 1e-2),
                   (1e-2, 1e-1), (1e-1, 10.0))
# the bounds tests/integrate/test_error_weights.py holds the defaults to: every quantity
# of interest within 0.1 % of the tight reference, the mean fiber saturation within 1e-4
_QOI_BOUND, _SF_BOUND = 1e-3, 1e-4


def _short_e(x: float, decimals: int = 1) -> str:
    """``decimals`` decimals in the mantissa, a short exponent (9.2e-5, 1e-4)."""
    m, e = f"{x:.{decimals}e}".split("e")
    return f"{m}e{int(e)}"


def _decade(x: float) -> str:
    """A decade's edge [s]: 1e-9 … 1e-1, then 10."""
    return f"{x:g}" if x >= 1 else _short_e(x, 0)


def _census_count(text: str) -> collections.Counter:
    """A culprit count of the log ("{'deficit': 156, 'θ': 32}")."""
    return collections.Counter(ast.literal_eval(text))


def step_census_log(results: pathlib.Path) -> str:
    """Per decade of time: the step attempts of the plain immersion and what set them."""
    rows = [r for r in read_csv(results / "step_census_log.csv")
            if r["scene"] == "plain immersion"]
    lines = ["| time decade [s] | accepted | error-test / convergence failures | mean order "
             "| median h/t | unknown setting the error (accepted steps) |",
             "|---|---|---|---|---|---|"]
    for lo, hi in _CENSUS_DECADES:
        sel = [r for r in rows if lo * (1 - 1e-9) <= float(r["t_from"])
               and float(r["t_to"]) <= hi * (1 + 1e-9)]
        if not sel:
            continue
        acc = [int(r["accepted"]) for r in sel]
        # the mean order over the merged decades' accepted steps; their medians of h/t
        # do not merge: the range
        order = sum(a * float(r["mean_order"]) for a, r in zip(acc, sel, strict=True))
        h = [float(r["median_h_over_t"]) for r in sel]
        h_text = _two(h[0]) if len(h) == 1 else f"{_two(min(h))}–{_two(max(h))}"
        limit = sum((_census_count(r["accepted_limited_by"]) for r in sel),
                    collections.Counter())
        who = ", ".join(f"{'unread' if k == '?' else k} {n}" for k, n in limit.most_common())
        lines.append(
            f"| {_decade(lo)} … {_decade(hi)} | {sum(acc)} | "
            f"{sum(int(r['error_test_fails']) for r in sel)} / "
            f"{sum(int(r['conv_fails']) for r in sel)} | {order / sum(acc):.1f} | "
            f"{h_text} | {who} |")
    lines += ["", "unread: an attempt that left no corrected state to compare with its "
              "predictor."]
    return "\n".join(lines)


def step_census_accuracy(results: pathlib.Path) -> str:
    """What each setting buys: steps, residual calls and the errors, per scene."""
    rows = read_csv(results / "step_census_accuracy.csv")
    at = {(r["config"], r["scene"]): r for r in rows}
    configs = [c for c in _CENSUS_SETTINGS if any(c == r["config"] for r in rows)]
    configs += [c for c in dict.fromkeys(r["config"] for r in rows) if c not in configs]

    def bold(text, over):
        return f"**{text}**" if over else text

    def rel(r):
        if r is None:
            return "–"
        v = 100 * abs(float(r["worst_rel"]))
        digits = min(3, 1 - int(np.floor(np.log10(v)))) if v > 0 else 3
        return bold(f"{v:.{digits}f}", v > 100 * _QOI_BOUND)

    def sf(r):
        return "–" if r is None else bold(_short_e(float(r["max_err_mean_Sf"])),
                                          float(r["max_err_mean_Sf"]) > _SF_BOUND)

    lines = ["| setting | " + " | ".join(_CENSUS_COLUMNS[s] for s in _CENSUS_SCENES)
             + " | worst quantity; max \\|ΔS_f\\| (plain / coated / curl) |",
             "|---|" + "---|" * (len(_CENSUS_SCENES) + 1)]
    for c in configs:
        cells = [at.get((c, s)) for s in _CENSUS_SCENES]
        runs = " | ".join("refused" if r is None else
                          f"{r['steps']} ({r['failed']}), {r['residuals']}" for r in cells)
        lines.append(f"| {_CENSUS_SETTINGS.get(c, c)} | {runs} | "
                     f"{' / '.join(rel(r) for r in cells)} %; "
                     f"{' / '.join(sf(r) for r in cells)} |")
    lines += ["", f"Bold: beyond the bounds the defaults are tested to ({100 * _QOI_BOUND:g} % "
              f"in every quantity, {_short_e(_SF_BOUND, 0)} in the mean fiber saturation)."]
    return "\n".join(lines)


def step_census(results: pathlib.Path) -> str:
    """The mesh series: defaults → θ × 10 (:data:`_SERIES_CANDIDATE`), steps, residuals,
    CPU."""
    rows = [r for r in read_csv(results / "step_census.csv") if not r.get("failed")]
    at = {(r["config"], r["scene"], int(r["nodes"])): r for r in rows}
    nodes = sorted({int(r["nodes"]) for r in rows})

    def cell(scene, n, first):
        b, a = at[(_SERIES_BASE, scene, n)], at[(_SERIES_CANDIDATE, scene, n)]

        def failed(r):
            return int(r["error_test_fails"]) + int(r["conv_fails"])

        cpu = float(a["cpu_s"]) / float(b["cpu_s"])
        return (f"{b['steps']} ({failed(b)}) → {a['steps']} ({failed(a)}); "
                f"{b['residuals']} → {a['residuals']}; {'CPU ' if first else ''}× {cpu:.2f}")

    lines = ["| nodes | " + " | ".join(_CENSUS_COLUMNS[s] for s in _CENSUS_SCENES) + " |",
             "|---|" + "---|" * len(_CENSUS_SCENES)]
    for i, n in enumerate(nodes):
        lines.append(f"| {n} | " + " | ".join(cell(s, n, i == j == 0)
                                              for j, s in enumerate(_CENSUS_SCENES)) + " |")
    fits = []
    for key, what in (("steps", "steps"), ("residuals", "residual calls"), ("cpu_s", "CPU")):
        per = []
        for s in _CENSUS_SCENES:
            b, a = ([r for r in rows if r["scene"] == s and r["config"] == c]
                    for c in (_SERIES_BASE, _SERIES_CANDIDATE))
            per.append(f"N^{exponent(b, key, nodes[0]):.2f} → N^{exponent(a, key, nodes[0]):.2f}")
        fits.append(f"{what} {', '.join(per)}")
    lines += ["", f"Fitted over {nodes[0]}–{nodes[-1]} nodes (least squares in log–log), "
              f"defaults → θ × 10, plain / coated / curl: {'; '.join(fits)}."]
    return "\n".join(lines)


# ---------------------------------------------------------------- extremes.py

def extremes(results: pathlib.Path) -> str:
    sys.path.insert(0, str(HERE))
    import extremes as E  # benchmarks/extremes.py: its renderer, so there is one

    rows = E.read_csv(results / "extremes.csv")
    if any("step_ratio" not in r for r in rows):
        E.add_ratios(rows)
    return E.markdown(rows)


# ---------------------------------------------------------------- stress_matrix.py

def stress_matrix(results: pathlib.Path) -> str:
    sys.path.insert(0, str(HERE))
    import stress_matrix as S  # benchmarks/stress_matrix.py: its renderer

    rows = S._read(results / "stress_matrix.csv")
    random_rows = S._read(results / "stress_random.csv")
    seconds = json.loads((results / "stress_seconds.json").read_text())
    text = S.markdown(rows, random_rows, seconds)
    # its output carries its own markers: keep what lies between them
    return text[len(S.BEGIN):len(text) - len(S.END)]


# ---------------------------------------------------------------- sensitivity_audit.py

def sensitivity_audit(results: pathlib.Path) -> str:
    """Pins outside their tolerance per parameter × 1.003."""
    rows = read_csv(results / "sensitivity_audit.csv")
    out = ["| parameter (× 1.003) | value | pins outside tolerance | (scene, law) runs with "
           "one | smallest / largest relative change |", "|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| `{r['parameter']}` | {r['value']} | {r['pins_broken']} of "
                   f"{r['pins_checked']} | {r['scenes_broken']} | {r['smallest_change']} / "
                   f"{r['largest_change']} |")
    worst = min(rows, key=lambda r: (int(r["scenes_broken"]), int(r["pins_broken"])))
    out.append("")
    out.append(f"Fewest: `{worst['parameter']}`, {worst['pins_broken']} pins in "
               f"{worst['scenes_broken']} runs.")
    return "\n".join(out)


def pins(results: pathlib.Path) -> str:
    """The pinned values, their tolerance, floor and mesh error."""
    rows = read_csv(results / "pins.csv")
    out = ["| scene | law | quantity | pinned (40 nodes) | tolerance | rtol 1e-7 → 1e-9 | "
           "160 nodes | mesh error of the pin |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ref = f" (closed form {_sig(float(r['closed_form']), 6)})" if r["closed_form"] else ""
        out.append(f"| {r['scene']} | {r['law'].replace('_', ' ')} | {r['quantity']} | "
                   f"{_sig(float(r['pinned']), 7)}{ref} | {r['tolerance']} | "
                   f"{r['rtol_1e9_change']} | {_sig(float(r['fine_mesh_value']), 7)} | "
                   f"{r['mesh_error']} |")
    return "\n".join(out)


# ---------------------------------------------------------------- work_precision.py --spatial

def spatial_convergence(results: pathlib.Path) -> str:
    """The mesh series of the plain immersion at rtol 1e-7 and its fitted orders."""
    doc = json.loads((results / "spatial_convergence.json").read_text())
    rows = [r for r in doc["rows"] if r["status"] == "ok"]
    tight = [r for r in rows if r["tolerance"] == "tight"]
    summary = doc["summary"]
    finest = summary["tight"]["finest"]
    out = ["| nodes | t50 [s] | t95 [s] | S_f(1 s) | error t50 | error t95 | "
           "error S_f(1 s) | steps | mass balance / absorbed |",
           "|---|---|---|---|---|---|---|---|---|"]
    for r in tight:
        errs = ("–", "–", "– (reference)") if r["nodes"] == finest else (
            f"{r['rel_err_t50']:.2e}", f"{r['rel_err_t95']:.2e}", f"{r['err_fiber_1s']:.2e}")
        out.append(f"| {r['nodes']} | {r['t50']:.7f} | {r['t95']:.7f} | {r['fiber_1s']:.8f} | "
                   f"{' | '.join(errs)} | {r['steps']} | {r['mass_balance']:.1e} |")
    keys = (("rel_err_t50", "t50"), ("rel_err_t95", "t95"), ("err_fiber_1s", "S_f(1 s)"))
    s = summary["tight"]

    def orders(kind):
        return ", ".join(f"{name} {s[key][kind]:.2f}" for key, name in keys)

    successive = "; ".join(f"{name} " + " → ".join(f"{x:.1f}" for x in s[key]["successive"])
                           for key, name in keys)
    out.append("")
    out.append(f"Errors relative (times) and absolute (S_f) against {finest} nodes. Fitted "
               f"orders, {tight[0]['nodes']} → {tight[-2]['nodes']} nodes: {orders('all')}; "
               f"for N ≥ 100: {orders('N>=100')}. Successive orders (no mesh taken as the "
               f"truth): {successive}.")
    d = summary.get("default")
    if d:
        out.append(f"At the default tolerance, N ≥ 100: wall ∝ N^{d['wall_exponent_N>=100']:.2f}"
                   f", steps ∝ N^{d['steps_exponent_N>=100']:.2f} (wall times of a shared "
                   "machine).")
    return "\n".join(out)


# ---------------------------------------------------------------- backward_euler_matrix.py

_BE_SCENES = {"BC immersion": "Brooks–Corey immersion", "VG immersion": "van Genuchten immersion"}
_BE_LIMIT = 30   # the goal: at most this many Newton iterations in any step solve


def _be_rows(results: pathlib.Path) -> list[dict]:
    return read_csv(results / "backward_euler_matrix.csv")


def _be_dt(dt: float) -> str:
    """A step [s] as the docs write it: 1e-6 … 1e-2, then 0.1, 1, 10."""
    return f"{dt:g}" if dt >= 0.1 else f"{dt:.0e}".replace("e-0", "e-")


def _be_case(r: dict) -> str:
    """A case of the matrix in words (scene, mesh, step or grid)."""
    grid = (f"Δt = {_be_dt(float(r['dt']))} s" if float(r["growth"]) == 1.0
            else f"growth {float(r['growth']):g}")
    return f"{_BE_SCENES.get(r['scene'], r['scene'])}, Mesh({r['nodes']}), {grid}"


def _be_cell(r: dict) -> str:
    """mean/max Newton iterations per step solve (bold above the goal, F: failed)."""
    if r["success"] != "True":
        return "**F**"
    cell = f"{float(r['newton_mean']):.0f}/{r['newton_max']}"
    return f"**{cell}**" if int(r["newton_max"]) > _BE_LIMIT else cell


def backward_euler_matrix(results: pathlib.Path) -> str:
    """Uniform steps: per scene and Δt, mean/max Newton iterations per step solve on
    each mesh, and the summed wall time of those runs."""
    rows = [r for r in _be_rows(results) if float(r["growth"]) == 1.0]
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    dts = sorted({float(r["dt"]) for r in rows})
    meshes = sorted({int(r["nodes"]) for r in rows})
    out = ["| scene | " + " | ".join(f"Δt = {_be_dt(dt)} s" for dt in dts) + " |",
           "|---" * (len(dts) + 1) + "|"]
    for scene in scenes:
        cells = []
        for dt in dts:
            sel = {int(r["nodes"]): r for r in rows
                   if r["scene"] == scene and float(r["dt"]) == dt}
            wall = sum(float(sel[n]["wall"]) for n in meshes if n in sel)
            cells.append(" · ".join(_be_cell(sel[n]) if n in sel else "–" for n in meshes)
                         + f" ({wall:.1f} s)")
        out.append(f"| {_BE_SCENES.get(scene, scene)} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def backward_euler_grids(results: pathlib.Path) -> str:
    """Geometric grids: steps, mean/max Newton iterations per step solve, wall time."""
    rows = [r for r in _be_rows(results) if float(r["growth"]) > 1.0]
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    growths = sorted({float(r["growth"]) for r in rows})
    first = rows[0]
    out = [f"| scene (Mesh({first['nodes']}), dt₀ = {_be_dt(float(first['dt']))} s, dt_max = 10 s, "
           f"to {float(first['t_end']):g} s) | "
           + " | ".join(f"growth {g:g}" for g in growths) + " |",
           "|---" * (len(growths) + 1) + "|"]
    for scene in scenes:
        cells = []
        for g in growths:
            r = next(r for r in rows if r["scene"] == scene and float(r["growth"]) == g)
            cells.append(f"{r['steps']} steps, {float(r['newton_mean']):.1f}/"
                         f"{r['newton_max']}{'' if r['success'] == 'True' else ' (fails)'}, "
                         f"{float(r['wall']):.1f} s")
        out.append(f"| {_BE_SCENES.get(scene, scene)} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def backward_euler_summary(results: pathlib.Path) -> str:
    """The whole matrix in numbers: completion, the worst step, the means and counts."""
    rows = _be_rows(results)
    ok = [r for r in rows if r["success"] == "True"]
    worst = max(ok, key=lambda r: int(r["newton_max"]))
    above = [r for r in ok if int(r["newton_max"]) > _BE_LIMIT]
    steps = sum(int(r["steps"]) for r in ok)
    weighted = sum(float(r["newton_mean"]) * int(r["steps"]) for r in ok) / steps
    mass = [float(r["mass_balance_rel"]) for r in ok]
    heavy = max(ok, key=lambda r: float(r["mass_balance_rel"]))
    resid = max(ok, key=lambda r: float(r["residual_max"]))
    above_text = ("; ".join(f"{_be_case(r)}: {r['newton_max']}" for r in above)
                  if above else "none")
    out = ["| quantity | value |", "|---|---|",
           f"| cases complete | {len(ok)} / {len(rows)} |",
           f"| cases with every step ≤ {_BE_LIMIT} Newton iterations | "
           f"{len(ok) - len(above)} / {len(rows)} |",
           f"| cases above {_BE_LIMIT} | {above_text} |",
           f"| worst step (iterations) | {worst['newton_max']} ({_be_case(worst)}) |",
           "| mean of the per-case mean iterations per step solve | "
           f"{np.mean([float(r['newton_mean']) for r in ok]):.3f} |",
           f"| step-weighted mean (per-case means weighted by steps) | {weighted:.3f} |",
           "| solves that needed the continuation | "
           f"{sum(int(r['continuations']) for r in ok):,} |".replace(",", " "),
           "| line-search halvings | "
           f"{sum(int(r['line_search']) for r in ok):,} |".replace(",", " "),
           "| steps accepted on a stall rule | "
           f"{sum(int(r['stagnations']) for r in ok):,} |".replace(",", " "),
           f"| largest mass-balance error (of the absorbed volume) | "
           f"{_short_e(max(mass), 1)} ({_be_case(heavy)}) |",
           f"| median mass-balance error | {_short_e(float(np.median(mass)), 1)} |",
           f"| largest accepted ‖F‖ | {_short_e(float(resid['residual_max']), 1)} "
           f"({_be_case(resid)}) |",
           f"| steps (summed) | {steps:,} |".replace(",", " "),
           f"| summed wall time of the {len(rows)} `simulate` calls | "
           f"{sum(float(r['wall']) for r in rows):.1f} s |"]
    return "\n".join(out)


# ---------------------------------------------------------------- calibration_realism.py

def calibration_realism(results: pathlib.Path) -> str:
    """The 10-seed summaries of each data variant."""
    rows = [r for r in read_csv(results / "calibration_realism.csv") if r["seed"] == "summary"]
    out = ["| data made by | mean error of D | scatter of D (10 seeds) | mean reported σ | "
           "error within 2σ | rms misfit / noise |", "|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r['variant']} | {float(r['mean_error']):+.2%} | "
                   f"{float(r['scatter']):.2%} | {float(r['mean_sigma']):.2%} | "
                   f"{r['within_2_sigma']} of {r['seeds']} | {r['rms_over_noise']} |")
    return "\n".join(out)


# ------------------------------------------- decisions.md: air_entry_limit.py, membrane_fill.py

def air_entry_limit(results: pathlib.Path) -> str:
    """Van Genuchten's air entry h_s → 0: the uptake at 0.01 and 0.1 s [µm = 1e-6 m³/m²]
    (air_entry_limit.py)."""
    from mol_paper import presets as P  # the sheet's pore volume: "full"

    rows = read_csv(results / "air_entry_limit.csv")
    full = P.MONDI_CF.porosity * P.MONDI_CF.thickness
    at = {(float(r["n"]), float(r["h_s_over_pc_min"])): r for r in rows}
    ns = sorted({n for n, _ in at})
    fractions = sorted({f for _, f in at if f > 0}, reverse=True) + [0.0]
    times = ("0.01", "0.1")

    def uptake(n, f, t):
        return float(at[n, f][f"absorbed_{t}s"])

    def cell(n, f, t):
        if (n, f) not in at:
            return "—"
        v = uptake(n, f, t)
        return _sig(1e6 * v, 6) + (" (full)" if v >= full else "")

    def label(f):
        return "1 (r_max)" if f == 1.0 else "none" if f == 0.0 else _short_e(f, 0)

    out = ["| h_s / pc_min | " + " | ".join(f"n = {n:g}, {t} s" for n in ns for t in times)
           + " |", "|---|" + "---|" * (len(ns) * len(times))]
    for f in fractions:
        out.append(f"| {label(f)} | " + " | ".join(cell(n, f, t) for n in ns for t in times)
                   + " |")

    def fall(n, f0, f1):
        return " / ".join(f"{100 * (1 - uptake(n, f1, t) / uptake(n, f0, t)):.2g} %"
                          for t in times)

    def off(n, f):
        return " / ".join(_short_e(abs(uptake(n, f, t) / uptake(n, 0.0, t) - 1), 1)
                          for t in times)

    small = min(f for f in fractions if f > 0)
    pc_min = float(at[ns[0], 1.0]["h_s_Pa"])
    notes = [f"pc_min = 2γcosθ/r_max = {pc_min / 1e3:.1f} kPa."]
    for n in ns:
        if (n, 0.0) in at:
            same = all(uptake(n, small, t) == uptake(n, 0.0, t) for t in times)
            notes.append(f"n = {n:g}: at h_s = 1e-3 pc_min the uptake is {off(n, 1e-3)} "
                         f"(0.01 / 0.1 s, relative) from its limit without air entry; at "
                         f"{_short_e(small, 0)} pc_min "
                         + ("identical to it (the air entry raised to the floor)."
                            if same else f"{off(n, small)} from it."))
        else:
            notes.append(f"n = {n:g}: from 1e-3 to 1e-4 pc_min the uptake falls by "
                         f"{fall(n, 1e-3, 1e-4)} (0.01 / 0.1 s), from 1e-4 to "
                         f"{_short_e(small, 0)} pc_min by {fall(n, 1e-4, small)}.")
    return "\n".join(out + ["", " ".join(notes)])


_MEMBRANE_MEDIA = {"mondi": "MondiCF-like", "membrane": "membrane", "hf135": "HF135"}


def _membrane_solver(name: str) -> tuple[int, float, str]:
    """Sort key and label of membrane_fill.py's integrator names."""
    if name == "ida":
        return 0, 0.0, "IDA"
    if name == "ida6":
        return 1, 0.0, "IDA rtol 1e-6"
    dt = float(name[2:])
    return 2, dt, f"BE Δt {dt:g} s" if dt >= 1e-2 else f"BE Δt {_short_e(dt, 0)} s"


def membrane_fill(results: pathlib.Path) -> str:
    """Van Genuchten sheets without (or with a tiny) air entry, from dry until ≥ 10× the
    filling time: per medium, integrator and mesh, over its laws (membrane_fill.py)."""
    rows = read_csv(results / "membrane_fill.csv")
    groups: dict = collections.defaultdict(list)
    for r in rows:
        groups[r["medium"], r["solver"], int(r["nodes"])].append(r)
    media = list(_MEMBRANE_MEDIA)
    keys = sorted(groups, key=lambda k: (media.index(k[0]), _membrane_solver(k[1])[:2], k[2]))
    out = ["| medium | integrator | nodes | finished | steps, median (max) | failed steps, "
           "max | wall [s], median | Newton iterations in a step, max | mass balance / "
           "uptake, max |", "|---|---|---|---|---|---|---|---|---|"]
    for k in keys:
        ok = [r for r in groups[k] if r["ok"] == "True"]
        head = f"| {_MEMBRANE_MEDIA[k[0]]} | {_membrane_solver(k[1])[2]} | {k[2]} | " \
               f"{len(ok)}/{len(groups[k])} | "
        if not ok:
            out.append(head + "– | – | – | – | – |")
            continue
        steps = [int(r["steps"]) for r in ok]
        newton = [int(r["newton_max"]) for r in ok if r["newton_max"]]
        out.append(head + f"{np.median(steps):.0f} ({max(steps)}) | "
                   f"{max(int(r['failed']) for r in ok)} | "
                   f"{np.median([float(r['wall_s']) for r in ok]):.2g} | "
                   f"{max(newton) if newton else '–'} | "
                   f"{_short_e(max(float(r['mass_balance']) for r in ok), 1)} |")
    ok = [r for r in rows if r["ok"] == "True"]
    s_min = min(float(r["s_min"]) for r in ok)
    s_max = max(float(r["s_max"]) for r in ok)
    ends = min(float(r["ends_after_fill"]) for r in ok)
    out += ["", f"In all: {len(ok)} of {len(rows)} cases finished; reported pore saturations "
            f"in [{s_min:g}, {s_max:g}]; every run ends ≥ {ends:.1f}× after the sheet is "
            "full (mean S_p ≥ 0.999)."]
    return "\n".join(out)

# ---------------------------------------------------------------- wicking (docs/wicking.md)

def _se(x: float, decimals: int = 1) -> str:
    """Signed, a short exponent and a true minus: +6.5e-3, −2.3e-3."""
    m, e = f"{x:+.{decimals}e}".split("e")
    return f"{m.replace('-', '−')}e{int(e)}"


def _length(x: str) -> str:
    return f"{100 * float(x):g} cm"


def _matrix_cell(r: dict, solver: str) -> str:
    if r["ok"] != "True":
        reason = " ".join(r["error"].split())
        reason = reason if len(reason) <= 90 else reason[:87] + "…"
        return f"✗ {float(r['t_failed_s']):.6g} s: {reason.replace('|', '/')}"
    sf = f"{float(r['max_fiber_saturation']):.4f}" if r["max_fiber_saturation"] else "–"
    cell = f"✓ {sf}, {r['steps']}"
    if solver == "BE" and r["newton_max"]:
        cell += f", ≤ {r['newton_max']} Newton"
    cell += f", {_two(float(r['wall_s']))} s"
    restarts = int(r["restarts"] or 0)
    if restarts:
        cell += f", {restarts} restart{'s' if restarts > 1 else ''}"
    return cell


def _matrix_summary(rows: list[dict], solver: str, med: str) -> str:
    sel = [r for r in rows if r["solver"] == solver and r["medium"] == med]
    ok = [r for r in sel if r["ok"] == "True"]
    text = f"{med} {len(ok)} of {len(sel)}"
    if not ok:
        return text
    steps = sorted({int(r["steps"]) for r in ok})
    text += (f" ({'–'.join(str(s) for s in {steps[0]: 0, steps[-1]: 0})} steps, mass balance "
             f"≤ {_short_e(max(float(r['mass_balance']) for r in ok))} of the uptake")
    fib = max((float(r["max_fiber_saturation"]) for r in ok if r["max_fiber_saturation"]),
              default=None)
    if fib is not None:
        excess = f" + {_short_e(fib - 1.0)}" if fib > 1.0 else ""
        text += f", fibers ≤ 1{excess} over the accepted steps"
    if solver == "BE":
        text += f", at most {max(int(r['newton_max']) for r in ok)} Newton iterations in a step"
    restarted = [r for r in ok if int(r["restarts"] or 0)]
    if restarted:
        worst = max(restarted, key=lambda r: int(r["restarts"]))
        rs = [int(r["steps"]) for r in restarted]
        text += (f"; {len(restarted)} runs restarted ({min(rs)}–{max(rs)} steps), "
                 f"{sum(int(r['restarts']) for r in restarted)} restarts in all, at most "
                 f"{worst['restarts']} in one run ({_length(worst['length_m'])}, "
                 f"{float(worst['inclination_deg']):g}°, {float(worst['t_end_s']):g} s, "
                 f"{worst['nodes']} nodes)")
    return text + ")"


def wicking_matrix(results: pathlib.Path) -> str:
    """The wicking runs a user makes, IDA and backward Euler (wicking_matrix.py)."""
    rows = read_csv(results / "wicking_matrix.csv")
    key = ("medium", "length_m", "inclination_deg", "t_end_s", "nodes")
    by = {(r["solver"], *(r[k] for k in key)): r for r in rows}
    out = ["| medium | length | β | t_end | nodes | IDA, defaults | "
           "backward Euler, Δt = t_end/600 |", "|---|---|---|---|---|---|---|"]
    for c in dict.fromkeys(tuple(r[k] for k in key) for r in rows):
        med, length, beta, t_end, n = c
        cells = [_matrix_cell(by[s, *c], s) if (s, *c) in by else "–" for s in ("IDA", "BE")]
        out.append(f"| {med} | {_length(length)} | {float(beta):g}° | {float(t_end):g} s | "
                   f"{n} | {' | '.join(cells)} |")
    media = ("MondiCF", "HF135")
    out += ["", "Finished: IDA " + "; ".join(_matrix_summary(rows, "IDA", m) for m in media)
            + ". Backward Euler " + "; ".join(_matrix_summary(rows, "BE", m) for m in media)
            + "."]
    return "\n".join(out)


def wicking_cost(results: pathlib.Path) -> str:
    """The 5 cm strip to 60 s: wall time and steps per solver (wicking_cost.py)."""
    rows = read_csv(results / "wicking_cost.csv")
    at = {(float(r["inclination"]), int(r["nodes"]), r["solver"]): r for r in rows}
    out = ["| inclination | nodes | IDA (default tolerances) | backward Euler, Δt = 0.1 s | "
           "`BackwardEuler()` (from 1e-4 s, ×1.02) |", "|---|---|---|---|---|"]
    for beta, n in dict.fromkeys((b, n) for b, n, _ in at):
        cells = [f"{float(at[beta, n, s]['wall']):.2f} s, {at[beta, n, s]['steps']} steps"
                 for s in ("IDA", "BE 0.1 s", "BE()")]
        out.append(f"| {beta:g}° | {n} | {' | '.join(cells)} |")

    def front(s, n):
        return f"{1e3 * float(at[0.0, n, s]['front']):.4g}"

    def uptake(s, n):
        return f"{1e3 * float(at[0.0, n, s]['uptake']):.4f}"

    a, b = sorted({n for _, n, _ in at})
    gravity = max(abs(float(at[90.0, n, "IDA"]["uptake"]) / float(at[0.0, n, "IDA"]["uptake"])
                      - 1.0) for n in (a, b))
    balance = max(float(r["mass_balance"]) for r in rows)
    out += ["", f"At 60 s the front (S_p = 0.5) stands at {front('IDA', a)} mm ({a} nodes) / "
            f"{front('IDA', b)} mm ({b}); uptake {uptake('IDA', a)} / {uptake('IDA', b)} "
            f"mm³/mm² horizontal (backward Euler's default grid: {front('BE()', a)} / "
            f"{front('BE()', b)} mm, {uptake('BE()', a)} / {uptake('BE()', b)} mm³/mm²); "
            f"gravity changes IDA's uptake of this fine-pored paper by {_short_e(gravity, 0)}. "
            f"Mass balance ≤ {_short_e(balance)} of the uptake."]
    return "\n".join(out)


def wicking_backward_euler(results: pathlib.Path) -> str:
    """Backward Euler's step grids along a strip against IDA at rtol 1e-8, and its event
    time's convergence with Δt (wicking_backward_euler.py)."""
    rows = read_csv(results / "wicking_backward_euler.csv")
    grid = {(float(r["inclination_deg"]), r["solver"]): r for r in rows if r["kind"] == "grid"}
    hf = {r["solver"]: r for r in rows if r["kind"] == "hf135"}

    def fu(r):
        return f"{_se(float(r['front_err']))} / {_se(float(r['uptake_err']))}"

    g0, g90 = (grid[b, "BE()"] for b in (0.0, 90.0))
    i0, i90 = (grid[b, "IDA"] for b in (0.0, 90.0))
    out = ["| case | `BackwardEuler()` | IDA, default tolerances |", "|---|---|---|",
           f"| 5 cm MondiCF, 0°, {float(g0['t_end_s']):g} s, 200 nodes: front / uptake at "
           f"the end | {fu(g0)}, {g0['steps']} steps | {fu(i0)}, {i0['steps']} steps |",
           f"| the same at 90°, {float(g90['t_end_s']):g} s | {fu(g90)}, {g90['steps']} steps "
           f"| {fu(i90)}, {i90['steps']} steps |",
           f"| the same, `stop_at=0.001` ({float(g0['t_ref_s']):.3g} s) | event "
           f"{_se(float(g0['event_err']))} | event {_se(float(i0['event_err']))} |",
           f"| HF135 from θ_i to 4 cm ({float(hf['IDA']['t_ref_s']):.3g} s), 200 uniform nodes "
           f"| event {_se(float(hf['BE()']['event_err']))}, {hf['BE()']['steps']} steps | "
           f"event {_se(float(hf['IDA']['event_err']))}, {hf['IDA']['steps']} steps |"]

    def other(name):
        r = grid[0.0, name]
        return (f"{r['steps']} steps to {float(r['t_end_s']):g} s, front "
                f"{_se(float(r['front_err']))}, uptake {_se(float(r['uptake_err']))}, event "
                f"{_se(float(r['event_err']))}")

    u90 = grid[90.0, "BE dt=0.1"]
    ev = [r for r in rows if r["kind"] == "event"]
    order = float(np.polyfit(np.log([float(r["dt_s"]) for r in ev]),
                             np.log([float(r["event_err"]) for r in ev]), 1)[0])
    dflt = [r for r in rows if r["kind"] == "event_default"]
    out += ["", f"Other grids on the horizontal strip: growth 1.05: {other('BE growth=1.05')}; "
            f"growth 1.1: {other('BE growth=1.1')}; uniform Δt = 0.1 s: {other('BE dt=0.1')}; "
            f"the same Δt at 90° to {float(u90['t_end_s']):g} s: {u90['steps']} steps, front "
            f"{_se(float(u90['front_err']))}.",
            "",
            "Event time with uniform steps, 5 mm strip, 50 uniform nodes, front at 1 mm (IDA "
            f"at rtol 1e-9: {float(ev[0]['t_ref_s']):.3f} s): late by "
            + ", ".join(_se(float(r["event_err"])) for r in ev)
            + " at Δt = " + ", ".join(f"{float(r['dt_s']):g}" for r in ev)
            + f" s (fitted order {order:.2f}). The default 5 cm strip (200 graded nodes, IDA "
            f"{float(dflt[0]['t_ref_s']):.3g} s): Δt = "
            + " / ".join(f"{float(r['dt_s']):g}" for r in dflt) + " s give "
            + " / ".join(f"{float(r['t_event_s']):.2f}" for r in dflt) + " s ("
            + " / ".join(f"{100 * float(r['event_err']):+.1f} %" for r in dflt) + ")."]
    return "\n".join(out)


def wicking_anchors(results: pathlib.Path) -> str:
    """The strip's anchors from outside this code (wicking_anchors.py)."""
    rows = read_csv(results / "wicking_anchors.csv")

    def sel(anchor, nodes=200, point=None):
        return [r for r in rows if r["anchor"] == anchor and int(r["nodes"]) == nodes
                and (point is None or r["point"] == point)]

    def one(anchor, point, nodes=200):
        r, = sel(anchor, nodes, point)
        return r

    def span(items, key="diff"):
        v = [float(r[key]) for r in items]
        lo, hi = min(v), max(v)
        return _se(lo) if _se(lo) == _se(hi) else f"{_se(lo)} … {_se(hi)}"

    def e5(x):
        m, e = f"{float(x):.5e}".split("e")
        return f"{m}e{int(e)}"

    def laws(anchor, key, fmt):
        return " / ".join(fmt(one(anchor, law)[key]) for law in ("linear", "Brooks–Corey",
                                                                  "van Genuchten"))

    out = ["| anchor | ours | anchor value | difference | test tolerance |",
           "|---|---|---|---|---|"]
    for law, what in (("linear", "linear law (MondiCF radii, no fibers), `fronts` with moving "
                                 "boundary"),
                      ("Brooks–Corey", "Brooks–Corey fitted to MondiCF"),
                      ("van Genuchten", "van Genuchten fitted to MondiCF")):
        r, fine = one("sorptivity", law), one("sorptivity", law, 800)
        unit = " m/√s" if law == "linear" else ""
        out.append(f"| sorptivity, {what} | {e5(r['ours'])}{unit} | {e5(r['reference'])} | "
                   f"{_se(float(r['diff']))} (800 nodes {_se(float(fine['diff']))}) | 1e-3 |")
    out.append(f"| inlet flux vs S/(2√t), the three laws | | | {span(sel('inlet flux'))} | "
               "1e-3 |")
    h_eq = float(one("Jurin height", "h_eq")["ours"])
    out.append("| Washburn with gravity, r = 20 µm, r_min = 0.95 r_max, rise at 0.2…0.8 h_eq "
               f"(h_eq = {h_eq:.3f} m) | | `t(h)` of the law | {span(sel('Washburn rise'))} "
               f"(front at S_p = 0.5: {span(sel('Washburn front'))}) | 1.5e-3 (front 5e-3) |")
    out.append("| Lucas–Washburn (horizontal), same medium, 10/40/160 s | | "
               f"`h² = 2 K_s p_f t/(η φ)` | {span(sel('Lucas–Washburn uptake'))} (front "
               f"{span(sel('Lucas–Washburn front'))}) | 1.5e-3 (front 1e-2) |")
    p_err, s_err = (float(one("hydrostatic", k, 100)["diff"]) for k in ("p_c / pc_max", "S_p"))
    out.append("| hydrostatic profile of a vertical 1 m strip after 10⁷ s | | p_c = ρ g x | "
               f"{_short_e(p_err)} pc_max; S_p {_short_e(s_err)} | 5e-13; S_p 5e-15 |")
    r = one("HF135 from θ_r", "t at 4 cm")
    out.append("| HF135 lateral flow (Buser 2016) from θ_r, `Medium.from_hydraulics` with S_r = "
               f"θ_r/θ_s, the front (S_e = 0.5) reaches 4 cm | {float(r['ours']):.2f} s | "
               f"{float(r['reference']):.2f} s (`fronts.D.van_genuchten`) | "
               f"{_se(float(r['diff']))} | 5e-3 |")
    for anchor, what in (("sorptivity S_r 0.2 from S_r", "sorptivity with S_r = 0.2 from "
                          "S_p0 = S_r, linear (MondiCF radii) / Brooks–Corey / van Genuchten "
                          "(fitted to MondiCF), no fibers, `fronts` with moving boundary from "
                          "θ_i = φ S_p0"),
                         ("sorptivity S_r 0.1 from 0.35", "the same with S_r = 0.1, "
                          "S_p0 = 0.35")):
        out.append(f"| {what} | {laws(anchor, 'ours', e5)} | {laws(anchor, 'reference', e5)} "
                   f"| {laws(anchor, 'diff', lambda x: _se(float(x)))} (800 nodes "
                   + " / ".join(_se(float(one(anchor, law, 800)["diff"]))
                                for law in ("linear", "Brooks–Corey", "van Genuchten"))
                   + ") | 1e-3 |")
    r, fine = one("HF135 from θ_i", "t at 4 cm"), one("HF135 from θ_i", "t at 4 cm", 800)
    out.append("| HF135 from Buser's θ_i = 0.102755 (`examples/wicking.py`), `InitialState`, the "
               "front (level 0.5: θ = (θ_i + θ_s)/2) reaches 4 cm | "
               f"{float(r['ours']):.2f} s (800 nodes {float(fine['ours']):.2f} s) | "
               f"{float(r['reference']):.2f} s (`fronts.D.van_genuchten`) | "
               f"{_se(float(r['diff']))} ({_se(float(fine['diff']))}) | 5e-3 |")
    s = sel("HYDRUS sorptivity")

    def band(reading):
        v = [float(x["reference"]) for x in s if x["point"].startswith(reading)]
        return f"{min(v):.3f}…{max(v):.3f}"

    ours = one("HYDRUS sorptivity, ours", "I/√t")
    out.append("| HYDRUS-1D test case 1INFILTR, horizontal (van Genuchten–Mualem soil, θ_i = "
               f"0.1003): sorptivity | {float(s[0]['ours']):.3f} cm/√h (I/√t "
               f"{_se(float(ours['diff']))} from it) | {band('2 q √t')} (2 q √t), "
               f"{band('I/√t')} (I/√t) at 1…5 h | {span(s)} | 1e-2 |")
    f = sel("HYDRUS front")
    out.append("| the same: front x/√t where θ = (θ_s + θ_i)/2 | "
               f"{float(f[0]['ours']):.2f} cm/√h | "
               f"{min(float(x['reference']) for x in f):.2f}…"
               f"{max(float(x['reference']) for x in f):.2f} | {span(f)} | 1e-2 |")
    out.append("| mass balance, every run above | | 0 | ≤ "
               f"{_short_e(max(float(x['mass_balance']) for x in rows))} of the uptake "
               "(round-off) | 1e-12 |")
    return "\n".join(out)


# ---------------------------------------------------------------- stress_matrix.py (invariants)

def stress_invariants(results: pathlib.Path) -> str:
    """The raw-field invariants of tests/extreme_cases.py, their bounds and the largest
    values measured over the completed named cases and random sets (stress_matrix.py)."""
    every = {kind: read_csv(results / f"stress_{kind}.csv") for kind in ("matrix", "random")}
    runs = {kind: [r for r in rows if r["outcome"] == "ok"] for kind, rows in every.items()}

    def both(value) -> str:
        return " / ".join(_short_e(x) if (x := value(rows)) > 0 else "0"
                          for rows in runs.values())

    def beyond(r) -> float:
        return max(-_float(r["sp_min"]), -_float(r["sf_min"]), _float(r["sp_max"]) - 1.0,
                   _float(r["sf_max"]) - 1.0, 0.0)

    counts = " / ".join(f"{sum(r['verdict'] == 'as expected' for r in rows)} of {len(rows)}"
                        for rows in runs.values())
    longest = " / ".join(f"{max(_float(r['elapsed']) for r in rows):.1f} s"
                         for rows in every.values())
    return "\n".join([
        "| invariant | how it is computed | bound | largest measured (named cases / "
        "random sets) |", "|---|---|---|---|",
        "| liquid conserved | `Σ_z w (φ_p S_p + φ_f (1 − φ_p) S_f)` from `Solution.weights` "
        "(control-volume widths), `pore_saturation`, `fiber_saturation` and the porosities and "
        "fiber capacities of each position's layer, against `absorbed_volume`, at every "
        "output | ≤ 1e-8 of the final absorbed volume | "
        + both(lambda rows: max(_float(r["mass_balance"]) for r in rows)) + " |",
        "| saturations physical | min and max of `pore_saturation` and `fiber_saturation` over "
        "all outputs and positions | [0, 1] within 1e-12 (round-off) | "
        + both(lambda rows: max(beyond(r) for r in rows)) + " outside [0, 1] |",
        "| uptake monotone | largest decrease of `absorbed_volume` between outputs | ≤ 1e-6 of "
        "the final absorbed volume (with IDA max(1e-6, 0.1 atol): overfull fibers hand "
        "back IDA's overshoot) | "
        + both(lambda rows: max(_float(r["uptake_drop"]) for r in rows)) + " |",
        f"| finite | every field, strain and curvature | no NaN or inf | {counts} completed "
        "runs pass every check |",
        f"| complete | the last output | at t_end | {counts} |",
        "| no hang | the solver's `max_wall_time` ≤ 30 s in every case, and each case runs in a "
        "forked child killed 20 s after that (reported as a hang) | ≤ 30 s of integration | "
        f"longest case {longest} including the fork |"])
# ---------------------------------------------------------------- step_levers.py

_LEVER_SCENES = ("plain immersion", "coated immersion", "plain curl")
_STEP_KINDS = ("deficit", "θ", "fiber", "fiber to full")


def _lever_medians(rows: list[dict]) -> dict:
    """(lever, scene) → steps, failed, residuals (the same in every round), the least CPU
    over the rounds (the least loaded), and the largest error of the mean fiber
    saturation over the rounds."""
    by = collections.defaultdict(list)
    for r in rows:
        if r.get("steps"):
            by[r["lever"], r["scene"]].append(r)
    return {key: {**{k: float(np.median([float(r[k]) for r in sel]))
                     for k in ("steps", "failed", "residuals")},
                  "cpu_s": min(float(r["cpu_s"]) for r in sel),
                  "restarts": max(int(r["restarts"]) for r in sel),
                  "err": max(float(r["max_err_mean_Sf"]) for r in sel)}
            for key, sel in by.items()}


def step_levers(results: pathlib.Path) -> str:
    """One lever at a time against the defaults: steps, failed steps, CPU and the error
    of the mean fiber saturation per scene (step_levers.py)."""
    rows = read_csv(results / "step_levers.csv")
    med = _lever_medians(rows)
    levers = list(dict.fromkeys(r["lever"] for r in rows))
    rounds = len({r["round"] for r in rows})
    out = ["| lever | plain immersion | coated immersion | plain curl test "
           "| max \\|ΔS_f\\| (plain / coated / curl) |", "|---|---|---|---|---|"]
    for lever in levers:
        cells, errs = [], []
        for scene in _LEVER_SCENES:
            m, b = med.get((lever, scene)), med[("defaults", scene)]
            if m is None:
                cells.append("refused")
                errs.append("–")
                continue
            if lever == "defaults":
                cells.append(f"{m['steps']:.0f} ({m['failed']:.0f}); {m['residuals']:.0f} "
                             f"residuals; {m['cpu_s']:.2f} s CPU")
            else:
                cells.append(f"{m['steps']:.0f} ({m['failed']:.0f}), × "
                             f"{m['steps'] / b['steps']:.2f}; residuals × "
                             f"{m['residuals'] / b['residuals']:.2f}; CPU × "
                             f"{m['cpu_s'] / b['cpu_s']:.2f}"
                             + (f"; **{m['restarts']} restarts**" if m["restarts"] else ""))
            e = _short_e(m["err"], 1)
            errs.append(f"**{e}**" if m["err"] > 1e-4 else e)
        out.append(f"| {lever} | " + " | ".join(cells) + f" | {' / '.join(errs)} |")
    ok = [r for r in rows if r.get("steps")]
    refused = [r for r in rows if r.get("refused")]
    worst_sp = min(float(r["min_Sp"]) for r in ok)
    worst_sf = max(float(r["max_Sf"]) for r in ok)
    balance = max(float(r["mass_balance"]) for r in ok)
    restarts = sum(int(r["restarts"]) for r in ok)
    out += ["", "Steps (failed: error test + convergence) and residual calls (the same in "
            f"every round), CPU: the least of {rounds} interleaved rounds (the machine was "
            "loaded: CPU ratios scatter by ±0.1); ratios to the defaults; max |ΔS_f|: the "
            "largest |error| of the mean fiber saturation over the outputs (1201; for "
            "\"t = 0 and 10 s only\" at 10 s) against IDA(rtol=1e-8, atol=1e-11) of the "
            "default model, bold beyond 1e-4. Every run: least S_p over the outputs "
            f"{_short_e(worst_sp, 1) if worst_sp else '0'}, largest S_f "
            f"{worst_sf:.6f}, mass balance ≤ {_short_e(balance, 0)} of the absorbed volume; "
            f"restarts: after a step the bounds check refused (IDA restarted from the last "
            f"accepted state; {restarts} in all rounds); {len(refused)} runs refused."]
    return "\n".join(out)


def _kind_counts(r: dict) -> dict:
    """Accepted steps per kind of the unknown that set the error estimate (all decades)."""
    out = collections.Counter()
    for col, v in r.items():
        if v and " 1e" in col and not col.startswith("median"):
            out[col.split(" 1e")[0]] += int(v)
    return out


def step_levers_mesh(results: pathlib.Path) -> str:
    """The mesh series: which kind of unknown sets the steps, per mesh, and its growth
    in N (step_levers.py --mesh)."""
    rows = read_csv(results / "step_levers_mesh.csv")
    levers = list(dict.fromkeys(r["lever"] for r in rows))
    base = [r for r in rows if r["lever"] == "defaults"]
    nodes = sorted({int(r["nodes"]) for r in base})
    at = {(r["scene"], int(r["nodes"])): r for r in base}
    out = ["| nodes | " + " | ".join(f"{s}: steps (failed); set by deficit / θ / fiber / "
                                      "fiber to full" for s in _LEVER_SCENES)
           + " | median carriers, 1e-5 … 0.1 s |",
           "|---|---|---|---|---|"]
    for n in nodes:
        cells, carriers = [], []
        for s in _LEVER_SCENES:
            r = at[s, n]
            k = _kind_counts(r)
            cells.append(f"{r['steps']} ({r['failed']}); "
                         + " / ".join(str(k.get(kind, 0)) for kind in _STEP_KINDS))
            carriers += [float(r[f"median carriers 1e{d}"]) for d in (-5, -4, -3, -2)
                         if r.get(f"median carriers 1e{d}")]
        out.append(f"| {n} | " + " | ".join(cells)
                   + f" | {min(carriers):.1f}–{max(carriers):.1f} |")

    def slope(sel, value):
        sel = sorted(sel, key=lambda r: int(r["nodes"]))
        return float(np.polyfit(np.log([int(r["nodes"]) for r in sel]),
                                np.log([max(value(r), 1e-12) for r in sel]), 1)[0])
    fits = []
    for s in _LEVER_SCENES:
        sel = [r for r in base if r["scene"] == s]
        fits.append(f"{s}: steps N^{slope(sel, lambda r: int(r['steps'])):.2f} (deficit "
                    + ", θ ".join(f"N^{slope(sel, lambda r, k=k: _kind_counts(r)[k]):.2f}"
                                  for k in ("deficit", "θ"))
                    + f", fiber N^{slope(sel, lambda r: _kind_counts(r)['fiber']):.2f})")
    out += ["", f"Fitted over {nodes[0]}–{nodes[-1]} nodes (least squares in log–log), "
            "the defaults: " + "; ".join(fits) + "."]
    for lever in levers[1:]:
        parts = []
        for s in _LEVER_SCENES:
            sel = [r for r in rows if r["lever"] == lever and r["scene"] == s]
            b = [r for r in base if r["scene"] == s]
            big = max(sel, key=lambda r: int(r["nodes"]))
            big_b = next(r for r in b if r["nodes"] == big["nodes"])
            parts.append(f"{s} {big_b['steps']} → {big['steps']} steps at {big['nodes']} "
                         f"nodes, steps N^{slope(b, lambda r: int(r['steps'])):.2f} → "
                         f"N^{slope(sel, lambda r: int(r['steps'])):.2f} (θ-set "
                         f"N^{slope(sel, lambda r: _kind_counts(r)['θ']):.2f}), CPU N^"
                         f"{slope(b, lambda r: float(r['cpu_s'])):.2f} → N^"
                         f"{slope(sel, lambda r: float(r['cpu_s'])):.2f}")
        out.append(f"With {lever}: " + "; ".join(parts) + ".")
    return "\n".join(out)



def step_levers_rounding(results: pathlib.Path) -> str:
    """The saturation rounding's width against the quantities of interest, per law and
    sheet, relative to the narrowest width (step_levers.py --rounding)."""
    rows = read_csv(results / "step_levers_rounding.csv")
    widths = list(dict.fromkeys(r["kink_smoothing"] for r in rows))
    cases = list(dict.fromkeys((r["law"], r["sheet"]) for r in rows))
    at = {(r["law"], r["sheet"], r["kink_smoothing"]): r for r in rows}

    def head(w):
        return ("paper 0.05, coating 0.03" if w == "paper 0.05"
                else f"kink_smoothing {float(w):g}")
    out = ["| law | sheet | " + " | ".join(head(w) for w in widths) + " |",
           "|---|---|" + "---|" * len(widths)]
    for law, sheet in cases:
        cells = []
        for w in widths:
            r = at.get((law, sheet, w))
            if r is None:
                cells.append("–")
                continue
            v = 100 * float(r["worst_rel"])
            text = f"{v:+.3f} % ({r['worst']})".replace("-", "−")
            cells.append(f"**{text}**" if abs(v) > 0.1 else text)
        out.append(f"| {law} | {sheet} | " + " | ".join(cells) + " |")
    narrow = float(rows[0]["reference"])
    out += ["", "The largest relative change of any quantity (t_fiber_50, t_fiber_95; "
            "plain: the times to 50 % and 90 % mean pore saturation and S_p at 10 and 30 ms; "
            "coated: the penetration time and S_p at 1 and 5 s) against kink_smoothing "
            f"{narrow:g}, IDA(rtol=1e-7, atol=1e-9), 200 nodes, to 5 s; bold beyond 0.1 %."]
    return "\n".join(out)


@dataclasses.dataclass(frozen=True)
class Table:
    page: str
    begin: str
    end: str
    render: Callable[[pathlib.Path], str]
    raw: bool = False   # the body is put between the markers as it is (its own blank lines)


TABLES = {
    "immersion_cost_targets": Table("performance.md", "<!-- table:immersion_cost_targets -->",
                                    "<!-- /table -->", immersion_cost_targets),
    "immersion_cost": Table("performance.md", "<!-- table:immersion_cost -->",
                            "<!-- /table -->", immersion_cost),
    "thesis_immersion": Table("validation.md", "<!-- table:thesis_immersion -->",
                              "<!-- /table -->", thesis_immersion),
    "curl_comparison": Table("validation.md", "<!-- table:curl_comparison -->",
                             "<!-- /table -->", curl_comparison),
    "curl_cost": Table("validation.md", "<!-- table:curl_cost -->", "<!-- /table -->",
                       curl_cost),
    "thesis_strain": Table("validation.md", "<!-- table:thesis_strain -->", "<!-- /table -->",
                           thesis_strain),
    "law_comparison": Table("validation.md", "<!-- table:law_comparison -->",
                            "<!-- /table -->", law_comparison),
    "air_entry": Table("validation.md", "<!-- table:air_entry -->", "<!-- /table -->",
                       air_entry, raw=True),
    "work_precision": Table("validation.md", "<!-- table:work_precision -->",
                            "<!-- /table -->", work_precision),
    "work_precision_uniform": Table("validation.md", "<!-- table:work_precision_uniform -->",
                                    "<!-- /table -->", work_precision_uniform),
    "long_curl": Table("validation.md", "<!-- table:long_curl -->", "<!-- /table -->",
                       long_curl),
    "curl_top_now_extremes": Table("extremes.md", "<!-- table:curl_top_now -->",
                                   "<!-- /table -->", curl_top_now),
    "curl_top_now_bounds": Table("physical_bounds.md", "<!-- table:curl_top_now -->",
                                 "<!-- /table -->", curl_top_now),
    "sensitivity_audit": Table("validation.md", "<!-- table:sensitivity_audit -->",
                               "<!-- /table -->", sensitivity_audit),
    "pins": Table("validation.md", "<!-- table:pins -->", "<!-- /table -->", pins),
    "calibration_realism": Table("validation.md", "<!-- table:calibration_realism -->",
                                 "<!-- /table -->", calibration_realism),
    "immersion_cost_breakdown": Table("performance.md",
                                      "<!-- table:immersion_cost_breakdown -->",
                                      "<!-- /table -->", immersion_cost_breakdown),
    "jit_cost": Table("performance.md", "<!-- table:jit_cost -->", "<!-- /table -->",
                      jit_cost),
    "compile_cost": Table("performance.md", "<!-- table:compile_cost -->", "<!-- /table -->",
                          compile_cost),
    "readme_cost": Table("../README.md", "<!-- table:readme_cost -->", "<!-- /table -->",
                         readme_cost),
    "readme_headline": Table("../README.md", "<!-- table:readme_headline -->",
                             "<!-- /table -->", readme_headline),
    "readme_speedup": Table("../README.md", "<!-- table:readme_speedup -->",
                            "<!-- /table -->", readme_speedup),
    "step_census_log": Table("performance.md", "<!-- table:step_census_log -->",
                             "<!-- /table -->", step_census_log),
    "step_census_accuracy": Table("performance.md", "<!-- table:step_census_accuracy -->",
                                  "<!-- /table -->", step_census_accuracy),
    "step_census": Table("performance.md", "<!-- table:step_census -->", "<!-- /table -->",
                         step_census),
    # step_levers.py (docs/performance.md, "Where the steps go")
    "step_levers": Table("performance.md", "<!-- table:step_levers -->", "<!-- /table -->",
                         step_levers),
    "step_levers_mesh": Table("performance.md", "<!-- table:step_levers_mesh -->",
                              "<!-- /table -->", step_levers_mesh),
    "step_levers_rounding": Table("performance.md", "<!-- table:step_levers_rounding -->",
                                  "<!-- /table -->", step_levers_rounding),
    "spatial_convergence": Table("validation.md", "<!-- table:spatial_convergence -->",
                                 "<!-- /table -->", spatial_convergence),
    "backward_euler_matrix": Table("backward_euler.md", "<!-- table:backward_euler_matrix -->",
                                   "<!-- /table -->", backward_euler_matrix),
    "backward_euler_grids": Table("backward_euler.md", "<!-- table:backward_euler_grids -->",
                                  "<!-- /table -->", backward_euler_grids),
    "backward_euler_summary": Table("backward_euler.md",
                                    "<!-- table:backward_euler_summary -->", "<!-- /table -->",
                                    backward_euler_summary),
    # extremes.py and stress_matrix.py write these blocks themselves: same markers
    "extremes": Table("extremes.md", "<!-- extremes:begin -->", "<!-- extremes:end -->",
                      extremes),
    "stress_matrix": Table("stress_tests.md", "<!-- stress-matrix -->",
                           "<!-- /stress-matrix -->", stress_matrix, raw=True),
    # decisions.md
    "air_entry_limit": Table("decisions.md", "<!-- table:air_entry_limit -->",
                             "<!-- /table -->", air_entry_limit),
    "membrane_fill": Table("decisions.md", "<!-- table:membrane_fill -->", "<!-- /table -->",
                           membrane_fill),
    # docs/wicking.md
    "wicking_matrix": Table("wicking.md", "<!-- table:wicking_matrix -->", "<!-- /table -->",
                            wicking_matrix),
    "wicking_cost": Table("wicking.md", "<!-- table:wicking_cost -->", "<!-- /table -->",
                          wicking_cost),
    "wicking_backward_euler": Table("wicking.md", "<!-- table:wicking_backward_euler -->",
                                    "<!-- /table -->", wicking_backward_euler),
    "wicking_anchors": Table("wicking.md", "<!-- table:wicking_anchors -->", "<!-- /table -->",
                             wicking_anchors),
    # docs/stress_tests.md
    "stress_invariants": Table("stress_tests.md", "<!-- table:stress_invariants -->",
                               "<!-- /table -->", stress_invariants),
}


# ---------------------------------------------------------------- docs/validation.md prose
# The sentences of validation.md that state numbers of the current code, from the same
# CSVs as its tables, and the ledger of every number README.md, docs/validation.md and
# docs/method.md publish, with performance.md's and wicking.md's (claims.csv, written by
# hand: each row names the test, generated table or dated record that holds the number;
# tests/test_docs.py checks they exist).

def work_precision_residuals(results: pathlib.Path) -> str:
    sp = {(r["scene"], r["baseline"]): r for r in read_csv(results / "work_precision_speedups.csv")
          if float(r["error"]) == 1e-4}
    ratios = " / ".join(f"{float(sp[(s, 'BE uniform')]['speedup_residuals']):.2g}×"
                        for s in _WP_SCENES)
    curl = next(r for r in read_csv(results / "work_precision.csv")
                if r["method"] == "IDA" and r["scene"] == "curl test"
                and r["settings"].startswith("rtol=1e-04"))
    return (f"Counted in residual calls, which the load does not touch, IDA needs {ratios} "
            "fewer than uniform backward Euler at 1e-4 (plain / coated / curl; "
            "`speedup_residuals` in `work_precision_speedups.csv`); the curl test's IDA run "
            f"at rtol 1e-4 takes {curl['steps']} steps and "
            f"{float(curl['wall_time']):.2g} s of wall in this run.")


def _indented(text: str) -> str:
    """A generated paragraph inside a list item: indented, and so is the closing marker."""
    return "\n" + "\n".join("  " + line for line in text.splitlines()) + "\n  "


def air_entry_reading(results: pathlib.Path) -> str:
    rows = read_csv(results / "law_comparison.csv")
    refit = {r["law"]: r for r in rows if r["case"] == "air_entry_refit"}
    fixed = {r["law"]: r for r in rows if r["case"] == "air_entry"}
    n_fit = f"{float(refit['vg_rs1rmax']['n']):.3g}"   # law_comparison.py's row label

    def growth(n):
        a, b = (float(fixed[f"vg_n{n}_rs{f}rmax"]["penetration"]) for f in ("0.5", "16"))
        return b / a, np.log(b / a) / np.log(32.0)

    (g1, e1), (g2, e2) = growth(n_fit), growth("1.5")
    base = refit["vg_rs1rmax"]

    def rise(f, key="penetration"):
        return float(refit[f"vg_rs{f}rmax"][key]) / float(base[key]) - 1

    fiber = max(abs(rise(f, "fiber_95")) for f in ("2", "4", "16"))
    return _indented(
        "With α, n fixed, a lower h_s lets K_r drop steeply just below saturation "
        f"(S_c → 1): the penetration time grows {g1:.2g}× from r_s = 0.5 to 16 r_max "
        f"(~∝ r_s^{e1:.2f}) for n = {float(base['n']):.4g} and {g2:.2g}× (~∝ r_s^{e2:.2f}) for "
        "n = 1.5 — the Mualem model's sensitivity to its largest pores, not only the n < 2 "
        "singularity. With α, n refitted to the same retention curve the dependence is "
        f"weaker ({100 * rise('4'):+.0f} % from r_s = r_max to 4 r_max, "
        f"{100 * rise('16'):+.0f} % to 16 r_max) but the fit degrades (rms "
        f"{float(base['fit_rms']):.3f} → {float(refit['vg_rs16rmax']['fit_rms']):.3f}). "
        f"The fiber time (set by fiber diffusion) moves ≤ {100 * fiber:.1f} % once refitted.")


def law_comparison_reading(results: pathlib.Path) -> str:
    r = {(x["case"], x["law"]): x for x in read_csv(results / "law_comparison.csv")}
    fitted = ("brooks_corey", "brooks_corey_burdine", "van_genuchten")

    def ratios(case, key):
        ref = float(r[(case, "linear")][key])
        return [float(r[(case, law)][key]) / ref for law in fitted]

    pen = ratios("immersion_none", "penetration")
    fib = ratios("immersion_both", "fiber_50") + ratios("immersion_both", "fiber_95")
    steps = ratios("immersion_none", "steps") + ratios("immersion_both", "steps")
    agree = 0.0
    for case in ("immersion_none", "immersion_both", "curl_none", "curl_top"):
        for key in ("dose_absorbed", "enters_paper", "fiber_50", "fiber_95", "kappa_10",
                    "kappa_max", "penetration", "pores_099"):
            a, b = _float(r[(case, "brooks_corey")][key]), _float(r[(case, "van_genuchten")][key])
            if np.isfinite(a) and np.isfinite(b) and b != 0:
                agree = max(agree, abs(a / b - 1))
    relax = float(r[("curl_none", "linear")]["t_kappa_max"])
    return (f"Plain paper's mid-plane fills {100 * (min(pen) - 1):.0f}–"
            f"{100 * (max(pen) - 1):.0f} % later; its fibers, limited by fiber diffusion, do "
            "not notice. Behind a coating the supply through the partly filled coating is the "
            f"bottleneck, and the fibers take {min(fib):.1f}–{max(fib):.1f}× as long. In the "
            "curl test the dose stays near the top under BC/VG, so the sheet keeps curling "
            f"beyond 10 s instead of relaxing after {relax:.3g} s as the liquid reaches the "
            f"bottom fibers. BC and VG agree with each other to ≤ {100 * agree:.1f} % "
            "everywhere; Burdine is a little slower than Mualem. BC/VG need "
            f"{min(steps):.2f}–{max(steps):.2f}× the steps of the linear law (steeper fronts).")


def calibration_demo(results: pathlib.Path) -> str:
    rows = {x["parameter"]: x for x in read_csv(results / "calibration_demo.csv")}
    d, c = rows["paper.fiber_diffusivity"], rows["paper.c_perm"]
    corr = f"{float(d['correlation']):.2f}".replace("-", "−")
    return (f"D = {float(d['fitted']):.4g} m²/s ± {100 * float(d['log_std']):.2g} % (true "
            f"{float(d['true']):g}), c_perm = {float(c['fitted']):.4g} ± "
            f"{100 * float(c['log_std']):.3g} % (true {float(c['true']):g}), correlation "
            f"{corr}, rms misfit {float(d['rms']) / float(d['noise']):.2f}× the noise; "
            f"**{d['nfev']} simulations, {float(d['wall_time']):.2g} s wall time** (a shared "
            "machine).")


def calibration_realism_reading(results: pathlib.Path) -> str:
    r = {x["variant"]: x for x in read_csv(results / "calibration_realism.csv")
         if x["seed"] == "summary"}
    own, fine = r["own model"], r["finer data"]
    perm, weak = r["finer data, c_perm +10 %"], r["finer data, weak-form exchange"]

    def pct(x, key, decimals=1):
        return f"{100 * float(x[key]):.{decimals}f} %".replace("-", "−")

    return (
        f"Reading: when the model is right, the reported σ ({pct(fine, 'mean_sigma')} of D) "
        f"is the scatter of the estimates over the seeds ({pct(fine, 'scatter')}), whether "
        f"the data come from the fit's own coarse discretisation ({pct(own, 'mean_sigma')}, "
        f"{pct(own, 'scatter')}) or from a converged one; the coarse mesh then adds a bias "
        f"of {pct(fine, 'mean_error')} (the Mesh(20) discretisation error of the strain "
        f"history, about one σ: {fine['within_2_sigma']} of {fine['seeds']} seeds within "
        "2σ). σ says nothing about model error: with the permeability constant 10 % off, D "
        f"is biased by {pct(perm, 'mean_error')} "
        f"({abs(float(perm['mean_error'])) / float(perm['mean_sigma']):.2g}σ; "
        f"{perm['within_2_sigma']} of {perm['seeds']} seeds within 2σ) at a misfit "
        f"{float(perm['rms_over_noise']):.3g}× the noise; with the other exchange reading D "
        f"comes out {pct(weak, 'mean_error', 0)} high at a misfit "
        f"{float(weak['rms_over_noise']):.3g}× the noise.")


def pins_floor(results: pathlib.Path) -> str:
    rows = read_csv(results / "pins.csv")
    pinned = [x for x in rows if not x["closed_form"]]
    times = max(float(x["rtol_1e9_change"]) for x in pinned if x["quantity"].startswith("t_"))
    values = max(float(x["rtol_1e9_change"]) for x in pinned
                 if not x["quantity"].startswith("t_"))
    tols = sorted({x["tolerance"] for x in pinned}, key=float, reverse=True)
    closed = [abs(float(x["value"]) / float(x["closed_form"]) - 1) for x in rows
              if x["closed_form"]]
    def e(x) -> str:   # 3.3e-4, 3e-5
        mantissa, exp = f"{float(x):.1e}".split("e")
        return f"{mantissa.rstrip('0').rstrip('.')}e{int(exp)}"

    return (f"The change rtol 1e-7 → 1e-9 on the same mesh is ≤ {e(times)} for times and "
            f"≤ {e(values)} for values at a fixed time (tolerances "
            f"{' and '.join(e(t) for t in tols)}). The fibers alone differ from the closed "
            f"form by {' / '.join(e(c) for c in closed)} (t_fiber_50 / t_fiber_90: the pores' "
            "finite filling time; tolerance "
            f"{e(next(x['tolerance'] for x in rows if x['closed_form']))}).")


def curl_cost_reading(results: pathlib.Path) -> str:
    r = _curl_rows(results)
    coated = float(r["top_bath_top"]["steps"]) / float(r["curl_top"]["steps"])
    plain = abs(float(r["top_bath_none"]["steps"]) / float(r["curl_none"]["steps"]) - 1)
    return ("The restart costs a fresh start of IDA's order and step; on the coated sheet the "
            "no-flow phase after it is cheaper than keeping the face wet "
            f"({coated:.2g}× fewer steps), on the plain sheet the two cost about the same "
            f"(steps within {100 * plain:.1f} %).")


def claims(results: pathlib.Path) -> str:
    rows = read_csv(results / "claims.csv")
    out = ["| claim | page | value as published | held by | tolerance | before |",
           "|---|---|---|---|---|---|"]
    for x in rows:
        held = "; ".join(f"`{h.strip()}`" for h in x["held_by"].split(";"))
        cells = [x["claim"], x["page"], x["value"], held, x["tolerance"], x["before"]]
        out.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    holders = [[h.strip() for h in x["held_by"].split(";")] for x in rows]
    n_test = sum(any(h.startswith("tests/") for h in hs) for hs in holders)
    n_table = sum(all(h.startswith("table:") for h in hs) for hs in holders)
    n_record = sum(all(h.startswith("record:") for h in hs) for hs in holders)
    n_new = sum(x["before"] == "nothing (new)" for x in rows)
    out += ["", f"{len(rows)} entries: {n_test} held by a test ({n_new} of them pinned by "
            f"a new test), {n_table} by a generated table or sentence only, {n_record} "
            "records of a change (dated by commit)."]
    return "\n".join(out)


def _validation(name: str, render: Callable[[pathlib.Path], str], raw: bool = False) -> Table:
    return Table("validation.md", f"<!-- table:{name} -->", "<!-- /table -->", render, raw)


TABLES.update({
    "work_precision_residuals": _validation("work_precision_residuals",
                                            work_precision_residuals),
    "air_entry_reading": _validation("air_entry_reading", air_entry_reading, raw=True),
    "law_comparison_reading": _validation("law_comparison_reading", law_comparison_reading),
    "calibration_demo": _validation("calibration_demo", calibration_demo),
    "calibration_realism_reading": _validation("calibration_realism_reading",
                                               calibration_realism_reading),
    "pins_floor": _validation("pins_floor", pins_floor),
    "curl_cost_reading": _validation("curl_cost_reading", curl_cost_reading),
    "claims": _validation("claims", claims),
})


# ------------------------------------------ regularisation.py, sharp_rounding.py
# (docs/regularisation.md; one block: the render functions and their registry entries)

def _reg_w(x) -> str:
    """A kink_smoothing as the docs write it (0.1, 0.03, 0.003, 0)."""
    return f"{float(x):g}"


def _reg_failure(text: str) -> str:
    """A refusal in a few words: "stall at t = 0.0738 s", "refused (ValueError)"."""
    if text.startswith("ValueError"):
        return "refused (ValueError)"
    if text.startswith("IDA stalled at t = "):
        return f"**stall at t = {float(text.split('= ')[1].split(' s')[0]):.3g} s**"
    return text[:60]


def regularisation_fv(results: pathlib.Path) -> str:
    """V/√t of the far-air-entry van Genuchten sheet against its similarity sorptivity
    (regularisation_fv.csv)."""
    rows = read_csv(results / "regularisation_fv.csv")
    out = ["| kink_smoothing | 200 nodes, rtol 1e-4 | 400 nodes, rtol 1e-6 | steps (200 / 400) |",
           "|---|---|---|---|"]
    for w in dict.fromkeys(r["kink_smoothing"] for r in rows):
        cells, steps = [], []
        for r in (r for r in rows if r["kink_smoothing"] == w):
            v, s0 = float(r["v_sqrt_t"]), float(r["similarity"])
            pct = f"{100 * (v / s0 - 1):+.3f}".replace("-", "−")
            cells.append(f"{v:.5e} ({pct} %)")
            steps.append(r["steps"])
        out.append(f"| {_reg_w(w)} | {' | '.join(cells)} | {' / '.join(steps)} |")
    s0 = float(rows[0]["similarity"])
    out += ["", f"(similarity sorptivity of the law: {s0:.6e} m/√s per face)"]
    return "\n".join(out)


def regularisation_cost(results: pathlib.Path) -> str:
    """Steps (failed) and the wall-time ratio to kink_smoothing 0.1 of each scene
    (regularisation_cost.csv)."""
    rows = read_csv(results / "regularisation_cost.csv")
    ws = list(dict.fromkeys(r["kink_smoothing"] for r in rows))
    head = [("0.1 (former default)" if float(w) == 0.1 else
             "**0.03 (default)**" if float(w) == 0.03 else _reg_w(w)) for w in ws]
    out = ["| scene | " + " | ".join(head) + " |", "|---" * (len(ws) + 1) + "|"]
    for scene in dict.fromkeys(r["scene"] for r in rows):
        cells = []
        for w in ws:
            r = next(r for r in rows if r["scene"] == scene and r["kink_smoothing"] == w)
            cells.append(_reg_failure(r["failure"]) if r.get("failure") else
                         f"{r['steps']} ({r['failed']}), × {float(r['wall_ratio']):.2f}")
        out.append(f"| {scene} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def regularisation_sharp(results: pathlib.Path) -> str:
    """The sharp-rounding matrix: steps (failed) and least progress share per scene, mesh
    and kink_smoothing (regularisation_sharp.csv, sharp_rounding.py)."""
    rows = read_csv(results / "regularisation_sharp.csv")
    main = [r for r in rows if r["max_order"] == "5"]
    ws = sorted(dict.fromkeys(r["kink_smoothing"] for r in main), key=float)
    cases = list(dict.fromkeys((r["scene"], r["nodes"]) for r in main))
    full = [w for w in ws if sum(r["kink_smoothing"] == w for r in main) == len(cases)]

    def cell(r):
        if r.get("failure"):
            return _reg_failure(r["failure"])
        return f"{r['steps']} ({r['failed']}), {float(r['slowest_progress']):.2g}"

    out = ["| scene, nodes | " + " | ".join(_reg_w(w) for w in full) + " |",
           "|---" * (len(full) + 1) + "|"]
    for scene, n in cases:
        by_w = {r["kink_smoothing"]: r for r in main if (r["scene"], r["nodes"]) == (scene, n)}
        out.append(f"| {scene}, {n} | " + " | ".join(cell(by_w[w]) for w in full) + " |")
    ran = [r for r in main if not r.get("failure")]
    worst = max(float(r["mass_balance"]) for r in ran)
    extra = [r for r in main if r["kink_smoothing"] not in full]
    low = [r for r in rows if r["max_order"] != "5"]
    out.append("")
    text = (f"Steps (failed), least progress share (crawl below 0.02). Every run that "
            f"finished: mass balance ≤ {worst:.1e} of the absorbed volume, pore saturation "
            f"in [{min(float(r['min_sp']) for r in ran):g}, "
            f"{max(float(r['max_sp']) for r in ran):g}].")
    def named(r):
        return f"{r['scene']}, {r['nodes']} nodes, {_reg_w(r['kink_smoothing'])}: {cell(r)}"

    if extra:
        text += " Also: " + "; ".join(named(r) for r in extra) + "."
    if low:
        text += (f" With `IDA(max_order={low[0]['max_order']})`: "
                 + "; ".join(named(r) for r in low) + ".")
    out.append(text)
    return "\n".join(out)


TABLES.update({
    "regularisation_fv": Table("regularisation.md", "<!-- table:regularisation_fv -->",
                               "<!-- /table -->", regularisation_fv),
    "regularisation_cost": Table("regularisation.md", "<!-- table:regularisation_cost -->",
                                 "<!-- /table -->", regularisation_cost),
    "regularisation_sharp": Table("regularisation.md", "<!-- table:regularisation_sharp -->",
                                  "<!-- /table -->", regularisation_sharp),
})


# ------------------------------------------ docs/performance.md prose
# (the sentences of performance.md that state numbers of the current code, from the same
# CSVs as its tables; one block: the render functions and their registry entries)

def _span(values, fmt) -> str:
    """"a–b" of the formatted extremes (one value if they print alike)."""
    lo, hi = fmt(min(values)), fmt(max(values))
    return lo if lo == hi else f"{lo}–{hi}"


def _signed_pct(x: float) -> str:
    return f"{x:+.0f}".replace("-", "−")


def _breakdown(results: pathlib.Path) -> dict:
    return {(r["case"], r["version"]): r
            for r in read_csv(results / "immersion_cost_breakdown.csv")}


def immersion_cost_breakdown_reading(results: pathlib.Path) -> str:
    """The per-step ratios after/before of the side-by-side table, IDA's three scenes."""
    at = _breakdown(results)
    scenes = ("plain", "coated", "curl")

    def ratios(part):
        return [float(at[c, "after"][f"{part}_us_per_step"])
                / float(at[c, "before"][f"{part}_us_per_step"]) for c in scenes]

    ida = [100 * (x - 1) for x in ratios("ida_internals")]
    return (f"The compiled residual costs {_span(ratios('residual'), lambda x: f'{x:.2f}')}× "
            "the numpy one per step, the Jacobian "
            f"{_span(ratios('jacobian'), lambda x: f'{x:.2f}')}×, the Python overhead "
            f"{_span(ratios('python_overhead'), lambda x: f'{x:.2f}')}×; IDA's internals per "
            f"step changed by {_signed_pct(min(ida))} … {_signed_pct(max(ida))} %.")


def immersion_cost_targets_reading(results: pathlib.Path) -> str:
    """The cost per step the targets would need against what a step costs now."""
    at = _breakdown(results)
    scenes = ("plain", "coated", "curl")
    steps = int(at["plain", "after"]["steps"])

    def after(part):
        return [float(at[c, "after"][f"{part}_us_per_step"]) for c in scenes]

    be = float(at["be_plain", "after"]["total_us_per_step"]) / float(
        at["be_plain", "before"]["total_us_per_step"])
    return (f"0.08 s for the {steps} steps of the plain immersion is "
            f"{0.08 / steps * 1e6:.0f} µs per step; IDA's internals alone cost "
            f"{_span(after('ida_internals'), lambda x: f'{x:.0f}')} µs CPU per step in the "
            "table above, and the Python around the callbacks "
            f"{_span(after('python_overhead'), lambda x: f'{x:.0f}')} µs. At this number of "
            "steps the targets (plain ≤ 0.08 s, coated ≤ 0.12 s, curl ≤ 0.08 s) are out of "
            "reach by a cheaper step; they need fewer steps. Backward Euler's step became "
            f"{1 / be:.1f}× cheaper ({be:.2f}){', not 3×' if be > 1 / 3 else ''}.")


def immersion_cost_reading(results: pathlib.Path) -> str:
    """The mass balance of the mesh series."""
    rows = [r for r in read_csv(results / "immersion_cost.csv") if not r.get("test")]

    def worst(coating, n_max=10 ** 9):
        return max(float(r["mass_balance"]) for r in rows
                   if r["coating"] == coating and int(r["nodes"]) <= n_max)

    return (f"Mass balance ≤ {_short_e(worst('both'))} (coated) and ≤ "
            f"{_short_e(worst('none'))} (plain; ≤ {_short_e(worst('none', 400))} up to 400 "
            "nodes) of the absorbed volume.")


def step_census_log_reading(results: pathlib.Path) -> str:
    """The attempts, failures and where the steps go, per scene (step_census.py --log)."""
    log = read_csv(results / "step_census_log.csv")
    census = {r["scene"]: r for r in read_csv(results / "step_census.csv")
              if r["config"] == _SERIES_BASE and int(r["nodes"]) == 200}

    def scene(name):
        return [r for r in log if r["scene"] == name]

    def total(rows, key):
        return sum(int(r[key]) for r in rows)

    def attempts(name):   # IDA's own counters of the same run
        r = census[name]
        failed = int(r["error_test_fails"]) + int(r["conv_fails"])
        return failed, int(r["steps"]) + failed

    plain = scene("plain immersion")
    p_fail, p_all = attempts("plain immersion")
    (c_fail, c_all), (k_fail, k_all) = attempts("coated immersion"), attempts("plain curl")
    newton = int(census["plain immersion"]["newton_fails"])
    conv = total(plain, "conv_fails")
    filling = [r for r in plain if 1e-6 * (1 - 1e-9) <= float(r["t_from"])
               and float(r["t_to"]) <= 0.1 * (1 + 1e-9)]
    steps = int(census["plain immersion"]["steps"])
    share = total(filling, "accepted") / steps
    per_decade = [int(r["accepted"]) for r in filling]
    h = [float(r["median_h_over_t"]) for r in filling]
    order = sum(int(r["accepted"]) * float(r["mean_order"]) for r in filling) / sum(per_decade)

    def late(name, lo, hi):
        rows = [r for r in scene(name) if lo * (1 - 1e-9) <= float(r["t_from"])
                and float(r["t_to"]) <= hi * (1 + 1e-9)]
        return total(rows, "accepted"), total(rows, "error_test_fails")

    limited = sum((_census_count(r["accepted_limited_by"]) for r in plain),
                  collections.Counter())
    behind = [(float(r["front_depth_um"]),
               -ast.literal_eval(r["culprit_depth_minus_front_um"])["deficit"])
              for r in filling if float(r["front_depth_um"]) >= 0.9]
    after = sum((_census_count(r["accepted_limited_by"]) for r in plain
                 if float(r["t_from"]) >= 0.1 * (1 - 1e-9)), collections.Counter())
    c_late, c_late_fail = late("coated immersion", 0.1, 1.0)
    k_late, k_late_fail = late("plain curl", 0.1, 10.0)
    return (f"{p_fail} of {p_all} attempts failed ({total(plain, 'error_test_fails')} error "
            f"test, {conv} convergence; coated {c_fail} of {c_all}, curl {k_fail} of {k_all}). "
            f"IDA also counts {newton} Newton failures, but all other {newton - conv} were "
            "recovered within the attempt by a fresh Jacobian: "
            f"they cost residual calls, not steps. {100 * share:.0f} % of the steps are taken "
            f"while the pores fill (1e-6 … 0.1 s) at {min(per_decade)}–{max(per_decade)} "
            f"steps per decade (h/t {_two(min(h))}–{_two(max(h))}) and order {order:.1f}. "
            f"The pore deficit sets {100 * limited['deficit'] / steps:.0f} % of the accepted "
            "steps; per decade the median deficit culprit lies "
            + ", ".join(f"{b:.1f} µm behind the S_p = 0.5 front at {d:.0f} µm"
                        if i == 0 else f"{b:.1f} µm at {d:.0f} µm"
                        for i, (d, b) in enumerate(behind))
            + f". After 0.1 s the plain sheet's {sum(after.values())} steps are set by the "
            f"fibers ({after['fiber']}) and their distances to full ({after['fiber to full']}). "
            f"Coated, 0.1–1 s: {c_late} steps, {c_late_fail} error-test failures; plain curl "
            f"test, 0.1–10 s: {k_late} steps, {k_late_fail} of its "
            f"{total(scene('plain curl'), 'error_test_fails')} error-test failures.")


def _census_change(results: pathlib.Path) -> Callable[[str, str], list[float]]:
    at = {(r["config"], r["scene"]): r for r in read_csv(results / "step_census_accuracy.csv")}

    def change(config, key):
        return [100 * (float(at[config, s][key]) / float(at[_SERIES_BASE, s][key]) - 1)
                for s in _CENSUS_SCENES]
    return change


def step_census_accuracy_reading(results: pathlib.Path) -> str:
    """Steps and residual calls of the settings the prose discusses, against the defaults."""
    change = _census_change(results)
    rows = {(r["config"], r["scene"]): r
            for r in read_csv(results / "step_census_accuracy.csv")}
    base = [rows[_SERIES_BASE, s] for s in _CENSUS_SCENES]
    per_step = [int(r["residuals"]) / int(r["steps"]) for r in base]
    jac_every = [int(r["steps"]) / int(r["jacobians"]) for r in base]

    def three(config, key):
        return " / ".join(_signed_pct(x) for x in change(config, key)) + " %"

    parts = []
    for config, what in (("step kept below 1.5x", "step kept unless it may grow 1.5×"),
                         ("nonlin coef 0.1", "nonlinear convergence coefficient 0.1"),
                         ("theta atol 1e-5", "θ atol × 10"),
                         ("newton 3", "3 Newton iterations"),
                         ("theta atol 1e-5 + newton 3", "θ atol × 10 and 3 Newton iterations"),
                         ("newton 2", "2 Newton iterations")):
        text = (f"{what}: steps {three(config, 'steps')}, residual calls "
                f"{three(config, 'residuals')}")
        if config == "newton 2":
            text += f", Jacobians {three(config, 'jacobians')}"
        parts.append(text)
    fails = float(rows["deficit atol 1e-5", "plain immersion"]["failed"]) / float(
        base[0]["failed"])
    return ("Against the defaults (plain / coated / curl): " + "; ".join(parts)
            + f"; deficit atol × 10: {fails:.1f}× the failed steps on plain paper. The "
            f"defaults take {_span(per_step, lambda x: f'{x:.1f}')} residual calls per step "
            f"and a Jacobian every {_span(jac_every, lambda x: f'{x:.1f}')} steps.")


def step_census_reading(results: pathlib.Path) -> str:
    """The mesh series of θ × 10 against the defaults, read."""
    rows = [r for r in read_csv(results / "step_census.csv") if not r.get("failed")]
    at = {(r["config"], r["scene"], int(r["nodes"])): r for r in rows}
    nodes = sorted({int(r["nodes"]) for r in rows})

    def ratio(scene, n, key):
        return (float(at[_SERIES_CANDIDATE, scene, n][key])
                / float(at[_SERIES_BASE, scene, n][key]))

    def fit(config, key):
        return [exponent([r for r in rows if r["scene"] == s and r["config"] == config],
                         key, nodes[0]) for s in _CENSUS_SCENES]

    def failed(config, scene, n):
        r = at[config, scene, n]
        return int(r["error_test_fails"]) + int(r["conv_fails"])

    plain, lo, hi = _CENSUS_SCENES[0], nodes[0], nodes[-1]
    big = [ratio(s, n, "cpu_s") for s in _CENSUS_SCENES for n in nodes if n >= 1600]
    exp = lambda x: f"{x:.2f}"   # noqa: E731
    return (f"The steps grow ∝ N^{_span(fit(_SERIES_BASE, 'steps'), exp)} with the defaults "
            f"and ∝ N^{_span(fit(_SERIES_CANDIDATE, 'steps'), exp)} with θ × 10; on plain "
            f"paper the steps change by {_signed_pct(100 * (ratio(plain, lo, 'steps') - 1))} % "
            f"at {lo} nodes and {_signed_pct(100 * (ratio(plain, hi, 'steps') - 1))} % at {hi} "
            f"(CPU × {ratio(plain, lo, 'cpu_s'):.2f} and × {ratio(plain, hi, 'cpu_s'):.2f}), "
            f"on all three scenes from 1600 nodes CPU × {_span(big, lambda x: f'{x:.2f}')}. "
            f"CPU grows ∝ N^{_span(fit(_SERIES_BASE, 'cpu_s'), exp)} (defaults). At {hi} nodes "
            f"the curl test's failures rise from {failed(_SERIES_BASE, 'plain curl', hi)} to "
            f"{failed(_SERIES_CANDIDATE, 'plain curl', hi)} with θ × 10.")


def _performance(name: str, render: Callable[[pathlib.Path], str]) -> Table:
    return Table("performance.md", f"<!-- table:{name} -->", "<!-- /table -->", render)


TABLES.update({name: _performance(name, render) for name, render in (
    ("immersion_cost_breakdown_reading", immersion_cost_breakdown_reading),
    ("immersion_cost_targets_reading", immersion_cost_targets_reading),
    ("immersion_cost_reading", immersion_cost_reading),
    ("step_census_log_reading", step_census_log_reading),
    ("step_census_accuracy_reading", step_census_accuracy_reading),
    ("step_census_reading", step_census_reading))})


def replace_block(text: str, table: Table, body: str, name: str = "") -> str:
    """``text`` with what lies between the table's markers replaced by ``body``."""
    a = text.find(table.begin)
    if a < 0:
        raise ValueError(f"table {name!r}: marker {table.begin!r} not found in {table.page}")
    a += len(table.begin)
    b = text.find(table.end, a)
    if b < 0:
        raise ValueError(f"table {name!r}: closing marker {table.end!r} not found after "
                         f"{table.begin!r} in {table.page}")
    body = body if table.raw else "\n" + body.strip("\n") + "\n"
    return text[:a] + body + text[b:]


def generate(docs: pathlib.Path = DOCS, results: pathlib.Path = RESULTS,
             names=None) -> dict[str, tuple[str, str]]:
    """Page name → (committed text, text with every table regenerated)."""
    pages: dict[str, tuple[str, str]] = {}
    for name in names or TABLES:
        table = TABLES[name]
        old, new = pages.get(table.page, (None, None))
        if old is None:
            old = new = (docs / table.page).read_text(encoding="utf-8")
        pages[table.page] = (old, replace_block(new, table, table.render(results), name))
    return pages


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="only report stale pages")
    ap.add_argument("names", nargs="*", choices=[[], *TABLES], help="tables (default: all)")
    args = ap.parse_args(argv)
    stale = []
    for page, (old, new) in generate(names=args.names or None).items():
        if old != new:
            stale.append(page)
            if not args.check:
                (DOCS / page).write_text(new, encoding="utf-8")
    verb = "stale" if args.check else "rewritten"
    print(f"{verb}: {', '.join(stale) or 'none'}")
    return 1 if args.check and stale else 0


if __name__ == "__main__":
    sys.exit(main())
