"""``delta-bt bench perception``: depth and 6D pose accuracy over seeded views of the three scenes.

Each view looks at one object from an oblique pose (0.3 m back, 0.25 m up) in a seeded variation
of its scene, rendered by the simulated stereo camera. Depth errors are against the renderer's
true surface depth on the pixels of transparent and of opaque objects. Pose errors use the
oracle masks and the ``sim_learned_stereo`` depth (the default stack's stand-in for
FoundationStereo); rotation error for rotationally symmetric objects is the axis angle; ADD-S is
the mean distance of the model's points to the closest point of the model at the estimate.
Estimates below LookFor's confidence threshold count as failures (they are reported, not used).
"""

from __future__ import annotations

import time

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from delta_bt import config
from delta_bt import geometry as geo
from delta_bt.eval.bench_motion import look_at
from delta_bt.motion.ik import IKError, ToolIK
from delta_bt.perception.cloud import depth_to_points
from delta_bt.perception.depth import make_depth_estimator
from delta_bt.perception.lookfor import MIN_CONFIDENCE
from delta_bt.perception.pose import make_pose_estimator
from delta_bt.perception.segmentation import OracleSegmenter
from delta_bt.sim.renderer import SimCamera
from delta_bt.sim.simulator import KinematicSimulator
from delta_bt.world.scene import load_scene

SCENES = ("tight_shelf", "chemical_lab", "grocery_stocking")
DEPTHS = ("raw", "sgbm", "completion", "sim_learned_stereo")
POSES = ("default", "category", "position")


def _add_s(model, T_est: np.ndarray, T_true: np.ndarray) -> float:
    dense, _ = trimesh.sample.sample_surface(model.mesh, 20000, seed=1)  # about 1.5 mm apart
    probe, _ = trimesh.sample.sample_surface(model.mesh, 1000, seed=2)
    return float(np.mean(cKDTree(geo.apply(T_est, dense)).query(geo.apply(T_true, probe))[0]))


def run(seeds: int = 4) -> dict:
    """Measure; returns the JSON-ready figures."""
    depth_err = {name: {"transparent": [], "opaque": []} for name in DEPTHS}
    pose_rows = {name: {"t": [], "r": [], "adds": [], "ms": [], "failures": 0} for name in POSES}
    estimators = {name: make_pose_estimator(name) for name in POSES}
    views = 0
    for scene_name in SCENES:
        for seed in range(seeds):
            scene = load_scene(config.CONFIG_ROOT / "scenes" / f"{scene_name}.yaml", seed)
            sim = KinematicSimulator(scene)
            ik = ToolIK(sim.robot)
            camera = SimCamera(sim, seed=seed)
            segmenter = OracleSegmenter(list(sim.objects))
            for name, obj in scene.objects.items():
                lo, hi = obj.model.spec.grasp_band
                point = obj.T_world_object[:3, 3] + [0.0, 0.0, (lo + hi) / 2]
                try:
                    sim.state.q = ik.solve(look_at(point + [-0.3, 0.0, 0.25], point), sim.robot.named("home"))
                except IKError:
                    continue
                frame = camera.capture()
                truth = camera.last_left
                views += 1
                glass, opaque = truth.transparent, (truth.instance >= 0) & ~truth.transparent
                learned = None
                for depth_name in DEPTHS:
                    depth = make_depth_estimator(depth_name).estimate(frame, glass, truth) if depth_name != "raw" \
                        else frame.depth
                    err = np.abs(depth - truth.true_depth) * 1e3
                    for kind, pixels in (("transparent", glass), ("opaque", opaque)):
                        if pixels.any() and np.isfinite(err[pixels]).any():
                            depth_err[depth_name][kind].append(float(np.nanmedian(err[pixels])))
                    if depth_name == "sim_learned_stereo":
                        learned = depth
                mask = segmenter.mask(frame, learned, name, obj.model, truth)
                if mask is None:
                    continue
                points = depth_to_points(learned, frame.K, frame.T_base_left, mask)
                for pose_name, estimator in estimators.items():
                    t0 = time.perf_counter()
                    estimate = estimator.estimate(obj.model, points, frame.T_base_left, depth=learned, K=frame.K)
                    row = pose_rows[pose_name]
                    row["ms"].append((time.perf_counter() - t0) * 1e3)
                    if not estimate.ok or estimate.confidence < MIN_CONFIDENCE:
                        row["failures"] += 1  # reported as not found (LookFor's rule), not used
                        continue
                    T, T_true = estimate.T_base_object, obj.T_world_object
                    row["t"].append(float(np.linalg.norm(T[:3, 3] - T_true[:3, 3])) * 1e3)
                    if obj.model.rotationally_symmetric:
                        angle = np.arccos(np.clip(T[:3, 2] @ T_true[:3, 2], -1.0, 1.0))
                    else:
                        angle = geo.rotation_angle(T[:3, :3], T_true[:3, :3])
                    row["r"].append(float(np.degrees(angle)))
                    row["adds"].append(_add_s(obj.model, T, T_true) * 1e3)

    def med(values):
        return round(float(np.median(values)), 3) if values else None

    def p90(values):
        return round(float(np.percentile(values, 90)), 3) if values else None

    result = {"views": views, "depth": {}, "pose": {}}
    for name, errs in depth_err.items():
        result["depth"][name] = {"transparent_err_mm_median": med(errs["transparent"]),
                                 "opaque_err_mm_median": med(errs["opaque"])}
    for name, row in pose_rows.items():
        result["pose"][name] = {"trans_err_mm_median": med(row["t"]), "trans_err_mm_p90": p90(row["t"]),
                                "rot_err_deg_median": med(row["r"]), "rot_err_deg_p90": p90(row["r"]),
                                "add_s_mm_median": med(row["adds"]), "ms_per_estimate_median": med(row["ms"]),
                                "failures": row["failures"]}
    return result


def report(result: dict) -> str:
    """The figures as text, one line each."""
    lines: list[str] = []
    lines.append(f"{result['views']} seeded views of the three scenes")
    for name, row in result["depth"].items():
        lines.append(f"depth {name:<19} median error: transparent {row['transparent_err_mm_median']} mm, "
                     f"opaque {row['opaque_err_mm_median']} mm")
    for name, row in result["pose"].items():
        lines.append(f"pose {name:<9} translation {row['trans_err_mm_median']} mm (p90 {row['trans_err_mm_p90']}), "
                     f"rotation {row['rot_err_deg_median']} deg (p90 {row['rot_err_deg_p90']}), ADD-S "
                     f"{row['add_s_mm_median']} mm, {row['ms_per_estimate_median']} ms per estimate, "
                     f"{row['failures']} not found")
    return "\n".join(lines) + "\n"
