"""meshcat's server as a child process we start and stop by its PID, and a ZMQ client for it.

The server is :mod:`delta_bt.viz.meshcat_bridge` (meshcat's bridge, bound to one host). The
client sends meshcat commands as meshcat's own ``Visualizer`` does, with timeouts, so that a dead
server is an error rather than a hang.
"""

from __future__ import annotations

import json
import selectors
import subprocess
import sys
import tempfile

import umsgpack
import zmq

from delta_bt.viz.meshcat_import import meshcat
from delta_bt.viz.server import ViewerError, check_host

#: Seconds to wait for the server to listen, and for each command's reply.
START_TIMEOUT, REPLY_TIMEOUT = 30.0, 5.0


class MeshcatProcess:
    """meshcat's server on ``host`` (127.0.0.1 unless ``allow_remote``), free ports.

    After :meth:`start`: ``zmq_url``, ``web_url`` and ``web_port``.
    """

    def __init__(self, host: str = "127.0.0.1", allow_remote: bool = False) -> None:
        check_host(host, allow_remote)
        self.host = host
        self.proc: subprocess.Popen | None = None
        self.zmq_url = self.web_url = ""
        self.web_port = 0

    def start(self) -> None:
        """Start the server and wait until it listens."""
        self._errors = errors = tempfile.TemporaryFile()  # noqa: SIM115 (closed in stop)
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "delta_bt.viz.meshcat_bridge", "--host", self.host],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=errors, start_new_session=True)
        line = b""
        with selectors.DefaultSelector() as selector:
            selector.register(self.proc.stdout, selectors.EVENT_READ)
            if selector.select(START_TIMEOUT):
                line = self.proc.stdout.readline()
        try:
            info = json.loads(line)
        except ValueError:
            self.stop()
            errors.seek(0)
            detail = errors.read().decode("utf-8", "replace").strip().splitlines()
            raise ViewerError("meshcat's server did not start: " + (detail[-1] if detail else
                              f"no answer within {START_TIMEOUT:.0f} s")) from None
        self.zmq_url, self.web_url, self.web_port = info["zmq_url"], info["web_url"], info["web_port"]

    def stop(self) -> None:
        """Stop the server (the process we started, by its PID)."""
        if self.proc is None:
            return
        self.proc.stdin.close()  # the server exits when its input closes (also if we die)
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(5.0)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.proc.stdout.close()
        self._errors.close()
        self.proc = None


class MeshcatClient:
    """Sends meshcat commands to a server's ZMQ socket; usable as a ``meshcat.Visualizer`` window.

    Create and use it on one thread (ZMQ sockets are not thread-safe).
    """

    def __init__(self, zmq_url: str) -> None:
        self.context = zmq.Context.instance()
        self.socket = self.context.socket(zmq.REQ)
        self.socket.setsockopt(zmq.RCVTIMEO, int(REPLY_TIMEOUT * 1000))
        self.socket.setsockopt(zmq.SNDTIMEO, int(REPLY_TIMEOUT * 1000))
        self.socket.setsockopt(zmq.LINGER, 0)
        self.socket.connect(zmq_url)

    def send(self, command) -> None:
        """Send one meshcat command (``meshcat.commands.*``) and wait for its reply."""
        data = command.lower()
        try:
            self.socket.send_multipart([data["type"].encode("utf-8"), data["path"].encode("utf-8"),
                                        umsgpack.packb(data)])
            self.socket.recv()
        except zmq.Again:
            raise ViewerError(f"meshcat's server did not answer within {REPLY_TIMEOUT:.0f} s") from None

    def visualizer(self) -> meshcat.Visualizer:
        """A meshcat ``Visualizer`` that sends through this client."""
        return meshcat.Visualizer(window=self)

    def close(self) -> None:
        self.socket.close()
