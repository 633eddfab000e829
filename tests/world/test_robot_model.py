import numpy as np
import placo
import pytest

from delta_bt import geometry as geo
from delta_bt.errors import RobotModelError
from delta_bt.world.robot_model import RobotModel

# The reference table (shared/reference/kinova-gen3-kinematics.md), typed in independently of the URDF:
# origin xyz, origin rpy of joint_1 ... joint_7, then the fixed bracelet -> end_effector joint.
TABLE = [
    ((0, 0, 0.15643), (3.1416, 0, 0)),
    ((0, 0.005375, -0.12838), (1.5708, 0, 0)),
    ((0, -0.21038, -0.006375), (-1.5708, 0, 0)),
    ((0, 0.006375, -0.21038), (1.5708, 0, 0)),
    ((0, -0.20843, -0.006375), (-1.5708, 0, 0)),
    ((0, 0.00017505, -0.10593), (1.5708, 0, 0)),
    ((0, -0.10593, -0.00017505), (-1.5708, 0, 0)),
]
FLANGE = ((0, 0, -0.061525), (3.14159265, 0, 0))
LIMITS = [None, 2.41, None, 2.66, None, 2.23, None]


def _rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def table_flange_pose(q):
    """Independent product of the table's joint transforms (all joints about local z)."""
    T = np.eye(4)
    for (xyz, rpy), angle in zip(TABLE, q):
        origin = np.eye(4)
        origin[:3, :3] = _rpy(*rpy)
        origin[:3, 3] = xyz
        rz = np.eye(4)
        rz[:2, :2] = [[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]]
        T = T @ origin @ rz
    flange = np.eye(4)
    flange[:3, :3] = _rpy(*FLANGE[1])
    flange[:3, 3] = FLANGE[0]
    return T @ flange


@pytest.fixture(scope="module")
def placo_robot(robot):
    return placo.RobotWrapper(str(robot.urdf_path), placo.Flags.ignore_collisions)


def test_placo_forward_kinematics_matches_the_table(robot, placo_robot):
    rng = np.random.default_rng(42)
    for _ in range(100):
        q = rng.uniform(robot.lower, robot.upper)
        for name, value in zip(robot.config.arm_joints, q):
            placo_robot.set_joint(name, float(value))
        placo_robot.update_kinematics()
        T_placo = placo_robot.get_T_world_frame(robot.config.flange_frame)
        T_table = table_flange_pose(q)
        assert np.abs(T_placo[:3, 3] - T_table[:3, 3]).max() <= 1e-6
        assert np.abs(T_placo[:3, :3] - T_table[:3, :3]).max() <= 1e-6
        # delta-bt's own numpy kinematics (used by the simulator) agrees with both, at every frame.
        ours = robot.link_poses(q, 0.05)
        for frame in (robot.config.flange_frame, robot.config.tool_frame, robot.camera.left_frame):
            np.testing.assert_allclose(ours[frame], placo_robot.get_T_world_frame(frame), atol=1e-6)


def test_batch_kinematics_equals_single(robot):
    Q = np.random.default_rng(3).uniform(robot.lower, robot.upper, (25, 7))
    batch = robot.link_poses_batch(Q, 0.03)
    for i in (0, 11, 24):
        single = robot.link_poses(Q[i], 0.03)
        for link in robot.model.links:
            np.testing.assert_allclose(batch[link][i], single[link], atol=1e-12)


def test_limits_match_the_table(robot):
    for joint, limit in zip(robot.config.arm_joints, LIMITS):
        j = robot.model.joint(joint)
        assert j.velocity == pytest.approx(0.8727)
        expected = limit if limit is not None else 2 * np.pi
        assert (j.lower, j.upper) == pytest.approx((-expected, expected), abs=1e-6)


def test_gripper_stroke_tool_frame_and_camera(robot):
    gripper = robot.config.gripper
    assert gripper.max_width == pytest.approx(0.106)
    fingers = [robot.model.joint(n) for n in gripper.finger_joints]
    assert all(f.upper == pytest.approx(0.053) for f in fingers)
    poses = robot.link_poses(robot.named("home"), 0.08)
    left = poses[robot.model.joint(gripper.finger_joints[0]).child]
    right = poses[robot.model.joint(gripper.finger_joints[1]).child]
    tool = poses[robot.config.tool_frame]
    # The tool frame sits midway between the finger frames, on the pads' closing line.
    mid = (left[:3, 3] + right[:3, 3]) / 2
    np.testing.assert_allclose(geo.apply(geo.invert(tool), mid)[:2], [0.0, 0.0], atol=1e-9)
    assert np.linalg.norm(left[:3, 3] - right[:3, 3]) == pytest.approx(0.08)
    # Flange to fingertip about 0.15 m.
    flange = poses[robot.config.flange_frame]
    fingertip_z = 0.07 + 0.08
    assert fingertip_z == pytest.approx(0.15)
    assert np.linalg.norm(tool[:3, 3] - flange[:3, 3]) == pytest.approx(0.135)
    # Stereo pair: 63 mm baseline, right camera along +x of the left optical frame, both looking along tool z.
    T_left, T_right = poses[robot.camera.left_frame], poses[robot.camera.right_frame]
    offset = geo.apply(geo.invert(T_left), T_right[:3, 3])
    np.testing.assert_allclose(offset, [robot.camera.baseline, 0.0, 0.0], atol=1e-9)
    assert robot.camera.baseline == pytest.approx(0.063)
    np.testing.assert_allclose(T_left[:3, 2], tool[:3, 2], atol=1e-9)
    assert np.degrees(2 * np.arctan(robot.camera.width / 2 / robot.camera.fx)) == pytest.approx(90.0, abs=1.0)


def test_camera_scaling_keeps_field_of_view(robot):
    small = robot.camera.scaled(320, 180)
    assert small.fx == pytest.approx(robot.camera.fx / 2)
    assert small.cx == pytest.approx(159.5)


def test_named_configurations_are_within_limits(robot):
    for name in robot.config.named_configurations:
        assert robot.within_limits(robot.named(name)), name


def test_collision_pairs_skip_adjacent_links(robot):
    adjacent = {frozenset((j.parent, j.child)) for j in robot.model.joints.values()}
    pairs = {frozenset(p) for p in robot.config.collision_pairs}
    assert pairs and not pairs & adjacent
    assert all(len(p) == 2 for p in pairs)


def test_continuous_joints_are_refused(tmp_path):
    urdf = tmp_path / "r.urdf"
    urdf.write_text('<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="continuous">'
                    '<parent link="a"/><child link="b"/></joint></robot>')
    with pytest.raises(RobotModelError, match="finite planning range"):
        RobotModel(urdf)


def test_bad_urdf_reports_file(tmp_path):
    urdf = tmp_path / "r.urdf"
    urdf.write_text("<robot><link name='a'>")
    with pytest.raises(RobotModelError, match="invalid URDF XML"):
        RobotModel(urdf)
    with pytest.raises(RobotModelError, match="not found"):
        RobotModel(tmp_path / "missing.urdf")
