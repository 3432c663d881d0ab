"""Scenes as plain data: one registry of scene types, exact round trips, and the same
encoding as before the registry (the fingerprints of study files depend on it)."""

import dataclasses
import hashlib

import pytest

import mol_paper as mp
from mol_paper.problem import presets as P
from mol_paper.problem.scenes import SCENE_TYPES, scene_fields, scene_type
from mol_paper.problem.serialise import (
    RETENTION_LAWS,
    from_json,
    scene_from_dict,
    scene_to_dict,
    to_json,
)

BC = dataclasses.replace(P.MONDI_CF, retention=mp.BrooksCorey(2e-6, 1.1))
SCENES = {
    "Immersion": mp.Immersion(mp.Sheet(BC, P.COATING, "both"), P.DW, exploit_symmetry=False),
    "CurlTest": mp.CurlTest(mp.Sheet(P.MONDI_NF), P.ML4, dose=5e-6, face="bottom"),
    "Scene": mp.Scene(mp.Sheet(P.MONDI_CF, P.COATING, "top"), P.ML1,
                      (mp.Dose("top", 8.7e-6), mp.Bath("bottom", start=1.0))),
    "Wicking": mp.Wicking(BC, P.DW, 0.05, 90.0, stop_at=(0.04, 0.3)),
}
# sha1 of the JSON of each scene (Python's JSON with Infinity, as in study fingerprints;
# strict JSON): the encoding of the registry, which replaced the isinstance chain (fields
# added since, such as a liquid's density or a scene's initial state, are written only
# when they differ from their default, so older scenes encode as before)
ENCODED = {
    "Immersion": ("af689611df885566457b6b5957bc3c9d6b23f5a4",
                  "45697cac4e94777e8a8581529888d0d9eb456b8e"),
    "CurlTest": ("6e1accd13386a88c3c6f9dba9a8032d08bce82fe",
                 "6e1accd13386a88c3c6f9dba9a8032d08bce82fe"),
    "Scene": ("147ac3c4f32e56443248317cac03271cea040f11",
              "68cb9625314010f2ed90d0db6fc04ca7d0ccf213"),
    "Wicking": ("f8a6ae70fb71047b83e21738600a52745c1e638b",
                "f8a6ae70fb71047b83e21738600a52745c1e638b"),
}


def _sha1(text: str) -> str:
    return hashlib.sha1(text.encode()).hexdigest()


def test_every_registered_scene_type_has_a_case():
    assert set(SCENES) == set(SCENE_TYPES) == set(ENCODED)


@pytest.mark.parametrize("kind", list(SCENES))
def test_scene_round_trips_exactly_and_encodes_as_before(kind):
    scene = SCENES[kind]
    assert scene_type(scene) == kind
    d = scene_to_dict(scene)
    # (the initial state was added later: at its default, dry, it is not written)
    assert d["type"] == kind and set(scene_fields(kind)) - {"initial"} <= set(d)
    assert scene_from_dict(d) == scene
    # the demineralised water preset has had a density since (998 kg/m³, written because
    # it is not the default 1000): with the earlier preset's implicit 1000 the scene is
    # encoded as before
    if scene.liquid.name == "DW":
        scene = dataclasses.replace(scene, liquid=dataclasses.replace(scene.liquid,
                                                                      density=1000.0))
        d = scene_to_dict(scene)
    assert (_sha1(to_json(d, strict=False)), _sha1(to_json(d))) == ENCODED[kind]


def test_a_bottom_coated_sheet_round_trips():
    """The coating on the bottom face is written as ``coated_sides = "bottom"`` and read
    back to an equal scene (JSON included); the scenes above, which could be written
    before, keep their encoding (their hashes above)."""
    scene = mp.CurlTest(mp.Sheet(BC, P.COATING, "bottom"), P.ML4, face="bottom")
    d = scene_to_dict(scene)
    assert d["sheet"]["coated_sides"] == "bottom"
    assert scene_from_dict(d) == scene
    assert scene_from_dict(from_json(to_json(d))) == scene


def test_a_retention_law_is_named_by_its_class():
    d = scene_to_dict(SCENES["Immersion"])
    assert d["sheet"]["paper"]["retention"]["kind"] == "BrooksCorey"
    assert RETENTION_LAWS == {"BrooksCorey": mp.BrooksCorey, "VanGenuchten": mp.VanGenuchten}


def test_anything_but_a_registered_scene_is_refused_by_name():
    with pytest.raises(ValueError, match="is not an Immersion, CurlTest, Scene or Wicking"):
        scene_to_dict(P.DW)
    with pytest.raises(ValueError, match="base = .* is not an Immersion"):
        mp.sweep(P.DW, {"liquid.viscosity": [1e-3]}, t_end=1.0, workers=1)
    with pytest.raises(ValueError, match="'Droplet'"):
        scene_from_dict({**scene_to_dict(SCENES["CurlTest"]), "type": "Droplet"})
