"""Retention parameters from mercury-intrusion porosimetry (MIP), thesis appendix C.

An MIP export is the applied pressure P and the cumulative intruded volume V(P).
Mercury does not wet (θ_Hg ≈ 130–140°), so at P it has entered every pore wider
than ``r = 2 γ_Hg |cos θ_Hg| / P`` (eq. 2.6); the wetting liquid fills the
narrow pores first, so its saturation is the mirrored curve (appendix C)
``S(r) = 1 − V(P(r))/V_total``. The laws are fitted to S(r) in radius, so the
parameters are properties of the medium and serve any liquid (see
:mod:`mol_paper.laws`).

Two procedures:

* ``method="thesis"`` — appendix C: linear model by a straight line through
  the linear part of S(r) (eq. C.1–C.2; points with 0.1 ≤ S ≤ 0.9);
  Brooks–Corey by a straight line in log S – log p_c (eq. C.6; 0.05 ≤ S ≤ 0.95);
  van Genuchten from the point S = 1/2 and the slope dS/dlog₁₀p_c there
  (eq. C.16–C.17; eq. C.16 solved for m exactly instead of by the empirical
  inversion C.18).
* ``method="least_squares"`` (default) — all data, ``scipy.optimize.least_squares``
  on the saturation residuals, parameters in log space, started from the thesis
  procedure.
"""

from __future__ import annotations

import dataclasses
import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import brentq, least_squares

from ..laws import BrooksCorey, VanGenuchten
from ..laws.capillarity import young_laplace_constant
from .tables import decimal_comma_hint, read_header, split_line

__all__ = ["MIPData", "RetentionFit", "read_mip_csv", "fit_retention", "fit_to_linear",
           "with_fitted_law", "linear_saturation", "brooks_corey_saturation",
           "van_genuchten_saturation",
           "mip_saturation", "plot_retention_fits", "MERCURY_SURFACE_TENSION",
           "MERCURY_CONTACT_ANGLE", "MIP_MIN_PRESSURE"]

MERCURY_SURFACE_TENSION = 0.485   #: γ_Hg [N/m]
MERCURY_CONTACT_ANGLE = 130.0     #: θ_Hg [°] (130–140° are usual)
#: the lowest plausible MIP pressure [Pa]: at 100 Pa mercury would enter pores 6 mm wide
MIP_MIN_PRESSURE = 100.0

_PRESSURE_UNITS = {"pa": 1.0, "kpa": 1e3, "mpa": 1e6, "gpa": 1e9, "bar": 1e5,
                   "psi": 6894.757293168, "psia": 6894.757293168}
# A law is named by its class (None: the thesis' linear law, whose parameters are a
# medium's r_min and r_max); the former string names are accepted, with a
# DeprecationWarning, for one release. Internally the fits are keyed by these strings.
_KEYS = {None: "linear", BrooksCorey: "brooks_corey", VanGenuchten: "van_genuchten"}
_CLASSES = {key: cls for cls, key in _KEYS.items()}


def _key(law, *, extra=()) -> str:
    """The internal key of ``law`` (a class, None or a deprecated string name)."""
    if isinstance(law, str):
        if law not in _CLASSES and law not in extra:
            raise ValueError(f"law = {law!r} must be None (the linear law), BrooksCorey or "
                             "VanGenuchten")
        warnings.warn(f"law = {law!r} is deprecated: name the law by its class (None for "
                      "the linear law, mol_paper.BrooksCorey, mol_paper.VanGenuchten)",
                      DeprecationWarning, stacklevel=3)
        return law
    if law is None or law is BrooksCorey or law is VanGenuchten:
        return _KEYS[law]
    raise ValueError(f"law = {law!r} must be None (the linear law), BrooksCorey or "
                     "VanGenuchten")


# --- reading ---------------------------------------------------------------------------------

@dataclass(frozen=True)
class MIPData:
    """One MIP measurement: pressure [Pa] (increasing) and cumulative intruded volume
    (any unit, e.g. mL/g), with where it came from."""

    pressure: np.ndarray
    intruded_volume: np.ndarray
    source: str = ""

    @property
    def intruded_fraction(self) -> np.ndarray:
        """V/V_total [-], V_total the volume intruded at the highest pressure."""
        return self.intruded_volume / self.intruded_volume[-1]


def read_mip_csv(path, pressure_unit: str | None = None) -> MIPData:
    """Read an MIP export: a header row, then rows of pressure and cumulative intrusion.

    The columns are found by name (case-insensitive): the first whose header contains
    ``"pressure"`` and the first containing ``"intru"`` (e.g. ``"Cumulative Intrusion
    (mL/g)"``) or else ``"volume"``. The pressure unit is read from the header's
    parentheses or brackets (Pa, kPa, MPa, bar, psi, psia) unless ``pressure_unit``
    is given; none found means Pa (a unit outside parentheses, ``Pressure psia``, is
    not read). A lowest pressure below :data:`MIP_MIN_PRESSURE` (100 Pa, where
    mercury would fill pores 6 mm wide; porosimeters start at kPa) is refused as a
    wrong unit, naming the unit used and how to declare it. Delimiters ``,``, ``;``
    or tab, a UTF-8 byte-order mark, empty lines and lines starting with ``#``: as
    :func:`~mol_paper.read_measured` reads them (:mod:`mol_paper.analysis.tables`).

    Raises
    ------
    ValueError
        Naming the file and the line: no header or no such columns, a non-numeric
        or missing value, fewer than 5 rows, non-positive or non-increasing
        pressure, a lowest pressure below 100 Pa (a wrong unit), a negative or
        decreasing cumulative volume, no intrusion at all, an unknown unit.
    """
    path = Path(path)
    header, delim, head_no, rows = read_header(path, "MIP file", "the MIP file is empty")
    low = [h.lower() for h in header]
    ip = next((k for k, h in enumerate(low) if "pressure" in h), None)
    iv = next((k for k, h in enumerate(low) if "intru" in h), None)
    if iv is None:
        iv = next((k for k, h in enumerate(low) if "volume" in h), None)
    if ip is None or iv is None:
        raise ValueError(f"{path}:{head_no}: the header {header!r} needs a pressure column "
                         "(name containing 'pressure') and a cumulative-intrusion column "
                         "(name containing 'intru' or 'volume')")
    unit, declared = pressure_unit, f"pressure_unit={pressure_unit!r}"
    if unit is None:
        found = re.search(r"\(([^)]*)\)|\[([^\]]*)\]", header[ip])
        unit = (found.group(1) or found.group(2)).strip() if found else "Pa"
        declared = f"the header {header[ip]!r}" if found else \
            f"no unit in parentheses in the header {header[ip]!r}: Pa assumed"
    scale = _PRESSURE_UNITS.get(unit.lower())
    if scale is None:
        raise ValueError(f"{path}: unknown pressure unit {unit!r}; known: "
                         f"{', '.join(_PRESSURE_UNITS)}")
    p, v, nos = [], [], []
    for no, ln in rows:
        row = split_line(ln, delim)
        if len(row) <= max(ip, iv):
            raise ValueError(f"{path}:{no}: expected at least {max(ip, iv) + 1} columns, "
                             f"got {len(row)}: {ln!r}")
        try:
            p.append(float(row[ip]))
            v.append(float(row[iv]))
        except ValueError:
            bad = next(c for c in (row[ip], row[iv]) if not _is_float(c))
            raise ValueError(f"{path}:{no}: not a number in {ln!r}"
                             f"{decimal_comma_hint(bad)}") from None
        if not (math.isfinite(p[-1]) and math.isfinite(v[-1])):
            raise ValueError(f"{path}:{no}: not a finite number in {ln!r}")
        nos.append(no)
    if len(p) < 5:
        raise ValueError(f"{path}: {len(p)} data rows; an MIP curve needs at least 5")
    p = np.array(p) * scale
    v = np.array(v)
    _check_mip(path, p, v, nos, unit, declared)
    return MIPData(p, v, str(path))


def _check_mip(path, p, v, nos, unit, declared):
    """``ValueError`` naming the file and line of an implausible curve: pressures [Pa]
    ``p`` not positive, not increasing or below :data:`MIP_MIN_PRESSURE` (a wrong
    ``unit``, taken from ``declared``), volumes ``v`` negative or decreasing or none."""
    if np.any(p <= 0):
        raise ValueError(f"{path}:{nos[int(np.argmax(p <= 0))]}: pressures must be positive")
    if np.any(np.diff(p) <= 0):
        raise ValueError(f"{path}:{nos[int(np.argmax(np.diff(p) <= 0)) + 1]}: pressures must "
                         "increase from row to row; is it an extrusion branch?")
    if p[0] < MIP_MIN_PRESSURE:
        r_widest = _mercury_constant(MERCURY_SURFACE_TENSION,
                                     MERCURY_CONTACT_ANGLE) / MIP_MIN_PRESSURE
        # r = 2 γ|cos θ|/P: below 100 Pa mercury would fill pores wider than 6 mm, which no
        # porosimeter measures (their lowest filling pressures are kPa): a unit is wrong
        raise ValueError(f"{path}:{nos[0]}: the lowest pressure is {p[0]:.6g} Pa (unit "
                         f"{unit!r}, from {declared}); mercury intrusion starts above "
                         f"{MIP_MIN_PRESSURE:g} Pa (a pore radius of {r_widest * 1e3:.2g} mm), "
                         "so the unit is likely wrong: write it in the header in parentheses, e.g. "
                         "'Pressure (psia)', or pass pressure_unit='psia'")
    if np.any(v < 0) or np.any(np.diff(v) < -1e-9 * max(abs(v).max(), 1e-300)):
        raise ValueError(f"{path}: the cumulative intruded volume must be non-negative and "
                         "non-decreasing")
    if v[-1] <= 0:
        raise ValueError(f"{path}: no intrusion recorded (the last volume is {v[-1]!r})")


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _mercury_constant(surface_tension, contact_angle_deg):
    """``2 γ |cos θ|`` of the Young–Laplace (Washburn) law ``r = 2 γ |cos θ| / P`` [N/m]."""
    return abs(young_laplace_constant(surface_tension, contact_angle_deg))


def mip_saturation(pressure, intruded_fraction,
                   surface_tension: float = MERCURY_SURFACE_TENSION,
                   contact_angle_deg: float = MERCURY_CONTACT_ANGLE):
    """Pore radius r [m] and wetting saturation S(r) [-] of an MIP curve, sorted by r.

    ``r = 2 γ |cos θ| / P`` (eq. 2.6), ``S = 1 − V/V_total`` (the mirrored curve,
    appendix C).
    """
    p = np.asarray(pressure, dtype=float)
    f = np.asarray(intruded_fraction, dtype=float)
    if p.shape != f.shape or p.ndim != 1 or len(p) < 3:
        raise ValueError("pressure and intruded_fraction must be 1-D arrays of the same "
                         f"length ≥ 3 (got shapes {p.shape} and {f.shape})")
    if np.any(p <= 0) or not np.all(np.isfinite(p)) or not np.all(np.isfinite(f)):
        raise ValueError("pressures must be positive and finite, fractions finite")
    if f.min() < -0.05 or f.max() > 1.05:
        raise ValueError(f"intruded_fraction must lie in [0, 1] (got {f.min()}..{f.max()}); "
                         "divide the volumes by the total intruded volume")
    if not 90.0 < contact_angle_deg < 180.0:
        raise ValueError(f"contact_angle_deg = {contact_angle_deg!r}: mercury must not wet "
                         "(90° < θ < 180°)")
    c = _mercury_constant(surface_tension, contact_angle_deg)
    r = c / p
    order = np.argsort(r)
    return r[order], 1.0 - f[order]


# --- models in radius --------------------------------------------------------------------------

def linear_saturation(r, r_min, r_max):
    """The linear law's S(r) = (r − r_min)/(r_max − r_min), clipped to [0, 1] (eq. C.1)
    [-] at pore radii ``r`` [m]."""
    return np.clip((r - r_min) / (r_max - r_min), 0.0, 1.0)


def brooks_corey_saturation(r, r_b, lam):
    """Brooks–Corey's S(r) = min(r/r_b, 1)^λ (eq. C.3 in radius) [-] at ``r`` [m]."""
    return np.minimum(r / r_b, 1.0) ** lam


def van_genuchten_saturation(r, r_a, n, r_s=None):
    """van Genuchten's S(r) = (1 + (r_a/r)^n)^(−m), m = 1 − 1/n (eq. C.7 in radius) [-]
    at ``r`` [m]; with an air-entry radius ``r_s`` [m] scaled to 1 at r_s and 1 above."""
    m = 1.0 - 1.0 / n
    s = (1.0 + (r_a / r) ** n) ** (-m)
    if r_s is None:
        return s
    return np.where(r < r_s, s / (1.0 + (r_a / r_s) ** n) ** (-m), 1.0)


@dataclass(frozen=True)
class RetentionFit:
    """A fitted retention law.

    Attributes
    ----------
    law : None, BrooksCorey or VanGenuchten
        The law's class (None: the linear law).
    method : {"thesis", "least_squares"}
    parameters : dict
        linear: ``r_min``, ``r_max`` [m]; Brooks–Corey: ``bubbling_radius`` [m],
        ``lambda_`` [-] and ``bubbling_pressure`` [Pa] (of the MIP liquid);
        van Genuchten: ``alpha_radius`` [m], ``n`` [-], ``m`` [-] and ``alpha``
        [1/Pa] (of the MIP liquid).
    radius, saturation : ndarray
        The data the law was fitted to [m], [-].
    rms : float
        Root-mean-square saturation residual [-].
    young_laplace_constant : float
        2 γ |cos θ| of the MIP liquid [N/m].
    air_entry_radius : float or None
        van Genuchten's air entry used in the fit [m].
    """

    law: type | None
    method: str
    parameters: dict
    radius: np.ndarray
    saturation: np.ndarray
    rms: float
    young_laplace_constant: float
    air_entry_radius: float | None = None

    def model(self, radius):
        """The fitted S(r) [-] at ``radius`` [m]."""
        q = self.parameters
        r = np.asarray(radius, dtype=float)
        if self.law is None:
            return linear_saturation(r, q["r_min"], q["r_max"])
        if self.law is BrooksCorey:
            return brooks_corey_saturation(r, q["bubbling_radius"], q["lambda_"])
        return van_genuchten_saturation(r, q["alpha_radius"], q["n"], self.air_entry_radius)

    @property
    def retention(self):
        """The parameter object for :attr:`Medium.retention` (None for the linear law,
        whose parameters are the medium's r_min, r_max)."""
        q = self.parameters
        if self.law is BrooksCorey:
            return BrooksCorey(q["bubbling_radius"], q["lambda_"])
        if self.law is VanGenuchten:
            return VanGenuchten(q["alpha_radius"], q["n"], self.air_entry_radius)
        return None

    def apply(self, medium):
        """``medium`` with this law (linear: its r_min, r_max replaced)."""
        if self.law is None:
            return dataclasses.replace(medium, r_min=self.parameters["r_min"],
                                       r_max=self.parameters["r_max"], retention=None)
        return dataclasses.replace(medium, retention=self.retention)


def _thesis_fit(law, r, s):
    """Appendix C's graphical procedures, as (parameter vector)."""
    if law == "linear":
        sel = (s >= 0.1) & (s <= 0.9)
        if sel.sum() < 2:
            raise ValueError("too few points with 0.1 ≤ S ≤ 0.9 for the linear fit (eq. C.1)")
        a, b = np.polyfit(r[sel], s[sel], 1)
        if a <= 0:
            raise ValueError("the saturation does not increase with the radius")
        r_min = max(-b / a, 1e-3 * r[sel].min())
        return np.array([r_min, r_min + 1.0 / a])   # eq. C.2
    if law == "brooks_corey":
        sel = (s >= 0.05) & (s <= 0.95)
        if sel.sum() < 2:
            raise ValueError("too few points with 0.05 ≤ S ≤ 0.95 for the Brooks–Corey fit")
        # log S = λ log r − λ log r_b (eq. C.6: slope −λ in log p_c)
        lam, c0 = np.polyfit(np.log(r[sel]), np.log(s[sel]), 1)
        if lam <= 0:
            raise ValueError("the saturation does not increase with the radius")
        return np.array([math.exp(-c0 / lam), lam])
    # van Genuchten: point A at S = 1/2 and the slope dS/dlog10 p there (eq. C.16–C.17)
    x = -np.log10(r)                      # log10 p_c up to a constant
    sel = (s >= 0.3) & (s <= 0.7)
    if sel.sum() < 2:
        raise ValueError("too few points with 0.3 ≤ S ≤ 0.7 for the van Genuchten fit")
    xs, ss = x[sel], s[sel]
    near = np.argsort(np.abs(ss - 0.5))[:max(3, min(7, len(ss)))]
    coef = np.polyfit(xs[near] - xs[near].mean(), ss[near], 2)
    roots = np.roots(coef - np.array([0.0, 0.0, 0.5]))
    roots = roots[np.isreal(roots)].real + xs[near].mean()
    x_a = roots[np.argmin(np.abs(roots - xs[near].mean()))] if len(roots) else xs[near].mean()
    slope = -abs(np.polyval(np.polyder(coef), x_a - xs[near].mean()))   # dS/dlog10 p_c

    def c16(m):
        return -0.5 * math.log(10) * m / (1 - m) * (1 - 2 ** (-1 / m)) - slope

    m = brentq(c16, 1e-3, 1 - 1e-9)
    r_a = 10 ** (-x_a) * (2 ** (1 / m) - 1) ** (1 - m)   # eq. C.17: α p_A = (2^{1/m} − 1)^{1−m}
    return np.array([r_a, 1.0 / (1.0 - m)])


def fit_retention(pressure, intruded_fraction, law: type | None = None,
                  method: str = "least_squares",
                  surface_tension: float = MERCURY_SURFACE_TENSION,
                  contact_angle_deg: float = MERCURY_CONTACT_ANGLE,
                  air_entry_radius: float | None = None) -> RetentionFit:
    """Fit a retention law to an MIP curve (thesis appendix C).

    Parameters
    ----------
    pressure : array_like
        Applied mercury pressure [Pa].
    intruded_fraction : array_like
        Cumulative intruded volume / total intruded volume [-].
    law : None, BrooksCorey or VanGenuchten
        The law, by its class: None for the linear model (eq. C.1–C.2),
        :class:`~mol_paper.laws.BrooksCorey` (eq. C.3–C.6) or
        :class:`~mol_paper.laws.VanGenuchten` (eq. C.7–C.17, m = 1 − 1/n). (The
        strings "linear", "brooks_corey", "van_genuchten" are deprecated aliases.)
    method : {"least_squares", "thesis"}
        See the module notes.
    surface_tension, contact_angle_deg : float
        Mercury's γ [N/m] and θ [°] (default 0.485 N/m, 130°).
    air_entry_radius : float, optional
        van Genuchten only, least squares only: fit the air-entry form
        ``S_vg(r)/S_vg(r_s)`` (r < r_s) that the simulations use (:mod:`mol_paper.laws`).

    Returns
    -------
    RetentionFit
    """
    law = _key(law)
    if method not in ("least_squares", "thesis"):
        raise ValueError(f"method = {method!r} must be 'least_squares' or 'thesis'")
    r, s = mip_saturation(pressure, intruded_fraction, surface_tension, contact_angle_deg)
    c = _mercury_constant(surface_tension, contact_angle_deg)
    x0 = _thesis_fit(law, r, s)
    r_s = air_entry_radius if law == "van_genuchten" else None
    if law == "linear":
        def model(q):
            return linear_saturation(r, q[0], q[1])
        to_log = np.array([math.log(x0[0]), math.log(x0[1] - x0[0])])

        def from_log(z):
            return np.array([math.exp(z[0]), math.exp(z[0]) + math.exp(z[1])])
    elif law == "brooks_corey":
        def model(q):
            return brooks_corey_saturation(r, q[0], q[1])
        to_log = np.log(x0)

        def from_log(z):
            return np.exp(z)
    else:
        def model(q):
            return van_genuchten_saturation(r, q[0], q[1], r_s)
        to_log = np.array([math.log(x0[0]), math.log(x0[1] - 1.0)])

        def from_log(z):
            return np.array([math.exp(z[0]), 1.0 + math.exp(z[1])])
    q = x0
    if method == "least_squares":
        # bounds keep a degenerate fit in range: radii within 10⁴ of the data's, an
        # exponent (λ, n − 1) in [1e-3, 50]
        big = math.log(1e4)
        lr = (math.log(r.min()) - big, math.log(r.max()) + big)
        lb = np.array([lr[0], lr[0] if law == "linear" else math.log(1e-3)])
        ub = np.array([lr[1], lr[1] if law == "linear" else math.log(50.0)])
        res = least_squares(lambda z: model(from_log(z)) - s, np.clip(to_log, lb, ub),
                            bounds=(lb, ub), method="trf", x_scale=1.0, xtol=1e-15,
                            ftol=1e-15, gtol=1e-15)
        q = from_log(res.x)
    rms = float(np.sqrt(np.mean((model(q) - s) ** 2)))
    if law == "linear":
        params = {"r_min": float(q[0]), "r_max": float(q[1])}
    elif law == "brooks_corey":
        params = {"bubbling_radius": float(q[0]), "lambda_": float(q[1]),
                  "bubbling_pressure": c / float(q[0])}
    else:
        params = {"alpha_radius": float(q[0]), "n": float(q[1]), "m": 1.0 - 1.0 / float(q[1]),
                  "alpha": float(q[0]) / c}
    return RetentionFit(_CLASSES[law], method, params, r, s, rms, c, r_s)


def fit_to_linear(medium, law: type | None, n_points: int = 300,
                  air_entry_radius: float | None = None) -> RetentionFit:
    """Least-squares fit of ``law`` to the linear model of ``medium`` (eq. C.1).

    The data are the linear law's S(r) on ``n_points`` radii log-spaced from r_min
    to 2 r_max (a synthetic MIP curve, pressures of mercury), so that a comparison
    of laws is like for like. For van Genuchten the air entry defaults to the
    medium's r_max, as in :meth:`VanGenuchten.law <mol_paper.laws.VanGenuchten.law>`.
    """
    r = np.geomspace(medium.r_min, 2.0 * medium.r_max, n_points)
    s = linear_saturation(r, medium.r_min, medium.r_max)
    c = _mercury_constant(MERCURY_SURFACE_TENSION, MERCURY_CONTACT_ANGLE)
    law = _CLASSES[_key(law)]
    if law is VanGenuchten and air_entry_radius is None:
        air_entry_radius = medium.r_max
    return fit_retention(c / r, 1.0 - s, law, air_entry_radius=air_entry_radius)


def with_fitted_law(medium, law: type | None, *, permeability: str | None = None):
    """``medium`` with ``law`` fitted to its linear retention curve (:func:`fit_to_linear`):
    None (the linear law: unchanged), BrooksCorey, VanGenuchten — the like-for-like
    comparison of laws. ``permeability`` replaces the fitted law's (e.g. ``"burdine"``
    for Brooks–Corey; default: the law's own, Mualem). (The strings "linear",
    "brooks_corey", "brooks_corey_burdine", "van_genuchten" are deprecated aliases.)"""
    key = _key(law, extra=("brooks_corey_burdine",))
    if key == "brooks_corey_burdine":
        key, permeability = "brooks_corey", "burdine"
    if key == "linear":
        return medium
    fitted = fit_to_linear(medium, _CLASSES[key]).apply(medium)
    if permeability is None:
        return fitted
    return dataclasses.replace(fitted, retention=dataclasses.replace(
        fitted.retention, permeability=permeability))


def plot_retention_fits(fits, ax=None, data_label: str = "MIP data"):
    """Data and fitted laws, saturation over pore radius (cf. thesis figures C.1–C.3).

    Returns the matplotlib Axes.
    """
    import matplotlib.pyplot as plt

    fits = [fits] if isinstance(fits, RetentionFit) else list(fits)
    if ax is None:
        # constrained layout keeps the axis labels inside the figure when it is saved
        _, ax = plt.subplots(figsize=(5.5, 4), layout="constrained")
    first = fits[0]
    ax.semilogx(first.radius * 1e6, first.saturation, "k.", ms=3, label=data_label)
    rr = np.geomspace(first.radius.min(), first.radius.max(), 400)
    names = {None: "linear (C.1)", BrooksCorey: "Brooks–Corey (C.3)",
             VanGenuchten: "van Genuchten (C.7)"}
    for f in fits:
        ax.semilogx(rr * 1e6, f.model(rr), label=f"{names[f.law]}, {f.method}, rms {f.rms:.3f}")
    ax.set_xlabel("pore radius r [µm]")
    ax.set_ylabel("wetting saturation S [-]")
    ax.set_ylim(-0.03, 1.03)
    ax.legend(fontsize=7)
    return ax
