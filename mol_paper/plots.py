"""Figures of the thesis' types 6.1–6.10: saturation profiles and mean saturations
(6.1–6.4, 6.6–6.8), mean strain (6.5), curvature and the hygro-expansive strain at
maximum curl (6.9–6.10)."""

from __future__ import annotations

import numpy as np

__all__ = ["plot_profiles", "plot_mean_saturations", "plot_capillary_pressure", "overview",
           "plot_strain", "plot_curvature", "plot_hygro_strain_profile"]


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots()
    return ax


def _nearest(sol, times):
    return [int(np.argmin(np.abs(sol.t - t))) for t in times]


def plot_profiles(sol, times, ax=None, fibers: bool = True):
    """Pore (solid) and fiber (dashed) saturation through the thickness at ``times`` [s]."""
    ax = _axes(ax)
    for k in _nearest(sol, times):
        line, = ax.plot(sol.z * 1e6, sol.pore_saturation[k], label=f"t = {sol.t[k]:.3g} s")
        if fibers:
            ax.plot(sol.z * 1e6, sol.fiber_saturation[k], "--", color=line.get_color())
    ax.set_xlabel("z [µm]")
    ax.set_ylabel("saturation [-] (pores solid, fibers dashed)")
    ax.legend(fontsize="small")
    return ax


def plot_mean_saturations(sol, ax=None):
    """Mean pore saturation of each layer and mean fiber saturation vs log time."""
    ax = _axes(ax)
    t = sol.t[1:]
    for layer in sorted(set(sol.layer)):
        ax.semilogx(t, sol.mean_pore_saturation(layer)[1:], label=f"pores, {layer}")
    ax.semilogx(t, sol.mean_fiber_saturation()[1:], "k--", label="fibers")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("mean saturation [-]")
    ax.legend(fontsize="small")
    return ax


def plot_capillary_pressure(sol, times, ax=None):
    """Capillary pressure through the thickness at ``times`` [s]."""
    ax = _axes(ax)
    for k in _nearest(sol, times):
        ax.semilogy(sol.z * 1e6, np.maximum(sol.capillary_pressure[k], 1.0),
                    label=f"t = {sol.t[k]:.3g} s")
    ax.set_xlabel("z [µm]")
    ax.set_ylabel("p_c [Pa]")
    ax.legend(fontsize="small")
    return ax


def plot_strain(sol, ax=None, label: str | None = None):
    """Mean strain ε0 vs log time (figure type 6.5); t = 0 is left out."""
    ax = _axes(ax)
    k = sol.t > 0
    ax.semilogx(sol.t[k], sol.strain[k], label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("mean strain ε0 [-]")
    if label is not None:
        ax.legend(fontsize="small")
    return ax


def plot_curvature(sol, ax=None, label: str | None = None):
    """Curvature κ vs log time (figure type 6.9a); κ < 0 is a downward curl (swollen top)."""
    ax = _axes(ax)
    k = sol.t > 0
    ax.semilogx(sol.t[k], sol.curvature[k], label=label)
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("curvature κ [1/m]")
    if label is not None:
        ax.legend(fontsize="small")
    return ax


def plot_hygro_strain_profile(sol, ax=None, time: float | None = None):
    """Hygro-expansive strain ε_h through the thickness (figure type 6.10b).

    At the output time of maximum |κ|, or at the output nearest ``time`` [s].
    Layer interfaces are marked by thin vertical lines.
    """
    ax = _axes(ax)
    k = int(np.argmax(np.abs(sol.curvature))) if time is None else _nearest(sol, [time])[0]
    ax.plot(sol.z * 1e6, sol.hygro_strain[k],
            label=f"t = {sol.t[k]:.3g} s, κ = {sol.curvature[k]:.3g} 1/m")
    for z in sol.z[1:][np.diff(sol.z) == 0.0]:
        ax.axvline(z * 1e6, color="0.7", lw=0.8)
    ax.set_xlabel("z [µm]")
    ax.set_ylabel("hygro-expansive strain ε_h [-]")
    ax.legend(fontsize="small")
    return ax


def overview(sol, path=None, times=(1e-3, 1e-2, 0.1, 1.0)):
    """A three-panel figure (profiles, means, p_c); saved to ``path`` if given."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    plot_profiles(sol, times, axes[0])
    plot_mean_saturations(sol, axes[1])
    plot_capillary_pressure(sol, times, axes[2])
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig
