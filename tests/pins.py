"""Pinned quantities of interest of the main scenes, shared by ``tests/test_pins.py`` and
``benchmarks/sensitivity_audit.py``.

Scenes: immersion of plain and coated (both faces) MondiCF in demi water, the curl test
(ML4, 8.7 ml/m² on the top) of plain and top-coated MondiCF, each with the linear law and
with Brooks–Corey–Mualem, Brooks–Corey–Burdine and van Genuchten–Mualem fitted once to the
linear law of the presets (the fitted law parameters are then physical parameters of their
own, perturbed like any other by the audit); plus the fibers alone (a thin sheet whose
pores fill at once, against the closed form of eq. 2.18).

Every run uses :data:`MESH` and :data:`SOLVER`: a coarse mesh, so that the suite stays
quick, at a tolerance 1000× tighter than IDA's default, so that a pinned value is the
discrete solution on that mesh to ≤ 1.5e-6 of itself (measured against rtol 1e-9: see
:data:`TOL_TIME`, :data:`TOL_VALUE`). The mesh error of each pinned value (against four
times the nodes) is tabulated in ``docs/validation.md``; it is the same for the
unperturbed and perturbed runs, so a pin detects a change of the model, not of the mesh.
Other integrator settings (step control, error weights) change a pin by at most its
rtol-1e-7 error, 20–30× below its tolerance.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis.fitting import fit_to_linear
from mol_paper.analysis.quantities import penetration_time
from mol_paper.laws import fibers

MESH = mp.Mesh(40)
SOLVER = mp.IDA(rtol=1e-7, atol=1e-9)
DOSE = 8.7e-6
# Relative tolerances, from the floor of the pinned runs: the change of a pinned value
# from rtol 1e-7 to rtol 1e-9 on the same mesh (benchmarks/results/pins.csv), measured
# ≤ 1.5e-6 for the times to a level or an event (t_fiber_95 the largest) and ≤ 6e-8 for
# saturations, strains and curvatures at a fixed time; 20× and 30× that:
TOL_TIME = 3e-5
TOL_VALUE = 2e-6
#: "fibers alone" against the closed form: its pores take a finite time to fill
#: (c_perm finite), measured 3.3e-4 (t_fiber_50) and 1.4e-4 (t_fiber_90); 3× that
TOL_CLOSED_FORM = 1e-3
LAWS = ("linear", "brooks_corey", "brooks_corey_burdine", "van_genuchten")


@dataclass(frozen=True)
class Parameters:
    """The physical parameters every pinned scene is built from (the audit perturbs them)."""
    paper: mp.Medium = P.MONDI_CF
    coating: mp.Medium = P.COATING
    water: mp.Liquid = P.DW
    ink: mp.Liquid = P.ML4
    dose: float = DOSE
    #: law name → (paper law, coating law), fitted to the presets' linear law once
    laws: dict = field(default_factory=dict)


def fitted_laws() -> dict:
    """Brooks–Corey (Mualem and Burdine) and van Genuchten fitted to the presets' linear
    retention curves (paper and coating): law name → (paper law, coating law)."""
    out = {}
    for name, cls, perm in (("brooks_corey", mp.BrooksCorey, None),
                            ("brooks_corey_burdine", mp.BrooksCorey, "burdine"),
                            ("van_genuchten", mp.VanGenuchten, None)):
        pair = []
        for medium in (P.MONDI_CF, P.COATING):
            law = fit_to_linear(medium, cls).apply(medium).retention
            if perm is not None:
                law = dataclasses.replace(law, permeability=perm)
            pair.append(law)
        out[name] = tuple(pair)
    return out


BASE = Parameters(laws=fitted_laws())


def _media(p: Parameters, law: str):
    if law == "linear":
        return p.paper, p.coating
    paper_law, coating_law = p.laws[law]
    return (dataclasses.replace(p.paper, retention=paper_law),
            dataclasses.replace(p.coating, retention=coating_law))


def _times(t_end, first=1e-5, per_decade=700):
    n = int(per_decade * np.log10(t_end / first)) + 1
    return np.concatenate([[0.0], np.geomspace(first, t_end, n)])


# ---------------------------------------------------------------- scenes

def _plain_immersion(p, law):
    paper, _ = _media(p, law)
    return mp.Immersion(mp.Sheet(paper), p.water)


def _coated_immersion(p, law):
    paper, coating = _media(p, law)
    return mp.Immersion(mp.Sheet(paper, coating, "both"), p.water)


def _plain_curl(p, law):
    paper, _ = _media(p, law)
    return mp.CurlTest(mp.Sheet(paper), p.ink, dose=p.dose)


def _coated_curl(p, law):
    paper, coating = _media(p, law)
    return mp.CurlTest(mp.Sheet(paper, coating, "top"), p.ink, dose=p.dose)


def _fibers_alone(p, law):
    # pores that fill at once (permeability × 1e9, 10 µm): the fibers' eq. 2.18 alone
    paper = dataclasses.replace(p.paper, c_perm=1e-6, thickness=10e-6)
    return mp.Immersion(mp.Sheet(paper), p.water)


# ---------------------------------------------------------------- quantities

def _at(sol, series, t):
    return float(np.interp(t, sol.t, series))


def _plain_immersion_q(sol):
    fs = sol.mean_fiber_saturation()
    return {"t_fiber_50 [s]": sol.time_to(fs, 0.5),
            "t_fiber_95 [s]": sol.time_to(fs, 0.95),
            "t_pores_50 [s]": sol.time_to(sol.mean_pore_saturation(), 0.5),
            "S_f(0.1 s)": _at(sol, fs, 0.1),
            "strain(0.1 s)": _at(sol, sol.strain, 0.1)}


def _coated_immersion_q(sol):
    fs = sol.mean_fiber_saturation()
    return {"t_enters_paper [s]": penetration_time(sol),
            "t_fiber_50 [s]": sol.time_to(fs, 0.5),
            "paper S_p(1 s)": _at(sol, sol.mean_pore_saturation("paper"), 1.0),
            "strain(1 s)": _at(sol, sol.strain, 1.0)}


def _curl_q(t_late):
    def q(sol):
        return {"t_dose [s]": sol.events["dose_absorbed"],
                f"curvature({t_late:g} s) [1/m]": _at(sol, sol.curvature, t_late),
                f"strain({t_late:g} s)": _at(sol, sol.strain, t_late),
                f"S_f({t_late:g} s)": _at(sol, sol.mean_fiber_saturation(), t_late)}
    return q


def _fibers_q(sol):
    fs = sol.mean_fiber_saturation()
    return {"t_fiber_50 [s]": sol.time_to(fs, 0.5), "t_fiber_90 [s]": sol.time_to(fs, 0.9)}


@dataclass(frozen=True)
class PinnedScene:
    """A scene builder, its end time and the quantities read off its solution."""
    build: Callable
    t_end: float
    quantities: Callable
    laws: tuple = LAWS


SCENES = {
    "plain immersion": PinnedScene(_plain_immersion, 2.0, _plain_immersion_q),
    "coated immersion": PinnedScene(_coated_immersion, 4.0, _coated_immersion_q),
    "plain curl": PinnedScene(_plain_curl, 0.5, _curl_q(0.5)),
    "coated curl": PinnedScene(_coated_curl, 5.0, _curl_q(5.0)),
    "fibers alone": PinnedScene(_fibers_alone, 1.0, _fibers_q, laws=("linear",)),
}


def run(p: Parameters, scene: str, law: str, mesh=MESH, solver=SOLVER) -> dict:
    """The pinned quantities of ``scene`` with ``law`` built from ``p``: name → value."""
    spec = SCENES[scene]
    sol = mp.simulate(spec.build(p, law), spec.t_end, t_eval=_times(spec.t_end), mesh=mesh,
                      solver=solver)
    return spec.quantities(sol)


def cases():
    """Every (scene, law) pair that is pinned."""
    return [(s, law) for s, spec in SCENES.items() for law in spec.laws]


def closed_form_fiber_times(p: Parameters = BASE) -> dict:
    """Times to 50 %/90 % fiber saturation of a fiber wetted at t = 0 (eq. 2.18
    integrated, A_w/V_f = 1/d) [s]: the independent reference of "fibers alone"."""
    m = p.paper
    t = fibers.time_to_fiber_saturation([0.5, 0.9], 1 / m.fiber_half_thickness,
                                        m.fiber_diffusivity, m.fiber_half_thickness,
                                        m.fiber_capacity)
    return {"t_fiber_50 [s]": float(t[0]), "t_fiber_90 [s]": float(t[1])}


#: (scene, law, quantity) → value on MESH with SOLVER, written by
#: ``benchmarks/sensitivity_audit.py pins`` (mesh errors in benchmarks/results/pins.csv)
VALUES = {
    ('plain immersion', 'linear', 't_fiber_50 [s]'): 0.2015046488,
    ('plain immersion', 'linear', 't_fiber_95 [s]'): 1.269816264,
    ('plain immersion', 'linear', 't_pores_50 [s]'): 0.01770619098,
    ('plain immersion', 'linear', 'S_f(0.1 s)'): 0.3339411839,
    ('plain immersion', 'linear', 'strain(0.1 s)'): 0.01365780142,
    ('plain immersion', 'brooks_corey', 't_fiber_50 [s]'): 0.2076074324,
    ('plain immersion', 'brooks_corey', 't_fiber_95 [s]'): 1.275720347,
    ('plain immersion', 'brooks_corey', 't_pores_50 [s]'): 0.02000657762,
    ('plain immersion', 'brooks_corey', 'S_f(0.1 s)'): 0.3195653048,
    ('plain immersion', 'brooks_corey', 'strain(0.1 s)'): 0.01302954818,
    ('plain immersion', 'brooks_corey_burdine', 't_fiber_50 [s]'): 0.208811604,
    ('plain immersion', 'brooks_corey_burdine', 't_fiber_95 [s]'): 1.276879111,
    ('plain immersion', 'brooks_corey_burdine', 't_pores_50 [s]'): 0.02051392467,
    ('plain immersion', 'brooks_corey_burdine', 'S_f(0.1 s)'): 0.316537053,
    ('plain immersion', 'brooks_corey_burdine', 'strain(0.1 s)'): 0.01289515131,
    ('plain immersion', 'van_genuchten', 't_fiber_50 [s]'): 0.2075401728,
    ('plain immersion', 'van_genuchten', 't_fiber_95 [s]'): 1.275655722,
    ('plain immersion', 'van_genuchten', 't_pores_50 [s]'): 0.02001237245,
    ('plain immersion', 'van_genuchten', 'S_f(0.1 s)'): 0.3197358604,
    ('plain immersion', 'van_genuchten', 'strain(0.1 s)'): 0.01303719025,
    ('coated immersion', 'linear', 't_enters_paper [s]'): 0.08595830671,
    ('coated immersion', 'linear', 't_fiber_50 [s]'): 1.114733886,
    ('coated immersion', 'linear', 'paper S_p(1 s)'): 0.07852866017,
    ('coated immersion', 'linear', 'strain(1 s)'): 0.01667271961,
    ('coated immersion', 'brooks_corey', 't_enters_paper [s]'): 0.08126559816,
    ('coated immersion', 'brooks_corey', 't_fiber_50 [s]'): 2.818615186,
    ('coated immersion', 'brooks_corey', 'paper S_p(1 s)'): 0.06042134143,
    ('coated immersion', 'brooks_corey', 'strain(1 s)'): 0.005173256471,
    ('coated immersion', 'brooks_corey_burdine', 't_enters_paper [s]'): 0.08669842083,
    ('coated immersion', 'brooks_corey_burdine', 't_fiber_50 [s]'): 3.479172118,
    ('coated immersion', 'brooks_corey_burdine', 'paper S_p(1 s)'): 0.05620063288,
    ('coated immersion', 'brooks_corey_burdine', 'strain(1 s)'): 0.004112379924,
    ('coated immersion', 'van_genuchten', 't_enters_paper [s]'): 0.08055571822,
    ('coated immersion', 'van_genuchten', 't_fiber_50 [s]'): 2.801185192,
    ('coated immersion', 'van_genuchten', 'paper S_p(1 s)'): 0.06041496862,
    ('coated immersion', 'van_genuchten', 'strain(1 s)'): 0.005196136866,
    ('plain curl', 'linear', 't_dose [s]'): 0.02406595884,
    ('plain curl', 'linear', 'curvature(0.5 s) [1/m]'): -438.3162285,
    ('plain curl', 'linear', 'strain(0.5 s)'): 0.01588493545,
    ('plain curl', 'linear', 'S_f(0.5 s)'): 0.3909770037,
    ('plain curl', 'brooks_corey', 't_dose [s]'): 0.02722624452,
    ('plain curl', 'brooks_corey', 'curvature(0.5 s) [1/m]'): -434.7395638,
    ('plain curl', 'brooks_corey', 'strain(0.5 s)'): 0.01067597888,
    ('plain curl', 'brooks_corey', 'S_f(0.5 s)'): 0.2770554704,
    ('plain curl', 'brooks_corey_burdine', 't_dose [s]'): 0.02791167189,
    ('plain curl', 'brooks_corey_burdine', 'curvature(0.5 s) [1/m]'): -419.7107373,
    ('plain curl', 'brooks_corey_burdine', 'strain(0.5 s)'): 0.009867881348,
    ('plain curl', 'brooks_corey_burdine', 'S_f(0.5 s)'): 0.2602128092,
    ('plain curl', 'van_genuchten', 't_dose [s]'): 0.02722946792,
    ('plain curl', 'van_genuchten', 'curvature(0.5 s) [1/m]'): -435.3961394,
    ('plain curl', 'van_genuchten', 'strain(0.5 s)'): 0.01071424019,
    ('plain curl', 'van_genuchten', 'S_f(0.5 s)'): 0.277891007,
    ('coated curl', 'linear', 't_dose [s]'): 2.023855025,
    ('coated curl', 'linear', 'curvature(5 s) [1/m]'): -586.1508927,
    ('coated curl', 'linear', 'strain(5 s)'): 0.01994530861,
    ('coated curl', 'linear', 'S_f(5 s)'): 0.4095965182,
    ('coated curl', 'brooks_corey', 't_dose [s]'): 3.758443191,
    ('coated curl', 'brooks_corey', 'curvature(5 s) [1/m]'): -361.7935951,
    ('coated curl', 'brooks_corey', 'strain(5 s)'): 0.00990128392,
    ('coated curl', 'brooks_corey', 'S_f(5 s)'): 0.2345696047,
    ('coated curl', 'brooks_corey_burdine', 't_dose [s]'): 4.252526381,
    ('coated curl', 'brooks_corey_burdine', 'curvature(5 s) [1/m]'): -310.19024,
    ('coated curl', 'brooks_corey_burdine', 'strain(5 s)'): 0.00824013913,
    ('coated curl', 'brooks_corey_burdine', 'S_f(5 s)'): 0.2013105386,
    ('coated curl', 'van_genuchten', 't_dose [s]'): 3.745066165,
    ('coated curl', 'van_genuchten', 'curvature(5 s) [1/m]'): -363.5492659,
    ('coated curl', 'van_genuchten', 'strain(5 s)'): 0.009960992733,
    ('coated curl', 'van_genuchten', 'S_f(5 s)'): 0.2355969147,
}


def _tolerance(name: str) -> float:
    return TOL_TIME if name.startswith("t_") else TOL_VALUE


#: (scene, law, quantity) → (pinned value, relative tolerance): every pin of the suite
PINS = {key: (value, _tolerance(key[2])) for key, value in VALUES.items()}
PINS.update({("fibers alone", "linear", name): (value, TOL_CLOSED_FORM)
             for name, value in closed_form_fiber_times().items()})
