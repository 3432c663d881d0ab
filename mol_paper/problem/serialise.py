"""Scenes as plain data and JSON, and back.

:func:`scene_to_dict` writes a scene's parameters as plain (JSON-able) data and
:func:`scene_from_dict` rebuilds an equal scene; a retention law is written as its
fields plus its ``kind``, the name of its class (:data:`RETENTION_LAWS`), a scene as
its fields plus its ``type`` (:data:`~mol_paper.problem.scenes.SCENE_TYPES`). Fields
added since the layout was fixed (:data:`ADDED_FIELDS`: a medium's residual saturation
and permeability, the laws' pressure forms and pore connectivity, a liquid's density,
a scene's initial state) are left out at their defaults, so that everything that could
be written before is written exactly as before (study fingerprints depend on it).
:func:`to_json` / :func:`from_json` are the JSON encoding of saved files and study
records: strict JSON by default, with inf, -inf and nan as the strings ``"inf"``,
``"-inf"``, ``"nan"``.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np

from ..laws import BrooksCorey, VanGenuchten
from .initial import InitialState
from .parameters import Liquid, Medium, Sheet
from .scenes import CONDITION_TYPES, SCENE_TYPES, scene_fields, scene_type

__all__ = ["RETENTION_LAWS", "ADDED_FIELDS", "medium_to_dict", "medium_from_dict",
           "retention_to_dict", "retention_from_dict", "scene_to_dict", "scene_from_dict",
           "to_json", "from_json"]

#: The retention laws a medium may carry, by class name (the ``kind`` in files).
RETENTION_LAWS = {cls.__name__: cls for cls in (BrooksCorey, VanGenuchten)}

#: Fields added after the layout was fixed → their defaults, at which they are not written.
ADDED_FIELDS = {Medium: {"residual_saturation": 0.0, "permeability": None},
                BrooksCorey: {"bubbling_pressure": None},
                VanGenuchten: {"alpha": None, "air_entry_pressure": None, "l": 0.5},
                Liquid: {"density": 1000.0}}


def _fields(obj) -> dict:
    """``obj``'s fields as plain data, without the added ones at their defaults."""
    d = dataclasses.asdict(obj)
    for name, default in ADDED_FIELDS.get(type(obj), {}).items():
        if d[name] == default and type(d[name]) is type(default):
            del d[name]
    return d


def retention_to_dict(law) -> dict | None:
    """A retention law as its fields plus its ``kind`` (None: the linear law)."""
    return None if law is None else {"kind": type(law).__name__, **_fields(law)}


def retention_from_dict(d: dict | None):
    """Inverse of :func:`retention_to_dict`: ``{"kind": "BrooksCorey", …fields}`` → the
    law; ``ValueError`` naming an unknown kind or field."""
    if d is None:
        return None
    law = dict(d)
    kind = law.pop("kind", None)
    if kind not in RETENTION_LAWS:
        raise ValueError(f"retention law kind = {kind!r} must be one of "
                         f"{', '.join(RETENTION_LAWS)}")
    cls = RETENTION_LAWS[kind]
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(law) - names)
    if unknown:
        raise ValueError(f"{kind} has no field {', '.join(map(repr, unknown))}; its fields: "
                         f"{', '.join(sorted(names))}")
    return cls(**law)


def medium_to_dict(m: Medium | None) -> dict | None:
    """A medium as plain data; a retention law as its fields plus its ``kind``."""
    if m is None:
        return None
    d = _fields(m)
    d["retention"] = retention_to_dict(m.retention)
    return d


def medium_from_dict(d: dict | None) -> Medium | None:
    """Inverse of :func:`medium_to_dict`."""
    if d is None:
        return None
    d = dict(d)
    d["retention"] = retention_from_dict(d.get("retention"))
    return Medium(**d)


def scene_to_dict(scene) -> dict:
    """The scene's parameters as plain (JSON-able) data; inverse :func:`scene_from_dict`."""
    kind = scene_type(scene)
    out = {"type": kind, "liquid": _fields(scene.liquid)}
    if _has_medium(kind):   # a wicking strip: its material (the solved sheet follows)
        out["medium"] = medium_to_dict(scene.medium)
    else:
        sheet = scene.sheet
        out["sheet"] = {"paper": medium_to_dict(sheet.paper),
                        "coating": medium_to_dict(sheet.coating),
                        "coated_sides": sheet.coated_sides}
    for name in scene_fields(kind):
        value = getattr(scene, name)
        if name == "conditions":
            value = [dict(kind=type(c).__name__, **dataclasses.asdict(c)) for c in value]
        elif name == "initial":
            if value == InitialState():
                continue   # (an added field, left out at its default)
            value = dataclasses.asdict(value)
        out[name] = value
    return out


def scene_from_dict(d: dict):
    """Rebuild a scene from :func:`scene_to_dict`'s output."""
    liquid = Liquid(**d["liquid"])
    kind = d["type"]
    if kind not in SCENE_TYPES:
        raise ValueError(f"scene type {kind!r} is not one of {', '.join(SCENE_TYPES)}")
    kw = {name: d[name] for name in scene_fields(kind) if name in d}
    if "initial" in kw:
        kw["initial"] = InitialState(**kw["initial"])
    if _has_medium(kind):
        return SCENE_TYPES[kind](medium=medium_from_dict(d["medium"]), liquid=liquid, **kw)
    s = d["sheet"]
    sheet = Sheet(medium_from_dict(s["paper"]), medium_from_dict(s["coating"]),
                  s["coated_sides"])
    if "conditions" in kw:
        conds = []
        for c in kw["conditions"]:
            c = dict(c)
            conds.append(CONDITION_TYPES[c.pop("kind")](**c))
        kw["conditions"] = tuple(conds)
    return SCENE_TYPES[kind](sheet, liquid, **kw)


def _has_medium(kind: str) -> bool:
    """True if the scene type is made of one medium (a strip), not of a sheet."""
    return "medium" in {f.name for f in dataclasses.fields(SCENE_TYPES[kind])}


_NON_FINITE = {"inf": math.inf, "-inf": -math.inf, "nan": math.nan}


def _finite_only(x):
    """``x`` with every non-finite float replaced by its name ("inf", "-inf", "nan")."""
    if isinstance(x, float) and not math.isfinite(x):
        return "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf")
    if isinstance(x, dict):
        return {k: _finite_only(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite_only(v) for v in x]
    return x


def to_json(obj, *, strict: bool = True) -> str:
    """``obj`` (dicts, lists, numbers, numpy scalars and arrays, dataclasses) as JSON, keys sorted.

    ``strict=True``: valid JSON for any parser; inf, -inf and nan are written as the
    strings ``"inf"``, ``"-inf"``, ``"nan"`` (:func:`from_json` reads them back as
    floats). ``strict=False``: Python's extension ``Infinity``/``NaN`` (kept for the
    keys and fingerprints of sweep files, which must not change).
    """
    if not strict:
        return json.dumps(obj, default=_jsonable, sort_keys=True)
    plain = json.loads(json.dumps(obj, default=_jsonable))   # numpy, dataclasses → plain
    return json.dumps(_finite_only(plain), sort_keys=True, allow_nan=False)


def from_json(text: str):
    """Inverse of :func:`to_json`: the strings "inf", "-inf", "nan" become floats again
    (and the extension ``Infinity`` of older files is read too)."""
    def back(x):
        if isinstance(x, str):
            return _NON_FINITE.get(x, x)
        if isinstance(x, dict):
            return {k: back(v) for k, v in x.items()}
        if isinstance(x, list):
            return [back(v) for v in x]
        return x
    return back(json.loads(text))


def _jsonable(x):
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    if dataclasses.is_dataclass(x):
        return dataclasses.asdict(x)
    raise TypeError(f"{type(x).__name__} is not JSON serialisable")
