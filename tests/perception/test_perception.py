import dataclasses

import cv2
import numpy as np
import pytest
from helpers import SCENES

from delta_bt import geometry as geo
from delta_bt.eval.bench_motion import look_at
from delta_bt.motion.ik import ToolIK
from delta_bt.perception.cloud import depth_to_points
from delta_bt.perception.depth import LearnedStereo, PerceptionError, make_depth_estimator
from delta_bt.perception.lookfor import expected_box, look_for
from delta_bt.perception.pose import make_pose_estimator
from delta_bt.perception.segmentation import ClassicalSegmenter, OpenVocabularySegmenter, in_roi, make_segmenter
from delta_bt.sim.renderer import Render, SensorModel, SimCamera, StereoRenderer, project
from delta_bt.sim.simulator import KinematicSimulator
from delta_bt.skills.mesh_db import load_mesh_database
from delta_bt.world.interfaces import StereoFrame
from delta_bt.world.scene import load_scene

#: The mesh database's reconstructions, which the robot's pose estimator uses (never the instances).
DATABASE = load_mesh_database()


def oracle_mask(sim, camera, name):
    """The true mask of ``name`` in the last capture (SIMULATION ONLY: what the tests measure against)."""
    return camera.last_left.instance == list(sim.objects).index(name)


def view_of(scene_name, name, seed=None, yaw=None):
    scene = load_scene(SCENES / f"{scene_name}.yaml", seed)
    sim = KinematicSimulator(scene)
    target = sim.object(name)
    if yaw is not None:  # turn the object in place (e.g. a mug's handle into view)
        target.T_world_object = geo.transform(geo.rot_z(yaw), target.T_world_object[:3, 3])
        sim.collision.set_object_pose(name, target.T_world_object)
    lo, hi = target.model.spec.grasp_band
    point = target.T_world_object[:3, 3] + [0.0, 0.0, (lo + hi) / 2]
    sim.state.q = ToolIK(sim.robot).solve(look_at(point + [-0.3, 0.0, 0.25], point), sim.joint_positions())
    camera = SimCamera(sim)
    return sim, camera, camera.capture(), target


@pytest.fixture(scope="module")
def lab_view():
    return view_of("chemical_lab", "cylinder")


@pytest.fixture(scope="module")
def mug_view():
    return view_of("chemical_lab", "mug", yaw=np.pi - 0.6)  # handle towards the camera, to one side


def test_rendering_matches_the_scene_at_a_known_point(mug_view):
    sim, camera, frame, mug = mug_view
    cam = camera.renderer.camera
    # The front of the mug's body at mid height, seen from the camera: its depth along the optical axis.
    centre = mug.T_world_object[:3, 3] + [0.0, 0.0, 0.05]
    toward = frame.T_base_left[:3, 3] - centre
    toward[2] = 0.0
    front = centre + toward / np.linalg.norm(toward) * mug.model.outer_radius_at(0.05)
    u, v = np.round(project(cam, frame.T_base_left, front[None])[0]).astype(int)
    expected = geo.apply(geo.invert(frame.T_base_left), front)[2]
    truth = camera.last_left
    assert truth.true_depth[v, u] == pytest.approx(expected, abs=0.003)
    assert list(sim.objects)[truth.instance[v, u]] == "mug" and not truth.transparent[v, u]
    assert frame.left.shape == (360, 640, 3) and frame.right.shape == (360, 640, 3)


def test_raw_depth_on_glass_reads_the_background_or_nothing(lab_view):
    _, camera, frame, _ = lab_view
    truth = camera.last_left
    glass = truth.transparent
    raw = frame.depth
    valid = glass & np.isfinite(raw)
    assert 0.5 < valid.sum() / glass.sum() < 0.9  # dropout 30 %
    # where it reads something, it is the background, far behind the glass surface
    assert np.median(np.abs(raw[valid] - truth.background_depth[valid])) < 0.01
    assert np.median(raw[valid] - truth.true_depth[valid]) > 0.05


def test_sensor_noise_grows_with_the_square_of_depth(robot):
    renderer = StereoRenderer(robot, 64, 36, SensorModel(sigma_at_1m=0.01))
    rng = np.random.default_rng(0)
    stds = []
    for z in (0.5, 1.0):
        flat = np.full((36, 64), z)
        render = Render(np.zeros((36, 64, 3), np.uint8), flat, np.zeros((36, 64), int), np.zeros((36, 64), bool), flat)
        stds.append(np.nanstd(renderer.sensor_depth(render, rng) - z))
    assert stds[1] / stds[0] == pytest.approx(4.0, rel=0.15)
    assert stds[1] == pytest.approx(0.01, rel=0.15)


def test_depth_estimators_on_glass_and_opaque_surfaces(lab_view):
    _, camera, frame, _ = lab_view
    truth = camera.last_left  # every estimator sees the frame only; the truth measures them
    glass = truth.transparent
    opaque = (truth.instance >= 0) & ~glass
    errors = {}
    for name in ("raw", "sgbm", "completion", "image_stereo", "sim_learned_stereo"):
        depth = make_depth_estimator(name).estimate(frame)
        err = np.abs(depth - truth.true_depth)
        errors[name] = (np.nanmedian(err[glass]), np.nanmedian(err[opaque]))
    # the learned-stereo stand-in reads the glass surface within its calibrated range (4-45 mm; this view
    # measured 20 mm) and opaque surfaces within 4 mm
    assert 0.004 < errors["sim_learned_stereo"][0] < 0.045 and errors["sim_learned_stereo"][1] < 0.004
    assert errors["raw"][0] > 3 * errors["sim_learned_stereo"][0]  # raw depth fails on glass
    assert errors["raw"][1] < 0.01 and errors["sgbm"][1] < 0.02  # all fine on opaque surfaces
    assert errors["completion"][0] > 0.02  # filling from the background is far off the glass surface
    without = StereoFrame(frame.left, frame.right, frame.T_base_left, frame.K, frame.baseline, 0.0)
    with pytest.raises(PerceptionError, match="no depth map of its own"):
        make_depth_estimator("raw").estimate(without)


def test_learned_stereo_adapter_pre_and_post_processing(lab_view):
    import torch

    _, _, frame, _ = lab_view
    seen = {}

    class ConstantDisparity(torch.nn.Module):
        def forward(self, left, right):
            seen["shape"] = tuple(left.shape)
            seen["range"] = (float(left.min()), float(left.max()))
            return torch.full((1, 1, left.shape[2], left.shape[3]), 16.0)

    depth = LearnedStereo(ConstantDisparity()).estimate(frame)
    assert seen["shape"] == (1, 3, 384, 640)  # 360 padded up to a multiple of 32
    assert seen["range"][0] >= 0.0 and seen["range"][1] <= 255.0 and seen["range"][1] > 1.0
    assert depth.shape == (360, 640)
    assert np.allclose(depth, frame.K[0, 0] * frame.baseline / 16.0)
    with pytest.raises(PerceptionError, match="not found"):
        LearnedStereo("/nonexistent/foundation_stereo.pt")


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_learned_stereo_loads_torchscript_files(lab_view, tmp_path):
    import torch

    _, _, frame, _ = lab_view

    class Half(torch.nn.Module):
        def forward(self, left, right):
            return (left[:, :1] * 0 + 32.0)

    path = tmp_path / "stereo.pt"
    torch.jit.script(Half()).save(str(path))
    depth = LearnedStereo(path).estimate(frame)
    assert np.allclose(depth, frame.K[0, 0] * frame.baseline / 32.0)


#: The default stack (image-based depth, the segmentation stand-in, reconstructed meshes): m, deg.
POSE_TOLERANCE = (0.012, 4.0)


@pytest.mark.parametrize(("scene_name", "name", "seed", "yaw", "max_deg"), [
    # the mug's yaw (its handle) comes from the depth alone: measured 14 degrees off here
    ("chemical_lab", "cylinder", 2, None, 4.0), ("chemical_lab", "mug", 1, np.pi - 0.6, 20.0),
    ("tight_shelf", "juice_bottle", 2, None, 4.0), ("grocery_stocking", "glass_bottle", 3, None, 4.0),
])
def test_pose_estimation_within_tolerance(scene_name, name, seed, yaw, max_deg):
    sim, camera, frame, target = view_of(scene_name, name, seed, yaw)
    model = DATABASE[target.type]  # the reconstruction, a few percent off in scale
    depth = make_depth_estimator("sim_learned_stereo").estimate(frame)
    mask = make_segmenter("sim_open_vocab", fixtures=tuple(sim.scene.fixtures.values())).mask(frame, depth, name,
                                                                                              model)
    truth_mask = oracle_mask(sim, camera, name)
    assert mask is not None and (mask & truth_mask).sum() / (mask | truth_mask).sum() > 0.6
    points = depth_to_points(depth, frame.K, frame.T_base_left, mask)
    support = sim.scene.locations[target.location].surface_z  # the robot knows the support it looks at
    estimate = make_pose_estimator("default").estimate(model, points, frame.T_base_left, support_z=support,
                                                       depth=depth, K=frame.K, mask=mask)
    assert estimate.ok and estimate.confidence > 0.5
    err_t = np.linalg.norm(estimate.T_base_object[:3, 3] - target.T_world_object[:3, 3])
    if target.model.rotationally_symmetric:
        err_r = np.arccos(np.clip(estimate.T_base_object[:3, 2] @ target.T_world_object[:3, 2], -1.0, 1.0))
    else:
        err_r = geo.rotation_angle(estimate.T_base_object[:3, :3], target.T_world_object[:3, :3])
    assert err_t <= POSE_TOLERANCE[0] and np.degrees(err_r) <= max_deg


def test_tracking_refines_from_the_previous_pose(mug_view):
    sim, camera, frame, target = mug_view  # an opaque object: tracking follows its depth
    depth = make_depth_estimator("sim_learned_stereo", scale=0.0).estimate(frame)
    points = depth_to_points(depth, frame.K, frame.T_base_left, oracle_mask(sim, camera, "mug"))
    previous = target.T_world_object @ geo.transform(geo.rot_x(0.03), (0.006, -0.004, 0.003))
    start = np.linalg.norm(previous[:3, 3] - target.T_world_object[:3, 3])
    tracked = make_pose_estimator("default").track(target.model, points, previous, frame.T_base_left)
    assert np.linalg.norm(tracked.T_base_object[:3, 3] - target.T_world_object[:3, 3]) < 0.5 * start


def test_failures_are_reported_not_raised(lab_view):
    _, _, frame, target = lab_view
    estimate = make_pose_estimator("default").estimate(target.model, np.zeros((5, 3)), frame.T_base_left)
    assert not estimate.ok and "only 5 depth points" in estimate.reason


def test_look_for_finds_visible_objects_and_explains_the_others(lab_view):
    sim, camera, _, target = lab_view
    segmenter = make_segmenter("sim_open_vocab", fixtures=tuple(sim.scene.fixtures.values()))
    depth, pose, model = make_depth_estimator("sim_learned_stereo"), make_pose_estimator("default"), DATABASE[
        "graduated_cylinder"]
    found = look_for(camera, "cylinder", model, depth, segmenter, pose, support_z=0.0)
    assert found.found and np.linalg.norm(found.pose[:3, 3] - target.T_world_object[:3, 3]) < POSE_TOLERANCE[0]
    assert len(found.cloud) > 1000
    # Nothing of the cylinder's size is in view when the camera looks away.
    sim.state.q = sim.robot.named("retract")
    missing = look_for(camera, "cylinder", model, depth, segmenter, pose, support_z=0.0)
    assert not missing.found and "not detected" in missing.reason


def test_classical_segmentation_finds_the_object(mug_view):
    sim, camera, frame, _ = mug_view
    depth = make_depth_estimator("sim_learned_stereo", scale=0.0).estimate(frame)
    mask = ClassicalSegmenter(fixtures=tuple(sim.scene.fixtures.values())).mask(frame, depth, "mug", DATABASE["mug"])
    oracle = oracle_mask(sim, camera, "mug")
    assert mask is not None and (mask & oracle).sum() / (mask | oracle).sum() > 0.5
    # Two identical bottles side by side cannot be told apart by size and colour alone: ambiguous
    # (the glass bottle, which would hide the second's foot, set aside).
    sim2, camera2, _, _ = view_of("grocery_stocking", "cola_bottle", None)
    aside = sim2.object("glass_bottle")
    aside.T_world_object = geo.transform(t=[0.0, 1.5, 0.0]) @ aside.T_world_object
    sim2.collision.set_object_pose("glass_bottle", aside.T_world_object)
    frame2 = camera2.capture()
    depth2 = make_depth_estimator("sim_learned_stereo").estimate(frame2)
    # Their shading differs with where they stand (about 0.1 of colour cost): a margin that allows for it.
    segmenter = ClassicalSegmenter(fixtures=tuple(sim2.scene.fixtures.values()), centre_weight=0.0,
                                   ambiguity_margin=0.15)
    result = look_for(camera2, "cola_bottle", DATABASE["cola_bottle"], make_depth_estimator("sim_learned_stereo"),
                      segmenter, make_pose_estimator("default"))
    assert segmenter.mask(frame2, depth2, "cola_bottle", DATABASE["cola_bottle"]) is None
    assert not result.found and result.reason.startswith("ambiguous")
    # Prompted with where one of them should stand (within 5 cm), the segmenter takes that one.
    for name in ("cola_bottle", "cola_bottle_2"):
        T = sim2.object(name).T_world_object
        box = expected_box(DATABASE["cola_bottle"], T, 0.05, frame2.K, frame2.T_base_left, depth2.shape)
        mask = segmenter.mask(frame2, depth2, "cola_bottle", DATABASE["cola_bottle"], roi=box)
        truth = oracle_mask(sim2, camera2, name)
        assert mask is not None and (mask & truth).sum() / (mask | truth).sum() > 0.5, name


def test_open_vocabulary_adapter(mug_view):
    _, camera, frame, mug = mug_view
    oracle = camera.last_left.instance == 4
    calls = []

    def detect(rgb, text):
        calls.append(text)
        return [((0, 0, 10, 10), 0.1), ((100, 100, 200, 200), 0.9)]

    segmenter = OpenVocabularySegmenter(detect, lambda rgb, box: oracle if box[0] == 100 else ~oracle)
    assert (segmenter.mask(frame, frame.depth, "red_cup", mug.model) == oracle).all() and calls == ["red cup"]
    assert segmenter.mask(frame, frame.depth, "red_cup", mug.model, roi=(0, 0, 90, 90)) is None  # none there
    with pytest.raises(PerceptionError, match="needs the detector and SAM weights"):
        OpenVocabularySegmenter.from_weights(None, None)


def test_bench_perception_json(capsys):
    import json

    from delta_bt.cli import main

    assert main(["bench", "perception", "--seeds", "1", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert set(result["depth"]) == {"raw", "sgbm", "completion", "sim_learned_stereo"}
    assert set(result["segmentation"]) == {"oracle", "sim_open_vocab", "classical"}
    for row in result["segmentation"].values():
        assert {"mask_iou_median", "missed_detection_rate"} <= set(row)
    assert result["segmentation"]["oracle"]["mask_iou_median"] == 1.0
    assert result["pose_default_stack"]["segmenter"] == "sim_open_vocab"
    assert {"trans_err_mm_median", "rot_err_deg_median", "add_s_mm_median", "ms_per_estimate_median"} <= set(
        result["pose"]["default"])
    raw, learned = result["depth"]["raw"], result["depth"]["sim_learned_stereo"]
    assert raw["transparent_err_mm_median"] > 5 * learned["transparent_err_mm_median"]


def test_a_detection_lies_in_a_region_of_interest_when_most_of_it_does():
    mask = np.zeros((20, 20), bool)
    mask[5:10, 5:8] = True  # 15 px: columns 5-7, rows 5-9
    assert in_roi(mask, None)
    assert in_roi(mask, (5, 5, 7, 10))  # 10 of 15 px
    assert not in_roi(mask, (7, 5, 20, 20))  # 5 of 15 px


def test_the_expected_box_covers_the_object_moved_by_the_radius():
    sim, camera, frame, target = view_of("chemical_lab", "cylinder")
    model, T = target.model, target.T_world_object
    seen = oracle_mask(sim, camera, "cylinder")
    rows, cols = np.nonzero(seen)
    u0, v0, u1, v1 = expected_box(model, T, 0.0, frame.K, frame.T_base_left, seen.shape)
    assert u0 <= cols.min() and cols.max() < u1 and v0 <= rows.min() and rows.max() < v1
    assert u1 - u0 < np.ptp(cols) + 6 and v1 - v0 < np.ptp(rows) + 6  # and hardly more
    wide = expected_box(model, T, 0.05, frame.K, frame.T_base_left, seen.shape)
    assert wide[0] < u0 and wide[2] > u1  # 5 cm either way across the view: wider on both sides


def test_what_is_seen_through_a_glass_of_dyed_liquid_takes_the_liquids_hue():
    from delta_bt.perception.colour_cue import colour_share, prompt_colours
    from delta_bt.world.liquids import load_color_table

    sim, camera, frame, beaker = view_of("chemical_lab", "blue_beaker")
    colours = load_color_table().colors
    mask = oracle_mask(sim, camera, "blue_beaker")
    assert beaker.liquid.volume_ml == 80.0  # a quarter of the beaker's height
    (blue,), (red,) = prompt_colours("blue", colours), prompt_colours("red", colours)
    assert colour_share(frame.left, mask, blue) > 0.2 and colour_share(frame.left, mask, red) < 0.02
    beaker.liquid.take(beaker.liquid.volume_ml)
    assert colour_share(camera.capture().left, mask, blue) < 0.02  # emptied: the glass's own tint is no hue


def test_a_glass_half_hidden_behind_another_is_found_by_the_colour_its_prompt_names():
    """The lab at seed 0 from its location's view: the red cup stands behind the blue beaker, the
    two one transparent region in the image; "red cup" is the glass whose liquid shows red."""
    from delta_bt.bt.views import view_pose

    scene = load_scene(SCENES / "chemical_lab.yaml", 0)
    sim = KinematicSimulator(scene)
    sim.state.q = ToolIK(sim.robot).solve(view_pose(sim.robot, scene.locations["lab_area"]), sim.robot.named("home"))
    camera = SimCamera(sim)
    segmenter = make_segmenter("sim_open_vocab", fixtures=tuple(scene.fixtures.values()))
    segmenter.errors = type(segmenter.errors)(**{**vars(segmenter.errors), "miss_transparent": 0.0, "confusion": 0.0})
    depth, pose = make_depth_estimator("sim_learned_stereo"), make_pose_estimator("default")
    cup, beaker = sim.object("red_cup"), sim.object("blue_beaker")
    found = look_for(camera, "red_cup", DATABASE[cup.type], depth, segmenter, pose, support_z=0.0)
    both = cv2.dilate((oracle_mask(sim, camera, "blue_beaker")).astype(np.uint8), np.ones((5, 5), np.uint8))
    assert (both.astype(bool) & oracle_mask(sim, camera, "red_cup")).any()  # they touch in the image
    assert found.found and np.linalg.norm(found.pose[:2, 3] - cup.T_world_object[:2, 3]) < 0.015
    assert np.linalg.norm(beaker.T_world_object[:2, 3] - cup.T_world_object[:2, 3]) > 0.1


def test_an_opaque_object_without_depth_is_found_by_its_colour_and_placed_by_its_outline():
    # what the hand holds can hide the whole scene from the right camera: the left image shows the
    # juice bottle, stereo gives none of it depth
    from delta_bt.perception.pose import MeshPoseEstimator
    from delta_bt.perception.sim_open_vocab import SimOpenVocabSegmenter

    sim, camera, frame, target = view_of("grocery_stocking", "juice_bottle", 0)
    fixtures = tuple(sim.scene.fixtures.values())
    none = np.full(frame.left.shape[:2], np.nan)
    segmenter = SimOpenVocabSegmenter(fixtures=fixtures, seed=0, errors=dataclasses.replace(
        SimOpenVocabSegmenter(fixtures=fixtures).errors, miss_opaque=0.0, confusion=0.0), image_proposals=True)
    mask = segmenter.mask(frame, none, "juice_bottle", DATABASE["juice_bottle"])
    truth = oracle_mask(sim, camera, "juice_bottle")
    assert mask is not None and (mask & truth).sum() / (mask | truth).sum() > 0.8
    assert SimOpenVocabSegmenter(fixtures=fixtures, seed=0).mask(frame, none, "juice_bottle",
                                                                 DATABASE["juice_bottle"]) is None  # off by default
    assert segmenter.mask(frame, none, "cola_bottle", DATABASE["cola_bottle"], roi=(0, 0, 40, 40)) is None
    support = sim.scene.locations[target.location].surface_z
    placed = MeshPoseEstimator(fixtures=fixtures).estimate(DATABASE["juice_bottle"], np.zeros((0, 3)),
                                                           frame.T_base_left, support, none, frame.K, mask)
    assert placed.ok and np.linalg.norm(placed.T_base_object[:2, 3] - target.T_world_object[:2, 3]) < 0.006
