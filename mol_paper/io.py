"""Saving and loading solutions: NetCDF (through xarray) and CSV.

:func:`save` picks the format by the file's suffix (case-insensitive), one of
:data:`SAVE_SUFFIXES`; any other suffix is refused, and so is a folder that does
not exist.

NetCDF (``.nc``)
    A :class:`~mol_paper.solution.Solution` on the dimensions ``t`` (output
    times, coordinate ``t`` [s]) and ``node`` (the positions through the sheet,
    with the coordinates ``z`` [m], ``layer`` and ``weight`` [m]); the fields
    ``capillary_pressure``, ``pore_saturation``, ``fiber_saturation`` (t, node)
    and ``absorbed_volume``, ``liquid_volume``, ``excess_liquid_volume``, ``strain``,
    ``curvature`` (t),
    each with ``units`` and ``long_name``. ``z`` is not the index of its
    dimension because a layer interface appears twice (once per layer, with the
    saturation on either side of the jump). The scene (sheet, liquid, face
    conditions), solver settings, statistics, events and the package version are
    JSON attributes, as is the liquid held at t = 0 (``initial_liquid_volume``
    [m³/m²], a number), strict JSON: an infinite number (e.g. ``chi_E`` of a medium
    whose modulus does not soften, ``dt_max``) is written as the string
    ``"inf"`` (``"-inf"``, and nan as ``"nan"``), which :func:`from_json` turns
    back into a float. :func:`load` rebuilds an equal Solution (the scene from
    its parameters, so strain and curvature are recomputed, and equal, on
    access); it also reads the files of the first layout
    (``mol_paper.solution/1``: ``z`` as the dimension). Needs the optional extra
    ``io`` (``pip install "mol_paper[io]"``: xarray). The default engine is
    xarray's ``"scipy"`` backend (NetCDF 3, 64-bit offset): no compiled library
    needed, and netCDF4/h5netcdf readers open it too.
    A file that cannot be rebuilt (not NetCDF, truncated, another format, a layout
    this version does not know, a variable missing) is refused with a one-line
    ``ValueError`` naming the file and the reason (see :func:`load`).
CSV (``.csv``)
    :func:`save_csv` writes the scalar time series for spreadsheets (no extra
    needed). It holds no profiles, so it cannot be loaded back into a Solution.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .formats import (
    FIELDS,
    FORMAT,
    READABLE_FORMATS,
    SAVE_SUFFIXES,
    check_output_path,
    require_xarray,
    save,
    save_csv,
    timeseries,
    to_dataset,
)
from .problem.serialise import from_json, scene_from_dict, scene_to_dict, to_json
from .solution import Solution

__all__ = ["save", "load", "to_dataset", "from_dataset", "save_csv", "scene_to_dict",
           "scene_from_dict", "timeseries", "to_json", "from_json", "check_output_path",
           "require_xarray", "SAVE_SUFFIXES", "FORMAT", "READABLE_FORMATS", "FIELDS"]


# what a file must hold to be rebuilt (excess_liquid_volume and inlet_flux are optional:
# files written before they were reported lack them; strain and curvature are recomputed)
_REQUIRED_VARIABLES = ("t", "z", "layer", "weight", "capillary_pressure", "pore_saturation",
                       "fiber_saturation", "absorbed_volume", "liquid_volume")
_REQUIRED_ATTRS = ("events", "stats", "scene", "settings", "status", "message")
# the first bytes of NetCDF 3 (classic, 64-bit offset, 64-bit data) and of NetCDF 4 (HDF5)
_NETCDF3_MAGIC = (b"CDF\x01", b"CDF\x02", b"CDF\x05")
_HDF5_MAGIC = b"\x89HDF\r\n\x1a\n"


def _check_dataset(ds) -> None:
    """``ValueError`` (one line) if ``ds`` is not a solution this version can rebuild."""
    fmt = ds.attrs.get("format")
    if fmt not in READABLE_FORMATS:
        known = " and ".join(READABLE_FORMATS)
        if isinstance(fmt, str) and fmt.startswith("mol_paper.solution/"):
            raise ValueError(f"written in the layout {fmt!r}, which this version of mol_paper "
                             f"({_version()}) does not know (a newer one?); it reads {known}")
        what = "no 'format' attribute" if fmt is None else f"the format attribute {fmt!r}"
        raise ValueError(f"not a mol_paper solution ({what}; a solution file has "
                         f"format {FORMAT!r})")
    missing = [n for n in _REQUIRED_VARIABLES if n not in ds.variables]
    missing_attrs = [n for n in _REQUIRED_ATTRS if n not in ds.attrs]
    if missing or missing_attrs:
        parts = ([f"the variable{'s' if len(missing) > 1 else ''} {', '.join(missing)}"]
                 if missing else []) + \
            ([f"the attribute{'s' if len(missing_attrs) > 1 else ''} "
              f"{', '.join(missing_attrs)}"] if missing_attrs else [])
        raise ValueError(f"a {fmt} file without {' and '.join(parts)}: it was not written by "
                         "mol_paper.save, or was edited")


def _version() -> str:
    from . import __version__
    return __version__


def from_dataset(ds):
    """Rebuild a Solution from :func:`to_dataset`'s output (either layout, see the module).

    ``ValueError`` if ``ds`` is not a solution: another format, a newer layout, a
    missing variable or attribute, an attribute that is not valid JSON.
    """
    _check_dataset(ds)
    attrs = {}
    for name in ("events", "stats", "scene", "settings"):
        try:
            attrs[name] = from_json(ds.attrs[name])
        except ValueError as err:     # json.JSONDecodeError is a ValueError
            raise ValueError(f"the attribute {name!r} is not valid JSON ({err})") from None
    layer = np.array([str(v.decode() if isinstance(v, bytes) else v)
                      for v in ds["layer"].values])
    # files written before the excess volume was reported lack it (then: zeros)
    f = {n: np.asarray(ds[n].values, dtype=float) for n in FIELDS if n in ds}
    return Solution(t=np.asarray(ds["t"].values, dtype=float),
                    z=np.asarray(ds["z"].values, dtype=float), layer=layer,
                    weights=np.asarray(ds["weight"].values, dtype=float),
                    capillary_pressure=f["capillary_pressure"],
                    pore_saturation=f["pore_saturation"],
                    fiber_saturation=f["fiber_saturation"],
                    absorbed_volume=f["absorbed_volume"], liquid_volume=f["liquid_volume"],
                    excess_liquid_volume=f.get("excess_liquid_volume"),
                    inlet_flux=(np.asarray(ds["inlet_flux"].values, dtype=float)
                                if "inlet_flux" in ds else None),
                    events=attrs["events"], stats=attrs["stats"],
                    scene=scene_from_dict(attrs["scene"]), settings=attrs["settings"],
                    status=int(ds.attrs["status"]), message=str(ds.attrs["message"]),
                    # (files of a dry start written before the attribute: 0)
                    initial_liquid_volume=float(ds.attrs.get("initial_liquid_volume", 0.0)))


def load(path):
    """Read a Solution from a NetCDF file written by :func:`save` (``.nc``).

    Raises
    ------
    FileNotFoundError
        If there is no such file.
    ValueError
        One line naming the file and what is wrong: a CSV written by :func:`save_csv`
        (only the scalar time series: it cannot be loaded back); a file that is not
        NetCDF (by its first bytes: e.g. a study's ``.jsonl``); a NetCDF file that
        cannot be read (truncated or damaged); a NetCDF 4 file when neither netCDF4
        nor h5netcdf is installed; a NetCDF file that is not a mol_paper solution; a
        solution of a layout this version does not know (a newer version's, e.g.
        ``mol_paper.solution/9``: the message names the layouts it reads); a missing
        variable or attribute.
    """
    xr = require_xarray()
    path = Path(path)
    if path.suffix.lower() == ".csv":
        raise ValueError(f"load reads the NetCDF files that save writes (.nc); {str(path)!r} "
                         "is a CSV time series (no profiles): read it with csv or pandas")
    if not path.is_file():
        raise FileNotFoundError(f"no such file: {str(path)!r}")
    with path.open("rb") as fh:
        head = fh.read(8)
    if not (head[:4] in _NETCDF3_MAGIC or head == _HDF5_MAGIC):
        hint = " (a study's results file? JSON lines: read it with mol_paper.SweepResult.load)" \
            if path.suffix.lower() in (".jsonl", ".json") else ""
        raise ValueError(f"{path}: not a NetCDF file (it starts with {head!r}){hint}; load "
                         "reads the NetCDF files that save writes (.nc)")
    if head == _HDF5_MAGIC and not _netcdf4_reader():
        raise ValueError(f"{path}: a NetCDF 4 (HDF5) file; reading it needs h5netcdf or "
                         "netCDF4 (pip install h5netcdf); mol_paper.save writes NetCDF 3")
    try:
        ds = xr.open_dataset(path, decode_times=False, decode_timedelta=False)
        with ds:
            ds.load()
    except (ValueError, OSError, TypeError, KeyError, IndexError) as err:
        # the reader's own words (a numpy dtype message for a truncated file) stay in the
        # chained exception; the message says what it means
        raise ValueError(f"{path}: a NetCDF file that cannot be read, truncated or damaged "
                         f"({path.stat().st_size} bytes; the reader: {type(err).__name__}); "
                         "write it again with save") from err
    try:
        return from_dataset(ds)
    except ValueError as err:
        raise ValueError(f"{path}: {err}") from None


def _netcdf4_reader() -> bool:
    """Whether a NetCDF 4 reader for xarray (h5netcdf or netCDF4) is installed."""
    import importlib.util
    return any(importlib.util.find_spec(m) is not None for m in ("h5netcdf", "netCDF4"))
