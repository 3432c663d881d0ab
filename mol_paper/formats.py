"""The files a solution is written to: the NetCDF layout and the CSV time series.

The writers read a :class:`~mol_paper.solution.Solution` by its attributes only, so
that the solution can save itself; reading a file back into a Solution is
:mod:`mol_paper.io`'s (:func:`~mol_paper.io.load`), which also documents the layout.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from .problem.serialise import scene_to_dict, to_json

__all__ = ["FORMAT", "READABLE_FORMATS", "SAVE_SUFFIXES", "FIELDS", "require_xarray",
           "to_dataset", "check_output_path", "save", "timeseries", "save_csv"]

FORMAT = "mol_paper.solution/2"        #: the layout :func:`save` writes
READABLE_FORMATS = (FORMAT, "mol_paper.solution/1")   # /1: z was the dimension of the profiles

#: the file suffixes a solution is written under (compared in lower case) → what they hold
SAVE_SUFFIXES = {".nc": "NetCDF (the whole solution; mol_paper.load reads it back)",
                 ".csv": "CSV (the scalar time series)"}

#: the NetCDF variables of a solution: name → (dimensions, units, long name)
FIELDS = {
    "capillary_pressure": (("t", "node"), "Pa", "capillary pressure p_c"),
    "pore_saturation": (("t", "node"), "1", "pore saturation S_p"),
    "fiber_saturation": (("t", "node"), "1", "fiber saturation S_f (nan where no fibers)"),
    "absorbed_volume": (("t",), "m3 m-2", "liquid that entered through the faces per area"),
    "liquid_volume": (("t",), "m3 m-2", "liquid in the sheet per area"),
    "excess_liquid_volume": (("t",), "m3 m-2",
                             "liquid held beyond the reported saturations per area"),
    "strain": (("t",), "1", "mean (mid-plane) strain epsilon_0"),
    "curvature": (("t",), "m-1", "curvature kappa (negative: downward curl)"),
}
#: written only for a wicking strip (its Solution.inlet_flux is not None)
STRIP_FIELDS = {"inlet_flux": (("t",), "m s-1", "Darcy flux entering at the wetted end")}


# ---------------------------------------------------------------- NetCDF

def require_xarray():
    """The xarray module; ``ImportError`` naming the extra to install if it is missing."""
    try:
        import xarray
    except ImportError:   # pragma: no cover - depends on the installation
        raise ImportError("saving and loading NetCDF needs xarray: "
                          'pip install "mol_paper[io]"') from None
    return xarray


def to_dataset(sol):
    """The solution as an :class:`xarray.Dataset` (what :func:`save` writes).

    Profiles are on ``(t, node)``; ``z``, ``layer`` and ``weight`` are coordinates
    of ``node``. A thickness average of a layer is
    ``(f * ds.weight).where(ds.layer == "paper").sum("node") /
    ds.weight.where(ds.layer == "paper").sum()`` (as
    :meth:`Solution.mean_pore_saturation`); the value at a height ``z0`` is
    ``f.isel(node=abs(ds.z - z0).argmin("node"))``, or, within one layer (where z is
    unique), ``f.where(ds.layer == "paper", drop=True).swap_dims(node="z")
    .interp(z=z0)``.
    """
    xr = require_xarray()
    from . import __version__
    data = {}
    for name, (dims, units, long_name) in FIELDS.items():
        data[name] = (dims, np.asarray(getattr(sol, name), dtype=float),
                      {"units": units, "long_name": long_name})
    if sol.inlet_flux is not None:
        for name, (dims, units, long_name) in STRIP_FIELDS.items():
            data[name] = (dims, np.asarray(getattr(sol, name), dtype=float),
                          {"units": units, "long_name": long_name})
    coords = {"t": ("t", np.asarray(sol.t, dtype=float), {"units": "s", "long_name": "time"}),
              "z": ("node", np.asarray(sol.z, dtype=float),
                    {"units": "m", "long_name": "height above the bottom face (an interface "
                     "appears twice, once per layer)"}),
              "layer": ("node", np.asarray(sol.layer).astype(str),
                        {"long_name": "layer of each position (paper or coating)"}),
              "weight": ("node", np.asarray(sol.weights, dtype=float),
                         {"units": "m", "long_name": "integration weight: control-volume "
                          "width of each position within its layer"})}
    attrs = {"format": FORMAT, "mol_paper_version": __version__,
             "title": f"mol_paper solution: {type(sol.scene).__name__}",
             "scene": to_json(scene_to_dict(sol.scene)), "settings": to_json(sol.settings),
             "stats": to_json(sol.stats), "events": to_json(sol.events),
             "status": int(sol.status), "message": str(sol.message),
             "initial_liquid_volume": float(sol.initial_liquid_volume)}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def check_output_path(path, suffixes=SAVE_SUFFIXES, what: str = "path") -> Path:
    """``path`` as a Path if its suffix (case-insensitive) is one of ``suffixes`` (all
    accepted when None) and its folder exists; else a ``ValueError`` naming ``what``.

    Used before a run (command line, sweeps) so that a bad output path fails at once.
    """
    path = Path(path)
    if suffixes is not None and path.suffix.lower() not in suffixes:
        listed = "; ".join(f"{k}: {v}" for k, v in suffixes.items()) \
            if isinstance(suffixes, dict) else ", ".join(suffixes)
        raise ValueError(f"{what} = {str(path)!r}: the suffix {path.suffix!r} is not one that "
                         f"is written; use {listed}")
    parent = path.parent
    if not parent.is_dir():
        raise ValueError(f"{what} = {str(path)!r}: the folder {str(parent)!r} does not exist "
                         "(it is not created)")
    return path


def save(sol, path, *, engine: str = "scipy") -> Path:
    """Write ``sol`` to ``path``, in the format of its suffix; returns the path.

    ``.nc`` (any case): NetCDF (see the module docstring); ``.csv``: the scalar
    time series (:func:`save_csv`). Other suffixes, and a folder that does not
    exist, raise ``ValueError`` (:data:`SAVE_SUFFIXES` lists the suffixes).
    ``engine`` is xarray's, for NetCDF: ``"scipy"`` (NetCDF 3, default, no compiled
    library), ``"netcdf4"`` or ``"h5netcdf"`` (NetCDF 4, if installed).
    """
    path = check_output_path(path)
    if path.suffix.lower() == ".csv":
        return save_csv(sol, path)
    to_dataset(sol).to_netcdf(path, engine=engine)
    return path


# ---------------------------------------------------------------- CSV

def timeseries(sol) -> dict[str, np.ndarray]:
    """Scalar time series ``{column header: (n_t,) array}`` (what :func:`save_csv` writes)."""
    strip = sol.scene.domain == "strip"
    cols = {"t [s]": sol.t,
            # a strip's layer is "paper" (its NetCDF layer coordinate and Solution.layer)
            "mean pore saturation paper [-]":
            sol.mean_pore_saturation("paper")}
    if np.any(sol.layer == "coating"):
        cols["mean pore saturation coating [-]"] = sol.mean_pore_saturation("coating")
    cols["mean fiber saturation [-]"] = sol.mean_fiber_saturation()
    cols["absorbed volume [m3/m2]"] = sol.absorbed_volume
    cols["strain [-]"] = sol.strain
    cols["curvature [1/m]"] = sol.curvature
    if strip:
        cols["inlet flux [m/s]"] = sol.inlet_flux
        level = sol.scene.front_level   # stop_at's level, else 0.5 (above the start)
        cols[f"wetted length (front level {level:g}) [m]"] = sol.front_position(level)
    return cols


def save_csv(sol, path) -> Path:
    """Write the scalar time series of ``sol`` (t, mean pore saturation of paper and
    coating, mean fiber saturation, absorbed volume, strain, curvature) as CSV.

    ``path`` must end in ``.csv`` (any case) and its folder must exist (``ValueError``).
    """
    path = check_output_path(path, (".csv",))
    cols = timeseries(sol)
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for row in zip(*cols.values(), strict=True):
            w.writerow([_fmt(v) for v in row])
    return path


def _fmt(v) -> str:
    v = float(v) + 0.0     # -0.0 (a curvature of a dry sheet: −(…)·0) is written as 0.0
    return "nan" if math.isnan(v) else repr(v)
