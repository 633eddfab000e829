"""The viewer's servers: loopback only unless asked, clear errors, and pages that cannot slow the run."""

import socket
import threading
import urllib.request
from pathlib import Path

import pytest
from py_trees.common import Status

from delta_bt.bt.executive import run_tree
from delta_bt.cli import main
from delta_bt.viz.live import LiveViewer, Watch
from delta_bt.viz.meshcat_process import MeshcatProcess
from delta_bt.viz.server import ViewerError, ViewerServer, check_host, is_loopback
from delta_bt.viz.stream import LatestMessage

#: Bound on how long a test waits for something that must happen (s): a failure detector, not a speed check.
PATIENCE = 60.0


def _listening_addresses(port: int) -> set[str]:
    """Local addresses (hex, as /proc/net/tcp{,6} writes them) listening on ``port``."""
    found = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            local, state = line.split()[1], line.split()[3]
            address, hex_port = local.split(":")
            if state == "0A" and int(hex_port, 16) == port:  # 0A: LISTEN
                found.add(address)
    return found


def _stalled_page(server: ViewerServer) -> socket.socket:
    """A page that asks for the stream and never reads it."""
    page = socket.socket()
    page.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    page.connect((server.host, server.port))
    page.sendall(b"GET /events HTTP/1.1\r\nHost: test\r\n\r\n")
    return page


@pytest.mark.parametrize(("host", "loopback"), [("127.0.0.1", True), ("127.0.0.5", True), ("::1", True),
                                                ("localhost", True), ("0.0.0.0", False), ("::", False),
                                                ("192.168.1.20", False), ("example.org", False)])
def test_loopback_hosts_are_told_apart(host, loopback):
    assert is_loopback(host) is loopback


def test_a_non_loopback_host_is_refused_unless_asked():
    with pytest.raises(ViewerError, match="--allow-remote"):
        ViewerServer(LatestMessage(), {}, host="0.0.0.0")
    with pytest.raises(ViewerError, match="not a loopback address"):
        MeshcatProcess("192.168.1.20")
    check_host("0.0.0.0", allow_remote=True)  # asked for: allowed (not bound here: tests stay on loopback)


def test_run_refuses_a_non_loopback_viewer_and_viewer_options_without_viz(short_tree, capsys):
    assert main(["run", str(short_tree), "--viz", "--host", "0.0.0.0"]) == 2
    err = capsys.readouterr().err
    assert "refusing to serve the viewer on '0.0.0.0'" in err and "--allow-remote" in err and "Traceback" not in err
    assert main(["run", str(short_tree), "--port", "9000"]) == 2
    assert "--port belongs to the live viewer: add --viz" in capsys.readouterr().err


def test_the_servers_listen_on_loopback_only():
    viewer = LiveViewer(port=0).start()
    try:
        assert viewer.url.startswith("http://127.0.0.1:")
        assert _listening_addresses(viewer.server.port) == {"0100007F"}  # 127.0.0.1, nothing else
        assert _listening_addresses(viewer.meshcat.web_port) == {"0100007F"}
        assert viewer.meshcat.zmq_url.startswith("tcp://127.0.0.1:")
        page = urllib.request.urlopen(viewer.url, timeout=PATIENCE).read().decode()
        assert "viewer.js" in page and "http://" not in page.replace("http-equiv", "")  # nothing from the web
    finally:
        viewer.close()
    assert viewer.meshcat.proc is None


def test_a_port_in_use_is_bad_input(tmp_path, capsys, failure_log):
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        with pytest.raises(ViewerError, match=f"port {port} on 127.0.0.1 is in use"):
            ViewerServer(LatestMessage(), {}, port=port).start()
        assert main(["view", str(failure_log), "--port", str(port)]) == 2
    err = capsys.readouterr().err
    assert f"port {port} on 127.0.0.1 is in use" in err and "--port 0" in err and "Traceback" not in err


def test_a_reader_gets_only_the_newest_message():
    stream = LatestMessage()
    for i in range(1000):
        stream.publish({"tick": i})
    version, data = stream.wait_newer(0, timeout=PATIENCE)
    assert version == 1000 and data == b'{"tick":999}'
    assert stream.wait_newer(version, timeout=0.0) is None
    stream.close()
    assert stream.wait_newer(version, timeout=PATIENCE) is None and stream.closed


def test_a_stalled_page_does_not_hold_up_publishing():
    stream = LatestMessage()
    server = ViewerServer(stream, {"mode": "live"})
    server.start()
    page = _stalled_page(server)
    assert server.wait_for_page(PATIENCE)
    big = {"pad": "x" * 1_000_000}  # a few of these fill the socket buffers of a page that never reads
    done = threading.Event()

    def publish() -> None:
        for i in range(200):
            stream.publish(big | {"tick": i})
        done.set()

    threading.Thread(target=publish, daemon=True).start()
    assert done.wait(PATIENCE), "publishing waited on the stalled page"
    assert stream.version == 200 and server.pages == 1  # the page is still connected, stuck in a write
    server.close(drain=0.5)  # drops the stalled page
    assert server.pages == 0
    page.close()


def test_a_stalled_and_a_vanished_page_do_not_stall_a_run(short_tree):
    viewer = LiveViewer(port=0).start()
    stalled = _stalled_page(viewer.server)
    vanished = urllib.request.urlopen(viewer.url + "events", timeout=PATIENCE)
    vanished.close()
    watch = Watch(viewer)
    try:
        result = run_tree(short_tree, max_seconds=120, observer=watch)
    finally:
        viewer.close(drain=0.5)
        stalled.close()
    assert result.status == Status.SUCCESS, result.failure
    assert viewer.stream.version == result.ticks  # every tick was published, none waited
    assert viewer.publisher.error == ""
