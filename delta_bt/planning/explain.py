"""Explanations of plans: where a plan breaks (action index, unmet precondition, state)."""

from __future__ import annotations

from dataclasses import dataclass

from delta_bt.planning.domain import Domain, atom_text
from delta_bt.planning.problem import Problem
from delta_bt.planning.search import Step, StepFailure, simulate
from delta_bt.types import GroundAction


@dataclass(frozen=True)
class Explanation:
    """The result of replaying ``steps`` from the problem's initial state without repair."""

    executed: tuple[GroundAction, ...]
    failure: StepFailure | None

    def lines(self, domain: Domain) -> list[str]:
        """Human-readable report."""
        out = [f"{i + 1:>3}. {a}" for i, a in enumerate(self.executed)]
        if self.failure is None:
            out.append("the plan is executable as written")
            return out
        f = self.failure
        out.append(f"action {f.index + 1} fails: {f.describe(domain)}")
        out.append("state before it: " + " ".join(atom_text(a) for a in sorted(f.state)))
        return out

    def to_dict(self, domain: Domain) -> dict:
        """JSON-friendly form."""
        failure = None
        if self.failure is not None:
            failure = {"index": self.failure.index + 1, "action": self.failure.step.paper(domain),
                       "unmet": [atom_text(a) for a in self.failure.unmet], "reason": self.failure.reason,
                       "state": [atom_text(a) for a in sorted(self.failure.state)]}
        return {"executable": self.failure is None, "executed": [str(a) for a in self.executed], "failure": failure}




def explain(domain: Domain, problem: Problem, steps: list[Step]) -> Explanation:
    """Replay ``steps`` as written and report the first one that cannot run."""
    executed, _, failure = simulate(domain, steps, problem.init)
    return Explanation(tuple(executed), failure)
