"""meshcat's server (its ZMQ-to-WebSocket bridge) bound to one host, run as a child process.

meshcat 0.3.2's own ``meshcat-server`` binds its web server to every interface; this entry point
binds both the web server and the ZMQ socket to ``--host`` (127.0.0.1 unless the user opted in to
another), on free ports, and prints ``{"zmq_url": ..., "web_url": ..., "web_port": ...}`` as one
JSON line once it listens. It exits when its standard input closes, so that it never outlives the
process that started it (even one that was killed). Run:
``python -m delta_bt.viz.meshcat_bridge --host 127.0.0.1``.
"""

from __future__ import annotations

import argparse
import json
import sys
import threading

import tornado.httpserver
import tornado.netutil
import zmq
from meshcat.servers.zmqserver import ZMQWebSocketBridge


class BoundBridge(ZMQWebSocketBridge):
    """meshcat's bridge whose web server listens on ``web_host`` only (on a free port with 0)."""

    def __init__(self, zmq_host: str, web_host: str, web_port: int = 0) -> None:
        self.web_host = web_host
        self.web_port = web_port
        super().__init__(zmq_url=f"tcp://{zmq_host}:*", host=web_host, port=web_port)
        self.web_url = f"http://{web_host}:{self.web_port}/static/"

    def make_app(self):
        app = super().make_app()

        def listen(port: int, **kwargs):  # the bridge calls app.listen(port): bind our host instead
            sockets = tornado.netutil.bind_sockets(port, address=self.web_host)
            server = tornado.httpserver.HTTPServer(app, **kwargs)
            server.add_sockets(sockets)
            self.web_port = sockets[0].getsockname()[1]
            return server

        app.listen = listen
        return app

    def setup_zmq(self, url: str):
        socket, stream, _ = super().setup_zmq(url)
        return socket, stream, socket.getsockopt(zmq.LAST_ENDPOINT).decode("utf-8")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--host", default="127.0.0.1", help="web server host (default 127.0.0.1)")
    parser.add_argument("--port", type=int, default=0, help="web server port (default: a free one)")
    args = parser.parse_args(argv)
    bridge = BoundBridge("127.0.0.1", args.host, args.port)
    print(json.dumps({"zmq_url": bridge.zmq_url, "web_url": bridge.web_url, "web_port": bridge.web_port}),
          flush=True)

    def exit_with_parent() -> None:
        sys.stdin.buffer.read()  # returns at end of file: the parent closed the pipe, or is gone
        bridge.ioloop.add_callback(bridge.ioloop.stop)

    threading.Thread(target=exit_with_parent, daemon=True).start()
    try:
        bridge.run()
    except KeyboardInterrupt:
        sys.exit(0)


if __name__ == "__main__":
    main()
