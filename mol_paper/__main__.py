"""The main job: immersion of coated MondiCF in demi water, a summary and a figure.

Run ``python -m mol_paper [--nodes N] [--out FILE.png]``.
"""

from __future__ import annotations

import argparse
import math
import sys
import textwrap

import numpy as np

import mol_paper as mp
from mol_paper import plots
from mol_paper.analysis.quantities import entry_time, mass_balance, t_fiber_50, t_fiber_95
from mol_paper.formats import check_output_path
from mol_paper.problem import presets as P

__all__ = ["main"]

PROG = "python -m mol_paper"
T_FIRST = 1e-5   # [s] the first output time after 0


class _UsageError(Exception):
    """A bad argument: one line ``python -m mol_paper: error: …``, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):   # one line, no usage dump
        raise _UsageError(message)


def _check(args) -> None:
    """The arguments checked before anything runs, as ``mol-paper run`` checks its own:
    the mesh as :class:`mol_paper.Mesh` takes it, a finite end time after the first
    output time, a figure file of a type matplotlib writes in a folder that exists."""
    from matplotlib.figure import Figure
    try:
        mp.Mesh(args.nodes)
    except ValueError as err:
        raise _UsageError(f"--nodes: {err}") from None   # as mol-paper run words it
    if not (math.isfinite(args.t_end) and args.t_end > T_FIRST):
        raise _UsageError(f"--t-end = {args.t_end:g} must be a finite time > {T_FIRST:g} s "
                          "(the first output time)")
    suffixes = tuple("." + k for k in Figure().canvas.get_supported_filetypes())
    try:
        check_output_path(args.out, suffixes, "--out")
    except ValueError as err:
        raise _UsageError(str(err)) from None



def _when(t: float) -> str:
    """A time the run may not have reached (nan): "–" then, as ``mol-paper run`` says."""
    return "– (not reached)" if np.isnan(t) else f"{t:.4g} s"

def main(argv=None) -> int:
    try:
        return _main(argv)
    except _UsageError as err:
        print(f"{PROG}: error: {err}", file=sys.stderr)
        return 2


def _main(argv) -> int:
    ap = _Parser(prog=PROG, formatter_class=argparse.RawDescriptionHelpFormatter,
                 description=textwrap.fill(
                     "The main job: immersion of MondiCF coated on both sides in demi water, "
                     "against plain MondiCF; prints a summary and saves a figure. For other "
                     "scenes: mol-paper run --help.", 80, break_on_hyphens=False))
    ap.add_argument("--nodes", type=int, default=mp.Mesh().n_nodes, metavar="N",
                    help="mesh nodes on the half sheet (default %(default)s)")
    ap.add_argument("--t-end", type=float, default=10.0, metavar="SECONDS",
                    help="simulated time [s] (default %(default)g)")
    ap.add_argument("--out", default="immersion_coated_mondicf.png", metavar="FILE",
                    help="figure path, any type matplotlib writes (default %(default)s)")
    args = ap.parse_args(argv)
    _check(args)

    coated = mp.Sheet(P.MONDI_CF, P.COATING, "both")
    plain = mp.Sheet(P.MONDI_CF)
    mesh = mp.Mesh(args.nodes)
    # 100 outputs per decade, so that the times read off by interpolation are sharp
    t = np.concatenate([[0.0], np.logspace(np.log10(T_FIRST), np.log10(args.t_end), 601)])
    sol = mp.simulate(mp.Immersion(coated, P.DW), args.t_end, t_eval=t, mesh=mesh)
    ref = mp.simulate(mp.Immersion(plain, P.DW), args.t_end, t_eval=t, mesh=mesh)
    onset, onset_plain = entry_time(sol), entry_time(ref)
    print("Immersion of MondiCF coated on both sides, demi water")
    delay = "" if np.isnan(onset) else f"; onset delay {onset - onset_plain:.4g} s"
    print(f"  liquid enters the paper at {_when(onset)} "
          f"(plain paper: {onset_plain:.3g} s{delay})")
    print(f"  mean fiber saturation 50 % at {_when(t_fiber_50(sol))}, "
          f"95 % at {_when(t_fiber_95(sol))}")
    print(f"  absorbed {sol.absorbed_volume[-1] * 1e6:.4g} ml/m², "
          f"max |mass balance error| / absorbed = {mass_balance(sol):.2e}")
    st = sol.stats
    print(f"  IDA: {st['steps']} steps, {st['residual_evaluations']} residual and "
          f"{st['jacobian_evaluations']} Jacobian evaluations, {st['wall_time']:.2f} s wall")
    plots.overview(sol, args.out)
    print(f"  figure: {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
