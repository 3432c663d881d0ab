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
            "side by side on a loaded machine; [docs/performance.md](docs/performance.md)); "
            f"steps grow ∝ N^{min(slopes):.2f}–{max(slopes):.2f} ({nodes[0]}–{nodes[-1]} nodes).")


def readme_speedup(results: pathlib.Path) -> str:
    """README's headline speed-up: IDA against uniform backward Euler at error 1e-4."""
    sp = [r for r in read_csv(results / "work_precision_speedups.csv")
          if r["baseline"] == "BE uniform" and float(r["error"]) == 1e-4]
    v = []
    for r in sp:
        x = _float(r["speedup_wall"])
        v.append(x if np.isfinite(x) else _float(r["speedup_wall_extrapolated"]))
    return (f"IDA is {min(v):.0f}–{max(v):.0f}× faster than uniform backward Euler at equal "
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
    # extremes.py and stress_matrix.py write these blocks themselves: same markers
    "extremes": Table("extremes.md", "<!-- extremes:begin -->", "<!-- extremes:end -->",
                      extremes),
    "stress_matrix": Table("stress_tests.md", "<!-- stress-matrix -->",
                           "<!-- /stress-matrix -->", stress_matrix, raw=True),
}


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
