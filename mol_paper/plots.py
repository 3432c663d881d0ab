"""Figures of the thesis' types 6.1–6.4 (saturation profiles and mean saturations)."""

from __future__ import annotations

import numpy as np

__all__ = ["plot_profiles", "plot_mean_saturations", "plot_capillary_pressure", "overview"]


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
