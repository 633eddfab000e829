import itertools

import numpy as np
import pytest

from delta_bt.world.objects import ObjectModel, ObjectSpec


def test_ten_objects_seven_transparent(catalogue):
    assert len(catalogue) == 10
    materials = [o.spec.material for o in catalogue.values()]
    assert materials.count("transparent") == 7 and materials.count("opaque") == 3


@pytest.mark.parametrize("name", ["wine_glass", "beaker", "erlenmeyer_flask", "graduated_cylinder", "glass_bottle",
                                  "measuring_cup", "measuring_jug", "cola_bottle", "juice_bottle", "mug"])
def test_meshes_are_watertight_in_the_canonical_frame(catalogue, name):
    obj = catalogue[name]
    mesh = obj.mesh
    assert mesh.is_watertight and mesh.volume > 0
    lo, hi = mesh.bounds
    assert lo[2] == pytest.approx(0.0, abs=1e-9) and hi[2] == pytest.approx(obj.height)
    if obj.rotationally_symmetric:
        np.testing.assert_allclose((lo[:2] + hi[:2]) / 2, [0.0, 0.0], atol=1e-3)
    assert obj.has_opening and obj.capacity_ml > 50
    lo_band, hi_band = obj.spec.grasp_band
    widths = 2 * np.asarray(obj.outer_radius_at(np.linspace(lo_band, hi_band, 20)))
    assert widths.max() < 0.106, "the grasp band must fit the 106 mm stroke"


def test_capacity_matches_a_cylinder(catalogue):
    beaker = catalogue["beaker"]  # inner radius 33 mm from 3 mm to 100 mm
    assert beaker.capacity_ml == pytest.approx(np.pi * 0.033**2 * 0.097 * 1e6, rel=2e-3)
    assert beaker.liquid_height(np.pi * 0.033**2 * 0.05 * 1e6) == pytest.approx(0.053, abs=5e-4)


def test_pour_threshold_falls_as_the_container_fills(catalogue):
    beaker = catalogue["beaker"]
    thresholds = [beaker.pour_threshold(v) for v in (20, 100, 200, 300)]
    assert all(a > b for a, b in itertools.pairwise(thresholds))
    # Full to the rim: pours at once; empty: never.
    assert beaker.pour_threshold(beaker.capacity_ml) == pytest.approx(0.0, abs=1e-6)
    assert beaker.pour_threshold(0.0) == pytest.approx(np.pi)


def test_mug_has_a_handle_and_no_symmetry(catalogue):
    mug = catalogue["mug"]
    assert not mug.rotationally_symmetric
    assert mug.mesh.bounds[1][0] > mug.rim_outer_radius + 0.02


def test_a_handle_widens_what_a_side_view_shows_only_where_it_points_sideways(catalogue):
    mug = catalogue["mug"]  # body 40 mm in radius, handle reaching to the footprint radius
    least, most = mug.widths_seen()
    assert least == pytest.approx(0.080)
    assert most == pytest.approx(0.040 + mug.footprint_radius) and mug.footprint_radius > 0.065
    beaker = catalogue["beaker"]
    assert beaker.widths_seen() == pytest.approx((2 * beaker.footprint_radius,) * 2)


def test_a_clusters_width_misfits_only_outside_what_the_object_shows(catalogue):
    from delta_bt.perception.segmentation import width_misfit

    mug, beaker = catalogue["mug"], catalogue["beaker"]
    for width in (0.080, 0.095, 0.040 + mug.footprint_radius):  # handle to the camera, aslant, sideways
        assert width_misfit(width, mug) == 0.0
    assert width_misfit(0.060, mug) == pytest.approx(0.25)  # 20 mm narrower than the 80 mm body
    assert width_misfit(0.040 + mug.footprint_radius + 0.008, mug) == pytest.approx(0.1)
    assert width_misfit(0.077, beaker) == pytest.approx(0.1)  # a body of revolution: |w - d| / d


def test_bad_profiles_are_refused():
    with pytest.raises(ValueError, match="start at"):
        ObjectSpec("x", "opaque", (1, 1, 1, 1), ((0.01, 0), (0.02, 0), (0.02, 0.1), (0, 0.1)), (0.0, 0.05))
    with pytest.raises(ValueError, match="grasp_band"):
        ObjectSpec("x", "opaque", (1, 1, 1, 1), ((0, 0), (0.02, 0), (0.02, 0.1), (0, 0.1)), (0.05, 0.2))


def test_solid_objects_have_no_opening():
    solid = ObjectModel("block", ObjectSpec("x", "opaque", (1, 1, 1, 1), ((0, 0), (0.02, 0), (0.02, 0.1), (0, 0.1)),
                                            (0.0, 0.05)))
    assert not solid.has_opening and solid.capacity_ml == 0.0
    assert solid.mesh.is_watertight


def test_the_stacked_hull_follows_the_profile_band_by_band(catalogue):
    # the graduated cylinder: its 80 mm foot (up to 12 mm, inside the first 20 mm band), then
    # its 40 mm tube up to 260 mm (the twelve bands of 20 mm joined: all 20 mm in radius)
    bands = catalogue["graduated_cylinder"].stacked_hull(step=0.02, merge=0.005)
    assert len(bands) == 2
    np.testing.assert_allclose(bands[0], (0.0, 0.02, 0.04), atol=1e-9)
    np.testing.assert_allclose(bands[1], (0.02, 0.26, 0.02), atol=1e-9)
    # a straight beaker is one band as wide as it is
    np.testing.assert_allclose(catalogue["beaker"].stacked_hull(), [(0.0, 0.10, 0.035)], atol=1e-9)
    # the mug's handle widens the bands it spans, and every band covers the mesh within it
    for name in ("mug", "cola_bottle", "wine_glass"):
        model = catalogue[name]
        bands = model.stacked_hull()
        assert np.isclose(bands[0][0], 0.0) and np.isclose(bands[-1][1], model.height)
        v = np.asarray(model.mesh.vertices)
        for z0, z1, r in bands:
            inside = (v[:, 2] >= z0) & (v[:, 2] <= z1)
            assert not inside.any() or np.hypot(v[inside, 0], v[inside, 1]).max() <= r + 1e-9
            assert model.outer_radius_at(np.linspace(z0, z1, 9)).max() <= r + 1e-9
    assert max(r for _, _, r in catalogue["mug"].stacked_hull()) > catalogue["mug"].outer_radius_at(0.05) + 0.02
