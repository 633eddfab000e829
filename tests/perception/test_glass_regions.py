"""The open-vocabulary stand-in's glass proposals: how a transparent region is judged against the
silhouette its model would cast, and when the part in front of an overlap is a candidate."""

import numpy as np

from delta_bt.perception.sim_open_vocab import SimOpenVocabSegmenter, _in_front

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
    parts = _in_front(region, front, depth, K, T_BASE_CAM, axis, gap=0.08)
    assert len(parts) == 1 and (parts[0] == (region & front)).all()
    # a glass taller than the silhouette: the rest straight above the front, as near (0.53 m, within
    # 1 cm of the axis by depth and at most 11 cm beside it by the image): one object, not two
    taller = front | _rect(10, 60, 60, 100)
    depth = np.full(SHAPE, 0.53)
    assert _in_front(taller, front, depth, K, T_BASE_CAM, axis, gap=0.08) == []
    depth[taller & ~front] = 0.63  # the same outline, its upper part 13 cm behind: two glasses
    assert len(_in_front(taller, front, depth, K, T_BASE_CAM, axis, gap=0.08)) == 1
    assert _in_front(front, front, depth, K, T_BASE_CAM, axis, gap=0.08) == []  # nothing else in the region
