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


def test_next_to_what_the_robot_holds_only_a_region_too_large_misfits():
    silhouette = _rect(20, 100, 50, 100)
    half = _rect(20, 100, 50, 75)
    hidden = _rect(0, 120, 75, 160)
    assert SimOpenVocabSegmenter._misfit(half, silhouette, hidden) == 0.0
    assert SimOpenVocabSegmenter._misfit(half, silhouette, np.zeros(SHAPE, bool)) > 0.5
    assert SimOpenVocabSegmenter._misfit(_rect(0, 120, 20, 75), silhouette, hidden) > 0.3


def test_the_front_glass_of_an_overlap_is_a_candidate_only_when_the_rest_lies_behind():
    front = _rect(50, 110, 40, 90)  # the silhouette of the glass standing at the region's foot
    region = front | _rect(10, 60, 70, 120)  # and another glass showing above and beside it
    depth = np.full(SHAPE, 0.50)
    depth[region & ~front] = 0.62  # 12 cm behind
    parts = _in_front(region, front, depth, gap=0.08)
    assert len(parts) == 1 and (parts[0] == (region & front)).all()
    depth[region & ~front] = 0.52  # as near: one taller object, not two
    assert _in_front(region, front, depth, gap=0.08) == []
    assert _in_front(front, front, depth, gap=0.08) == []  # nothing else in the region
