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


def from_dataset(ds):
    """Rebuild a Solution from :func:`to_dataset`'s output (either layout, see the module)."""
    if ds.attrs.get("format") not in READABLE_FORMATS:
        raise ValueError(f"not a mol_paper solution (format attribute "
                         f"{ds.attrs.get('format')!r}, expected one of {READABLE_FORMATS})")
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
                    events=from_json(ds.attrs["events"]), stats=from_json(ds.attrs["stats"]),
                    scene=scene_from_dict(from_json(ds.attrs["scene"])),
                    settings=from_json(ds.attrs["settings"]),
                    status=int(ds.attrs["status"]), message=str(ds.attrs["message"]),
                    # (files of a dry start written before the attribute: 0)
                    initial_liquid_volume=float(ds.attrs.get("initial_liquid_volume", 0.0)))


def load(path):
    """Read a Solution from a NetCDF file written by :func:`save` (``.nc``).

    A CSV written by :func:`save_csv` holds only the scalar time series and cannot
    be loaded back; ``ValueError`` says so, and names a file xarray cannot open.
    """
    xr = require_xarray()
    path = Path(path)
    if path.suffix.lower() == ".csv":
        raise ValueError(f"load reads the NetCDF files that save writes (.nc); {str(path)!r} "
                         "is a CSV time series (no profiles): read it with csv or pandas")
    if not path.is_file():
        raise FileNotFoundError(f"no such file: {str(path)!r}")
    try:
        ds = xr.open_dataset(path, decode_times=False, decode_timedelta=False)
    except (ValueError, OSError, TypeError) as err:
        raise ValueError(f"load reads the NetCDF files that save writes (.nc); {str(path)!r} "
                         f"could not be opened as NetCDF: {err}") from None
    with ds:
        ds.load()
        return from_dataset(ds)
