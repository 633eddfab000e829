"""What a run of a task came to: success, or the failing node, the reason and a failure category.

The category is that of the first cause, the last failing leaf (a failed replanning only adds to
the reason), following the paper's failure breakdown:

* ``planning``: no plan, replanning found none with no leaf failed, or a guard found the plan's
  next action not applicable (unmet preconditions);
* ``perception``: LookFor found no object or no pose;
* ``execution``: an executed motion collided (the simulator stopped it), or a skill that ran
  failed otherwise (a grasp that did not hold, an object that toppled);
* ``motion``: global planning, IK, tracking or pre-execution validation found no motion (nothing
  was executed);
* ``task``: the tree succeeded but the world does not meet the instruction's goal (the atoms the
  planner backend gave, recorded in the tree file: :mod:`delta_bt.eval.goal_check`; a tree file
  without a goal is judged by its scene's task family, :mod:`delta_bt.eval.tasks`);
* ``spill``: the task check failed with liquid spilled.
"""

from __future__ import annotations

from delta_bt.eval.goal_check import unmet
from delta_bt.eval.tasks import check
from delta_bt.planning.domain import atom_text

CATEGORIES = ("planning", "perception", "motion", "execution", "task", "spill")
_MOTION_WORDS = ("global", "tracking", "ik:", "validate", "not executed", "no collision-free path",
                 "no arm configuration", "no free motion", "configuration is invalid")
#: The simulator's words for an executed trajectory it stopped at a contact.
_COLLIDED = "collision between"


def category_of(node: str, reason: str) -> str:
    """The category of a failed leaf ``node`` with feedback ``reason``."""
    leaf = node.rsplit(" / ", 1)[-1]
    if leaf.startswith("guard "):
        return "planning"
    if reason.startswith("lookfor "):
        return "perception"
    if _COLLIDED in reason:
        return "execution"
    if any(word in reason for word in _MOTION_WORDS):
        return "motion"
    return "execution"


def run_failure(result, truth) -> dict | None:
    """``{"node", "reason", "category"}`` for a :class:`delta_bt.bt.executive.RunResult` whose tree
    failed or whose task check (on the world's ``truth``, SIMULATION ONLY) failed; ``None`` when the
    task succeeded. Without a truth handle (a real robot) the tree's own outcome is the result."""
    if result.status.name != "SUCCESS":
        if not result.failed_leaf:
            category = "planning" if "replanning failed" in result.failure else "execution"
            return {"node": "executive", "reason": result.failure, "category": category}
        node, _, reason = result.failed_leaf.partition(": ")
        category = category_of(node, reason)
        # The executive's summary: "failed after N replan(s)" or "replanning failed: why".
        if result.failure.startswith("failed after"):
            reason = f"{result.failure.partition(': ')[0]}: {reason}"
        elif result.failure:
            reason = f"{result.failure.partition(' (after:')[0]}; first: {reason}"
        return {"node": node, "reason": reason, "category": category}
    if truth is None:
        return None
    if result.goal:
        missed = unmet(result.goal, truth.sim, result.scene)
        if not missed:
            return None
        reason = "unmet goal " + "; ".join(f"{atom_text(atom)}: {why}" for atom, why in missed)
        spilled = all("spilled" in why and "holds" not in why for _, why in missed)
        return {"node": "task", "reason": reason, "category": "spill" if spilled else "task",
                "unmet": [atom_text(atom) for atom, _ in missed]}
    ok, why = check(truth.sim)
    if ok:
        return None
    spilled = "spilled" in why and "holds" not in why
    return {"node": "task", "reason": why, "category": "spill" if spilled else "task"}
