"""The delta-bt exception tree: one root, one subclass per kind of failure.

Every message says what was wrong, where (file, line, key or name) and what would be valid.
"""

from __future__ import annotations


class DeltaBTError(Exception):
    """Root of every error delta-bt raises on purpose."""


class ConfigError(DeltaBTError):
    """A configuration or data file is malformed: names the file, line and key."""

    def __init__(self, message: str, *, source: str | None = None, key: str | None = None,
                 line: int | None = None) -> None:
        self.source = source
        self.key = key
        self.line = line
        if source is None and key and key.startswith("-"):  # a command-line argument, not a file's key
            super().__init__(f"argument {key}: {message}")
            return
        where = source or "<config>"
        if line is not None:
            where += f":{line}"
        if key:
            where += f": key '{key}'"
        super().__init__(f"{where}: {message}")


class SceneError(ConfigError):
    """A scene file is malformed or inconsistent (unknown object, missing mesh, bad location)."""


class RobotModelError(DeltaBTError):
    """The robot description (URDF, robot.yaml, camera.yaml) is missing or inconsistent."""


class UnknownNameError(DeltaBTError, KeyError):
    """A name (object, location, joint, frame, registry entry) that is not defined."""

    def __init__(self, kind: str, name: str, known: list[str] | tuple[str, ...]) -> None:
        self.kind = kind
        self.name = name
        self.known = sorted(known)
        super().__init__(f"unknown {kind} '{name}'; known: {', '.join(self.known) or '(none)'}")

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return self.args[0]


class SimulationError(DeltaBTError):
    """A simulator request that cannot be carried out (bad trajectory shape, bad state)."""


class PlanningError(DeltaBTError):
    """The task planner cannot produce a plan (bad domain, untranslatable or unrepairable plan)."""


class DomainError(PlanningError):
    """The PDDL domain file is missing, malformed or outside what delta-bt's planner handles."""


class CancelledError(DeltaBTError):
    """Work stopped because it was cancelled (a halted tree, Ctrl-C, SIGTERM)."""
