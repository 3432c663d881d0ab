"""The wicking strip's anchors from outside this code, on the set-ups of the slow tests of
tests/test_wicking.py (which hold each within its tolerance), at 200 and, where the
table shows it, 800 uniform nodes: sorptivity against ``fronts`` for the three laws (dry,
from a residual saturation, from a moist start), the inlet flux, Washburn with gravity,
Lucas–Washburn, the hydrostatic profile, HF135 against ``fronts.D.van_genuchten`` and
HYDRUS-1D's 1INFILTR (docs/wicking.md, "Anchors").

    python benchmarks/wicking_anchors.py   # → benchmarks/results/wicking_anchors.csv

One row per compared number: ``anchor`` (the table row), ``nodes``, ``point`` (which
time, height or law), ``ours``, ``reference`` and ``diff`` (ours/reference − 1, or for the
hydrostatic profile the largest absolute error), and ``mass_balance`` (the run's largest
|mass balance error| / uptake).
"""

from __future__ import annotations

import dataclasses
import math
import runpy
import sys
from pathlib import Path

import numpy as np
from _results import RESULTS, write_csv  # benchmarks/_results.py (this folder is on sys.path)
from scipy.optimize import brentq

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.fitting import with_fitted_law
from mol_paper.problem.scenes import GRAVITY
from mol_paper.transport.stack import LayerStack

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
import test_wicking as tw  # noqa: E402  (the tests' set-ups and the fronts reference)

LAWS = {"linear": None, "Brooks–Corey": mp.BrooksCorey, "van Genuchten": mp.VanGenuchten}
EXAMPLE = runpy.run_path(str(ROOT / "examples" / "wicking.py"), run_name="example")


def _uniform(n: int) -> mp.Mesh:
    return mp.Mesh(n, grading=0.0)


def _balance(sol) -> float:
    return float(np.abs(sol.mass_balance_error).max() / sol.absorbed_volume[-1])


def _row(anchor, nodes, point, ours, reference, sol, diff=None) -> dict:
    return dict(anchor=anchor, nodes=nodes, point=point, ours=ours, reference=reference,
                diff=ours / reference - 1.0 if diff is None else diff,
                mass_balance=_balance(sol))


def sorptivity(anchor: str, residual: float | None, initial: float) -> list[dict]:
    """The three laws' sorptivity against fronts (and the inlet flux against S/(2√t))."""
    rows = []
    for name, law in LAWS.items():
        medium = with_fitted_law(tw.NO_FIBERS, law)
        if residual is not None:
            medium = dataclasses.replace(medium, residual_saturation=residual)
        reference, _ = tw.fronts_sorptivity(medium, P.DW, initial)
        t_end = 20.0
        length = 3.0 * reference * math.sqrt(t_end) / (medium.porosity * (1.0 - initial))
        start = dict(initial=mp.InitialState(pore_saturation=initial)) if initial else {}
        scene = mp.Wicking(medium, P.DW, length, **start)
        for n in (200, 800):
            sol = mp.simulate(scene, t_end, mesh=_uniform(n),
                              t_eval=np.linspace(0.0, t_end, 41))
            rows.append(_row(anchor, n, name, tw.fitted_sorptivity(sol), reference, sol))
            if residual is None:
                rows.append(_row("inlet flux", n, name, float(sol.inlet_flux[-1]),
                                 0.5 * reference / math.sqrt(t_end), sol))
            print(rows[-1], flush=True)
    return rows


def washburn() -> list[dict]:
    """Rise with gravity at 0.2…0.8 of the Jurin height, and the horizontal law."""
    medium, liquid = tw.single_radius(), P.DW
    p_f, k_s = tw.front_pressure(medium, liquid)
    rho_g = liquid.density * GRAVITY
    h_eq = p_f / rho_g
    tau = liquid.viscosity * medium.porosity / (k_s * rho_g)
    heights = np.array([0.2, 0.4, 0.6, 0.8]) * h_eq
    times = tau * (-heights - h_eq * np.log1p(-heights / h_eq))
    tight = mp.IDA(rtol=1e-6, atol=1e-9)
    sol = mp.simulate(mp.Wicking(medium, liquid, 1.0, 90.0), times[-1],
                      t_eval=np.concatenate([[0.0], times]), mesh=_uniform(200), solver=tight)
    rows = []
    for k, h in enumerate(heights, 1):
        rows.append(_row("Washburn rise", 200, f"{h / h_eq:.1f} h_eq",
                         float(sol.absorbed_volume[k] / medium.porosity), float(h), sol))
        rows.append(_row("Washburn front", 200, f"{h / h_eq:.1f} h_eq",
                         float(sol.front_position()[k]), float(h), sol))
    rows.append(_row("Jurin height", 200, "h_eq", float(h_eq), float(h_eq), sol))
    t = np.array([10.0, 40.0, 160.0])
    sol = mp.simulate(mp.Wicking(medium, liquid, 1.0), t[-1],
                      t_eval=np.concatenate([[0.0], t]), mesh=_uniform(200), solver=tight)
    h = np.sqrt(2.0 * k_s * p_f * t / (liquid.viscosity * medium.porosity))
    for k, (tk, hk) in enumerate(zip(t, h, strict=True), 1):
        rows.append(_row("Lucas–Washburn uptake", 200, f"{tk:g} s",
                         float(sol.absorbed_volume[k] / medium.porosity), float(hk), sol))
        rows.append(_row("Lucas–Washburn front", 200, f"{tk:g} s",
                         float(sol.front_position()[k]), float(hk), sol))
    return rows


def hydrostatic() -> list[dict]:
    """A vertical strip after 10⁷ s against p_c = ρ g x."""
    medium = dataclasses.replace(tw.single_radius(spread=0.5), c_perm=1.0)
    liquid = P.DW
    law = tw.law_of(medium, liquid)
    scene = mp.Wicking(medium, liquid, min(1.0, 1.2 * law.pc_max / (liquid.density * GRAVITY)),
                       90.0)
    sol = mp.simulate(scene, 1e7, mesh=_uniform(100))
    hydro = liquid.density * GRAVITY * sol.x
    wet = sol.pore_saturation[-1] > 0
    p_err = float(np.abs(sol.capillary_pressure[-1][wet] - hydro[wet]).max() / law.pc_max)
    model = LayerStack.of(scene).layers[0].retention
    expected = np.minimum(model.saturation_at_pressure(hydro)[0], 1.0)
    s_err = float(np.abs(sol.pore_saturation[-1] - expected).max())
    return [_row("hydrostatic", 100, "p_c / pc_max", p_err, 0.0, sol, diff=p_err),
            _row("hydrostatic", 100, "S_p", s_err, 0.0, sol, diff=s_err)]


def hf135() -> list[dict]:
    """HF135 to 4 cm against fronts' van Genuchten, from θ_r and from Buser's θ_i."""
    import fronts
    p = EXAMPLE["HF135"]
    medium, water = EXAMPLE["hf135_medium"](), EXAMPLE["WATER"]
    span = p["theta_s"] - p["theta_r"]
    rows = []
    for name, theta_0, s_p0 in (("from θ_r", p["theta_r"] + 1e-4 * span,
                                 medium.residual_saturation),
                                ("from θ_i", p["theta_i"], p["theta_i"] / p["theta_s"])):
        with np.errstate(under="ignore"):
            d = fronts.D.van_genuchten(n=p["n"], alpha=p["alpha_head"], k=p["k"],
                                       theta_range=(p["theta_r"], p["theta_s"]))
            sim = fronts.solve(d, i=theta_0, b=p["theta_s"] - 1e-7)
            # level 0.5: S_e = 0.5 from θ_r; θ half-way from θ_i to θ_s from θ_i
            half = (p["theta_r"] + 0.5 * span if name == "from θ_r"
                    else p["theta_i"] + 0.5 * (p["theta_s"] - p["theta_i"]))
            o = brentq(lambda o, sim=sim, half=half: sim(o=o) - half, 1e-9, 0.999999 * sim.oi)
        t_fronts = (0.04 / o) ** 2
        scene = mp.Wicking(medium, water, 0.05, stop_at=0.04,
                           initial=mp.InitialState(pore_saturation=s_p0))
        for n in ((200,) if name == "from θ_r" else (200, 800)):
            sol = mp.simulate(scene, 1e3, mesh=_uniform(n))
            rows.append(_row(f"HF135 {name}", n, "t at 4 cm",
                             float(sol.events["front_reached"]), t_fronts, sol))
            print(rows[-1], flush=True)
    return rows


def hydrus() -> list[dict]:
    """HYDRUS-1D's 1INFILTR turned horizontal: sorptivity and front against Hydrus."""
    h = tw.HYDRUS_1INFILTR
    t_end = 900.0
    sol = mp.simulate(tw.hydrus_1infiltr_scene(), t_end, t_eval=np.linspace(0.0, t_end, 31),
                      mesh=_uniform(200))
    per_sqrt_hour = 100.0 * math.sqrt(3600.0 / t_end)   # [m/√s at t_end] → [cm/√h]
    ours = {"2 q √t": 2.0 * sol.inlet_flux[-1] * t_end * per_sqrt_hour,
            "I/√t": sol.absorbed_volume[-1] * per_sqrt_hour}
    sqrt_t = np.sqrt(h["t_h"])
    theirs = {"2 q √t": 2.0 * h["flux"] * sqrt_t, "I/√t": h["uptake"] / sqrt_t}
    rows = []
    for reading, values in theirs.items():
        for t_h, value in zip(h["t_h"], values, strict=True):
            rows.append(_row("HYDRUS sorptivity", 200, f"{reading} at {t_h:g} h",
                             float(ours["2 q √t"]), float(value), sol))
    rows.append(_row("HYDRUS sorptivity, ours", 200, "I/√t", float(ours["I/√t"]),
                     float(ours["2 q √t"]), sol))
    front = sol.front_position(0.5)[-1] * per_sqrt_hour
    for t_h, value in zip(h["t_h"], h["front"] / sqrt_t, strict=True):
        rows.append(_row("HYDRUS front", 200, f"{t_h:g} h", float(front), float(value), sol))
    return rows


if __name__ == "__main__":
    out = (sorptivity("sorptivity", None, 0.0) + washburn() + hydrostatic() + hf135()
           + sorptivity("sorptivity S_r 0.2 from S_r", 0.2, 0.2)
           + sorptivity("sorptivity S_r 0.1 from 0.35", 0.1, 0.35) + hydrus())
    write_csv(RESULTS / "wicking_anchors.csv", out,
              first=("anchor", "nodes", "point", "ours", "reference", "diff", "mass_balance"))
