"""Shared fixtures: the shipped robot, catalogue and domain, and scene files written for a test."""

from __future__ import annotations

from pathlib import Path

import pytest

from delta_bt.planning.domain import load_domain
from delta_bt.world.objects import load_catalogue
from delta_bt.world.robot_config import DEFAULT_ROBOT_DIR, Robot


@pytest.fixture(scope="session")
def robot() -> Robot:
    return Robot(DEFAULT_ROBOT_DIR)


@pytest.fixture(scope="session")
def catalogue():
    return load_catalogue()


@pytest.fixture(scope="session")
def domain():
    return load_domain()


@pytest.fixture
def write_scene(tmp_path: Path):
    """Write scene YAML text to a file in the test's folder; returns its path."""

    def write(text: str, name: str = "scene.yaml") -> Path:
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        return path

    return write


@pytest.fixture(autouse=True, scope="session")
def user_data_folder(tmp_path_factory):
    """Every test's user data (parsed demonstrations, added meshes) goes to a temporary folder, never
    to the home folder of the machine running the tests."""
    import os

    from delta_bt.user_data import ENVIRONMENT

    previous = os.environ.get(ENVIRONMENT)
    os.environ[ENVIRONMENT] = str(tmp_path_factory.mktemp("user_data"))
    yield
    if previous is None:
        os.environ.pop(ENVIRONMENT, None)
    else:
        os.environ[ENVIRONMENT] = previous
