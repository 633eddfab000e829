"""Where an object stands, from the foot (or the top) of its mask: the footprint circle touches the
support plane's line of the mask's lowest image row, wherever the object is in the view."""

import numpy as np
import pytest

from delta_bt import geometry as geo
from delta_bt.perception.footprint import standing_on_foot

K = np.array([[320.0, 0, 320], [0, 320.0, 180], [0, 0, 1]])
SHAPE = (360, 640)
#: A camera 0.38 m over the table at x = 0.3, looking 45 degrees down along +x.
T_BASE_CAM = geo.look_at(np.array([0.3, 0.0, 0.38]), np.array([0.68, 0.0, 0.0]))


def _disc_mask(centre, radius, z, height):
    """The pixels of a vertical cylinder's outline (its circles at ``z`` and ``z + height``, densely sampled)."""
    a = np.linspace(0, 2 * np.pi, 2000)
    mask = np.zeros(SHAPE, bool)
    for level in np.linspace(z, z + height, 60):
        ring = np.column_stack([centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a), np.full_like(a, level)])
        cam = geo.apply(geo.invert(T_BASE_CAM), ring)
        uv = np.rint((cam @ K.T)[:, :2] / cam[:, 2:3]).astype(int)
        mask[uv[:, 1], uv[:, 0]] = True
    return mask


@pytest.mark.parametrize("centre", [(0.56, 0.17), (0.55, -0.20), (0.62, 0.28), (0.48, 0.0)])
def test_the_axis_is_found_from_the_foot_in_the_middle_and_off_to_the_side(centre):
    mask = _disc_mask(centre, 0.044, 0.0, 0.09)
    base = standing_on_foot(mask, K, T_BASE_CAM, 0.0, 0.044)
    # the pixel grid's rounding (1 px is about 2 mm at 0.45 m), not the view's angle: off to the side the
    # axis does not lie along the ray through the foot (that was 27-34 mm off at these places)
    assert np.linalg.norm(base[:2] - centre) < 0.004
    assert base[2] == 0.0


def test_with_the_foot_hidden_the_top_rim_places_the_axis():
    centre = (0.58, 0.2)
    mask = _disc_mask(centre, 0.04, 0.0, 0.1)
    bottom = np.nonzero(mask)[0].max()
    hidden = np.zeros(SHAPE, bool)
    hidden[bottom + 1:, :] = True  # the foot behind something the robot holds
    base = standing_on_foot(mask, K, T_BASE_CAM, 0.0, 0.04, height=0.1, hidden=hidden)
    assert np.linalg.norm(base[:2] - centre) < 0.004


def test_no_foot_when_the_ray_misses_the_plane():
    mask = np.zeros(SHAPE, bool)
    mask[5:10, 300:310] = True  # above the horizon of a camera looking up
    up = geo.look_at(np.array([0.3, 0.0, 0.38]), np.array([0.68, 0.0, 0.8]))
    assert standing_on_foot(mask, K, up, 0.0, 0.04) is None


def test_the_top_rim_of_a_tube_on_a_wide_foot_is_its_own_circle():
    from delta_bt.perception.footprint import rim_radii
    from delta_bt.world.objects import load_catalogue

    foot, top = rim_radii(load_catalogue()["graduated_cylinder"])
    assert foot == pytest.approx(0.040) and top == pytest.approx(0.020)
    centre = (0.6, -0.1)
    mask = _disc_mask(centre, 0.02, 0.2, 0.06)  # the tube's top 6 cm, its foot behind a held object
    bottom = np.nonzero(mask)[0].max()
    hidden = np.zeros(SHAPE, bool)
    hidden[bottom + 1:, :] = True
    base = standing_on_foot(mask, K, T_BASE_CAM, 0.0, foot, height=0.26, hidden=hidden, top_radius=top)
    assert np.linalg.norm(base[:2] - centre) < 0.004
    # the foot's radius at the top would put the axis 2 cm off, along the view
    wrong = standing_on_foot(mask, K, T_BASE_CAM, 0.0, foot, height=0.26, hidden=hidden)
    assert np.linalg.norm(wrong[:2] - centre) > 0.015


def test_a_mask_of_the_upper_part_only_stands_by_its_top_when_asked():
    # the network sees a tube's upper 5 cm only (its lower part shows the liquid, not glass)
    centre = (0.6, -0.1)
    upper = _disc_mask(centre, 0.02, 0.15, 0.05)
    by_top = standing_on_foot(upper, K, T_BASE_CAM, 0.0, 0.02, height=0.2, from_top=True)
    by_foot = standing_on_foot(upper, K, T_BASE_CAM, 0.0, 0.02, height=0.2, from_top=False)
    assert np.linalg.norm(by_top[:2] - centre) < 0.004
    assert by_foot[0] > centre[0] + 0.1  # its lowest pixels, taken for a foot, put it far behind


def test_an_opaque_object_without_depth_is_placed_by_its_outline_what_a_known_board_hides_left_out():
    from delta_bt.perception.pose import MeshPoseEstimator, silhouette
    from delta_bt.world.objects import load_catalogue
    from delta_bt.world.scene import Fixture

    model = load_catalogue()["cola_bottle"]  # opaque, 215 mm tall
    T_true = geo.transform(t=(0.62, 0.05, 0.0))
    samples = MeshPoseEstimator()._model(model)[0]
    whole = silhouette(samples, T_true, K, T_BASE_CAM, SHAPE, (0, 0, *SHAPE))
    # a shelf's top board over the bottle (0.23-0.25 m up, 0.55-0.75 m ahead) hides its top from the camera
    board = Fixture("top", "box", (0.2, 1.0, 0.02), geo.transform(t=(0.65, 0.0, 0.24)), (1, 1, 1, 1), False)
    from delta_bt.perception.segmentation import fixture_hidden

    mask = whole & ~fixture_hidden(whole, K, T_BASE_CAM, T_true[:3, 3] + [0, 0, model.height / 2], (board,))
    assert 0.5 < mask.sum() / whole.sum() < 0.95  # the board hides part of it
    no_depth = np.full(SHAPE, np.nan)  # what the held object hides from the right camera has no depth
    placed = MeshPoseEstimator(fixtures=(board,)).estimate(model, np.zeros((0, 3)), T_BASE_CAM, support_z=0.0,
                                                           depth=no_depth, K=K, mask=mask)
    assert placed.ok and placed.confidence > 0.9
    assert np.linalg.norm(placed.T_base_object[:2, 3] - T_true[:2, 3]) < 0.004
    unaware = MeshPoseEstimator().estimate(model, np.zeros((0, 3)), T_BASE_CAM, support_z=0.0, depth=no_depth,
                                          K=K, mask=mask)
    # compared with the whole outline, the top the board hides counts against it
    assert unaware.confidence < placed.confidence - 0.05
    # with depth points on it, the depth's estimate stands as before: fewer than 30 is none
    assert MeshPoseEstimator().estimate(model, np.zeros((5, 3)), T_BASE_CAM).reason.startswith("only 5")
