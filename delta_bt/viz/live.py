"""Watching a run live: the browser viewer and the observer that feeds it (and the terminal view).

:class:`Watch` is ``run_tree``'s per-tick observer: it takes one snapshot per tick
(:class:`delta_bt.bt.snapshot.Snapshotter`) and hands it to each view. :class:`LiveViewer`
publishes it to the pages (coalesced, :mod:`delta_bt.viz.stream`) and the scene to meshcat
(:mod:`delta_bt.viz.scene_drawer`); neither waits for a browser.
"""

from __future__ import annotations

import time

from delta_bt.bt.snapshot import Snapshotter
from delta_bt.viz.meshcat_process import MeshcatProcess
from delta_bt.viz.scene_drawer import ScenePublisher, SceneState
from delta_bt.viz.server import ViewerServer
from delta_bt.viz.stream import LatestMessage


class LiveViewer:
    """The page of a running tree, on ``host:port`` (127.0.0.1 unless ``allow_remote``).

    Args:
        host, port, allow_remote: where to serve (port 0 picks a free one).
        scene: whether to show the 3D scene (starts meshcat's server).
        title: shown in the page's header (the tree file, the instruction).
    """

    def __init__(self, host: str = "127.0.0.1", port: int = 0, allow_remote: bool = False, scene: bool = True,
                 title: str = "", world=None) -> None:
        self.stream = LatestMessage()
        self.info = {"mode": "live", "title": title, "meshcat_port": None}
        self.server = ViewerServer(self.stream, self.info, host, port, allow_remote)
        self.meshcat = MeshcatProcess(host, allow_remote) if scene else None
        self.publisher: ScenePublisher | None = None
        self._scene = SceneState()
        #: The opened world (:class:`delta_bt.eval.session.OpenedWorld`): in a simulation its truth
        #: is shown beside the estimates (SIMULATION ONLY; it never goes into the run's log).
        self.world = world
        self._last: dict | None = None

    def start(self) -> LiveViewer:
        """Start the page's server and meshcat's (if the scene is shown)."""
        self.publisher = start_servers(self.server, self.meshcat, self.info)
        return self

    @property
    def url(self) -> str:
        return self.server.url

    def attach(self, skills) -> None:
        """The run's skills are known (its first tick): draw its scene."""
        if self.publisher is not None and skills is not None:
            truth = getattr(self.world, "truth", None)
            scene = truth.sim.scene if truth is not None else _Known(skills.env.fixtures)
            self.publisher.set_scene(scene, skills.robot)

    def show(self, snapshot: dict) -> None:
        """Publish one tick's snapshot: the scene's geometry goes to meshcat, the rest to the pages."""
        scene = snapshot.get("scene")
        truth = getattr(self.world, "truth", None)
        if scene is not None and truth is not None:
            scene = scene | {"truth": true_poses(truth.sim)}
            snapshot = snapshot | {"scene": scene}
        if scene is not None:
            if self.publisher is not None:
                self._scene.merge(scene, snapshot["tick"])
                self.publisher.submit(self._scene.copy())
            if "geometry" in scene:
                snapshot = snapshot | {"scene": {k: v for k, v in scene.items() if k != "geometry"}}
        self._last = snapshot
        self.stream.publish(snapshot)

    def verdict(self, record: dict) -> None:
        """The run's verdict (the task check ``delta-bt run`` reports): the last snapshot again,
        carrying it, so that the page's badge says what the command says."""
        if self._last is not None:
            self.stream.publish(self._last | {"verdict": record})

    def close(self, linger: float = 0.0, drain: float = 2.0) -> None:
        """Keep serving ``linger`` s, end the stream (pages get up to ``drain`` s for the last
        snapshot), draw the final scene, stop both servers."""
        if linger > 0:
            time.sleep(linger)
        stop_servers(self.server, self.publisher, self.meshcat, drain)


class _Known:
    """What a world without truth lets the viewer draw: the known fixtures (no object's true pose)."""

    def __init__(self, fixtures: dict) -> None:
        self.fixtures, self.objects = fixtures, {}


def true_poses(sim) -> dict:
    """SIMULATION ONLY: object name -> its true pose, whether it stands and the liquid it holds
    (``{"ml", "color", "rgb"}``; the live viewer's truth)."""
    from delta_bt.bt.snapshot import pose

    colors = sim.scene.colors
    out = {}
    for name, obj in sim.objects.items():
        out[name] = pose(obj.T_world_object) | {"upright": obj.upright}
        color = obj.liquid.color(colors)
        if color:
            out[name]["liquid"] = {"ml": round(obj.liquid.volume_ml, 1), "color": color,
                                   "rgb": list(colors.colors[color])}
    return out


def start_servers(server: ViewerServer, meshcat: MeshcatProcess | None, info: dict) -> ScenePublisher | None:
    """Start the page's ``server`` and ``meshcat``'s (if any; its port goes into ``info``);
    returns the publisher that draws into meshcat."""
    server.start()
    if meshcat is None:
        return None
    try:
        meshcat.start()
    except BaseException:
        server.close(0.0)
        raise
    info["meshcat_port"] = meshcat.web_port
    return ScenePublisher(meshcat.zmq_url)


def stop_servers(server: ViewerServer, publisher: ScenePublisher | None, meshcat: MeshcatProcess | None,
                 drain: float) -> None:
    """Draw the last scene and give pages up to ``drain`` s for the last snapshot, then stop all."""
    if publisher is not None:
        publisher.flush(drain)
    server.close(drain)
    if publisher is not None:
        publisher.close()
    if meshcat is not None:
        meshcat.stop()


class Watch:
    """``run_tree``'s observer: one snapshot per tick, shown by each view (``attach(skills)``,
    ``show(snapshot)``)."""

    def __init__(self, *views) -> None:
        self.views = views
        self.snapshots: Snapshotter | None = None
        self._started = 0.0

    def __call__(self, executive, skills, state, tick: int) -> None:
        if self.snapshots is None:  # the scene section only when a view shows it
            scene = any(getattr(view, "needs_scene", True) for view in self.views)
            self.snapshots = Snapshotter(skills if scene else None)
            self._started = time.perf_counter()
            for view in self.views:
                view.attach(skills)
        snapshot = self.snapshots.take(executive, tick, time.perf_counter() - self._started)
        for view in self.views:
            view.show(snapshot)

    def verdict(self, record: dict) -> None:
        """The task check's verdict, to each view that shows one."""
        for view in self.views:
            if hasattr(view, "verdict"):
                view.verdict(record)
