"""CPU per IDA step of this code against an older copy in one process, and the part of
it spent in mol_paper's callbacks (residual hook, root function, Jacobian).

The older copy (``--before PATH``: a checkout, e.g. ``git worktree add /tmp/before
main``) is imported under another package name (its ``mol_paper/`` copied to a
temporary folder as ``mol_paper_before``; the package imports itself relatively, and
its compiled kernels get their own numba cache there), so both codes run interleaved
in the same process: the machine's load then moves both alike, which separate
processes (``immersion_cost.py``, ``ida_python_split.py``) do not see.

* ``runs``: ``simulate`` of the plain and coated MondiCF immersion and the plain curl
  test (ML4), 200 nodes to 10 s, 122 output times, the two codes alternated for
  ``--rounds`` rounds; CPU µs per accepted step, the minimum and median.
* ``callbacks``: the sequence of IDA's callbacks of one plain run (residual, root
  function, Jacobian, with their arguments) is recorded once per code and replayed
  through fresh callbacks made as ``IDA.run`` makes them (no SUNDIALS, no
  scikit-sundae wrapping): CPU µs per accepted step of each callback kind, the minimum
  over the rounds (each callback timed by ``time.process_time``, ~0.7 µs a reading
  pair, in both codes alike); and, for this code, the bound compiled residual alone
  (``Discretisation.residual_function``, its numba dispatch included) at the same
  states, gathered beforehand: the hook's rest is its step watch, the deficit gather and
  placement and the calls between them.

* ``crossing``: what one scikit-sundae callback crossing costs at the plain run's size
  (801 unknowns): a decay integrated by scikit-sundae's IDA with and without a root
  function that only writes its output; the difference per root call is the crossing
  (three arrays wrapped, the Python call) plus IDA's root bookkeeping.

Steps and evaluation counts must agree between the codes (printed).

Usage: python benchmarks/ida_callbacks.py --before PATH [--rounds 10]
"""

from __future__ import annotations

import argparse
import importlib
import pathlib
import shutil
import sys
import tempfile
import time

import numpy as np
import sksundae

T_EVAL = np.concatenate([[0.0], np.logspace(-5, 1, 121)])
SCENES = ("plain", "coated", "curl")


def load_before(path: pathlib.Path, into: pathlib.Path):
    """The mol_paper at ``path`` as the package ``mol_paper_before``."""
    dst = into / "mol_paper_before"
    shutil.copytree(path / "mol_paper", dst, ignore=shutil.ignore_patterns("__pycache__"))
    compat = dst / "_compat.py"     # its module aliases name the package
    if compat.exists():
        text = compat.read_text(encoding="utf-8")
        compat.write_text(text.replace('"mol_paper.', '"mol_paper_before.')
                          .replace('f"mol_paper.', 'f"mol_paper_before.'), encoding="utf-8")
    sys.path.insert(0, str(into))
    return importlib.import_module("mol_paper_before")


def scene(m, name):
    P = importlib.import_module(m.__name__ + ".presets")
    if name == "plain":
        return m.Immersion(m.Sheet(P.MONDI_CF, P.COATING, "none"), P.DW)
    if name == "coated":
        return m.Immersion(m.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW)
    return m.CurlTest(m.Sheet(P.MONDI_CF, P.COATING, "none"), P.ML4)


def one_run(m, name):
    sc = scene(m, name)
    c = time.process_time()
    sol = m.simulate(sc, 10.0, t_eval=T_EVAL, mesh=m.Mesh(200))
    st = sol.stats
    return (time.process_time() - c, (st["steps"], st["failed_steps"],
                                      st["residual_evaluations"], st["jacobian_evaluations"]))


def record(m) -> tuple[list, list]:
    """IDA's callbacks of one plain run of ``m`` (copies of their arrays) and the phases."""
    calls, systems = [], []
    original = sksundae.ida.IDA

    class Recorded(original):
        def __init__(self, resfn, **kw):
            systems.append(kw["jacfn"].__self__.system)
            k = len(systems) - 1

            def res(t, w, wp, r):
                calls.append((k, 0, t, w.copy(), wp.copy(), 0.0))
                return resfn(t, w, wp, r)
            ev = kw.get("eventsfn")
            if ev is not None:
                def events(t, w, wp, out):
                    calls.append((k, 1, t, w.copy(), wp.copy(), 0.0))
                    return ev(t, w, wp, out)
                events.terminal, events.direction = ev.terminal, ev.direction
                kw["eventsfn"] = events
            jf = kw["jacfn"]

            def jac(t, w, wp, r, cj, j):
                calls.append((k, 2, t, w.copy(), wp.copy(), cj))
                return jf(t, w, wp, r, cj, j)
            kw["jacfn"] = jac
            super().__init__(res, **kw)

    sksundae.ida.IDA = Recorded
    try:
        m.simulate(scene(m, "plain"), 10.0, t_eval=T_EVAL, mesh=m.Mesh(200))
    finally:
        sksundae.ida.IDA = original
    for c in calls:                  # read-only, as scikit-sundae passes them
        c[3].flags.writeable = False
        c[4].flags.writeable = False
    return calls, systems


def replay(m, calls, systems) -> tuple[list[float], int]:
    """CPU seconds in each callback kind, and the accepted steps, of ``calls`` replayed
    through callbacks made as ``m``'s ``IDA.run`` makes them."""
    ida = importlib.import_module(m.__name__ + ".integrate.ida")
    common = importlib.import_module(m.__name__ + ".integrate.common")
    made = []
    for system in systems:
        system._absorbed_max[0] = -np.inf          # the check's uptake from the start
        solver = ida.IDA()
        unknowns = ida._WithDeficits(system, system.disc.n_unknowns)
        watch = common.StepWatch(0.0, solver.stall_steps, solver.max_steps, None,
                                 solver.stall_window, solver.stall_share, rtol=solver.rtol,
                                 atol=unknowns.atol(solver.atol),
                                 describe=unknowns.describe(system.describe_unknown))
        hook = ida._ResidualHook(unknowns.residual, watch, time.perf_counter() + 600)
        last_good = ida._LastGood()
        opts = solver._options(system, unknowns, watch, last_good)
        made.append([hook, opts.get("eventsfn"), opts["jacfn"], unknowns, watch, last_good,
                     None])
    spent = [0.0, 0.0, 0.0]
    clock = time.process_time
    for k, kind, t, w, wp, cj in calls:
        hook, events, jac, unknowns, watch, last_good, bufs = made[k]
        if bufs is None:
            last_good.keep(t, w, wp)
            n = unknowns.aug.size
            bufs = made[k][6] = (np.empty(n), np.empty(8), np.zeros((n, n)))
        res, out, template = bufs
        t0 = clock()
        if kind == 0:
            hook(t, w, wp, res)
        elif kind == 1:
            events(t, w, wp, out)
        else:
            jac(t, w, wp, res, cj, template)
        spent[kind] += clock() - t0
    return spent, sum(m_[4].steps for m_ in made)


def residual_alone(calls, systems) -> float:
    """CPU seconds of the bound compiled residual at the states of the recorded residual
    calls (this code's ``residual_function``; y and ẏ gathered beforehand)."""
    import mol_paper.integrate.ida as ida
    pos = [ida._WithDeficits(s, s.disc.n_unknowns).aug.pos for s in systems]
    states = [(k, w[pos[k]].copy(), wp[pos[k]].copy())
              for k, kind, _t, w, wp, _cj in calls if kind == 0]
    bound = [s.disc.residual_function(s.wet) for s in systems]
    res = np.empty(max(s.disc.n_unknowns for s in systems))
    c = time.process_time()
    for k, y, yp in states:
        bound[k](y, yp, res[:len(y)])
    return time.process_time() - c


def crossing(n: int = 801, rounds: int = 10) -> tuple[float, int]:
    """CPU µs a root-function call adds to a scikit-sundae IDA run of ``n`` decays, and
    the calls per run."""
    calls = [0]

    def res(t, y, yp, r):
        np.add(yp, y, out=r)

    def events(t, y, yp, out):
        calls[0] += 1
        out[0] = 1.0
    events.terminal, events.direction = [True], [0]

    def run(with_events):
        kw = dict(rtol=1e-8, atol=1e-10, linsolver="band", lband=1, uband=1,
                  max_num_steps=100000)
        if with_events:
            kw.update(eventsfn=events, num_events=1)
        solver = sksundae.ida.IDA(res, **kw)
        solver.init_step(0.0, np.ones(n), -np.ones(n))
        c = time.process_time()
        solver.step(20.0, method="normal", tstop=20.0)
        return time.process_time() - c

    plain, rooted = [], []
    for _ in range(rounds):
        plain.append(run(False))
        calls[0] = 0
        rooted.append(run(True))
    return 1e6 * (min(rooted) - min(plain)) / calls[0], calls[0]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--before", type=pathlib.Path, required=True)
    ap.add_argument("--rounds", type=int, default=10)
    args = ap.parse_args()
    import mol_paper as after
    with tempfile.TemporaryDirectory() as tmp:
        before = load_before(args.before.resolve(), pathlib.Path(tmp))
        codes = (("before", before), ("after", after))
        runs: dict = {}
        for name in SCENES:                        # warm-up: the kernels compiled/loaded
            for _, m in codes:
                one_run(m, name)
        for r in range(args.rounds):
            for name in SCENES:
                for version, m in codes if r % 2 == 0 else codes[::-1]:
                    cpu, counts = one_run(m, name)
                    runs.setdefault((name, version), []).append((cpu / counts[0], counts))
        print(f"CPU µs per accepted step, {args.rounds} interleaved rounds in one process "
              f"(before: {args.before})")
        for name in SCENES:
            per = {v: np.array([x[0] for x in runs[name, v]]) * 1e6 for v, _ in codes}
            counts = {v: runs[name, v][-1][1] for v, _ in codes}
            b, a = per["before"], per["after"]
            print(f"{name:>7}: steps (failed), residuals, Jacobians {counts['before']} → "
                  f"{counts['after']}; before min {b.min():.1f} median {np.median(b):.1f}, "
                  f"after min {a.min():.1f} median {np.median(a):.1f}; after/before: min "
                  f"{a.min() / b.min():.3f}, median {np.median(a) / np.median(b):.3f}")
        recorded = {v: record(m) for v, m in codes}
        spent: dict = {}
        for r in range(args.rounds):
            for version, m in codes if r % 2 == 0 else codes[::-1]:
                s, steps = replay(m, *recorded[version])
                spent.setdefault(version, []).append(np.array(s) * 1e6 / steps)
        print("callbacks of the plain run replayed (no SUNDIALS, no scikit-sundae), CPU µs "
              "per accepted step, the minimum over the rounds:")
        for version, _ in codes:
            s = np.array(spent[version]).min(axis=0)
            print(f"{version:>7}: residual hook {s[0]:.1f}, root function {s[1]:.1f}, "
                  f"Jacobian {s[2]:.1f}, all {s.sum():.1f}")
        calls, systems = recorded["after"]
        steps = replay(after, calls, systems)[1]
        alone = min(residual_alone(calls, systems) for _ in range(args.rounds))
        print(f"  the bound compiled residual alone at those states: {alone * 1e6 / steps:.1f}")
    us, n_calls = crossing(rounds=args.rounds)
    print(f"a scikit-sundae root-function crossing (801 unknowns): {us:.1f} µs per call "
          f"({n_calls} calls a run, the minimum of {args.rounds} runs with and without)")


if __name__ == "__main__":
    main()
