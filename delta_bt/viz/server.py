"""The viewer's web server: the page and its assets, the snapshot stream and the replay API.

Routes: ``/`` the page; ``/static/NAME`` its assets (shipped in the package, nothing fetched from
the web); ``/events`` the snapshot stream as server-sent events (one ``data:`` line of JSON per
message, an ``end`` event when the run is over); ``/api/info`` what is shown (mode, title,
meshcat's port); for a replay ``/api/timeline`` and ``/api/snapshot?index=N``.

The server binds 127.0.0.1 unless a non-loopback host is asked for with ``allow_remote``.
"""

from __future__ import annotations

import contextlib
import errno
import ipaddress
import json
import socket
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from urllib.parse import parse_qs, urlparse

from delta_bt.errors import DeltaBTError
from delta_bt.viz.stream import LatestMessage

#: A page's connection that cannot take a write for this long (s) is dropped.
WRITE_TIMEOUT = 10.0
#: Seconds between keep-alive comments on an idle stream.
KEEPALIVE = 5.0
#: Most snapshots a second sent to one page (the executive ticks at about 100 Hz; faster is not seen).
PAGE_RATE = 100.0
ASSETS = {"index.html": "text/html", "viewer.js": "text/javascript", "viewer.css": "text/css"}


class ViewerError(DeltaBTError):
    """The viewer cannot serve: a host that is not loopback without opt-in, a port in use."""


def is_loopback(host: str) -> bool:
    """Whether ``host`` names this machine only (127.0.0.0/8, ::1 or localhost)."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def check_host(host: str, allow_remote: bool) -> None:
    """Refuse a non-loopback ``host`` unless ``allow_remote``: the page shows the whole run."""
    if not is_loopback(host) and not allow_remote:
        raise ViewerError(f"refusing to serve the viewer on '{host}': it is not a loopback address, so other "
                          "machines could connect; use 127.0.0.1 (the default), or pass --allow-remote to "
                          f"serve on '{host}' on purpose")


def asset(name: str) -> bytes:
    """A shipped page asset (``index.html``, ``viewer.js``, ``viewer.css``)."""
    return resources.files("delta_bt.viz").joinpath("static", name).read_bytes()


class _Server(ThreadingHTTPServer):
    daemon_threads = True
    allow_reuse_address = True  # a port left in TIME_WAIT by a previous viewer is free; a listening one is not

    def __init__(self, address, viewer: ViewerServer) -> None:
        self.viewer = viewer
        if ":" in address[0]:
            self.address_family = socket.AF_INET6
        super().__init__(address, _Handler)


class _Handler(BaseHTTPRequestHandler):
    server: _Server

    def log_message(self, format: str, *args) -> None:
        pass  # requests are not news

    def do_GET(self) -> None:
        viewer = self.server.viewer
        url = urlparse(self.path)
        try:
            if url.path in ("/", "/index.html"):
                self._send(200, ASSETS["index.html"], asset("index.html"))
            elif url.path.startswith("/static/") and url.path[len("/static/"):] in ASSETS:
                name = url.path[len("/static/"):]
                self._send(200, ASSETS[name], asset(name))
            elif url.path == "/favicon.ico":
                self._send(204, "image/x-icon", b"")
            elif url.path == "/events":
                self._events(viewer)
            elif url.path == "/api/info":
                self._json(viewer.info)
            elif url.path == "/api/timeline" and viewer.replay is not None:
                self._json(viewer.replay.timeline())
            elif url.path == "/api/snapshot" and viewer.replay is not None:
                self._snapshot(viewer, parse_qs(url.query))
            else:
                self._send(404, "text/plain", b"not found")
        except OSError:
            pass  # the page went away mid-answer

    def _send(self, code: int, kind: str, body: bytes) -> None:
        self.send_response(code)
        self.send_header("Content-Type", f"{kind}; charset=utf-8")
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)

    def _json(self, data: object) -> None:
        self._send(200, "application/json", json.dumps(data, separators=(",", ":")).encode("utf-8"))

    def _snapshot(self, viewer: ViewerServer, query: dict) -> None:
        count = viewer.replay.count
        try:
            index = int(query.get("index", [""])[0])
        except ValueError:
            index = -1
        if not 0 <= index < count:
            self._send(400, "text/plain", f"index must be an integer in [0, {count})".encode())
            return
        self._json(viewer.replay.seek(index))

    def _events(self, viewer: ViewerServer) -> None:
        stream = viewer.stream
        self.send_response(200)
        self.send_header("Content-Type", "text/event-stream")
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.connection.settimeout(WRITE_TIMEOUT)
        seen = 0
        viewer.connected(self, 0)
        try:
            while True:
                got = stream.wait_newer(seen, KEEPALIVE)
                if got is None:
                    if stream.closed:
                        self.wfile.write(b"event: end\ndata: {}\n\n")
                        break
                    self.wfile.write(b": keep-alive\n\n")
                    continue
                seen, data = got
                sent = time.monotonic()
                self.wfile.write(b"data: " + data + b"\n\n")
                viewer.connected(self, seen)
                time.sleep(max(0.0, 1.0 / PAGE_RATE - (time.monotonic() - sent)))
        except OSError:
            pass  # disconnected, or stalled past WRITE_TIMEOUT: that page is dropped
        finally:
            viewer.disconnected(self)


class ViewerServer:
    """Serves the viewer page for ``stream`` (live) or ``replay`` on ``host:port``.

    Args:
        stream: the live snapshot messages (a replay's stays empty).
        info: what ``/api/info`` answers (mode, title, meshcat port, ...).
        host: address to bind; a non-loopback one needs ``allow_remote``.
        port: TCP port; 0 picks a free one.
        replay: a :class:`delta_bt.viz.replay.Replay` for ``delta-bt view``.
    """

    def __init__(self, stream: LatestMessage, info: dict, host: str = "127.0.0.1", port: int = 0,
                 allow_remote: bool = False, replay=None) -> None:
        check_host(host, allow_remote)
        self.stream, self.info, self.host, self.port, self.replay = stream, info, host, port, replay
        self._pages: dict[_Handler, int] = {}  # open stream connections -> version sent
        self._lock = threading.Lock()
        self._page_seen = threading.Event()
        self._httpd: _Server | None = None
        self._thread: threading.Thread | None = None

    def start(self) -> None:
        """Bind and serve in a background thread; a port in use is a :class:`ViewerError`."""
        try:
            self._httpd = _Server((self.host, self.port), self)
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise ViewerError(f"port {self.port} on {self.host} is in use (another viewer?); choose another "
                                  "with --port, or --port 0 for a free one") from None
            raise ViewerError(f"cannot serve the viewer on {self.host}:{self.port}: {exc.strerror}") from None
        self.port = self._httpd.server_address[1]
        self._thread = threading.Thread(target=self._httpd.serve_forever, kwargs={"poll_interval": 0.2},
                                        name="viewer-http", daemon=True)
        self._thread.start()

    @property
    def url(self) -> str:
        """The page's address."""
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}/"

    @property
    def pages(self) -> int:
        """How many pages are connected to the stream now."""
        with self._lock:
            return len(self._pages)

    def connected(self, page: _Handler, version: int) -> None:
        with self._lock:
            self._pages[page] = version
        self._page_seen.set()

    def disconnected(self, page: _Handler) -> None:
        with self._lock:
            self._pages.pop(page, None)

    def wait_for_page(self, timeout: float | None = None) -> bool:
        """Block until a page has connected to the stream (or ``timeout`` s passed)."""
        return self._page_seen.wait(timeout)

    def _wait_pages(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while self.pages and time.monotonic() < deadline:
            time.sleep(0.02)

    def close(self, drain: float = 2.0) -> None:
        """End the stream, give connected pages up to ``drain`` s to receive the last message,
        then drop them and stop serving."""
        self.stream.close()
        self._wait_pages(drain)
        with self._lock:
            stalled = list(self._pages)
        for page in stalled:
            with contextlib.suppress(OSError):
                page.connection.shutdown(socket.SHUT_RDWR)
        self._wait_pages(1.0)  # their blocked writes fail at once
        if self._httpd is not None:
            self._httpd.shutdown()
            self._httpd.server_close()
            self._httpd = None
