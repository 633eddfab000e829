"""Planner backends, by name: ``rules`` (offline default), ``openai``, ``replay`` and
``simulated_vlm`` (a seeded simulation of a VLM's planning errors, for the evaluation)."""

from __future__ import annotations

from collections.abc import Callable

from delta_bt.errors import UnknownNameError
from delta_bt.planning.backends.base import PlannerBackend, PlanningContext, Proposal


def _rules(**_: object) -> PlannerBackend:
    from delta_bt.planning.backends.rules import RulesBackend

    return RulesBackend()


def _openai(config: str | None = None, **_: object) -> PlannerBackend:
    from delta_bt.planning.backends.openai import OpenAIBackend, load_openai_config

    return OpenAIBackend(load_openai_config(config))


def _replay(replay: str | None = None, **_: object) -> PlannerBackend:
    from delta_bt.errors import PlanningError
    from delta_bt.planning.backends.replay import ReplayBackend

    if not replay:
        raise PlanningError("the replay planner needs a file of recorded replies (--replay FILE)")
    return ReplayBackend(replay)


def _simulated_vlm(seed: int | None = None, **_: object) -> PlannerBackend:
    from delta_bt.planning.backends.simulated_vlm import SimulatedVLMBackend

    return SimulatedVLMBackend(seed if seed is not None else 0)


#: name -> factory(**options). Feeds the CLI's choices and the tests.
BACKENDS: dict[str, Callable[..., PlannerBackend]] = {"rules": _rules, "openai": _openai, "replay": _replay,
                                                      "simulated_vlm": _simulated_vlm}


def make_backend(name: str, **options: object) -> PlannerBackend:
    """The backend called ``name``; options: ``config`` (openai), ``replay`` (replay file),
    ``seed`` (simulated_vlm)."""
    if name not in BACKENDS:
        raise UnknownNameError("planner", name, list(BACKENDS))
    return BACKENDS[name](**options)


__all__ = ["BACKENDS", "PlannerBackend", "PlanningContext", "Proposal", "make_backend"]
