"""Starting from a conditioned sheet: the initial state's validation, serialisation and
parameter paths; the integrators start from it; the mass balance counts what entered;
strain and curvature are relative to it; the moisture-content recipe."""

import dataclasses

import numpy as np
import pytest
from tolerances import MASS_BALANCE

import mol_paper as mp
from mol_paper import presets as P
from mol_paper.problem.serialise import scene_from_dict, scene_to_dict
from mol_paper.studies.paths import ParameterPathError, apply, apply_path, read_path

PLAIN = mp.Sheet(P.MONDI_CF)
TOP = mp.Sheet(P.MONDI_CF, P.COATING, "top")
MESH = mp.Mesh(40)
CF = P.MONDI_CF


# ---------------------------------------------------------------- the parameters

@pytest.mark.parametrize("kw, match", [
    (dict(pore_saturation=1.0), r"InitialState.pore_saturation = 1.0 .*\[0.0, 1.0\)"),
    (dict(pore_saturation=-0.1), r"pore_saturation = -0.1"),
    (dict(fiber_saturation=1.2), r"InitialState.fiber_saturation = 1.2 .*\[0.0, 1.0\]"),
    (dict(fiber_saturation={"paper": 1.5}), r"fiber_saturation\['paper'\] = 1.5"),
    (dict(pore_saturation={"fibres": 0.1}), "unknown layer 'fibres'"),
    (dict(fiber_saturation="wet"), "not a number"),
])
def test_initial_state_is_validated_by_name(kw, match):
    with pytest.raises(ValueError, match=match):
        mp.InitialState(**kw)


def test_initial_state_must_fit_the_sheet():
    with pytest.raises(ValueError, match="names the layer 'coating', which this sheet"):
        mp.Immersion(PLAIN, P.DW, initial=mp.InitialState(pore_saturation={"coating": 0.1}))
    with pytest.raises(ValueError, match=r"fiber_saturation\['coating'\] = 0.2: the coating "
                                         "has no fibers"):
        mp.CurlTest(TOP, P.ML4, initial=mp.InitialState(fiber_saturation={"coating": 0.2}))
    no_fibers = mp.Sheet(dataclasses.replace(CF, fiber_diffusivity=0.0))
    with pytest.raises(ValueError, match="no layer of this sheet has fibers"):
        mp.Immersion(no_fibers, P.DW, initial=mp.InitialState(fiber_saturation=0.3))
    with pytest.raises(ValueError, match="must be an InitialState"):
        mp.Immersion(PLAIN, P.DW, initial=0.3)
    # uniform S_f0 applies to the layers with fibers: fine on a coated sheet
    mp.CurlTest(TOP, P.ML4, initial=mp.InitialState(0.1, 0.4))


def test_initial_state_is_saved_with_the_scene_and_hashable():
    initial = mp.InitialState(pore_saturation={"paper": 0.1, "coating": 0.3},
                              fiber_saturation=0.5)
    for scene in (mp.CurlTest(TOP, P.ML4, initial=initial),
                  mp.Immersion(TOP, P.DW, initial=initial),
                  mp.Scene(TOP, P.ML1, (mp.Dose("top", 8.7e-6),), initial=initial)):
        d = scene_to_dict(scene)
        assert d["initial"] == {"pore_saturation": {"paper": 0.1, "coating": 0.3},
                                "fiber_saturation": 0.5}
        assert scene_from_dict(d) == scene
    assert hash(initial) == hash(mp.InitialState({"coating": 0.3, "paper": 0.1}, 0.5))
    assert "initial" not in scene_to_dict(mp.Immersion(PLAIN, P.DW))   # dry: not written


def test_initial_state_paths():
    scene = mp.CurlTest(TOP, P.ML4)
    s = apply_path(scene, "initial.fiber_saturation", "0.4")
    assert s.initial == mp.InitialState(fiber_saturation=0.4)
    assert read_path(s, "initial.fiber_saturation") == 0.4
    s = apply_path(s, "initial.pore_saturation.coating", 0.2)
    assert s.initial.pore_saturation == {"paper": 0.0, "coating": 0.2}
    assert read_path(s, "initial.pore_saturation.coating") == 0.2
    s = apply_path(s, "initial.fiber_saturation.paper", 0.6)
    assert s.initial.fiber_saturation == {"paper": 0.6}   # (the coating has no fibers)
    assert apply_path(s, "initial", "dry").initial == mp.InitialState()
    assert apply_path(scene, "initial", {"fiber_saturation": 0.3}).initial.fiber_saturation == 0.3
    with pytest.raises(ParameterPathError, match="unknown parameter 'initial.moisture'"):
        apply_path(scene, "initial.moisture", 0.1)
    with pytest.raises(ValueError, match=r"'initial.pore_saturation': .* = 1.0 is outside"):
        apply(scene, {"initial.pore_saturation": 1.0})


# ---------------------------------------------------------------- runs

def _run(scene, t_end=0.5, **kw):
    return mp.simulate(scene, t_end, mesh=MESH, **kw)


def test_an_explicit_dry_state_is_the_default_run_bit_for_bit():
    a = _run(mp.CurlTest(TOP, P.ML4))
    b = _run(mp.CurlTest(TOP, P.ML4, initial=mp.InitialState(0.0, {"paper": 0.0})))
    for name in ("absorbed_volume", "liquid_volume", "pore_saturation", "fiber_saturation",
                 "curvature", "mass_balance_error"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert a.initial_liquid_volume == 0.0 and a.events == b.events


@pytest.mark.parametrize("solver", [mp.IDA(), mp.BackwardEuler(dt=1e-2)], ids=["ida", "be"])
def test_a_run_starts_from_the_initial_state_and_counts_only_what_entered(solver):
    s_p0, s_f0 = {"paper": 0.3, "coating": 0.1}, 0.4
    scene = mp.CurlTest(TOP, P.ML4, initial=mp.InitialState(s_p0, s_f0))
    sol = _run(scene, 8.0, solver=solver, t_eval=np.array([0.0, 1e-3, 0.01, 0.1, 1.0, 8.0]))
    paper, coating = sol.layer == "paper", sol.layer == "coating"
    inside = sol.z < 0.9 * CF.thickness            # away from the wetted top face
    np.testing.assert_allclose(sol.pore_saturation[0, paper & inside], 0.3, rtol=1e-12)
    np.testing.assert_allclose(sol.fiber_saturation[0, paper], 0.4, rtol=1e-12)
    assert np.all(sol.pore_saturation[0, coating][:-1] > 0.099)
    held = CF.porosity * 0.3 * CF.thickness + CF.fiber_volume_fraction * 0.4 * CF.thickness \
        + P.COATING.porosity * 0.1 * P.COATING.thickness
    assert sol.initial_liquid_volume == pytest.approx(held, rel=1e-12)
    # the balance counts what entered through the top (not the liquid already held), to
    # the round-off floor (measured 5.8e-16 IDA, 4.1e-14 backward Euler)
    assert np.abs(sol.mass_balance_error).max() <= MASS_BALANCE * sol.absorbed_volume[-1]
    np.testing.assert_allclose(sol.liquid_volume + sol.excess_liquid_volume,
                               held + sol.absorbed_volume, rtol=1e-10)
    # the dose (8.7 ml/m²) is taken up in full, later than from dry (2.02 s: the wet paper
    # draws less), and the curl is relative to t = 0. Measured 5.1540 s (IDA) and 5.1602 s
    # (backward Euler at Δt = 1e-2 s, first order: 1.2e-3 later): 2e-3 holds both
    assert sol.events["dose_absorbed"] == pytest.approx(5.154, rel=2e-3)
    assert sol.absorbed_volume[-1] == pytest.approx(mp.CurlTest(TOP, P.ML4).dose, rel=1e-4)
    assert sol.strain[0] == 0.0 and sol.curvature[0] == 0.0


def test_strain_is_relative_to_the_initial_fibers():
    """Plain paper (one material): the laminate's ε0 = ∫E ε_h/∫E, so the strain relative
    to the initial fibers is that from dry minus β φ_f S_f0, with the modulus at the
    actual S_f in both."""
    s_f0 = 0.5
    sol = _run(mp.Immersion(PLAIN, P.DW, initial=mp.InitialState(0.0, s_f0)), 1.0)
    from_dry = mp.sheet_response(PLAIN, sol.z, sol.layer, sol.fiber_saturation)[0]
    np.testing.assert_allclose(sol.strain, from_dry - CF.hygro_coefficient
                               * CF.fiber_capacity * s_f0, rtol=0, atol=1e-15)
    assert sol.strain[0] == 0.0 and sol.strain[-1] > 0.0
    ref = mp.sheet_response(PLAIN, sol.z, sol.layer, sol.fiber_saturation,
                            reference_fiber_saturation=s_f0)[0]
    np.testing.assert_array_equal(ref, sol.strain)


def test_full_fibers_take_nothing_up_and_the_pores_fill():
    """S_f0 = 1: the fibers hold their capacity, so a long immersion takes up the
    pores' room alone, φ_p H (1 − S_p0), plus the saturated zone's pseudo-compressed
    excess, which a sheet held at p_c = 0 throughout has in full: 1e-3 of the pore
    volume (measured to 1e-12 of it; which side of it is round-off)."""
    s_p0 = 0.25
    sol = _run(mp.Immersion(PLAIN, P.DW, initial=mp.InitialState(s_p0, 1.0)), 5.0)
    room = CF.porosity * CF.thickness * (1 - s_p0)
    assert sol.liquid_volume[-1] - sol.initial_liquid_volume == pytest.approx(room, rel=1e-6)
    assert sol.absorbed_volume[-1] - room == pytest.approx(1e-3 * CF.porosity * CF.thickness,
                                                            rel=1e-9)
    np.testing.assert_allclose(sol.fiber_saturation[:, sol.layer == "paper"], 1.0, atol=1e-9)
    np.testing.assert_allclose(sol.strain, 0.0, atol=1e-15)   # fibers did not change


def test_a_sweep_varies_the_initial_fiber_saturation():
    base = mp.Immersion(PLAIN, P.DW)
    result = mp.sweep(base, {"initial.fiber_saturation": [0.0, 0.5]}, t_end=0.5, mesh=MESH,
                      quantities=["strain_final"], workers=1, progress=False)
    assert [r.ok for r in result] == [True, True]
    dry, moist = (r.quantities["strain_final"] for r in result)
    assert 0.0 < moist < dry   # less room left to swell into


def test_saved_solutions_keep_the_initial_liquid(tmp_path):
    pytest.importorskip("xarray")
    sol = _run(mp.CurlTest(PLAIN, P.ML4, initial=mp.InitialState(0.2, 0.3)), 0.1)
    sol.save(tmp_path / "s.nc")
    back = mp.load(tmp_path / "s.nc")
    assert back.initial_liquid_volume == sol.initial_liquid_volume > 0
    assert back.scene == sol.scene
    np.testing.assert_array_equal(back.mass_balance_error, sol.mass_balance_error)
    np.testing.assert_array_equal(back.strain, sol.strain)


# ---------------------------------------------------------------- moisture content

def test_fiber_saturation_from_moisture():
    # default: cell walls of cellulose (1500 kg/m³) fill (1 − φ_f) of the fiber volume
    s = mp.fiber_saturation_from_moisture(CF, 0.07)
    assert s == pytest.approx(0.07 * 1500 * (1 - 0.164) / (1000 * 0.164), rel=1e-14)
    assert s == pytest.approx(0.535, abs=5e-4)
    # round trip: the fibers then hold X g per g of dry fiber
    chi_f = CF.fiber_capacity * (1 - CF.porosity) * s        # volume per sheet volume
    dry = 1500 * (1 - CF.fiber_capacity) * (1 - CF.porosity)   # dry fiber kg per m³
    assert 1000 * chi_f / dry == pytest.approx(0.07, rel=1e-14)
    # with the sheet's apparent density (grammage / thickness)
    rho_s = 80e-3 / CF.thickness
    s2 = mp.fiber_saturation_from_moisture(CF, 0.07, sheet_density=rho_s)
    assert 1000 * CF.fiber_capacity * (1 - CF.porosity) * s2 / rho_s == pytest.approx(0.07)
    with pytest.raises(ValueError, match=r"more than the fibers of MondiCF hold \(0.130781 g/g"):
        mp.fiber_saturation_from_moisture(CF, 0.2)
    with pytest.raises(ValueError, match="has no fibers"):
        mp.fiber_saturation_from_moisture(P.COATING, 0.05)
    with pytest.raises(ValueError, match="moisture_content = -0.1"):
        mp.fiber_saturation_from_moisture(CF, -0.1)


def test_the_largest_moisture_the_message_and_docstring_print_is_accepted():
    """The capacity ρ_l φ_f/(ρ_w (1 − φ_f)) = 0.13078149920... g/g was printed as
    0.1308 (and 0.131 in the docstring), both refused: the message gives 6 digits, and
    what it gives is accepted (S_f = 1); beyond 1e-6 of it (relative) is refused."""
    most = 1000 * CF.fiber_capacity / (1500 * (1 - CF.fiber_capacity))
    with pytest.raises(ValueError, match=r"hold \(0.130781 g/g at S_f = 1\)"):
        mp.fiber_saturation_from_moisture(CF, 0.1308)
    assert mp.fiber_saturation_from_moisture(CF, 0.130781) == pytest.approx(1.0, abs=1e-5)
    assert mp.fiber_saturation_from_moisture(CF, most) == 1.0
    assert mp.fiber_saturation_from_moisture(CF, most * (1 + 5e-7)) == 1.0
    with pytest.raises(ValueError, match="more than the fibers"):
        mp.fiber_saturation_from_moisture(CF, most * (1 + 2e-6))
    doc = mp.fiber_saturation_from_moisture.__doc__
    printed = float(doc.split("(1 − φ_f))`` = ")[1].split()[0])
    assert mp.fiber_saturation_from_moisture(CF, printed) == pytest.approx(1.0, abs=1e-5)


def test_a_fiber_level_met_at_the_start_is_reached_at_time_zero():
    """From fibers half full, t_fiber_50 is the start (0 s), not the ~1e-14 s that a
    crossing read off the mean's rounding gave (the mean of the uniform 0.5 profile on
    the default mesh came out 0.49999999999999983); a level the start misses by more
    than round-off is still interpolated, and one never reached is nan."""
    from mol_paper.analysis.quantities import t_fiber_50, t_fiber_95
    scene = mp.Immersion(mp.Sheet(P.MONDI_CF), P.DW,
                         initial=mp.InitialState(fiber_saturation=0.5))
    sol = mp.simulate(scene, 1e-3, t_eval=np.linspace(0.0, 1e-3, 5))
    assert abs(sol.mean_fiber_saturation()[0] - 0.5) < 1e-15
    assert t_fiber_50(sol) == 0.0 and np.isnan(t_fiber_95(sol))
    t = sol.t
    assert sol.time_to(np.array([0.5 - 2e-16, 0.6, 0.7, 0.8, 0.9]), 0.5) == 0.0
    assert sol.time_to(np.array([0.5 - 1e-6, 0.6, 0.7, 0.8, 0.9]), 0.5) == pytest.approx(
        t[0] + 1e-6 / (0.1 + 1e-6) * (t[1] - t[0]), rel=1e-9, abs=0.0)


def test_the_penetration_time_is_read_above_the_initial_paper_saturation():
    """``t_penetration`` is the first time a paper S_p exceeds its initial value by 1e-3.
    Paper under both coatings that starts at S_p0 = 0.2 was counted as wetted at the
    first output (it is above 1e-3 from the start); it first loses liquid to the
    coating, whose finer pores pull harder at the same saturation, and rises past
    0.201 only after the liquid from the bath has crossed the coating. From the dry
    start the reading is the level itself."""
    from mol_paper.analysis.quantities import ENTRY_LEVEL, penetration_time
    coated = mp.Sheet(P.MONDI_CF, P.COATING, "both")
    t = np.geomspace(1e-4, 1.5, 300)
    runs = {s0: mp.simulate(mp.Immersion(coated, P.DW,
                                         initial=mp.InitialState(pore_saturation=s0)),
                            t[-1], t_eval=t, mesh=MESH) for s0 in (0.0, 0.2)}
    peak = {s0: sol.pore_saturation[:, sol.layer == "paper"].max(axis=1)
            for s0, sol in runs.items()}
    dry, damp = penetration_time(runs[0.0]), penetration_time(runs[0.2])
    assert dry == runs[0.0].time_to(peak[0.0], ENTRY_LEVEL)
    assert np.all(peak[0.0][t < dry] < ENTRY_LEVEL)
    assert damp > dry > 0.0
    assert damp == runs[0.2].time_to(peak[0.2], 0.2 + ENTRY_LEVEL)
    before = t < damp
    assert peak[0.2][0] < 0.2 and np.all(peak[0.2][before] <= 0.2 + ENTRY_LEVEL)
    assert peak[0.2][~before][0] > 0.2 + ENTRY_LEVEL
