"""Backward Euler's liquid balance over many stall-accepted steps (MondiNF curl test).

Nearly every step of the plain MondiNF curl test is accepted by a stall rule at the
residual's round-off floor; this prints, per run, |mass_balance_error| / absorbed volume
(largest over the outputs and final), the steps, the steps accepted on a stall rule, how
many of them had their balance made exact, the Newton iterations, the absorbed volume
and the final curvature (docs/backward_euler.md, "The balance of stall-accepted steps").

    python benchmarks/backward_euler_balance.py
"""

from __future__ import annotations

import numpy as np

import mol_paper as mp
from mol_paper import presets as P

CASES = (("MONDI_NF", 200, 100.0, dict(dt=1.0)),
         ("MONDI_NF", 800, 2.0, dict(dt=1e-2)),
         ("MONDI_NF", 800, 100.0, dict(dt=10.0)),
         ("MONDI_NF", 800, 2.0, dict(dt=1e-3)),
         ("MONDI_NF", 800, 10.0, dict(dt=1e-4, growth=1.05)),
         ("MONDI_CF", 800, 2.0, dict(dt=1e-2)))


def main() -> None:
    for paper, nodes, t_end, kw in CASES:
        sol = mp.simulate(mp.CurlTest(mp.Sheet(getattr(P, paper)), P.ML4), t_end,
                          mesh=mp.Mesh(nodes), solver=mp.BackwardEuler(**kw))
        mb = np.abs(sol.mass_balance_error) / sol.absorbed_volume[-1]
        st = sol.stats
        print(f"{paper} Mesh({nodes}) {kw} to {t_end:g} s: max {mb.max():.2e} final "
              f"{mb[-1]:.2e}; steps {st['steps']}, stall-accepted "
              f"{st['newton_stagnations']}, balance made exact "
              f"{st.get('balance_corrections', '-')}, iterations {st['newton_iterations']} "
              f"(max {st['newton_iterations_max']}), absorbed {sol.absorbed_volume[-1]:.15e} m, "
              f"kappa {sol.curvature[-1]:.12e} 1/m", flush=True)


if __name__ == "__main__":
    main()
