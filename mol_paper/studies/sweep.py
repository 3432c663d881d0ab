"""Parameter studies: many simulations of varied scenes, in parallel, resumable.

>>> import mol_paper as mp
>>> from mol_paper import presets as P
>>> base = mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW)
>>> study = mp.sweep(base, {"coating.thickness": [5e-6, 10e-6, 15e-6],
...                         "coating.contact_angle_deg": [0, 20, 40, 60, 80]},
...                  t_end=1.0, quantities=["t_penetration"], out="coating.jsonl")
>>> study.to_csv("coating.csv")

Parameter paths (dotted; applied to the base scene whole object first: a case
``{"coating.thickness": 5e-6, "coating": "Coating"}`` is the Coating preset 5 µm thick,
in either key order, see :func:`~mol_paper.studies.paths.application_order`) are the
grammar of :mod:`mol_paper.studies.paths`, shared with :func:`mol_paper.calibrate`
and ``mol-paper run --set`` (:data:`~mol_paper.studies.paths.PATH_FAMILIES` lists
them): ``paper.<field>``, ``coating.<field>``, ``liquid.<field>``,
``paper.retention.lambda_``, ``paper``/``coating``/``liquid`` as presets,
``sheet.coated_sides``, scene fields (``dose``, ``face``, ``exploit_symmetry``),
``mesh.<field>``, ``solver.<field>``, ``options.<field>``.

Cases run through a :class:`concurrent.futures.Executor` (default: a local
:class:`~concurrent.futures.ProcessPoolExecutor`, one worker per core; a
``dask.distributed.Client`` is accepted too). A case that fails is recorded with
its error and the study goes on. With ``out=`` every finished case is written
to a JSON-lines file at once, keyed by its parameters and a fingerprint of the
study (base scene, t_end, output times, solver, mesh, options): running the
same study again skips the cases already in the file (failed cases, and cases
that lack a quantity now asked for, are run again). The file holds one line
per case, the latest: a new case is appended; a case run again replaces its
line (the file is rewritten to a temporary file beside it and moved over it
with :func:`os.replace`, so an interrupted write leaves the old file whole).
The workers of the default pool exit when the process that started them dies
(also by ``kill -9``), see :func:`_worker_init`.
"""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import hashlib
import itertools
import json
import math
import os
import sys
import threading
import time
import traceback
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..analysis.quantities import DEFAULT, check_names, evaluate
from ..formats import check_output_path
from ..integrate import IDA, BackwardEuler, default_output_times
from ..problem import presets
from ..problem.parameters import Liquid, Medium
from ..problem.scenes import scene_type
from ..problem.serialise import scene_to_dict, to_json
from ..text import brief, count
from ..transport.mesh import Mesh
from ..transport.options import TransportOptions
from .paths import (
    PATH_FAMILIES,
    ParameterPathError,
    apply,
    parameter_unit,
    parse_bool,
    reordered,
)

__all__ = ["sweep", "cases", "apply", "SweepResult", "CaseRecord", "output_times",
           "OtherStudyFile", "ParameterPathError", "PATH_FAMILIES", "parse_bool",
           "parameter_unit", "RESULTS_SUFFIXES"]


#: The suffixes of a results file (any case): it holds JSON lines, one case a line.
RESULTS_SUFFIXES = {".jsonl": "JSON lines, one case a line", ".ndjson": "the same"}


class OtherStudyFile(ValueError):
    """The results file holds cases of another study. ``reason`` says how they differ,
    ``n_cases`` how many cases the file holds; the message adds the ways out in Python
    (another ``out``, or ``resume=False``, which empties the file) and what the second
    costs (:meth:`way_out` words them for another caller)."""

    def __init__(self, reason: str, n_cases: int):
        self.reason, self.n_cases = reason, n_cases
        super().__init__(self.way_out("another file", "resume=False"))

    def way_out(self, other_file: str, fresh: str) -> str:
        """The message with the ways out named ``other_file`` and ``fresh``."""
        return (f"{self.reason}; use {other_file}, or {fresh}, which discards the "
                f"{count(self.n_cases, 'case')} in it")


def cases(parameters: dict, mode: str = "product") -> list[dict]:
    """The cases of a study: ``[{path: value}, ...]``.

    ``mode="product"``: every combination (first path varies slowest);
    ``"zip"``: the i-th values together (all lists of equal length). Two cases that
    are the same (a value listed twice, ``[0.5, 0.5]``; ``P.DW`` and ``"DW"``) are
    refused with a ``ValueError``: the second would only repeat the first.
    """
    if not isinstance(parameters, dict) or not parameters:
        raise ValueError("parameters must be a non-empty dict {path: [values, ...]}")
    values = {}
    for path, v in parameters.items():
        if isinstance(v, (str, bytes)) or not hasattr(v, "__iter__"):
            raise ValueError(f"parameter {path!r}: give a list of values, got {v!r}")
        v = list(v)
        if not v:
            raise ValueError(f"parameter {path!r}: the list of values is empty")
        values[path] = v
    if mode == "product":
        combos = itertools.product(*values.values())
    elif mode == "zip":
        lengths = {p: len(v) for p, v in values.items()}
        if len(set(lengths.values())) != 1:
            raise ValueError(f"mode 'zip' needs lists of equal length, got {lengths}")
        combos = zip(*values.values(), strict=True)
    else:
        raise ValueError(f"mode = {mode!r} must be 'product' or 'zip'")
    specs = [dict(zip(values, c, strict=True)) for c in combos]
    _refuse_repeats(values, specs, mode)
    return specs


def _refuse_repeats(values: dict, specs: list[dict], mode: str) -> None:
    """``ValueError`` if two cases are the same (by their keys, so ``0`` and ``0.0``,
    a preset and its name are the same), naming the value listed twice."""
    first = {}
    for i, spec in enumerate(specs):
        j = first.setdefault(_case_key({p: _same(v) for p, v in spec.items()}), i)
        if j == i:
            continue
        if mode == "product":
            for path, vs in values.items():
                labels = [_case_key({path: _same(v)}) for v in vs]
                if len(set(labels)) < len(labels):
                    value = next(v for k, v in zip(labels, vs, strict=True)
                                 if labels.count(k) > 1)
                    raise ValueError(f"parameter {path!r} lists {_label(value)!r} twice: "
                                     "give each value once (a case is run once)")
        raise ValueError(f"cases {j} and {i} are the same, "
                         f"{ {p: _label(v) for p, v in spec.items()} }: give each "
                         "combination once (a case is run once)")


def _same(value):
    """What decides whether two values are one: the :func:`_label`, a preset's name
    read as the presets read it (in any case: ``"dw"`` and ``"DW"`` name one liquid)."""
    label = _label(value)
    if isinstance(label, str):
        for find in (presets.liquid, presets.paper, presets.coating):
            try:
                return find(label).name
            except ValueError:
                continue
    return label


def _label(value):
    """A JSON-able label of a parameter value (presets by name, objects by fields)."""
    if isinstance(value, (Medium, Liquid)):
        table = presets.LIQUIDS if isinstance(value, Liquid) else {
            **presets.PAPERS, **presets.COATINGS}
        if value.name and table.get(value.name) == value:
            return value.name
        return dataclasses.asdict(value)
    if isinstance(value, np.generic):
        return value.item()
    return value


def output_times(t_end: float, per_decade: int = 50) -> np.ndarray:
    """The output grid of studies: :func:`~mol_paper.integrate.default_output_times`
    with ``per_decade`` outputs per decade (sharper times read off between outputs)."""
    return default_output_times(t_end, per_decade)


# ---------------------------------------------------------------- records

@dataclass
class CaseRecord:
    """One case of a study.

    ``parameters`` maps each varied path to its value's label (presets by name);
    ``quantities`` maps quantity names to floats (nan if it did not occur, all nan
    if the case failed); ``solution`` is the Solution if it was asked for.
    """

    index: int
    parameters: dict
    status: str                       #: "ok" or "failed"
    quantities: dict
    error: str = ""
    wall_time: float = math.nan       #: seconds the case took in its worker
    warnings: list = field(default_factory=list)
    solution: object = None
    key: str = ""
    #: read from the results file (finished by an earlier run), not computed now
    resumed: bool = False

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def row(self) -> dict:
        """Flat ``{column: value}`` of this case (parameters, quantities, status)."""
        out = {"case": self.index}
        for p, v in self.parameters.items():
            out[p] = v if not isinstance(v, dict) else v.get("name") or to_json(v)
        out.update(self.quantities)
        out.update(status=self.status, error=self.error, wall_time=self.wall_time,
                   warnings="; ".join(self.warnings))
        return out


class SweepResult:
    """The records of a study, in case order, with table exports.

    ``len(result)``, iteration and indexing give :class:`CaseRecord` s;
    ``result.column(name)`` a numpy array of a parameter or quantity.
    """

    def __init__(self, records, parameters, quantities, fingerprint=""):
        self.records = list(records)
        self.parameters = tuple(parameters)
        self.quantities = tuple(quantities)
        self.fingerprint = fingerprint

    def __len__(self):
        return len(self.records)

    def __iter__(self):
        return iter(self.records)

    def __getitem__(self, i):
        return self.records[i]

    @property
    def failed(self) -> list[CaseRecord]:
        return [r for r in self.records if not r.ok]

    @property
    def solutions(self) -> list:
        """The solutions, case by case (None where not kept or failed)."""
        return [r.solution for r in self.records]

    def rows(self) -> list[dict]:
        return [r.row() for r in self.records]

    def column(self, name: str) -> np.ndarray:
        """A parameter (labels) or a quantity (floats) across cases."""
        if name in self.quantities:
            return np.array([r.quantities.get(name, math.nan) for r in self.records], float)
        if name in self.parameters:
            return np.array([r.row()[name] for r in self.records], dtype=object)
        raise ValueError(f"no column {name!r}; parameters {self.parameters}, "
                         f"quantities {self.quantities}")

    def to_csv(self, path) -> Path:
        """Write one row per case: parameters, quantities, status, error, wall time;
        returns the path. ``path`` must end in ``.csv`` (any case) and its folder must
        exist (``ValueError``)."""
        import csv
        path = check_output_path(path, (".csv",), "path")
        rows = self.rows()
        header = (["case", *self.parameters, *self.quantities, "status", "error",
                   "wall_time", "warnings"])
        with path.open("w", newline="") as fh:
            w = csv.DictWriter(fh, header)
            w.writeheader()
            for r in rows:
                w.writerow(r)
        return path

    @classmethod
    def load(cls, path) -> SweepResult:
        """The study in a results file (``sweep(..., out=path)``): one record per case
        in it, in case order, with its parameters' labels, quantities (nan where null),
        status, error, wall time and warnings, as the study returned them; no
        solutions (they are beside it, ``<out>.solutions/``, for ``sweep`` to resume).
        ``ValueError`` for a file that is not a results file or holds several studies.
        A torn last line (an interrupted write) is left out, as on resume."""
        path = Path(path)
        try:
            text = path.read_text()
        except OSError as err:
            raise ValueError(f"{path}: cannot read it ({err.strerror})") from None
        rows = _rows(path, text.splitlines())
        studies = {row.get("study") for row in rows.values()}
        if len(studies) > 1:
            raise ValueError(f"{path} holds cases of {len(studies)} studies")
        records = sorted((CaseRecord(
            row.get("case", -1), row.get("parameters", {}), row.get("status", ""),
            {n: _num(v) for n, v in row.get("quantities", {}).items()}, row.get("error", ""),
            _num(row.get("wall_time")), row.get("warnings", []), key=key, resumed=True)
            for key, row in rows.items()), key=lambda r: r.index)
        params = dict.fromkeys(p for r in records for p in r.parameters)
        names = dict.fromkeys(n for r in records for n in r.quantities)
        return cls(records, params, names, studies.pop() if studies else "")

    def to_dataframe(self):
        """The table as a :class:`pandas.DataFrame` (needs pandas)."""
        import pandas as pd
        return pd.DataFrame(self.rows())

    def __repr__(self):
        return (f"SweepResult({count(len(self), 'case')}, {len(self.failed)} failed, parameters "
                f"{list(self.parameters)}, quantities {list(self.quantities)})")


# ---------------------------------------------------------------- the worker

def _run_case(scene, t_end, t_eval, solver, mesh, options, names, keep):
    """Run one case (in a worker): ``(status, quantities, error, wall, warnings, solution)``.

    Never raises: a failure comes back as status "failed" with its message.
    """
    from ..simulate import simulate
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            sol = simulate(scene, t_end, t_eval=t_eval, solver=solver, mesh=mesh,
                           options=options)
            q = evaluate(sol, names)
            error = None
        except Exception as err:   # noqa: BLE001 - recorded, the study goes on
            error = f"{type(err).__name__}: {err}"
            if not isinstance(err, (ValueError, RuntimeError)):
                error += " | " + traceback.format_exc(limit=-2).replace("\n", " ")
    msgs = sorted({f"{w.category.__name__}: {w.message}" for w in caught})
    wall = time.perf_counter() - t0
    if error is not None:
        return _failed(names, error, wall, msgs)
    return "ok", q, "", wall, msgs, (sol if keep else None)


def _failed(names, error, wall=math.nan, msgs=()):
    """The result tuple of a failed case (see :func:`_run_case`): nan quantities, no solution."""
    return "failed", {n: math.nan for n in names}, error, wall, list(msgs), None


# ---------------------------------------------------------------- the study

# The fingerprint and the case keys are identities: they keep the encoding they were
# first written with (Python's JSON with Infinity), so that older results files resume.

def _fingerprint(base, t_end, t_eval, solver, mesh, options, reordered=False) -> str:
    """The study's identity. ``reordered``: some case gives a whole object after one
    of its fields (:func:`~mol_paper.studies.paths.reordered`); such a study meant
    something else before changes were applied whole object first, so its
    fingerprint differs from the one it had then (a results file written then holds
    wrong numbers and is not resumed); every other study keeps its fingerprint."""
    settings = dict(scene=scene_to_dict(base), t_end=t_end,
                    t_eval=None if t_eval is None else np.asarray(t_eval).tolist(),
                    solver=[type(solver).__name__, dataclasses.asdict(solver)],
                    mesh=dataclasses.asdict(mesh), options=dataclasses.asdict(options))
    if reordered:
        settings["applied"] = "whole objects before their fields"
    blob = to_json(settings, strict=False)
    return hashlib.sha1(blob.encode()).hexdigest()[:16]


def _case_key(labels: dict) -> str:
    # 0 and 0.0 (a TOML integer and a float) are the same case
    return to_json({p: float(v) if isinstance(v, int) and not isinstance(v, bool) else v
                    for p, v in labels.items()}, strict=False)


class _ResultsFile:
    """The JSON-lines results file of a study: one line per case key, the latest.

    A new key is appended (one write of one line); a key written again replaces its
    line: the whole file goes to ``<name>.tmp`` beside it, is flushed to disk and
    moved over the file with :func:`os.replace` (atomic), so a crash at any moment
    leaves either the old file or the new one, never a mix.
    """

    def __init__(self, path: Path, lines: dict[str, str] | None = None):
        self.path = path
        self.lines = dict(lines or {})

    def put(self, key: str, line: str) -> None:
        if key in self.lines:
            self.lines[key] = line
            self.rewrite()
        else:
            self.lines[key] = line
            with self.path.open("a") as fh:
                fh.write(line + "\n")

    def rewrite(self) -> None:
        tmp = self.path.with_name(self.path.name + ".tmp")
        with tmp.open("w") as fh:
            fh.writelines(line + "\n" for line in self.lines.values())
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, self.path)


def _read_done(out: Path, fingerprint: str, alike: tuple[str, ...] = ()
               ) -> tuple[dict, _ResultsFile]:
    """Finished cases already in ``out``: ``(key → row, the file)``; the last row of a
    key wins. ``alike``: ``(plain, ordered)``, the fingerprints of this study's settings
    without and with a case that gives a whole object after one of its fields
    (:func:`_fingerprint`): rows of either are cases of these settings, except a row
    of ``plain`` whose own case is so ordered (written before changes were applied
    whole object first: its field was undone, its numbers are wrong, and the file is
    refused).

    A torn last line (a write interrupted) is dropped, and a file that held several
    lines of one case (written before a case replaced its line) is rewritten with
    the latest of each.
    """
    done, results = {}, _ResultsFile(out)
    if not out.exists():
        return done, results
    accepted = {fingerprint, *alike}
    lines = out.read_text().splitlines()
    compact = False
    for line, row in _parsed(out, lines):
        if row is None:   # a torn last line
            compact = True
            break
        study = row.get("study")
        if (alike and study == alike[0] and isinstance(row.get("parameters"), dict)
                and reordered(row["parameters"])):
            raise OtherStudyFile(
                f"{out} holds cases computed when changes were applied in the order "
                "given: a field given before its whole medium, liquid or initial state "
                "(e.g. 'coating.thickness' before 'coating') was undone by it, so their "
                "numbers are wrong", _count_cases(lines))
        if study not in accepted:
            raise OtherStudyFile(
                f"{out} holds cases of a different study (fingerprint "
                f"{study!r}, this study {fingerprint!r}: base scene, t_end, "
                "output times, solver, mesh or options differ)", _count_cases(lines))
        compact |= row["key"] in done
        done[row["key"]] = row
        results.lines[row["key"]] = line
    if compact:
        results.rewrite()
    return done, results


def _parsed(out: Path, lines: list[str]):
    """``(line, row)`` of each non-blank line of a results file; ``row``
    None for a last line that is not JSON (torn by an interrupted write);
    ``ValueError`` for any other line that is not a case's record."""
    for n, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            if n == len(lines):
                yield line, None
                return
            raise ValueError(f"{out}: line {n} is not JSON; not a sweep file?") from None
        if not isinstance(row, dict) or "key" not in row:
            raise ValueError(f"{out}: line {n} is not a sweep record; not a sweep file?")
        yield line, row


def _rows(out: Path, lines: list[str]) -> dict:
    """``key → row`` of a results file's lines, the last row of a key."""
    return {row["key"]: row for _, row in _parsed(out, lines) if row is not None}


def _count_cases(lines: list[str]) -> int:
    """How many cases (distinct keys) the lines of a results file hold."""
    keys = set()
    for line in lines:
        try:
            keys.add(json.loads(line)["key"])
        except (json.JSONDecodeError, KeyError, TypeError):
            pass
    return len(keys)


def _worker_init() -> None:
    """Initializer of the default pool's workers: exit when the parent process dies.

    A worker blocked on the pool's queue never notices its parent's death by itself
    (its siblings keep the queue's pipe open), so after ``kill -9`` of a study the
    workers would stay alive. On Linux the kernel sends the worker SIGKILL when its
    parent dies (``prctl(PR_SET_PDEATHSIG)``); everywhere a daemon thread checks
    every 0.2 s that the worker's parent is still the one it started with, and ends
    the worker with ``os._exit`` when it is not (an orphan is re-parented).
    """
    parent = os.getppid()
    if sys.platform.startswith("linux"):
        try:
            import ctypes
            import signal
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)   # 1 = PR_SET_PDEATHSIG
        except (OSError, AttributeError):   # pragma: no cover - no libc prctl
            pass

    def watch():
        while os.getppid() == parent:
            time.sleep(0.2)
        os._exit(1)

    threading.Thread(target=watch, name="mol_paper-parent-watch", daemon=True).start()


def _is_dask_client(obj) -> bool:
    return type(obj).__name__ == "Client" and hasattr(obj, "get_executor") and \
        type(obj).__module__.startswith("distributed")


def sweep(base, parameters: dict, *, t_end: float, mode: str = "product", quantities=DEFAULT,
          t_eval=None, solver=None, mesh: Mesh | None = None,
          options: TransportOptions | None = None, executor=None, workers: int | None = None,
          out=None, resume: bool = True, keep_solutions: bool = False,
          progress: bool | None = None) -> SweepResult:
    """Run a parameter study of ``base`` and return one record per case.

    Parameters
    ----------
    base : Immersion, CurlTest or Scene
        The scene every case starts from.
    parameters : dict
        ``{path: [values, ...]}``; paths of :mod:`mol_paper.studies.paths`; values may be
        presets or preset names (``"liquid": [P.DW, "ML1"]``). Each case applies a
        whole medium, liquid or initial state before its fields
        (:func:`~mol_paper.studies.paths.application_order`), so a case means "this
        medium with this field value" whatever the order of the keys; the key order
        only sets the order of the cases (the first path varies slowest).
    t_end : float
        Simulated time of every case [s].
    mode : {"product", "zip"}
        All combinations, or the i-th values together.
    quantities : sequence of str
        Names from :data:`mol_paper.analysis.quantities.REGISTRY` computed per case.
    t_eval : array_like, optional
        Output times; default :func:`output_times` (50 per decade, so that the
        times read off between outputs are sharp).
    solver, mesh, options
        As for :func:`mol_paper.simulate` (defaults ``IDA()``, ``Mesh()``,
        ``TransportOptions()``); the paths ``solver.*``, ``mesh.*``, ``options.*``
        vary them per case.
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Where cases run. Default: a local ProcessPoolExecutor with ``workers``
        processes (default: the number of cores), shut down at the end; with
        ``workers=1`` and no executor the cases run in this process, one after the
        other. A given executor is used as is and left running.
    workers : int, optional
        Worker processes of the default pool.
    out : path, optional
        JSON-lines file: one line per finished case (the latest), written at once.
        Its name must end in ``.jsonl`` or ``.ndjson`` (any case,
        :data:`RESULTS_SUFFIXES`) and its folder must exist (``ValueError`` before
        anything runs).
    resume : bool
        Skip the cases already finished in ``out`` (False: start ``out`` afresh).
    keep_solutions : bool
        Keep each case's Solution on its record (sent back from the worker; with
        ``out`` also saved as NetCDF beside it, ``<out>.solutions/``, and loaded
        from there on resume; needs xarray).
    progress : bool, optional
        A tqdm progress bar on stderr (cases done, failed, ETA); default: only
        when stderr is a terminal.

    Returns
    -------
    SweepResult
    """
    names = check_names(quantities)
    t_eval, solver, mesh, options = _settings(base, parameters, t_end, t_eval, solver, mesh,
                                              options, workers, executor, resume,
                                              keep_solutions, out)
    specs = cases(parameters, mode)
    runs, labels = _build_cases(base, specs, mesh, solver, options)
    settings = (base, t_end, t_eval, solver, mesh, options)
    alike = (_fingerprint(*settings), _fingerprint(*settings, reordered=True))
    fingerprint = alike[any(map(reordered, specs))]
    keys = [_case_key(lab) for lab in labels]
    out = None if out is None else check_output_path(out, RESULTS_SUFFIXES, "out")
    book = _Book(labels, keys, names, fingerprint, out, resume, keep_solutions, alike)

    def args(i):
        scene, m, s, o = runs[i]
        return (scene, t_end, t_eval, s, m, o, names, keep_solutions)

    _run_cases(book, runs, args, executor, workers, progress)
    return SweepResult([r for r in book.records if r is not None], list(parameters), names,
                       fingerprint)


def _run_cases(book, runs, args, executor, workers, progress) -> None:
    """Run the cases of ``book`` not finished yet (``runs[i]``: the case's built run, or
    the ValueError of a bad value, recorded as its failure without running) through
    :func:`_execute`, with a progress bar."""
    names = book.names
    todo = [i for i, r in enumerate(book.records) if r is None]
    book.bar = _progress(len(book.records), len(book.records) - len(todo), progress)
    for i in todo:
        if isinstance(runs[i], ValueError):
            book.finish(i, _failed(names, f"ValueError: {runs[i]}", 0.0))
    todo = [i for i in todo if not isinstance(runs[i], ValueError)]
    try:
        _execute(todo, args, book.finish, executor, workers, names)
    finally:
        if book.bar is not None:
            book.bar.close()


def _settings(base, parameters, t_end, t_eval, solver, mesh, options, workers, executor,
              resume, keep_solutions, out) -> tuple:
    """The checked settings shared by every case of :func:`sweep`, defaults filled in:
    ``(t_eval, solver, mesh, options)``. An error that every case would fail with the
    same way (output times beyond t_end, a kink smoothing IDA cannot follow that no
    case changes, a bad executor) is the study's: ``ValueError`` before anything runs
    or is written."""
    from ..simulate import check_output_times, check_rounding
    if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end > 0):
        raise ValueError(f"t_end = {t_end!r} must be a positive finite number of seconds")
    scene_type(base, "base")   # ValueError for anything but a registered scene type
    solver = IDA() if solver is None else solver
    if not isinstance(solver, (IDA, BackwardEuler)):
        raise ValueError(f"solver = {solver!r} must be IDA or BackwardEuler")
    mesh = Mesh() if mesh is None else mesh
    options = TransportOptions() if options is None else options
    t_eval = output_times(float(t_end)) if t_eval is None else check_output_times(t_eval,
                                                                                 t_end)
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise ValueError(f"workers = {workers!r} must be a positive integer")
    if not isinstance(resume, bool):
        raise ValueError(f"resume = {resume!r} must be True or False")
    if executor is not None and not (_is_dask_client(executor)
                                     or isinstance(executor, cf.Executor)):
        raise ValueError(f"executor = {brief(executor)} must be a concurrent.futures."
                         "Executor or a dask.distributed Client")
    if not any(p.split(".")[0] in ("solver", "options") for p in parameters):
        check_rounding(solver, options)   # else every case would fail with it
    if keep_solutions and out is not None:
        from ..io import require_xarray
        try:
            require_xarray()
        except ImportError as err:
            raise ValueError(f"keep_solutions with out = {str(out)!r}: {err}") from None
    return t_eval, solver, mesh, options


def _build_cases(base, specs, mesh, solver, options) -> tuple[list, list]:
    """``(runs, labels)`` of the cases: each run is ``apply``'s (scene, mesh, solver,
    options), or the ValueError of a bad value.

    Every case is built first: an unknown path stops the study here, before anything
    runs; a bad value (e.g. a contact angle of 95°) only fails its own case.
    """
    runs, labels = [], []
    for spec in specs:
        try:
            runs.append(apply(base, spec, mesh=mesh, solver=solver, options=options))
        except ParameterPathError:
            raise
        except ValueError as err:
            runs.append(err)
        labels.append({p: _label(v) for p, v in spec.items()})
    return runs, labels


class _Book:
    """The records of a study: those resumed from its results file, and each finished
    case, written to the file (and its solution beside it) at once."""

    def __init__(self, labels, keys, names, fingerprint, out, resume, keep_solutions,
                 alike=()):
        self.labels, self.keys, self.names = labels, keys, names
        self.fingerprint, self.alike, self.out = fingerprint, alike, out
        self.records: list[CaseRecord | None] = [None] * len(keys)
        self.results = None
        self.sol_dir = None if out is None or not keep_solutions else Path(f"{out}.solutions")
        self.bar = None
        self.n_failed = 0
        if out is not None:
            self._resume(resume, keep_solutions)

    def _resume(self, resume, keep_solutions) -> None:
        if resume:
            done, self.results = _read_done(self.out, self.fingerprint, self.alike)
        else:
            done, self.results = {}, _ResultsFile(self.out)
            self.out.write_text("")
        names = self.names
        for i, key in enumerate(self.keys):
            row = done.get(key)
            if row is not None and row["status"] == "ok" and all(
                    n in row["quantities"] for n in names):
                rec = CaseRecord(i, self.labels[i], "ok", {n: _num(row["quantities"].get(n))
                                                           for n in names},
                                 row.get("error", ""), _num(row.get("wall_time")),
                                 row.get("warnings", []), key=key, resumed=True)
                if keep_solutions:
                    rec.solution = _load_solution(self.sol_dir, key)
                    if rec.solution is None:
                        continue   # solution asked for but not on disk: run it again
                self.records[i] = rec
        if self.sol_dir is not None:
            self.sol_dir.mkdir(exist_ok=True)

    def finish(self, i, result) -> None:
        """Record case ``i``'s result (see :func:`_run_case`), and write it."""
        status, q, error, wall, msgs, sol = result
        key = self.keys[i]
        rec = CaseRecord(i, self.labels[i], status, q, error, wall, msgs, sol, key)
        self.records[i] = rec
        if self.out is not None:
            if sol is not None and self.sol_dir is not None:
                _save_solution(sol, self.sol_dir, key, rec)
            self.results.put(key, to_json(dict(
                study=self.fingerprint, key=key, case=i, parameters=self.labels[i],
                status=status, error=error, quantities={n: _null(v) for n, v in q.items()},
                wall_time=_null(wall), warnings=msgs)))
        self.n_failed += status != "ok"
        if self.bar is not None:
            self.bar.set_postfix(failed=self.n_failed, refresh=False)
            self.bar.update(1)


def _execute(todo, args, finish, executor, workers, names) -> None:
    """Run the cases ``todo`` (``args(i)`` for :func:`_run_case`) and ``finish`` each:
    in this process (``workers=1``, no executor), on a pool of our own (shut down at
    the end), or on the given executor or dask client (left running)."""
    if not todo:
        return
    if executor is None and workers == 1:
        for i in todo:
            finish(i, _run_case(*args(i)))
        return
    own = executor is None
    if own:
        executor = cf.ProcessPoolExecutor(max_workers=workers or os.cpu_count() or 1,
                                          initializer=_worker_init)
    elif _is_dask_client(executor):
        executor = executor.get_executor()
    try:
        futures = {executor.submit(_run_case, *args(i)): i for i in todo}
        for fut in cf.as_completed(futures):
            i = futures[fut]
            try:
                result = fut.result()
            except Exception as err:   # noqa: BLE001 - a dead worker, pickling, ...
                result = _failed(names, f"{type(err).__name__}: {err}")
            finish(i, result)
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)


def _num(v):
    return math.nan if v is None else float(v)


def _null(v):
    """nan as JSON null (plain JSON has no nan)."""
    return None if isinstance(v, float) and math.isnan(v) else v


def _sol_path(sol_dir: Path, key: str) -> Path:
    return sol_dir / f"case_{hashlib.sha1(key.encode()).hexdigest()[:12]}.nc"


def _save_solution(sol, sol_dir, key, rec):
    from ..formats import save
    try:
        save(sol, _sol_path(sol_dir, key))
    except Exception as err:   # noqa: BLE001 - the quantities are still recorded
        rec.warnings.append(f"solution not saved: {type(err).__name__}: {err}")


def _load_solution(sol_dir, key):
    path = _sol_path(sol_dir, key)
    if not path.exists():
        return None
    from ..io import load
    return load(path)


def _progress(total, initial, progress):
    if progress is False:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    if progress is None and not sys.stderr.isatty():
        return None   # default: a bar only on a terminal
    bar = tqdm(total=total, initial=initial, unit="case", desc="sweep",
               file=sys.stderr, dynamic_ncols=True, smoothing=0.1)
    bar.set_postfix(failed=0)
    return bar
