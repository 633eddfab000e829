"""The state a replan starts from: what the gripper holds, and no trusted pose but the held one's."""

from delta_bt.bt.belief import observed_state

BASE = {("arm-ready",), ("facing", "shelf"), ("mapped", "shelf"), ("at", "juice", "staging"), ("saved", "juice")}


def test_a_place_that_failed_after_its_release_leaves_the_object_where_it_was_let_go():
    state = frozenset(BASE | {("holding", "cola"), ("picked-from", "cola", "staging"), ("saved", "cola")})
    seen = observed_state(state, None, {"cola": "staging"}, {"cola": "shelf"})
    assert ("holding", "cola") not in seen and ("picked-from", "cola", "staging") not in seen
    assert ("handempty",) in seen and ("at", "cola", "shelf") in seen
    assert ("saved", "cola") not in seen and ("saved", "juice") not in seen  # looked for again
    assert {("arm-ready",), ("facing", "shelf"), ("mapped", "shelf"), ("at", "juice", "staging")} <= seen


def test_an_object_let_go_nowhere_known_is_nowhere():
    state = frozenset(BASE | {("holding", "cola"), ("picked-from", "cola", "staging")})
    seen = observed_state(state, None, {}, {})
    assert not any(a[1] == "cola" for a in seen if len(a) > 1)


def test_a_pick_that_failed_after_its_grasp_holds_the_object():
    state = frozenset(BASE | {("handempty",)})
    seen = observed_state(state, "juice", {"juice": "staging"}, {})
    assert ("holding", "juice") in seen and ("picked-from", "juice", "staging") in seen
    assert ("handempty",) not in seen and ("at", "juice", "staging") not in seen
    assert ("saved", "juice") in seen  # the held object's grasp is known


def test_a_state_that_agrees_with_the_gripper_only_loses_its_saved_poses():
    state = frozenset(BASE | {("holding", "cola"), ("picked-from", "cola", "staging"), ("saved", "cola")})
    assert observed_state(state, "cola", {"cola": "staging"}, {}) == state - {("saved", "juice")}


def test_a_glimpse_stands_in_for_a_glass_not_looked_for_unless_a_look_saw_another_object_there():
    import numpy as np

    from delta_bt import geometry as geo
    from delta_bt.bt.belief import believed_poses

    poses = {"red_cup": geo.transform(t=(0.58, 0.19, 0.0))}
    glimpses = {"blue_beaker": geo.transform(t=(0.49, 0.19, 0.0)),  # 90 mm away: clear of the cup
                "cylinder": geo.transform(t=(0.62, 0.19, 0.0)),  # 40 mm away: inside the cup's footprint
                "red_cup": geo.transform(t=(0.70, 0.23, 0.0))}  # the look is the better evidence
    radii = {"red_cup": 0.045, "blue_beaker": 0.035, "cylinder": 0.04}
    believed = believed_poses(poses, glimpses, radii)
    assert set(believed) == {"red_cup", "blue_beaker"}
    np.testing.assert_allclose(believed["red_cup"], poses["red_cup"])
    np.testing.assert_allclose(believed["blue_beaker"], glimpses["blue_beaker"])
