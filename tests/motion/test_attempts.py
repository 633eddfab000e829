"""A failed motion's reason: one line counting the failed tries by stage, never cut."""

from delta_bt.motion.last_inch import Attempt, MotionPlan, summarise

ZERO = (0.0, 0.0, 0.0, 0.0)


def test_failed_tries_are_counted_by_stage_most_first_each_with_its_first_reason():
    attempts = [Attempt(ZERO, "validate follow", "'finger_right_link' hits 'shelf/divider_1' at t = 0.873 s"),
                Attempt(ZERO, "tracking", "final waypoint missed by 2.4 mm"),
                Attempt(ZERO, "tracking", "final waypoint missed by 2.6 mm"),
                Attempt(ZERO, "validate follow", "'finger_right_link' hits 'shelf/divider_1' at t = 1.13 s"),
                Attempt(ZERO, "ik", "no arm configuration reaches the tool pose"),
                Attempt(ZERO, "validate follow", "'finger_left_link' hits 'shelf/divider_2' at t = 0.9 s")]
    assert summarise(attempts) == ("6 tries failed: 3 validate follow ('finger_right_link' hits 'shelf/divider_1' "
                                   "at t = 0.873 s), 2 tracking (final waypoint missed by 2.4 mm), 1 ik (no arm "
                                   "configuration reaches the tool pose)")
    assert MotionPlan(False, attempts=tuple(attempts)).reason == summarise(attempts)


def test_one_failed_try_and_a_plan_that_succeeded():
    assert summarise([Attempt(ZERO, "global", "no path in 1.0 s")]) == "1 try failed: 1 global (no path in 1.0 s)"
    ok = (Attempt(ZERO, "ik", "unreachable"), Attempt(ZERO, "ok", ""))
    assert MotionPlan(True, attempts=ok).reason == ""
    assert summarise(ok) == "1 try failed: 1 ik (unreachable)"
