"""PDDL problems from a scene and the robot state, and their PDDL text."""

from __future__ import annotations

from dataclasses import dataclass

from delta_bt.planning.domain import Atom, atom_text, planning_goal
from delta_bt.types import GroundAction
from delta_bt.world.facts import planning_locations, scene_facts
from delta_bt.world.robot_state import RobotState
from delta_bt.world.scene import PlacedObject, Scene


@dataclass(frozen=True)
class Problem:
    """A planning problem: typed objects, the initial atoms and the goal atoms."""

    name: str
    items: tuple[str, ...]
    locations: tuple[str, ...]
    init: frozenset[Atom]
    goal: frozenset[Atom] = frozenset()

    @property
    def objects(self) -> dict[str, list[str]]:
        """Type -> names, as the grounded search takes them."""
        return {"item": list(self.items), "location": list(self.locations)}

    def with_goal(self, goal: frozenset[Atom]) -> Problem:
        """The same problem with another goal."""
        return Problem(self.name, self.items, self.locations, self.init, frozenset(goal))

    def to_pddl(self, domain_name: str = "delta") -> str:
        """The problem in PDDL."""
        lines = [f"(define (problem {self.name})", f"  (:domain {domain_name})", "  (:objects"]
        if self.items:
            lines.append("    " + " ".join(self.items) + " - item")
        lines.append("    " + " ".join(self.locations) + " - location)")
        lines.append("  (:init")
        lines += [f"    {atom_text(a)}" for a in sorted(self.init)]
        lines.append("  )")
        goal = sorted(planning_goal(self.goal))  # a result condition (a liquid's colour) is no PDDL atom
        lines.append("  (:goal (and " + " ".join(atom_text(a) for a in goal) + "))" if goal else "  (:goal (and))")
        lines.append(")")
        return "\n".join(lines) + "\n"


def problem_from_scene(scene: Scene, state: RobotState | None = None,
                       objects: dict[str, PlacedObject] | None = None, goal: frozenset[Atom] = frozenset()) -> Problem:
    """The problem of ``scene`` with the objects' current states (default: the scene's initial ones)
    and the robot state (default: at its initial pose, nothing held, nothing saved)."""
    objects = scene.objects if objects is None else objects
    state = state if state is not None else RobotState()
    name = "".join(c if c.isalnum() or c in "-_" else "_" for c in scene.name) + (
        f"-{scene.seed}" if scene.seed is not None else "")
    return Problem(name, tuple(objects), tuple(planning_locations(scene)), scene_facts(scene, objects, state),
                   frozenset(goal))


def plan_to_pddl(plan: tuple[GroundAction, ...]) -> str:
    """One ground action per line, ``(pick cola shelf)``."""
    return "".join(f"{a}\n" for a in plan)
