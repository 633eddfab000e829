"""Groot2's side of BehaviorTree.CPP's Groot2 protocol, played against our server: the full tree,
statuses, recorded transitions, the blackboard, and a real run served with ``--groot2``."""

import contextlib
import io
import struct
import threading
import time
import xml.etree.ElementTree as ET

import pytest
import zmq
from conftest import scripted_executive, tick_until_done

from delta_bt.bt.snapshot import Snapshotter
from delta_bt.cli import main
from delta_bt.viz.groot2 import Groot2Server, decode_status, free_port_pair, header


class Client:
    """Groot2's requests, written from the protocol's description."""

    def __init__(self, port: int) -> None:
        self.context = zmq.Context()
        self.socket = self.context.socket(zmq.REQ)
        self.socket.setsockopt(zmq.RCVTIMEO, 2000)
        self.socket.setsockopt(zmq.LINGER, 0)
        self.socket.connect(f"tcp://127.0.0.1:{port}")
        self.next_id = 7

    def ask(self, kind: str, *more: bytes) -> list[bytes]:
        self.next_id += 1
        self.socket.send_multipart([header(kind, self.next_id), *more])
        reply = self.socket.recv_multipart()
        if reply[0] != b"error":
            protocol, echoed, request_id = struct.unpack("<BBI", reply[0][:6])
            assert (protocol, chr(echoed), request_id) == (2, kind, self.next_id) and len(reply[0]) == 22
        return reply

    def close(self) -> None:
        self.context.destroy(linger=0)


def test_the_protocol_serves_the_tree_statuses_transitions_and_blackboard():
    executive = scripted_executive(fail_first="lookfor")
    snapshots = tick_until_done(executive, Snapshotter())
    server = Groot2Server(free_port_pair())
    client = Client(server.port)
    try:
        assert client.ask("r", b"start")[1].isdigit()  # recording from the first tick
        server.show(snapshots[0])
        head, xml = client.ask("T")
        root = ET.fromstring(xml)
        nodes = [e for e in root.find("BehaviorTree").iter() if e.get("_uid")]
        assert len(nodes) == len(snapshots[0]["behaviours"]) and root.get("BTCPP_format") == "4"
        assert sorted(int(e.get("_uid")) for e in nodes) == list(range(1, len(nodes) + 1))
        skills = {int(e.get("_uid")): e.get("name") for e in nodes if e.tag == "RunSkill"}
        assert skills and all(e.get("action") for e in nodes if e.tag in ("RunSkill", "CheckPreconditions"))
        for snapshot in snapshots[1:]:
            server.show(snapshot)
        _, status = client.ask("S")
        assert set(decode_status(status)) == {int(e.get("_uid")) for e in nodes}
        assert decode_status(status)[1] == 2  # the root (the executive) succeeded
        _, transitions = client.ask("t")
        seen = {}
        for k in range(0, len(transitions), 9):
            uid, code = struct.unpack("<HB", transitions[k + 6:k + 9])
            seen.setdefault(uid, []).append(code)
        for uid, name in skills.items():  # every action's skill ran and succeeded, a failed lookfor first failed
            assert 1 in seen[uid] and seen[uid][-1] == 2, name
            assert (3 in seen[uid]) == name.startswith("skill (lookfor"), name
        _, board = client.ask("B", b"delta_bt")
        assert board[:1] == b"\xdf" and b"/plan/state" in board  # a MessagePack map of the blackboard
        assert client.ask("D")[1] == b"[]" and client.ask("I", b"{}")[0] == b"error"
        assert head[6:22] == client.ask("S")[0][6:22]  # the same tree, the same id
    finally:
        client.close()
        server.close()


def test_a_run_with_groot2_serves_its_tree_and_every_actions_status(short_tree):
    port = free_port_pair()
    result = {}

    def run() -> None:
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            result["code"] = main(["run", str(short_tree), "--groot2", "--groot2-port", str(port)])

    worker = threading.Thread(target=run)
    worker.start()
    client = Client(port)
    tree, tree_id, seen = None, None, {}
    try:
        while worker.is_alive():
            try:
                head, status = client.ask("S")
                if head[6:22] != tree_id:  # a new tree (the first snapshot, a replanning): fetch it, as Groot2 does
                    head, xml = client.ask("T")
                    tree, tree_id, seen = ET.fromstring(xml), head[6:22], {}
                    continue
                for uid, code in decode_status(status).items():
                    seen.setdefault(uid, set()).add(code)
            except zmq.Again:  # not serving yet, or any more
                client.close()
                client = Client(port)
            time.sleep(0.02)
    finally:
        worker.join(120)
        client.close()
    assert result["code"] == 1  # it ran (looking is not the task)
    assert tree is not None
    skills = [e for e in tree.iter("RunSkill")]
    assert [e.get("action") for e in skills] == ["face", "lookfor"]
    for element in skills:  # each executed action was seen running, then succeeded
        assert {1, 2} <= seen[int(element.get("_uid"))], element.get("name")


def test_a_groot2_port_in_use_is_one_line_and_exit_2(short_tree):
    server = Groot2Server(free_port_pair())
    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err):
            code = main(["run", str(short_tree), "--groot2", "--groot2-port", str(server.port)])
    finally:
        server.close()
    assert code == 2 and len(err.getvalue().strip().splitlines()) == 1
    assert f"cannot serve Groot2 on ports {server.port} and {server.port + 1}" in err.getvalue()


@pytest.mark.parametrize("argv, message", [
    (["--groot2-port", "1700"], "--groot2-port belongs to --groot2"),
])
def test_groot2_options_need_groot2(short_tree, argv, message, capsys):
    assert main(["run", str(short_tree), *argv]) == 2
    assert message in capsys.readouterr().err


def _uid_nodes(xml: bytes) -> list:
    return [e for e in ET.fromstring(xml).find("BehaviorTree").iter() if e.get("_uid")]


def _plan_shape(xml: bytes) -> list[tuple[str, str]]:
    """(tag, name) of every node under the plan's sequence, in order: what both servers share."""
    plan = next(e for e in ET.fromstring(xml).iter("Sequence") if e.get("name") == "plan")
    return [(e.tag, e.get("name", "")) for e in plan.iter()]


def test_our_replies_have_the_form_of_behaviortree_cpps_own_publisher():
    """BehaviorTree.CPP's Groot2Publisher (through behaviortreepy) and ours, for the same plan: the
    same reply headers, tree XML (every node with a _uid; the plan's nodes alike) and status
    records (one uid and status per node of the tree sent)."""
    import behaviortreepy as bt

    from delta_bt.bt.btcpp import LEAVES, to_xml
    from delta_bt.bt.yaml_io import to_data

    executive = scripted_executive(fail_first="no action")  # every skill succeeds
    snapshots = tick_until_done(executive, Snapshotter())
    xml = ET.fromstring(to_xml({"tree": to_data(executive.children[0]), "blackboard": {}}))
    for element in xml.iter():  # behaviortreepy declares no ports: they go into the names (see test_btcpp)
        if element.tag in LEAVES:
            element.set("name", f"{element.attrib.pop('action')} {element.attrib.pop('args')}")
    factory = bt.BehaviorTreeFactory()
    for node_id, (_, kind, _) in LEAVES.items():
        register = factory.register_simple_condition if kind == "Condition" else factory.register_simple_action
        register(node_id, lambda node: bt.NodeStatus.SUCCESS)
    tree = factory.create_tree_from_text(ET.tostring(xml, encoding="unicode"))
    theirs_port, ours = free_port_pair(), Groot2Server(free_port_pair())
    publisher = bt.Groot2Publisher(tree, theirs_port)
    tree.tick_while_running()
    for snapshot in snapshots:
        ours.show(snapshot)
    replies = {}
    try:
        for name, port in (("theirs", theirs_port), ("ours", ours.port)):
            client = Client(port)  # asserts the 22-byte reply header echoing the request
            try:
                replies[name] = {kind: client.ask(kind)[1] for kind in "TS"}
            finally:
                client.close()
    finally:
        ours.close()
        del publisher
    for name, reply in replies.items():
        uids = {int(e.get("_uid")) for e in _uid_nodes(reply["T"])}
        status = decode_status(reply["S"])
        assert len(reply["S"]) == 3 * len(uids) and set(status) == uids, name
        assert all(code % 10 == 2 for code in status.values()), name  # all succeeded (BT.CPP: idle after success)
    theirs, mine = (_plan_shape(replies[name]["T"]) for name in ("theirs", "ours"))
    assert [tag for tag, _ in theirs] == [tag for tag, _ in mine] and len(theirs) > 20
