"""``delta-bt plan INSTRUCTION --scene SCENE``: instruction -> skeleton -> grounded plan, printed
(text or JSON), with the PDDL files written on request and, on failure, the failing action."""

from __future__ import annotations

import argparse
import json
import sys


def plan_command(args: argparse.Namespace) -> int:
    """``delta-bt plan INSTRUCTION --scene SCENE``: the exit status (0 planned, 1 no plan)."""
    from delta_bt.files import write_text_atomic
    from delta_bt.planning.domain import load_domain
    from delta_bt.planning.problem import plan_to_pddl, problem_from_scene
    from delta_bt.planning.refine import RefinementError, plan_instruction
    from delta_bt.world.scene import load_scene

    scene = load_scene(args.scene, args.seed)
    domain = load_domain(args.domain) if args.domain else load_domain()
    options = {"config": args.planner_config, "replay": args.replay, "max_iterations": args.max_iterations}
    try:
        outcome = plan_instruction(args.instruction, scene, args.planner, domain=domain, **options)
    except RefinementError as exc:
        report = {"success": False, "instruction": args.instruction, "error": str(exc),
                  "iterations": [{"number": i.number, "proposal": i.proposal, "errors": list(i.errors)}
                                 for i in exc.iterations]}
        if args.explain and exc.last is not None:
            failure = exc.last.failure
            report["explanation"] = {
                "partial_plan": [str(a) for a in exc.last.plan],
                "searched": [f"{i}. {st.paper(domain)}" for i, st in enumerate(exc.last.failed_sequence, start=1)],
                "failure": {"index": failure.index + 1, "action": failure.step.paper(domain),
                            "unmet": [" ".join(a) for a in failure.unmet], "reason": failure.reason,
                            "state": [" ".join(a) for a in sorted(failure.state)]}}
        if args.json:
            print(json.dumps(report, indent=2))
        else:
            print(f"delta-bt: planning failed: {exc}", file=sys.stderr)
            if "explanation" in report:
                print("  searched: " + ", ".join(report["explanation"]["searched"]), file=sys.stderr)
            for key, value in report.get("explanation", {}).get("failure", {}).items():
                text = " ".join(f"({v})" for v in value) if isinstance(value, list) else value
                print(f"  {key}: {text}", file=sys.stderr)
        return 1
    problem = problem_from_scene(scene).with_goal(outcome.goal)
    if args.pddl_out:
        write_text_atomic(f"{args.pddl_out}/domain.pddl", domain.text)
        write_text_atomic(f"{args.pddl_out}/problem.pddl", problem.to_pddl(domain.name))
        write_text_atomic(f"{args.pddl_out}/plan.pddl", plan_to_pddl(outcome.plan))
    if args.json:
        print(json.dumps({
            "success": True, "instruction": args.instruction, "scene": scene.name, "seed": scene.seed,
            "planner": args.planner, "skeleton": [s.paper(domain) for s in outcome.skeleton],
            "steps": [s.paper(domain) for s in outcome.steps], "plan": [str(a) for a in outcome.plan],
            "goal": [" ".join(a) for a in sorted(outcome.goal)], "resolved_names": outcome.resolved_names,
            "iterations": [{"number": i.number, "proposal": i.proposal, "errors": list(i.errors),
                            "seconds": round(i.seconds, 4)} for i in outcome.iterations],
            "search_nodes": outcome.search.nodes}, indent=2))
        return 0
    print(f"instruction: {args.instruction}")
    print(f"skeleton ({args.planner}): " + ", ".join(s.paper(domain) for s in outcome.skeleton))
    print(f"grounded plan ({len(outcome.plan)} actions, {len(outcome.iterations)} iteration(s)):")
    for i, (step, action) in enumerate(zip(outcome.steps, outcome.plan), start=1):
        inserted = "" if step in outcome.skeleton else "   (inserted by the search)"
        print(f"  {i:>2}. {step.paper(domain):<36} {action}{inserted}")
    if args.pddl_out:
        print(f"wrote {args.pddl_out}/domain.pddl, problem.pddl, plan.pddl")
    return 0
