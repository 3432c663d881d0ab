"""Thin and thick coatings on every mesh: does IDA finish, and at what cost?

Coating thickness {0.05 … 100} µm × meshes {60 … 800 nodes} × liquids {DW, ML1, ML4}
for the immersion (MondiCF coated on both faces) and the curl test (MondiCF coated on
top, dose 8.7e-6 m³/m² on the top face), all to t_end = 10 s with IDA at its defaults,
and each (scene, liquid, mesh) without coating as the reference. Prints per case the
accepted and failed steps, the wall time, the ratio of steps to the uncoated reference,
the stall detector's least window progress, and the result (penetration time through
the coating, mean fiber saturation, strain and curvature at t_end, mass balance).

A dose smaller than what the top face's first control volume takes up at once is
refused by ``simulate`` (``ValueError``): such cases are counted as refused, not failed.

Writes benchmarks/results/extremes.csv; ``--markdown docs/extremes.md`` replaces the
generated part of that page (between its ``<!-- extremes:begin -->`` and
``<!-- extremes:end -->`` markers) with tables built from the CSV.

Usage: python benchmarks/extremes.py [--thickness 0.05 0.1 ...] [--nodes 60 ...]
       [--liquids DW ML1 ML4] [--scenes immersion curl] [--t-end 10]
       [--csv PATH] [--markdown docs/extremes.md] [--from-csv PATH]
"""

from __future__ import annotations

import argparse
import csv
import math
import pathlib
import time
from dataclasses import replace

from _results import RESULTS, write_csv  # benchmarks/_results.py (this folder is on sys.path)

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.quantities import mass_balance, penetration_time

THICKNESS_UM = (0.05, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0)
MESHES = (60, 100, 200, 400, 800)
LIQUIDS = ("DW", "ML1", "ML4")
SCENES = ("immersion", "curl")
T_END = 10.0
DOSE = 8.7e-6            #: curl-test dose on the top face [m³/m²]
STEP_RATIO_LIMIT = 3.0   #: steps of a coated case / steps of the uncoated reference
BEGIN, END = "<!-- extremes:begin -->", "<!-- extremes:end -->"


def make_scene(kind: str, liquid: str, thickness_um: float | None):
    """The immersion (coated both faces) or curl test (coated on top) with a coating of
    ``thickness_um`` µm (None: the uncoated reference)."""
    liq = P.liquid(liquid)
    if thickness_um is None:
        sheet = mp.Sheet(P.MONDI_CF)
    else:
        coat = replace(P.COATING, thickness=thickness_um * 1e-6)
        sheet = mp.Sheet(P.MONDI_CF, coat, "both" if kind == "immersion" else "top")
    if kind == "immersion":
        return mp.Immersion(sheet, liq)
    return mp.CurlTest(sheet, liq, dose=DOSE)


def run_case(kind: str, liquid: str, thickness_um: float | None, nodes: int,
             t_end: float = T_END, max_wall_time: float = 120.0) -> dict:
    """One case as a row: status (finished, refused, failed), work and result."""
    row = dict(scene=kind, liquid=liquid,
               coating_um="" if thickness_um is None else thickness_um, nodes=nodes)
    scene = make_scene(kind, liquid, thickness_um)
    t0 = time.perf_counter()
    try:
        sol = mp.simulate(scene, t_end, mesh=mp.Mesh(nodes),
                          solver=mp.IDA(max_wall_time=max_wall_time))
    except ValueError as err:
        return row | dict(status="refused", message=str(err))
    except mp.SolverError as err:
        st = err.solution.stats if err.solution is not None else {}
        return row | dict(status="failed", steps=st.get("steps"),
                          failed_steps=st.get("failed_steps"),
                          wall_s=round(time.perf_counter() - t0, 3), message=str(err))
    st = sol.stats
    coated = thickness_um is not None and kind == "immersion"
    return row | dict(
        status="finished", steps=st["steps"], failed_steps=st["failed_steps"],
        wall_s=round(st["wall_time"], 3),
        slowest_progress=round(st.get("slowest_progress", 1.0), 3),
        t_penetration_s=float(f"{penetration_time(sol):.4g}") if coated else "",
        fiber_end=round(float(sol.mean_fiber_saturation()[-1]), 5),
        strain_end=float(f"{sol.strain[-1]:.4g}"),
        curvature_end_per_m=float(f"{sol.curvature[-1]:.4g}"),
        mass_balance=float(f"{mass_balance(sol):.2g}"), message="")


def add_ratios(rows: list[dict]) -> None:
    """``step_ratio``: steps over those of the uncoated case of the same scene, liquid
    and mesh (empty where either did not finish)."""
    ref = {(r["scene"], r["liquid"], int(r["nodes"])): r for r in rows if r["coating_um"] == ""}
    for r in rows:
        base = ref.get((r["scene"], r["liquid"], int(r["nodes"])))
        ok = (r["status"] == "finished" and base is not None
              and base["status"] == "finished")
        r["step_ratio"] = round(int(r["steps"]) / int(base["steps"]), 2) if ok else ""


def summary(rows: list[dict]) -> dict:
    """Counts of finished/refused/failed coated cases, the largest step ratio and where."""
    coated = [r for r in rows if r["coating_um"] != ""]
    out = {s: sum(r["status"] == s for r in coated) for s in ("finished", "refused", "failed")}
    ratios = [r for r in coated if r["step_ratio"] != ""]
    worst = max(ratios, key=lambda r: float(r["step_ratio"]), default=None)
    out["cases"] = len(coated)
    out["over_limit"] = sum(float(r["step_ratio"]) > STEP_RATIO_LIMIT for r in ratios)
    out["worst"] = worst
    out["slowest_progress"] = min((float(r["slowest_progress"]) for r in rows
                                   if r.get("slowest_progress") not in (None, "")),
                                  default=math.nan)
    return out


def markdown(rows: list[dict], t_end: float = T_END) -> str:
    """The matrix as Markdown: per scene, a table of steps (ratio to the uncoated mesh)
    with the liquids and coatings as rows and the meshes as columns, then the summary."""
    nodes = sorted({int(r["nodes"]) for r in rows})
    out = []
    s = summary(rows)
    w = s["worst"]
    out.append(
        f"Generated by `benchmarks/extremes.py` (t_end = {t_end:g} s, IDA defaults). "
        f"{s['cases']} coated cases: **{s['finished']} finished, {s['refused']} refused "
        f"(dose smaller than the first control volume takes up), {s['failed']} failed**; "
        f"{s['over_limit']} take more than {STEP_RATIO_LIMIT:g}× the steps of the same "
        "mesh without coating"
        + (f"; the largest ratio is {w['step_ratio']} ({w['scene']}, {w['liquid']}, "
           f"{w['coating_um']} µm, {w['nodes']} nodes)" if w else "")
        + f". Least share of the elapsed time advanced over any 1000-step window: "
          f"{s['slowest_progress']:.2f} (the stall threshold is 0.02).\n")
    for r in rows:
        if r["status"] == "failed":
            out.append(f"- FAILED: {r['scene']}, {r['liquid']}, {r['coating_um'] or 'no'} µm "
                       f"coating, {r['nodes']} nodes: {r['message']}")
    for kind in SCENES:
        sel = [r for r in rows if r["scene"] == kind]
        if not sel:
            continue
        title = ("Immersion, coated on both faces" if kind == "immersion"
                 else f"Curl test, coated on top, dose {DOSE:g} m³/m²")
        out.append(f"\n**{title}**: accepted steps (ratio to the uncoated mesh); "
                   "`refused` = dose below the first control volume, `FAILED` = error.\n")
        out.append("| liquid | coating [µm] | " + " | ".join(f"{n}" for n in nodes) + " |")
        out.append("|---|---|" + "---|" * len(nodes))
        cell = {(r["liquid"], str(r["coating_um"]), int(r["nodes"])): r for r in sel}
        liquids = list(dict.fromkeys(r["liquid"] for r in sel))
        coats = sorted({str(r["coating_um"]) for r in sel},
                       key=lambda c: -1.0 if c == "" else float(c))
        for liq in liquids:
            for c in coats:
                cells = []
                for n in nodes:
                    r = cell.get((liq, c, n))
                    if r is None:
                        cells.append("")
                    elif r["status"] == "refused":
                        cells.append("refused")
                    elif r["status"] == "failed":
                        cells.append("FAILED")
                    elif c == "" or r["step_ratio"] in ("", None):
                        # the uncoated reference itself, or a case whose reference failed
                        cells.append(f"{r['steps']}")
                    else:
                        cells.append(f"{r['steps']} ({float(r['step_ratio']):.2f})")
                out.append(f"| {liq} | {c or 'none'} | " + " | ".join(cells) + " |")
        res = _results_table(sel, kind)
        if res:
            out.append("")
            out.extend(res)
    return "\n".join(out) + "\n"


def _results_table(sel: list[dict], kind: str) -> list[str]:
    """Results on the finest mesh per liquid and coating (t_penetration for the
    immersion, curvature and strain at t_end for the curl test), and their spread over
    the meshes that finished."""
    n_max = max(int(r["nodes"]) for r in sel)
    key = "t_penetration_s" if kind == "immersion" else "curvature_end_per_m"
    label = "t_penetration [s]" if kind == "immersion" else "κ(t_end) [1/m]"
    lines = [f"Results at {n_max} nodes, and the largest relative deviation of the coarser "
             "meshes from it:\n",
             f"| liquid | coating [µm] | {label} | deviation | strain(t_end) | "
             "fiber S_f(t_end) | wall [s] |", "|---|---|---|---|---|---|---|"]
    groups = {}
    for r in sel:
        groups.setdefault((r["liquid"], str(r["coating_um"])), []).append(r)
    for (liq, c), rs in groups.items():
        fine = [r for r in rs if int(r["nodes"]) == n_max and r["status"] == "finished"]
        if not fine or (kind == "immersion" and c == ""):
            continue
        f = fine[0]
        ref = float(f[key])
        devs = [abs(float(r[key]) / ref - 1.0) for r in rs
                if ref != 0 and math.isfinite(ref) and r["status"] == "finished"
                and r[key] not in ("", None)]
        dev = f"{100 * max(devs):.2g} %" if devs else "–"
        shown = f"{ref + 0.0:.4g}" if math.isfinite(ref) else "not reached"
        lines.append(f"| {liq} | {c or 'none'} | {shown} | {dev} | "
                     f"{float(f['strain_end']) + 0.0:.4g} | {float(f['fiber_end']):.4f} | "
                     f"{float(f['wall_s']):.2f} |")
    return lines


def write_markdown(path, rows: list[dict], t_end: float = T_END) -> None:
    """Replace the generated block of the page at ``path`` with :func:`markdown`."""
    path = pathlib.Path(path)
    text = path.read_text()
    a, b = text.index(BEGIN) + len(BEGIN), text.index(END)
    path.write_text(text[:a] + "\n" + markdown(rows, t_end) + text[b:])


def read_csv(path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--thickness", type=float, nargs="+", default=list(THICKNESS_UM))
    ap.add_argument("--nodes", type=int, nargs="+", default=list(MESHES))
    ap.add_argument("--liquids", nargs="+", default=list(LIQUIDS))
    ap.add_argument("--scenes", nargs="+", default=list(SCENES), choices=SCENES)
    ap.add_argument("--t-end", type=float, default=T_END)
    ap.add_argument("--max-wall-time", type=float, default=120.0)
    ap.add_argument("--csv", default=str(RESULTS / "extremes.csv"))
    ap.add_argument("--markdown", help="page whose generated block to replace")
    ap.add_argument("--from-csv", help="skip the runs: tables from this CSV")
    args = ap.parse_args()
    if args.from_csv:
        rows = read_csv(args.from_csv)
    else:
        rows = []
        for kind in args.scenes:
            for liquid in args.liquids:
                for n in args.nodes:
                    for th in [None, *args.thickness]:
                        rows.append(run_case(kind, liquid, th, n, args.t_end,
                                             args.max_wall_time))
                        r = rows[-1]
                        print(f"{kind:9s} {liquid:4s} {str(th):>5s} µm {n:4d} nodes: "
                              f"{r['status']:8s} steps {r.get('steps')} failed "
                              f"{r.get('failed_steps')} wall {r.get('wall_s')} s "
                              f"{r.get('message', '')[:160]}", flush=True)
        add_ratios(rows)
        print("wrote", write_csv(args.csv, rows, first=("scene", "liquid", "coating_um",
                                                        "nodes", "status", "steps")))
    if any("step_ratio" not in r for r in rows):
        add_ratios(rows)
    print(markdown(rows, args.t_end))
    if args.markdown:
        write_markdown(args.markdown, rows, args.t_end)


if __name__ == "__main__":
    main()
