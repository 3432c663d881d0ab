"""The transport model against the independent Boltzmann similarity solution of
horizontal uptake (mol_paper.analysis.similarity): the sorptivity of every retention law."""

import dataclasses

import numpy as np
import pytest

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.analysis import similarity as sim
from mol_paper.analysis.fitting import with_fitted_law
from mol_paper.laws import VanGenuchten
from mol_paper.transport.stack import LayerStack


def test_constant_diffusivity_gives_the_erfc_sorptivity():
    # D constant: θ = Δθ erfc(λ/2√D), S = 2 Δθ √(D/π); the grid error falls with refinement
    errors = []
    for n in (300, 3000):
        theta = 0.4 * (1 - (1 - np.linspace(0, 1, n)) ** 2)   # dense at the face
        s, _ = sim.sorptivity_of_profile(theta, 3e-8 * theta)
        errors.append(abs(s / (2 * 0.4 * np.sqrt(3e-8 / np.pi)) - 1))
    assert errors[1] < 1e-5 and errors[1] < errors[0] / 10


def test_sharp_front_gives_washburn():
    # all the potential in a saturated zone (a step front): V = √(2 φ K p_f t/η)
    phi, k_pf_eta = 0.45, 2e-9
    s, lam = sim.sorptivity_of_profile([0.0, phi, phi], [0.0, 0.0, k_pf_eta])
    assert s == pytest.approx(np.sqrt(2 * phi * k_pf_eta), rel=1e-12)
    assert lam[1] == pytest.approx(s / phi, rel=1e-12)   # the front position


def _fiber_free(medium, **kw):
    # 2 mm thick: the front stays within the first fifth of the half sheet up to t = 1 s
    return dataclasses.replace(medium, thickness=2e-3, fiber_capacity=0.0,
                               fiber_diffusivity=0.0, **kw)


SHEETS = {
    "linear": _fiber_free(P.MONDI_CF),
    "brooks_corey": _fiber_free(with_fitted_law(P.MONDI_CF, mp.BrooksCorey)),
    "brooks_corey_burdine": _fiber_free(with_fitted_law(P.MONDI_CF, mp.BrooksCorey,
                                                        permeability="burdine")),
    "van_genuchten": _fiber_free(with_fitted_law(P.MONDI_CF, VanGenuchten)),
    # a law nearly flat at saturation: the default rounding once took 1.4 % off its uptake
    "van_genuchten_far_air_entry": _fiber_free(
        P.MONDI_CF, retention=VanGenuchten(1e-6, 2.5, air_entry_radius=1e-2)),
    # none at all ((α h_s)^n = 1e-12): the saturated zone begins inside the law
    "van_genuchten_no_air_entry": _fiber_free(
        P.MONDI_CF, retention=VanGenuchten(1e-6, 2.0, air_entry_pressure=0.0)),
}


def _uptake_per_face(medium, options=None, nodes=100):
    scene = mp.Immersion(mp.Sheet(medium), P.DW)
    t = np.array([0.0, 0.1, 1.0])
    sol = mp.simulate(scene, 1.0, t_eval=t, mesh=mp.Mesh(nodes), options=options)
    return 0.5 * sol.absorbed_volume[-1]   # V(1 s)/√(1 s), two faces


def _law(medium, options=None):
    options = options or mp.TransportOptions()
    scene = mp.Immersion(mp.Sheet(medium), P.DW)
    return LayerStack.of(scene, options.saturated_storage,
                         options.kink_smoothing).layers[0].retention


@pytest.mark.slow
@pytest.mark.parametrize("name", list(SHEETS))
def test_uptake_at_defaults_matches_the_regularisation_free_sorptivity(name):
    """V/√t at defaults within 0.1 % of the similarity solution of the unregularised law.

    Measured at 100 nodes, t = 1 s: −0.062 % (linear), −0.032 % (Brooks–Corey), −0.038 %
    (van Genuchten), −0.034 % (far air entry): the regularisation's own −0.06 … −0.09 %
    (similarity solutions of the regularised laws) plus the finite-volume error,
    +0.03 … +0.05 % at 100 nodes. Before the rounding was scaled by each law's own
    pressure length at saturation, the far-air-entry van Genuchten sheet was 1.36 % low.
    """
    medium = SHEETS[name]
    s0 = sim.sorptivity(_law(medium).law, medium.porosity, P.DW.viscosity)
    assert _uptake_per_face(medium) == pytest.approx(s0, rel=1e-3)


@pytest.mark.slow
def test_model_converges_to_the_similarity_solution_of_its_own_regularised_law():
    """A deliberately coarse rounding (kink_smoothing = 0.2) biases the equation the model
    solves, and the model follows that equation, not the scheme: its V/√t matches the
    similarity solution of the same regularised law to 0.1 % while it is off the
    unregularised one by 0.4 % (measured at 100 nodes: FV −0.39 %, similarity −0.43 %)."""
    medium = SHEETS["van_genuchten"]
    options = mp.TransportOptions(kink_smoothing=0.2)
    reg = _law(medium, options)
    s_reg = sim.sorptivity(reg.law, medium.porosity, P.DW.viscosity,
                           states=sim.regularised_states(reg))
    s0 = sim.sorptivity(reg.law, medium.porosity, P.DW.viscosity)
    v = _uptake_per_face(medium, options)
    assert v == pytest.approx(s_reg, rel=1e-3)
    assert s_reg / s0 - 1 < -3e-3
