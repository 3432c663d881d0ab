"""The compiled kernels (numba) against their Python source, the pure-Python path end
to end, and the step accounting of the IDA loop."""

import dataclasses
import importlib.util
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from mol_paper import presets as P
from mol_paper.laws import (
    BrooksCorey,
    VanGenuchten,
    brooks_corey,
    fibers,
    hydraulics,
    kernels,
    linear,
    regularisation,
    van_genuchten,
)
from mol_paper.transport import compiled

jit_only = pytest.mark.skipif(not kernels.JIT, reason="numba not installed or disabled")

RNG = np.random.default_rng(7)
U = np.concatenate([np.linspace(-0.2, 3.0, 301), RNG.uniform(0.85, 1.2, 200)])
LAW = regularisation.RegularisedLaw(linear.LinearRetention.of(P.MONDI_CF, P.DW))
COAT = regularisation.RegularisedLaw(linear.LinearRetention.of(P.COATING, P.DW))


def _cases():
    eps, w = LAW.slope, LAW.rounding
    s = regularisation.rounded_saturation(U, eps, w)[0]
    p = LAW.pressure(U)[0]
    pc = np.concatenate([p, [0.0, LAW.law.pc_min, LAW.law.pc_max, 2 * LAW.law.pc_max]])
    q = linear.LinearPressureInU(LAW.law).kernel_parameters()
    bc = BrooksCorey(2.0e-6, 1.1).law(P.MONDI_CF, P.DW)
    vg = VanGenuchten(1.2244e-6, 2.712).law(P.MONDI_CF, P.DW)
    pv = np.geomspace(0.5 * vg.pc_min, 2 * vg.pc_max, 300)
    pb = np.geomspace(0.5 * bc.pc_min, 2 * bc.pc_max, 300)
    v = np.linspace(-0.05, 1.05, 221)
    vg_l = VanGenuchten(alpha=3e-5, n=1.6, air_entry_pressure=2e3, l=-0.5).law(P.MONDI_CF,
                                                                                 P.DW)
    pl = np.geomspace(0.5 * vg_l.pc_min, 2 * vg_l.pc_max, 300)
    res = hydraulics.ResidualSaturationLaw(bc, 0.2)
    qr = res.kernel_parameters()
    s_e, ds_e = bc.saturation(pb), bc.saturation_derivative(pb)
    p_e, dp_e = bc.pressure_with_derivative(hydraulics._effective_of(U, qr))
    return [
        (regularisation._rounded_saturation, (U, eps, w)),
        (regularisation._rounded_saturation, (U, eps, 0.0)),
        (regularisation._rounded_inverse, (s, eps, w, s)),
        (regularisation._rounded_inverse, (s, eps, w, U + RNG.normal(0, 1e-3, U.size))),
        (linear._pressure_of_u, (U, q)),
        (linear._kirchhoff_of, (pc, q)),
        (linear._conductivity_of, (pc, q)),
        (brooks_corey._pressure_of_s, (U, bc.kernel_parameters())),
        (brooks_corey._kirchhoff_of, (pb, bc.kernel_parameters())),
        (brooks_corey._conductivity_of, (pb, bc.kernel_parameters())),
        (van_genuchten._pressure_of_s, (U, vg.kernel_parameters())),
        (van_genuchten._kirchhoff_of, (pv, vg.kernel_parameters())),
        (van_genuchten._conductivity_of, (pv, vg.kernel_parameters())),
        (van_genuchten._kirchhoff_of, (pl, vg_l.kernel_parameters())),
        (van_genuchten._conductivity_of, (pl, vg_l.kernel_parameters())),
        (hydraulics._effective_of, (U, qr)),
        (hydraulics._pressure_of_s, (U, p_e, dp_e, qr)),
        (hydraulics._saturation_of, (pb, s_e, ds_e, qr)),
        (fibers._fiber_state, (v, 1e-4, fibers.FIT_A, fibers.FIT_B)),
        (fibers._fiber_state, (v, 0.0, fibers.FIT_A, fibers.FIT_B)),
        (fibers._wetted_area_shape, (np.linspace(-0.1, 1.1, 121), 40.0)),
        (fibers._wetted_area_slope, (np.linspace(-0.1, 1.1, 121), 40.0)),
        (fibers._exchange_sign, (np.linspace(-1, 1, 21), np.linspace(1, -1, 21))),
    ]


@jit_only
@pytest.mark.parametrize("func, args", _cases(), ids=lambda x: getattr(x, "__name__", ""))
def test_compiled_kernel_equals_its_python_source(func, args):
    compiled = func(*args)
    source = func.py_func(*args)
    compiled = compiled if isinstance(compiled, tuple) else (compiled,)
    source = source if isinstance(source, tuple) else (source,)
    for a, b in zip(compiled, source, strict=True):
        # libm's and numpy's exp/log1p may differ in the last bit
        np.testing.assert_allclose(a, b, rtol=1e-14, atol=1e-300)


def test_inverse_of_the_rounding_both_paths():
    for law in (LAW, COAT):
        s = law.saturation(U)[0]
        for f in (regularisation._rounded_inverse, regularisation._rounded_inverse.py_func):
            u = f(s, law.slope, law.rounding, s)
            np.testing.assert_allclose(law.saturation(u)[0], s, rtol=0, atol=2e-15)


def test_scalar_inputs_take_the_python_path():
    p, dp = LAW.pressure(0.5)
    assert np.ndim(p) == 0 and p == pytest.approx(float(LAW.pressure(np.array([0.5]))[0][0]))
    assert np.ndim(fibers.wetted_area_shape(0.3, 40.0)) == 0


SCRIPT = """
import json, numpy as np, mol_paper as mp
from mol_paper import presets as P
sol = mp.simulate(mp.Immersion(mp.Sheet(P.MONDI_CF, P.COATING, "top"), P.DW), 1.0,
                  mesh=mp.Mesh(40), solver=mp.IDA(rtol=1e-8, atol=1e-10))
print(json.dumps(dict(jit=sol.stats["compiled_kernels"], t=sol.t.tolist(),
                      sf=sol.mean_fiber_saturation().tolist(),
                      mb=float(np.abs(sol.mass_balance_error).max() / sol.absorbed_volume[-1]))))
"""


def _run(jit: str) -> dict:
    env = dict(os.environ, MOL_PAPER_JIT=jit)
    out = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True,
                         text=True, check=True, timeout=600)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_pure_python_path_agrees_with_the_default_path():
    """MOL_PAPER_JIT=0 runs the same source as plain Python; at tight tolerance both
    paths give the same solution (they differ only by round-off, which moves IDA's step
    sequence)."""
    plain = _run("0")
    default = _run("1")
    assert plain["jit"] is False
    assert default["jit"] is (importlib.util.find_spec("numba") is not None)
    assert plain["t"] == default["t"]
    assert np.abs(np.subtract(plain["sf"], default["sf"])).max() < 1e-6
    assert plain["mb"] < 1e-6 and default["mb"] < 1e-6


def _hydraulic_laws():
    rep = dataclasses.replace
    vg_p = VanGenuchten(alpha=3e-5, n=1.6, air_entry_pressure=2e3, l=-0.5)
    media = {
        "linear": P.MONDI_CF,
        "linear S_r": rep(P.MONDI_CF, residual_saturation=0.2),
        "bc S_r": rep(P.MONDI_CF, retention=BrooksCorey(bubbling_pressure=2e5, lambda_=0.9),
                      residual_saturation=0.3),
        "vg l": rep(P.MONDI_CF, retention=vg_p),
        "vg l S_r k": rep(P.MONDI_CF, retention=vg_p, residual_saturation=0.1,
                          permeability=2e-14),
    }
    return {name: regularisation.RegularisedLaw(hydraulics.medium_law(m, P.DW))
            for name, m in media.items()}


@pytest.mark.parametrize("name", list(_hydraulic_laws()))
def test_the_compiled_dispatch_is_the_law(name):
    """The residual's per-layer dispatch (kind code + parameter array) gives the law's own
    p_c(u), Φ(p_c), K_p(p_c) and u(p_c), for each law and for each read in the effective
    saturation of a residual saturation (kind 3 around its inner law): measured within a
    few ulp (tolerance 1e-13 relative)."""
    law = _hydraulic_laws()[name]
    kind, q = law.law.kernel_kind, law.in_u.kernel_parameters()
    assert (kind == 3) == ("S_r" in name)
    u = np.concatenate([np.linspace(-0.05, 1.5, 311), RNG.uniform(0.0, 0.4, 100)])
    p, dp = law.pressure(u)
    got = np.array([compiled.layer_pressure(kind, q, 0, x) for x in u])
    np.testing.assert_allclose(got[:, 0], p, rtol=1e-13)
    np.testing.assert_allclose(got[:, 1], dp, rtol=1e-13)
    pc = np.concatenate([p, np.geomspace(0.5 * law.law.pc_min, 2.0 * law.law.pc_max, 200)])
    phi = np.array([compiled.layer_kirchhoff(kind, q, 0, x) for x in pc])
    np.testing.assert_allclose(phi, law.kirchhoff(pc), rtol=1e-13,
                               atol=1e-13 * np.abs(law.kirchhoff(pc)).max())
    k = np.array([compiled.layer_conductivity(kind, q, 0, x) for x in pc])
    np.testing.assert_allclose(k, law.kirchhoff_derivative(pc), rtol=1e-13, atol=1e-300)
    back = np.array([compiled.layer_u_at_pressure(kind, q, 0, x) for x in p])
    np.testing.assert_allclose(back, [law.u_at_pressure_scalar(x) for x in p], rtol=1e-13,
                               atol=1e-15)
    # and u(p_c(u)) = u where p_c(u) is one-to-one
    inside = (u > 1e-3) & (u < 1.4)
    np.testing.assert_allclose(back[inside, 0], u[inside], rtol=1e-9)
