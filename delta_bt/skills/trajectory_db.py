"""The trajectory database: one demonstrated trajectory per skill, in a versioned JSON file.

```json
{"format": "delta-bt trajectory database", "version": 1,
 "skills": {"pick": {"source": "...", "object": "cola_bottle", "reference": "initial object pose",
                     "parameters": {...}, "times": [s, ...],
                     "T_ref_ee": [[16 numbers, row-major 4x4], ...], "T_ref_obj": [[16 numbers], ...]}}}
```

``T_ref_ee`` is the robot tool frame's trajectory in the skill's reference frame (pick: the
object's initial pose; place: its final pose; pour: the target container), ready for
:func:`delta_bt.skills.retarget.retarget`. Writes are atomic (a temporary file renamed over the
old one), so an interrupted write never corrupts an existing database; loading checks every
entry and names the bad one.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from delta_bt.errors import ConfigError, UnknownNameError
from delta_bt.files import write_text_atomic
from delta_bt.world.demonstration import SKILLS

FORMAT = "delta-bt trajectory database"
VERSION = 1
#: The database that ships with delta-bt, built from the simulated demonstrations beside it.
DEFAULT_DB = Path(__file__).resolve().parent / "data" / "trajectories.json"
DEFAULT_DEMOS = Path(__file__).resolve().parent / "data" / "demos"


def run_default() -> Path:
    """The database a run uses when its tree names ``trajectories: default``: the user's (what
    ``delta-bt demo parse`` built, :func:`delta_bt.user_data.trajectory_db`) when there is one,
    else the shipped :data:`DEFAULT_DB`."""
    from delta_bt.user_data import trajectory_db

    user = trajectory_db()
    return user if user.is_file() else DEFAULT_DB


@dataclass(frozen=True, eq=False)
class TrajectoryEntry:
    """One skill's trajectory (see the module docstring)."""

    skill: str
    source: str
    object: str
    reference: str
    parameters: dict
    times: np.ndarray
    T_ref_ee: np.ndarray
    T_ref_obj: np.ndarray

    def to_json(self) -> dict:
        """JSON-ready form (numbers rounded to 1e-6 so a rebuild writes the same text)."""
        def poses(T: np.ndarray) -> list:
            return [[round(float(v), 6) + 0.0 for v in M.reshape(-1)] for M in T]

        return {"source": self.source, "object": self.object, "reference": self.reference,
                "parameters": self.parameters, "times": [round(float(t), 6) for t in self.times],
                "T_ref_ee": poses(self.T_ref_ee), "T_ref_obj": poses(self.T_ref_obj)}


class TrajectoryDB:
    """Skill name -> :class:`TrajectoryEntry`."""

    def __init__(self, entries: dict[str, TrajectoryEntry] | None = None) -> None:
        self.entries = dict(entries or {})

    def get(self, skill: str) -> TrajectoryEntry:
        """The entry for ``skill``."""
        if skill not in self.entries:
            raise UnknownNameError("skill in the trajectory database", skill, list(self.entries))
        return self.entries[skill]

    def put(self, entry: TrajectoryEntry) -> None:
        """Add or replace ``entry``."""
        self.entries[entry.skill] = entry

    def to_text(self) -> str:
        """The database file's text."""
        return json.dumps({"format": FORMAT, "version": VERSION,
                           "skills": {k: self.entries[k].to_json() for k in sorted(self.entries)}}, indent=1) + "\n"

    def save(self, path: str | Path) -> Path:
        """Write atomically to ``path``."""
        return write_text_atomic(path, self.to_text())

    @classmethod
    def load(cls, path: str | Path = DEFAULT_DB) -> TrajectoryDB:
        """Read and validate a database file."""
        path = Path(path)
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise ConfigError("trajectory database not found", source=str(path)) from None
        except json.JSONDecodeError as exc:
            raise ConfigError(f"not JSON: {exc.msg}", source=str(path), line=exc.lineno) from None
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise ConfigError(f"not a trajectory database (expected format '{FORMAT}')", source=str(path),
                              key="format")
        if data.get("version") != VERSION:
            raise ConfigError(f"version {data.get('version')!r} is not supported (this is version {VERSION})",
                              source=str(path), key="version")
        entries = {}
        for skill, raw in (data.get("skills") or {}).items():
            entries[skill] = _entry(skill, raw, str(path))
        return cls(entries)


def _entry(skill: str, raw: object, source: str) -> TrajectoryEntry:
    where = f"skills.{skill}"
    if skill not in SKILLS:
        raise ConfigError(f"unknown skill; valid: {', '.join(SKILLS)}", source=source, key=where)
    if not isinstance(raw, dict):
        raise ConfigError("expected an object", source=source, key=where)
    for key in ("source", "object", "reference", "parameters", "times", "T_ref_ee", "T_ref_obj"):
        if key not in raw:
            raise ConfigError("missing key", source=source, key=f"{where}.{key}")
    try:
        times = np.array(raw["times"], dtype=float)
        ee = np.array(raw["T_ref_ee"], dtype=float).reshape(-1, 4, 4)
        obj = np.array(raw["T_ref_obj"], dtype=float).reshape(-1, 4, 4)
    except (TypeError, ValueError):
        raise ConfigError("times must be numbers and poses lists of 16 numbers", source=source, key=where) from None
    if not (len(times) == len(ee) == len(obj)) or len(times) < 2:
        raise ConfigError(f"times, T_ref_ee and T_ref_obj must have one entry per waypoint (>= 2); got "
                          f"{len(times)}, {len(ee)}, {len(obj)}", source=source, key=where)
    for name, T in (("T_ref_ee", ee), ("T_ref_obj", obj)):
        R = T[:, :3, :3]
        if np.abs(np.einsum("nij,nkj->nik", R, R) - np.eye(3)).max() > 1e-4 or np.abs(
                T[:, 3] - [0, 0, 0, 1]).max() > 1e-9:
            raise ConfigError("poses must be rigid transforms (orthonormal rotation, last row 0 0 0 1)",
                              source=source, key=f"{where}.{name}")
    return TrajectoryEntry(skill, str(raw["source"]), str(raw["object"]), str(raw["reference"]),
                           dict(raw["parameters"]), times, ee, obj)


def entry_from_parse(parsed, source: str) -> TrajectoryEntry:
    """A database entry from :class:`delta_bt.skills.demo_parse.ParsedDemo`."""
    return TrajectoryEntry(parsed.skill, source, parsed.object, parsed.reference, parsed.parameters,
                           parsed.times, parsed.T_ref_ee, parsed.T_ref_obj)


def build(demos: Path = DEFAULT_DEMOS, progress=None) -> TrajectoryDB:
    """Parse the demonstrations ``demos/<skill>`` of every skill into a database."""
    from delta_bt.skills.demo_parse import ParseConfig, parse_demonstration

    db = TrajectoryDB()
    for skill in SKILLS:
        folder = Path(demos) / skill
        # the shipped recordings (of an opaque bottle) are parsed with the depth they were recorded with
        parsed = parse_demonstration(folder, ParseConfig(depth="auto"), progress=progress)
        db.put(entry_from_parse(parsed, f"demos/{skill}"))
    return db
