"""Looking for objects: LookFor in the current view, glimpses of the glasses in view, a glass
seen past the one in the hand, a second view turned about a glass. A mixin of
:class:`delta_bt.bt.robot_skills.RobotSkills` (its views and map: :mod:`delta_bt.bt.robot_view`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from delta_bt.bt.views import LOOK_AROUND_TURN, LOOK_RETRY_BACK, SECOND_VIEW_TURN
from delta_bt.perception.bearings import bearings_agree, fuse_bearings, turned_about
from delta_bt.perception.lookfor import LookForResult, look_for

#: Two views' estimates are of one glass when where their bearings cross lies within this (m) of
#: each (:func:`delta_bt.perception.bearings.bearings_agree`): each may be 2-3 cm off along its own
#: view (its foot hidden by what the robot holds), another glass is 15 cm or more away.
SECOND_VIEW_AGREE = 0.05
#: An object looked for on a location is seen standing there when its axis is within this much (m)
#: of the location's rectangle (an estimate a centimetre or two off at its edge); one seen farther
#: off is another object, or a part of one, taken for it (a tall glass in the hand hides most of
#: the view: a look past a wine glass in the hand once put the graduated cylinder 40 cm beside the
#: lab area).
OFF_LOCATION = 0.03
#: A look for an object, and a glimpse of each glass, takes this many frames of the view before
#: it gives up: a detector misses a glass in one frame in 25 (``config/perception.yaml``,
#: ``open_vocab``), and a glass missed is a glass the arm may walk into (the depth alone shows it
#: poorly), or a look tried again from farther back, where it is placed less well.
FRAMES_PER_LOOK = 2


class Looking:
    """``lookfor`` and the looks it takes (see the module docstring); mixed into ``RobotSkills``."""

    def _lookfor(self, action, attempt):
        name = action.args[0]
        ok, why = self._view(action.args[1], back=LOOK_RETRY_BACK * attempt)
        if not ok:
            return False, why
        if self.memory.held is None and self.models[name].transparent:
            # the other glasses in view first: a glass's look leaves out those the robot knows, and
            # one standing in front of it, unknown, may be taken for part of it
            self._glimpse(action.args[1], skip=name)
        for _ in range(FRAMES_PER_LOOK):  # each a new frame of the view
            result = self._locate(name, action.args[1])
            if result.found:
                break
        if not result.found and self.memory.held is None:
            result = self._look_around(name, action.args[1], result)
        if self.memory.held is not None and self.models[name].transparent:  # seen past what it holds
            T = self._past_held(name, action.args[1], result)
            if T is None:
                return False, f"lookfor {name}: {result.reason}"
            self.memory.poses[name] = T
        elif not result.found:
            return False, f"lookfor {name}: {result.reason}"
        else:
            self.memory.poses[name] = result.pose
            if self.memory.held is None:
                self._glimpse(action.args[1])
        self.memory.unseen_since_release.discard(name)  # seen where it stands now
        return True, ""

    def _look_around(self, name: str, location: str, missed: LookForResult) -> LookForResult:
        """``name``, not found from this view (``missed``), looked for from it turned
        :data:`LOOK_AROUND_TURN` about the location's centre, one way, then the other: an object
        hidden behind another from one side shows from the other. The camera stays where it found
        it; where neither finds it, it returns and ``missed`` stands."""
        start, centre = self._tool_pose(), np.asarray(self.env.locations[location].center, dtype=float)
        for turn in (LOOK_AROUND_TURN, -LOOK_AROUND_TURN):
            if self._move_to(turned_about(start, centre, turn), f"lookfor {name}: a view turned about {location}")[0]:
                seen = self._locate(name, location)
                if seen.found:
                    return seen
        if not np.allclose(self._tool_pose(), start, atol=1e-3):
            self._move_to(start, f"lookfor {name}: back to the view of {location}")
        return missed

    def _past_held(self, name: str, location: str, result) -> np.ndarray | None:
        """Where the glass ``name``, looked for past what the hand holds (``result``), stands: its
        foot hidden, its range uncertain. Where a free-handed view glimpsed it (the robot has not
        moved it since), there: when this look agrees, when it finds nothing (what the hand holds
        hides it) and when, seen far off, it is seen there too at a look prompted with the spot
        (another glass's part may be taken for it); otherwise this look's pose fixed by a second
        view (:meth:`_second_view`). None when neither sees it."""
        glimpse = self.memory.glimpses.get(name)
        if glimpse is None:
            return self._second_view(name, location, result) if result.found else None

        def agrees(seen) -> bool:
            return seen.found and float(np.linalg.norm(glimpse[:2, 3] - seen.pose[:2, 3])) < SECOND_VIEW_AGREE

        if not result.found or agrees(result):
            return glimpse
        there = self._locate(name, location, expect=(glimpse, SECOND_VIEW_AGREE), add=False)
        return glimpse if agrees(there) else self._second_view(name, location, result)

    def _locate(self, name: str, location: str, expect: tuple[np.ndarray, float] | None = None,
                add: bool = True) -> LookForResult:
        """LookFor ``name`` in the current view, standing at ``location`` (the known support's height
        starts the pose estimate), the pixels of what it holds left out, and for a glass those of
        the other glasses it has located (:meth:`_known_pixels`); the view's points join the map,
        less the object's own when it was found (its hull stands for it). ``expect`` (pose, radius in
        m): where it should stand, a prompt for the segmenter
        (:func:`delta_bt.perception.lookfor.look_for`). ``add=False``: the view's points are not
        added (a second look at the same view)."""
        # a glass placed back looks like any other glass to a detector, so a glass's look leaves out
        # the located glasses; opaque ones differ in colour and size, and the hull of one standing in
        # front would cut into the object looked for
        known = {other: T for other, T in {**self.memory.glimpses, **self.memory.poses}.items()
                 if other not in (name, self.memory.held) and self.models[name].transparent
                 and self.models[other].transparent}

        def own(frame, depth):  # what it holds, and where it knows the others stand; what has no depth
            split = self._own_split(frame, depth)
            held, depthless = (None, None) if split is None else split
            pixels = [m for m in (held, self._known_pixels(frame, known)) if m is not None]
            return (np.logical_or.reduce(pixels) if pixels else None), depthless

        where = self.env.locations[location]
        result = look_for(self.camera, name, self.models[name], self.depth, self.segmenter, self.pose,
                          support_z=where.surface_z, own=own, expect=expect)
        if result.found and not where.contains(result.pose[:2, 3], OFF_LOCATION):  # not what stands there
            x, y = result.pose[:2, 3]
            result = dataclasses.replace(result, pose=None, reason=f"'{name}' was seen at ({x:.3f}, {y:.3f}) m, "
                                                                   f"off '{location}'")
        if add:
            self._add_view(result.others if result.found and result.others is not None else result.cloud)
        return result

    def _glimpse(self, location: str, skip: str | None = None) -> None:
        """Locate in the current view, where nothing is in the gripper, every glass not yet located
        or glimpsed (:attr:`Memory.glimpses`), in up to :data:`FRAMES_PER_LOOK` captures: a glass
        that the robot later looks for past what it holds (the pour's container) has its foot
        hidden there, and is placed 2-3 cm off along the view, while seen with a free hand it is
        placed to a few millimetres. ``skip``: a glass not glimpsed (the one looked for next)."""
        for other, model in self.models.items():
            for _ in range(FRAMES_PER_LOOK if model.transparent and other != skip else 0):  # each a new capture
                if other in self.memory.poses or other in self.memory.glimpses:
                    break
                seen = self._locate(other, location, add=False)
                if seen.found:
                    self.memory.glimpses[other] = seen.pose

    def _eye(self) -> np.ndarray:
        """The left camera's position (base frame, m)."""
        return self.robot.link_poses(self.arm.joint_positions())[self.robot.camera.left_frame][:3, 3]

    def _second_view(self, name: str, location: str, first: LookForResult) -> np.ndarray:
        """``first``'s pose of the glass ``name`` with its position fixed by a second view turned
        :data:`SECOND_VIEW_TURN` about it (one way, else the other; from the location's view, else
        from where ``first`` was seen): a view places a glass well across the view, by its
        outline, and less well along it, by its depth or, where what the robot holds hides its
        foot, by its top (:func:`delta_bt.perception.bearings.fuse_bearings`).
        The camera returns to where it looked from (else to its view of ``location``); where no
        second view finds the glass, ``first``'s pose."""
        eye, T = self._eye(), first.pose.copy()
        start = self._tool_pose()
        # from the location's own view first: a look tried again looked from farther back, where a
        # pixel is more millimetres
        bases = [self._view_pose(location)]
        if not np.allclose(bases[0], start, atol=1e-3):
            bases.append(start)
        # prompted with where the first view saw it: another glass in line with it is not taken for it
        for second in self._turned_looks(name, location, T, SECOND_VIEW_AGREE, bases):
            positions, eyes = np.array([T[:2, 3], second.pose[:2, 3]]), np.array([eye[:2], self._eye()[:2]])
            if bearings_agree(positions, eyes, SECOND_VIEW_AGREE):
                T[:2, 3] = fuse_bearings(positions, eyes)
                break
        moved = not np.allclose(self._tool_pose(), start, atol=1e-3)
        if moved and not self._move_to(start, f"back from the second view of {name}")[0]:
            self._view(location)
        return T

    def _turned_looks(self, name: str, location: str, T: np.ndarray, within: float, bases: list[np.ndarray]):
        """``name`` looked for from each view of ``bases`` (tool poses) turned :data:`SECOND_VIEW_TURN`
        about ``T``'s axis, one way, then the other, each look prompted with ``T`` (within ``within``,
        m): yields each look that finds it, the camera where it looked from."""
        for base, turn in ((b, t) for b in bases for t in (SECOND_VIEW_TURN, -SECOND_VIEW_TURN)):
            if self._move_to(turned_about(base, T[:2, 3], turn), f"a view of {name} turned about it")[0]:
                seen = self._locate(name, location, expect=(T, within))
                if seen.found:
                    yield seen
