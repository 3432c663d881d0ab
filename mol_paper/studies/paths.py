"""Parameter paths: the one grammar in which studies, calibrations and the command
line name what they change.

A path is dotted and names a field of the scene or of a run setting; it is applied
to a copy (frozen dataclasses, :func:`dataclasses.replace`):

* ``paper.<field>``, ``coating.<field>`` — a field of the paper / coating
  :class:`~mol_paper.problem.parameters.Medium` (of a wicking strip: ``medium.<field>``,
  also written ``paper.<field>``); deeper paths reach into a field
  that is itself a dataclass, e.g. ``paper.retention.lambda_`` (the paper's
  :class:`~mol_paper.laws.BrooksCorey` law); ``paper`` / ``coating`` alone take a
  Medium or a preset name (``"MondiNF"``; ``coating = "none"``: no coating medium);
* ``paper.retention`` / ``coating.retention`` (a strip's ``medium.retention``) — the
  layer's retention law: ``linear``
  (the thesis' law), a law's class name, ``BrooksCorey`` or ``VanGenuchten`` (any case:
  that law fitted to the medium's linear law, :func:`~mol_paper.analysis.fitting.with_fitted_law`),
  or a table of its fields with its ``kind``, as a saved scene writes it:
  ``{kind = "BrooksCorey", bubbling_radius = 2e-6, lambda_ = 1.1}`` (a TOML inline
  table; on the command line the same text); then ``paper.retention.<field>`` changes
  one of its fields;
* ``liquid.<field>`` or ``liquid`` (a Liquid or a preset name, ``"ML1"``);
* ``initial.pore_saturation``, ``initial.fiber_saturation`` — the initial state
  (:class:`~mol_paper.problem.initial.InitialState`), uniform; ``initial.<field>.paper``
  (``.coating``) one layer's; ``initial`` alone an InitialState, a table of its fields
  or ``dry``;
* ``sheet.coated_sides`` (also ``coated_sides``): ``"none"|"top"|"bottom"|"both"``;
* scene fields (of the scene types in
  :data:`~mol_paper.problem.scenes.SCENE_TYPES`): ``dose`` and ``face`` (curl
  test), ``exploit_symmetry``, ``length``, ``inclination_deg``, ``stop_at`` (wicking);
  also written ``scene.dose`` …;
* run settings: ``mesh.<field>`` (e.g. ``mesh.n_nodes``), ``solver.<field>``
  (e.g. ``solver.rtol``), ``options.<field>`` (:class:`TransportOptions`).

A value given as text (the command line, a TOML string) is converted to the
field's type: numbers for numeric fields (``"abc"`` is refused as not a
number; a field annotated ``float | None`` takes a number or ``none`` even while
it is None, e.g. ``paper.permeability``), ``true/false/yes/no/1/0`` (any case) for a boolean field
(:func:`parse_bool`; anything else is refused). An integer for a float field
becomes a float. Other values are passed on as they are and checked by the
dataclass they go into. An unknown path raises :class:`ParameterPathError`, a bad
value for a known one ``ValueError``. So does a path whose value would never enter the
scene, rather than being set and ignored: a coating's fiber and swelling fields
(``coating.fiber_capacity``, ``fiber_diffusivity``, ``fiber_half_thickness``,
``hygro_coefficient``, ``chi_E``: a coating has pores only), ``liquid.density`` through
a sheet (gravity acts only along a wicking strip), and a strip's ``medium.thickness``
(the flow runs along its ``length``).

The changes of one call of :func:`apply` are applied whole object first
(:func:`application_order`): ``paper``, ``coating``, ``liquid``, ``initial`` before their
fields, a retention law after its medium's other fields, so that ``{"coating.thickness":
5e-6, "coating": "Coating"}`` is the Coating preset 5 µm thick in either key order.
"""

from __future__ import annotations

import dataclasses
import tomllib

import numpy as np

from ..integrate import IDA
from ..problem import presets
from ..problem.initial import LAYER_ROLES, InitialState
from ..problem.parameters import LIQUID_UNITS, MEDIUM_UNITS, Liquid, Medium
from ..problem.scenes import SCENE_TYPES, scene_fields
from ..text import with_article
from ..transport.mesh import Mesh
from ..transport.options import TransportOptions

__all__ = ["PATH_FAMILIES", "ParameterPathError", "parse_bool", "parse_stop_at", "apply",
           "apply_path", "read_path", "parameter_unit", "application_order", "reordered"]

#: The fields of the scene types that a path may name directly (``dose``) or as
#: ``scene.<field>``; sheet, liquid and the conditions have their own paths.
SCENE_FIELDS = tuple(dict.fromkeys(
    name for kind in SCENE_TYPES for name in scene_fields(kind)
    if name not in ("conditions", "initial")))

#: The parameter-path families: path → what it changes.
PATH_FAMILIES = {
    "paper.<field>": "a field of the paper Medium (e.g. paper.porosity; deeper into a "
                     "retention law: paper.retention.lambda_)",
    "coating.<field>": "a field of the coating Medium (e.g. coating.thickness)",
    "paper.retention": "the paper's retention law: linear, BrooksCorey or VanGenuchten "
                       "(fitted to the linear law), or {kind = \"BrooksCorey\", "
                       "bubbling_radius = 2e-6, lambda_ = 1.1} (also coating.retention)",
    "liquid.<field>": "a field of the Liquid (e.g. liquid.viscosity)",
    "initial.<field>": "the initial state: initial.pore_saturation, "
                       "initial.fiber_saturation (uniform), initial.fiber_saturation.paper "
                       "(one layer)",
    "paper": "the paper: a Medium or preset name (MondiCF, MondiNF)",
    "coating": "the coating medium: a Medium, preset name (Coating) or none",
    "liquid": "the liquid: a Liquid or preset name (DW, ML1…ML4)",
    "sheet.coated_sides": "coated faces: none | top | bottom | both (also coated_sides)",
    "medium.<field>": "a field of a wicking strip's Medium (also paper.<field>)",
    "dose": "curl test: liquid per area [m³/m²] (also scene.dose)",
    "length": "wicking: strip length [m]",
    "inclination_deg": "wicking: angle above the horizontal [°] (90: capillary rise)",
    "stop_at": "wicking: stop when the front reaches this position [m] (or "
               "'position, level': the front at that level)",
    "face": "curl test: the printed face, top | bottom",
    "exploit_symmetry": "immersion/scene: solve half of a symmetric sheet (true/false)",
    "mesh.<field>": "a Mesh setting (n_nodes, grading)",
    "solver.<field>": "a solver setting (IDA: rtol, atol, …; BackwardEuler: dt, …)",
    "options.<field>": "a TransportOptions setting (exchange, saturated_storage, "
                       "kink_smoothing, fiber_floor)",
}
_RUN_SETTINGS = ("mesh", "solver", "options")
#: the Medium fields that act through fibers only: a coating's never enter
_FIBER_FIELDS = ("fiber_capacity", "fiber_diffusivity", "fiber_half_thickness",
                 "hygro_coefficient", "chi_E")

_TRUE, _FALSE = ("true", "yes", "1"), ("false", "no", "0")


class ParameterPathError(ValueError):
    """An unknown parameter path (as opposed to a bad value for a known one)."""


def parse_bool(text: str) -> bool:
    """``true/yes/1`` → True, ``false/no/0`` → False (any case, surrounding blanks
    ignored); ``ValueError`` for any other text."""
    low = str(text).strip().lower()
    if low in _TRUE:
        return True
    if low in _FALSE:
        return False
    raise ValueError(f"{text!r} is not a boolean: give one of "
                     f"{', '.join(_TRUE + _FALSE)} (any case)")


def _optional_number(annotation) -> type | None:
    """``float`` / ``int`` for a field annotated ``float | None`` / ``int | None`` (the
    field's default None gives no type to convert text to), else None."""
    kinds = {t.strip() for t in str(annotation or "").split("|")}
    if "None" not in kinds or not kinds - {"None"} <= {"float", "int"}:
        return None
    return float if "float" in kinds else int


def parse_stop_at(text: str) -> float | tuple[float, float] | None:
    """A wicking strip's ``stop_at`` from text: ``"x"`` (a position [m]), ``"x, level"``
    (the front at ``level``, :meth:`Wicking.front_saturation`) or ``"none"``;
    ``ValueError`` otherwise."""
    low = str(text).strip()
    if low.lower() == "none":
        return None
    try:
        values = tuple(float(v) for v in low.strip("()[]").split(","))
    except ValueError:
        raise ValueError(f"{text!r} is not a position or 'position, level'") from None
    if len(values) > 2:
        raise ValueError(f"{text!r} is not a position or 'position, level'")
    return values[0] if len(values) == 1 else values


def _from_text(current, value, annotation=None):
    """``value`` converted to the type of the field's ``current`` value if it is text;
    a field annotated ``float | None`` takes a number or ``none`` whatever its value."""
    optional = _optional_number(annotation)
    if isinstance(value, str) and optional is not None:
        if value.strip().lower() == "none":
            return None
        current = optional(0) if current is None else current
    if not isinstance(value, str) or isinstance(current, str) or current is None:
        return value
    if isinstance(current, (bool, np.bool_)):
        return parse_bool(value)
    if isinstance(current, (int, float, np.integer, np.floating)):
        text = value.strip()
        try:
            number = float(text)
        except ValueError:
            raise ValueError(f"{value!r} is not a number") from None
        if isinstance(current, (int, np.integer)):
            if not number.is_integer():
                raise ValueError(f"{value!r} is not an integer")
            return int(number)
        return number
    return value


def _init_fields(obj) -> set[str]:
    return {f.name for f in dataclasses.fields(obj) if f.init}


def _replace(obj, owner: str, names: list[str], value):
    """``obj`` with the field ``names[0]`` (and deeper, into a dataclass field) set."""
    name, rest = names[0], names[1:]
    fields = _init_fields(obj)
    if name not in fields:
        raise ParameterPathError(f"unknown parameter '{owner}.{name}'; "
                                 f"{owner} has {', '.join(sorted(fields))}")
    current = getattr(obj, name)
    if rest:
        if not dataclasses.is_dataclass(current):
            hint = ("(the linear law): set it to BrooksCorey or VanGenuchten first (fitted "
                    "to the linear law) or to a table {kind = …, …}"
                    if name == "retention" and current is None else "")
            raise ParameterPathError(
                f"unknown parameter '{owner}.{name}.{rest[0]}': '{owner}.{name}' is "
                f"{current!r}{' ' + hint if hint else ''}, which has no fields")
        value = _replace(current, f"{owner}.{name}", rest, value)
        return dataclasses.replace(obj, **{name: value})
    annotation = next(f.type for f in dataclasses.fields(obj) if f.name == name)
    value = _from_text(current, value, annotation)
    if (isinstance(current, float) or _optional_number(annotation) is float) \
            and isinstance(value, (int, np.integer)) \
            and not isinstance(value, bool):
        value = float(value)   # TOML / command-line integers for float fields
    return dataclasses.replace(obj, **{name: value})


def _as(kind: str, value):
    """A Medium / Liquid from a preset name (or the object itself)."""
    if kind == "liquid":
        return value if isinstance(value, Liquid) else presets.liquid(value)
    if isinstance(value, Medium):
        return value
    if kind == "paper":
        return presets.paper(value)
    if value is None or (isinstance(value, str) and value.strip().lower() == "none"):
        return None
    return presets.coating(value)


def _table(value):
    """A dict from a TOML inline table given as text (``{kind = "BrooksCorey", …}``);
    anything else unchanged."""
    if isinstance(value, str) and value.strip().startswith("{"):
        try:
            return tomllib.loads(f"value = {value.strip()}")["value"]
        except tomllib.TOMLDecodeError as err:
            raise ValueError(f"{value!r} is not a TOML inline table: {err}") from None
    return value


def _retention(medium: Medium, value):
    """A retention law from a path value: None / ``linear``, a law, a table of its fields
    with its ``kind``, or a class name (the law fitted to the medium's linear law)."""
    from ..laws import BrooksCorey, VanGenuchten
    from ..problem.serialise import RETENTION_LAWS, retention_from_dict
    value = _table(value)
    if value is None or isinstance(value, (BrooksCorey, VanGenuchten)):
        return value
    if isinstance(value, dict):
        return retention_from_dict(value)
    if isinstance(value, str):
        name = value.strip().lower()
        if name == "linear":
            return None
        classes = {k.lower(): cls for k, cls in RETENTION_LAWS.items()}
        if name in classes:
            if medium.r_min is None:
                raise ValueError(f"{value!r} would fit the law to the medium's linear law, "
                                 "but the medium has no pore radii: give the law's fields, "
                                 f'{{kind = "{classes[name].__name__}", …}}')
            from ..analysis.fitting import with_fitted_law
            return with_fitted_law(dataclasses.replace(medium, retention=None),
                                   classes[name]).retention
    raise ValueError(f"{value!r} is not a retention law: give linear, "
                     f"{' or '.join(RETENTION_LAWS)} (fitted to the linear law), or a table "
                     '{kind = "BrooksCorey", bubbling_radius = …, lambda_ = …}')


def _medium(medium: Medium | None, head: str, rest: list[str], value) -> Medium | None:
    """The medium of the path ``head[.<field>…]`` (``paper``, ``coating``, ``medium``)
    with the path set: a whole medium, its retention law (:func:`_retention`'s grammar)
    or a field."""
    if not rest:
        return _as(head, value)
    if medium is None:
        raise ParameterPathError(
            f"parameter {'.'.join([head, *rest])!r}: the base scene's sheet has no {head}"
            + (f" medium to change: give one first (the parameter coating = a preset, "
               f"{', '.join(presets.COATINGS)}, or a Medium, and sheet.coated_sides), or "
               "start from a coated sheet" if head == "coating" else ""))
    if rest == ["retention"]:
        return dataclasses.replace(medium, retention=_retention(medium, value))
    return _replace(medium, head, rest, value)


def _initial(scene, rest: list[str], value) -> InitialState:
    """The scene's initial state with the path ``initial[.<field>[.<layer>]]`` set."""
    current = scene.initial
    value = _table(value)
    if not rest:
        if isinstance(value, InitialState):
            return value
        if isinstance(value, dict):
            return InitialState(**value)
        if isinstance(value, str) and value.strip().lower() == "dry":
            return InitialState()
        raise ValueError(f"{value!r} is not an initial state: give an InitialState, a table "
                         "{pore_saturation = …, fiber_saturation = …} or dry")
    fields = [f.name for f in dataclasses.fields(InitialState)]
    name = rest[0]
    if name not in fields or len(rest) > 2:
        raise ParameterPathError(f"unknown parameter 'initial.{'.'.join(rest)}'; initial has "
                                 f"{', '.join(fields)} (and <field>.<layer>: "
                                 f"{', '.join(LAYER_ROLES)})")
    if len(rest) == 1:
        new = value if isinstance(value, dict) else _from_text(0.0, value)
        return dataclasses.replace(current, **{name: new})
    role = rest[1]
    if role not in LAYER_ROLES:
        raise ParameterPathError(f"unknown parameter 'initial.{name}.{role}': the layers "
                                 f"are {', '.join(LAYER_ROLES)}")
    old = getattr(current, name)
    if isinstance(old, dict):
        per_layer = dict(old)
    else:   # the uniform value, on the layers it applies to
        per_layer = {r: old for r, m in scene.sheet.layers
                     if name == "pore_saturation" or m.has_fibers}
    per_layer[role] = _from_text(0.0, value)
    return dataclasses.replace(current, **{name: per_layer})


def _split(path: str) -> tuple[str, list[str]]:
    """``(head, rest)`` of a path; ``scene.<field>`` is the bare scene field."""
    head, *rest = path.split(".")
    if head == "scene" and len(rest) == 1:
        head, rest = rest[0], []
    return head, rest


def _apply_scene(scene, path: str, value):
    head, rest = _split(path)
    if hasattr(scene, "medium") and rest == ["thickness"] and head in ("paper", "medium"):
        raise ParameterPathError(f"parameter {path!r} does not enter a wicking strip: the "
                                 "1-D flow runs along the strip, over its length (the "
                                 "parameter length [m]), and the uptake is per unit "
                                 "cross-section, whatever the thickness")
    if head in ("paper", "medium") and hasattr(scene, "medium"):   # a wicking strip
        medium = _medium(scene.medium, head, rest, value) if rest else _as("paper", value)
        return dataclasses.replace(scene, medium=medium)
    if hasattr(scene, "medium") and (head in ("sheet", "coating") or path == "coated_sides"):
        raise ParameterPathError(f"parameter {path!r} does not apply to a wicking strip "
                                 "(one medium: medium.<field>)")
    if head == "medium":
        raise ParameterPathError(f"parameter {path!r} applies to a wicking strip only; "
                                 "a sheet has paper.<field> and coating.<field>")
    if (head == "sheet" and rest) or path == "coated_sides":
        if ((rest or ["coated_sides"]) == ["coated_sides"] and scene.sheet.coating is None
                and value not in ("none", None)):
            raise ValueError(
                f"coated_sides = {value!r} needs a coating layer, and this sheet has "
                f"none: give the coating medium too (the parameter coating = a preset, "
                f"{', '.join(presets.COATINGS)}, or a Medium), or start from a coated sheet")
        sheet = _replace(scene.sheet, "sheet", rest or ["coated_sides"], value)
        return dataclasses.replace(scene, sheet=sheet)
    if head == "coating" and len(rest) == 1 and rest[0] in _FIBER_FIELDS:
        raise ParameterPathError(f"parameter {path!r} does not enter: a coating layer has "
                                 "pores only, no fibers, so it neither takes liquid into "
                                 "fibers nor swells or softens (its modulus is "
                                 "coating.elastic_modulus)")
    if head in ("paper", "coating"):
        sheet = scene.sheet
        medium = _medium(getattr(sheet, head), head, rest, value)
        return dataclasses.replace(scene, sheet=dataclasses.replace(sheet, **{head: medium}))
    if head == "liquid":
        if rest == ["density"] and scene.domain == "sheet":
            raise ParameterPathError(f"parameter {path!r} does not enter a scene through a "
                                     "sheet's thickness (no gravity across it): the density "
                                     "acts only along an inclined wicking strip")
        liquid = _replace(scene.liquid, "liquid", rest, value) if rest else _as("liquid", value)
        return dataclasses.replace(scene, liquid=liquid)
    if head == "initial":
        return dataclasses.replace(scene, initial=_initial(scene, rest, value))
    if head == "stop_at" and not rest and isinstance(value, str):
        value = parse_stop_at(value)
    if not rest and head in SCENE_FIELDS:
        fields = _init_fields(scene)
        if head not in fields:
            raise ParameterPathError(
                f"parameter {path!r} does not apply to {with_article(type(scene).__name__)} "
                f"scene (it has {', '.join(sorted(fields))})")
        return _replace(scene, type(scene).__name__, [head], value)
    if head in _RUN_SETTINGS and rest:
        raise ParameterPathError(f"parameter {path!r} is a run setting, not a parameter "
                                 "of the scene")
    raise ParameterPathError(f"unknown parameter {path!r}; use {', '.join(PATH_FAMILIES)}")


def _named(path: str, err: ValueError) -> ValueError:
    """``err`` with ``path`` named in its message (the same class of error)."""
    msg = str(err)
    msg = msg if path in msg else f"parameter {path!r}: {msg}"
    return ParameterPathError(msg) if isinstance(err, ParameterPathError) else ValueError(msg)


def apply_path(scene, path: str, value):
    """``scene`` with the parameter ``path`` set to ``value`` (run-setting paths are
    refused: they are not the scene's); ``ValueError`` names the path."""
    try:
        return _apply_scene(scene, path, value)
    except ValueError as err:
        raise _named(path, err) from None


_MEDIA = ("paper", "coating", "medium")


def _target(path: str) -> str:
    """The path in one spelling: ``scene.dose`` → ``dose``, ``coated_sides`` →
    ``sheet.coated_sides``, a wicking strip's ``medium.<field>`` → ``paper.<field>``."""
    head, rest = _split(path)
    if path == "coated_sides":
        return "sheet.coated_sides"
    return ".".join(["paper" if head == "medium" else head, *rest])


def _rank(path: str, value) -> float:
    """When ``path`` is applied among the changes of one case (lower first).

    A whole object (``paper``, ``coating``, ``liquid``, ``initial``, a scene field)
    comes before its fields, a field before the fields of a field
    (``paper.retention.lambda_``); a medium's retention law comes after the medium's
    other fields, so that a law fitted to the linear law is fitted to the medium it
    ends up on. ``sheet.coated_sides`` comes after the coating medium, or before it
    when it is ``none`` (the sheet is uncoated before its coating is removed).
    """
    parts = _target(path).split(".")
    if parts == ["sheet", "coated_sides"]:
        return -1.0 if str(value).strip().lower() == "none" else 0.5
    if parts[0] in _MEDIA and parts[1:] == ["retention"]:
        return 1.5
    return float(len(parts) - 1)


def _family(path: str) -> str:
    """The object a path changes (changes of one family may depend on each other's
    order; those of different families never do)."""
    target = _target(path)
    return "coating" if target == "sheet.coated_sides" else target.split(".")[0]


def application_order(changes: dict) -> dict:
    """``changes`` (``{path: value}``) in the order :func:`apply` applies them.

    A whole object before its fields, whatever order they are given in: ``{"coating.
    thickness": 5e-6, "coating": "Coating"}`` is the Coating preset with a 5 µm
    thickness, as is ``{"coating": "Coating", "coating.thickness": 5e-6}`` (:func:`_rank`
    has the rule); changes of equal rank keep their order (they set different fields).
    Two paths that name the same parameter (``dose`` and ``scene.dose``,
    ``coated_sides`` and ``sheet.coated_sides``, a strip's ``medium.porosity`` and
    ``paper.porosity``) are refused: which one should win is not said.
    """
    seen = {}
    for path in changes:
        target = _target(path)
        if target in seen:
            raise ParameterPathError(f"parameters {seen[target]!r} and {path!r} name the "
                                     "same parameter: give one of them")
        seen[target] = path
    ranked = sorted(enumerate(changes.items()), key=lambda c: (_rank(*c[1]), c[0]))
    return {path: value for _, (path, value) in ranked}


def reordered(changes: dict) -> bool:
    """Whether :func:`application_order` applies two changes of one object in another
    order than given: whether applying them in the given order (as :func:`apply` did
    before it ordered them) may have given another scene."""
    applied = list(application_order(changes))
    return any([p for p in changes if _family(p) == family]
               != [p for p in applied if _family(p) == family]
               for family in {_family(p) for p in changes})


def apply(scene, changes: dict, *, mesh: Mesh | None = None, solver=None,
          options: TransportOptions | None = None):
    """Apply ``{path: value}`` to a scene (and run settings).

    The changes are applied in :func:`application_order`: a whole medium, liquid or
    initial state before its fields, so that the result does not depend on the order
    the changes are given in.

    Returns ``(scene, mesh, solver, options)``; ``ValueError`` names a bad path or value.
    """
    settings = {"mesh": mesh or Mesh(), "solver": solver or IDA(),
                "options": options or TransportOptions()}
    for path, value in application_order(changes).items():
        head, rest = _split(path)
        try:
            if head in _RUN_SETTINGS and rest:
                settings[head] = _replace(settings[head], head, rest, value)
            else:
                scene = _apply_scene(scene, path, value)
        except ValueError as err:
            raise _named(path, err) from None
    return scene, settings["mesh"], settings["solver"], settings["options"]


def read_path(scene, path: str):
    """The scene's current value of the parameter ``path`` (a scene path, as for
    :func:`apply_path`); :class:`ParameterPathError` if the scene has no such field."""
    head, rest = _split(path)
    if head in ("paper", "coating"):
        obj, owner = getattr(scene.sheet, head), head
    elif head in ("liquid", "sheet"):
        obj, owner = getattr(scene, head), head
    elif path == "coated_sides":
        obj, owner, rest = scene.sheet, "sheet", ["coated_sides"]
    elif head == "initial":
        if len(rest) == 2 and rest[1] in LAYER_ROLES and rest[0] in (
                "pore_saturation", "fiber_saturation"):
            return getattr(scene.initial, f"{rest[0]}_of")(rest[1])
        obj, owner = scene.initial, "initial"
    elif not rest and head in SCENE_FIELDS:
        obj, owner, rest = scene, type(scene).__name__, [head]
    else:
        raise ParameterPathError(f"unknown parameter {path!r}; use {', '.join(PATH_FAMILIES)}")
    for name in rest:
        if not dataclasses.is_dataclass(obj) or name not in _init_fields(obj):
            raise ParameterPathError(f"unknown parameter {path!r}: {owner} has no {name!r}")
        obj, owner = getattr(obj, name), f"{owner}.{name}"
    return obj


_RUN_UNITS = {"mesh.n_nodes": "-", "mesh.grading": "-", "solver.rtol": "-",
              "solver.atol": "-", "solver.dt": "s", "solver.dt_max": "s",
              "solver.max_wall_time": "s", "options.saturated_storage": "-",
              "options.kink_smoothing": "-", "options.fiber_floor": "-", "dose": "m³/m²"}


def parameter_unit(path: str) -> str:
    """The unit of a numeric parameter path (``"coating.contact_angle_deg"`` → ``"°"``,
    ``"-"`` for a dimensionless one), ``""`` if the path has none (e.g. ``face``)."""
    head, _, name = path.rpartition(".")
    if head in ("paper", "coating"):
        return MEDIUM_UNITS.get(name, "")
    if head == "liquid":
        return LIQUID_UNITS.get(name, "")
    if path.startswith("initial.") and path.split(".")[1] in ("pore_saturation",
                                                              "fiber_saturation"):
        return "-"
    return _RUN_UNITS.get(path, "")
