"""What the robot knows when it replans (a pure function of the plan's state and its memory), and
where it believes the objects it has seen stand.

A plan's state changes by the effects of the actions that succeeded; a failed action may have
changed the world all the same. Before replanning, the state is brought in line with what the robot
knows for certain: what its gripper holds (it let go of an object where a place failed after the
release; a pick that failed after its grasp holds the object), and that no saved pose is to be
trusted (the failure may come from a wrong one): every object not in the gripper is looked for
again before it is handled.
"""

from __future__ import annotations

import numpy as np

from delta_bt.planning.domain import Atom


def observed_state(state: frozenset[Atom], held: str | None, picked_at: dict[str, str],
                   released_at: dict[str, str]) -> frozenset[Atom]:
    """``state`` as the robot knows it: ``held`` in the gripper (picked up at ``picked_at[held]``),
    every other object it believed held standing where it released it (``released_at``; where it
    did not release it, nowhere known), and no object's pose saved but the held one's."""
    atoms = set(state)
    for name in {a[1] for a in atoms if a[0] == "holding"} - {held}:  # the gripper let it go
        atoms -= {a for a in atoms if a[0] in ("holding", "picked-from", "at") and a[1] == name}
        if name in released_at:
            atoms.add(("at", name, released_at[name]))
    if held is not None and ("holding", held) not in atoms:  # a failed pick that grasped it all the same
        atoms -= {a for a in atoms if a[0] in ("at", "picked-from", "holding") and a[1] == held}
        atoms -= {("handempty",)}
        atoms |= {("holding", held), ("picked-from", held, picked_at[held])}
    if held is None:
        atoms.add(("handempty",))
    atoms -= {a for a in atoms if a[0] == "saved" and a[1] != held}
    return frozenset(atoms)


def believed_poses(poses: dict[str, np.ndarray], glimpses: dict[str, np.ndarray],
                   radii: dict[str, float]) -> dict[str, np.ndarray]:
    """Where the robot believes each object it has seen stands: its saved ``poses``, and the
    ``glimpses`` (glasses seen from a view with a free hand, not looked for) of objects without a
    saved pose whose footprints (``radii``, m) do not overlap a saved pose's: a glimpse is a side
    look, and where it disagrees with an object looked for, the look is the better evidence."""
    out = dict(poses)
    for name, T in glimpses.items():
        if name not in out and all(np.linalg.norm(T[:2, 3] - T_saved[:2, 3]) >= radii[name] + radii[other]
                                   for other, T_saved in poses.items()):
            out[name] = T
    return out
