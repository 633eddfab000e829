"""Plan refinement: backend -> translation -> grounded search, with errors fed back.

Refinement happens in the paper's two cases: (1) translation errors, fed back as
``Failed to create {action} instance: {error}.``; (2) search failures, fed back as the unmet
preconditions with the partial plan. A plan that runs but whose final state misses the goal the
backend gave with its skeleton (the instruction's goal) is refused like a failed search, its
unmet goal atoms fed back. It iterates until a fully grounded plan that meets the goal comes out
or the iteration budget (default 10) is spent; every iteration is logged.

For the paper's ablations the search can be left out (``search=False``): the translated skeleton
is then only validated, action by action, and must be executable as written; with
``max_iterations=1`` there is no refinement either.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field, replace

from delta_bt.errors import PlanningError
from delta_bt.planning.backends.base import PlannerBackend, PlanningContext
from delta_bt.planning.domain import Atom, Domain, atom_text, load_domain, planning_goal
from delta_bt.planning.problem import Problem, problem_from_scene
from delta_bt.planning.search import Feasibility, GroundedSearch, SearchResult, Step, simulate
from delta_bt.planning.translator import (
    ReplyFormatError,
    TranslationError,
    parse_goal,
    parse_reply,
    translate,
    translate_goal,
)
from delta_bt.types import GroundAction
from delta_bt.world.robot_state import RobotState
from delta_bt.world.scene import Scene

log = logging.getLogger(__name__)
DEFAULT_ITERATIONS = 10
#: The longest instruction accepted (characters): a request to a robot is a sentence or a few.
MAX_INSTRUCTION = 1000


def checked_instruction(instruction: str) -> str:
    """``instruction`` with its whitespace collapsed; an empty or over-long one is refused (in a
    message that does not repeat it)."""
    text = " ".join(str(instruction).split())
    if not text:
        raise PlanningError("the instruction is empty: say what the robot should do, e.g. 'Pick up the beaker.'")
    if len(text) > MAX_INSTRUCTION:
        raise PlanningError(f"the instruction is {len(text)} characters long; at most {MAX_INSTRUCTION} are "
                            "accepted: say it in a sentence or a few")
    return text


@dataclass(frozen=True)
class Iteration:
    """One round: what the backend proposed and what went wrong (empty when it succeeded)."""

    number: int
    proposal: str
    errors: tuple[str, ...]
    seconds: float


@dataclass(frozen=True)
class PlanOutcome:
    """A grounded plan and how it was reached."""

    plan: tuple[GroundAction, ...]
    steps: tuple[Step, ...]
    skeleton: tuple[Step, ...]
    goal: frozenset[Atom]
    iterations: tuple[Iteration, ...]
    search: SearchResult
    resolved_names: dict[str, str] = field(default_factory=dict)


class RefinementError(PlanningError):
    """No grounded plan within the iteration budget; ``iterations`` holds every round."""

    def __init__(self, message: str, iterations: tuple[Iteration, ...], last: SearchResult | None) -> None:
        self.iterations = iterations
        self.last = last
        super().__init__(message)


def search_feedback(domain: Domain, result: SearchResult, searched: bool = True) -> str:
    """The message for a failed search (or, ``searched=False``, a failed validation): the unmet
    preconditions and the partial plan."""
    partial = " ".join(str(a) for a in result.plan) or "(empty)"
    searched_text = " No connecting actions satisfy it." if searched else ""
    return f"Precondition error: {result.failure.describe(domain)}.{searched_text} Partial plan: {partial}."


def unmet_goal(goal: frozenset[Atom], final: frozenset[Atom]) -> tuple[Atom, ...]:
    """The atoms of ``goal`` that do not hold in a plan's ``final`` state, in sorted order (a
    result condition, such as a liquid's colour, is the world's to show, not the plan's)."""
    return tuple(sorted(planning_goal(goal) - final))


def goal_feedback(unmet: tuple[Atom, ...], result: SearchResult) -> str:
    """The message for an executable plan that misses the instruction's goal: the unmet goal atoms
    and the plan."""
    atoms = ", ".join(atom_text(a) for a in unmet)
    plan = " ".join(str(a) for a in result.plan) or "(empty)"
    return f"Goal error: the plan leaves the goal unmet: {atoms}. Plan: {plan}."


def validate_only(domain: Domain, steps: list[Step], init: frozenset[Atom],
                  feasibility: Feasibility | None = None) -> SearchResult:
    """Check ``steps`` as written, inserting nothing (the ablations without plan search)."""
    plan, final, failure = simulate(domain, steps, init, feasibility)
    done = tuple(steps[:len(plan)])
    return SearchResult(done if failure else tuple(steps), tuple(plan), failure, None, 0, final, tuple(steps))


def skeleton_goal(domain: Domain, steps: tuple[Step, ...], final: frozenset[Atom]) -> frozenset[Atom]:
    """Goal atoms implied by a plan: the key actions' effects on objects that still hold at the end."""
    wanted = {"at", "poured", "in-front-of", "between", "holding"}
    goal = set()
    for step in steps:
        schema = domain.actions[step.name]
        if schema.is_key:
            goal.update(a for a in final if a[0] in wanted and step.args and a[1] == step.args[0])
    return frozenset(goal)


def plan_with_refinement(context: PlanningContext, backend: PlannerBackend, max_iterations: int = DEFAULT_ITERATIONS,
                         feasibility: Feasibility | None = None, max_nodes: int | None = None,
                         search: bool = True) -> PlanOutcome:
    """Ask ``backend`` for a skeleton and ground it, refining on errors (``search=False``: only
    validate it, as written).

    Raises:
        RefinementError: when no iteration produced a grounded plan.
        PlanningError: when the backend itself cannot plan (e.g. the rules parser does not
            understand the instruction, or the endpoint fails).
    """
    grounded = GroundedSearch(context.domain, context.problem.objects,
                              **({"max_nodes": max_nodes} if max_nodes else {}), feasibility=feasibility)
    feedback: list[str] = []
    rounds: list[Iteration] = []
    last_result: SearchResult | None = None
    previous_text = None
    for number in range(1, max_iterations + 1):
        started = time.perf_counter()
        try:
            proposal = backend.propose(context, feedback)
        except ReplyFormatError as exc:
            feedback = [str(exc)]
            rounds.append(Iteration(number, "", tuple(feedback), time.perf_counter() - started))
            log.info("planning iteration %d: unreadable reply: %s", number, exc)
            continue
        except PlanningError as exc:
            if not rounds:
                raise  # the backend cannot plan this at all (bad input)
            rounds.append(Iteration(number, "", (f"the planner stopped: {exc}",), time.perf_counter() - started))
            break
        try:
            steps, resolved = translate(context.domain, context.problem, list(proposal.steps))
            if proposal.raw_goal is not None:  # the goal as the reply wrote it: checked like its plan
                proposal = replace(proposal, goal=translate_goal(context.domain, context.problem, proposal.raw_goal,
                                                                 tuple(context.scene.colors.colors)))
        except TranslationError as exc:
            feedback = exc.messages
            rounds.append(Iteration(number, proposal.text, tuple(feedback), time.perf_counter() - started))
            log.info("planning iteration %d: translation failed: %s", number, exc)
            if proposal.text == previous_text:
                break
            previous_text = proposal.text
            continue
        result = (grounded.search(steps, context.problem.init) if search
                  else validate_only(context.domain, steps, context.problem.init, feasibility))
        last_result = result
        unmet = unmet_goal(proposal.goal, result.final_state) if result.ok else ()
        if result.ok and not unmet:
            rounds.append(Iteration(number, proposal.text, (), time.perf_counter() - started))
            log.info("planning iteration %d: grounded plan of %d actions", number, len(result.plan))
            goal = proposal.goal or skeleton_goal(context.domain, result.steps, result.final_state)
            return PlanOutcome(result.plan, result.steps, tuple(steps), goal, tuple(rounds), result, resolved)
        feedback = [goal_feedback(unmet, result) if unmet else search_feedback(context.domain, result, search)]
        rounds.append(Iteration(number, proposal.text, tuple(feedback), time.perf_counter() - started))
        log.info("planning iteration %d: search failed: %s", number, feedback[0])
        if proposal.text == previous_text:  # a backend that repeats itself will not converge
            break
        previous_text = proposal.text
    errors = next((r.errors for r in reversed(rounds) if r.proposal), rounds[-1].errors if rounds else ())
    raise RefinementError(f"no executable plan after {len(rounds)} iteration(s): {' '.join(errors)}",
                          tuple(rounds), last_result)


def plan_instruction(instruction: str, scene: Scene, planner: str | PlannerBackend = "rules",
                     state: RobotState | None = None, domain: Domain | None = None,
                     init: frozenset[Atom] | None = None, **options: object) -> PlanOutcome:
    """Plan ``instruction`` in ``scene`` from ``state`` (default: the initial robot state).

    Args:
        planner: a backend name of :data:`delta_bt.planning.backends.BACKENDS` or a backend.
        init: the believed state atoms to plan from (replanning mid-task: where the objects are
            now), instead of the scene's initial state.
        options: ``max_iterations``, ``feasibility``, ``max_nodes``, ``search``, ``images``, and the
            backend's own options (``config``, ``replay``, ``seed``).
    """
    from delta_bt.planning.backends import make_backend

    instruction = checked_instruction(instruction)
    domain = domain if domain is not None else load_domain()
    state = state if state is not None else RobotState()
    loop = {k: options.pop(k) for k in ("max_iterations", "feasibility", "max_nodes", "search") if k in options}
    images = tuple(options.pop("images", ()) or ())
    backend = make_backend(planner, **options) if isinstance(planner, str) else planner
    problem = problem_from_scene(scene, state)
    clash = sorted(n for n in (*problem.items, *problem.locations)
                   if n in domain.predicates or n in domain.types or domain.action(n) is not None)
    if clash:  # PDDL needs distinct names: a validator could not read the problem
        raise PlanningError(f"scene '{scene.name}': {', '.join(clash)} also name(s) a predicate, type or action of "
                            f"the domain {domain.name}; rename it in the scene file")
    if init is not None:
        problem = Problem(problem.name, problem.items, problem.locations, frozenset(init), problem.goal)
    context = PlanningContext(instruction, scene, problem, domain, state, images)
    try:
        outcome = plan_with_refinement(context, backend, **loop)
    except RefinementError as exc:
        if init is None or not loop.get("search", True):
            raise
        resumed = _resume(context, exc, loop.get("max_nodes"))
        if resumed is None:
            raise
        return resumed
    if init is not None and loop.get("search", True) and outcome.goal:
        return _rest(context, outcome, loop.get("max_nodes")) or outcome
    return outcome


def _rest(context: PlanningContext, outcome: PlanOutcome, max_nodes: int | None) -> PlanOutcome | None:
    """Mid-task, what is left of the skeleton: the grounded plan of its shortest tail that still
    meets the goal from the believed state (a replan after a pour must not pour again, nor one
    after a place pick up again what stands where it should), or None when only the whole does."""
    skeleton = outcome.skeleton
    found = _tail(context, skeleton, outcome.goal, range(len(skeleton), 0, -1), max_nodes)
    if found is None:
        return None
    tail, result = found
    return PlanOutcome(result.plan, result.steps, tail, outcome.goal, outcome.iterations, result,
                       outcome.resolved_names)


def _tail(context: PlanningContext, skeleton, goal: frozenset[Atom] | None, starts, max_nodes: int | None):
    """The first tail of ``skeleton`` (from each index of ``starts`` in turn) whose grounded plan
    works from the believed state and meets ``goal`` (when given): (tail, search result), or None."""
    grounded = GroundedSearch(context.domain, context.problem.objects,
                              **({"max_nodes": max_nodes} if max_nodes else {}))
    for k in starts:
        result = grounded.search(list(skeleton[k:]), context.problem.init)
        if result.ok and not (goal and unmet_goal(goal, result.final_state)):
            return tuple(skeleton[k:]), result
    return None


def _resume(context: PlanningContext, error: RefinementError, max_nodes: int | None) -> PlanOutcome | None:
    """Mid-task, the instruction's skeleton may start with steps already done (the bottle already
    on the shelf): the grounded plan of the shortest tail of the last skeleton that works from the
    believed state, or None."""
    last = next((r.proposal for r in reversed(error.iterations) if r.proposal), "")
    if not last:
        return None
    try:
        steps, resolved = translate(context.domain, context.problem, parse_reply(last))
        raw_goal = parse_goal(last)
        stated = None if raw_goal is None else translate_goal(context.domain, context.problem, raw_goal,
                                                              tuple(context.scene.colors.colors))
    except (TranslationError, PlanningError):
        return None
    found = _tail(context, steps, stated, range(1, len(steps)), max_nodes)
    if found is None:
        return None
    tail, result = found
    goal = stated or skeleton_goal(context.domain, result.steps, result.final_state)
    return PlanOutcome(result.plan, result.steps, tail, goal, error.iterations, result, resolved)
