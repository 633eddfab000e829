"""Shared test helpers (importable as ``helpers``): shipped scene paths, an open-table scene,
grasp poses and the independent plan validator."""

from __future__ import annotations

import numpy as np

from delta_bt import config
from delta_bt import geometry as geo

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


def horizontal_grasp_pose(position) -> np.ndarray:
    """Tool pose approaching along world +x, fingers closing along world y, tool x pointing down."""
    R = np.column_stack([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
    return geo.transform(R, np.asarray(position, dtype=float))


def up_validate(domain, problem, plan) -> str:
    """Validate ``plan`` for ``problem`` with unified-planning's validator (an independent oracle);
    returns the status name, ``VALID`` or ``INVALID``."""
    from unified_planning.io import PDDLReader
    from unified_planning.shortcuts import PlanValidator, get_environment

    from delta_bt.planning.problem import plan_to_pddl

    get_environment().credits_stream = None
    reader = PDDLReader()
    up_problem = reader.parse_problem_string(domain.text, problem.to_pddl(domain.name))
    up_plan = reader.parse_plan_string(up_problem, plan_to_pddl(tuple(plan)))
    with PlanValidator(problem_kind=up_problem.kind) as validator:
        return validator.validate(up_problem, up_plan).status.name
