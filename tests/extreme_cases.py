"""The stress matrix: named extreme cases, random valid parameter sets, and the harness
that runs one case under a hard limit and checks a solution's invariants from its raw
fields.

Shared by ``tests/test_extremes.py`` (which asserts) and ``benchmarks/stress_matrix.py``
(which tabulates the outcomes in ``docs/stress_tests.md``).

Invariants of a completed run, recomputed here from the reported fields rather than
read from the simulator's own checks:

* liquid conserved: ``Σ_z w (φ_p S_p + φ_f (1 − φ_p) S_f)`` (positions' control-volume
  widths, porosities and fiber capacities of their layers) plus the reported
  pseudo-compressed excess (``excess_liquid_volume``, the liquid the saturated zone's
  storage holds beyond full pores) equals the absorbed volume to ``MASS_BALANCE`` of
  the final absorbed volume, at every output;
* saturations in [0, 1] up to ``ROUND_OFF``;
* the absorbed volume never decreases between outputs by more than
  :func:`uptake_allowance` of its final value (liquid only enters: the faces are held at
  p_c = 0 and the sheet is drier inside; IDA may overfill the fibers by its ``atol``,
  which they hand back);
* every field finite, the run reached t_end, and no case took more than ``MAX_WALL`` s.
"""

from __future__ import annotations

import dataclasses
import math
import multiprocessing
import os
import re
import signal
import time
import traceback

import numpy as np
from hypothesis import HealthCheck
from hypothesis import strategies as st

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.integrate import default_output_times
from mol_paper.problem.scenes import CURL_TEST_DOSE

PAPER, COATING = P.MONDI_CF, P.COATING
# |liquid in the sheet − absorbed| / final absorbed volume: conservation is exact up to
# round-off, which grows with extreme parameter ratios (largest over the 500 random cases
# 3.8e-10, over the matrix 3.1e-11, benchmarks/results/stress_*.csv); 26× the largest
MASS_BALANCE = 1e-8
ROUND_OFF = 1e-12        # how far a reported saturation may stray out of [0, 1]
UPTAKE_DROP = 1e-6       # largest decrease of the absorbed volume / final absorbed volume
UPTAKE_DROP_PER_ATOL = 0.1   # ... with IDA at most this × atol where that is larger
MAX_WALL = 30.0          # the solver's max_wall_time of every case [s]
PSEUDO_STORAGE = 1e-3    # the saturated-zone storage ε: S_p ≤ 1 + ε (see pseudo_storage_only)
CAPACITY = PAPER.thickness * PAPER.liquid_capacity   # what a plain MondiCF sheet holds [m³/m²]
OK = "ok"

SCENES = ("immersion", "coated", "top-coated", "curl", "coated curl", "duplex")


# --- one case ------------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class Case:
    """One run: a scene built from the baseline with some fields replaced.

    ``scene``: "immersion" (plain MondiCF in DW), "coated" (coated on both faces, DW),
    "top-coated" (coated on top, DW, whole thickness), "curl" (plain, a dose of ML4 on
    top), "coated curl" (top-coated, ML4 on top), "duplex" (plain, ML4 on top at t = 0
    and on the bottom at t_end/2).
    """

    scene: str = "immersion"
    paper: tuple = ()                 # (field, value) pairs replaced in MondiCF
    coating: tuple = ()               # ... in the coating
    liquid: tuple = ()                # ... in DW (immersions) / ML4 (doses)
    dose: float = CURL_TEST_DOSE
    nodes: int = 20
    grading: float = 0.8
    rtol: float = 1e-4
    atol: float = 1e-6
    t_end: float = 0.2
    wall: float = 10.0                # the solver's max_wall_time [s] (≤ MAX_WALL)
    euler: tuple = ()                 # BackwardEuler settings; () → IDA

    def __post_init__(self) -> None:
        if self.scene not in SCENES or not 0 < self.wall <= MAX_WALL:
            raise ValueError(f"bad case {self!r}")

    def build(self):
        paper = dataclasses.replace(PAPER, **dict(self.paper))
        coating = dataclasses.replace(COATING, **dict(self.coating))
        dosed = self.scene in ("curl", "coated curl", "duplex")
        liquid = dataclasses.replace(P.ML4 if dosed else P.DW, **dict(self.liquid))
        sheet = {"coated": lambda: mp.Sheet(paper, coating, "both"),
                 "top-coated": lambda: mp.Sheet(paper, coating, "top"),
                 "coated curl": lambda: mp.Sheet(paper, coating, "top")}.get(
                     self.scene, lambda: mp.Sheet(paper))()
        if self.scene in ("curl", "coated curl"):
            scene = mp.CurlTest(sheet, liquid, dose=self.dose)
        elif self.scene == "duplex":
            scene = mp.Scene(sheet, liquid, (mp.Dose("top", self.dose),
                                             mp.Dose("bottom", self.dose, 0.5 * self.t_end)))
        else:
            scene = mp.Immersion(sheet, liquid)
        if self.euler:
            solver = mp.BackwardEuler(**dict(self.euler), max_wall_time=self.wall)
        else:
            solver = mp.IDA(rtol=self.rtol, atol=self.atol, max_wall_time=self.wall)
        return scene, solver, mp.Mesh(self.nodes, self.grading)

    def describe(self) -> str:
        """The fields that differ from the baseline, for the table."""
        parts = [self.scene]
        for label, pairs in (("paper", self.paper), ("coating", self.coating),
                             ("liquid", self.liquid)):
            parts += [f"{label}.{k}={v:.4g}" for k, v in pairs]
        if self.scene in ("curl", "coated curl", "duplex"):
            parts.append(f"dose={self.dose:.3g}")
        parts.append(f"Mesh({self.nodes}, {self.grading:g})")
        if self.euler:
            parts.append("BackwardEuler(" + ", ".join(f"{k}={v:g}" for k, v in self.euler)
                         + ")")
        else:
            parts.append(f"IDA(rtol={self.rtol:g}, atol={self.atol:g})")
        parts.append(f"t_end={self.t_end:g}")
        return ", ".join(parts)


def uptake_allowance(case: Case) -> float:
    """The largest decrease of the absorbed volume between outputs, relative to its
    final value, that a sound run of ``case`` may show [-].

    ``UPTAKE_DROP`` for backward Euler and at IDA's default tolerances and tighter;
    ``UPTAKE_DROP_PER_ATOL × atol`` with IDA where that is larger. IDA's error weight of
    a fiber unknown's distance to full, ``1/(rtol |v − 1| + atol)``, is ``1/atol`` at
    full, so an accepted step may leave the fibers overfull by a fraction of atol; the
    uptake law continued beyond full (G < 0) hands that liquid back to the full pores,
    and it leaves through the held face: a decrease by the fibers' share of the content
    times the overshoot. Measured (plain 1 µm sheet, r 10–50 µm, porosity 0.25,
    D = 1e-8 m²/s, 0.1 Pa s, 12 nodes, to 1 s: the random set in
    ``test_random_valid_parameters_many``'s ``@example``): S_f − 1 up to 1.15e-5 at
    atol 1e-4 once the sheet is full (t ≈ 2.2 ms), the absorbed volume then falls by
    3.4e-6 of its final value, at most 1.3e-6 between two outputs; with the same rtol
    1e-2 and atol 1e-5 by 2.1e-7, with atol 1e-6 not at all, with rtol 1e-3 and atol
    1e-4 by 1.2e-6, and with backward Euler by round-off (1.4e-16). Over 14 neighbours
    at rtol 1e-2, atol 1e-4 (thickness, porosity, radii, angle, D, viscosity, nodes)
    the largest decrease between outputs was 3.8e-6 (0.038 atol); over the IDA runs of
    the 500 seeded random sets 0.0087 atol; below atol 1e-5 (where ``UPTAKE_DROP``
    holds) at most 7e-9.
    """
    if case.euler:
        return UPTAKE_DROP
    return max(UPTAKE_DROP, UPTAKE_DROP_PER_ATOL * case.atol)


def raw_summary(sol, case: Case) -> dict:
    """The invariants of a completed solution, recomputed from its raw fields."""
    media = dict(sol.scene.sheet.layers)          # role → medium
    phi = np.array([media[r].porosity for r in sol.layer])
    phi_f = np.array([media[r].fiber_volume_fraction for r in sol.layer])
    w = np.asarray(sol.weights)
    sp, sf = sol.pore_saturation, sol.fiber_saturation
    has_f = np.isfinite(sf[0]) if len(sf) else np.zeros(len(sol.z), bool)
    fibers = sf[:, has_f]
    with np.errstate(under="ignore"):   # subnormal saturations ahead of a dry front
        liquid = ((sp * phi) @ w + (np.where(has_f, sf, 0.0) * phi_f) @ w
                  + np.asarray(sol.excess_liquid_volume))
    absorbed = np.asarray(sol.absorbed_volume)
    total = float(absorbed[-1])
    finite = bool(np.all(np.isfinite(sp)) and np.all(np.isfinite(fibers))
                  and np.all(np.isfinite(absorbed)) and np.all(np.isfinite(liquid))
                  and np.all(np.isfinite(sol.capillary_pressure)))
    out = dict(
        outcome=OK, absorbed=total,
        capacity=sum(m.thickness * m.liquid_capacity for _, m in sol.scene.sheet.layers),
        sheet_width=float(w.sum()), sheet_thickness=sol.scene.sheet.thickness,
        mass_balance=float(np.max(np.abs(liquid - absorbed)) / total) if total > 0
        else math.inf,
        reported_mass_balance=float(np.max(np.abs(sol.mass_balance_error)) / total)
        if total > 0 else math.inf,
        sp_min=float(np.min(sp)), sp_max=float(np.max(sp)),
        sf_min=float(np.min(fibers)) if fibers.size else 0.0,
        sf_max=float(np.max(fibers)) if fibers.size else 0.0,
        uptake_drop=float(max(0.0, -np.diff(absorbed).min(initial=0.0)) / total)
        if total > 0 else 0.0,
        uptake_allowance=uptake_allowance(case),
        all_finite=finite, reached=float(sol.t[-1]), t_end=case.t_end,
        steps=int(sol.stats.get("steps", 0)), wall=float(sol.stats.get("wall_time", 0.0)),
        events=dict(sol.events),
    )
    if finite:
        out["mechanics_finite"] = bool(np.all(np.isfinite(sol.strain))
                                       and np.all(np.isfinite(sol.curvature)))
    return out


def _child(case: Case, conn) -> None:
    try:
        scene, solver, mesh = case.build()
        # the default grid, but ending exactly at t_end
        t_eval = default_output_times(case.t_end)
        t_eval[-1] = case.t_end
        sol = mp.simulate(scene, case.t_end, t_eval=t_eval, solver=solver, mesh=mesh)
        out = raw_summary(sol, case)
    except (ValueError, mp.SolverError) as err:
        out = dict(outcome=type(err).__name__, message=str(err))
        partial = getattr(err, "solution", None)
        if partial is not None and len(partial.t):
            out.update(steps=int(partial.stats.get("steps", 0)),
                       wall=float(partial.stats.get("wall_time", 0.0)))
    except BaseException as err:   # noqa: B036 -- report anything else to the parent
        out = dict(outcome="unexpected " + type(err).__name__, message=str(err),
                   traceback=traceback.format_exc())
    conn.send(out)
    conn.close()


_WARM = False


def warm_up() -> None:
    """Run a tiny case in this process, so that forked children inherit the compiled
    kernels instead of each loading them again."""
    global _WARM
    if not _WARM:
        mp.simulate(mp.Immersion(mp.Sheet(PAPER, COATING, "top"), P.DW), 1e-3,
                    mesh=mp.Mesh(10))
        _WARM = True


def run_case(case: Case, hard_limit: float | None = None) -> dict:
    """Run ``case`` in a forked child; kill it after ``hard_limit`` seconds (a hang).

    The default limit is the solver's ``max_wall_time`` plus 20 s for building the
    discretisation and the output (a run that the solver's own guard fails to stop).
    """
    warm_up()
    limit = case.wall + 20.0 if hard_limit is None else hard_limit
    ctx = multiprocessing.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(case, child), daemon=True)
    clock = time.perf_counter()
    proc.start()
    child.close()
    try:
        if parent.poll(limit):
            out = parent.recv()
        else:
            out = dict(outcome="hang", message=f"no answer after {limit:g} s")
    except EOFError:
        out = dict(outcome="crash", message=f"child died (exit code {proc.exitcode})")
    finally:
        if proc.is_alive():
            os.kill(proc.pid, signal.SIGKILL)
        proc.join()
        parent.close()
    out["elapsed"] = time.perf_counter() - clock
    return out


def violations(out: dict) -> list[str]:
    """What a completed run breaks of the invariants (empty: sound)."""
    bad = []
    if not out["all_finite"]:
        return ["non-finite field"]
    if out["reached"] != out["t_end"]:
        bad.append(f"ended at t = {out['reached']:g} s, not t_end = {out['t_end']:g} s")
    if not out["absorbed"] > 0:
        bad.append(f"absorbed volume {out['absorbed']:g} ≤ 0")
        return bad
    if not out["mass_balance"] <= MASS_BALANCE:
        bad.append(f"mass balance {out['mass_balance']:.2g} > {MASS_BALANCE:g}")
    if out["sp_min"] < -ROUND_OFF:
        bad.append(f"S_p min = {out['sp_min']:.6g} < 0")
    if out["sp_max"] > 1 + ROUND_OFF:
        bad.append(f"S_p max = {out['sp_max']:.6g} > 1")
    if out["sf_min"] < -ROUND_OFF:
        bad.append(f"S_f min = {out['sf_min']:.6g} < 0")
    if out["sf_max"] > 1 + ROUND_OFF:
        bad.append(f"S_f max = {out['sf_max']:.6g} > 1")
    allowed = out.get("uptake_allowance", UPTAKE_DROP)
    if out["uptake_drop"] > allowed:
        bad.append(f"absorbed volume decreases by {out['uptake_drop']:.2g} of its final value "
                   f"(allowed {allowed:g})")
    if not out.get("mechanics_finite", False):
        bad.append("non-finite strain or curvature")
    if out["wall"] > MAX_WALL:
        bad.append(f"wall time {out['wall']:.3g} s > {MAX_WALL:g} s")
    return bad


def pseudo_storage_only(out: dict) -> bool:
    """True if a completed run's only violation is a pore saturation above 1 by no more
    than the saturated zone's pseudo-storage ε (what the discretisation reports today)."""
    bad = violations(out)
    return (len(bad) == 1 and bad[0].startswith("S_p max")
            and out["sp_max"] <= 1 + PSEUDO_STORAGE * (1 + 1e-6))


class ANY_OF(tuple):
    """An expectation met by any of its alternatives (each OK or (exception, regex))."""

    def __new__(cls, *alternatives):
        return super().__new__(cls, alternatives)


def failure_kind(out: dict, verdict_text: str) -> str:
    """Which requirement a case that is not as expected misses ("" if it is)."""
    if verdict_text == "as expected":
        return ""
    message = out.get("message", "")
    if out["outcome"] == "SolverError":
        if "backward Euler failed" in message and "Newton" in message:
            return "backward-Euler Newton"
        if "physical bounds" in message:
            return "bounds guard refused the run"
        if "max_wall_time" in message or "stalled" in message:
            return "too slow / stalled"
        return "solver error"
    if out["outcome"] != OK:
        return out["outcome"]
    bad = violations(out)
    if pseudo_storage_only(out):
        return "S_p > 1 by the pseudo-storage only"
    kinds = set()
    for b in bad:
        if b.startswith(("S_p", "S_f")):
            kinds.add("saturation bounds")
        elif b.startswith("absorbed volume decreases"):
            kinds.add("uptake decreases")
        else:
            kinds.add(b.split(" ")[0] + " " + b.split(" ")[1])
    return " + ".join(sorted(kinds))


def verdict(out: dict, expect) -> str:
    """"as expected" or what went wrong; ``expect`` is OK, (exception, regex) or ANY_OF."""
    import re
    if isinstance(expect, ANY_OF):
        answers = [verdict(out, e) for e in expect]
        return "as expected" if "as expected" in answers else " / ".join(answers)
    if expect == OK:
        if out["outcome"] != OK:
            return f"{out['outcome']}: {out.get('message', '')}"
        bad = violations(out)
        return "as expected" if not bad else "; ".join(bad)
    name, pattern = expect
    if out["outcome"] != name or not re.search(pattern, out.get("message", "")):
        return f"expected {name} /{pattern}/, got {out['outcome']}: {out.get('message', '')}"
    return "as expected"


# --- the matrix ----------------------------------------------------------------------------

def _p(**kw):
    return tuple(kw.items())


SLOW = "slow"
# refusals of the per-step bounds guard, asking for a tighter tolerance
BOUNDS_FIBERS = ("SolverError", "physical bounds.*fiber saturation.*tighten rtol")
BOUNDS_OUTFLOW = ("SolverError", "physical bounds.*flowed back out.*tighten rtol")
REFINE = ("ValueError", "dose .* is smaller than the liquid the first control volume")
EULER_GRID = _p(dt=1e-6, growth=1.1)

# name → (case, expected outcome, slow?); one parameter varied at a time from MondiCF/DW
# (immersion, 20 nodes, to 0.2 s) or, for doses, MondiCF/ML4 (curl test, 40 nodes)
MATRIX = {
    "baseline": (Case(), OK, False),
    "coated baseline": (Case("coated"), OK, True),
    "top-coated baseline": (Case("top-coated"), OK, False),
    # contact angle (θ ≥ 90° is refused at construction: test_contact_angle_90_or_more...)
    "theta=0": (Case(paper=_p(contact_angle_deg=0.0)), OK, False),
    "theta=60": (Case(paper=_p(contact_angle_deg=60.0)), OK, True),
    "theta=85": (Case(paper=_p(contact_angle_deg=85.0)), OK, True),
    "theta=89": (Case(paper=_p(contact_angle_deg=89.0)), OK, False),
    "theta=89.9": (Case(paper=_p(contact_angle_deg=89.9)), OK, False),
    "theta=89.99": (Case(paper=_p(contact_angle_deg=89.99)), OK, True),
    "coating theta=0": (Case("coated", coating=_p(contact_angle_deg=0.0)), OK, True),
    "coating theta=89": (Case("coated", coating=_p(contact_angle_deg=89.0)), OK, True),
    "coating theta=89.9": (Case("coated", coating=_p(contact_angle_deg=89.9)), OK, False),
    "curl theta=89.9": (Case("curl", paper=_p(contact_angle_deg=89.9), nodes=40, t_end=1.0),
                        OK, False),
    # pore radii
    "r_min=1nm": (Case(paper=_p(r_min=1e-9)), OK, False),
    "r_max=50um": (Case(paper=_p(r_max=50e-6)), OK, False),
    "r_min=1nm,r_max=50um": (Case(paper=_p(r_min=1e-9, r_max=50e-6)), OK, True),
    "r_min=r_max/1.01=49.5um": (Case(paper=_p(r_min=50e-6 / 1.01, r_max=50e-6)), OK, True),
    "r_max=r_min*1.01=1.01nm": (Case(paper=_p(r_min=1e-9, r_max=1.01e-9)), OK, True),
    "r_max/r_min=1.01": (Case(paper=_p(r_min=2.05e-6 / 1.01)), OK, False),
    "r_max/r_min=1.1": (Case(paper=_p(r_min=2.05e-6 / 1.1)), OK, True),
    "r_max/r_min=1000": (Case(paper=_p(r_min=2.05e-9)), OK, False),
    "r_max/r_min=1+1e-6": (Case(paper=_p(r_min=2.05e-6 / (1 + 1e-6))), OK, True),
    "r_max=1mm": (Case(paper=_p(r_max=1e-3)), OK, False),
    "coating r_max/r_min=1.01": (Case("coated", coating=_p(r_min=0.1e-6 / 1.01)), OK, True),
    "coating r_max/r_min=1000": (Case("coated", coating=_p(r_min=0.1e-9)), OK, True),
    "coating r_min=1nm,r_max=50um": (Case("coated", coating=_p(r_min=1e-9, r_max=50e-6)),
                                     OK, True),
    "coating r=50um/1.01..50um": (Case("coated", coating=_p(r_min=50e-6 / 1.01, r_max=50e-6)),
                                  OK, True),
    "coated curl coating r_min=1nm": (Case("coated curl", coating=_p(r_min=1e-9), nodes=40,
                                           t_end=1.0), OK, False),
    # liquid
    "viscosity=0.1mPas": (Case(liquid=_p(viscosity=1e-4)), OK, False),
    "viscosity=0.3mPas": (Case(liquid=_p(viscosity=0.3e-3)), OK, False),
    "viscosity=1Pas": (Case(liquid=_p(viscosity=1.0)), OK, False),
    "viscosity=10Pas": (Case(liquid=_p(viscosity=10.0)), OK, False),
    # a slow front into fast fibers: with the wetted area continued only linearly below
    # S_p = 0 it was overdrawn (S_p = −2.0e-3 at 625.6 s) and refused
    "viscosity=10Pas to 1e4 s": (Case(liquid=_p(viscosity=10.0), t_end=1e4), OK, False),
    "coated viscosity=0.1mPas": (Case("coated", liquid=_p(viscosity=1e-4)), OK, True),
    "coated viscosity=10Pas": (Case("coated", liquid=_p(viscosity=10.0)), OK, False),
    "curl viscosity=0.1mPas": (Case("curl", liquid=_p(viscosity=1e-4), nodes=40, t_end=1.0),
                               OK, True),
    "curl viscosity=10Pas": (Case("curl", liquid=_p(viscosity=10.0), nodes=40, t_end=100.0),
                             OK, False),
    "surface_tension=20mN/m": (Case(liquid=_p(surface_tension=20e-3)), OK, False),
    "surface_tension=80mN/m": (Case(liquid=_p(surface_tension=80e-3)), OK, False),
    # layer thicknesses
    "coating=0.05um": (Case("coated", coating=_p(thickness=0.05e-6)), OK, False),
    "coating=0.1um": (Case("coated", coating=_p(thickness=0.1e-6)), OK, False),
    "coating=100um": (Case("coated", coating=_p(thickness=100e-6)), OK, False),
    "coating=1cm": (Case("coated", coating=_p(thickness=1e-2), t_end=10.0), OK, False),
    "top coating=0.05um": (Case("top-coated", coating=_p(thickness=0.05e-6)), OK, True),
    "coated curl coating=0.05um": (Case("coated curl", coating=_p(thickness=0.05e-6),
                                        nodes=40, t_end=1.0), OK, True),
    "paper=0.05um": (Case(paper=_p(thickness=0.05e-6)), OK, False),
    "paper=1cm": (Case(paper=_p(thickness=1e-2), t_end=10.0), OK, False),
    "paper=1cm to 1e4 s": (Case(paper=_p(thickness=1e-2), t_end=1e4), OK, True),
    "coated paper=0.05um": (Case("coated", paper=_p(thickness=0.05e-6)), OK, True),
    # 40 nodes over 1 cm: the face node alone takes up 1.2e-5 m³/m² at once
    "curl paper=1cm, dose=8.7e-6": (Case("curl", paper=_p(thickness=1e-2), nodes=40,
                                         t_end=1.0), REFINE, False),
    "curl paper=1cm, dose=1e-2": (Case("curl", paper=_p(thickness=1e-2), dose=1e-2, nodes=40,
                                       t_end=10.0), OK, False),
    # porosity
    "porosity=0.05": (Case(paper=_p(porosity=0.05)), OK, False),
    "porosity=0.95": (Case(paper=_p(porosity=0.95)), OK, False),
    "coating porosity=0.05": (Case("coated", coating=_p(porosity=0.05)), OK, True),
    "coating porosity=0.95": (Case("coated", coating=_p(porosity=0.95)), OK, True),
    # fiber diffusivity
    "D=1e-16": (Case(paper=_p(fiber_diffusivity=1e-16)), OK, False),
    "D=1e-8": (Case(paper=_p(fiber_diffusivity=1e-8)), OK, False),
    # fibers 2500× faster than MondiCF's: S_f overshoots 1 by ~3 % at a step where the
    # pores have drained (no wetted area, nothing pulls it back); refused at that step
    "D=1e-8 to 0.5 s, 30 nodes": (Case(paper=_p(fiber_diffusivity=1e-8), nodes=30, t_end=0.5),
                                  ANY_OF(OK, BOUNDS_FIBERS), True),
    "no fibers (D=0)": (Case(paper=_p(fiber_diffusivity=0.0)), OK, False),
    # far beyond any paper (fiber rate D/d 10⁸× MondiCF's; pores 10⁻⁵ of the fibers' volume):
    # S_f = 1.013 and S_p = −0.0053 at rtol 1e-4, refused by the bounds guard today
    "D=1e-3 (fibers 1e8x faster)": (Case(paper=_p(fiber_diffusivity=1e-3)),
                                    ANY_OF(OK, ("SolverError", "physical bounds.*fiber")), False),
    "porosity=1e-6": (Case(paper=_p(porosity=1e-6)),
                      ANY_OF(OK, ("SolverError", "physical bounds.*pore")), False),
    # meshes
    "nodes=10": (Case(nodes=10), OK, False),
    "coated nodes=10": (Case("coated", nodes=10), OK, True),
    "uniform mesh": (Case(grading=0.0), OK, False),
    "grading=0.99": (Case(grading=0.99), OK, False),
    "nodes=200": (Case(nodes=200, t_end=0.1, wall=30.0), OK, True),
    "nodes=1000 to 1e-5 s": (Case(nodes=1000, t_end=1e-5, wall=30.0), OK, True),
    # S_p = 1.003 next to the face at t = 3e-10 s, beyond 1 + ε: refused by the bounds
    # guard, or (the fields bounded by construction) a sound solution
    "nodes=5000 to 1e-7 s": (Case(nodes=5000, t_end=1e-7, wall=30.0),
                             ANY_OF(OK, ("SolverError", "physical bounds.*pore saturation")),
                             True),
    "coated nodes=1000 to 0.01 s": (Case("coated", nodes=1000, t_end=0.01, wall=30.0), OK,
                                    True),
    # fine plain meshes are far too slow to cross the sheet (1000 nodes: 13 630 steps to
    # 1.5e-4 s; 5000 nodes: 14 525 steps to 5.7e-7 s): the wall-time guard must end them
    "nodes=5000 to 0.1 s": (Case(nodes=5000, t_end=0.1, wall=10.0),
                            ("SolverError", "max_wall_time = 10 s at t = "), True),
    # tolerances (atol = rtol/100 unless said)
    "rtol=1e-2,atol=1e-4": (Case(rtol=1e-2, atol=1e-4), OK, True),
    "rtol=1e-2,atol=1e-6": (Case(rtol=1e-2, atol=1e-6), OK, False),
    "rtol=1e-3,atol=1e-5": (Case(rtol=1e-3, atol=1e-5), OK, False),
    "rtol=1e-3,atol=1e-6": (Case(rtol=1e-3, atol=1e-6, nodes=30, t_end=0.5), OK, False),
    "rtol=1e-6": (Case(rtol=1e-6, atol=1e-8), OK, False),
    "rtol=1e-8": (Case(rtol=1e-8, atol=1e-10, wall=30.0), OK, True),
    "rtol=1e-10": (Case(rtol=1e-10, atol=1e-12, wall=30.0), OK, True),
    # the error test lets an overpressure through and liquid flows back out: refused
    "coated rtol=1e-2": (Case("coated", rtol=1e-2, atol=1e-4), ANY_OF(OK, BOUNDS_OUTFLOW),
                         False),
    "coated rtol=1e-10": (Case("coated", rtol=1e-10, atol=1e-12, wall=30.0), OK, True),
    "curl rtol=1e-2": (Case("curl", rtol=1e-2, atol=1e-4, nodes=40, t_end=1.0), OK, False),
    "curl rtol=1e-10": (Case("curl", rtol=1e-10, atol=1e-12, nodes=40, t_end=1.0, wall=30.0),
                        OK, True),
    # fast fibers over few, narrow pores (found by hypothesis): the fibers overdrew the front
    # node's pores by 2.2 % of their volume while the residual cut the wetted area off at
    # S_p = 0 (the Jacobian continued it); with the area continued in both it passes
    "porosity=0.0625,D=1e-8,r=0.1um,1Pas": (
        Case(paper=_p(contact_angle_deg=0.0, r_min=1e-7, r_max=1.1547819846894582e-07,
                      porosity=0.0625, fiber_diffusivity=1e-8),
             liquid=_p(viscosity=1.0, surface_tension=0.0625), t_end=0.01),
        OK, False),
    # backward Euler (a geometric grid unless said)
    "euler geometric to 1e4 s": (Case(t_end=1e4, euler=EULER_GRID), OK, False),
    "euler dt=1e-3": (Case(euler=_p(dt=1e-3)), OK, True),
    "euler dt=1e-5 to 0.01 s": (Case(t_end=0.01, euler=_p(dt=1e-5)), OK, True),
    "euler dt=1e-2": (Case(t_end=1.0, euler=_p(dt=1e-2)), OK, True),
    # the thesis' fixed steps on the default mesh, and a coarse geometric grid on a coated
    # sheet (both failed in Newton at t = 0 and t = 2.09 s before backward Euler was globalised)
    "euler dt=1e-2, 200 nodes, to 2 s": (Case(nodes=200, t_end=2.0, wall=30.0,
                                              euler=_p(dt=1e-2)), OK, True),
    "euler coated growth=1.2, 100 nodes, to 10 s": (
        Case("coated", nodes=100, t_end=10.0, wall=30.0, euler=_p(dt=1e-6, growth=1.2)), OK,
        True),
    "euler dt=1 to 100 s": (Case(t_end=100.0, euler=_p(dt=1.0)), OK, False),
    "euler growth=2 to 10 s": (Case(t_end=10.0, euler=_p(dt=1e-6, growth=2.0, dt_max=10.0)),
                               OK, True),
    "euler coated": (Case("coated", t_end=1.0, euler=EULER_GRID), OK, True),
    "euler coating=0.05um": (Case("coated", coating=_p(thickness=0.05e-6), t_end=1.0,
                                  euler=EULER_GRID), OK, True),
    "euler curl": (Case("curl", nodes=40, t_end=1.0, euler=EULER_GRID), OK, False),
    "euler coated curl": (Case("coated curl", nodes=40, t_end=1.0, euler=EULER_GRID), OK,
                          True),
    "euler duplex": (Case("duplex", nodes=40, t_end=2.0, euler=EULER_GRID), OK, True),
    "euler r_min=1nm": (Case(paper=_p(r_min=1e-9), euler=EULER_GRID), OK, True),
    "euler r_max/r_min=1.01": (Case(paper=_p(r_min=2.05e-6 / 1.01), euler=EULER_GRID), OK,
                               True),
    "euler theta=89.9": (Case(paper=_p(contact_angle_deg=89.9), euler=EULER_GRID), OK, True),
    "euler viscosity=10Pas": (Case(liquid=_p(viscosity=10.0), euler=EULER_GRID), OK, True),
    "euler viscosity=0.1mPas": (Case(liquid=_p(viscosity=1e-4), euler=EULER_GRID), OK, True),
    "euler paper=1cm": (Case(paper=_p(thickness=1e-2), t_end=10.0, euler=EULER_GRID), OK,
                        True),
    "euler D=1e-8": (Case(paper=_p(fiber_diffusivity=1e-8), euler=EULER_GRID), OK, True),
    "euler dose=1e-2": (Case("curl", dose=1e-2, nodes=40, t_end=10.0, euler=EULER_GRID), OK,
                        True),
    # doses (curl test, ML4): too small for the mesh → refused; excess stays on the surface
    "dose=1e-9 (40 nodes)": (Case("curl", dose=1e-9, nodes=40, t_end=1.0), REFINE, False),
    "dose=1e-7 (40 nodes)": (Case("curl", dose=1e-7, nodes=40, t_end=1.0), REFINE, True),
    "dose=1e-9 (2000 nodes, grading 0.95)": (
        Case("curl", dose=1e-9, nodes=2000, grading=0.95, t_end=0.01, wall=30.0), OK, True),
    "dose=1e-8 (400 nodes, grading 0.95)": (
        Case("curl", dose=1e-8, nodes=400, grading=0.95, t_end=0.1, wall=30.0), OK, False),
    "dose=1e-6": (Case("curl", dose=1e-6, nodes=40, t_end=1.0), OK, False),
    "dose=8.7e-6": (Case("curl", nodes=40, t_end=1.0), OK, True),
    "dose=capacity": (Case("curl", dose=CAPACITY, nodes=40, t_end=4.0), OK, True),
    "dose=1e-2": (Case("curl", dose=1e-2, nodes=40, t_end=4.0), OK, True),
    "dose=1 m³/m²": (Case("curl", dose=1.0, nodes=40, t_end=4.0), OK, False),
    "coated curl dose=1e-6": (Case("coated curl", dose=1e-6, nodes=40, t_end=1.0), OK, False),
    "coated curl dose=1e-2": (Case("coated curl", dose=1e-2, nodes=40, t_end=4.0), OK, True),
    "duplex dose=1e-6": (Case("duplex", dose=1e-6, nodes=40, t_end=2.0), OK, False),
    "duplex dose=1e-2": (Case("duplex", dose=1e-2, nodes=40, t_end=2.0), OK, True),
    # invalid input: refused up front, naming the parameter
    "theta=90 (refused)": (Case(paper=_p(contact_angle_deg=90.0)),
                           ("ValueError", "contact_angle_deg = 90.0 is outside"), False),
    "r_min=r_max (refused)": (Case(paper=_p(r_min=2.05e-6)),
                              ("ValueError", "r_min = .* must be smaller than"), False),
    "paper=2m (refused)": (Case(paper=_p(thickness=2.0)),
                           ("ValueError", "Medium.thickness = 2.0 is outside"), False),
    "viscosity=nan (refused)": (Case(liquid=_p(viscosity=math.nan)),
                                ("ValueError", "Liquid.viscosity = nan is outside"), False),
    "rtol=1e-16 (refused)": (Case(rtol=1e-16), ("ValueError", "IDA.rtol = 1e-16"), False),
    # (crawled through 21 690 steps to the wall-time guard before the range was 1e-2)
    "rtol=0.1 (refused)": (Case(rtol=0.1), ("ValueError", "IDA.rtol = 0.1 is outside"), False),
    "atol=0.1 (refused)": (Case(atol=0.1), ("ValueError", "IDA.atol = 0.1 is outside"), False),
    "euler dt=0 (refused)": (Case(euler=_p(dt=0.0)), ("ValueError", "BackwardEuler.dt = 0.0"),
                             False),
    "t_end=inf (refused)": (Case(t_end=math.inf), ("ValueError", "t_end = inf"), False),
    # final time
    "t_end=1e-6": (Case(t_end=1e-6), OK, False),
    "t_end=1e-3": (Case(t_end=1e-3), OK, True),
    "t_end=1e4": (Case(t_end=1e4), OK, False),
    "coated t_end=1e4": (Case("coated", t_end=1e4), OK, True),
    "curl t_end=1e4": (Case("curl", nodes=40, t_end=1e4), OK, False),
    "curl t_end=1e-6": (Case("curl", nodes=40, t_end=1e-6), OK, True),
}


# --- random valid parameter sets ---------------------------------------------------------

def _log(lo, hi):
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda x: 10.0 ** x)


@st.composite
def random_cases(draw):
    """A random valid case over the ranges of the matrix, on a coarse mesh."""
    def radii():
        r_min = draw(_log(1e-9, 50e-6 / 1.01))
        return r_min, min(r_min * draw(_log(1.01, 1000.0)), 50e-6)

    r_min, r_max = radii()
    paper = _p(contact_angle_deg=draw(st.floats(0.0, 89.9)), r_min=r_min, r_max=r_max,
               porosity=draw(st.floats(0.05, 0.95)),
               fiber_diffusivity=draw(st.one_of(st.just(0.0), _log(1e-16, 1e-8))),
               thickness=draw(_log(0.05e-6, 1e-2)))
    liquid = _p(viscosity=draw(_log(1e-4, 10.0)), surface_tension=draw(st.floats(0.02, 0.08)))
    scene = draw(st.sampled_from(SCENES))
    coating = ()
    if scene in ("coated", "top-coated", "coated curl"):
        c_min, c_max = radii()
        coating = _p(thickness=draw(_log(0.05e-6, 1e-2)), r_min=c_min, r_max=c_max,
                     contact_angle_deg=draw(st.floats(0.0, 89.9)),
                     porosity=draw(st.floats(0.05, 0.95)))
    dose = draw(_log(1e-9, 1e-2)) if scene in ("curl", "coated curl", "duplex") \
        else CURL_TEST_DOSE
    t_end = draw(_log(1e-6, 1.0))
    if draw(st.integers(0, 3)) == 0:     # backward Euler (181 of the 500)
        if draw(st.booleans()):
            euler = _p(dt=t_end / draw(st.integers(1, 100)))
        else:
            euler = _p(dt=t_end * draw(_log(1e-6, 1e-2)), growth=draw(st.floats(1.02, 2.0)))
        tol = {}
    else:
        euler = ()
        rtol = draw(_log(1e-10, 1e-2))
        tol = dict(rtol=rtol, atol=rtol / 100)
    return Case(scene, paper=paper, coating=coating, liquid=liquid, dose=dose,
                nodes=draw(st.integers(12, 30)), t_end=t_end, wall=20.0, euler=euler, **tol)


# the property test and the benchmark draw the same sequence: a fixed seed, no database
RANDOM_SEED = 20261215
RANDOM_SETTINGS = dict(deadline=None, database=None, derandomize=False,
                       suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def random_verdict(case: Case, out: dict) -> str:
    """A random case passes if it completes soundly, if its dose is too small for its
    mesh (the documented refusal of valid parameters), if at a tolerance looser than
    IDA's default (rtol > 1e-4, where the guard's overpressure allowance is rtol × pc_max)
    the per-step bounds guard refuses it asking for a tighter tolerance, or if a
    backward-Euler step's Newton solve fails with its named error."""
    if out["outcome"] == "ValueError" and "smaller than the liquid the first" in out["message"]:
        return "as expected"
    # looser than the default the bounds guard may refuse, asking for a tighter rtol: its
    # allowance scales with rtol and IDA's error test is a mean over all unknowns, so one
    # node may exceed it (a curl test at rtol 9.8e-4 by 1.45×, an immersion at 3.2e-4 by
    # 1.13×); at the default and tighter, and with backward Euler, every set must finish
    if (not case.euler and case.rtol > 1e-4 and out["outcome"] == "SolverError"
            and re.search(r"physical bounds.*tighten rtol", out["message"])):
        return "as expected"
    # a backward-Euler step whose Newton solve fails is a named error (time, step, cause);
    # benchmarks/stress_matrix.py counts them (the dt × scene matrix of
    # benchmarks/backward_euler_matrix.py holds backward Euler to converging)
    if (case.euler and out["outcome"] == "SolverError"
            and re.search(r"backward Euler failed at t = .* Newton did not converge",
                          out["message"])):
        return "as expected"
    return verdict(out, OK)
