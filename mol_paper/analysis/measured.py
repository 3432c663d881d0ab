"""Measured data: strain, curvature or curl-test deflection vs time, and the model's misfit.

A CSV file with a header row; lines starting with ``#`` are comments. One column
is the time, one the measured value, recognised by the header (case-insensitive,
an optional unit in brackets):

=============  ==========================================  ==================
column         header                                      units
=============  ==========================================  ==================
time           ``t``, ``time``                             [s] (default), [ms]
strain         ``strain``, ``eps``, ``epsilon``            [-] (default), [%]
curvature      ``curvature``, ``kappa``                    [1/m] (default)
deflection     ``w``, ``deflection``                       [m] (default), [mm], [um]/[µm]
distance       ``L`` (optional column, else ``L=`` argument)  as deflection
=============  ==========================================  ==================

A deflection w measured at distance L from the support of the curl test is
turned into curvature by the thesis' eq. 4.2, κ = −2w/(L² + w²).

The delimiter is ``,``, ``;`` or tab, and a UTF-8 byte-order mark is skipped (the
reading is :mod:`mol_paper.analysis.tables`', shared with the MIP reader). Rows with
t ≤ 0 are dropped with a :class:`MeasuredDataWarning` (the misfit is scored in log
time). Malformed files are refused with a ``ValueError`` naming the file and line.
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..text import count
from .tables import decimal_comma_hint, read_header, split_line

__all__ = ["Measurement", "MeasuredDataWarning", "read_measured", "deflection_to_curvature",
           "misfit", "misfit_span",
           "log_time_weights"]

_TIME = ("t", "time")
_KINDS = {"strain": ("strain", "eps", "epsilon"), "curvature": ("curvature", "kappa"),
          "deflection": ("w", "deflection")}
_LENGTH = {"m": 1.0, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "cm": 1e-2}
_UNITS = {"time": {"s": 1.0, "ms": 1e-3}, "strain": {"-": 1.0, "1": 1.0, "%": 1e-2},
          "curvature": {"1/m": 1.0, "m-1": 1.0, "1/mm": 1e3}, "deflection": _LENGTH,
          "distance": _LENGTH}


class MeasuredDataWarning(UserWarning):
    """Rows of a measured-data file that were not used (times t ≤ 0)."""


@dataclass(frozen=True)
class Measurement:
    """Measured values of a model quantity over time.

    Attributes
    ----------
    t : ndarray
        Times [s], increasing, > 0.
    values : ndarray
        The measured quantity (SI).
    quantity : {"strain", "curvature"}
        The Solution attribute it compares with.
    name : str
        Label (the file name by default).
    """

    t: np.ndarray
    values: np.ndarray
    quantity: str
    name: str = ""

    def __post_init__(self):
        if self.quantity not in ("strain", "curvature"):
            raise ValueError(f"Measurement.quantity = {self.quantity!r} must be 'strain' or "
                             "'curvature'")
        t, v = np.asarray(self.t, float), np.asarray(self.values, float)
        if t.shape != v.shape or t.ndim != 1:
            raise ValueError("Measurement.t and .values must be 1-D arrays of equal length "
                             f"(got shapes {t.shape} and {v.shape})")
        if len(t) == 0:
            raise ValueError("Measurement.t and .values are empty: no measured point")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
            raise ValueError("Measurement.t and .values must be finite (no nan or inf)")
        if np.any(t <= 0) or np.any(np.diff(t) <= 0):
            raise ValueError("Measurement.t must be positive and strictly increasing [s]")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "values", v)


def deflection_to_curvature(w, L):
    """Curvature κ [1/m] from the deflection w [m] at distance L [m] from the support
    (thesis eq. 4.2): κ = −2w/(L² + w²) (an upward w gives κ < 0)."""
    w = np.asarray(w, float)
    return -2.0 * w / (np.asarray(L, float) ** 2 + w ** 2)


# a header is a name, optionally followed by one unit in brackets or parentheses
_HEADER = re.compile(r"\s*([^\[\]()]*?)\s*(?:\[\s*([^\[\]()]*?)\s*\]|\(\s*([^\[\]()]*?)\s*\))?\s*")


def _split(header: str, where: str):
    """(lower-case name, unit) of a column header; ``ValueError`` naming ``where`` (the
    file and line) if it is not ``name`` or ``name [unit]``/``name (unit)``."""
    m = _HEADER.fullmatch(header)
    if m is None or not m.group(1):
        raise ValueError(f"{where}: the column header {header!r} is malformed; write a "
                         "name with an optional unit in brackets, e.g. 't [s]' or 'w (mm)'")
    return m.group(1).lower(), (m.group(2) or m.group(3) or "")


def _unit(kind: str, unit: str, header: str, path) -> float:
    table = _UNITS[kind]
    if not unit:
        return 1.0
    if unit not in table:
        raise ValueError(f"{path}: column {header!r}: unit {unit!r} unknown for {kind}; "
                         f"use one of {', '.join(table)}")
    return table[unit]


def _columns(header: list[str], where: str) -> dict:
    """Column kind → (index, unit factor) of a header row at ``where`` (file:line)."""
    cols = {}
    for j, h in enumerate(header):
        if not h:          # an empty cell (a trailing delimiter): no column
            continue
        base, unit = _split(h, where)
        if base in _TIME:
            cols["time"] = (j, _unit("time", unit, h, where))
        elif base == "l":
            cols["distance"] = (j, _unit("distance", unit, h, where))
        else:
            for kind, names in _KINDS.items():
                if base in names:
                    if any(k in cols for k in _KINDS):
                        raise ValueError(f"{where}: more than one measured column "
                                         f"({header}); keep one of strain, curvature, w")
                    cols[kind] = (j, _unit(kind, unit, h, where))
    if "time" not in cols:
        raise ValueError(f"{where}: no time column (header 't' or 'time'); got {header}")
    if not any(k in cols for k in _KINDS):
        raise ValueError(f"{where}: no strain, curvature or deflection (w) column; "
                         f"got {header}")
    return cols


def _numbers(path, lines, delim: str, header: list[str], used: list[int]):
    """The finite numbers of the columns ``used`` (rows × columns) and each row's line."""
    numbers, line_no = [], []
    for no, ln in lines:
        row = split_line(ln, delim)
        if not any(row):
            continue
        values = []
        for j in used:
            cell = row[j] if j < len(row) else ""
            if not cell:
                raise ValueError(f"{path}:{no}: column {header[j]!r} is missing in {ln!r}")
            try:
                x = float(cell)
            except ValueError:
                raise ValueError(f"{path}:{no}: column {header[j]!r}: {cell!r} is not a "
                                 f"number{decimal_comma_hint(cell)}") from None
            if not math.isfinite(x):
                raise ValueError(f"{path}:{no}: column {header[j]!r}: {cell!r} is not a "
                                 "finite number")
            values.append(x)
        numbers.append(values)
        line_no.append(no)
    if not numbers:
        raise ValueError(f"{path}: a header and no data rows")
    return np.array(numbers), np.array(line_no)


def _positive_times(path, t, line_no) -> np.ndarray:
    """Which rows have t > 0; ``ValueError`` naming the line where t does not increase
    or if no t > 0, a :class:`MeasuredDataWarning` naming the rows dropped."""
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        raise ValueError(f"{path}:{line_no[k]}: the times must increase from row to row "
                         f"(t = {float(t[k])!r} s after {float(t[k - 1])!r} s)")
    keep = t > 0          # log time: t ≤ 0 has no place
    if not keep.any():
        raise ValueError(f"{path}: no row has a time t > 0 (the misfit is scored in log "
                         f"time; the times run from {float(t[0])!r} to {float(t[-1])!r} s)")
    if not keep.all():
        dropped = line_no[~keep]
        warnings.warn(f"{path}: {count(len(dropped), 'row')} with t <= 0 dropped (line"
                      f"{'s' if len(dropped) > 1 else ''} "
                      f"{', '.join(str(n) for n in dropped[:5])}"
                      f"{', ...' if len(dropped) > 5 else ''}): the misfit is scored in log "
                      "time", MeasuredDataWarning, stacklevel=3)
    return keep


def read_measured(path, *, L: float | None = None, name: str | None = None) -> Measurement:
    """Read a CSV of measured strain, curvature or deflection vs time (see the module doc).

    The delimiter is ``,``, ``;`` or tab (the one the header row holds most of, as
    :func:`~mol_paper.read_mip_csv` reads it); a UTF-8 byte-order mark (Excel's "CSV
    UTF-8") is skipped; empty lines and lines starting with ``#`` are skipped; cells
    beyond the recognised columns are ignored. Decimal commas are not read.

    Rows with t ≤ 0 are dropped, with a :class:`MeasuredDataWarning` naming how many
    and their lines: the misfit is scored in log time, where t = 0 has no place (a
    first row ``0, 0`` is common and carries no information). A file with no row at
    t > 0 is refused.

    Parameters
    ----------
    path : path
        The CSV file.
    L : float, optional
        Distance of the deflection measurement from the support [m], for a file
        with a deflection column and no ``L`` column. Giving ``L`` for a file that
        has an ``L`` column is refused (``ValueError``): which would be meant is
        not clear.
    name : str, optional
        Label; default the file's stem.

    Raises
    ------
    ValueError
        Naming the file (and the line where there is one): no header row, a
        malformed header (``t [s`` ), no time or no measured column, more than one
        measured column, an unknown unit, a non-numeric or missing value, nan or
        inf, times that do not increase, no time > 0, L missing or not positive.
    """
    path = Path(path)
    header, delim, head_no, rows = read_header(path, "measured data file", "no header row")
    where = f"{path}:{head_no}"
    cols = _columns(header, where)
    kind = next(k for k in _KINDS if k in cols)
    used = sorted(j for j, _ in cols.values())
    table, line_no = _numbers(path, rows, delim, header, used)

    def column(key):
        j, f = cols[key]
        return table[:, used.index(j)] * f

    t, v = column("time"), column(kind)
    keep = _positive_times(path, t, line_no)
    if kind == "deflection":
        if "distance" in cols and L is not None:
            raise ValueError(f"{path}: the file has an 'L' column and L = {L!r} was given "
                             "too; give one (drop L=, or the column)")
        if "distance" in cols:
            dist = column("distance")
            if np.any(dist <= 0):
                k = int(np.argmax(dist <= 0))
                raise ValueError(f"{path}:{line_no[k]}: L = {float(dist[k])!r} m must be positive")
        elif L is None:
            raise ValueError(f"{path}: a deflection needs the distance L from the support "
                             "(an 'L' column or the L= argument) [m]")
        else:
            try:
                dist = float(L)
            except (TypeError, ValueError):
                dist = math.nan
            if not (math.isfinite(dist) and dist > 0):
                raise ValueError(f"{path}: L = {L!r} must be a positive number [m]")
        v = deflection_to_curvature(v, dist)
        quantity = "curvature"
    else:
        quantity = kind
    return Measurement(t[keep], np.asarray(v)[keep] + 0.0, quantity, name or path.stem)


def log_time_weights(t) -> np.ndarray:
    """Trapezoid weights of ln t: half of each Δ ln t goes to either neighbour.

    ``t`` must be positive and increasing; a single time gets weight one.
    """
    lt = np.log(t)
    if len(lt) == 1:
        return np.ones(1)
    w = np.zeros(len(lt))
    d = np.diff(lt)
    w[:-1] += d / 2
    w[1:] += d / 2
    return w


def misfit_span(sol, measured: Measurement) -> tuple[float, float]:
    """The times [s] both cover: from the later of the first measured and the first
    positive model time to the earlier of the last ones (what :func:`misfit` scores
    with ``t_range="overlap"``). ``ValueError`` if they do not overlap."""
    k = sol.t > 0
    if not k.any():
        raise ValueError("misfit: the solution has no output time > 0")
    lo = max(float(measured.t[0]), float(sol.t[k][0]))
    hi = min(float(measured.t[-1]), float(sol.t[-1]))
    if lo > hi:
        raise ValueError("misfit: no measured time lies within the simulated times "
                         f"[{sol.t[k][0]:.3g}, {sol.t[-1]:.3g}] s")
    return lo, hi


def misfit(sol, measured: Measurement, *, relative: bool = False, t_range=None) -> float:
    """RMS misfit of the model in log time.

    The model's strain or curvature is interpolated (linearly in log t) to the
    measured times and the squared differences are averaged with weights uniform
    in log t (trapezoid weights of log t_i), so that a decade counts the same
    however densely it was sampled. ``relative=True`` divides by the largest
    |measured value| (of the scored times). Units: those of the quantity
    (relative: [-]).

    Which data are scored: by default all of them, and the model must cover every
    measured time (else ``ValueError`` naming both spans: a run shorter than the
    data would otherwise be scored on its own span only, and a 1 s run could beat
    a 10 s run against 10 s of data). ``t_range=(t0, t1)`` [s] scores only the
    measured times in that span (which the model must cover);
    ``t_range="overlap"`` the span both cover (:func:`misfit_span` returns it).
    A wicking strip's solution is refused: it has no strain or curvature.
    """
    if sol.scene.domain != "sheet":
        raise ValueError(f"misfit: a {type(sol.scene).__name__} has no {measured.quantity} "
                         "(strain and curvature are a sheet's); compare its front or uptake "
                         "instead")
    k = sol.t > 0
    t_model = sol.t[k]
    if not k.any():
        raise ValueError("misfit: the solution has no output time > 0")
    if t_range is None:
        if measured.t[0] < t_model[0] or measured.t[-1] > t_model[-1]:
            raise ValueError(
                f"misfit: the measured times span [{measured.t[0]:.3g}, {measured.t[-1]:.3g}]"
                f" s but the model covers [{t_model[0]:.3g}, {t_model[-1]:.3g}] s; simulate "
                "the whole span, or score a part with t_range=(t0, t1) or 'overlap'")
        lo, hi = float(measured.t[0]), float(measured.t[-1])
    elif isinstance(t_range, str):
        if t_range != "overlap":
            raise ValueError(f"t_range = {t_range!r} must be None, 'overlap' or (t0, t1) [s]")
        lo, hi = misfit_span(sol, measured)
    else:
        try:
            lo, hi = (float(v) for v in t_range)
        except (TypeError, ValueError):
            raise ValueError(f"t_range = {t_range!r} must be None, 'overlap' or (t0, t1) "
                             "[s]") from None
        if not (0 < lo <= hi):
            raise ValueError(f"t_range = {t_range!r} must have 0 < t0 <= t1 [s]")
        if lo < t_model[0] or hi > t_model[-1]:
            raise ValueError(f"t_range = ({lo:.3g}, {hi:.3g}) s is not within the model's "
                             f"times [{t_model[0]:.3g}, {t_model[-1]:.3g}] s")
    model = getattr(sol, measured.quantity)[k]
    inside = (measured.t >= lo) & (measured.t <= hi)
    if not inside.any():
        raise ValueError(f"misfit: no measured time lies within [{lo:.3g}, {hi:.3g}] s")
    lt = np.log(measured.t[inside])
    diff = np.interp(lt, np.log(t_model), model) - measured.values[inside]
    w = log_time_weights(measured.t[inside])
    rms = math.sqrt(float(np.sum(w * diff ** 2) / np.sum(w)))
    if relative:
        scale = float(np.max(np.abs(measured.values[inside])))
        return rms / scale if scale > 0 else math.nan
    return rms
