"""The skill policies' numbers: every one in config/skills.yaml with its reason, typed when loaded."""

import re

import numpy as np
import pytest

from delta_bt import config
from delta_bt.errors import ConfigError
from delta_bt.motion.corridor import ENTRY_MAX_TURN
from delta_bt.skill_config import POLICIES, load_skill_config
from delta_bt.skills.shaping import TURNS

SHIPPED = config.CONFIG_ROOT / "skills.yaml"


def test_the_shipped_numbers_load_typed_and_reach_the_modules():
    assert load_skill_config() == POLICIES
    assert POLICIES.grasp.clearance == 0.008 and POLICIES.retreat.lifts[0] == (0.0, 0.05)
    np.testing.assert_allclose(np.degrees(TURNS), POLICIES.grasp.turns_deg)
    assert np.isclose(np.degrees(ENTRY_MAX_TURN), POLICIES.grasp.entry_max_turn_deg)


def test_every_number_has_its_reason_just_above_it():
    lines = SHIPPED.read_text().splitlines()
    for i, line in enumerate(lines):
        if re.match(r"^\s+\w+: \S", line):  # a value, not a section: a comment above it or above
            k = i - 1  # the values it is listed with
            while k >= 0 and not lines[k].strip().startswith("#"):
                assert re.match(r"^\s+\w+: \S", lines[k]), f"{line.strip()}: no reason above it"
                k -= 1


def test_a_bad_value_names_the_file_line_and_key(tmp_path):
    bad = tmp_path / "skills.yaml"
    bad.write_text(SHIPPED.read_text().replace("clearance: 0.008", "clearance: wide"))
    with pytest.raises(ConfigError, match=r"skills.yaml:\d+: key 'grasp.clearance'"):
        load_skill_config(bad)
