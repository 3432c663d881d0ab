"""Calibration of model parameters against a measured strain or curvature history.

``calibrate(scene, t, values, quantity, parameters={"paper.fiber_diffusivity": (lo, hi)})``
fits the named parameters by bounded least squares (``scipy.optimize.least_squares``,
trust-region reflective) with one simulation per residual evaluation:

* **in log time**: each residual is weighted by √(its share of ln t), so a
  measurement sampled densely at late times does not drown the early transient
  (log-spaced data get equal weights); residuals are divided by the data's range;
* **scaled parameters**: a parameter with a positive lower bound is fitted as
  ln θ, any other linearly mapped to [0, 1]; the Jacobian is by forward
  differences in these coordinates (step ``diff_step``), so the solver tolerance
  must be well below it (default ``IDA(rtol=1e-6, atol=1e-8)``);
* **uncertainties**: from the Jacobian J at the optimum, cov = s² (JᵀJ)⁻¹ with
  s² = Σr²/(m − p) (linearised, noise assumed independent and uniform), mapped
  back to the physical parameters (a log parameter's σ is θ σ_ln θ).

Refused before the first simulation (``ValueError``): a bound that is not a valid
value of its parameter, an ``initial`` value for a parameter not fitted or outside its
bounds, a strip's strain or curvature, all-zero data, strain data beyond |ε0| = 1, a
``quantity`` that contradicts a :class:`~mol_paper.Measurement`. A fit that ends at a
bound is named in ``CalibrationResult.at_bound`` with a :class:`CalibrationWarning`
(``success`` stays scipy's convergence flag).

Parameter names are the parameter paths of :mod:`mol_paper.studies.paths`, as for
:func:`mol_paper.sweep` and ``mol-paper run --set``: ``"<part>.<field>"`` with part
``paper``, ``coating`` or ``liquid`` and a field of
:class:`~mol_paper.problem.parameters.Medium` or
:class:`~mol_paper.problem.parameters.Liquid`, ``"paper.retention.lambda_"`` into a
layer's retention law, a scene field (``"dose"``, also ``"scene.dose"``).
"""

from __future__ import annotations

import dataclasses
import math
import time
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from ..integrate import IDA
from ..simulate import simulate
from ..solution import SolverError
from ..studies.paths import ParameterPathError, apply_path, read_path
from ..transport.mesh import Mesh
from .measured import Measurement, log_time_weights
from .quantities import SERIES

__all__ = ["calibrate", "CalibrationResult", "CalibrationWarning", "with_parameters",
           "model_curve"]


class CalibrationWarning(UserWarning):
    """A fit that ended at a bound of a parameter, or a parameter the data do not
    determine (σ not finite)."""


def with_parameters(scene, values: dict):
    """``scene`` with the named parameters replaced, e.g.
    ``{"paper.fiber_diffusivity": 1e-12, "liquid.viscosity": 2e-3}`` (paths as in
    :mod:`mol_paper.studies.paths`, applied in order)."""
    for name, value in values.items():
        scene = apply_path(scene, name, value)
    return scene


def model_curve(scene, t, quantity: str = "strain", *, mesh=None, solver=None, options=None):
    """The model's ``quantity`` at the times ``t`` [s] (and the Solution)."""
    if quantity not in SERIES:
        raise ValueError(f"quantity = {quantity!r} must be one of {', '.join(SERIES)}")
    t = np.asarray(t, dtype=float)
    t_eval = np.concatenate([[0.0], t]) if t[0] > 0 else t
    sol = simulate(scene, float(t[-1]), t_eval=t_eval, mesh=mesh, solver=solver, options=options)
    return np.asarray(SERIES[quantity].read(sol))[-len(t):], sol


@dataclass(frozen=True)
class CalibrationResult:
    """What :func:`calibrate` returns.

    Attributes
    ----------
    values, std : dict
        Fitted value and its approximate standard deviation per parameter.
    log_std : dict
        σ of ln θ for parameters fitted in log space (relative uncertainty), else nan.
    correlation : ndarray
        Correlation matrix of the parameters (in the fitting coordinates).
    initial : dict
        Starting values.
    t, data, fitted : ndarray
        Measurement times [s], measured values and the fitted model curve there.
    rms : float
        Root-mean-square misfit (unweighted, in the quantity's units).
    cost : float
        Final least-squares cost (weighted, scaled residuals).
    nfev : int
        Simulations run for the fit (Jacobian columns included).
    success : bool
    message : str
    wall_time : float
        Wall time of the whole calibration [s].
    solution : Solution
        The simulation at the fitted values.
    at_bound : dict
        Parameter name → ``"lower"`` or ``"upper"`` for each parameter that ended at
        (within 1e-6 of the span, in the fitting coordinates) one of its bounds; a
        :class:`CalibrationWarning` names them. ``success`` is scipy's convergence
        flag and stays True for such a fit: the optimum within the bounds was found,
        but the data may prefer a value beyond the bound (widen it, or start elsewhere:
        the fit of the README curl test started at D = 3e-11 ends at the upper bound
        1e-10, started at 1e-11 it finds 4.0e-12).
    """

    values: dict
    std: dict
    log_std: dict
    correlation: np.ndarray
    initial: dict
    t: np.ndarray
    data: np.ndarray
    fitted: np.ndarray
    rms: float
    cost: float
    nfev: int
    success: bool
    message: str
    wall_time: float
    solution: object
    at_bound: dict = dataclasses.field(default_factory=dict)


def calibrate(scene, data_t, data_values=None, quantity: str | None = None,
              parameters: dict | None = None, initial: dict | None = None, *,
              mesh: Mesh | None = None, solver=None, options=None,
              diff_step: float = 1e-3, max_nfev: int = 60, xtol: float = 1e-6,
              log_time: bool = True) -> CalibrationResult:
    """Fit model parameters to a measured history by bounded least squares.

    Parameters
    ----------
    scene : Immersion, CurlTest or Scene
        The experiment, with the parameters' other values. A wicking strip is refused
        for strain and curvature (it has neither), as :func:`~mol_paper.misfit` does.
    data_t : array_like or Measurement
        Measurement times [s], increasing, > 0 (the simulation runs to the last); or
        a :class:`~mol_paper.Measurement` (:func:`~mol_paper.read_measured`), which
        carries its times, values and quantity (then ``data_values`` is not given).
    data_values : array_like
        Measured values at ``data_t``: strain ε0 [-], curvature κ [1/m] (thesis
        convention: a wetted top gives κ < 0), mean fiber saturation [-] or
        absorbed volume [m³/m²]. Not all zero (no information), and a strain within
        |ε0| < 1 (larger values are taken for curvature data given as strain).
    quantity : {"strain", "curvature", "mean_fiber_saturation", "absorbed_volume"}
        Default: a Measurement's quantity, else ``"strain"``. One that contradicts
        the Measurement's is refused.
    parameters : dict
        Name → (lower, upper) bounds, e.g. ``{"paper.fiber_diffusivity": (1e-13, 1e-10)}``.
        Both bounds must be valid values of the parameter (e.g. ``paper.porosity``
        within (0, 1)): checked before the fit, ``ValueError`` naming the bound.
    initial : dict, optional
        Starting values of (some of) the fitted parameters, within their bounds; a
        name that is not fitted is refused. Default: the scene's current values
        (the geometric mean of the bounds for a log parameter whose current value
        lies outside them, the arithmetic mean for another).
    mesh, solver, options
        Passed to :func:`~mol_paper.simulate.simulate`; defaults ``Mesh(40)`` and
        ``IDA(rtol=1e-6, atol=1e-8)`` (see the module notes on ``diff_step``).
    diff_step : float
        Forward-difference step in the scaled coordinates.
    max_nfev, xtol
        Passed to ``scipy.optimize.least_squares``.
    log_time : bool
        Weight residuals by √(Δ ln t) (default) or equally.

    Returns
    -------
    CalibrationResult
        With ``at_bound`` naming the parameters that ended at a bound (and a
        :class:`CalibrationWarning` then, or when a σ is not finite).
    """
    start = time.perf_counter()
    t, y, quantity = _data(data_t, data_values, quantity)
    if not parameters:
        raise ValueError("parameters must name at least one parameter with its bounds")
    _check_data(t, y, quantity, len(parameters))
    _check_scene(scene, quantity)
    mesh = Mesh(40) if mesh is None else mesh
    solver = IDA(rtol=1e-6, atol=1e-8) if solver is None else solver
    coords = _Coordinates.from_bounds(parameters)
    coords.check_valid(scene)
    z_lo, z_hi = coords.to_z(coords.lo), coords.to_z(coords.hi)
    theta0 = _starting_values(scene, coords, initial)
    z0 = np.clip(coords.to_z(np.array(theta0)), z_lo, z_hi)
    w = _residual_weights(t, log_time)
    scale = float(np.ptp(y)) or float(np.abs(y).max()) or 1.0
    curve = _Simulations(scene, t, quantity, coords,
                         dict(mesh=mesh, solver=solver, options=options))

    def residuals(z):
        return w * (curve(z)[0] - y) / scale

    res = least_squares(residuals, z0, bounds=(z_lo, z_hi), method="trf", diff_step=diff_step,
                        x_scale=1.0, max_nfev=max_nfev, xtol=xtol, ftol=1e-10, gtol=1e-10)
    return _result(res, curve, coords, t, y, theta0, start)


def _result(res, curve, coords, t, y, theta0, start) -> CalibrationResult:
    """The CalibrationResult of scipy's ``res`` (warning of bounds reached and of
    parameters the data do not determine)."""
    names = coords.names
    theta = coords.from_z(res.x)
    fitted, sol = curve(res.x)
    sd_z, corr = _uncertainty(res, len(t))
    std = coords.std(theta, sd_z)
    is_log = coords.is_log
    at_bound = coords.at_bound(res.x)
    _warn(at_bound, dict(zip(names, theta.tolist(), strict=True)), coords, names, std)
    return CalibrationResult(
        values=dict(zip(names, theta.tolist(), strict=True)),
        std=dict(zip(names, std.tolist(), strict=True)),
        log_std={k: (float(sd_z[i]) if is_log[i] else float("nan")) for i, k in enumerate(names)},
        correlation=corr,
        initial=dict(zip(names, theta0, strict=True)),
        t=t, data=y, fitted=fitted,
        rms=float(np.sqrt(np.mean((fitted - y) ** 2))), cost=float(res.cost),
        nfev=len(curve.cache), success=bool(res.success), message=str(res.message),
        wall_time=time.perf_counter() - start, solution=sol, at_bound=at_bound)


def _data(data_t, data_values, quantity):
    """(times, values, quantity) of the measured data: arrays, or a Measurement."""
    if isinstance(data_t, Measurement):
        if data_values is not None:
            raise ValueError("calibrate: data_t is a Measurement, which carries its values; "
                             "do not give data_values too")
        if quantity is not None and quantity != data_t.quantity:
            raise ValueError(f"calibrate: quantity = {quantity!r} contradicts the "
                             f"Measurement {data_t.name!r}, which is {data_t.quantity!r} data; "
                             "drop quantity= (the Measurement's is used)")
        return data_t.t, data_t.values, data_t.quantity
    if data_values is None:
        raise ValueError("calibrate: give data_values with data_t (or a Measurement as "
                         "data_t)")
    return (np.asarray(data_t, dtype=float), np.asarray(data_values, dtype=float),
            "strain" if quantity is None else quantity)


def _check_scene(scene, quantity: str) -> None:
    """Refuse strain or curvature of a wicking strip (it has neither), before any run."""
    if quantity in ("strain", "curvature") and scene.domain != "sheet":
        raise ValueError(f"calibrate: a {type(scene).__name__} has no {quantity} (strain and "
                         "curvature are a sheet's); fit its absorbed_volume instead")


def _warn(at_bound: dict, values: dict, coords, names, std) -> None:
    """A :class:`CalibrationWarning` for parameters at a bound or with σ not finite."""
    if at_bound:
        where = ", ".join(f"{k} = {values[k]:.6g} at its {side} bound "
                          f"{coords.bound(k, side):.6g}" for k, side in at_bound.items())
        warnings.warn(f"calibrate: the fit ended at a bound ({where}): the data may prefer a "
                      "value beyond it; widen the bounds or start elsewhere (initial=)",
                      CalibrationWarning, stacklevel=4)
    undetermined = [k for k, s in zip(names, std, strict=True) if not math.isfinite(s)]
    if undetermined:
        warnings.warn(f"calibrate: the data do not determine {', '.join(undetermined)} (σ is "
                      "not finite: the model curve does not change with it at the fitted "
                      "values)", CalibrationWarning, stacklevel=4)


def _check_data(t: np.ndarray, y: np.ndarray, quantity: str, n_parameters: int) -> None:
    """Refuse measurements :func:`calibrate` cannot fit (shape, order, finiteness) and an
    unknown quantity."""
    if t.ndim != 1 or t.shape != y.shape:
        raise ValueError(f"calibrate: data_t (shape {t.shape}) and data_values (shape "
                         f"{y.shape}) must be 1-D of the same length")
    if len(t) < n_parameters + 1:
        raise ValueError(f"calibrate: {len(t)} data point(s) for {n_parameters} parameter(s): "
                         "a fit needs more points than parameters")
    for name, a in (("data_t", t), ("data_values", y)):
        if not np.all(np.isfinite(a)):
            k = int(np.argmax(~np.isfinite(a)))
            raise ValueError(f"calibrate: {name}[{k}] = {float(a[k])!r} is not finite")
    if t[0] <= 0:
        raise ValueError(f"calibrate: data_t[0] = {float(t[0])!r}: the times must be > 0 [s] "
                         "(the misfit is in log time); drop the points at t <= 0")
    if np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0)) + 1
        raise ValueError(f"calibrate: data_t must be strictly increasing (data_t[{k}] = "
                         f"{float(t[k])!r} after {float(t[k - 1])!r}) [s]")
    if quantity not in SERIES:
        raise ValueError(f"quantity = {quantity!r} must be one of {', '.join(SERIES)}")
    if not np.any(y):
        raise ValueError("calibrate: every data value is 0: the data hold no information "
                         "to fit (a model at rest fits them with any parameter)")
    if quantity == "strain" and np.max(np.abs(y)) >= 1.0:
        raise ValueError(f"calibrate: the data reach |strain| = {np.max(np.abs(y)):.4g}, "
                         "beyond any sheet's (|ε0| < 1): curvature [1/m] given as strain? "
                         "Pass quantity='curvature', or the Measurement of read_measured")


@dataclass(frozen=True)
class _Coordinates:
    """The fitting coordinates z of bounded parameters: z = ln θ for a parameter with a
    positive lower bound, z = (θ − lo)/(hi − lo) ∈ [0, 1] for any other."""

    names: list
    lo: np.ndarray
    hi: np.ndarray

    @classmethod
    def from_bounds(cls, parameters: dict) -> _Coordinates:
        names = list(parameters)
        lo = np.array([float(parameters[k][0]) for k in names])
        hi = np.array([float(parameters[k][1]) for k in names])
        for k, a, b in zip(names, lo, hi, strict=True):
            if not a < b:
                raise ValueError(f"calibrate: parameters: {k!r} has bounds ({a:g}, {b:g}); "
                                 "give (lower, upper) with lower < upper")
        return cls(names, lo, hi)

    def check_valid(self, scene) -> None:
        """``ValueError`` naming the bound if a bound is not a valid value of its
        parameter in ``scene`` (the fit may reach it)."""
        for name, lo, hi in zip(self.names, self.lo, self.hi, strict=True):
            for side, value in (("lower", lo), ("upper", hi)):
                try:
                    apply_path(scene, name, float(value))
                except ParameterPathError as err:
                    raise ValueError(f"calibrate: parameters: {err}") from None
                except ValueError as err:
                    raise ValueError(f"calibrate: the {side} bound of {name} ({value:g}) is "
                                     f"not a valid value: {err}") from None

    def bound(self, name: str, side: str) -> float:
        k = self.names.index(name)
        return float(self.lo[k] if side == "lower" else self.hi[k])

    def at_bound(self, z) -> dict:
        """Name → "lower"/"upper" of the parameters within 1e-6 of the span of a bound
        (in the fitting coordinates z; trf keeps its iterates strictly inside)."""
        z_lo, z_hi = self.to_z(self.lo), self.to_z(self.hi)
        tol = 1e-6 * (z_hi - z_lo)
        out = {}
        for k, name in enumerate(self.names):
            if z[k] <= z_lo[k] + tol[k]:
                out[name] = "lower"
            elif z[k] >= z_hi[k] - tol[k]:
                out[name] = "upper"
        return out

    @property
    def is_log(self) -> np.ndarray:
        return self.lo > 0

    def to_z(self, theta):
        is_log, lo, hi = self.is_log, self.lo, self.hi
        return np.where(is_log, np.log(np.where(is_log, theta, 1.0)), (theta - lo) / (hi - lo))

    def from_z(self, z):
        return np.where(self.is_log, np.exp(z), self.lo + z * (self.hi - self.lo))

    def std(self, theta, sd_z):
        """σ of θ from σ of z (linearised: a log parameter's σ is θ σ_ln θ)."""
        return np.where(self.is_log, theta * sd_z, sd_z * (self.hi - self.lo))


class _Simulations:
    """The model curve and Solution at fitting coordinates z, each simulated once (the
    forward differences and the final evaluation at the optimum reuse them)."""

    def __init__(self, scene, t: np.ndarray, quantity: str, coords: _Coordinates,
                 settings: dict):
        self.scene, self.t, self.quantity, self.coords = scene, t, quantity, coords
        self.settings = settings   # mesh, solver, options of simulate
        self.cache = {}

    def __call__(self, z):
        key = tuple(np.round(z, 14))
        if key not in self.cache:
            values = dict(zip(self.coords.names, self.coords.from_z(z).tolist(), strict=True))
            try:
                self.cache[key] = model_curve(with_parameters(self.scene, values), self.t,
                                              self.quantity, **self.settings)
            except SolverError as err:
                raise RuntimeError(f"calibrate: the simulation failed at {values}: {err}") from err
        return self.cache[key]


def _starting_values(scene, coords: _Coordinates, initial: dict | None) -> list[float]:
    """The starting θ: ``initial``'s value (within the bounds), else the scene's current
    value, else the geometric (log parameter) or arithmetic mean of the bounds."""
    lo, hi, is_log = coords.lo, coords.hi, coords.is_log
    initial = dict(initial or {})
    unknown = [k for k in initial if k not in coords.names]
    if unknown:
        raise ValueError(f"calibrate: initial names {', '.join(unknown)}, which "
                         f"{'is' if len(unknown) == 1 else 'are'} not fitted; the fitted "
                         f"parameters are {', '.join(coords.names)}")
    theta0 = []
    for k, name in enumerate(coords.names):
        if name in initial:
            try:
                v = float(initial[name])
            except (TypeError, ValueError):
                raise ValueError(f"calibrate: initial[{name!r}] = {initial[name]!r} is not a "
                                 "number") from None
            if not lo[k] <= v <= hi[k]:
                raise ValueError(f"calibrate: initial[{name!r}] = {v:g} is outside its bounds "
                                 f"[{lo[k]:g}, {hi[k]:g}]")
        else:
            v = _current(scene, name)
            if not (v is not None and lo[k] <= v <= hi[k]):
                v = math.sqrt(lo[k] * hi[k]) if is_log[k] else 0.5 * (lo[k] + hi[k])
        theta0.append(min(max(v, lo[k]), hi[k]))
    return theta0


def _residual_weights(t: np.ndarray, log_time: bool) -> np.ndarray:
    """√(share of ln t) (trapezoid weights of ln t, mean 1), or ones."""
    if log_time:   # len(t) >= 2 (checked by _check_data)
        w = log_time_weights(t)
        return np.sqrt(w / w.mean())
    return np.ones(len(t))


def _uncertainty(res, n_data: int) -> tuple[np.ndarray, np.ndarray]:
    """σ of the fitting coordinates and their correlation matrix from the Jacobian J of
    the least-squares result ``res``: cov = s² (JᵀJ)⁻¹, s² = Σr²/(m − p)."""
    jac = res.jac
    p = jac.shape[1]
    s2 = 2.0 * res.cost / max(n_data - p, 1)
    try:
        cov = np.linalg.inv(jac.T @ jac) * s2
    except np.linalg.LinAlgError:
        cov = np.full((p, p), np.nan)
    sd_z = np.sqrt(np.abs(np.diag(cov)))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(sd_z, sd_z)
    return sd_z, corr


def _current(scene, name):
    """The scene's current value of the parameter ``name`` (None if it is not a number)."""
    try:
        value = read_path(scene, name)
    except ValueError:
        return None
    return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) \
        else None
