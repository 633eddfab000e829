"""The snapshot messages (delta_bt.bt.snapshot) follow the schema the README documents."""

import itertools
import json

from conftest import scripted_executive, tick_until_done
from py_trees.common import Status

from delta_bt.bt.snapshot import SNAPSHOT_SCHEMA, STATUSES, VERSION, Snapshotter
from delta_bt.planning.domain import load_domain

TOP_KEYS = {"schema", "version", "tick", "t", "timestamp", "changed", "root", "status", "feedback", "replans",
            "failures", "behaviours", "visited_path", "running_path", "action", "blackboard"}
NODE_KEYS = {"id", "name", "status", "kind", "colour", "children", "parent", "data"}


def test_every_snapshot_of_a_scripted_run_follows_the_schema():
    snapshots = tick_until_done(scripted_executive(), Snapshotter())
    for snap in snapshots:
        assert json.loads(json.dumps(snap)) == snap  # plain JSON
        assert set(snap) == TOP_KEYS and snap["schema"] == SNAPSHOT_SCHEMA and snap["version"] == VERSION
        nodes = snap["behaviours"]
        assert snap["root"] in nodes and nodes[snap["root"]]["parent"] is None
        for nid, node in nodes.items():
            assert set(node) >= NODE_KEYS and node["id"] == nid and node["status"] in STATUSES
            assert {"Type", "Feedback"} <= set(node["data"])
            for child in node["children"]:
                assert nodes[child]["parent"] == nid
        path = snap["running_path"]
        assert all(nodes[i]["status"] == "RUNNING" for i in path)
        assert all(b in nodes[a]["children"] for a, b in itertools.pairwise(path))
        assert set(path) <= set(snap["visited_path"])
        assert isinstance(snap["blackboard"]["data"]["/plan/state"], list)
    assert snapshots[-1]["status"] == "SUCCESS" and snapshots[0]["status"] == "RUNNING"


def test_the_current_action_gives_its_parameters_phase_and_attempt():
    snapshots = tick_until_done(scripted_executive(fail_first="lookfor"), Snapshotter())
    looking = [s["action"] for s in snapshots if s["action"] and s["action"]["name"] == "lookfor"]
    first = looking[0]
    names = [p for p, _ in load_domain().actions["lookfor"].parameters]
    assert first["parameters"] == dict(zip(names, first["args"]))
    assert first["attempts"] == 3
    # The scripted failure of the first attempt shows as attempt 1 of the same action (since its start).
    retried = [a for a in looking if a["attempt"] == 1 and a["node"] == first["node"]]
    assert retried and retried[0]["since_tick"] == first["since_tick"]
    assert any(a["phase"] == "skill" for a in looking)


def test_unchanged_nodes_keep_their_entry_and_the_snapshot_says_nothing_changed():
    executive = scripted_executive()
    snapshots = Snapshotter()
    executive.tick_once()
    first = snapshots.take(executive, 1, 0.0)
    again = snapshots.take(executive, 1, 0.0)  # no tick in between
    assert first["changed"] and not again["changed"]
    assert all(again["behaviours"][i] is first["behaviours"][i] for i in first["behaviours"])
    assert again["visited_path"] == again["running_path"]  # only the running nodes count as visited
    executive.stop(Status.INVALID)
