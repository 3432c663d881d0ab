"""Writes regularisation_reference.npz: the regularised laws' values before they were unified.

Run once against commit e21b56c (where the linear law's regularisation was
``mol_paper.retention.RegularisedRetention`` and the Brooks–Corey / van Genuchten one
``mol_paper.laws.RegularisedLaw``): ``PYTHONPATH=<that checkout> python
make_regularisation_reference.py``. It imports those old paths on purpose and does not run
on later commits; ``tests/laws/test_regularisation.py`` compares the unified class with
the stored values bit for bit.
"""

from pathlib import Path

import numpy as np
from mol_paper.retention import LinearRetention, RegularisedRetention

from mol_paper import presets as P
from mol_paper.laws import BrooksCorey, RegularisedLaw, VanGenuchten

U = np.concatenate([[-0.05, -1e-9, 0.0], np.linspace(0.01, 0.99, 11),
                    [0.9, 0.95, 1.0 - 1e-9, 1.0, 1.0 + 1e-9, 1.01, 1.05, 1.2, 1.5, 1.9]])


def laws():
    m, c, dw = P.MONDI_CF, P.COATING, P.DW
    yield "linear_paper", RegularisedRetention(LinearRetention.of(m, dw))
    yield "linear_coating", RegularisedRetention(LinearRetention.of(c, dw))
    yield "linear_sharp", RegularisedRetention(LinearRetention.of(m, dw), 1e-4, 0.0)
    yield "bc_mualem", RegularisedLaw(BrooksCorey(2.0e-6, 1.1).law(m, dw))
    yield "bc_burdine", RegularisedLaw(BrooksCorey(2.0e-6, 1.1, permeability="burdine")
                                       .law(m, dw))
    yield "vg", RegularisedLaw(VanGenuchten(1.2244e-6, 2.712).law(m, dw))
    yield "vg_flat_air_entry", RegularisedLaw(
        VanGenuchten(1.2244e-6, 2.712, air_entry_radius=16 * 2.05e-6).law(m, dw))
    yield "vg_sharp", RegularisedLaw(VanGenuchten(4.3e-6, 1.4).law(m, dw), 1e-4, 0.0)


def table(reg):
    u = U * max(1.0, 0.5 * reg.u_wet)   # into the saturated zone, up to ~p_c = 0
    s, ds = reg.saturation(u)
    p, dp = reg.pressure(u)
    # pressures spanning the law's range and beyond, for the p_c-side methods
    pc = np.geomspace(0.5 * reg.law.pc_min, 2.0 * reg.law.pc_max, 25)
    scal = np.array([reg.pressure_scalar(float(x)) + reg.saturation_scalar(float(x))
                     for x in u])
    inv = np.array([reg.u_at_pressure_scalar(float(x))
                    + reg.saturation_at_pressure_scalar(float(x)) for x in pc])
    return dict(u=u, s=s, ds=ds, p=p, dp=dp, pc=pc,
                inverse=reg.inverse_saturation(s), inverse_guess=reg.inverse_saturation(
                    s, u + 1e-3), scalars=scal, at_pressure=inv,
                kirchhoff=reg.kirchhoff(pc), kirchhoff_derivative=reg.kirchhoff_derivative(pc),
                constants=np.array([reg.u_wet, reg.slope, reg.rounding, reg.saturation_length]))


if __name__ == "__main__":
    out = {f"{name}/{key}": v for name, reg in laws() for key, v in table(reg).items()}
    np.savez_compressed(Path(__file__).with_name("regularisation_reference.npz"), **out)
    print(len(out), "arrays")
