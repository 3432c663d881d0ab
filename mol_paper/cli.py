"""The ``mol-paper`` command line.

::

    mol-paper run immersion|curl|wicking [--paper MondiCF] [--coating none|top|bottom|both]
              [--liquid ML4] [--t-end 10] [--dose 8.7e-6] [--length 0.05]
              [--inclination 0] [--stop-at X[,LEVEL]] [--set paper.porosity=0.5 ...] [--nodes N]
              [--rtol R] [--atol A] [--solver ida|be --dt DT] [--out result.nc|result.csv]
              [--plot fig.png]
    mol-paper sweep study.toml [--workers N] [--no-resume] [--quiet]
    mol-paper presets

Exit status: 0 success; 2 a usage error (a bad option, an option or parameter change
that would not enter the run, e.g. ``--coating-medium`` without ``--coating``, an
unknown parameter, a bad TOML key, an output file that cannot be written, a mesh too
large for the memory), printed in one line naming the option or key, before anything runs;
1 a failed simulation (``run``), or a study with at least one failed case
(``sweep``; the failed cases are listed and kept in the results file).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import textwrap
import tomllib
import warnings
from dataclasses import fields
from pathlib import Path
from typing import NamedTuple

from .problem import presets as P
from .problem.parameters import COATED_SIDES
from .problem.scenes import CURL_TEST_DOSE
from .studies.paths import PATH_FAMILIES
from .studies.sweep import OtherStudyFile
from .text import count

__all__ = ["main", "build_run", "Run", "BASE_KEYS", "STUDY_KEYS"]

PROG = "mol-paper"


class UsageError(Exception):
    """A bad command line or study file: reported in one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):   # one line, no usage dump
        raise UsageError(f"{self.prog}: error: {message} (see {self.prog} --help)")


# ---------------------------------------------------------------- shared: spec -> run

# the base-scene keys, shared by `run` (as --options) and the TOML's [base] table
BASE_KEYS = {
    "scene": "immersion | curl | wicking",
    "paper": f"paper preset ({', '.join(P.PAPERS)})",
    "coating": "coated sides: none | top | bottom | both",
    "coating_medium": f"coating preset ({', '.join(P.COATINGS)})",
    "liquid": "liquid preset (DW, ML1…ML4); default DW (immersion), ML4 (curl)",
    "dose": "curl test: liquid per area [m³/m²] (default 8.7e-6)",
    "length": "wicking: strip length [m] (default 0.05)",
    "inclination": "wicking: angle above the horizontal [°] (default 0; 90: rise)",
    "stop_at": "wicking: stop when the front (level 0.5: half-way from the initial "
               "effective saturation to full) reaches this position [m], or "
               "[position, level]",
    "t_end": "simulated time [s]",
    "nodes": "mesh nodes of the solved domain",
    "grading": "mesh grading in [0, 1)",
    "solver": "ida | be (backward Euler)",
    "rtol": "IDA relative tolerance",
    "atol": "IDA absolute tolerance",
    "dt": "backward-Euler step [s]",
    "outputs_per_decade": "output times per decade of log time",
    "set": "parameter changes {path: value}, e.g. paper.porosity = 0.5",
}
# (to vary sheet.coated_sides, give a coated base, e.g. coating = "both": an uncoated
# base has no coating medium to put on)
STUDY_KEYS = {
    "mode": "product | zip",
    "quantities": "names of quantities of interest (mol-paper presets lists them)",
    "out": "JSON-lines results file (one line per case; resumable)",
    "csv": "CSV table of the results",
    "plot": "figure of the first quantity vs each varied parameter (type 6.11)",
    "workers": "worker processes (default: cores)",
    "resume": "skip cases already in `out` (default true)",
}


def _number(where: str, value, *, integer=False, low=0.0):
    """``value`` as a finite number above ``low`` (``low=-inf``: any finite number, the
    dataclass it goes into checks its range); a UsageError naming ``where`` otherwise."""
    kind = "an integer" if integer else "a number"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise UsageError(f"{where} = {value!r} is not {kind}")
    if not math.isfinite(value):
        raise UsageError(f"{where} = {value!r} must be finite")
    if integer and not float(value).is_integer():
        raise UsageError(f"{where} = {value!r} is not an integer")
    if not value > low:
        raise UsageError(f"{where} = {value!r} must be > {low:g}")
    return int(value) if integer else float(value)


def _choice(where: str, value, choices):
    if value not in choices:
        raise UsageError(f"{where} = {value!r} must be one of {', '.join(choices)}")
    return value


def _preset(where: str, value, lookup, hint: str = ""):
    try:
        return lookup(value)
    except ValueError as err:
        raise UsageError(f"{where}: {err}{hint}") from None


def _build(where: str, make):
    """``make()``, with its ValueError reported as a UsageError naming ``where``."""
    try:
        return make()
    except ValueError as err:
        raise UsageError(f"{where}: {err}") from None


class Run(NamedTuple):
    """A run built from a base-scene spec: what :func:`mol_paper.simulate` takes."""

    scene: object
    t_end: float
    t_eval: object
    solver: object
    mesh: object
    options: object


def build_run(spec: dict, where=lambda k: k, where_set=None) -> Run:
    """The :class:`Run` of a base-scene spec (keys of BASE_KEYS): scene, t_end, output
    times, solver, mesh and transport options.

    ``where(key)`` names a key in messages (``--t-end`` or ``base.t_end``),
    ``where_set(path, value)`` one parameter change (``--set paper.porosity=abc``).
    """
    if where_set is None:
        def where_set(path, value):
            return f'{where("set")}."{path}" = {value!r}'

    import mol_paper as mp

    from .integrate import output_count
    from .studies.paths import application_order, apply
    from .studies.sweep import output_times
    for key in spec:
        if key not in BASE_KEYS:
            raise UsageError(f"unknown key {where(key)!r}; known: "
                             f"{', '.join(where(k) for k in BASE_KEYS)}")
    scene = _base_scene(spec, where, where_set)
    t_end = _number(where("t_end"), spec.get("t_end", 10.0))
    name = _choice(where("solver"), spec.get("solver", "ida"), ("ida", "be"))
    if name == "ida":
        if spec.get("dt") is not None:
            raise UsageError(f"{where('dt')} applies to --solver be only")
        kw = {}
        for k in ("rtol", "atol"):
            if spec.get(k) is not None:
                kw[k] = _number(where(k), spec[k], low=-math.inf)
                _build(where(k), lambda k=k: mp.IDA(**{k: kw[k]}))
        solver = mp.IDA(**kw)
    else:
        for k in ("rtol", "atol"):
            if spec.get(k) is not None:
                raise UsageError(f"{where(k)} applies to --solver ida only")
        dt = spec.get("dt")
        solver = mp.BackwardEuler() if dt is None else _build(
            where("dt"), lambda: mp.BackwardEuler(dt=_number(where("dt"), dt, low=-math.inf)))
    mesh_kw = {}
    if spec.get("nodes") is not None:
        n = _number(where("nodes"), spec["nodes"], integer=True, low=-math.inf)
        mesh_kw["n_nodes"] = _build(where("nodes"), lambda: mp.Mesh(n_nodes=n)).n_nodes
    if spec.get("grading") is not None:
        g = _number(where("grading"), spec["grading"], low=-math.inf)
        mesh_kw["grading"] = _build(where("grading"), lambda: mp.Mesh(grading=g)).grading
    mesh = mp.Mesh(**mesh_kw)
    changes = spec.get("set") or {}
    if not isinstance(changes, dict):
        raise UsageError(f"{where('set')} must be a table of path = value")
    run = (scene, mesh, solver, mp.TransportOptions())
    try:
        changes = application_order(changes)   # a whole medium before its fields
    except ValueError as err:
        raise UsageError(f"{where('set')}: {err}") from None
    for path, value in changes.items():   # one at a time, to name the one that fails
        try:
            run = apply(run[0], {path: value}, mesh=run[1], solver=run[2], options=run[3])
        except ValueError as err:   # (the path is named already)
            msg = str(err).removeprefix(f"parameter {path!r}: ")
            raise UsageError(f"{where_set(path, value)}: {msg}"
                             f"{_coating_hint(run[0], path, where, where_set)}") from None
    scene, mesh, solver, options = run
    _check_coating_changes(scene, changes, where, where_set)
    _check_density_changes(scene, changes, where, where_set)
    _check_rounding(solver, options, changes, where, where_set)
    per_decade = _number(where("outputs_per_decade"), spec.get("outputs_per_decade", 50),
                         integer=True)
    # the memory check counts the outputs first: 1e8 per decade is gigabytes of times
    _check_memory((scene, mesh, solver, options), output_count(t_end, per_decade),
                  changes, where, where_set)
    return Run(scene, t_end, output_times(t_end, per_decade), solver, mesh, options)


def _coating_path(path: str) -> bool:
    """True if ``path`` changes the coating medium (``coating``, ``coating.<field>…``)."""
    head, *rest = path.split(".")
    return head == "coating" or (head == "scene" and rest == ["coating"])


def _coating_hint(scene, path: str, where, where_set) -> str:
    """How to give a coating layer here, for a refused change that needs one (a coated
    side or a coating field on a sheet without a coating medium), else ``""``."""
    if scene.domain != "sheet" or scene.sheet.coating is not None:
        return ""
    if path in ("sheet.coated_sides", "coated_sides"):
        return (f"; here: {where('coating')} top|bottom|both [{where('coating_medium')} "
                f"NAME], or {where_set('coating', 'Coating')}")
    if _coating_path(path) and "." in path.removeprefix("scene."):
        return (f"; here: {where('coating')} top|bottom|both [{where('coating_medium')} "
                f"NAME] coats the sheet with a coating preset, whose fields this changes")
    return ""


def _check_coating_changes(scene, changes: dict, where, where_set) -> None:
    """Refuse a change of the coating medium that no face carries in the end: an
    uncoated sheet (coated sides none) would run as if it had not been given."""
    if scene.domain != "sheet" or scene.sheet.coated_sides != "none":
        return
    for path, value in changes.items():
        if not _coating_path(path) or (
                "." not in path.removeprefix("scene.")
                and (value is None or str(value).strip().lower() == "none")):
            continue   # (coating = none: no coating medium, consistent with no side)
        raise UsageError(
            f"{where_set(path, value)}: the sheet is uncoated (coated sides none), so this "
            f"change of its coating would not enter the run; coat a face: "
            f"{where('coating')} top|bottom|both, or set sheet.coated_sides (top, bottom "
            "or both) after this change")


def _check_density_changes(scene, changes: dict, where, where_set) -> None:
    """Refuse a change of the liquid's density on a horizontal strip: gravity does not
    act along it, so the run would be the same (through a sheet the parameter path is
    refused already)."""
    if scene.domain != "strip" or scene.inclination_deg != 0.0 or \
            "liquid.density" not in changes:
        return
    raise UsageError(f"{where_set('liquid.density', changes['liquid.density'])}: the strip "
                     "is horizontal (inclination 0°), so gravity does not act along it and "
                     "the density would not enter the run; incline it: "
                     f"{where('inclination')} ANGLE, or leave the density out")


def _base_scene(spec: dict, where, where_set):
    """The scene of a base-scene spec: an immersion, a curl test or a wicking strip."""
    import mol_paper as mp
    kind = _choice(where("scene"), spec.get("scene", "immersion"),
                   ("immersion", "curl", "wicking"))
    for key in ("length", "inclination", "stop_at"):
        if kind != "wicking" and spec.get(key) is not None:
            raise UsageError(f"{where(key)} applies to the wicking strip only")
    paper = _preset(where("paper"), spec.get("paper", "MondiCF"), P.paper)
    sides = _choice(where("coating"), spec.get("coating", "none"), COATED_SIDES)
    if kind != "wicking" and sides == "none" and spec.get("coating_medium") is not None:
        raise UsageError(f"{where('coating_medium')} applies to a coated sheet only, and "
                         f"without {where('coating')} top|bottom|both the sheet is uncoated: "
                         f"give {where('coating')} top|bottom|both, or leave "
                         f"{where('coating_medium')} out")
    coating = _preset(where("coating_medium"), spec.get("coating_medium", "Coating"), P.coating,
                      " (another coating: change the preset's fields, the parameter paths "
                      f"coating.<field>, e.g. {where_set('coating.thickness', 5e-06)})")
    liquid = _preset(where("liquid"), spec.get("liquid", "ML4" if kind == "curl" else "DW"),
                     P.liquid)
    if kind == "wicking":
        return _wicking(spec, where, paper, liquid)
    sheet = _build(where("coating"), lambda: mp.Sheet(
        paper, None if sides == "none" else coating, sides))
    if kind == "curl":
        dose = _number(where("dose"), spec.get("dose", CURL_TEST_DOSE),
                       low=-math.inf)
        return _build(where("dose"), lambda: mp.CurlTest(sheet, liquid, dose=dose))
    if "dose" in spec and spec["dose"] is not None:
        raise UsageError(f"{where('dose')} applies to the curl test only")
    return mp.Immersion(sheet, liquid)


def _wicking(spec: dict, where, medium, liquid):
    """The :class:`~mol_paper.Wicking` strip of a base-scene spec (its ``length``,
    ``inclination`` and ``stop_at``; a ``coating`` or ``dose`` is refused)."""
    import mol_paper as mp
    if spec.get("coating", "none") != "none":
        raise UsageError(f"{where('coating')}: a wicking strip is one medium, not a coated "
                         "sheet (leave the coating out, or none)")
    if spec.get("dose") is not None:
        raise UsageError(f"{where('dose')} applies to the curl test only")
    if spec.get("coating_medium") is not None:
        raise UsageError(f"{where('coating_medium')} applies to a coated sheet only: a "
                         "wicking strip is one medium (change it with --paper or "
                         "medium.<field>)")
    length = _number(where("length"), spec.get("length", 0.05), low=-math.inf)
    beta = _number(where("inclination"), spec.get("inclination", 0.0), low=-math.inf)
    stop = _stop_at(where("stop_at"), spec.get("stop_at"))
    scene = None
    for key, kw in (("length", dict(length=length)),   # the first bad one is named
                    ("inclination", dict(length=length, inclination_deg=beta)),
                    ("stop_at", dict(length=length, inclination_deg=beta, stop_at=stop))):
        scene = _build(where(key), lambda kw=kw: mp.Wicking(medium, liquid, **kw))
    return scene


def _stop_at(name: str, value):
    """A wicking strip's ``stop_at`` from an option or TOML value: a position [m], a
    pair ``position, level`` (text ``"0.001,0.3"`` or a list), or None / ``none``."""
    from .studies.paths import parse_stop_at
    if isinstance(value, str):
        try:
            return parse_stop_at(value)
        except ValueError as err:
            raise UsageError(f"{name} {value!r}: {err}") from None
    if isinstance(value, (list, tuple)):
        if len(value) != 2:
            raise UsageError(f"{name} = {value!r}: give a position or [position, level]")
        return tuple(_number(name, v, low=-math.inf) for v in value)
    return None if value is None else _number(name, value, low=-math.inf)


def _kink_path(changes: dict):
    """The last of ``changes`` (path → value) that sets the kink smoothing, or None."""
    return next((p for p in reversed(list(changes))
                 if p.rsplit(".", 1)[-1] == "kink_smoothing"), None)


def _check_rounding(solver, options, changes: dict, where, where_set) -> None:
    """``check_rounding`` (``from mol_paper.simulate import check_rounding``), its
    refusal a UsageError naming the change that set the kink smoothing and backward
    Euler as an option (``--solver be``, or ``base.solver = "be"`` in a study file)."""
    from .simulate import check_rounding
    try:
        check_rounding(solver, options, backward_euler=_solver_be(where))
    except ValueError as err:
        path = _kink_path(changes)
        what = where("set") if path is None else where_set(path, changes[path])
        raise UsageError(f"{what}: {err}") from None


def _solver_be(where) -> str:
    """How backward Euler is chosen, as ``where`` names the solver key."""
    key = where("solver") or "solver"
    return f"{key} be" if key.startswith("--") else f'{key} = "be"'


def _check_memory(run: tuple, n_outputs: int, changes: dict, where, where_set) -> None:
    """``check_memory`` (``from mol_paper.simulate import check_memory``) of ``run`` =
    (scene, mesh, solver, options) with ``n_outputs`` output times, its refusal a
    UsageError naming the option that sets the larger part."""
    from .simulate import check_memory
    scene, mesh, solver, options = run
    try:
        check_memory(scene, n_outputs, solver=solver, mesh=mesh, options=options)
    except ValueError as err:
        msg = str(err)
        key = next((k for p, k in _SIMULATE_ERRORS.items() if msg.startswith(p)), None)
        if key == "nodes" and "mesh.n_nodes" in changes:
            raise UsageError(f"{where_set('mesh.n_nodes', changes['mesh.n_nodes'])}: "
                             f"{msg}") from None
        raise UsageError(f"{where(key)}: {msg}" if key else msg) from None


def _parse_set(items) -> dict:
    """``PATH=VALUE`` items as ``{path: text}``: the text is converted to the type of
    the field it sets (:func:`mol_paper.studies.paths.apply`)."""
    out = {}
    for item in items or []:
        if "=" not in item:
            raise UsageError(f"--set {item!r}: write PATH=VALUE, e.g. paper.porosity=0.5")
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out


# ---------------------------------------------------------------- commands

def _summary(sol) -> str:
    from .analysis.quantities import DEFAULT, evaluate
    mb = float(abs(sol.mass_balance_error).max() / max(sol.absorbed_volume[-1], 1e-300))

    def t(v):
        return "–" if math.isnan(v) else f"{v:.4g} s"
    st = sol.stats
    if sol.scene.domain == "strip":
        hit = sol.events.get("front_reached")
        stop = ("" if sol.scene.stop_at is None
                else f"front reached {sol.scene.stop_at[0]:g} m at {t(hit)}; " if hit is not None
                else f"stop_at {sol.scene.stop_at[0]:g} m not reached by t_end; ")
        level = sol.scene.front_level
        return (f"wetted length (front level {level:g}) "
                f"{sol.front_position(level)[-1] * 1e3:.4g} mm, "
                f"uptake {sol.absorbed_volume[-1]:.4g} m³/m², inlet flux "
                f"{sol.inlet_flux[-1]:.4g} m/s at t = {sol.t[-1]:.4g} s; {stop}"
                f"mass balance {mb:.1e}; {count(st.get('steps'), 'step')}{_restarts(st)}, "
                f"{st.get('wall_time', math.nan):.2f} s wall")
    q = evaluate(sol, DEFAULT)
    if sol.scene.is_mirror_symmetric:
        curl = "curvature 0 (mirror-symmetric scene)"
    else:
        curl = (f"κ extreme {q['curvature_extreme']:.4g} 1/m at "
                f"{t(q['t_curvature_max'])}")
    # only a scene with doses has a dose time
    dose = (f"dose absorbed at {t(q['t_dose_absorbed'])}; " if sol.scene.dose_names()
            else "")
    return (f"paper wets at {t(q['t_penetration'])}; fibers 50 % at {t(q['t_fiber_50'])}, "
            f"95 % at {t(q['t_fiber_95'])}; {dose}"
            f"strain final {q['strain_final']:.4g}, max {q['strain_max']:.4g}; {curl}; "
            f"mass balance {mb:.1e}; {count(st.get('steps'), 'step')}{_restarts(st)}, "
            f"{st.get('wall_time', math.nan):.2f} s wall")


def _restarts(stats: dict) -> str:
    """`` (N IDA restarts)`` when IDA restarted from an in-bounds state, else ``""``."""
    n = stats.get("restarts", 0)
    return f" ({n} IDA restart{'s' if n != 1 else ''} after a step out of bounds)" if n else ""


def _mesh_text(stats: dict, mesh) -> str:
    """The mesh as asked and as used, and the output points (a mirrored half has
    ``2 n − 1`` of them)."""
    n = stats.get("mesh_nodes")
    text = f"{n} mesh nodes"
    if n != mesh.n_nodes:
        text += f" (asked {mesh.n_nodes}; layers get whole elements, ≥ 2 each)"
    if stats.get("solved_domain") == "half":
        text += f" on the half sheet, mirrored to {stats.get('output_points')} output points"
    return text


def _file_type(path: Path) -> str:
    """What is wrong with the suffix of ``path``, for a refusal."""
    return (f"unknown file type {path.suffix!r}" if path.suffix
            else "no file type (the name has no suffix)")


def _check_output(flag: str, name: str, suffixes) -> Path:
    """The output file ``name`` of ``flag``, checked before the run: a known suffix
    (any case) and an existing, writable folder."""
    path = Path(name)
    if path.suffix.lower() not in suffixes:
        raise UsageError(f"{flag} {name!r}: {_file_type(path)}; give one of "
                         f"{', '.join(suffixes)}")
    folder = path.parent
    if not folder.is_dir():
        raise UsageError(f"{flag} {name!r}: folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK) or (path.exists() and (path.is_dir() or
                                                              not os.access(path, os.W_OK))):
        raise UsageError(f"{flag} {name!r}: cannot write there")
    return path


def _figure_suffixes() -> tuple[str, ...]:
    from matplotlib.figure import Figure
    return tuple("." + k for k in Figure().canvas.get_supported_filetypes())


class _OneLineWarnings(warnings.catch_warnings):
    """Warnings printed as ``mol-paper: warning: Category: message`` (once each)."""

    def __enter__(self):
        out = super().__enter__()
        warnings.simplefilter("default")

        def show(message, category, filename, lineno, file=None, line=None):
            print(f"{PROG}: warning: {category.__name__}: {message}", file=sys.stderr)
        warnings.showwarning = show
        return out


# simulate's input errors that start with a dataclass field → the option setting it
_SIMULATE_ERRORS = {"Mesh.n_nodes": "nodes", "dose ": "dose", "t_eval": "outputs_per_decade"}


def cmd_run(args) -> int:
    import mol_paper as mp

    from . import io, plots
    spec = {"scene": args.scene, "paper": args.paper, "coating": args.coating,
            "coating_medium": args.coating_medium, "liquid": args.liquid,
            "t_end": args.t_end, "dose": args.dose, "length": args.length,
            "inclination": args.inclination, "stop_at": args.stop_at, "nodes": args.nodes,
            "grading": args.grading, "solver": args.solver, "rtol": args.rtol,
            "atol": args.atol, "dt": args.dt, "outputs_per_decade": args.outputs_per_decade,
            "set": _parse_set(args.set)}
    spec = {k: v for k, v in spec.items() if v is not None}
    flag = {"t_end": "--t-end", "coating_medium": "--coating-medium",
            "outputs_per_decade": "--outputs-per-decade", "scene": "scene",
            "stop_at": "--stop-at"}

    def where(k):
        return flag.get(k, f"--{k}")
    run = build_run(spec, where, lambda p, v: f"--set {p}={v}")
    # outputs are checked before the run, not after it
    out = None if args.out is None else _check_output("--out", args.out, io.SAVE_SUFFIXES)
    if out is not None and out.suffix.lower() == ".nc":
        try:
            io.require_xarray()
        except ImportError as err:
            raise UsageError(f"--out {args.out!r}: {err}") from None
    plot = None if args.plot is None else _check_output("--plot", args.plot,
                                                        _figure_suffixes())
    with _OneLineWarnings():
        try:
            sol = mp.simulate(run.scene, run.t_end, t_eval=run.t_eval, solver=run.solver,
                              mesh=run.mesh, options=run.options)
        except mp.SolverError as err:
            print(f"{PROG} run: simulation failed: {err}", file=sys.stderr)
            return 1
        except ValueError as err:   # refused before the integration starts
            msg = str(err)
            key = next((k for p, k in _SIMULATE_ERRORS.items() if msg.startswith(p)), None)
            if key == "nodes" and "mesh.n_nodes" in spec.get("set", {}):
                raise UsageError(f"--set mesh.n_nodes: {msg}") from None
            raise UsageError(f"{where(key)}: {msg}" if key else msg) from None
        if isinstance(run.scene, mp.Wicking):
            what = (f"Wicking strip of {run.scene.medium.name}, {run.scene.length:g} m at "
                    f"{run.scene.inclination_deg:g}°")
        else:
            sides = run.scene.sheet.coated_sides
            what = (f"{type(run.scene).__name__} of {run.scene.sheet.paper.name} "
                    + ("(uncoated)" if sides == "none" else f"(coated: {sides})"))
        print(f"{what} in {run.scene.liquid.name}, t_end {run.t_end:g} s, "
              f"{_mesh_text(sol.stats, run.mesh)}: {_summary(sol)}")
        if out is not None:
            if out.suffix.lower() == ".csv":
                io.save_csv(sol, out)
            else:
                io.save(sol, out)
            print(f"  saved {out}")
        if plot is not None:
            plots.summary(sol, plot)
            print(f"  figure {plot}")
    return 0


def _read_study(path: Path) -> dict:
    try:
        with path.open("rb") as fh:
            doc = tomllib.load(fh)
    except FileNotFoundError:
        raise UsageError(f"{path}: no such file") from None
    except tomllib.TOMLDecodeError as err:
        raise UsageError(f"{path}: not valid TOML: {err}") from None
    for key in doc:
        if key not in ("base", "vary", "study"):
            raise UsageError(f"{path}: unknown table or key {key!r}; use [base], [vary], "
                             "[study]")
    if not isinstance(doc.get("vary"), dict) or not doc["vary"]:
        raise UsageError(f"{path}: [vary] is missing or empty: give path = [values, …]")
    for key in doc.get("study", {}):
        if key not in STUDY_KEYS:
            raise UsageError(f"{path}: unknown key 'study.{key}'; known: "
                             f"{', '.join('study.' + k for k in STUDY_KEYS)}")
    return doc


def cmd_sweep(args) -> int:
    from .analysis.quantities import DEFAULT, check_names
    from .studies.sweep import cases, sweep
    path = Path(args.study)
    doc = _read_study(path)
    base = doc.get("base", {})
    if not isinstance(base, dict):
        raise UsageError(f"{path}: 'base' must be a table")
    run = build_run(base, lambda k: f"base.{k}")
    scene, t_end, mesh = run.scene, run.t_end, run.mesh
    study = doc.get("study", {})
    mode = _choice("study.mode", study.get("mode", "product"), ("product", "zip"))
    try:
        names = check_names(study.get("quantities", DEFAULT))
    except ValueError as err:
        raise UsageError(f"study.quantities: {err}") from None
    vary = doc["vary"]
    for key, values in vary.items():
        if not isinstance(values, list) or not values:
            raise UsageError(f"vary.{key} = {values!r} must be a non-empty list of values")
    try:
        specs = cases(vary, mode)
    except ValueError as err:
        raise UsageError(f"[vary]: {err}") from None
    _check_cases(run, specs)
    n = len(specs)
    # 0 is refused like any count below 1 (not read as "all cores": omit the key for that)
    if args.workers is not None:
        workers = _number("--workers", args.workers, integer=True)
    elif study.get("workers") is not None:
        workers = _number("study.workers", study["workers"], integer=True)
    else:
        workers = None
    resume = _study_resume(study) and not args.no_resume
    out, csv_path, plot_path = _study_outputs(study, path)
    # --quiet: errors only (failed cases and a figure that could not be drawn, on stderr)
    say = (lambda *a, **k: None) if args.quiet else print
    say(f"{path.name}: {count(n, 'case')} of {type(scene).__name__} ({mode} of "
        f"{', '.join(vary)}), t_end {t_end:g} s, {mesh.n_nodes} nodes, "
        f"workers {workers or 'all cores'}; results → {out}")
    try:
        result = sweep(scene, vary, t_end=t_end, mode=mode, quantities=names,
                       t_eval=run.t_eval, solver=run.solver, mesh=mesh, options=run.options,
                       workers=workers, out=out, resume=resume,
                       progress=False if args.quiet else None)
    except OtherStudyFile as err:   # the way out the command line offers
        raise UsageError(err.way_out("another file (study.out)",
                                     "--no-resume (study.resume = false)")) from None
    except ValueError as err:   # e.g. an unreadable results file
        raise UsageError(str(err)) from None
    _report_sweep(result, names[0], csv_path, plot_path, say, table=not args.quiet)
    return 1 if result.failed else 0


def _check_cases(run: Run, specs: list[dict]) -> None:
    """Build every case of a study before anything is printed or run: an unknown path
    or an out-of-range value is a usage error naming the path and the value, as for
    ``--set`` (the Python :func:`~mol_paper.studies.sweep.sweep` instead records a bad
    value as that case's failure)."""
    from .studies.paths import ParameterPathError, application_order, apply

    def base(k):
        return f"base.{k}"

    def base_set(p, v):
        return f'base.set."{p}" = {v!r}'
    for spec in specs:
        scene, mesh, solver, options = run.scene, run.mesh, run.solver, run.options
        try:
            ordered = application_order(spec)   # as sweep applies them
        except ParameterPathError as err:
            raise UsageError(f"[vary]: {err}") from None
        for path, value in ordered.items():   # one at a time, to name the one that fails
            try:
                scene, mesh, solver, options = apply(scene, {path: value}, mesh=mesh,
                                                     solver=solver, options=options)
            except ParameterPathError as err:   # the path is wrong whatever the value
                raise UsageError(f"vary.{path}: {err}"
                                 f"{_coating_hint(scene, path, base, base_set)}") from None
            except ValueError as err:
                msg = str(err).removeprefix(f"parameter {path!r}: ")
                raise UsageError(f'vary."{path}" = {value!r}: {msg}'
                                 f"{_coating_hint(scene, path, base, base_set)}") from None
        _check_rounding(solver, options, spec, lambda k: f"base.{k}",
                        lambda p, v: f'vary."{p}" = {v!r}')


def _study_resume(study: dict) -> bool:
    """``study.resume`` of a study file: a boolean or its text (default true)."""
    from .studies.paths import parse_bool
    resume = study.get("resume", True)
    if isinstance(resume, str):
        try:
            resume = parse_bool(resume)
        except ValueError as err:
            raise UsageError(f"study.resume: {err}") from None
    if not isinstance(resume, bool):
        raise UsageError(f"study.resume = {resume!r} must be true or false")
    return resume


def _study_outputs(study: dict, path: Path) -> tuple[Path, Path | None, Path | None]:
    """The results file, table and figure of a study file at ``path`` (relative to its
    folder), checked: the results file ``.jsonl`` / ``.ndjson``, the table ``.csv``, a
    known figure type, two different files, folders that exist."""
    from .formats import check_output_path
    from .studies.sweep import RESULTS_SUFFIXES
    here = path.parent
    out = here / study.get("out", path.with_suffix(".jsonl").name)
    csv_path = here / study["csv"] if "csv" in study else None
    plot_path = here / study["plot"] if "plot" in study else None
    if csv_path is not None and csv_path.resolve() == out.resolve():
        raise UsageError(f"study.out and study.csv are the same file {study['csv']!r}: the "
                         "results file (JSON lines, read again on resume) and the table "
                         "must be two files")
    if plot_path is not None and plot_path.suffix.lower() not in _figure_suffixes():
        raise UsageError(f"study.plot = {study['plot']!r}: {_file_type(plot_path)}; give "
                         f"one of {', '.join(_figure_suffixes())}")
    for key, p, suffixes in (("out", out, RESULTS_SUFFIXES), ("csv", csv_path, (".csv",)),
                             ("plot", plot_path, None)):
        if p is not None:   # folders are not created: a typo must not grow a tree
            try:
                check_output_path(p, suffixes, f"study.{key}")
            except ValueError as err:
                raise UsageError(str(err)) from None
    return out, csv_path, plot_path


def _report_sweep(result, quantity: str, csv_path, plot_path, say, *, table: bool) -> None:
    """Print a finished sweep's counts (failed cases on stderr) and table, write its CSV
    table and its figure of ``quantity`` where the study file asks for them."""
    from . import plots
    wall = [r.wall_time for r in result if math.isfinite(r.wall_time)]   # failed too
    resumed = sum(r.resumed for r in result)
    say(f"  {len(result) - len(result.failed)} ok, {len(result.failed)} failed"
        + (f" ({resumed} read from the results file, {len(result) - resumed} run now)"
           if resumed else "")
        + f"; case wall time total {sum(wall):.3g} s")
    for r in result.failed:
        print(f"  failed case {r.index} {r.parameters}: {r.error}", file=sys.stderr)
    if table:
        _print_table(result)
    if csv_path is not None:
        result.to_csv(csv_path)
        say(f"  table {csv_path}")
    if plot_path is not None:
        try:
            plots.plot_sweep(result, quantity, path=plot_path)
            say(f"  figure {plot_path}")
        except ValueError as err:
            print(f"  no figure: {err}", file=sys.stderr)


def _print_table(result):
    cols = [*result.parameters, *result.quantities]
    rows = [[_cell(r.row()[c]) for c in cols] for r in result]
    width = [max(len(c), *(len(row[j]) for row in rows)) for j, c in enumerate(cols)]
    print("  " + "  ".join(c.rjust(w) for c, w in zip(cols, width, strict=True)))
    for row in rows:
        print("  " + "  ".join(v.rjust(w) for v, w in zip(row, width, strict=True)))


def _cell(v) -> str:
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.4g}"
    return str(v)


def _preset_value(v, name: str = "retention") -> str:
    """A medium field for the presets table (None: ``linear`` for the retention law,
    ``eq. D.12`` for the permeability)."""
    if v is None:
        return {"retention": "linear", "permeability": "eq. D.12"}.get(name, "–")
    if isinstance(v, (int, float)):
        return f"{v:.6g}"
    return type(v).__name__


def _aligned(rows, right) -> list[str]:
    """Rows of cells as lines of columns, each as wide as its widest cell; the columns
    whose index is in ``right`` right-aligned (numbers), the others left-aligned."""
    width = [max(len(r[j]) for r in rows) for j in range(len(rows[0]))]
    return ["  " + "  ".join(c.rjust(w) if j in right else c.ljust(w)
                             for j, (c, w) in enumerate(zip(r, width, strict=True))).rstrip()
            for r in rows]


def cmd_presets(args) -> int:
    from .analysis.quantities import REGISTRY
    from .problem.parameters import LIQUID_UNITS, MEDIUM_UNITS, Liquid, Medium
    media = {**P.PAPERS, **P.COATINGS}
    names = [f.name for f in fields(Medium) if f.name != "name"]
    print("Media (paper.<field> / coating.<field> parameter paths):")
    rows = [["field", "unit", *media]]
    rows += [[n, MEDIUM_UNITS.get(n, ""), *(_preset_value(getattr(m, n), n)
                                            for m in media.values())]
             for n in names]
    print("\n".join(_aligned(rows, right=set(range(2, 2 + len(media))))))
    print("\nLiquids (liquid.<field> parameter paths; liquid = name):")
    liquid_fields = [f.name for f in fields(Liquid) if f.name != "name"]
    rows = [["name", *(f"{n} [{LIQUID_UNITS[n]}]" for n in liquid_fields)]]
    rows += [[name, *(f"{getattr(liq, n):.4g}" for n in liquid_fields)]
             for name, liq in P.LIQUIDS.items()]
    print("\n".join(_aligned(rows, right=set(range(1, 1 + len(liquid_fields))))))
    print("\nQuantities (sweep quantities):")
    rows = [["name", "unit", "meaning"]] + [[n, q.unit, q.description] for n, q in REGISTRY.items()]
    print("\n".join(_aligned(rows, right=set())))
    return 0


# ---------------------------------------------------------------- parser

def _parser() -> _Parser:
    ap = _Parser(prog=PROG, description="Ink penetration into plain and coated paper: "
                 "single runs, parameter studies, presets.")
    ap.add_argument("--version", action="store_true", help="print the version and exit")
    sub = ap.add_subparsers(dest="command", metavar="{run,sweep,presets}", parser_class=_Parser)

    r = sub.add_parser("run", help="simulate one scene", description=(
        "Simulate one scene and print its quantities of interest. Defaults: MondiCF, no "
        "coating, liquid DW (immersion) or ML4 (curl), t_end 10 s, IDA, 200 nodes."))
    r.add_argument("scene", choices=("immersion", "curl", "wicking"),
                   help="immersion, curl test or wicking strip (dipped at one end)")
    r.add_argument("--paper", help=f"paper preset: {', '.join(P.PAPERS)} (default MondiCF)")
    r.add_argument("--coating", choices=COATED_SIDES, help="coated sides (default none)")
    r.add_argument("--coating-medium", metavar="NAME",
                   help=f"coating preset: {', '.join(P.COATINGS)} (default Coating; "
                   "another coating: its fields with --set coating.<field>=VALUE)")
    r.add_argument("--liquid", help=f"liquid preset: {', '.join(P.LIQUIDS)}")
    r.add_argument("--t-end", type=float, help="simulated time [s] (default 10)")
    r.add_argument("--dose", type=float, help="curl test: liquid per area [m³/m²] "
                   "(default 8.7e-6)")
    r.add_argument("--length", type=float, help="wicking: strip length [m] (default 0.05)")
    r.add_argument("--inclination", type=float, help="wicking: angle above the horizontal "
                   "[°] (default 0; 90: capillary rise)")
    r.add_argument("--stop-at", metavar="X[,LEVEL]", help="wicking: stop when the front "
                   "(level 0.5, or LEVEL: the fraction of the rise from the initial effective "
                   "saturation to full) reaches the position X [m], e.g. 0.001,0.3")
    r.add_argument("--set", action="append", metavar="PATH=VALUE",
                   help="change a parameter (repeatable), e.g. paper.porosity=0.5, "
                   "options.exchange=weak_form, exploit_symmetry=no; PATH is one of "
                   + ", ".join(PATH_FAMILIES) + " (booleans: true/false/yes/no/1/0)")
    r.add_argument("--nodes", type=int, help="mesh nodes of the solved domain (default 200)")
    r.add_argument("--grading", type=float, help="mesh grading in [0, 1) (default 0.8)")
    r.add_argument("--solver", choices=("ida", "be"), help="IDA (default) or backward Euler")
    r.add_argument("--rtol", type=float, help="IDA relative tolerance (default 1e-4); "
                   "below ~1e-6 it tightens the result only with a lower --atol (the "
                   "absolute tolerance dominates)")
    r.add_argument("--atol", type=float, help="IDA absolute tolerance (default 1e-6)")
    r.add_argument("--dt", type=float, help="backward-Euler step [s], uniform when given "
                   "(default: 1e-4 uniform through a sheet; along a strip a geometric "
                   "grid from 1e-4 growing ×1.02 per step)")
    r.add_argument("--outputs-per-decade", type=int, help="output times per decade (default 50)")
    r.add_argument("--out", help="save the solution: .nc (NetCDF, needs xarray) or .csv "
                   "(scalar time series)")
    r.add_argument("--plot", help="save a summary figure: immersion and curl test: "
                   "profiles, mean saturations, strain, curvature; wicking: profiles along "
                   "the strip, wetted length and uptake vs √t")
    r.epilog = ("exit status: 0 done; 1 the simulation failed; 2 a usage error (one line, "
                "before the run)")
    r.set_defaults(func=cmd_run)

    s = sub.add_parser("sweep", help="run a parameter study from a TOML file",
                       description=textwrap.fill(
        "Run a parameter study described by a TOML file with tables [base] ("
        + ", ".join(BASE_KEYS) + "), [vary] (path = [values]) and [study] ("
        + ", ".join(STUDY_KEYS) + "). Parameter paths ([vary] and base.set): "
        + ", ".join(PATH_FAMILIES) + ". Paths in [study] are relative to the TOML file. "
        "Finished cases are kept in the results file; running again resumes. Exit "
        "status: 0 all cases ok; 1 at least one case failed (listed, and run again on "
        "resume); 2 a usage error (one line, before anything runs).", 88),
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=_EXAMPLE_TOML)
    s.add_argument("study", help="the study's TOML file")
    s.add_argument("--workers", type=int, help="worker processes (overrides study.workers)")
    s.add_argument("--no-resume", action="store_true", help="recompute every case")
    s.add_argument("--quiet", action="store_true", help="print errors only (failed cases, "
                   "on stderr): no header, progress bar, summary or table")
    s.set_defaults(func=cmd_sweep)

    p = sub.add_parser("presets", help="list media, liquids and quantities",
                       description="List the preset media and liquids with their values, "
                       "and the quantities a sweep can report.")
    p.set_defaults(func=cmd_presets)
    return ap


_EXAMPLE_TOML = """example study.toml:

  [base]
  scene = "immersion"
  paper = "MondiCF"
  coating = "both"
  liquid = "DW"
  t_end = 1.0
  nodes = 60

  [vary]
  "coating.thickness" = [5e-6, 10e-6, 15e-6]
  "coating.contact_angle_deg" = [0, 20, 40, 60, 80]

  [study]
  mode = "product"
  quantities = ["t_penetration"]
  out = "coating.jsonl"
  csv = "coating.csv"
  plot = "coating.png"
"""


def main(argv=None) -> int:
    ap = _parser()
    args = None
    try:
        args = ap.parse_args(argv)
        if args.version:
            from . import __version__
            print(f"{PROG} {__version__}")
            return 0
        if args.command is None:
            ap.print_help()
            return 2
        return args.func(args)
    except UsageError as err:
        msg = str(err)
        print(msg if msg.startswith(PROG) else f"{PROG}: error: {msg}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into e.g. `head`, which stopped reading
        sys.stderr = open(os.devnull, "w")   # noqa: SIM115 -- silence the flush at exit
        return 0
    except OSError as err:   # cannot read or write a file
        print(f"{PROG}: error: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        # only a sweep keeps something: the cases it finished
        kept = (" (finished cases are kept in the results file)"
                if getattr(args, "command", None) == "sweep" else "")
        print(f"{PROG}: interrupted{kept}", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
