"""Shared fixtures: the shipped robot and catalogue, and scene files written for a test."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from delta_bt import config
from delta_bt import geometry as geo
from delta_bt.world.objects import load_catalogue
from delta_bt.world.robot_config import DEFAULT_ROBOT_DIR, Robot

SCENES = config.CONFIG_ROOT / "scenes"
SCENE_NAMES = ("tight_shelf", "chemical_lab", "grocery_stocking")

#: A plain table with a few objects, free of obstacles, for scripted simulator tests.
OPEN_TABLE = """\
name: open_table
robot: kinova_gen3
mount: table
boxes:
  - {name: table, size: [1.4, 1.6, 0.04], position: [0.45, 0.0, -0.02]}
cylinders:
  - {name: coaster, radius: 0.05, height: 0.005, position: [0.62, 0.25, 0.0]}
locations:
  - {name: table_area, surface: table, center: [0.65, 0.0], size: [0.4, 0.8]}
  - {name: coaster, surface: coaster, center: [0.62, 0.25], size: [0.08, 0.08]}
objects:
  - {name: beaker, type: beaker, location: table_area, position: [0.0, 0.0], liquid: {blue: 60}}
  - {name: cup, type: measuring_cup, location: table_area, position: [0.0, -0.22], liquid: {yellow: 60}}
"""


@pytest.fixture(scope="session")
def robot() -> Robot:
    return Robot(DEFAULT_ROBOT_DIR)


@pytest.fixture(scope="session")
def catalogue():
    return load_catalogue()


@pytest.fixture
def write_scene(tmp_path: Path):
    """Write scene YAML text to a file in the test's folder; returns its path."""

    def write(text: str, name: str = "scene.yaml") -> Path:
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        return path

    return write


def horizontal_grasp_pose(position) -> np.ndarray:
    """Tool pose approaching along world +x, fingers closing along world y, tool x pointing down."""
    R = np.column_stack([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
    return geo.transform(R, np.asarray(position, dtype=float))
