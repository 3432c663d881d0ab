"""Figures of the thesis' types 6.1–6.10: saturation profiles and mean saturations
(6.1–6.4, 6.6–6.8), mean strain (6.5), curvature and the hygro-expansive strain at
maximum curl (6.9–6.10); parameter studies (6.11: a quantity vs each varied parameter;
6.12: strain vs log time per liquid) and measured data over model curves.

Every function draws on ``ax`` (``axes`` for plot_sweep; a new figure if None) and saves
the figure to ``path`` if given (any format matplotlib writes, by the suffix); the
``plot_*`` functions return the Axes, the composed figures (:func:`compose`,
:func:`overview`, :func:`summary`, :func:`wicking_summary`, :func:`plot_sweep`) the
Figure. A panel of a sheet (profiles through the thickness, strain, curvature, the
hygro-expansive strain) refuses a strip's solution, and the strip's profile a sheet's,
with a ``ValueError`` naming the panel to use."""

from __future__ import annotations

import numpy as np

from .analysis.quantities import REGISTRY

__all__ = ["save_transport_figures", "plot_profiles", "plot_mean_saturations",
           "plot_capillary_pressure", "overview",
           "plot_strain", "plot_curvature", "plot_hygro_strain_profile", "summary",
           "plot_strip_profiles", "plot_wetted_length", "plot_uptake", "wicking_summary",
           "plot_sweep", "plot_strain_by_liquid", "plot_measured"]


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots()
    return ax


def _saved(ax, path):
    """``ax``, its figure saved to ``path`` first if given (any suffix matplotlib writes)."""
    if path is not None:
        ax.figure.savefig(path, dpi=110)
    return ax


def _nearest(sol, times):
    return [int(np.argmin(np.abs(sol.t - t))) for t in times]


def _profile_outputs(sol, times) -> tuple[list[int], list[float]]:
    """Outputs to draw profiles at: the output nearest each requested time within the
    run, each once, and always the final output; and the requested times beyond the
    run's end (not drawn, but said so)."""
    times = [float(t) for t in np.atleast_1d(times)]
    t_end = float(sol.t[-1])
    beyond = [t for t in times if t > t_end * (1 + 1e-9)]
    picked = sorted(set(_nearest(sol, [t for t in times if t <= t_end * (1 + 1e-9)]))
                    | {len(sol.t) - 1})
    return picked, beyond


def _profile_label(sol, k) -> str:
    return f"t = {sol.t[k]:.3g} s" + (" (final)" if k == len(sol.t) - 1 else "")


def _beyond_note(sol, beyond) -> list[str]:
    if not beyond:
        return []
    listed = ", ".join(f"{t:g}" for t in beyond)
    return [f"not reached (the run ends at {sol.t[-1]:.3g} s): t = {listed} s"]


def _notes(ax, notes) -> None:
    """Caveats of a panel as its (small, grey) title: above the data, never over it."""
    if notes:
        ax.set_title("\n".join(notes), fontsize="x-small", color="0.3")


def _on(sol, domain: str, name: str, instead: str) -> None:
    """Refuse a panel drawn for another kind of scene (a sheet's thickness, a strip's
    length) instead of drawing mislabelled or empty axes."""
    if sol.scene.domain != domain:
        raise ValueError(f"{name} draws a {domain}'s solution; this one is of a "
                         f"{type(sol.scene).__name__} (use {instead})")


def plot_profiles(sol, times, ax=None, fibers: bool = True, *, path=None):
    """Pore (solid) and fiber (dashed) saturation through the thickness at ``times`` [s].

    Each time is drawn at the nearest output; the final output is always drawn
    (labelled "final"); requested times after the end of the run are listed on the
    axes as not reached. Like every function here, the figure is saved to ``path`` if
    given; the Axes are returned.
    """
    _on(sol, "sheet", "plot_profiles", "plot_strip_profiles")
    return _saved(_saturation_profiles(_axes(ax), sol, times, fibers, sol.z * 1e6, "z [µm]"),
                  path)


def _saturation_profiles(ax, sol, times, fibers, coordinate, xlabel):
    """Pore (solid) and fiber (dashed, where there are fibers) saturation against
    ``coordinate`` at the outputs nearest ``times``; the times not reached as a note."""
    picked, beyond = _profile_outputs(sol, times)
    for k in picked:
        line, = ax.plot(coordinate, sol.pore_saturation[k], label=_profile_label(sol, k))
        if fibers and np.isfinite(sol.fiber_saturation[k]).any():
            ax.plot(coordinate, sol.fiber_saturation[k], "--", color=line.get_color())
    _notes(ax, _beyond_note(sol, beyond))
    ax.set_xlabel(xlabel)
    ax.set_ylabel("saturation [-] (pores solid, fibers dashed)")
    ax.legend(fontsize="small")
    return ax


def _strip_times(sol, times):
    """Profile times along a strip: given, or 1/64, 1/16, 1/4 of the run and its end."""
    return tuple(sol.t[-1] * f for f in (1 / 64, 1 / 16, 1 / 4)) if times is None else times


def plot_strip_profiles(sol, times=None, ax=None, fibers: bool = True, *, path=None):
    """Pore (solid) and fiber (dashed) saturation along a wicking strip at ``times`` [s]
    (default: 1/64, 1/16 and 1/4 of the run, and its end), x from the wetted end [mm];
    saved to ``path`` if given."""
    _on(sol, "strip", "plot_strip_profiles", "plot_profiles")
    return _saved(_saturation_profiles(_axes(ax), sol, _strip_times(sol, times), fibers,
                                       sol.x * 1e3, "x from the wetted end [mm]"), path)


def plot_wetted_length(sol, level: float | None = None, ax=None, label: str | None = None,
                       *, path=None):
    """Wetted length (position of the front at ``level``, :meth:`Solution.front_position`;
    default the scene's ``front_level``) [mm] vs √t [√s]: a straight line while
    capillarity alone drives the uptake, bending over as gravity or the far end holds it
    back; the ``stop_at`` event is marked. Saved to ``path`` if given."""
    ax = _axes(ax)
    level = sol.scene.front_level if level is None else level
    ax.plot(np.sqrt(sol.t), sol.front_position(level) * 1e3,
            label=label or f"front at level {level:g}")
    if "front_reached" in sol.events:
        t = sol.events["front_reached"]
        ax.plot([np.sqrt(t)], [sol.front_position(level)[-1] * 1e3], "kx",
                label=f"front_reached, t = {t:.3g} s")
    ax.set_xlabel("√t [√s]")
    ax.set_ylabel("wetted length [mm]")
    ax.legend(fontsize="small")
    return _saved(ax, path)


def plot_uptake(sol, ax=None, label: str | None = None, *, path=None):
    """Uptake per unit cross-section [mm³/mm² = mm] vs √t [√s]; saved to ``path`` if given."""
    ax = _axes(ax)
    ax.plot(np.sqrt(sol.t), sol.absorbed_volume * 1e3, label=label)
    ax.set_xlabel("√t [√s]")
    ax.set_ylabel("uptake per cross-section [mm³/mm²]")
    if label:
        ax.legend(fontsize="small")
    return _saved(ax, path)


def wicking_summary(sol, path=None, times=None):
    """A wicking strip in three panels: profiles along it, wetted length and uptake vs
    √t; saved to ``path`` if given. Returns the figure."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    plot_strip_profiles(sol, times, axes[0])
    plot_wetted_length(sol, ax=axes[1])
    plot_uptake(sol, axes[2])
    sc = sol.scene
    fig.suptitle(f"Wicking: {sc.medium.name or 'medium'}, {sc.liquid.name or 'liquid'}, "
                 f"{sc.length * 1e3:g} mm at {sc.inclination_deg:g}°", fontsize="medium")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig


def plot_mean_saturations(sol, ax=None, *, path=None):
    """Mean pore saturation of each layer and mean fiber saturation vs log time; saved to
    ``path`` if given."""
    ax = _axes(ax)
    t = sol.t[1:]
    for layer in sorted(set(sol.layer)):
        ax.semilogx(t, sol.mean_pore_saturation(layer)[1:], label=f"pores, {layer}")
    ax.semilogx(t, sol.mean_fiber_saturation()[1:], "k--", label="fibers")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("mean saturation [-]")
    ax.legend(fontsize="small")
    return _saved(ax, path)


PC_FLOOR = 1.0   #: [Pa] lowest p_c a log axis shows; smaller values are drawn here


def plot_capillary_pressure(sol, times, ax=None, *, path=None):
    """Capillary pressure through the thickness at ``times`` [s], on a log axis.

    Outputs as :func:`plot_profiles`. p_c below :data:`PC_FLOOR` (1 Pa: p_c = 0 at a
    wetted face and in the saturated zone) is drawn at 1 Pa, and dry pores, where p_c
    is only known to be ≥ pc_max of the layer, are drawn at pc_max; both are said
    on the axes. Saved to ``path`` if given.
    """
    ax = _axes(ax)
    picked, beyond = _profile_outputs(sol, times)
    floored = False
    for k in picked:
        pc = sol.capillary_pressure[k]
        floored |= bool(np.any(pc < PC_FLOOR))
        ax.semilogy(sol.z * 1e6, np.maximum(pc, PC_FLOOR), label=_profile_label(sol, k))
    dry = sol.pore_saturation[picked] <= 0.0
    notes = []
    if floored:
        ax.axhline(PC_FLOOR, color="0.6", lw=0.8, ls=":")
        notes.append(f"p_c < {PC_FLOOR:g} Pa (0 at a wetted face) drawn at {PC_FLOOR:g} Pa")
    if np.any(dry):
        notes.append("dry pores (S_p = 0): p_c ≥ pc_max, drawn at pc_max")
    _notes(ax, notes + _beyond_note(sol, beyond))
    ax.set_xlabel("z [µm]")
    ax.set_ylabel("p_c [Pa]")
    ax.legend(fontsize="small", loc="center")
    return _saved(ax, path)


def _plot_vs_log_time(sol, values, ax, label, ylabel):
    """``values`` of ``sol`` vs log time (t = 0 left out)."""
    ax = _axes(ax)
    k = sol.t > 0
    ax.semilogx(sol.t[k], values[k], label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    if label is not None:
        ax.legend(fontsize="small")
    return ax


#: axis labels of the scalar series
_YLABEL = {"strain": "mean strain ε0 [-]", "curvature": "curvature κ [1/m]"}


def plot_strain(sol, ax=None, label: str | None = None, *, path=None):
    """Mean strain ε0 vs log time (figure type 6.5); t = 0 is left out; saved to ``path``
    if given."""
    _on(sol, "sheet", "plot_strain", "plot_wetted_length or plot_uptake: a strip does not swell")
    return _saved(_plot_vs_log_time(sol, sol.strain, ax, label, _YLABEL["strain"]), path)


def plot_curvature(sol, ax=None, label: str | None = None, *, path=None):
    """Curvature κ vs log time (figure type 6.9a); κ < 0 is a downward curl (swollen top).
    A mirror-symmetric scene does not curl (κ = 0 exactly); the panel says so. Saved to
    ``path`` if given."""
    _on(sol, "sheet", "plot_curvature", "plot_wetted_length or plot_uptake: a strip does not curl")
    ax = _plot_vs_log_time(sol, sol.curvature, ax, label, _YLABEL["curvature"])
    ax.axhline(0.0, color="0.7", lw=0.8)
    if sol.scene.is_mirror_symmetric:
        ax.text(0.5, 0.62, "κ = 0: mirror-symmetric scene (no curl)", transform=ax.transAxes,
                ha="center", color="0.3")
    return _saved(ax, path)


def plot_hygro_strain_profile(sol, ax=None, time: float | None = None, *, path=None):
    """Hygro-expansive strain ε_h through the thickness (figure type 6.10b).

    At the output time of maximum |κ|, or at the output nearest ``time`` [s].
    Layer interfaces are marked by thin vertical lines. Saved to ``path`` if given.
    """
    _on(sol, "sheet", "plot_hygro_strain_profile", "plot_strip_profiles: a strip does not swell")
    ax = _axes(ax)
    k = int(np.argmax(np.abs(sol.curvature))) if time is None else _nearest(sol, [time])[0]
    label = f"t = {sol.t[k]:.3g} s, κ = {sol.curvature[k]:.3g} 1/m"
    if time is None and k == len(sol.t) - 1 and len(sol.t) > 1:
        label += "\n(largest |κ| at the last output: it may still grow)"
    ax.plot(sol.z * 1e6, sol.hygro_strain[k], label=label)
    coating = sol.layer == "coating"
    if np.any(coating):
        # each coating is a run of consecutive positions
        edges = np.flatnonzero(np.diff(np.concatenate([[0], coating.astype(int), [0]])))
        for n, (i, j) in enumerate(zip(edges[::2], edges[1::2], strict=True)):
            ax.axvspan(sol.z[i] * 1e6, sol.z[j - 1] * 1e6, color="0.9", zorder=0,
                       label="coating (does not swell)" if n == 0 else None)
    for z in sol.z[1:][np.diff(sol.z) == 0.0]:
        ax.axvline(z * 1e6, color="0.7", lw=0.8)
    ax.set_xlabel("z [µm]")
    ax.set_ylabel("hygro-expansive strain ε_h [-]")
    # the dry side is where the curve is low: a swollen top (κ < 0) leaves the left free
    ax.legend(fontsize="small", loc="upper left" if sol.curvature[k] <= 0 else "upper right")
    return _saved(ax, path)


#: The panels :func:`compose` draws, by name: ``(solution, times, ax)`` → the Axes.
PANELS = {
    "profiles": lambda sol, times, ax: plot_profiles(sol, times, ax),
    "means": lambda sol, times, ax: plot_mean_saturations(sol, ax),
    "pressure": lambda sol, times, ax: plot_capillary_pressure(sol, times, ax),
    "strain": lambda sol, times, ax: plot_strain(sol, ax),
    "curvature": lambda sol, times, ax: plot_curvature(sol, ax),
}
DEFAULT_TIMES = (1e-3, 1e-2, 0.1, 1.0)   #: profile times of the composed figures [s]


def compose(sol, panels, *, times=DEFAULT_TIMES, shape=None, figsize=None, title=None,
            adjust=None, path=None, dpi: int = 110):
    """One figure of named panels (:data:`PANELS`) of a solution: the composer behind
    :func:`overview`, :func:`summary` and :func:`save_transport_figures`.

    Parameters
    ----------
    sol : Solution
    panels : sequence of str
        Panel names, filled row by row into ``shape`` (default one row).
    times : sequence of float
        Profile times [s] of the profile and pressure panels.
    shape, figsize : tuple, optional
        Rows × columns, and the figure size [in].
    title : str, optional
        A title over the panels.
    adjust : dict, optional
        ``Figure.subplots_adjust`` arguments (default: ``tight_layout``).
    path : path, optional
        Save the figure there (at ``dpi``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    unknown = [p for p in panels if p not in PANELS]
    if unknown:
        raise ValueError(f"panels {unknown} are not among {', '.join(PANELS)}")
    fig, axes = plt.subplots(*(shape or (1, len(panels))), figsize=figsize, squeeze=False)
    for name, ax in zip(panels, axes.flat, strict=True):
        PANELS[name](sol, times, ax)
    if title is not None:
        fig.suptitle(title, fontsize="medium")
    if adjust is None:
        fig.tight_layout()
    else:
        fig.subplots_adjust(**adjust)
    if path is not None:
        fig.savefig(path, dpi=dpi)
    return fig


def save_transport_figures(sol, times, profiles_path, means_path, title: str) -> None:
    """Two figures of a run: saturation profiles at ``times`` (types 6.1/6.3/6.6/6.8), and
    mean saturations vs log time beside p_c profiles (6.2/6.4/6.7/6.9)."""
    import matplotlib.pyplot as plt
    plt.close(compose(sol, ["profiles"], times=times, figsize=(6, 4),
                      title=f"{title}: saturation profiles", adjust=dict(top=0.85),
                      path=profiles_path, dpi=100))
    plt.close(compose(sol, ["means", "pressure"], times=times, figsize=(11, 4),
                      title=f"{title}: mean saturations and capillary pressure",
                      adjust=dict(wspace=0.3, bottom=0.14, top=0.83), path=means_path,
                      dpi=100))


def overview(sol, path=None, times=DEFAULT_TIMES):
    """A three-panel figure (profiles, means, p_c); saved to ``path`` if given."""
    return compose(sol, ["profiles", "means", "pressure"], times=times, figsize=(15, 4.2),
                   path=path)


def summary(sol, path=None, times=DEFAULT_TIMES):
    """A 2×2 figure: profiles, mean saturations, strain and curvature; saved to ``path``.
    A wicking strip: :func:`wicking_summary` (its own profile times)."""
    if sol.scene.domain == "strip":
        return wicking_summary(sol, path)
    return compose(sol, ["profiles", "means", "strain", "curvature"], times=times,
                   shape=(2, 2), figsize=(11, 8), title=_scene_title(sol.scene), path=path)


def _scene_title(scene) -> str:
    sheet = scene.sheet
    coat = "" if sheet.coated_sides == "none" else f", coated {sheet.coated_sides}"
    return (f"{type(scene).__name__}: {sheet.paper.name or 'paper'}{coat}, "
            f"{scene.liquid.name or 'liquid'}")


def _numeric(values) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def _unique(values) -> list:
    """``values`` without repeats, in the order of first appearance."""
    out = []
    for v in values:
        if v not in out:
            out.append(v)
    return out


def plot_sweep(result, quantity: str = "t_penetration", parameters=None, axes=None,
               path=None, scale: dict | None = None):
    """A quantity vs each varied parameter (figure type 6.11), one panel per parameter.

    In a panel the other parameters are held: one line per combination of their
    values (labelled), in the order of the study's grid and with a colour fixed by
    that order, so that a failed case changes neither. A failed case is drawn as a
    red × on the lower edge of its panel ("failed" in the legend); a case that ran but
    has no value of the quantity (nan: e.g. the liquid did not reach the paper by
    t_end) as a grey ▽ on the upper edge ("not reached"). A numeric parameter is an
    axis in its field's unit (lengths ``*.thickness``, ``*.r_min``, ``*.r_max`` in µm
    by default; ``scale`` maps a parameter to another factor); a parameter whose
    values are presets or other
    labels (``liquid``, ``paper``, ``sheet.coated_sides``) is a categorical axis
    with their names. Returns the figure. ``quantity`` (default ``t_penetration``)
    must be one the study computed (``result.quantities``; ``ValueError`` naming
    them otherwise).
    """
    import matplotlib.pyplot as plt

    params = list(parameters or result.parameters)
    rows = [r.row() for r in result.records]
    if not rows:
        raise ValueError("plot_sweep: the study has no cases")
    unknown = [p for p in params if p not in result.parameters]
    if unknown:
        raise ValueError(f"plot_sweep: parameters {unknown} were not varied; the study "
                         f"varied {list(result.parameters)}")
    if quantity not in result.quantities:   # its cases would all read "not reached"
        raise ValueError(f"plot_sweep: the study did not compute {quantity!r}; its "
                         f"quantities are {list(result.quantities)} (give one as quantity)")
    scale = dict(scale or {})
    for p in params:
        if _short(p) in _LENGTHS:
            scale.setdefault(p, 1e6)
    if axes is None:
        fig, axes = plt.subplots(1, len(params), figsize=(4.6 * len(params), 3.8),
                                 squeeze=False)
        axes = axes[0]
    else:
        axes = np.atleast_1d(axes)
        fig = axes[0].figure
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, p in zip(axes, params, strict=False):
        _sweep_panel(ax, result, rows, p, quantity, scale.get(p, 1.0), colours)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig


def _sweep_panel(ax, result, rows: list[dict], p: str, quantity: str, factor: float,
                 colours: list) -> None:
    """One panel of :func:`plot_sweep`: ``quantity`` vs the parameter ``p`` (numeric
    values times ``factor``), one line per combination of the other parameters."""
    from matplotlib.transforms import blended_transform_factory

    from .studies.paths import parameter_unit
    others = [o for o in result.parameters if o != p]
    numeric = _numeric([row[p] for row in rows])
    categories = None if numeric else _unique(str(row[p]) for row in rows)
    f = factor if numeric else 1.0
    # every combination of the other parameters, in grid order (failed ones too)
    keys = _unique(tuple(row[o] for o in others) for row in rows)
    failed_x, nan_x = [], []
    for n, key in enumerate(keys):
        pts = []
        for rec, row in zip(result.records, rows, strict=True):
            if tuple(row[o] for o in others) != key:
                continue
            x = row[p] * f if numeric else categories.index(str(row[p]))
            y = rec.quantities.get(quantity, np.nan)
            if rec.ok and np.isfinite(y):
                pts.append((x, y))
            elif rec.ok:
                nan_x.append(x)
            else:
                failed_x.append(x)
        label = ", ".join(_legend(o, v) for o, v in zip(others, key, strict=True))
        if pts:
            pts.sort()
            x, y = np.array(pts).T
        else:
            x = y = np.array([])
        # categories are not a continuum: markers joined by a faint dotted guide
        ax.plot(x, y, "o-" if numeric else "o:", color=colours[n % len(colours)],
                label=label or None)
    edge = blended_transform_factory(ax.transData, ax.transAxes)
    if failed_x:
        ax.plot(failed_x, np.full(len(failed_x), 0.03), "x", color="tab:red", ms=9,
                mew=2, transform=edge, clip_on=False,
                label=f"failed ({len(failed_x)}, no value)")
    if nan_x:
        ax.plot(nan_x, np.full(len(nan_x), 0.97), "v", color="tab:gray", ms=7,
                transform=edge, clip_on=False,
                label=f"ran, {quantity} not reached ({len(nan_x)})")
    if numeric:
        unit = "µm" if f == 1e6 else parameter_unit(p) if f == 1.0 else f"×{1 / f:g}"
        ax.set_xlabel(f"{p} [{unit}]" if unit else p)
    else:
        ax.set_xticks(range(len(categories)), categories)
        ax.set_xlim(-0.5, len(categories) - 0.5)
        ax.set_xlabel(p)
    ax.set_ylabel(f"{quantity} [{REGISTRY[quantity].unit}]" if quantity in REGISTRY
                  else quantity)
    if len(keys) > 1 or failed_x or nan_x:
        ax.legend(fontsize="x-small")


_LENGTHS = ("thickness", "r_min", "r_max")   #: parameters shown in µm


def _short(path: str) -> str:
    return path.split(".")[-1]


def _legend(path: str, value) -> str:
    if _short(path) in _LENGTHS and isinstance(value, float):
        return f"{_short(path)} = {value * 1e6:.3g} µm"
    from .studies.paths import parameter_unit
    unit = parameter_unit(path) if isinstance(value, (int, float)) else ""
    unit = "" if unit in ("", "-") else ("°" if unit == "°" else f" {unit}")
    return f"{_short(path)} = {_fmt(value)}{unit}"


def _fmt(v) -> str:
    return f"{v:.3g}" if isinstance(v, float) else str(v)


def plot_strain_by_liquid(solutions, ax=None, labels=None, path=None):
    """Mean strain vs log time, one curve per liquid (figure type 6.12).

    ``solutions``: a SweepResult run with ``keep_solutions=True``, a dict
    ``{label: Solution}``, or a list of solutions (labelled by their liquid's name).
    """
    if hasattr(solutions, "records"):
        sols = [r.solution for r in solutions.records if r.ok and r.solution is not None]
        if not sols:
            raise ValueError("plot_strain_by_liquid: the study kept no solutions; run it "
                             "with keep_solutions=True")
    elif isinstance(solutions, dict):
        labels, sols = list(solutions), list(solutions.values())
    else:
        sols = list(solutions)
    if labels is None:
        labels = [s.scene.liquid.name or f"liquid {i}" for i, s in enumerate(sols)]
    ax = _axes(ax)
    for sol, label in zip(sols, labels, strict=True):
        plot_strain(sol, ax, label=label)
    return _saved(ax, path)


def plot_measured(model, measured, ax=None, path=None):
    """Measured data (markers) over model curves (lines) vs log time.

    ``model``: a Solution or ``{label: Solution}``; ``measured``: a
    :class:`mol_paper.analysis.measured.Measurement` (strain or curvature; a measured curl
    deflection is compared as curvature). The legend gives each curve's RMS misfit
    (:func:`mol_paper.misfit`); where a model does not cover the measured times the
    misfit is of the times it covers and the legend says which.
    """
    from .analysis.measured import misfit, misfit_span
    ax = _axes(ax)
    models = model if isinstance(model, dict) else {"model": model}
    q = measured.quantity
    for label, sol in models.items():
        lo, hi = misfit_span(sol, measured)
        whole = lo == measured.t[0] and hi == measured.t[-1]
        score = misfit(sol, measured, t_range=None if whole else (lo, hi))
        span = "" if whole else f" over {lo:.3g}–{hi:.3g} s only"
        unit = " 1/m" if q == "curvature" else ""
        _plot_vs_log_time(sol, getattr(sol, q), ax,
                          f"{label} (RMS misfit {score:.3g}{unit}{span})", _YLABEL[q])
    ax.semilogx(measured.t, measured.values, "ko", ms=3.5, mfc="none",
                label=measured.name or "measured")
    ax.legend(fontsize="small")
    return _saved(ax, path)
