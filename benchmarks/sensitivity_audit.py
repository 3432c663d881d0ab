"""Does a small physics change turn the suite red? Each physical parameter +0.3 %, the
pinned quantities of ``tests/pins.py`` recomputed, and how many pins leave their tolerance.

Two steps:

``pins``  the pinned values on the test mesh and tolerance (``tests/pins.py``: MESH,
          SOLVER), the change from rtol 1e-7 to rtol 1e-9 on the same mesh (the floor the
          tolerances are set from) and the value on four times the nodes (the pinned
          mesh's discretisation error) → ``results/pins.csv``; prints the ``PINS`` table
          to paste into ``tests/pins.py``.
``audit`` every parameter of the presets the pinned scenes are built from (paper,
          coating, water, ink, dose, the fitted laws' parameters), one at a time × 1.003;
          every (scene, law) it can affect re-run (a coating parameter cannot affect a
          plain sheet, the ink not an immersion, ...); each pinned quantity compared with
          its pin and tolerance → ``results/sensitivity_audit.csv`` (one row per
          parameter: pins checked, pins and scenes outside tolerance, the smallest and
          largest relative change). The docs' table: ``make_tables.py sensitivity_audit``.

Usage: python benchmarks/sensitivity_audit.py pins
       python benchmarks/sensitivity_audit.py audit [--workers 2] [--factor 1.003]
"""

from __future__ import annotations

import argparse
import dataclasses
import pathlib
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from _results import RESULTS, write_csv  # benchmarks/_results.py (this folder is on sys.path)

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
import pins  # noqa: E402  (tests/pins.py: the scenes, quantities and pinned values)

import mol_paper as mp  # noqa: E402

# parameters of a layer that enter the transport or the mechanics (the coating has no
# fibers, a constant modulus and no swelling: χ_E = ∞ and β = 0 cannot be scaled)
PAPER_FIELDS = ("thickness", "r_min", "r_max", "porosity", "contact_angle_deg",
                "fiber_capacity", "fiber_half_thickness", "fiber_diffusivity", "c_perm",
                "elastic_modulus", "chi_E", "hygro_coefficient")
COATING_FIELDS = ("thickness", "r_min", "r_max", "porosity", "contact_angle_deg", "c_perm",
                  "elastic_modulus")
LIQUID_FIELDS = ("viscosity", "surface_tension")
LAW_FIELDS = {"brooks_corey": ("bubbling_radius", "lambda_"),
              "brooks_corey_burdine": ("bubbling_radius", "lambda_"),
              "van_genuchten": ("alpha_radius", "n")}


def parameters():
    """Every perturbable parameter as (path, the cases it can affect)."""
    every = pins.cases()
    coated = [c for c in every if c[0].startswith("coated")]
    out = [(f"paper.{f}", every) for f in PAPER_FIELDS]
    out += [(f"coating.{f}", coated) for f in COATING_FIELDS]
    out += [(f"water.{f}", [c for c in every if "immersion" in c[0] or c[0] == "fibers alone"])
            for f in LIQUID_FIELDS]
    out += [(f"ink.{f}", [c for c in every if "curl" in c[0]]) for f in LIQUID_FIELDS]
    out += [("dose", [c for c in every if "curl" in c[0]])]
    for law, fields in LAW_FIELDS.items():
        out += [(f"laws.{law}.paper.{f}", [c for c in every if c[1] == law]) for f in fields]
        out += [(f"laws.{law}.coating.{f}", [c for c in coated if c[1] == law])
                for f in fields]
    return out


def perturbed(path: str, factor: float) -> tuple[pins.Parameters, float]:
    """The pinned scenes' parameters with the one at ``path`` × ``factor``; its value."""
    base = pins.BASE
    parts = path.split(".")
    if parts[0] == "dose":
        return dataclasses.replace(base, dose=base.dose * factor), base.dose
    if parts[0] == "laws":
        law, layer, name = parts[1:]
        pair = list(base.laws[law])
        k = 0 if layer == "paper" else 1
        value = getattr(pair[k], name)
        pair[k] = dataclasses.replace(pair[k], **{name: value * factor})
        return dataclasses.replace(base, laws={**base.laws, law: tuple(pair)}), value
    owner, name = parts
    obj = getattr(base, owner)
    value = getattr(obj, name)
    return dataclasses.replace(base, **{owner: dataclasses.replace(obj, **{name: value * factor})}
                               ), value


def _run(task):
    path, factor, scene, law = task
    p = perturbed(path, factor)[0]
    t0 = time.perf_counter()
    try:
        q = pins.run(p, scene, law)
    except (mp.SolverError, ValueError) as exc:   # a failed case counts as every pin broken
        return task, {"error": f"{type(exc).__name__}: {exc}"}, time.perf_counter() - t0
    return task, q, time.perf_counter() - t0


def audit(factor: float, workers: int, out: pathlib.Path) -> list[dict]:
    params = parameters()
    tasks = [(path, factor, s, law) for path, cases in params for s, law in cases]
    results = {}
    t0 = time.perf_counter()
    with ProcessPoolExecutor(workers) as pool:
        for n, (task, q, _wall) in enumerate(pool.map(_run, tasks, chunksize=1), 1):
            results[task] = q
            if n % 20 == 0:
                print(f"{n}/{len(tasks)} runs, {time.perf_counter() - t0:.0f} s", flush=True)
    rows = []
    for path, cases in params:
        value = perturbed(path, factor)[1]
        checked = broken = 0
        scenes, changes, names = set(), [], []
        for s, law in cases:
            q = results[(path, factor, s, law)]
            for (ps, pl, name), (pin, tol) in pins.PINS.items():
                if (ps, pl) != (s, law):
                    continue
                checked += 1
                change = np.inf if "error" in q else abs(q[name] / pin - 1)
                changes.append(change)
                if not change <= tol:
                    broken += 1
                    scenes.add((s, law))
                    names.append(f"{s}/{law}/{name}")
        rows.append(dict(parameter=path, value=f"{value:.6g}", factor=factor,
                         pins_checked=checked, pins_broken=broken,
                         scenes_broken=len(scenes), smallest_change=f"{min(changes):.2e}",
                         largest_change=f"{max(changes):.2e}",
                         broken=" ".join(names)))
        print(f"{path:42s} {broken:3d}/{checked:3d} pins, {len(scenes):2d} scenes", flush=True)
    write_csv(out, rows)
    return rows


def pins_table(out: pathlib.Path) -> None:
    """Pinned values, their rtol-1e-9 change and their value on four times the nodes."""
    tight = mp.IDA(rtol=1e-9, atol=1e-11)
    fine = mp.Mesh(4 * pins.MESH.n_nodes)
    rows, literal = [], []
    for s, law in pins.cases():
        a = pins.run(pins.BASE, s, law)
        b = pins.run(pins.BASE, s, law, solver=tight)
        c = pins.run(pins.BASE, s, law, mesh=fine)
        ref = pins.closed_form_fiber_times() if s == "fibers alone" else {}
        for name, v in a.items():
            floor = abs(b[name] / v - 1)
            pinned, tol = pins.PINS[(s, law, name)]
            rows.append(dict(scene=s, law=law, quantity=name, value=f"{v:.10g}",
                             pinned=f"{pinned:.10g}", tolerance=f"{tol:g}",
                             rtol_1e9_change=f"{floor:.2e}",
                             fine_mesh_value=f"{c[name]:.10g}",
                             mesh_error=f"{abs(v / c[name] - 1):.2e}",
                             closed_form=f"{ref[name]:.10g}" if name in ref else ""))
            literal.append(f"    ({s!r}, {law!r}, {name!r}): {v:.10g},")
        print(f"{s} / {law} done", flush=True)
    write_csv(out, rows)
    print("PINS values:\n" + "\n".join(literal))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("step", choices=["pins", "audit"])
    ap.add_argument("--factor", type=float, default=1.003)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    if args.step == "pins":
        pins_table(RESULTS / "pins.csv")
    else:
        audit(args.factor, args.workers, RESULTS / "sensitivity_audit.csv")
    return 0


if __name__ == "__main__":
    sys.exit(main())
