"""Prompt texts for VLM planners (``config/prompts/*.yaml``), rendered from a planning context."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from delta_bt import config
from delta_bt.planning.backends.base import PlanningContext
from delta_bt.planning.translator import goal_predicates

PROMPTS = config.CONFIG_ROOT / "prompts"


@dataclass(frozen=True)
class TaskPrompt:
    """``task_planning.yaml``: the system text, the context, the task and the retry feedback templates."""

    system: str
    context: str
    task: str
    feedback: str


def load_task_prompt(path: str | Path | None = None) -> TaskPrompt:
    """Read the task-planning prompt templates."""
    return config.load(TaskPrompt, Path(path) if path is not None else PROMPTS / "task_planning.yaml")


#: What each goal predicate means, for the prompt (the domain's comments, in words).
GOAL_MEANINGS = {"at": "the object stands at the location", "holding": "the gripper holds the object",
                 "handempty": "the gripper holds nothing", "poured": "the first object has been poured into the second",
                 "in-front-of": "the first object stands directly in front of the second",
                 "between": "the first object stands between the second and the third",
                 "liquid-color": "the object's liquid shows the colour (by the mixing rules; the pours that make it "
                                 "must be in the plan)"}


def goal_conditions(domain) -> str:
    """The goal predicates a reply's ``Goal:`` block may use, one per line with their parameters."""
    words = {"item": "object_name", "location": "location_name", "color": "color_name"}
    return "\n".join(f"- ({p}{''.join(' ' + words.get(t, t) for t in types)}): {GOAL_MEANINGS[p]}"
                     for p, types in goal_predicates(domain).items())


def render(prompt: TaskPrompt, context: PlanningContext, feedback: list[str], last_plan: str) -> list[dict]:
    """Chat messages: system, then context + task, then (on a retry) errors and the invalid plan."""
    state = context.state
    robot_state = "\n".join([
        f"- camera facing: {state.facing}",
        f"- holding: {state.held or 'nothing'}",
        f"- saved objects: {', '.join(sorted(state.saved)) or 'none'}",
        f"- joint configuration: {'ready' if state.arm_ready else 'needs InitPose before perceiving'}",
    ])
    actions = "\n".join(f"- {s.signature}" for s in context.domain.actions.values())
    fixtures = ", ".join(sorted({f.split('/')[0] for f in context.scene.fixtures}))
    objects = ", ".join(
        f"{name} ({o.model.spec.material} {o.type.replace('_', ' ')}"
        + (f", holding {o.liquid.color(context.scene.colors)} liquid" if o.liquid.volume_ml > 0 else "")
        + (f", at {next((a[2] for a in context.problem.init if a[0] == 'at' and a[1] == name), 'unknown')}") + ")"
        for name, o in context.scene.objects.items() if name in context.problem.items)
    user = prompt.context.format(robot_state=robot_state, actions=actions,
                                 locations=", ".join(context.problem.locations), fixtures=fixtures, objects=objects)
    user += "\n\n" + prompt.task.format(instruction=context.instruction, goals=goal_conditions(context.domain))
    if feedback:
        errors = "\n".join(f"- {e}" for e in feedback)
        user += "\n\n" + prompt.feedback.format(errors=errors, plan=last_plan or "(none)")
    return [{"role": "system", "content": prompt.system}, {"role": "user", "content": user}]
