"""Where what a user builds lives: parsed demonstrations' trajectory database and added meshes.

The user data folder is ``$DELTA_BT_DATA`` when set, else ``$XDG_DATA_HOME/delta-bt``, else
``~/.local/share/delta-bt`` (the XDG base directory convention). The databases that ship with
delta-bt (``delta_bt/skills/data/trajectories.json``, the catalogue's meshes) are read-only
defaults: nothing a command writes goes into the installed package.
"""

from __future__ import annotations

import os
from pathlib import Path

from delta_bt import config
from delta_bt.errors import ConfigError

#: The environment variable that moves the user data folder (tests point it at a temporary one).
ENVIRONMENT = "DELTA_BT_DATA"


def data_dir() -> Path:
    """The user data folder (not created)."""
    if os.environ.get(ENVIRONMENT):
        return Path(os.environ[ENVIRONMENT]).expanduser()
    xdg = os.environ.get("XDG_DATA_HOME")
    return (Path(xdg).expanduser() if xdg else Path.home() / ".local" / "share") / "delta-bt"


def trajectory_db() -> Path:
    """The user's trajectory database file (``demo parse`` writes it; runs read it when it exists)."""
    return data_dir() / "trajectories.json"


def mesh_dir() -> Path:
    """The folder of the meshes a user added (``mesh add``)."""
    return data_dir() / "meshes"


def resolve(named: str, by: str | Path, key: str) -> Path:
    """The file a file ``by`` names as ``named`` (its ``key``): an absolute path as it is; a
    relative one against ``by``'s folder, then against the project's root (where ``config/`` ships,
    the shipped trees' ``config/scenes/...``)."""
    path = Path(named).expanduser()
    here, root = Path(by).resolve().parent, config.CONFIG_ROOT.parent
    candidates = [path] if path.is_absolute() else [here / path, root / path]
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    raise ConfigError(f"'{named}' not found (looked in {', '.join(str(c.parent) for c in candidates)}); give a "
                      "path relative to this file, or to the delta-bt folder", source=str(by), key=key)
