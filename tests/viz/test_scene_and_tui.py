"""The 3D scene's drawing commands (against a recording stand-in for meshcat's Visualizer) and the
terminal view's frames."""

import io

import numpy as np
import pytest
from conftest import scripted_executive, tick_until_done
from helpers import SCENES

from delta_bt.bt.snapshot import Snapshotter, pose
from delta_bt.viz.scene_drawer import SceneDrawer, SceneState
from delta_bt.viz.tui import TerminalView, render
from delta_bt.world.scene import load_scene


class Recorder:
    """Stands in for ``meshcat.Visualizer``: records (operation, path) of every command."""

    def __init__(self, log: list, path: str = "") -> None:
        self.log, self.path = log, path

    def __getitem__(self, key: str) -> "Recorder":
        return Recorder(self.log, f"{self.path}/{key}".replace("//", "/"))

    def set_object(self, *args) -> None:
        self.log.append(("set_object", self.path))

    def set_transform(self, matrix) -> None:
        assert np.shape(matrix) == (4, 4)
        self.log.append(("set_transform", self.path))

    def set_property(self, key, value) -> None:
        self.log.append((f"set_property {key}={value}", self.path))

    def delete(self) -> None:
        self.log.append(("delete", self.path))


def _scene_section(scene, robot, geometry=None, estimated=()):
    section = {"q": robot.named("home").tolist(), "gripper_width": 0.05, "held": None,
               "objects": {n: pose(o.T_world_object) for n, o in scene.objects.items()},
               "estimated": {n: pose(scene.objects[n].T_world_object) for n in estimated}}
    if geometry is not None:
        section["geometry"] = geometry
    return section


def test_the_scene_is_drawn_once_and_then_only_what_changed(robot):
    scene = load_scene(SCENES / "chemical_lab.yaml")
    log: list = []
    drawer = SceneDrawer(Recorder(log), scene, robot)
    drawer.draw_static()
    drawn = {path for op, path in log if op == "set_object"}
    assert {f"/scene/objects/{n}" for n in scene.objects} <= drawn
    assert {f"/perception/estimated/{n}" for n in scene.objects} <= drawn
    assert len([p for p in drawn if p.startswith("/scene/fixtures/")]) == len(scene.fixtures)
    assert len([p for p in drawn if p.startswith("/robot/")]) == len(robot.model.shapes)

    T = np.eye(4)
    frames = [pose(T), pose(T @ np.diag([1, -1, -1, 1.0]))]
    geometry = {"collision_boxes": [{"center": [0.5, 0, 0.1], "size": [0.02, 0.02, 0.04]}],
                "waypoints": {"demonstrated": frames, "retargeted": frames}, "path": [[0.3, 0, 0.4], [0.4, 0, 0.3]],
                "cloud": [[0.5, 0.0, 0.1], [0.5, 0.01, 0.12]]}
    state = SceneState()
    state.merge(_scene_section(scene, robot, geometry, estimated=["blue_beaker"]), key=1)
    log.clear()
    drawer.update(state)
    objects = {path for op, path in log if op == "set_object"}
    assert objects == {"/plan/collision_boxes", "/plan/demonstrated/frames", "/plan/demonstrated/line",
                       "/plan/retargeted/frames", "/plan/retargeted/line", "/plan/path", "/perception/cloud"}
    assert ("set_property visible=True", "/perception/estimated/blue_beaker") in log
    assert {link for op, link in log if op == "set_transform" and link.startswith("/robot/")} == {
        f"/robot/{s.link}" for s in robot.model.shapes}

    log.clear()
    drawer.update(state)  # nothing new
    assert log == []
    state.merge(_scene_section(scene, robot, {"path": None}), key=2)  # the path is gone, the rest stays
    drawer.update(state)
    assert ("delete", "/plan/path") in log
    assert ("set_property visible=False", "/perception/estimated/blue_beaker") in log
    assert not any(op == "set_object" for op, _ in log)


def test_the_terminal_frame_folds_finished_actions_and_shows_the_running_one():
    executive = scripted_executive(fail_first="lookfor")
    snapshots = tick_until_done(executive, Snapshotter())
    running = next(s for s in snapshots if s["running_path"] and
                   s["behaviours"][s["running_path"][-1]]["name"].startswith("skill (lookfor"))
    frame = render(running, width=200, height=100, colour=False)
    assert frame[0].startswith("RUNNING  tick ") and frame[1].startswith("action: lookfor(")
    assert any(line.strip() == "✔ (face lab_area home)" for line in frame)  # folded to one line
    assert any("▶ skill (lookfor" in line for line in frame)
    assert not any("guard (face" in line for line in frame)
    failed = next(s for s in snapshots if any(b["status"] == "FAILURE" for b in s["behaviours"].values()))
    assert any("✘ skill (lookfor" in line and "scripted failure" in line for line in render(failed, 200, 100, False))
    small = render(snapshots[-1], width=40, height=6, colour=False)
    assert len(small) <= 6 and all(len(line) <= 40 for line in small)


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_the_terminal_view_redraws_in_place_on_a_terminal():
    snapshots = tick_until_done(scripted_executive(), Snapshotter())
    out = _Terminal()
    view = TerminalView(out, period=0.0)
    view.show(snapshots[0])
    first = out.getvalue()
    view.show(snapshots[-1])
    second = out.getvalue()[len(first):]
    assert "\x1b[" not in first.split("\x1b[2K", 1)[0]  # the first frame starts where the cursor is
    lines = first.count("\n")
    assert second.startswith(f"\x1b[{lines}F")  # the next goes back up over it
    assert "\x1b[32m" in second and "SUCCESS" in second


def test_the_camera_frames_the_workspace_from_its_centre():
    from delta_bt.viz.scene_drawer import VIEW_DIRECTION, VIEW_RADII, camera_view

    points = np.array([[0.0, 0.0, 0.0], [0.8, -0.4, 0.6], [0.4, 0.4, 0.0]])
    target, position = camera_view(points)
    np.testing.assert_allclose(target, [0.4, 0.0, 0.3])
    half_diagonal = np.linalg.norm([0.8, 0.8, 0.6]) / 2  # 0.640 m
    assert np.linalg.norm(position) == pytest.approx(half_diagonal * VIEW_RADII)
    np.testing.assert_allclose(position / np.linalg.norm(position), VIEW_DIRECTION / np.linalg.norm(VIEW_DIRECTION))
    _, close = camera_view(np.zeros((1, 3)))  # one point: at least 0.3 m of radius
    assert np.linalg.norm(close) == pytest.approx(0.3 * VIEW_RADII)


def test_liquids_fixtures_and_a_failed_contact_are_drawn(robot):
    from delta_bt.viz.scene_drawer import FIXTURE_OPACITY

    scene = load_scene(SCENES / "chemical_lab.yaml")
    log: list = []
    materials: dict = {}

    class Materials(Recorder):
        def __getitem__(self, key):
            return Materials(self.log, f"{self.path}/{key}".replace("//", "/"))

        def set_object(self, geometry, material=None) -> None:
            materials[self.path] = material
            super().set_object(geometry)

    drawer = SceneDrawer(Materials(log), scene, robot)
    drawer.draw_static()
    shelf = [m for p, m in materials.items() if p.startswith("/scene/fixtures/")]
    assert shelf and all(m.transparent and m.opacity <= FIXTURE_OPACITY for m in shelf)  # see-through
    name = next(n for n, o in scene.objects.items() if o.liquid.volume_ml > 0)
    section = _scene_section(scene, robot, {"contact": {"point": [0.5, 0.0, 0.2], "bodies": ["finger", "shelf"],
                                                        "q": robot.named("home").tolist(), "width": 0.05}})
    section["truth"] = {name: pose(scene.objects[name].T_world_object) | {
        "liquid": {"ml": 60.0, "color": "blue", "rgb": [0.1, 0.25, 0.9]}}}
    state = SceneState()
    state.merge(section, key=1)
    log.clear()
    drawer.update(state)
    drawn = {path for op, path in log if op == "set_object"}
    assert f"/scene/objects/{name}/liquid" in drawn and "/plan/contact/point" in drawn
    assert sum(p.startswith("/plan/contact/arm/") for p in drawn) == len(robot.model.shapes)
    log.clear()
    section["truth"][name]["liquid"] = None  # poured out
    section["geometry"] = {"contact": None}
    state.merge(section, key=2)
    drawer.update(state)
    assert ("delete", f"/scene/objects/{name}/liquid") in log and ("delete", "/plan/contact") in log
