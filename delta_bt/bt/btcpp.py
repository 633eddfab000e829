"""Trees as BehaviorTree.CPP v4 XML, both ways (``delta-bt export`` / ``delta-bt import``).

The mapping, node by node (the YAML form is ``trees/README.md``'s)::

    sequence          <Sequence name="...">                    (py_trees' memory sequence is BT.CPP's Sequence)
    retry             <RetryUntilSuccessful num_attempts="N">
    guard             <CheckPreconditions action="pick" args="cola;shelf"/>   a Condition
    skill             <RunSkill action="pick" args="cola;shelf"/>             an Action
    effects           <ApplyEffects action="pick" args="cola;shelf"/>         an Action

``args`` is BT.CPP's string form of a ``std::vector<std::string>`` (items joined by ``;``). The
main tree, ``delta_bt``, is ``<Sequence name="delta-bt">``: first a ``<Script name="initial
blackboard">`` that sets ``plan_state`` (the initial ``/plan/state``, JSON: a list of atoms,
each a list of names) and ``motion_attempt``, then the plan. A ``<TreeNodesModel>`` declares the
three custom nodes and their ports, and ``<DeltaBT>`` keeps what the tree was compiled for
(instruction, scene, seed, goal, databases, perception), so that importing gives the YAML tree
back exactly.

Reading XML: DTDs and entity declarations are refused (no entity expansion, so no XML bomb);
every error names the file and the line and says what would be valid.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path
from xml.parsers import expat

from delta_bt.bt import yaml_io
from delta_bt.bt.behaviours import ATTEMPT, STATE
from delta_bt.errors import ConfigError
from delta_bt.planning.domain import Domain

MAIN_TREE = "delta_bt"
#: Custom node ID -> (YAML node type, BT.CPP node kind, what it does).
LEAVES = {
    "CheckPreconditions": ("guard", "Condition", "SUCCESS when the action's preconditions hold in plan_state"),
    "RunSkill": ("skill", "Action", "the robot's skill for the action (perception, retargeting, motion)"),
    "ApplyEffects": ("effects", "Action", "applies the action's PDDL effects to plan_state"),
}
_LEAF_OF = {kind: node_id for node_id, (kind, _, _) in LEAVES.items()}
#: YAML blackboard key -> BT.CPP blackboard key (BT.CPP's script names take no slashes).
BLACKBOARD_KEYS = {STATE: "plan_state", ATTEMPT: "motion_attempt"}
_META = ("instruction", "scene", "seed", "goal", "databases", "perception")
_TEXT = ("instruction", "scene")  # kept as text; the others as JSON
VALID_NODES = ("Sequence", "RetryUntilSuccessful", *LEAVES)
#: The initial-blackboard Script of a tree whose blackboard is empty (BT.CPP wants some code).
EMPTY_SCRIPT = "motion_attempt:=0"


class XMLTreeError(ConfigError):
    """A BT.CPP XML file that cannot be read as a delta-bt tree: names the file and line."""


# -- export ------------------------------------------------------------------------------------
def to_xml(data: dict) -> str:
    """The BT.CPP v4 XML of a tree file's data (a checked YAML tree file, as read)."""
    root = ET.Element("root", {"BTCPP_format": "4", "main_tree_to_execute": MAIN_TREE})
    meta = ET.SubElement(root, "DeltaBT", {"format": yaml_io.FORMAT, "version": str(yaml_io.VERSION)})
    for key in _META:
        if key in data:
            meta.set(key, str(data[key]) if key in _TEXT else json.dumps(data[key]))
    tree = ET.SubElement(root, "BehaviorTree", {"ID": MAIN_TREE})
    main = ET.SubElement(tree, "Sequence", {"name": "delta-bt"})
    blackboard = data.get("blackboard") or {}
    code = "; ".join(f"{BLACKBOARD_KEYS.get(k, k)}:='{json.dumps(v)}'" for k, v in blackboard.items())
    ET.SubElement(main, "Script", {"name": "initial blackboard", "code": code or EMPTY_SCRIPT})
    main.append(_node(data["tree"]))
    model = ET.SubElement(root, "TreeNodesModel")
    for node_id, (_, kind, text) in LEAVES.items():
        entry = ET.SubElement(model, kind, {"ID": node_id})
        ET.SubElement(entry, "input_port", {"name": "action", "type": "std::string"}).text = f"PDDL action; {text}"
        ET.SubElement(entry, "input_port", {"name": "args", "type": "std::vector<std::string>"}).text = \
            "its arguments, joined by ';'"
    ET.indent(root, space="  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def _node(data: dict) -> ET.Element:
    kind = data["type"]
    if kind == "sequence":
        element = ET.Element("Sequence", {"name": str(data.get("name", "sequence"))})
        element.extend(_node(child) for child in data["children"])
        return element
    if kind == "retry":
        element = ET.Element("RetryUntilSuccessful", {"num_attempts": str(data["attempts"])})
        element.append(_node(data["child"]))
        return element
    name, *args = data["action"]
    return ET.Element(_LEAF_OF[kind], {"action": name, "args": ";".join(args)})


def export_tree(tree_path: str | Path, domain: Domain) -> str:
    """The XML of the tree file at ``tree_path``, checked as ``delta-bt run`` checks it first."""
    from delta_bt import config
    from delta_bt.bt.behaviours import Skill

    yaml_io.load(tree_path, domain, lambda a: Skill(f"skill {a}", lambda c, n: (False, "not bound")))
    return to_xml(config.read_yaml(tree_path).data)


# -- import ------------------------------------------------------------------------------------
class _Element:
    """An XML element with the line it starts on."""

    def __init__(self, tag: str, attrs: dict, line: int) -> None:
        self.tag, self.attrs, self.line, self.children = tag, attrs, line, []


def parse_xml(text: str, source: str) -> _Element:
    """Parse ``text`` with expat, refusing DTDs and entities; elements keep their line numbers."""
    parser = expat.ParserCreate()
    stack: list[_Element] = []
    top: list[_Element] = []

    def refuse(*_args) -> None:
        raise XMLTreeError("DTDs and entity declarations are not accepted (BT.CPP trees need none)",
                           source=source, line=parser.CurrentLineNumber)

    def start(tag, attrs) -> None:
        element = _Element(tag, attrs, parser.CurrentLineNumber)
        (stack[-1].children if stack else top).append(element)
        stack.append(element)

    parser.StartDoctypeDeclHandler = refuse
    parser.EntityDeclHandler = refuse
    parser.StartElementHandler = start
    parser.EndElementHandler = lambda tag: stack.pop()
    try:
        parser.Parse(text, True)
    except expat.ExpatError as exc:
        raise XMLTreeError(f"malformed XML: {expat.ErrorString(exc.code)} (column {exc.offset + 1})",
                           source=source, line=exc.lineno) from None
    return top[0]


def from_xml(text: str, source: str, domain: Domain) -> dict:
    """A YAML tree file's data from BT.CPP XML written by :func:`to_xml` (or by hand, in its form)."""
    root = parse_xml(text, source)

    def error(element: _Element, message: str) -> XMLTreeError:
        return XMLTreeError(message, source=source, line=element.line)

    if root.tag != "root" or root.attrs.get("BTCPP_format") != "4":
        raise error(root, 'expected <root BTCPP_format="4"> (BehaviorTree.CPP v4 XML)')
    trees = {c.attrs.get("ID"): c for c in root.children if c.tag == "BehaviorTree"}
    main_id = root.attrs.get("main_tree_to_execute", next(iter(trees), None))
    if main_id not in trees:
        raise error(root, f"no <BehaviorTree ID=\"{main_id}\"> (the main tree); trees: {', '.join(map(str, trees))}")
    main = trees[main_id]
    if len(main.children) != 1:
        raise error(main, "a BehaviorTree holds exactly one root node")
    data: dict = {"format": yaml_io.FORMAT, "version": yaml_io.VERSION}
    meta = next((c for c in root.children if c.tag == "DeltaBT"), None)
    for key in _META:
        if meta is not None and key in meta.attrs:
            if key in _TEXT:
                data[key] = meta.attrs[key]
                continue
            try:
                data[key] = json.loads(meta.attrs[key])
            except ValueError:
                raise error(meta, f"<DeltaBT> attribute '{key}' is not JSON (e.g. seed=\"null\", "
                                  f"goal='[[\"at\", \"beaker\", \"coaster\"]]')") from None
    top = main.children[0]
    blackboard: dict = {}
    if top.tag == "Sequence" and top.attrs.get("name") == "delta-bt" and top.children and \
            top.children[0].tag == "Script":
        blackboard = _blackboard(top.children[0], error)
        if len(top.children) != 2:
            raise error(top, "the delta-bt sequence holds the initial-blackboard Script and the plan")
        top = top.children[1]
    order = ["format", "version", "instruction", "scene", "seed", "goal", "databases"]
    out = {k: data[k] for k in order if k in data}
    out["blackboard"] = blackboard
    if "perception" in data:
        out["perception"] = data["perception"]
    out["tree"] = _data(top, error, domain)
    return out


def _blackboard(script: _Element, error) -> dict:
    keys = {v: k for k, v in BLACKBOARD_KEYS.items()}
    out = {}
    for statement in filter(None, (s.strip() for s in script.attrs.get("code", "").split("; "))):
        key, sep, value = statement.partition(":=")
        if not sep:
            raise error(script, f"expected 'key:=value' statements, got '{statement[:40]}'")
        value = value.strip()
        if value.startswith("'") and value.endswith("'"):
            value = value[1:-1]
        try:
            parsed = json.loads(value)
        except ValueError:
            raise error(script, f"the value of '{key.strip()}' is not JSON") from None
        if statement == EMPTY_SCRIPT:
            continue  # the placeholder of an empty blackboard
        out[keys.get(key.strip(), key.strip())] = parsed
    return out


def _data(element: _Element, error, domain: Domain) -> dict:
    if element.tag == "Sequence":
        return {"type": "sequence", "name": element.attrs.get("name", "sequence"),
                "children": [_data(c, error, domain) for c in element.children]}
    if element.tag == "RetryUntilSuccessful":
        attempts = element.attrs.get("num_attempts")
        if attempts is None or not attempts.isdigit() or int(attempts) < 1:
            raise error(element, f"<RetryUntilSuccessful> needs port num_attempts, a whole number >= 1 "
                                 f"(got {attempts!r})")
        if len(element.children) != 1:
            raise error(element, "<RetryUntilSuccessful> holds exactly one child")
        return {"type": "retry", "attempts": int(attempts), "child": _data(element.children[0], error, domain)}
    if element.tag in LEAVES:
        for port in ("action", "args"):
            if port not in element.attrs:
                raise error(element, f"<{element.tag}> needs port '{port}' (the PDDL action and its arguments, "
                                     "e.g. action=\"pick\" args=\"cola;shelf\")")
        name, args = element.attrs["action"], [a for a in element.attrs["args"].split(";") if a]
        schema = domain.actions.get(name)
        if schema is None:
            raise error(element, f"unknown action '{name}'; the domain's actions: {', '.join(sorted(domain.actions))}")
        if len(args) != len(schema.parameters):
            raise error(element, f"'{name}' takes {len(schema.parameters)} arguments, got {len(args)}")
        return {"type": LEAVES[element.tag][0], "action": [name, *args]}
    raise error(element, f"unknown node type <{element.tag}>; a delta-bt tree holds {', '.join(VALID_NODES)}")


def import_tree(xml_path: str | Path, out_path: str | Path, domain: Domain) -> Path:
    """Read BT.CPP XML and write the YAML tree file ``out_path`` (checked by loading it back)."""
    import tempfile

    import yaml

    from delta_bt.bt.behaviours import Skill
    from delta_bt.files import write_text_atomic

    try:
        text = Path(xml_path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise XMLTreeError(f"cannot read the file: {getattr(exc, 'strerror', None) or exc}", source=str(xml_path)) \
            from None
    data = from_xml(text, str(xml_path), domain)
    written = yaml.safe_dump(data, sort_keys=False, width=120, default_flow_style=None)
    with tempfile.TemporaryDirectory() as tmp:  # checked as a tree file before anything is written
        probe = Path(tmp) / "tree.yaml"
        probe.write_text(written)
        yaml_io.load(probe, domain, lambda a: Skill(f"skill {a}", lambda c, n: (False, "not bound")))
    return write_text_atomic(out_path, written)
