"""Planner backend for any OpenAI-compatible chat-completions endpoint (a hosted or local VLM).

The base URL, model and the *name* of the environment variable holding the API key come from
``config/planners.yaml`` (section ``openai``), overridable by ``DELTA_BT_OPENAI_BASE_URL`` and
``DELTA_BT_OPENAI_MODEL``. The key itself is read from the environment at request time and is
never logged, recorded or put in an error message. The reply is data: its plan and its ``Goal:``
block (the goal the plan achieves, which the refinement loop checks like the plan) are parsed
strictly by :func:`delta_bt.planning.translator.parse_reply` and ``parse_goal``, never evaluated.
"""

from __future__ import annotations

import base64
import json
import mimetypes
import os
import urllib.error
import urllib.request
from dataclasses import dataclass
from pathlib import Path

from delta_bt import config
from delta_bt.errors import PlanningError
from delta_bt.planning.backends.base import PlannerBackend, PlanningContext, Proposal
from delta_bt.planning.prompts import load_task_prompt, render
from delta_bt.planning.translator import ReplyFormatError, parse_goal, parse_reply


@dataclass(frozen=True)
class OpenAIConfig:
    """``config/planners.yaml`` section ``openai``."""

    base_url: str
    model: str
    api_key_env: str = "OPENAI_API_KEY"
    timeout_s: float = 60.0
    temperature: float = 0.0
    vision: bool = True
    record: str | None = None


@dataclass(frozen=True)
class PlannersConfig:
    """``config/planners.yaml``."""

    openai: OpenAIConfig


def load_openai_config(path: str | Path | None = None) -> OpenAIConfig:
    """The endpoint settings, with the environment overrides applied."""
    cfg = config.load(PlannersConfig, Path(path) if path else config.CONFIG_ROOT / "planners.yaml").openai
    return OpenAIConfig(os.environ.get("DELTA_BT_OPENAI_BASE_URL", cfg.base_url),
                        os.environ.get("DELTA_BT_OPENAI_MODEL", cfg.model), cfg.api_key_env, cfg.timeout_s,
                        cfg.temperature, cfg.vision, cfg.record)


class OpenAIBackend(PlannerBackend):
    """Chat-completions planner (the paper's VLM planner)."""

    name = "openai"

    def __init__(self, settings: OpenAIConfig | None = None) -> None:
        self.settings = settings if settings is not None else load_openai_config()
        self.prompt = load_task_prompt()
        self._last_text = ""

    def _key(self) -> str:
        key = os.environ.get(self.settings.api_key_env, "")
        if not key:
            raise PlanningError(f"the openai planner needs an API key in the environment variable "
                                f"{self.settings.api_key_env} (named by api_key_env in config/planners.yaml)")
        return key

    def _messages(self, context: PlanningContext, feedback: list[str]) -> list[dict]:
        messages = render(self.prompt, context, feedback, self._last_text)
        if self.settings.vision and context.images:
            parts = [{"type": "text", "text": messages[-1]["content"]}]
            for image in context.images:
                kind = mimetypes.guess_type(str(image))[0] or "image/png"
                data = base64.b64encode(Path(image).read_bytes()).decode("ascii")
                parts.append({"type": "image_url", "image_url": {"url": f"data:{kind};base64,{data}"}})
            messages[-1] = {"role": "user", "content": parts}
        return messages

    def propose(self, context: PlanningContext, feedback: list[str]) -> Proposal:
        """Ask the endpoint for a plan and parse its reply strictly."""
        body = json.dumps({"model": self.settings.model, "temperature": self.settings.temperature,
                           "messages": self._messages(context, feedback)}).encode("utf-8")
        url = self.settings.base_url.rstrip("/") + "/chat/completions"
        request = urllib.request.Request(url, data=body, method="POST", headers={
            "Content-Type": "application/json", "Authorization": f"Bearer {self._key()}"})
        try:
            with urllib.request.urlopen(request, timeout=self.settings.timeout_s) as response:
                payload = json.loads(response.read().decode("utf-8"))
        except urllib.error.HTTPError as exc:
            detail = exc.read().decode("utf-8", "replace")[:200]
            raise PlanningError(f"planner endpoint {url} answered HTTP {exc.code}: {detail}") from None
        except (urllib.error.URLError, TimeoutError, OSError) as exc:
            raise PlanningError(f"cannot reach the planner endpoint {url}: {getattr(exc, 'reason', exc)}") from None
        except json.JSONDecodeError:
            raise PlanningError(f"planner endpoint {url} did not answer JSON") from None
        try:
            text = payload["choices"][0]["message"]["content"]
        except (KeyError, IndexError, TypeError):
            raise PlanningError(f"planner endpoint {url} answered without choices[0].message.content") from None
        if not isinstance(text, str):
            raise PlanningError(f"planner endpoint {url} answered a non-text message")
        self._last_text = text
        if self.settings.record:
            with open(self.settings.record, "a", encoding="utf-8") as log:
                log.write(json.dumps({"instruction": context.instruction, "reply": text}) + "\n")
        steps, goal = tuple(parse_reply(text)), parse_goal(text)
        if goal is None:
            raise ReplyFormatError("the reply has no Goal: block; after the plan, write the line Goal: and then the "
                                   "conditions the plan achieves, one per line, e.g. (at beaker coaster)")
        return Proposal(text, steps, raw_goal=goal)
