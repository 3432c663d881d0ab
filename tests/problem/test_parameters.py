import dataclasses
import math

import pytest

import mol_paper as mp
from mol_paper import presets as P


def test_presets_match_thesis_tables():
    assert P.MONDI_CF.thickness == pytest.approx(89.4e-6)
    assert P.MONDI_NF.r_min == pytest.approx(0.5e-6)
    assert P.COATING.contact_angle_deg == 45.0
    assert P.ML4.viscosity == pytest.approx(1.7e-3)
    assert P.paper("mondicf") is P.MONDI_CF
    assert P.liquid("ML4") is P.ML4
    assert P.coating("Coating") is P.COATING
    with pytest.raises(ValueError, match="unknown liquid"):
        P.liquid("ink")


@pytest.mark.parametrize("field,value", [
    ("thickness", -1e-6), ("thickness", math.nan), ("porosity", 0.0), ("porosity", 1.0),
    ("contact_angle_deg", 90.0), ("contact_angle_deg", -1.0), ("r_min", 0.0),
    ("fiber_diffusivity", -1e-12), ("c_perm", 0.0), ("chi_E", 0.0),
])
def test_medium_validation_names_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        dataclasses.replace(P.MONDI_CF, **{field: value})


def test_r_min_below_r_max():
    with pytest.raises(ValueError, match="r_min"):
        dataclasses.replace(P.MONDI_CF, r_min=3e-6)


@pytest.mark.parametrize("field,value", [("viscosity", 0.0), ("surface_tension", -0.01),
                                         ("viscosity", math.inf)])
def test_liquid_validation(field, value):
    with pytest.raises(ValueError, match=field):
        dataclasses.replace(P.DW, **{field: value})


def test_sheet_layers_and_symmetry():
    assert mp.Sheet(P.MONDI_CF).is_symmetric
    both = mp.Sheet(P.MONDI_CF, P.COATING, "both")
    assert [r for r, _ in both.layers] == ["coating", "paper", "coating"]
    assert both.thickness == pytest.approx(89.4e-6 + 30e-6)
    top = mp.Sheet(P.MONDI_CF, P.COATING, "top")
    assert not top.is_symmetric
    assert [r for r, _ in top.layers] == ["paper", "coating"]
    # the coating on the bottom face (z = 0): the mirror image of the top-coated stack
    bottom = mp.Sheet(P.MONDI_CF, P.COATING, "bottom")
    assert not bottom.is_symmetric
    assert bottom.layers == top.layers[::-1]
    assert bottom.thickness == top.thickness
    with pytest.raises(ValueError, match="'none', 'top', 'bottom', 'both'"):
        mp.Sheet(P.MONDI_CF, P.COATING, "left")
    with pytest.raises(ValueError, match="coating"):
        mp.Sheet(P.MONDI_CF, None, "bottom")
    with pytest.raises(ValueError, match="coated_sides"):
        mp.Sheet(P.MONDI_CF, P.COATING, "left")
    with pytest.raises(ValueError, match="coating"):
        mp.Sheet(P.MONDI_CF, None, "top")


def test_a_coating_without_coated_sides_is_refused_not_dropped():
    """``Sheet(paper, coating)`` used to give an uncoated sheet without a word: no face
    is the obvious one, so the sides must be said; an explicit "none" keeps the medium
    unused (a study varying the coated sides of a coated sheet needs that)."""
    with pytest.raises(ValueError, match=r"Sheet.coated_sides = None \(not given\) with a "
                       r"coating \(Medium 'Coating'\): pass coated_sides='top', 'bottom' or "
                       r"'both'"):
        mp.Sheet(P.MONDI_CF, P.COATING)
    with pytest.raises(ValueError, match="coated_sides = None"):
        mp.Sheet(P.MONDI_CF, coating=P.COATING, coated_sides=None)
    kept = mp.Sheet(P.MONDI_CF, P.COATING, "none")
    assert kept.coating == P.COATING and [r for r, _ in kept.layers] == ["paper"]
    plain = mp.Sheet(P.MONDI_CF)
    assert plain.coated_sides == "none" and plain == mp.Sheet(P.MONDI_CF, None, "none")
    # varying a sheet keeps its sides: a coating medium added to an uncoated sheet (the
    # first of two parameter changes) and a coated sheet's sides switched off
    assert dataclasses.replace(plain, coating=P.COATING).layers == plain.layers
    both = mp.Sheet(P.MONDI_CF, P.COATING, "both")
    assert dataclasses.replace(both, coated_sides="none").layers == plain.layers
    # the reverse, a coated side without a coating, says what to give
    with pytest.raises(ValueError, match=r"Sheet.coating = None must be a Medium when "
                       r"coated_sides = 'both': pass coating="):
        mp.Sheet(P.MONDI_CF, None, "both")


@pytest.mark.parametrize("sides", ["none", "top", "both"])
def test_a_coating_that_is_not_a_medium_is_refused(sides):
    """A preset's name is not a Medium (it was kept, unused, with coated_sides='none')."""
    with pytest.raises(ValueError, match="Sheet.coating = 'Coating' must be a Medium or None"):
        mp.Sheet(P.MONDI_CF, "Coating", sides)


def test_a_coating_with_fibers_is_refused_on_construction():
    """A coating layer has pores only: a fibrous coating medium is refused by the Sheet,
    naming its fiber fields (a run used to fail in the discretisation with "two fibrous
    layers share a node; not supported")."""
    fibrous = dataclasses.replace(P.COATING, fiber_capacity=0.2, fiber_diffusivity=1e-11)
    for sides in ("top", "both", "none"):
        with pytest.raises(ValueError, match=r"Sheet.coating = Medium 'Coating' has fibers "
                           r"\(fiber_capacity = 0.2, fiber_diffusivity = 1e-11\)"):
            mp.Sheet(P.MONDI_CF, fibrous, sides)
    # either switch off is a coating without fibers
    mp.Sheet(P.MONDI_CF, dataclasses.replace(fibrous, fiber_diffusivity=0.0), "top")


def test_fiber_switches():
    assert P.MONDI_CF.has_fibers
    assert not P.COATING.has_fibers
    assert not dataclasses.replace(P.MONDI_CF, fiber_diffusivity=0.0).has_fibers
    assert not dataclasses.replace(P.MONDI_CF, fiber_capacity=0.0).has_fibers
    assert P.MONDI_CF.fiber_volume_fraction == pytest.approx(0.164 * (1 - 0.4518))
