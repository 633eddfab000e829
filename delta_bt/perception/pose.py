"""Novel-object 6D pose estimation from a mesh, depth and a mask (FoundationPose's role).

``MeshPoseEstimator`` (the default):

1. Multi-hypothesis initialisation: the object stands on the support below its points (upright),
   its axis behind the visible points along the view; for rotationally symmetric objects (whose
   yaw is unobservable) at three depths (0.3, 0.7, 1.0 radius), otherwise at ``yaw_hypotheses``
   yaws.
2. Robust point-to-plane ICP (Huber-weighted, trimmed) of the observed points against the mesh
   surface samples that face the camera, refining all six degrees of freedom.
3. Render-and-compare scoring by projection: inlier share of the observed points near the model
   surface, minus the share of model points that project where the depth image shows something
   farther behind them (space the model would occupy but the camera sees through).
4. The best-scoring hypothesis wins; its score is the confidence.

``track`` refines from a previous pose (one hypothesis). Baselines for the evaluation:
``category`` (YODO-like: a category-mean cylinder of the class's typical size, no instance
mesh) and ``position`` (centroid only, upright and yaw 0 assumed: the paper's ablation 2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from delta_bt import geometry as geo
from delta_bt.errors import UnknownNameError
from delta_bt.perception.footprint import rim_radii, standing_on_foot
from delta_bt.world.objects import ObjectModel

#: Largest ICP update per iteration (rad, m), about the matched points' centre.
MAX_ROTATION_STEP = np.radians(10.0)
MAX_TRANSLATION_STEP = 0.02
#: A pixel whose depth is this much (m) nearer than the nearest of the object's own (2nd percentile
#: of its mask's) shows something in front of it, which may hide part of it: a shelf board across
#: a bottle's top, a neighbour, the gripper.
OCCLUDER_GAP = 0.03


@dataclass(frozen=True)
class PoseEstimate:
    """``T_base_object`` with a confidence in [0, 1], or a failure reason."""

    T_base_object: np.ndarray | None
    confidence: float
    reason: str = ""

    @property
    def ok(self) -> bool:
        """Whether a pose was found."""
        return self.T_base_object is not None


def _samples(model: ObjectModel, count: int = 3000) -> tuple[np.ndarray, np.ndarray]:
    points, faces = trimesh.sample.sample_surface(model.mesh, count, seed=0)
    return np.asarray(points), model.mesh.face_normals[faces]


class MeshPoseEstimator:
    """Pose from an instance mesh (see the module docstring).

    Args:
        yaw_hypotheses: yaws tried for objects without rotational symmetry.
        iterations: ICP iterations per hypothesis.
        inlier_distance: distance (m) under which an observed point counts as on the model.
        fixtures: the known environment: an object placed by its outline alone (no depth) is not
            compared with the image where a known fixture hides it (a shelf's board across its top).
    """

    name = "mesh"

    def __init__(self, yaw_hypotheses: int = 8, iterations: int = 25, inlier_distance: float = 0.004,
                 max_points: int = 1500, seed: int = 0, fixtures: tuple = ()) -> None:
        self.fixtures = tuple(fixtures)
        self.yaw_hypotheses = yaw_hypotheses
        self.iterations = iterations
        self.inlier_distance = inlier_distance
        self.max_points = max_points
        self.rng = np.random.default_rng(seed)
        self._cache: dict[str, tuple[np.ndarray, np.ndarray, cKDTree]] = {}

    def _model(self, model: ObjectModel):
        if model.name not in self._cache:
            points, normals = _samples(model)
            self._cache[model.name] = (points, normals, cKDTree(points))
        return self._cache[model.name]

    def estimate(self, model: ObjectModel, points: np.ndarray, T_base_cam: np.ndarray, support_z: float | None = None,
                 depth: np.ndarray | None = None, K: np.ndarray | None = None,
                 mask: np.ndarray | None = None, hidden: np.ndarray | None = None) -> PoseEstimate:
        """Estimate from observed base-frame ``points`` of the object (its mask's depth). With its
        ``mask`` (and ``K``), the pose is then aligned to the mask's silhouette
        (:func:`align_silhouette`): the outline is more certain than a learned stereo network's depth,
        whose errors come in patches a few millimetres deep (and on glass mix in the background); the
        confidence is then the silhouettes' overlap (for an opaque object, also the depth's), outside
        the ``hidden`` pixels, where the object may stand behind something the robot knows (what it
        holds), and the pixels that show a surface well in front of it (:data:`OCCLUDER_GAP`): a
        pixel without depth is not hidden (stereo finds no match near the camera's minimum
        range, or where the right camera cannot see). With a known ``support_z`` the object stands on
        it (:func:`standing`)."""
        outline_only = mask is not None and K is not None and support_z is not None
        if len(points) < 30 and not outline_only:
            return PoseEstimate(None, 0.0, f"only {len(points)} depth points on the object (need 30)")
        if len(points) < 30:  # pixels without depth (glass; the scene hidden from the right camera by
            # what the hand holds): the outline alone places it on its known support
            return self._outlined(model, PoseEstimate(geo.transform(t=(0.0, 0.0, support_z)), 0.0), mask, K,
                                  T_base_cam, support_z, depth, hidden, with_start=False)
        if len(points) > self.max_points:
            points = points[self.rng.choice(len(points), self.max_points, replace=False)]
        base_z = float(np.percentile(points[:, 2], 1)) if support_z is None else support_z
        view = points.mean(axis=0) - T_base_cam[:3, 3]
        view[2] = 0.0
        view /= max(np.linalg.norm(view), 1e-9)
        radius = model.outer_radius_at(np.clip(points[:, 2] - base_z, 0.0, model.height))
        r = float(np.median(radius))
        if model.rotationally_symmetric:  # yaw is unobservable: vary how deep the axis lies instead
            hypotheses = [(0.0, k * r) for k in (0.3, 0.7, 1.0)]
        else:
            hypotheses = [(yaw, 0.7 * r) for yaw in np.linspace(0.0, 2 * np.pi, self.yaw_hypotheses, endpoint=False)]
        best = PoseEstimate(None, -np.inf, "no hypothesis converged")
        for yaw, depth_offset in hypotheses:
            centre = points[:, :2].mean(axis=0) + view[:2] * depth_offset
            T0 = geo.transform(geo.rot_z(yaw), (centre[0], centre[1], base_z))
            T = self._icp(model, points, T0, T_base_cam)
            score = self._score(model, points, T, T_base_cam, depth, K)
            if score > best.confidence:
                best = PoseEstimate(T, score)
        if best.T_base_object is None:
            return best
        if support_z is not None:
            best = PoseEstimate(standing(best.T_base_object, support_z), best.confidence)
        if mask is not None and K is not None:
            return self._outlined(model, best, mask, K, T_base_cam, support_z, depth, hidden)
        return PoseEstimate(best.T_base_object, float(np.clip(best.confidence, 0.0, 1.0)))

    def _outlined(self, model: ObjectModel, best: PoseEstimate, mask: np.ndarray, K: np.ndarray,
                  T_base_cam: np.ndarray, support_z: float | None, depth: np.ndarray | None,
                  hidden: np.ndarray | None, with_start: bool = True) -> PoseEstimate:
        """``best`` (the depth's estimate, a start when ``with_start``) aligned to the mask's silhouette
        from it and from where the mask's foot (or top) meets the support (:func:`align_silhouette`)."""
        own = hidden
        hidden = with_occluders(hidden, depth, mask)
        starts = [best.T_base_object] if with_start else []
        if support_z is not None:  # where the mask's foot meets the support: a start independent of depth
            foot_r, top_r = rim_radii(model)
            # from its foot (or its top, when something hides the foot), and from its top where the
            # image shows it and the robot's own pixels lie below it: the mask may then hold the
            # object's upper part only
            ways = (None, True) if not mask[0].any() and _own_below(own, mask) else (None,)
            for way in ways:
                foot = standing_on_foot(mask, K, T_base_cam, support_z, foot_r, model.height, hidden, top_r,
                                        from_top=way)
                if foot is not None:
                    starts.append(geo.transform(best.T_base_object[:3, :3], foot))
        if not starts:
            return PoseEstimate(None, 0.0, "the mask's foot meets no support and it has no depth")
        if not with_start and self.fixtures:  # no depth: what a known fixture hides is not the outline's
            from delta_bt.perception.segmentation import fixture_hidden

            rows, cols = np.nonzero(mask)
            near = np.zeros(mask.shape, bool)
            near[max(rows.min() - 60, 0):rows.max() + 60, max(cols.min() - 60, 0):cols.max() + 60] = True
            axis = starts[0][:3, 3] + [0.0, 0.0, model.height / 2]
            behind = fixture_hidden(near, K, T_base_cam, axis, self.fixtures)
            hidden = behind if hidden is None else hidden | behind
        T, overlap = max((align_silhouette(self._model(model)[0], start, mask, K, T_base_cam, hidden)
                          for start in starts), key=lambda found: found[1])
        # glass: its outline decides (its depth mixes in the background); opaque: both must agree,
        # unless it has no depth to agree with
        confidence = overlap if model.transparent or not with_start else min(overlap, best.confidence + 0.2)
        return PoseEstimate(T, float(np.clip(confidence, 0.0, 1.0)))

    def track(self, model: ObjectModel, points: np.ndarray, T_previous: np.ndarray, T_base_cam: np.ndarray,
              ) -> PoseEstimate:
        """Refine the previous pose to the new points (tracking over frames)."""
        if len(points) < 30:
            return PoseEstimate(None, 0.0, f"only {len(points)} depth points on the object (need 30)")
        T = self._icp(model, points, T_previous, T_base_cam)
        return PoseEstimate(T, float(np.clip(self._score(model, points, T, T_base_cam, None, None), 0.0, 1.0)))

    def _icp(self, model: ObjectModel, points: np.ndarray, T: np.ndarray, T_base_cam: np.ndarray) -> np.ndarray:
        samples, normals, _ = self._model(model)
        T = T.copy()
        for it in range(self.iterations):
            # Model points facing the camera, in the base frame.
            world = geo.apply(T, samples)
            facing = np.einsum("ij,ij->i", normals @ T[:3, :3].T, T_base_cam[:3, 3] - world) > 0
            tree = cKDTree(world[facing])
            dist, idx = tree.query(points)
            target = world[facing][idx]
            n = (normals[facing] @ T[:3, :3].T)[idx]
            trim = dist < max(0.02 * (0.7 ** it), 3 * self.inlier_distance)
            if trim.sum() < 10:
                break
            p, q, nn = points[trim], target[trim], n[trim]
            r = np.einsum("ij,ij->i", p - q, nn)
            w = np.where(np.abs(r) < 0.003, 1.0, 0.003 / np.maximum(np.abs(r), 1e-12))  # Huber
            c = q.mean(axis=0)  # rotate about the matched points' centre: well conditioned
            A = np.hstack([np.cross(q - c, nn), nn]) * np.sqrt(w)[:, None]
            b = -r * np.sqrt(w)
            delta, *_ = np.linalg.lstsq(A, b, rcond=None)
            # Small steps: a few badly spread points must not throw the pose away.
            delta[:3] *= min(1.0, MAX_ROTATION_STEP / max(np.linalg.norm(delta[:3]), 1e-12))
            delta[3:] *= min(1.0, MAX_TRANSLATION_STEP / max(np.linalg.norm(delta[3:]), 1e-12))
            # The observed points move onto the model: the model moves by the inverse.
            R = geo.rotvec_to_matrix(delta[:3])
            D = geo.transform(R, c - R @ c + delta[3:])
            T = geo.invert(D) @ T
            if np.linalg.norm(delta) < 1e-6:
                break
        return T

    def _score(self, model: ObjectModel, points: np.ndarray, T: np.ndarray, T_base_cam: np.ndarray,
               depth: np.ndarray | None, K: np.ndarray | None) -> float:
        samples, _, tree = self._model(model)
        local = geo.apply(geo.invert(T), points)
        dist, _ = tree.query(local)
        inliers = float(np.mean(dist < self.inlier_distance))
        if depth is None or K is None:
            return inliers
        world = geo.apply(T, samples)
        cam = geo.apply(geo.invert(T_base_cam), world)
        front = cam[:, 2] > 0.05
        u = np.round(K[0, 0] * cam[front, 0] / cam[front, 2] + K[0, 2]).astype(int)
        v = np.round(K[1, 1] * cam[front, 1] / cam[front, 2] + K[1, 2]).astype(int)
        inside = (u >= 0) & (u < depth.shape[1]) & (v >= 0) & (v < depth.shape[0])
        seen = depth[v[inside], u[inside]]
        z = cam[front, 2][inside]
        valid = np.isfinite(seen)
        see_through = float(np.mean(seen[valid] > z[valid] + 0.02)) if valid.any() else 0.0
        return inliers - 0.5 * see_through


def _own_below(own: np.ndarray | None, mask: np.ndarray, rows: int = 40) -> bool:
    """Whether most of the ``rows`` pixels below ``mask``, in its columns, are the robot's ``own``."""
    if own is None or not mask.any():
        return False
    r, c = np.nonzero(mask)
    below = own[r.max() + 1:r.max() + 1 + rows, c.min():c.max() + 1]
    return below.size > 0 and float(below.mean()) > 0.5


def with_occluders(hidden: np.ndarray | None, depth: np.ndarray | None, mask: np.ndarray) -> np.ndarray | None:
    """``hidden`` and the pixels whose ``depth`` lies :data:`OCCLUDER_GAP` nearer than the object's
    ``mask`` at its nearest (2nd percentile): what stands in front of the object may hide it."""
    if depth is None or not np.isfinite(depth[mask]).any():
        return hidden
    with np.errstate(invalid="ignore"):
        nearer = depth < float(np.nanpercentile(depth[mask], 2)) - OCCLUDER_GAP
    return nearer if hidden is None else hidden | nearer


def standing(T: np.ndarray, support_z: float) -> np.ndarray:
    """``T`` standing upright on the support at height ``support_z`` (m): its yaw kept, its tilt and
    height dropped (an object on a known support stands on it; ICP's tilt and height then come
    only from depth noise)."""
    return geo.transform(geo.rot_z(geo.yaw_of(T[:3, :3])), (T[0, 3], T[1, 3], support_z))


#: The silhouette alignment's search: (step, half-width) in m of each pass over the support plane.
SILHOUETTE_PASSES = ((0.005, 0.03), (0.002, 0.006), (0.0005, 0.0015))


def silhouette(samples: np.ndarray, T: np.ndarray, K: np.ndarray, T_base_cam: np.ndarray, shape: tuple[int, int],
               box: tuple[int, int, int, int]) -> np.ndarray:
    """The model's silhouette (boolean, the crop ``box`` = top, left, bottom, right px of an image of
    ``shape``) at pose ``T``: its surface ``samples`` projected and closed over their spacing."""
    import cv2

    top, left, bottom, right = box
    cam = geo.apply(geo.invert(T_base_cam) @ T, samples)
    front = cam[:, 2] > 0.05
    u = np.round(K[0, 0] * cam[front, 0] / cam[front, 2] + K[0, 2]).astype(int) - left
    v = np.round(K[1, 1] * cam[front, 1] / cam[front, 2] + K[1, 2]).astype(int) - top
    out = np.zeros((bottom - top, right - left), np.uint8)
    inside = (u >= 0) & (u < out.shape[1]) & (v >= 0) & (v < out.shape[0])
    out[v[inside], u[inside]] = 1
    return cv2.morphologyEx(out, cv2.MORPH_CLOSE, np.ones((5, 5), np.uint8)).astype(bool)


def align_silhouette(samples: np.ndarray, T: np.ndarray, mask: np.ndarray, K: np.ndarray,
                     T_base_cam: np.ndarray, hidden: np.ndarray | None = None) -> tuple[np.ndarray, float]:
    """``T`` moved over its support plane (x, y; m) to the position whose projected silhouette best
    overlaps ``mask`` (intersection over union, outside the ``hidden`` pixels, where the object may be
    behind something the robot holds), in the passes of :data:`SILHOUETTE_PASSES`; returns (the pose,
    its overlap). On glass the image's outline of an object is more certain than its
    depth, which mixes in the background seen through it."""
    rows, cols = np.nonzero(mask)
    if len(rows) == 0:
        return T, 0.0
    margin = 40
    box = (max(0, rows.min() - margin), max(0, cols.min() - margin), min(mask.shape[0], rows.max() + margin),
           min(mask.shape[1], cols.max() + margin))
    crop = mask[box[0]:box[2], box[1]:box[3]]
    visible = np.ones_like(crop) if hidden is None else ~hidden[box[0]:box[2], box[1]:box[3]]

    def overlap(candidate: np.ndarray) -> float:
        seen = silhouette(samples, candidate, K, T_base_cam, mask.shape, box) & visible
        union = (seen | crop).sum()
        return float((seen & crop).sum() / union) if union else 0.0

    best, best_overlap = T, overlap(T)
    for step, half in SILHOUETTE_PASSES:
        centre = best.copy()
        offsets = np.arange(-half, half + step / 2, step)
        for dx in offsets:
            for dy in offsets:
                candidate = centre.copy()
                candidate[:2, 3] += (dx, dy)
                score = overlap(candidate)
                if score > best_overlap:
                    best, best_overlap = candidate, score
    return best, best_overlap


class CategoryPoseEstimator(MeshPoseEstimator):
    """YODO-like category-level baseline: a category-mean cylinder instead of the instance mesh."""

    name = "category"

    def __init__(self, catalogue: dict[str, ObjectModel], **options: object) -> None:
        super().__init__(**options)
        self.means: dict[str, ObjectModel] = {}
        from delta_bt.world.objects import ObjectSpec

        by_category: dict[str, list[ObjectModel]] = {}
        for model in catalogue.values():
            by_category.setdefault(model.spec.category, []).append(model)
        for category, members in by_category.items():
            r = float(np.mean([m.footprint_radius for m in members]))
            h = float(np.mean([m.height for m in members]))
            spec = ObjectSpec(category, "opaque", (1, 1, 1, 1), ((0, 0), (r, 0), (r, h), (0, h)), (0.0, h))
            self.means[category] = ObjectModel(f"mean_{category}", spec)

    def estimate(self, model, points, T_base_cam, support_z=None, depth=None, K=None, mask=None, hidden=None):
        return super().estimate(self.means[model.spec.category], points, T_base_cam, support_z, depth, K)


class PositionOnlyEstimator:
    """Ablation baseline: the centroid of the points, upright, yaw 0; no orientation estimate."""

    name = "position"

    def estimate(self, model: ObjectModel, points: np.ndarray, T_base_cam: np.ndarray, support_z: float | None = None,
                 depth: np.ndarray | None = None, K: np.ndarray | None = None,
                 mask: np.ndarray | None = None, hidden: np.ndarray | None = None) -> PoseEstimate:
        if len(points) < 30:
            return PoseEstimate(None, 0.0, f"only {len(points)} depth points on the object (need 30)")
        base_z = float(np.percentile(points[:, 2], 1)) if support_z is None else support_z
        c = points.mean(axis=0)
        return PoseEstimate(geo.transform(t=(c[0], c[1], base_z)), 1.0)


POSE_ESTIMATORS = ("default", "mesh", "category", "position")


def make_pose_estimator(name: str, catalogue: dict[str, ObjectModel] | None = None, **options: object):
    """``default``/``mesh``, ``category`` or ``position``."""
    if name in ("default", "mesh"):
        return MeshPoseEstimator(**options)
    if name == "category":
        from delta_bt.world.objects import load_catalogue

        return CategoryPoseEstimator(catalogue if catalogue is not None else load_catalogue(), **options)
    if name == "position":
        return PositionOnlyEstimator()
    raise UnknownNameError("pose estimator", name, list(POSE_ESTIMATORS))
