"""Trees as BehaviorTree.CPP v4 XML: every shipped tree exports and imports back to the same tree
file; bad XML (malformed, a DTD bomb, an unknown node, a missing port) is one line naming the line."""

import contextlib
import io
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

from delta_bt.bt.btcpp import LEAVES, MAIN_TREE, from_xml, to_xml
from delta_bt.cli import main

TREES = sorted((Path(__file__).resolve().parents[2] / "trees").glob("*.yaml"))


@pytest.mark.parametrize("tree", TREES, ids=[t.stem for t in TREES])
def test_a_shipped_tree_exports_and_imports_back_to_the_same_tree_file(tree, tmp_path, domain):
    xml, back = tmp_path / "tree.xml", tmp_path / "back.yaml"
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["export", str(tree), "--format", "btcpp", "-o", str(xml)]) == 0
        assert main(["import", str(xml), "-o", str(back)]) == 0
    assert yaml.safe_load(back.read_text()) == yaml.safe_load(tree.read_text())
    root = ET.parse(xml).getroot()
    assert root.tag == "root" and root.get("BTCPP_format") == "4" and root.get("main_tree_to_execute") == MAIN_TREE
    models = {m.get("ID"): (m.tag, [p.get("name") for p in m]) for m in root.find("TreeNodesModel")}
    assert models == {node_id: (kind, ["action", "args"]) for node_id, (_, kind, _) in LEAVES.items()}
    main_tree = root.find(f"BehaviorTree[@ID='{MAIN_TREE}']")
    script = main_tree.find("Sequence/Script")
    assert script.get("name") == "initial blackboard" and script.get("code").startswith("plan_state:='[[")
    data = yaml.safe_load(tree.read_text())
    actions = [c for c in data["tree"]["children"]]
    retries = main_tree.findall(".//RetryUntilSuccessful")
    assert len(retries) == len(actions) and {r.get("num_attempts") for r in retries} == {"3"}
    first = actions[0]["children"][0]["action"]
    guard = main_tree.find(".//CheckPreconditions")
    assert [guard.get("action"), *guard.get("args").split(";")] == first


def _tree_xml(domain, leaf: str = '<RunSkill action="face" args="shelf;home"/>') -> str:
    return f"""<?xml version="1.0"?>
<root BTCPP_format="4" main_tree_to_execute="main">
  <BehaviorTree ID="main">
    <Sequence name="plan">
      {leaf}
    </Sequence>
  </BehaviorTree>
</root>
"""


def test_hand_written_xml_in_the_same_form_reads_with_an_empty_blackboard(domain):
    data = from_xml(_tree_xml(domain), "hand.xml", domain)
    assert data["tree"] == {"type": "sequence", "name": "plan",
                            "children": [{"type": "skill", "action": ["face", "shelf", "home"]}]}
    assert data["blackboard"] == {} and to_xml(data).count("<RunSkill") == 1


BOMB = """<?xml version="1.0"?>
<!DOCTYPE lolz [<!ENTITY lol "lol"><!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
<!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">]>
<root BTCPP_format="4"><BehaviorTree ID="main"><Sequence name="&lol3;"/></BehaviorTree></root>
"""

BAD = {
    "malformed XML": ("<root BTCPP_format='4'>\n  <BehaviorTree ID='main'>\n</root>\n", "tree.xml:3: malformed XML"),
    "an XML bomb": (BOMB, "tree.xml:2: DTDs and entity declarations are not accepted"),
    "an unknown node type": (None, "unknown node type <Parallel>"),
    "a missing port": ('<RunSkill action="face"/>', "<RunSkill> needs port 'args'"),
    "an unknown action": ('<ApplyEffects action="fly" args="a"/>', "unknown action 'fly'"),
    "not BT.CPP v4": ('<root BTCPP_format="3"/>', "expected <root BTCPP_format=\"4\">"),
}


@pytest.mark.parametrize("text, expected", BAD.values(), ids=BAD.keys())
def test_bad_xml_is_one_line_naming_the_line_and_exit_2(tmp_path, domain, text, expected):
    if text is None:
        text = _tree_xml(domain, "<Parallel/>")
    elif text.startswith("<") and not text.startswith(("<root", "<?xml")):
        text = _tree_xml(domain, text)
    path = tmp_path / "tree.xml"
    path.write_text(text)
    err = io.StringIO()
    started = time.perf_counter()
    with contextlib.redirect_stderr(err):
        code = main(["import", str(path), "-o", str(tmp_path / "out.yaml")])
    lines = err.getvalue().strip().splitlines()
    assert code == 2 and len(lines) == 1 and "Traceback" not in err.getvalue(), err.getvalue()
    assert expected.replace("tree.xml", str(path)) in lines[0], lines[0]
    # nothing was expanded, nothing written
    assert time.perf_counter() - started < 5.0 and not (tmp_path / "out.yaml").exists()


def _scripted_outcomes(data: dict, seed: int) -> dict[str, list[str]]:
    """Per leaf (by name): the statuses it returns, tick after tick. Guards and effects succeed; a
    skill runs a tick, then fails its first attempts (0, 1, or all 3 for one action) or succeeds."""
    import random

    rng = random.Random(seed)
    actions = [a["children"][0]["action"] for a in data["tree"]["children"]]
    doomed = rng.randrange(len(actions)) if seed % 2 else None  # odd seeds: one action fails every attempt
    outcomes: dict[str, list[str]] = {}
    for i, action in enumerate(actions):  # an action that comes again queues its outcomes after the first's
        text = " ".join(action)
        failures = 3 if i == doomed else rng.choice([0, 0, 1, 2])
        outcomes.setdefault(f"guard {text}", []).append("SUCCESS")
        outcomes.setdefault(f"skill {text}", []).extend(["RUNNING", "FAILURE"] * failures + ["RUNNING", "SUCCESS"])
        outcomes.setdefault(f"effects {text}", []).append("SUCCESS")
    return outcomes


def _leaf_name(element) -> str:
    kind = LEAVES[element.tag][0]
    return f"{kind} {element.get('action')} {' '.join(element.get('args').split(';'))}".strip()


def _py_trees_run(data: dict, outcomes: dict) -> tuple[str, list]:
    import py_trees

    log = []

    class Scripted(py_trees.behaviour.Behaviour):
        def update(self):
            status = outcomes[self.name].pop(0)
            log.append((self.name, status))
            return getattr(py_trees.common.Status, status)

    def build(node):
        if node["type"] == "sequence":
            children = [build(c) for c in node["children"]]
            return py_trees.composites.Sequence(node["name"], memory=True, children=children)
        if node["type"] == "retry":
            return py_trees.decorators.Retry("retry", build(node["child"]), node["attempts"])
        return Scripted(f"{node['type']} {' '.join(node['action'])}")

    root = build(data["tree"])
    for _ in range(1000):
        root.tick_once()
        if root.status != py_trees.common.Status.RUNNING:
            return root.status.name, log
    raise AssertionError("py_trees never finished")


def _btcpp_run(xml: str, outcomes: dict) -> tuple[str, list]:
    import behaviortreepy as bt

    root = ET.fromstring(xml)
    # behaviortreepy 0.1.4 registers Python nodes without ports (its register_simple_action takes
    # none), and BT.CPP refuses a port its node does not declare: the leaves' ports move into their
    # names for BT.CPP's factory; the structure (Sequence, RetryUntilSuccessful, Script) is as exported.
    for element in root.iter():
        if element.tag in LEAVES:
            element.set("name", _leaf_name(element))
            del element.attrib["action"], element.attrib["args"]
    log = []

    def tick(node):
        status = outcomes[node.name()].pop(0)
        log.append((node.name(), status))
        return getattr(bt.NodeStatus, status)

    factory = bt.BehaviorTreeFactory()
    factory.register_simple_stateful_action("RunSkill", tick, tick)  # a skill runs over ticks
    factory.register_simple_condition("CheckPreconditions", tick)
    factory.register_simple_action("ApplyEffects", tick)
    tree = factory.create_tree_from_text(ET.tostring(root, encoding="unicode"))
    for _ in range(1000):
        status = tree.tick_once()
        if status != bt.NodeStatus.RUNNING:
            return status.name, log
    raise AssertionError("BT.CPP never finished")


@pytest.mark.parametrize("tree", TREES, ids=[t.stem for t in TREES])
@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_behaviortree_cpp_runs_an_exported_tree_as_py_trees_does(tree, seed):
    """The same scripted leaf outcomes give the same leaf statuses, in the same order, and the same
    result in BehaviorTree.CPP (its own factory and XML parser, through behaviortreepy) as in py_trees.
    (Per tick the roots differ: BT.CPP's RetryUntilSuccessful retries within the tick, py_trees'
    Retry on the next one.)"""
    import copy

    data = yaml.safe_load(tree.read_text())
    outcomes = _scripted_outcomes(data, seed)
    expected = _py_trees_run(data, copy.deepcopy(outcomes))
    assert _btcpp_run(to_xml(data), copy.deepcopy(outcomes)) == expected
    assert expected[0] == ("FAILURE" if seed % 2 else "SUCCESS")
