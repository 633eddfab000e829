"""The open-vocabulary stand-in's glass proposals: how a transparent region is judged against the
silhouette its model would cast, and when the part in front of an overlap is a candidate."""

import numpy as np
import pytest

from delta_bt.perception.glass_regions import DEPTH_TOLERANCE, continues_past, depth_misfit, hull_area, in_front
from delta_bt.perception.sim_open_vocab import SimOpenVocabSegmenter

SHAPE = (120, 160)


def _rect(top, bottom, left, right):
    m = np.zeros(SHAPE, bool)
    m[top:bottom, left:right] = True
    return m


def test_a_rim_alone_misfits_though_it_spans_the_whole_box():
    silhouette = _rect(20, 100, 50, 100)
    filled = silhouette.copy()
    rim = silhouette & ~_rect(26, 100, 56, 94)  # the same box, hollow
    none_hidden = np.zeros(SHAPE, bool)
    assert SimOpenVocabSegmenter._misfit(filled, silhouette, none_hidden) < 0.01
    assert SimOpenVocabSegmenter._misfit(rim, silhouette, none_hidden) > 0.5


def test_next_to_what_the_robot_holds_a_region_is_judged_against_the_silhouettes_visible_part():
    silhouette = _rect(20, 100, 50, 100)
    half = _rect(20, 100, 50, 75)
    hidden = _rect(0, 120, 75, 160)
    assert SimOpenVocabSegmenter._misfit(half, silhouette, hidden) == 0.0
    assert SimOpenVocabSegmenter._misfit(half, silhouette, np.zeros(SHAPE, bool)) > 0.5
    assert SimOpenVocabSegmenter._misfit(_rect(0, 120, 20, 75), silhouette, hidden) > 0.3
    # a small region by the held object does not pass for a large object mostly behind it
    assert SimOpenVocabSegmenter._misfit(_rect(20, 45, 50, 75), silhouette, hidden) > 0.6


#: A camera 0.5 m from the base origin along -x, looking along +x (its y down, its x towards -y).
K = np.array([[100.0, 0, 80], [0, 100.0, 60], [0, 0, 1]])
T_BASE_CAM = np.array([[0, 0, 1, -0.5], [-1, 0, 0, 0], [0, -1, 0, 0.3], [0, 0, 0, 1.0]])


def test_the_front_glass_of_an_overlap_is_a_candidate_only_when_the_rest_lies_behind():
    front = _rect(50, 110, 55, 105)  # the silhouette of the glass standing at the region's foot
    region = front | _rect(10, 60, 85, 135)  # and another glass showing above and beside it
    axis = np.array([0.04, 0.0])  # the standing glass's axis: 0.54 m in front of the camera, at y = 0
    depth = np.full(SHAPE, 0.50)  # the standing glass's front, 4 cm before its axis
    # 12 cm behind the front: the rest's points lie 8 cm and more from the axis
    depth[region & ~front] = 0.62
    parts = in_front(region, front, depth, K, T_BASE_CAM, axis, gap=0.08)
    assert len(parts) == 1 and (parts[0] == (region & front)).all()
    # a glass taller than the silhouette: the rest straight above the front, as near (0.53 m, within
    # 1 cm of the axis by depth and at most 11 cm beside it by the image): one object, not two
    taller = front | _rect(10, 60, 60, 100)
    depth = np.full(SHAPE, 0.53)
    assert in_front(taller, front, depth, K, T_BASE_CAM, axis, gap=0.08) == []
    depth[taller & ~front] = 0.63  # the same outline, its upper part 13 cm behind: two glasses
    assert len(in_front(taller, front, depth, K, T_BASE_CAM, axis, gap=0.08)) == 1
    assert in_front(front, front, depth, K, T_BASE_CAM, axis, gap=0.08) == []  # nothing else in the region


def test_a_region_few_pixels_narrower_than_the_silhouette_fits_its_edges_refract():
    silhouette = _rect(20, 100, 50, 100)
    narrower = _rect(23, 97, 53, 97)  # 3 px inside on every side
    none_hidden = np.zeros(SHAPE, bool)
    iou = narrower.sum() / silhouette.sum()
    assert SimOpenVocabSegmenter._misfit(narrower, silhouette, none_hidden) == pytest.approx(1.0 - iou)
    # 8 px inside: 2 px per side past the tolerance, a relative misfit of the box on top
    inner = _rect(28, 92, 58, 92)
    box = (34 - 50 + 6) / 50, (64 - 80 + 6) / 80
    assert SimOpenVocabSegmenter._misfit(inner, silhouette, none_hidden) == pytest.approx(
        abs(box[0]) + abs(box[1]) + 1.0 - inner.sum() / silhouette.sum())


def test_the_depth_misfit_allows_a_glass_reading_a_few_centimetres_off_not_tens():
    base = np.array([0.0, 0.0, 0.0])
    height = 0.2  # the axis at half its height lies 0.5 m along the camera's axis
    region = _rect(40, 80, 60, 100)
    assert depth_misfit(region, np.full(SHAPE, 0.5 + DEPTH_TOLERANCE - 0.01), T_BASE_CAM, base, height) == 0.0
    assert depth_misfit(region, np.full(SHAPE, 0.8), T_BASE_CAM, base, height) == pytest.approx(
        (0.3 - DEPTH_TOLERANCE) / 0.5)
    assert depth_misfit(region, np.full(SHAPE, np.nan), T_BASE_CAM, base, height) == 0.0  # nothing to judge by


def test_the_hull_area_counts_what_lies_outside_the_image_too():
    square = np.array([[x, y, 1.0] for x in (-0.1, 0.1) for y in (-0.1, 0.1)])  # 0.2 m wide at 1 m: 20 px
    assert hull_area(square, K) == pytest.approx(400.0)
    assert hull_area(square + [5.0, 0.0, 0.0], K) == pytest.approx(400.0)  # far outside the image
    assert hull_area(square - [0.0, 0.0, 1.0], K) == float("inf")  # behind the camera


def test_a_part_its_own_object_continues_above_is_not_a_whole_object():
    # a tube standing 0.5 m ahead: its upper and lower halves, both on its axis in depth
    region = _rect(10, 100, 70, 90)
    lower = _rect(55, 100, 70, 90)
    depth = np.full(SHAPE, 0.5)
    axis = np.array([0.0, 0.0])
    assert continues_past(lower, region, depth, K, T_BASE_CAM, axis, 0.05, above=True)
    assert not continues_past(lower, region, depth, K, T_BASE_CAM, axis, 0.05)  # nothing of it below
    # another glass, 20 cm behind, above it in the image: not the same object
    far = np.where(_rect(10, 55, 70, 90), 0.7, depth)
    assert not continues_past(lower, region, far, K, T_BASE_CAM, axis, 0.05, above=True)


def test_a_region_is_taken_for_a_glass_top_only_where_the_rest_of_that_glass_is_hidden():
    # a tube's upper part seen by the network; the glass standing at its top reaches far below it
    from delta_bt import geometry as geo
    from delta_bt.world.objects import ObjectModel, ObjectSpec
    from delta_bt.world.scene import Fixture

    tube = ObjectModel("tube", ObjectSpec("tube", "transparent", (1, 1, 1, 0.2),
                                          ((0, 0), (0.02, 0), (0.02, 0.2), (0, 0.2)), (0.05, 0.15)))
    table = Fixture("table", "box", (2.0, 2.0, 0.02), geo.transform(t=[0.5, 0.0, -0.01]), (1, 1, 1, 1), True)
    segmenter = SimOpenVocabSegmenter(fixtures=(table,))
    K_ = np.array([[320.0, 0, 320], [0, 320.0, 180], [0, 0, 1]])
    T = geo.look_at(np.array([0.3, 0.0, 0.38]), np.array([0.68, 0.0, 0.0]))
    from delta_bt.perception.own_view import hull_mask
    cam = (np.asarray(tube.mesh.vertices) + [0.6, 0.0, 0.0] - T[:3, 3]) @ T[:3, :3]
    whole = hull_mask(cam, K_, (360, 640))
    rows = np.nonzero(whole)[0]
    upper = whole & (np.arange(360)[:, None] < rows.min() + 0.3 * np.ptp(rows))
    frame = type("F", (), {"K": K_, "T_base_left": T})()
    nothing = np.zeros((360, 640), bool)
    assert len(segmenter._silhouettes(frame, upper, tube, nothing)) == 1  # by its foot only
    below = np.zeros((360, 640), bool)
    # what the robot holds hides the rest, from a few pixels under the region (its foot is not
    # plainly covered: by its foot it stands far behind)
    below[int(rows.min() + 0.3 * np.ptp(rows)) + 6:, :] = True
    found = segmenter._silhouettes(frame, upper, tube, below)
    assert len(found) == 2 and found[0][1][0] > 0.7 and np.linalg.norm(found[1][1][:2] - [0.6, 0.0]) < 0.01
