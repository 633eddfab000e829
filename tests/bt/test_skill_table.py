"""Every action of the domain has a robot skill, and a tree naming one that has none is refused."""

import pytest

from delta_bt.bt import yaml_io
from delta_bt.bt.behaviours import Skill
from delta_bt.bt.robot_skills import RobotSkills
from delta_bt.bt.skill_table import SKILLS, unskilled
from delta_bt.planning.domain import DEFAULT_DOMAIN, load_domain


def test_the_table_names_one_skill_for_every_action_of_the_domain_and_nothing_else(domain):
    assert unskilled(domain.actions) == []
    assert set(SKILLS) == set(domain.actions)
    for action, (method, what) in SKILLS.items():
        assert callable(getattr(RobotSkills, method, None)), f"{action}: RobotSkills has no {method}"
        assert what
    assert len({method for method, _ in SKILLS.values()}) == len(SKILLS)


def test_a_tree_naming_an_action_without_a_skill_is_refused_at_its_line(tmp_path):
    # A domain that adds an action the robot has no skill for: its trees load up to that leaf.
    text = DEFAULT_DOMAIN.read_text()
    extra = """  (:action wipe
    :parameters (?l - location)
    :precondition (and (arm-ready) (facing ?l))
    :effect (and (mapped ?l)))
"""
    cut = text.rstrip().rstrip(")")
    (tmp_path / "domain.pddl").write_text(cut + "\n" + extra + ")\n")
    domain = load_domain(tmp_path / "domain.pddl")
    assert unskilled(domain.actions) == ["wipe"]
    tree = tmp_path / "tree.yaml"
    tree.write_text("""format: delta-bt tree
version: 1
scene: config/scenes/tight_shelf.yaml
tree:
  type: sequence
  name: plan
  children:
    - {type: guard, action: [wipe, shelf]}
    - {type: skill, action: [wipe, shelf]}
""")
    with pytest.raises(yaml_io.TreeError, match=r"tree.yaml:9: key 'tree.children\[1\].action': no robot skill "
                                                 r"carries out 'wipe'; the actions with skills: face, initpose, "):
        yaml_io.load(tree, domain, lambda a: Skill(f"skill {a}", lambda c, n: (True, "")))
