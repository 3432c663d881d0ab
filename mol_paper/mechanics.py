"""Hygro-elastic mechanics of the sheet (thesis §2.4, eq. 2.22–2.37): mean strain and curl.

Per position the fibers' moisture swells the paper and softens it:

* hygro-expansive strain ``ε_h = β φ_f (S_f − S_f*)`` (eq. 2.23) in paper, relative to
  the fibers of the stress-free reference state (S_f* = 0, dry, unless a scene starts
  from a conditioned sheet: its initial S_f0, ``reference_fiber_saturation``); the coating
  neither absorbs nor swells (``ε_h = 0``);
* elastic modulus ``E = E0 (1 − χ_f/χ_E)`` (eq. 2.25) with the fiber moisture
  content ``χ_f = φ_f (1 − φ_p) S_f`` (eq. 2.1/2.3) in paper; ``E = E0`` of the
  coating in a coating. Reading χ as ``φ_f S_f`` would make E negative in wet
  MondiCF (φ_f = 0.164 > χ_E = 0.16); with χ_f, wet MondiCF has E ≈ 0.44 E0.
  User parameters can still reach ``χ_f ≥ χ_E``: E is then held at a floor
  ``floor_fraction · E0`` (default :data:`DEFAULT_FLOOR_FRACTION` = 1e-3) and a
  :class:`ModulusFloorWarning` is emitted.

No plastic strain. With the total strain ``ε(z) = ε0 − κ z`` (eq. 2.28; z from the
sheet's mid-plane, upwards) the force and moment balances (eq. 2.30–2.31)

    ∫ E (ε0 − κ z − ε_h) dz = 0,      ∫ E (ε0 − κ z − ε_h) z dz = 0

are the 2×2 system (eq. 2.32)

    A ε0 − B κ = F,     B ε0 − D κ = M,

with ``A, B, D = ∫E dz, ∫E z dz, ∫E z² dz`` (eq. 2.33–2.35) and
``F, M = ∫E ε_h dz, ∫E ε_h z dz``. The thesis' eq. 2.36 carries a sign slip
(its F_α = ∫E(ε_p − ε_h) dz has the wrong sign); its M_α = −∫E ε_h z dz is right
for the second row as printed, ``−B ε0 + D κ``. Here everything is derived from
eq. 2.30–2.31 directly. A swollen top then gives κ < 0 (the thesis' "downward
curl is negative"), a swollen bottom κ > 0.

The integrals are taken over the elements between the given positions, with the
fields piecewise linear in each element: ``integration="exact"`` integrates those
piecewise polynomials exactly (Simpson's rule per element, exact for the cubic
``E ε_h z`` and ``E z²``); ``"trapezoid"`` is the thesis' rule (eq. 3.16) applied to
the nodal products, second order in the element size. The 2×2 system is solved
about the modulus-weighted centroid, where it decouples; that is the same answer
as Cramer's rule on eq. 2.32 without its cancellation when κ z ≪ ε0.
"""

from __future__ import annotations

import warnings
from typing import Literal

import numpy as np

from .problem.parameters import Medium, Sheet
from .problem.validation import check_range
from .text import count

__all__ = [
    "ModulusFloorWarning", "DEFAULT_FLOOR_FRACTION", "Integration",
    "fiber_moisture_content", "fiber_moisture_content_derivative",
    "hygro_expansive_strain", "hygro_expansive_strain_derivative",
    "elastic_modulus", "elastic_modulus_derivative",
    "laminate", "sheet_properties", "sheet_response", "THICKNESS_TOLERANCE",
    "SATURATION_TOLERANCE",
]

Integration = Literal["exact", "trapezoid"]

DEFAULT_FLOOR_FRACTION = 1e-3  #: smallest modulus allowed, as a fraction of E0 [-]
#: :func:`sheet_response` accepts z spanning the sheet's thickness to this fraction of it [-]
THICKNESS_TOLERANCE = 1e-2
#: ... and S_f within this of [0, 1] [-] (the solver itself refuses solutions beyond
#: 10·max(rtol, 1e-4) = 1e-3 at its default tolerances; this leaves room for rtol = 1e-3)
SATURATION_TOLERANCE = 1e-2


class ModulusFloorWarning(UserWarning):
    """The fiber moisture content reached χ_E somewhere, so E(χ_f) of eq. 2.25 would be
    ≤ 0 there; the modulus was held at ``floor_fraction · E0`` instead."""


# --- constitutive laws (eq. 2.1/2.3, 2.23, 2.25) ----------------------------------------

def fiber_moisture_content(fiber_saturation, medium: Medium) -> np.ndarray:
    """Liquid volume in the fibers per sheet volume, ``χ_f = φ_f (1 − φ_p) S_f`` [-] (eq. 2.3).

    Parameters
    ----------
    fiber_saturation : array_like
        S_f [-], any shape.
    medium : Medium
        Supplies φ_f (``fiber_capacity``) and φ_p (``porosity``).
    """
    s = np.asarray(fiber_saturation, dtype=float)
    return medium.fiber_capacity * (1.0 - medium.porosity) * s


def fiber_moisture_content_derivative(fiber_saturation, medium: Medium) -> np.ndarray:
    """dχ_f/dS_f of :func:`fiber_moisture_content` [-], shaped like ``fiber_saturation``."""
    s = np.asarray(fiber_saturation, dtype=float)
    return np.full(s.shape, medium.fiber_capacity * (1.0 - medium.porosity))


def hygro_expansive_strain(fiber_saturation, medium: Medium,
                           reference: float = 0.0) -> np.ndarray:
    """Hygro-expansive strain ``ε_h = β φ_f (S_f − S_f*)`` [-] (eq. 2.23, Δχ = χ − χ*).

    Parameters
    ----------
    fiber_saturation : array_like
        S_f [-], any shape.
    medium : Medium
        Supplies β (``hygro_coefficient``) and φ_f (``fiber_capacity``).
    reference : float
        S_f* [-], the fiber saturation of the stress-free reference state (0: dry,
        the thesis; a conditioned sheet's initial S_f0).
    """
    s = np.asarray(fiber_saturation, dtype=float)
    if reference:
        s = s - reference
    return medium.hygro_coefficient * medium.fiber_capacity * s


def hygro_expansive_strain_derivative(fiber_saturation, medium: Medium) -> np.ndarray:
    """dε_h/dS_f of :func:`hygro_expansive_strain`, ``β φ_f`` [-], shaped like the input."""
    s = np.asarray(fiber_saturation, dtype=float)
    return np.full(s.shape, medium.hygro_coefficient * medium.fiber_capacity)


def _check_floor(floor_fraction: float) -> float:
    ok = (isinstance(floor_fraction, (int, float, np.floating))
          and not isinstance(floor_fraction, bool) and 0.0 < floor_fraction <= 1.0)
    if not ok:
        raise ValueError(f"floor_fraction = {floor_fraction!r} is outside the allowed range (0, 1]")
    return float(floor_fraction)


def _relative_modulus(fiber_saturation, medium: Medium) -> np.ndarray:
    # 1 − χ_f/χ_E (eq. 2.25); χ_E = inf gives 1
    return 1.0 - fiber_moisture_content(fiber_saturation, medium) / medium.chi_E


def _floored_modulus(fiber_saturation, medium: Medium, floor_fraction: float):
    """E [Pa], the mask of floored positions and 1 − χ_f/χ_E, without warning."""
    floor = _check_floor(floor_fraction)
    rel = _relative_modulus(fiber_saturation, medium)
    return medium.elastic_modulus * np.maximum(rel, floor), rel < floor, rel


def _warn_if_floored(medium: Medium, floor: float, rel: np.ndarray, floored: np.ndarray):
    """A :class:`ModulusFloorWarning`, pointed at the public function's caller, if any
    position was floored."""
    if np.any(floored):
        # a (n_t, n_z) history counts positions, not position × time points
        where = count(int(np.count_nonzero(np.any(floored, axis=0) if floored.ndim == 2
                                           else floored)), "position")
        if floored.ndim == 2:
            where += (f" (at {int(np.count_nonzero(np.any(floored, axis=1)))} of "
                      f"{count(floored.shape[0], 'output time')})")
        warnings.warn(f"{medium.name or 'medium'}: the fiber moisture content χ_f reaches "
                      f"{1.0 - float(np.min(rel)):.4g} χ_E at {where}, "
                      f"where E0 (1 − χ_f/χ_E) would be below {floor:g} E0; "
                      f"the modulus is held at {floor:g} E0 there",
                      ModulusFloorWarning, stacklevel=3)


def elastic_modulus(fiber_saturation, medium: Medium,
                    floor_fraction: float = DEFAULT_FLOOR_FRACTION) -> np.ndarray:
    """Elastic modulus of wet paper, ``E = E0 max(1 − χ_f/χ_E, floor_fraction)`` [Pa] (eq. 2.25).

    ``χ_f = φ_f (1 − φ_p) S_f`` (:func:`fiber_moisture_content`). Where
    ``1 − χ_f/χ_E < floor_fraction`` (χ_f at or near χ_E: the law would give a
    vanishing or negative stiffness) the modulus is held at ``floor_fraction · E0``
    and a :class:`ModulusFloorWarning` is emitted.

    Parameters
    ----------
    fiber_saturation : array_like
        S_f [-], any shape.
    medium : Medium
        Supplies E0 (``elastic_modulus``), χ_E, φ_f and φ_p.
    floor_fraction : float
        Smallest modulus as a fraction of E0, in (0, 1] [-].

    Returns
    -------
    ndarray
        E [Pa], shaped like ``fiber_saturation``; always ≥ ``floor_fraction · E0`` > 0.
    """
    modulus, floored, rel = _floored_modulus(fiber_saturation, medium, floor_fraction)
    _warn_if_floored(medium, floor_fraction, rel, floored)
    return modulus


def elastic_modulus_derivative(fiber_saturation, medium: Medium,
                               floor_fraction: float = DEFAULT_FLOOR_FRACTION) -> np.ndarray:
    """dE/dS_f of :func:`elastic_modulus` [Pa]: ``−E0 φ_f (1 − φ_p)/χ_E``, 0 where floored."""
    floor = _check_floor(floor_fraction)
    rel = _relative_modulus(fiber_saturation, medium)
    slope = -medium.elastic_modulus * medium.fiber_capacity * (1.0 - medium.porosity) / medium.chi_E
    return np.where(rel < floor, 0.0, slope)


# --- the laminate: eq. 2.30–2.35 -----------------------------------------------------------

def _as_float_array(name: str, value) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of numbers, got {value!r}") from None
    return a


def _check_positions(z) -> np.ndarray:
    z = _as_float_array("z", z)
    if z.ndim != 1 or z.size < 2:
        raise ValueError(f"z must be a 1-D array of at least 2 positions, got shape {z.shape}")
    if not np.all(np.isfinite(z)):
        raise ValueError("z must be finite")
    if np.any(np.diff(z) < 0.0):
        raise ValueError("z must be non-decreasing (from the bottom face to the top)")
    if not z[-1] > z[0]:
        raise ValueError(f"z must span a positive thickness, got z[0] = z[-1] = {z[0]!r}")
    return z


def _check_field(name: str, value, n_z: int) -> np.ndarray:
    a = _as_float_array(name, value)
    if a.ndim not in (1, 2) or a.shape[-1] != n_z:
        raise ValueError(f"{name} must have shape (n_z,) or (n_t, n_z) with n_z = {n_z} "
                         f"(the length of z), got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")
    return a


def _check_integration(integration) -> str:
    if integration not in ("exact", "trapezoid"):
        raise ValueError(f"integration = {integration!r} must be 'exact' or 'trapezoid'")
    return integration


def _element_integrals(zeta: np.ndarray, fields: list[list[np.ndarray]], integration: str
                       ) -> np.ndarray:
    """∫ of each product of piecewise-linear fields over the elements, shape (k, n_t).

    ``fields`` is a list of products, each a list of (n_t, n_z) or (n_z,) factors
    linear within every element. ``"trapezoid"``: eq. 3.16 on the nodal products.
    ``"exact"``: Simpson's rule per element on the interpolants, exact for their
    products (at most cubic here). Zero-length elements (a duplicated interface
    position) get weight 0.
    """
    h = np.diff(zeta)
    nodal = np.stack([np.prod(np.broadcast_arrays(*f), axis=0) for f in fields])
    ends = nodal[..., :-1] + nodal[..., 1:]
    if integration == "trapezoid":
        # eq. 3.16: Σ (f_i + f_{i+1})/2 Δz_i
        per_element = 0.5 * ends
    else:
        mids = [[0.5 * (g[..., :-1] + g[..., 1:]) for g in f] for f in fields]
        mid = np.stack([np.prod(np.broadcast_arrays(*f), axis=0) for f in mids])
        per_element = (ends + 4.0 * mid) / 6.0
    return per_element @ h


def laminate(z, modulus, hygro_strain, *,
             integration: Integration = "exact") -> tuple[np.ndarray, np.ndarray]:
    """Mean strain and curvature of a sheet from its modulus and hygro-strain profiles.

    Solves the force and moment balance (eq. 2.30–2.32) with ``ε = ε0 − κ z``:
    ``A ε0 − B κ = F``, ``B ε0 − D κ = M`` (see the module docstring), z measured
    from the mid-plane ``(z[0] + z[-1])/2``, upwards.

    Parameters
    ----------
    z : array_like, shape (n_z,)
        Positions from the bottom face to the top [m], non-decreasing. A position
        may appear twice (a layer interface, with the values on either side of it);
        the zero-length element between the two is skipped.
    modulus : array_like, shape (n_z,) or (n_t, n_z)
        Elastic modulus E > 0 [Pa], linear between the positions within each element.
    hygro_strain : array_like, shape (n_z,) or (n_t, n_z)
        Hygro-expansive strain ε_h [-], linear within each element. Broadcasts
        against ``modulus``.
    integration : {"exact", "trapezoid"}
        ``"exact"``: the piecewise-polynomial integrands exactly (Simpson per element).
        ``"trapezoid"``: the thesis' trapezoid rule on the nodal products (eq. 3.16).

    Returns
    -------
    strain : ndarray, shape (n_t,) (or 0-d for 1-D inputs)
        Mean (mid-plane) strain ε0 [-].
    curvature : ndarray, shape (n_t,) (or 0-d)
        Curvature κ [1/m]; negative when the top swells more than the bottom.

    Raises
    ------
    ValueError
        Naming the argument, for a bad shape, non-finite values, decreasing ``z``,
        a non-positive modulus or an unknown ``integration``.
    """
    integration = _check_integration(integration)
    z = _check_positions(z)
    e = _check_field("modulus", modulus, z.size)
    eh = _check_field("hygro_strain", hygro_strain, z.size)
    if np.any(e <= 0.0):
        raise ValueError("modulus must be positive everywhere")
    one_d = e.ndim == 1 and eh.ndim == 1
    try:
        e, eh = np.broadcast_arrays(np.atleast_2d(e), np.atleast_2d(eh))
    except ValueError:
        raise ValueError(f"modulus (shape {e.shape}) and hygro_strain (shape {eh.shape}) "
                         "must have the same number of time rows (or one of them none)") from None
    zeta = z - 0.5 * (z[0] + z[-1])
    # eq. 2.33, 2.34, 2.36 (sign corrected): A = ∫E, B = ∫E z, F = ∫E ε_h
    a, b, f = _element_integrals(zeta, [[e], [e, zeta], [e, eh]], integration)
    # Eq. 2.32 solved about the modulus-weighted centroid z_c = B/A, with ε_h taken
    # relative to its modulus-weighted mean ε̄ = F/A: then the system decouples,
    #   κ = −∫E (ε_h − ε̄)(z − z_c) / ∫E (z − z_c)²,   ε0 = ε̄ + κ z_c,
    # which is eq. 2.32 exactly (the rules are linear in the integrand) but avoids
    # the cancellation of B F − A M when the curl is small next to the swelling.
    z_c, mean = (b / a)[:, None], (f / a)[:, None]
    zeta_c = zeta - z_c
    d_c, m_c = _element_integrals(zeta, [[e, zeta_c, zeta_c], [e, eh - mean, zeta_c]],
                                  integration)
    curvature = -m_c / d_c
    strain = mean[:, 0] + curvature * z_c[:, 0]
    if one_d:
        return strain[0], curvature[0]
    return strain, curvature


# --- a sheet: which law at which position ---------------------------------------------------

def _check_layer(sheet: Sheet, layer, n_z: int) -> tuple[np.ndarray, np.ndarray]:
    roles = np.asarray(layer)
    if roles.shape != (n_z,):
        raise ValueError(f"layer must have shape (n_z,) = ({n_z},), got shape {roles.shape}")
    paper = roles == "paper"
    coating = roles == "coating"
    if not np.all(paper | coating):
        bad = sorted({str(r) for r in roles[~(paper | coating)]})
        raise ValueError(f"layer entries must be 'paper' or 'coating', got {bad}")
    if np.any(coating) and sheet.coating is None:
        raise ValueError("layer names 'coating' positions but the sheet has no coating")
    return paper, coating


def sheet_properties(sheet: Sheet, layer, fiber_saturation, *,
                     floor_fraction: float = DEFAULT_FLOOR_FRACTION,
                     reference_fiber_saturation: float = 0.0
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Modulus and hygro-expansive strain at every position of a sheet.

    Paper positions follow :func:`elastic_modulus` and :func:`hygro_expansive_strain`
    of ``sheet.paper``; coating positions have ``E = sheet.coating.elastic_modulus`` and
    ``ε_h = 0`` (their ``fiber_saturation`` entries are ignored; nan is expected there).

    Parameters
    ----------
    sheet : Sheet
        Supplies the paper and coating media.
    layer : array_like of str, shape (n_z,)
        ``"paper"`` or ``"coating"`` per position (as :attr:`Solution.layer`).
    fiber_saturation : array_like, shape (n_z,) or (n_t, n_z)
        S_f [-]; must be finite in paper, except that a paper without fibers
        (``not sheet.paper.has_fibers``) may carry nan, read as dry (S_f = 0).
    floor_fraction : float
        Floor of the paper modulus as a fraction of its E0 (see :func:`elastic_modulus`).
    reference_fiber_saturation : float
        S_f* of the paper's stress-free reference state [-] (the hygro-strain is
        relative to it; the modulus is not): 0, the dry sheet, or a conditioned
        sheet's initial S_f0, in [0, 1].

    Returns
    -------
    modulus : ndarray
        E [Pa], shaped like ``fiber_saturation``.
    hygro_strain : ndarray
        ε_h [-], shaped like ``fiber_saturation``.
    """
    if not isinstance(sheet, Sheet):
        raise ValueError(f"sheet = {sheet!r} must be a Sheet")
    _check_floor(floor_fraction)
    check_range("sheet_properties", "reference_fiber_saturation", reference_fiber_saturation,
                0.0, 1.0)
    s = _as_float_array("fiber_saturation", fiber_saturation)
    if s.ndim not in (1, 2):
        raise ValueError(f"fiber_saturation must have shape (n_z,) or (n_t, n_z), "
                         f"got shape {s.shape}")
    paper, coating = _check_layer(sheet, layer, s.shape[-1])
    s_paper = s[..., paper]
    if not sheet.paper.has_fibers:
        s_paper = np.where(np.isnan(s_paper), 0.0, s_paper)
    if not np.all(np.isfinite(s_paper)):
        raise ValueError("fiber_saturation must be finite at every 'paper' position")
    modulus = np.empty(s.shape)
    hygro = np.zeros(s.shape)
    e_paper, floored, rel = _floored_modulus(s_paper, sheet.paper, floor_fraction)
    _warn_if_floored(sheet.paper, floor_fraction, rel, floored)
    modulus[..., paper] = e_paper
    hygro[..., paper] = hygro_expansive_strain(s_paper, sheet.paper,
                                               reference_fiber_saturation)
    if np.any(coating):
        modulus[..., coating] = sheet.coating.elastic_modulus
    return modulus, hygro


def sheet_response(sheet: Sheet, z, layer, fiber_saturation, *,
                   integration: Integration = "exact",
                   floor_fraction: float = DEFAULT_FLOOR_FRACTION,
                   reference_fiber_saturation: float = 0.0
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Mean strain ε0 and curvature κ of a sheet from its fiber-saturation profiles.

    :func:`sheet_properties` followed by :func:`laminate`. Use it on simulated,
    measured or imported profiles.

    Parameters
    ----------
    sheet : Sheet
        Supplies the paper and coating media.
    z : array_like, shape (n_z,)
        Positions from the bottom face (0) to the top [m], non-decreasing; an
        interface position appears twice, once per layer (as :attr:`Solution.z`).
        ``z[-1] − z[0]`` must be the sheet's thickness ``sheet.thickness`` to within
        :data:`THICKNESS_TOLERANCE` (1 %) of it: positions in µm, or a profile over
        part of the sheet, are refused.
    layer : array_like of str, shape (n_z,)
        ``"paper"`` or ``"coating"`` per position.
    fiber_saturation : array_like, shape (n_z,) or (n_t, n_z)
        S_f [-], in [0, 1] to within :data:`SATURATION_TOLERANCE` (1e-2, room for
        the solver's overshoot); nan in coatings (and in a paper without fibers).
    integration : {"exact", "trapezoid"}
        Integration rule of :func:`laminate`.
    floor_fraction : float
        Floor of the paper modulus as a fraction of its E0 (see :func:`elastic_modulus`).
    reference_fiber_saturation : float
        S_f* of the stress-free reference state (see :func:`sheet_properties`) [-].

    Returns
    -------
    strain : ndarray, shape (n_t,) (or 0-d)
        Mean strain ε0 [-].
    curvature : ndarray, shape (n_t,) (or 0-d)
        Curvature κ [1/m], negative for a swollen top.

    Raises
    ------
    ValueError
        Naming the argument: z decreasing or not spanning the sheet's thickness,
        S_f outside [0, 1], shapes that do not match, an unknown layer name.
    """
    integration = _check_integration(integration)
    z = _check_positions(z)
    if isinstance(sheet, Sheet):
        span, h = float(z[-1] - z[0]), sheet.thickness
        if abs(span - h) > THICKNESS_TOLERANCE * h:
            raise ValueError(
                f"z spans {span:.4g} m but the sheet is {h:.4g} m thick (allowed: within "
                f"{THICKNESS_TOLERANCE:.0%}); give z in metres over the whole thickness, "
                "bottom face to top")
    s = _as_float_array("fiber_saturation", fiber_saturation)
    if s.ndim not in (1, 2) or s.shape[-1] != z.size:
        raise ValueError(f"fiber_saturation must have shape (n_z,) or (n_t, n_z) with "
                         f"n_z = {z.size} (the length of z), got shape {s.shape}")
    finite = s[np.isfinite(s)]
    tol = SATURATION_TOLERANCE
    if finite.size and (finite.min() < -tol or finite.max() > 1.0 + tol):
        raise ValueError(
            f"fiber_saturation must lie in [0, 1] (to within {tol:g}), got values from "
            f"{finite.min():.4g} to {finite.max():.4g}")
    modulus, hygro = sheet_properties(sheet, layer, s, floor_fraction=floor_fraction,
                                      reference_fiber_saturation=reference_fiber_saturation)
    return laminate(z, modulus, hygro, integration=integration)
