"""What every planner backend receives and returns."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from pathlib import Path

from delta_bt.planning.domain import Atom, Domain
from delta_bt.planning.problem import Problem
from delta_bt.planning.translator import RawAtom, RawStep
from delta_bt.world.robot_state import RobotState
from delta_bt.world.scene import Scene


@dataclass(frozen=True)
class PlanningContext:
    """Everything a backend may use: the instruction, the scene (environment E), the problem
    (objects and initial atoms), the robot state, the domain and optional images (I_init)."""

    instruction: str
    scene: Scene
    problem: Problem
    domain: Domain
    state: RobotState = field(default_factory=RobotState)
    images: tuple[Path, ...] = ()


@dataclass(frozen=True)
class Proposal:
    """A backend's skeleton plan: its raw text, the parsed actions and (when the backend knows
    the task) the goal atoms it aims at; or the goal as its reply wrote it (``raw_goal``, the
    reply's ``Goal:`` block), which the refinement loop checks like the plan."""

    text: str
    steps: tuple[RawStep, ...]
    goal: frozenset[Atom] = frozenset()
    raw_goal: tuple[RawAtom, ...] | None = None


class PlannerBackend(ABC):
    """Drafts skeleton plans; on a retry ``feedback`` holds the previous errors and invalid plan."""

    name: str = ""

    @abstractmethod
    def propose(self, context: PlanningContext, feedback: list[str]) -> Proposal:
        """A skeleton plan for ``context.instruction``."""
