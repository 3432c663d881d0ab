"""Scenes: what is simulated — a sheet, a liquid, and liquid on its faces over time.

A scene only says *what*; where (the grid) and when (the integrator) are
decided elsewhere. Every scene is a list of face conditions:

* :class:`Bath` — a face in liquid (p_c = 0) from ``start`` on, for good;
* :class:`Dose` — a finite volume of liquid put on a face at ``start``: the
  face is held at p_c = 0 while the liquid it has taken up since is below the
  dose, then it is a no-flow face. Doses on a face that is still absorbing add
  up. The switch time is found by the integrator's root finding and reported
  in ``Solution.events`` under the dose's name.

:class:`Immersion` and :class:`CurlTest` are the thesis' two scenes (§4.1,
§4.2); :class:`Scene` composes any other (e.g. duplex printing). :class:`Wicking` is a
strip dipped at one end (lateral flow, capillary rise): the same pore–fiber model
along the strip, with gravity. Every scene starts from its ``initial`` state
(:class:`~mol_paper.problem.initial.InitialState`; default bone dry, the thesis).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..text import brief
from .initial import InitialState
from .parameters import Liquid, Medium, Sheet

__all__ = ["Face", "Bath", "Dose", "Scene", "Immersion", "CurlTest", "Wicking",
           "DoseOverflowWarning", "CURL_TEST_DOSE", "FRONT_LEVEL", "GRAVITY", "SCENE_TYPES",
           "CONDITION_TYPES", "scene_type", "scene_fields"]

Face = Literal["bottom", "top"]
FACES = ("bottom", "top")
CURL_TEST_DOSE = 8.7e-6  #: the thesis' curl-test dose, 8.7 ml/m² [m³/m²]
#: a wicking front's level by default: half-way from the initial effective saturation to
#: full (:meth:`Wicking.front_saturation`) [-]
FRONT_LEVEL = 0.5
GRAVITY = 9.80665        #: standard gravity g [m/s²]


class DoseOverflowWarning(UserWarning):
    """The doses of a scene add up to more liquid than its sheet can take up from its
    initial state (:attr:`~_SceneBase.uptake_capacity`): the rest stays on the face,
    which is held wet to ``t_end``, and the last absorption is not reported."""


def _check_face(owner: str, face) -> None:
    if face not in FACES:
        raise ValueError(f"{owner}.face = {face!r} must be 'bottom' or 'top'")


def _check_start(owner: str, start) -> None:
    if not (isinstance(start, (int, float)) and math.isfinite(start) and start >= 0):
        raise ValueError(f"{owner}.start = {start!r} must be a finite time ≥ 0 [s]")


def _check_bool(owner: str, name: str, value) -> bool:
    """``value`` if it is a bool (numpy's too, returned as bool); ``ValueError`` naming
    the field otherwise (text such as ``"no"`` is converted by the command line and
    :func:`mol_paper.studies.paths.apply`, not here)."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{owner}.{name} = {value!r} must be True or False "
                         f"(a bool, got {type(value).__name__})")
    return bool(value)


def _other(face: str) -> str:
    return "top" if face == "bottom" else "bottom"


@dataclass(frozen=True)
class Bath:
    """A face in liquid (held at p_c = 0) from ``start`` [s] on, for good."""

    face: Face
    start: float = 0.0

    def __post_init__(self) -> None:
        _check_face("Bath", self.face)
        _check_start("Bath", self.start)


@dataclass(frozen=True)
class Dose:
    """A volume of liquid per sheet area put on a face at ``start``.

    Parameters
    ----------
    face : {"bottom", "top"}
        Where the liquid is put.
    volume : float
        Liquid per sheet area [m³/m²] (8.7e-6 = 8.7 ml/m²).
    start : float
        When it is put there [s].
    name : str
        Key of its absorption time in ``Solution.events``; default
        ``"dose_absorbed_<face>"`` (with ``_2``, ``_3``… for later doses on the
        same face).

    Notes
    -----
    A dose larger than the sheet can take up (the scene's ``uptake_capacity``, less
    the other doses) stays on the surface: the face remains wet, the sheet saturates
    and no absorption event is reported; :func:`~mol_paper.simulate` warns
    (:class:`DoseOverflowWarning`) with the dose and the capacity.
    """

    face: Face
    volume: float
    start: float = 0.0
    name: str = ""

    def __post_init__(self) -> None:
        _check_face("Dose", self.face)
        _check_start("Dose", self.start)
        if not (isinstance(self.volume, (int, float)) and math.isfinite(self.volume)
                and self.volume > 0):
            raise ValueError(f"Dose.volume = {self.volume!r} must be a positive finite "
                             "volume per area [m³/m²]")


class _SceneBase:
    """What every scene offers the simulation driver (needs ``sheet``, ``liquid``,
    ``exploit_symmetry`` and ``conditions``; ``initial``, the state at t = 0, is dry
    unless the scene has a field of that name)."""

    initial = InitialState()

    #: gravity along the coordinate, ρ g sin β [Pa/m]: 0 through a sheet
    body_force = 0.0
    #: (position [m], front level [-]) whose reaching ends the run; None: t_end only
    stop_at = None
    #: what the solved domain is and its coordinate, for messages: a sheet's z
    domain, coordinate = "sheet", "z"

    @property
    def front_level(self) -> float:
        """The level the front is read at: ``stop_at``'s, else :data:`FRONT_LEVEL` [-]
        (what ``wetted_length_final``, the command line's summary and the wetted-length
        plot use)."""
        return FRONT_LEVEL if self.stop_at is None else float(self.stop_at[1])

    def front_saturation(self, level: float = FRONT_LEVEL, role: str = "paper") -> float:
        """The pore saturation that marks a front at ``level`` in the layer ``role`` [-].

        ``level`` is on the effective saturation ``S_e = (S_p − S_r)/(1 − S_r)`` above
        the initial state, as a fraction of what it can still rise:
        ``S_e* = S_e0 + level (1 − S_e0)`` with ``S_e0 = max(0, (S_p0 − S_r)/(1 − S_r))``
        (``Medium.residual_saturation`` S_r, ``initial.pore_saturation`` S_p0). In
        pore saturation that is ``S_b + level (1 − S_b)``, ``S_b = max(S_p0, S_r)``: for
        a dry start without residual saturation ``level`` itself; from S_p0 ≥ S_r the
        fraction of the pore space that was empty at t = 0 that is filled (the front
        at level 0.5 is where θ = (θ_s + θ_i)/2, a soil physicist's reading).
        """
        if not (isinstance(level, (int, float, np.floating)) and not isinstance(level, bool)
                and 0.0 < level < 1.0):
            raise ValueError(f"front level = {level!r} must be in (0, 1): the fraction of "
                             "the rise of the effective saturation from the initial state "
                             "to full")
        media = dict(self.sheet.layers)
        if role not in media:
            raise ValueError(f"role = {role!r}: this {self.domain} has no such layer "
                             f"(it has {', '.join(media)})")
        base = max(self.initial.pore_saturation_of(role), media[role].residual_saturation)
        return float(base + level * (1.0 - base))

    @property
    def uptake_capacity(self) -> float:
        """Liquid per area the domain can still take up from its initial state, its
        pores and fibers full [m³/m²]: ``Σ_layers H (φ_p (1 − S_p0) + φ_f (1 − φ_p)
        (1 − S_f0))`` (eq. 2.1–2.3; the whole sheet, also when half of it is solved).

        Doses adding up to more are accepted, and the rest stays on the face
        (:func:`~mol_paper.simulate` warns, :class:`DoseOverflowWarning`)."""
        return float(sum(
            m.thickness * (m.porosity * (1.0 - self.initial.pore_saturation_of(role))
                           + m.fiber_volume_fraction
                           * (1.0 - self.initial.fiber_saturation_of(role, m.has_fibers)))
            for role, m in self.sheet.layers))

    def dose_overflow(self) -> str:
        """Why the doses cannot all be absorbed (they add up to more than
        :attr:`uptake_capacity`), as a sentence; ``""`` if they can."""
        doses = self.dose_names()
        total = sum(d.volume for d, _ in doses)
        capacity = self.uptake_capacity
        if not doses or total <= capacity * (1.0 + 1e-12):   # (rounding: a dose = capacity)
            return ""
        wet = f"held wet (p_c = 0) to t_end while the {self.domain} saturates"
        if len(doses) == 1:
            (d, n), = doses
            what = f"dose {n!r} = {d.volume:.3g} m³/m² is"
            rest = (f"stays on the {d.face} face, which is {wet}, and its absorption is "
                    "not reported (no event; its time is nan)")
        else:
            what = (f"doses {', '.join(repr(n) for _, n in doses)} add up to "
                    f"{total:.3g} m³/m², which is")
            rest = (f"stays on the faces: a face whose dose cannot enter is {wet}, and "
                    "that dose's absorption is not reported (no event; its time is nan)")
        return (f"{what} more than the {self.domain} can take up from its initial state, "
                f"{capacity:.3g} m³/m² (its pores and fibers full): the rest, "
                f"{total - capacity:.3g} m³/m², {rest}; give at most {capacity:.3g} m³/m² "
                "in all for every dose to be absorbed (up to ~0.1 % more still enters, "
                "into the pseudo-compressible storage of the saturated pores, and is then "
                "reported absorbed)")

    def _validate(self) -> None:
        name = type(self).__name__
        if not isinstance(self.sheet, Sheet):
            raise ValueError(f"{name}.sheet = {brief(self.sheet)} must be a Sheet")
        if not isinstance(self.liquid, Liquid):
            raise ValueError(f"{name}.liquid = {brief(self.liquid)} must be a Liquid")
        conditions = self.conditions
        if not conditions:
            raise ValueError(f"{name} has no face conditions: nothing would enter the "
                             f"{self.domain}")
        for c in conditions:
            if not isinstance(c, (Bath, Dose)):
                raise ValueError(f"{name}.conditions: {brief(c)} is not a Bath or a Dose")
        if not isinstance(self.initial, InitialState):
            raise ValueError(f"{name}.initial = {brief(self.initial)} must be an InitialState")
        self.initial.check_layers(self.sheet.layers, name, self.domain)
        for d in conditions:
            bathed = [b for b in conditions if isinstance(b, Bath) and isinstance(d, Dose)
                      and b.face == d.face and b.start <= d.start]
            if bathed:
                raise ValueError(
                    f"{name}.conditions: {d!r} is put on the {d.face} face, which is in "
                    f"liquid from t = {bathed[0].start:g} s on (held at p_c = 0): the bath "
                    "would take the dose's place and it would never be absorbed; leave "
                    "one of them out, or start the bath after the dose")
        names = [n for _, n in self.dose_names()]
        if len(set(names)) != len(names):
            raise ValueError(f"{name}.conditions: dose names {names} are not unique")

    @property
    def wetted_faces(self) -> tuple[Face, ...]:
        """Faces that liquid may enter through at some time."""
        return tuple(f for f in FACES if any(c.face == f for c in self.conditions))

    @property
    def is_symmetric(self) -> bool:
        """True if the half domain is solved: sheet and face conditions are mirror-
        symmetric about the mid-plane and ``exploit_symmetry`` is set."""
        return bool(self.exploit_symmetry) and self.is_mirror_symmetric

    @property
    def is_mirror_symmetric(self) -> bool:
        """True if sheet and face conditions are mirror images of themselves about the
        mid-plane (whether or not the half is solved): the sheet cannot curl, κ = 0."""
        if not self.sheet.is_symmetric:
            return False
        conds = [(type(c), c.face, c.start, getattr(c, "volume", None))
                 for c in self.conditions]
        mirror = [(t, _other(f), s, v) for t, f, s, v in conds]
        return sorted(conds, key=repr) == sorted(mirror, key=repr)

    def named_conditions(self) -> list[tuple[Bath | Dose, str]]:
        """Each condition with the event name its end is reported under: a dose's
        absorption (``name`` or ``"dose_absorbed_<face>[_k]"``); "" for a bath."""
        out, count = [], {}
        for c in self.conditions:
            name = ""
            if isinstance(c, Dose):
                count[c.face] = count.get(c.face, 0) + 1
                name = c.name or (f"dose_absorbed_{c.face}"
                                  + (f"_{count[c.face]}" if count[c.face] > 1 else ""))
            out.append((c, name))
        return out

    def dose_names(self) -> list[tuple[Dose, str]]:
        """Each dose with the event name its absorption is reported under."""
        return [(c, n) for c, n in self.named_conditions() if isinstance(c, Dose)]


@dataclass(frozen=True)
class Scene(_SceneBase):
    """Any scene: a sheet and a liquid with face conditions over time.

    Parameters
    ----------
    sheet : Sheet
    liquid : Liquid
    conditions : tuple of Bath or Dose
        E.g. duplex printing: ``(Dose("top", 8.7e-6), Dose("bottom", 8.7e-6, start=1.0))``.
        A dose on a face that is in a bath by then is refused (the bath holds the face
        at p_c = 0; the dose would never be absorbed).
    exploit_symmetry : bool
        Solve half of a mirror-symmetric scene (False: always the whole thickness).
    initial : InitialState
        The state at t = 0 (default: dry).
    """

    sheet: Sheet
    liquid: Liquid
    conditions: tuple = ()
    exploit_symmetry: bool = True
    initial: InitialState = InitialState()

    def __post_init__(self) -> None:
        object.__setattr__(self, "conditions", tuple(self.conditions))
        object.__setattr__(self, "exploit_symmetry",
                           _check_bool("Scene", "exploit_symmetry", self.exploit_symmetry))
        self._validate()


@dataclass(frozen=True)
class Immersion(_SceneBase):
    """Immersion test (thesis §4.1): both faces in liquid (p_c = 0) for all time.

    A symmetric sheet is solved on its bottom half with a no-flow mid-plane and
    mirrored; a sheet coated on one face only is solved over its whole thickness.
    """

    sheet: Sheet
    liquid: Liquid
    exploit_symmetry: bool = True  #: solve half of a symmetric sheet (False: whole thickness)
    initial: InitialState = InitialState()   #: the state at t = 0 (default: dry)

    def __post_init__(self) -> None:
        object.__setattr__(self, "exploit_symmetry",
                           _check_bool("Immersion", "exploit_symmetry", self.exploit_symmetry))
        self._validate()

    @property
    def conditions(self) -> tuple:
        return (Bath("bottom"), Bath("top"))


@dataclass(frozen=True)
class CurlTest(_SceneBase):
    """Curl test (thesis §4.2): a dose of liquid on one face at t = 0, the other dry.

    The face is held at p_c = 0 until the dose is absorbed (event
    ``"dose_absorbed"``), then it is a no-flow face; the whole thickness is solved.

    Parameters
    ----------
    sheet : Sheet
    liquid : Liquid
    dose : float
        Liquid per sheet area [m³/m²]; default the thesis' 8.7 ml/m².
    face : {"top", "bottom"}
        The printed face.
    initial : InitialState
        The state at t = 0 (default: dry).
    """

    sheet: Sheet
    liquid: Liquid
    dose: float = CURL_TEST_DOSE
    face: Face = "top"
    initial: InitialState = InitialState()
    exploit_symmetry = False   # one printed face: never symmetric (not a field)

    def __post_init__(self) -> None:
        _check_face("CurlTest", self.face)
        Dose(self.face, self.dose)   # validates the dose
        self._validate()

    @property
    def conditions(self) -> tuple:
        return (Dose(self.face, self.dose, 0.0, "dose_absorbed"),)


def _check_number(owner: str, name: str, value) -> float:
    if not (isinstance(value, (int, float, np.integer, np.floating))
            and not isinstance(value, (bool, np.bool_)) and math.isfinite(value)):
        raise ValueError(f"{owner}.{name} = {value!r} must be a finite number")
    return float(value)


@dataclass(frozen=True)
class Wicking(_SceneBase):
    """A strip of a medium dipped at one end: lateral flow (β = 0) or capillary rise.

    The coordinate x runs along the strip from the reservoir (x = 0, held at
    p_c = 0 for all time) to the dry end (x = ``length``, no flow); the strip is
    thin and narrow enough that the flow is 1-D along it, and its fibers take up
    liquid as through a sheet. Darcy's flux along x with gravity is
    ``q = (K/η)(∂p_c/∂x − ρ g sin β)``. Uptake is per unit cross-section of the
    strip [m³/m²]; ``medium.thickness`` is the strip's thickness and does not enter.

    Parameters
    ----------
    medium : Medium
        The strip's material (its pores and fibers).
    liquid : Liquid
        The liquid; its ``density`` enters with gravity.
    length : float
        Strip length L [m], in (0, 1].
    inclination_deg : float
        Angle β of the strip above the horizontal [°], in [0, 90] (90: vertical rise
        out of the reservoir; a strip hanging below the reservoir would siphon).
    stop_at : float, (float, float) or None
        End the run when the front reaches a position [m] in (0, length]: the pore
        saturation there, interpolated between nodes, reaches the front's
        :meth:`front_saturation` at a level (default :data:`FRONT_LEVEL`, half-way from
        the initial effective saturation to full; give ``(position, level)`` with level
        in (0, 1) to choose). The time is ``Solution.events["front_reached"]`` (root
        finding of the integrator), and the last output is the state then. None: run
        to ``t_end``.
    initial : InitialState
        The state at t = 0 (default: dry); its per-layer key for the strip is
        ``"paper"`` (the strip is solved as a one-layer sheet).
    """

    medium: Medium
    liquid: Liquid
    length: float
    inclination_deg: float = 0.0
    stop_at: tuple | float | None = None
    initial: InitialState = InitialState()
    exploit_symmetry = False   # one wetted end: never symmetric (not a field)
    domain, coordinate = "strip", "x"

    def __post_init__(self) -> None:
        o = "Wicking"
        if not isinstance(self.medium, Medium):
            raise ValueError(f"{o}.medium = {brief(self.medium)} must be a Medium")
        length = _check_number(o, "length", self.length)
        if not 0.0 < length <= 1.0:
            raise ValueError(f"{o}.length = {self.length!r} is outside the allowed range "
                             "(0, 1] [m]")
        beta = _check_number(o, "inclination_deg", self.inclination_deg)
        if not 0.0 <= beta <= 90.0:
            raise ValueError(f"{o}.inclination_deg = {self.inclination_deg!r} is outside "
                             "the allowed range [0, 90] [°]")
        object.__setattr__(self, "length", length)
        object.__setattr__(self, "inclination_deg", beta)
        object.__setattr__(self, "stop_at", self._stop(self.stop_at, length))
        self._validate()

    @staticmethod
    def _stop(stop, length):
        if stop is None:
            return None
        pair = (isinstance(stop, (tuple, list)) or
                (isinstance(stop, np.ndarray) and stop.shape == (2,)))
        if pair and len(stop) != 2:
            raise ValueError(f"Wicking.stop_at = {stop!r} must be a position or a "
                             "(position, front level) pair")
        position, level = (stop[0], stop[1]) if pair else (stop, FRONT_LEVEL)
        position = _check_number("Wicking", "stop_at position", position)
        level = _check_number("Wicking", "stop_at level", level)
        if not 0.0 < position <= length:
            raise ValueError(f"Wicking.stop_at position = {position!r} is outside the "
                             f"strip (0, {length!r}] [m]")
        if not 0.0 < level < 1.0:
            raise ValueError(f"Wicking.stop_at level = {level!r} is outside the allowed "
                             "range (0, 1) [-]")
        return (position, level)

    @property
    def sheet(self) -> Sheet:
        """The solved domain as a one-layer sheet whose thickness is the strip length."""
        return Sheet(dataclasses.replace(self.medium, thickness=self.length))

    @property
    def conditions(self) -> tuple:
        return (Bath("bottom"),)

    @property
    def is_mirror_symmetric(self) -> bool:
        return False

    @property
    def body_force(self) -> float:
        """ρ g sin β [Pa/m]: the hydrostatic pressure gradient along the strip."""
        return (self.liquid.density * GRAVITY
                * math.sin(math.radians(self.inclination_deg)))


# ---------------------------------------------------------------- registries

#: Every scene type by name, the ``type`` of a saved scene: the one list that files,
#: studies and the command line consult.
SCENE_TYPES = {"Immersion": Immersion, "CurlTest": CurlTest, "Scene": Scene,
               "Wicking": Wicking}
#: Every face condition by name, the ``kind`` of a saved condition.
CONDITION_TYPES = {"Bath": Bath, "Dose": Dose}


def _one_of(names) -> str:
    names = list(names)
    return ", ".join(names[:-1]) + " or " + names[-1]


def scene_type(scene, what: str = "scene") -> str:
    """The registered name of ``scene``'s type (:data:`SCENE_TYPES`); ``ValueError``
    naming ``what`` for anything else."""
    for name, cls in SCENE_TYPES.items():
        if isinstance(scene, cls):
            return name
    raise ValueError(f"{what} = {brief(scene)} is not an {_one_of(SCENE_TYPES)}")


def scene_fields(kind: str) -> tuple[str, ...]:
    """The fields of the scene type ``kind`` besides ``sheet``, ``medium`` (a wicking
    strip's material) and ``liquid``: what tells two scenes of one material and liquid
    apart (saved with the scene)."""
    return tuple(f.name for f in dataclasses.fields(SCENE_TYPES[kind])
                 if f.name not in ("sheet", "medium", "liquid"))
