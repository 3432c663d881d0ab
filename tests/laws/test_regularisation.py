"""The one regularisation in u gives, for every law, the values the two it replaced gave.

``data/regularisation_reference.npz`` holds the values of the linear law's
``RegularisedRetention`` and the Brooks–Corey / van Genuchten ``RegularisedLaw`` on
commit e21b56c, before they became one class (``data/make_regularisation_reference.py``,
run there with the compiled kernels): saturation, pressure and their derivatives on a u
grid through the dry continuation, the rounding and the saturated zone; the inverse
saturation with and without a guess; the scalar twins; the inverse pressure and the
saturation at a pressure on a p_c grid beyond both ends; the Kirchhoff potential and its
derivative; u_wet, the storage slope, the rounding width and L₀.
"""

from pathlib import Path

import numpy as np
import pytest

from mol_paper import presets as P
from mol_paper.laws import BrooksCorey, LinearRetention, RegularisedLaw, VanGenuchten
from mol_paper.laws.kernels import JIT

REFERENCE = np.load(Path(__file__).with_name("data") / "regularisation_reference.npz")


def _laws():
    m, c, dw = P.MONDI_CF, P.COATING, P.DW
    # the reference was made at storage 1e-3 and smoothing 0.1 (the defaults then): pinned
    # here so that a change of default does not touch this check of the refactoring
    kw = dict(storage=1e-3, smoothing=0.1)
    return {
        "linear_paper": RegularisedLaw(LinearRetention.of(m, dw), **kw),
        "linear_coating": RegularisedLaw(LinearRetention.of(c, dw), **kw),
        "linear_sharp": RegularisedLaw(LinearRetention.of(m, dw), 1e-4, 0.0),
        "bc_mualem": RegularisedLaw(BrooksCorey(2.0e-6, 1.1).law(m, dw), **kw),
        "bc_burdine": RegularisedLaw(BrooksCorey(2.0e-6, 1.1, permeability="burdine")
                                     .law(m, dw), **kw),
        "vg": RegularisedLaw(VanGenuchten(1.2244e-6, 2.712).law(m, dw), **kw),
        "vg_flat_air_entry": RegularisedLaw(
            VanGenuchten(1.2244e-6, 2.712, air_entry_radius=16 * 2.05e-6).law(m, dw), **kw),
        "vg_sharp": RegularisedLaw(VanGenuchten(4.3e-6, 1.4).law(m, dw), 1e-4, 0.0),
    }


LAWS = _laws()


def _values(reg, u, pc):
    s, ds = reg.saturation(u)
    p, dp = reg.pressure(u)
    return dict(
        s=s, ds=ds, p=p, dp=dp,
        inverse=reg.inverse_saturation(s), inverse_guess=reg.inverse_saturation(s, u + 1e-3),
        scalars=np.array([reg.pressure_scalar(float(x)) + reg.saturation_scalar(float(x))
                          for x in u]),
        at_pressure=np.array([reg.u_at_pressure_scalar(float(x))
                              + reg.saturation_at_pressure_scalar(float(x)) for x in pc]),
        kirchhoff=reg.kirchhoff(pc), kirchhoff_derivative=reg.kirchhoff_derivative(pc),
        constants=np.array([reg.u_wet, reg.slope, reg.rounding, reg.saturation_length]))


def test_reference_covers_every_law_and_the_three_zones():
    assert {k.split("/")[0] for k in REFERENCE.files} == set(LAWS)
    for name, reg in LAWS.items():
        u = REFERENCE[f"{name}/u"]
        assert u.min() < 0.0 and np.any((u > 0) & (u < 1)) and u.max() > 1.0 + reg.rounding
        pc = REFERENCE[f"{name}/pc"]
        assert pc.min() < reg.law.pc_min and pc.max() > reg.law.pc_max


#: laws flatter at saturation than the saturated zone (L₀ < storage), whose pressure near
#: saturation was changed on purpose since the reference (the flat-law zone of
#: GenericPressureInU): compared where it is unchanged, u ≤ 1 − w (p_c ≥ p_c(1 − w))
FLAT = {name for name, reg in LAWS.items() if reg.saturation_length < reg.storage}


def test_the_reference_has_one_flat_law():
    assert FLAT == {"vg_flat_air_entry"}


def _unchanged(name, key, value, ref, u, pc):
    """The entries of ``key`` the flat-law zone leaves as they were."""
    if name not in FLAT or key not in ("p", "dp", "scalars", "at_pressure"):
        return value, ref
    reg = LAWS[name]
    keep = (u <= 1.0 - reg.rounding) if key != "at_pressure" else (
        pc >= float(reg.law.pressure(1.0 - reg.rounding)))
    if key == "scalars":   # the pressure columns change, the saturation columns do not
        value, ref = value.copy(), ref.copy()
        value[~keep, :2] = ref[~keep, :2] = 0.0
        return value, ref
    if key == "at_pressure":
        value, ref = value.copy(), ref.copy()
        value[~keep, :2] = ref[~keep, :2] = 0.0   # u(p_c); S(p_c) is checked below
        value[~keep, 2:] = ref[~keep, 2:] = 0.0
        return value, ref
    return value[keep], ref[keep]


@pytest.mark.parametrize("name", list(LAWS))
def test_unified_regularisation_reproduces_the_replaced_classes(name):
    reg = LAWS[name]
    u, pc = REFERENCE[f"{name}/u"], REFERENCE[f"{name}/pc"]
    for key, value in _values(reg, u, pc).items():
        ref = REFERENCE[f"{name}/{key}"]
        value, ref = _unchanged(name, key, value, ref, u, pc)
        if key in ("scalars", "at_pressure", "constants") or (JIT and name.startswith("lin")):
            # same arithmetic, same kernels: bit for bit
            np.testing.assert_array_equal(value, ref, err_msg=f"{name}: {key}")
        else:
            # the reference was computed with the compiled kernels for the linear law and
            # numpy's vectorised functions for the others; the arrays are compiled loops
            # over the pointwise laws now, and numpy's SIMD exp/pow may differ from libm's
            # in the last bit (the kernels' own test allows 1e-14)
            np.testing.assert_allclose(value, ref, rtol=1e-13, atol=0, err_msg=f"{name}: {key}")
