"""Live monitoring in Groot2: the running tree served with BehaviorTree.CPP's Groot2 protocol
(``delta-bt run TREE --groot2 [--groot2-port 1667]``).

The protocol (BehaviorTree.CPP 4.x, ``loggers/groot2_protocol.h`` and ``groot2_publisher.cpp``):
a ZeroMQ REP socket on the port, a PUB socket on the port + 1. Every request is a multipart
message whose first part is a 6-byte header: protocol (``uint8`` 2), request type (``uint8``, a
character) and a request id (``uint32``, little-endian). The reply's first part repeats the
request's header and adds the tree's 16-byte id (Groot2 fetches the tree again when the id
changes: here after every replanning). The second part, by request type:

* ``T`` (full tree): the tree as BT.CPP XML, every node with its ``_uid`` (and ``name``),
  ``_fullpath`` on the ``BehaviorTree`` (:mod:`delta_bt.bt.btcpp`'s node names);
* ``S`` (status): 3 bytes per node, its uid (``uint16``) and status (0 idle, 1 running, 2 success,
  3 failure; 10 + the previous status for a node reset to idle);
* ``B`` (blackboard; second request part: tree names joined by ``;``): a MessagePack map of tree
  name to its blackboard's keys and values (``/plan/state`` as a list of atoms);
* ``r`` / ``t`` (recording, transitions): start or stop recording; the recorded transitions,
  9 bytes each (timestamp in µs as 6 bytes, uid, status);
* ``D`` (hooks dump): ``[]``; ``A``, ``X`` (remove or disable every hook): nothing; breakpoints
  (``I``, ``R``, ``U``) are not supported and answer ``["error", reason]``, as BT.CPP answers a
  request it cannot serve.

Nothing is published on the PUB socket (BT.CPP uses it only to announce breakpoints), but it is
bound as BT.CPP binds it. The server reads the tree from the run's snapshots
(:mod:`delta_bt.bt.snapshot`), so it works from the viewer's observer and never touches the
executive's tick.
"""

from __future__ import annotations

import struct
import threading
import time
import uuid
import xml.etree.ElementTree as ET

from delta_bt.errors import ConfigError

PROTOCOL = 2
DEFAULT_PORT = 1667
#: snapshot node kind -> BT.CPP element (the custom ones as :mod:`delta_bt.bt.btcpp` exports them).
ELEMENTS = {"sequence": "Sequence", "selector": "Fallback", "parallel": "Parallel", "retry": "RetryUntilSuccessful",
            "guard": "CheckPreconditions", "skill": "RunSkill", "effects": "ApplyEffects", "executive": "Replan"}
STATUS_CODES = {"INVALID": 0, "RUNNING": 1, "SUCCESS": 2, "FAILURE": 3}
#: Most transitions kept while recording (BT.CPP keeps 1000).
TRANSITIONS_KEPT = 1000


def header(kind: str, request_id: int) -> bytes:
    """A 6-byte request header (protocol, type, id)."""
    return struct.pack("<BBI", PROTOCOL, ord(kind), request_id)


def msgpack(value) -> bytes:
    """MessagePack of a JSON-like value (the subset the blackboard reply needs)."""
    if value is None:
        return b"\xc0"
    if isinstance(value, bool):
        return b"\xc3" if value else b"\xc2"
    if isinstance(value, int):
        return struct.pack(">Bq", 0xD3, value)
    if isinstance(value, float):
        return struct.pack(">Bd", 0xCB, value)
    if isinstance(value, str):
        data = value.encode("utf-8")
        return struct.pack(">BI", 0xDB, len(data)) + data
    if isinstance(value, (list, tuple)):
        return struct.pack(">BI", 0xDD, len(value)) + b"".join(msgpack(v) for v in value)
    if isinstance(value, dict):
        return struct.pack(">BI", 0xDF, len(value)) + b"".join(msgpack(str(k)) + msgpack(v) for k, v in value.items())
    return msgpack(str(value))


class Groot2Server:
    """Serves the Groot2 protocol for the tree of the snapshots :meth:`show` is given.

    Args:
        port: the REP port (the PUB port is ``port + 1``).
        allow_remote: bind every interface instead of 127.0.0.1 only.
    """

    def __init__(self, port: int = DEFAULT_PORT, allow_remote: bool = False) -> None:
        import zmq

        self.port = port
        host = "*" if allow_remote else "127.0.0.1"
        self._context = zmq.Context()
        self._server = self._context.socket(zmq.REP)
        self._publisher = self._context.socket(zmq.PUB)
        for socket in (self._server, self._publisher):
            socket.setsockopt(zmq.LINGER, 0)
        try:
            self._server.bind(f"tcp://{host}:{port}")
            self._publisher.bind(f"tcp://{host}:{port + 1}")
        except zmq.ZMQError as exc:
            self._context.destroy(linger=0)
            raise ConfigError(f"cannot serve Groot2 on ports {port} and {port + 1}: {exc.strerror}; pick another "
                              "with --groot2-port", key="--groot2-port") from None
        self._server.setsockopt(zmq.RCVTIMEO, 100)
        self._lock = threading.Lock()
        self._tree_id = uuid.uuid4().bytes
        self._xml = ET.tostring(ET.Element("root", {"BTCPP_format": "4"}), encoding="unicode")
        self._uids: dict[str, int] = {}  # snapshot node id -> uid
        self._status: dict[int, int] = {}
        self._blackboard: dict = {}
        self._recording_since: float | None = None
        self._transitions: list[tuple[int, int, int]] = []
        self.requests = 0
        self._running = True
        self._thread = threading.Thread(target=self._serve, name="groot2", daemon=True)
        self._thread.start()

    #: Groot2 shows the tree, not the scene: snapshots for it leave the scene section out.
    needs_scene = False

    # -- the run's side ----------------------------------------------------------------------
    def attach(self, skills) -> None:
        """Nothing to prepare: the tree comes with the first snapshot."""

    def show(self, snapshot: dict) -> None:
        """Take one tick's snapshot: the tree (again when its nodes changed) and every status."""
        behaviours = snapshot["behaviours"]
        with self._lock:
            self._blackboard = {"delta_bt": dict(snapshot.get("blackboard", {}).get("data", {}))}
            if not snapshot.get("changed", True) and len(behaviours) == len(self._uids):
                return  # no node's status changed since the last tick
            if set(behaviours) != set(self._uids):
                self._uids = {nid: uid for uid, nid in enumerate(_preorder(behaviours, snapshot["root"]), start=1)}
                self._xml = tree_xml(behaviours, snapshot["root"], self._uids)
                self._tree_id = uuid.uuid4().bytes  # Groot2 fetches the new tree
                self._status = {}
            now = time.perf_counter()
            for nid, node in behaviours.items():
                uid, code = self._uids[nid], STATUS_CODES.get(node["status"], 0)
                previous = self._status.get(uid, 0)
                if code == 0 and previous in (1, 2, 3):
                    code = 10 + previous  # reset to idle after that status, as BT.CPP sends it
                elif code == 0:
                    code = previous
                if code != previous:
                    self._status[uid] = code
                    if self._recording_since is not None:
                        self._transitions.append((int((now - self._recording_since) * 1e6), uid, code % 10))
                        del self._transitions[:-TRANSITIONS_KEPT]

    def close(self) -> None:
        """Stop serving."""
        self._running = False
        self._thread.join(2.0)
        self._context.destroy(linger=0)

    # -- Groot2's side -----------------------------------------------------------------------
    def _serve(self) -> None:
        import zmq

        while self._running:
            try:
                parts = self._server.recv_multipart()
            except zmq.Again:
                continue
            except zmq.ZMQError:
                return
            self.requests += 1
            try:
                reply = self._reply(parts)
            except (ValueError, KeyError) as exc:
                reply = [b"error", str(exc).encode()]
            try:
                self._server.send_multipart(reply)
            except zmq.ZMQError:
                return

    def _reply(self, parts: list[bytes]) -> list[bytes]:
        if len(parts[0]) != 6:
            return [b"error", b"wrong request header"]
        _, kind, request_id = struct.unpack("<BBI", parts[0])
        kind = chr(kind)
        with self._lock:
            head = struct.pack("<BBI", PROTOCOL, ord(kind), request_id) + self._tree_id
            if kind == "T":
                return [head, self._xml.encode()]
            if kind == "S":
                return [head, b"".join(struct.pack("<HB", uid, self._status.get(uid, 0))
                                       for uid in sorted(self._uids.values()))]
            if kind == "B":
                if len(parts) != 2:
                    return [b"error", b"must be 2 parts message"]
                names = [n for n in parts[1].decode().split(";") if n]
                return [head, msgpack({n: self._blackboard.get(n, {}) for n in names})]
            if kind == "r":
                if len(parts) != 2:
                    return [b"error", b"must be 2 parts message"]
                if parts[1] == b"start":
                    self._recording_since, self._transitions = time.perf_counter(), []
                    return [head, str(int(time.time() * 1e6)).encode()]
                self._recording_since = None
                return [head]
            if kind == "t":
                out = b"".join(struct.pack("<Q", t)[:6] + struct.pack("<HB", uid, s) for t, uid, s in self._transitions)
                self._transitions = []
                return [head, out]
            if kind == "D":
                return [head, b"[]"]
            if kind in "AX":
                return [head]
        if kind in "IRU":
            return [b"error", b"breakpoints are not supported by delta-bt"]
        return [b"error", b"Request not recognized"]


def _preorder(behaviours: dict, root: str) -> list[str]:
    out, stack = [], [root]
    while stack:
        nid = stack.pop()
        out.append(nid)
        stack.extend(reversed(behaviours[nid].get("children", [])))
    return out


def tree_xml(behaviours: dict, root: str, uids: dict[str, int]) -> str:
    """BT.CPP XML of a snapshot's tree, each node with its ``_uid``, as Groot2 reads it."""
    document = ET.Element("root", {"BTCPP_format": "4"})
    tree = ET.SubElement(document, "BehaviorTree", {"ID": "delta_bt", "_fullpath": ""})

    def add(nid: str, parent: ET.Element) -> None:
        node = behaviours[nid]
        attrs = {"name": node["name"], "_uid": str(uids[nid])}
        action = node.get("action")
        if action is not None and node["kind"] in ("guard", "skill", "effects"):
            attrs |= {"action": action[0], "args": ";".join(action[1:])}
        if node["kind"] == "retry":
            attrs["num_attempts"] = str(node.get("attempts", 1))
        element = ET.SubElement(parent, ELEMENTS.get(node["kind"], "Action"), attrs)
        for child in node.get("children", []):
            add(child, element)

    add(root, tree)
    models = ET.SubElement(document, "TreeNodesModel")
    for node_id, kind in (("CheckPreconditions", "Condition"), ("RunSkill", "Action"), ("ApplyEffects", "Action")):
        model = ET.SubElement(models, kind, {"ID": node_id})
        for port in ("action", "args"):
            ET.SubElement(model, "input_port", {"name": port, "type": "std::string"})
    ET.SubElement(models, "Decorator", {"ID": "Replan"}).text = "replans when the plan below it fails"
    return ET.tostring(document, encoding="unicode")


def free_port_pair(host: str = "127.0.0.1") -> int:
    """A free port on ``host`` whose next one is free too (a server and its publisher)."""
    import socket

    for _ in range(50):
        with socket.socket() as probe:
            probe.bind((host, 0))
            port = probe.getsockname()[1]
        with socket.socket() as other:
            try:
                other.bind((host, port + 1))
            except OSError:
                continue
        return port
    raise RuntimeError("no free pair of ports")


def decode_status(payload: bytes) -> dict[int, int]:
    """uid -> status code of a status reply (for clients and tests)."""
    return {uid: code for uid, code in struct.iter_unpack("<HB", payload)}

