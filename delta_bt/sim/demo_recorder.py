"""Simulated human demonstrations (SIMULATION): a scripted hand performs a skill with one object.

The hand is a 21-keypoint skeleton pinching the object between thumb and index, drawn in the
images as skin-coloured 8 mm cylinders between its joints (so it occludes the object and its
fingertips have depth, as in a real video). The recording is written in the demonstration
format of :mod:`delta_bt.world.demonstration`, with the camera's own depth maps (the simulated
sensor model of :mod:`delta_bt.sim.renderer`) as a ZED recording carries them, and the hand
keypoints as a WiLoR-class detector would give them: pixel positions with 1.5 px noise, and
wrist-relative 3D positions with 3 mm noise and an unknown scale (0.85 to 1.15, one per recording).

Skills (object frame: base centre, z up; the grasp is from the object's -x side at mid band):

* ``pick``: approach 15 cm along the grasp axis, close, lift 10 cm with the object.
* ``place``: carry the object down from 12 cm above ``place_area``, release, retreat 10 cm.
* ``pour``: hold the object beside the container, bring the rim over its opening, tilt to 105
  degrees and back.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from delta_bt import config
from delta_bt import geometry as geo
from delta_bt.errors import UnknownNameError
from delta_bt.sim.renderer import StereoRenderer
from delta_bt.world.demonstration import SKILLS, write_demonstration
from delta_bt.world.hand import FINGERS, T_HAND_TOOL, WRIST, skeleton
from delta_bt.world.objects import load_catalogue
from delta_bt.world.robot_config import Robot
from delta_bt.world.scene import Fixture, load_scene

SCENE = config.CONFIG_ROOT / "scenes" / "demo_table.yaml"
#: The fixed stereo camera of the recordings: eye and look-at point (m, table frame), about 0.45 m
#: from the objects (a ZED Mini-class camera: 63 mm baseline, here 640 x 360 px, fx 320 px, the
#: robot camera's intrinsics, at which the learned-stereo stand-in is trained and calibrated), every
#: skill's motion in view.
CAMERA_EYE, CAMERA_TARGET = (0.30, -0.33, 0.34), (0.48, 0.08, 0.14)
WIDTH, HEIGHT, FPS = 640, 360, 10.0
R_SIDE_GRASP = np.column_stack([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])


def _ease(n: int) -> np.ndarray:
    s = np.linspace(0.0, 1.0, n)
    return 3 * s**2 - 2 * s**3


def _script(skill: str, T_obj0: np.ndarray, model, container, T_place: np.ndarray):
    """(tool poses, object poses, hand openings) per frame."""
    lo, hi = model.spec.grasp_band
    h = (lo + hi) / 2
    T_obj_tool = geo.transform(R_SIDE_GRASP, (0.0, 0.0, h))
    opening = 2 * float(model.outer_radius_at(h))
    tools, objs, openings = [], [], []

    def add(T_tool, T_obj, width):
        tools.append(T_tool)
        objs.append(T_obj)
        openings.append(width)

    if skill == "pick":
        G = T_obj0 @ T_obj_tool
        for s in _ease(14):
            add(G @ geo.transform(t=(0.0, 0.0, -0.15 * (1 - s))), T_obj0, opening + 0.04 * (1 - s))
        for _ in range(2):
            add(G, T_obj0, opening)
        for s in _ease(10):
            lift = geo.transform(t=(0.0, 0.0, 0.10 * s))
            add(lift @ G, lift @ T_obj0, opening)
    elif skill == "place":
        for s in _ease(14):
            T_obj = geo.transform(t=(0.0, 0.0, 0.12 * (1 - s))) @ T_place
            add(T_obj @ T_obj_tool, T_obj, opening)
        for _ in range(2):
            add(T_place @ T_obj_tool, T_place, opening)
        for s in _ease(8):
            add(T_place @ T_obj_tool @ geo.transform(t=(0.0, 0.0, -0.10 * s)), T_place, opening + 0.04 * s)
    else:
        rim = container.T_world_object[:3, 3] + [0.0, 0.0, container.model.height + model.height + 0.02]
        spout_local = np.array([0.0, -model.rim_inner_radius, model.height])
        start = geo.transform(t=rim - spout_local + [0.0, 0.12, 0.0])

        def at_tilt(theta):
            R = geo.rot_x(theta)
            return geo.transform(R, rim - R @ spout_local)

        for s in _ease(10):
            T_obj = geo.interpolate(start, at_tilt(0.0), s)
            add(T_obj @ T_obj_tool, T_obj, opening)
        for s in _ease(14):
            T_obj = at_tilt(np.radians(105.0) * s)
            add(T_obj @ T_obj_tool, T_obj, opening)
        for s in _ease(8):
            T_obj = at_tilt(np.radians(105.0) * (1 - s))
            add(T_obj @ T_obj_tool, T_obj, opening)
    return tools, objs, openings


#: Finger radius (m) of the drawn hand.
FINGER_RADIUS = 0.008


def hand_bones(keypoints: np.ndarray) -> dict[str, Fixture]:
    """The drawn hand: a cylinder per bone of the 21-keypoint skeleton."""
    bones = {}
    for finger, joints in FINGERS.items():
        chain = (WRIST, *joints)
        for a, b in itertools.pairwise(chain):
            p, q = keypoints[a], keypoints[b]
            length = float(np.linalg.norm(q - p))
            if length < 1e-4:
                continue
            R = geo.rotation_between([0.0, 0.0, 1.0], q - p)
            name = f"hand/{finger}_{b}"
            bones[name] = Fixture(name, "cylinder", (FINGER_RADIUS, length), geo.transform(R, (p + q) / 2),
                                  (0.85, 0.65, 0.55, 1.0), False)
    return bones


@dataclass
class Recording:
    """A demonstration's set-up: the camera and, per frame, the scene drawn (fixtures with the hand's
    bones, objects) and the hand's keypoints (m, table frame)."""

    renderer: StereoRenderer
    T_left: np.ndarray
    T_right: np.ndarray
    rng: np.random.Generator
    fixtures: dict
    objects: dict
    tools: list
    obj_poses: list
    openings: list

    def frame(self, i: int) -> tuple[dict, np.ndarray, np.ndarray]:
        """(fixtures and hand drawn, the hand's pose, its keypoints) of frame ``i``; the
        demonstrated object moved to its pose."""
        self.objects["demonstrated"].T_world_object = self.obj_poses[i]
        T_hand = self.tools[i] @ geo.invert(T_HAND_TOOL)
        keypoints = skeleton(T_hand, self.openings[i])
        return {**self.fixtures, **hand_bones(keypoints)}, T_hand, keypoints


def prepare(skill: str, object_type: str, seed: int = 0) -> Recording:
    """The set-up of a ``skill`` demonstration with an ``object_type`` object (seeded)."""
    if skill not in SKILLS:
        raise UnknownNameError("skill", skill, list(SKILLS))
    catalogue = load_catalogue()
    if object_type not in catalogue:
        raise UnknownNameError("object type", object_type, list(catalogue))
    scene = load_scene(SCENE)
    objects = scene.copy_objects()
    demonstrated = objects["demonstrated"]
    demonstrated.model, demonstrated.type = catalogue[object_type], object_type
    rng = np.random.default_rng(seed)
    demonstrated.T_world_object = geo.transform(geo.rot_z(rng.uniform(-0.3, 0.3)), demonstrated.T_world_object[:3, 3]
                                                + [rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), 0.0])
    place_area = scene.locations["place_area"]
    T_place = geo.transform(geo.rot_z(rng.uniform(-0.3, 0.3)), (*place_area.center, place_area.surface_z))
    if skill == "place":
        demonstrated.T_world_object = geo.transform(t=(*T_place[:2, 3], T_place[2, 3] + 0.12)) @ geo.transform(
            T_place[:3, :3])
    container = objects["mug"]
    if skill != "pour":
        del objects["mug"]
    tools, obj_poses, openings = _script(skill, demonstrated.T_world_object, demonstrated.model, container, T_place)
    renderer = StereoRenderer(Robot(scene.robot_dir), WIDTH, HEIGHT)
    T_left = geo.look_at(CAMERA_EYE, CAMERA_TARGET)
    T_right = T_left @ geo.transform(t=(renderer.camera.baseline, 0.0, 0.0))
    return Recording(renderer, T_left, T_right, rng, dict(scene.fixtures), objects, tools, obj_poses, openings)


def record(skill: str, object_type: str, out: str | Path, seed: int = 0, progress=None) -> Path:
    """Record a simulated demonstration of ``skill`` with an ``object_type`` object into ``out``."""
    rec = prepare(skill, object_type, seed)
    renderer, T_left, T_right, rng, objects = rec.renderer, rec.T_left, rec.T_right, rec.rng, rec.objects
    cam = renderer.camera
    scale = rng.uniform(0.85, 1.15)
    lefts, rights, depths, hands, truth_hands = [], [], [], [], []
    for i in range(len(rec.tools)):
        drawn, T_hand, keypoints = rec.frame(i)
        left = renderer.render(T_left, drawn, objects)
        lefts.append(left.rgb)
        depths.append(renderer.sensor_depth(left, rng))
        rights.append(renderer.render(T_right, drawn, objects).rgb)
        local = geo.apply(geo.invert(T_left), keypoints)
        uv = np.column_stack([cam.fx * local[:, 0] / local[:, 2] + cam.cx, cam.fy * local[:, 1] / local[:, 2] + cam.cy])
        uv += rng.normal(0.0, 1.5, uv.shape)
        relative = (local - local[0]) * scale + rng.normal(0.0, 0.003, local.shape)
        hands.append({"uv": uv.round(3).tolist(), "xyz": relative.round(5).tolist(), "score": 0.95})
        truth_hands.append(np.round(T_hand, 8).tolist())
        if progress is not None:
            progress(i + 1, len(rec.tools))
    meta = {"skill": skill, "object": object_type, "source": f"simulated (delta-bt demo record, seed {seed})",
            "timestamps": [round(i / FPS, 4) for i in range(len(rec.tools))],
            "T_table_camera": np.round(T_left, 8).tolist()}
    container = objects.get("mug")
    if skill == "pour":
        meta["target_object"] = container.type
    camera = {"width": cam.width, "height": cam.height, "fx": cam.fx, "fy": cam.fy, "cx": cam.cx, "cy": cam.cy,
              "baseline": cam.baseline}
    truth = {"note": "SIMULATION ground truth, for measuring the parser only",
             "object_poses": [np.round(T, 8).tolist() for T in rec.obj_poses], "hand_frames": truth_hands,
             "detector_scale": round(float(scale), 8), "openings": [round(float(w), 8) for w in rec.openings],
             "container_pose": np.round(container.T_world_object, 8).tolist() if skill == "pour" else None}
    return write_demonstration(out, meta, camera, lefts, rights, hands, truth, depths)
