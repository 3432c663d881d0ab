"""The compiled residual's CPU time per call, this checkout against another one, side by
side in one process: each scene's IDA run (200 nodes, to 10 s) is recorded with the
other checkout, and both evaluators replay its states in their order, in alternating
blocks (twelve each); prints the medians, minima and their ratios.

Usage: python benchmarks/residual_ab.py OTHER_CHECKOUT [SCENE ...]
       SCENE: plain, coated or curl (default: all three)
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]


def load(path: pathlib.Path):
    """``mol_paper`` of the checkout at ``path`` (any earlier one unloaded first)."""
    for k in [k for k in sys.modules if k == "mol_paper" or k.startswith("mol_paper.")]:
        del sys.modules[k]
    sys.path.insert(0, str(path))
    try:
        import mol_paper as mp
        from mol_paper import presets as P
        from mol_paper.simulate import _discretise
        from mol_paper.transport import dae
        from mol_paper.transport.options import TransportOptions
    finally:
        sys.path.pop(0)
    if not pathlib.Path(mp.__file__).is_relative_to(path):
        raise RuntimeError(f"mol_paper came from {mp.__file__}, not {path}")
    return mp, P, _discretise, dae, TransportOptions


def scenes(mp, P) -> dict:
    return {"plain": mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "none"), P.DW),
            "coated": mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "both"), P.DW),
            "curl": mp.CurlTest(mp.Sheet(P.MONDI_CF, P.COATING, "none"), P.ML4)}


def record(mods, name: str) -> list:
    """(y, ẏ, held faces) of every residual call of the scene's run."""
    mp, P, _, dae, _ = mods
    calls = []
    residual = dae.Discretisation.residual

    def hook(self, t, y, yp, res, wet):
        calls.append((y.copy(), yp.copy(), wet))
        return residual(self, t, y, yp, res, wet)
    dae.Discretisation.residual = hook
    try:
        t = np.concatenate([[0.0], np.logspace(-5, 1, 121)])
        mp.simulate(scenes(mp, P)[name], 10.0, t_eval=t, mesh=mp.Mesh(200))
    finally:
        dae.Discretisation.residual = residual
    return calls


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("other", type=pathlib.Path)
    ap.add_argument("scenes", nargs="*", default=["plain", "coated", "curl"])
    args = ap.parse_args()
    discs, states = {}, {}
    for label, path in (("other", args.other.resolve()), ("this", ROOT)):
        mods = load(path)
        mp, P, discretise, _, options = mods
        for name in args.scenes:
            if label == "other":
                states[name] = record(mods, name)
            discs[label, name] = discretise(scenes(mp, P)[name], mp.Mesh(200), options())[3]
    for name in args.scenes:
        calls = states[name]
        res = np.empty(len(calls[0][0]))
        per_call = {"other": [], "this": []}
        for block in range(12):
            for label in (("other", "this") if block % 2 == 0 else ("this", "other")):
                disc = discs[label, name]
                c = time.process_time()
                for y, yp, wet in calls:
                    disc.residual(0.0, y, yp, res, wet)
                per_call[label].append(1e6 * (time.process_time() - c) / len(calls))
        o, t = np.array(per_call["other"]), np.array(per_call["this"])
        print(f"{name}: {len(calls)} states; other {np.median(o):.2f} µs (min {o.min():.2f}), "
              f"this {np.median(t):.2f} µs (min {t.min():.2f}) per residual; this/other: "
              f"medians {np.median(t) / np.median(o):.3f}, minima {t.min() / o.min():.3f}")


if __name__ == "__main__":
    main()
