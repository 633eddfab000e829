import numpy as np
import pytest

from delta_bt import geometry as geo
from delta_bt.types import JointTrajectory, Pose


def test_pose_is_frozen_and_read_only():
    pose = Pose.from_matrix(geo.transform(geo.rot_z(0.5), [1.0, 2.0, 3.0]))
    with pytest.raises(ValueError):
        pose.position[0] = 5.0
    with pytest.raises(AttributeError):
        pose.position = np.zeros(3)
    np.testing.assert_allclose(pose.matrix, geo.transform(geo.rot_z(0.5), [1.0, 2.0, 3.0]), atol=1e-12)
    assert pose == Pose.from_matrix(pose.matrix)
    assert pose.to_dict()["rpy"][2] == pytest.approx(0.5)


def test_pose_normalises_quaternion_sign():
    a = Pose([0, 0, 0], [-1.0, 0.0, 0.0, 0.0])
    assert a.quat_wxyz[0] == 1.0
    with pytest.raises(ValueError):
        Pose([0, 0, 0], [0, 0, 0, 0])


def test_joint_trajectory_validation():
    traj = JointTrajectory([0.0, 1.0], np.zeros((2, 7)))
    assert traj.duration == 1.0 and traj.dof == 7
    with pytest.raises(ValueError, match="strictly increasing"):
        JointTrajectory([0.0, 0.0], np.zeros((2, 7)))
    with pytest.raises(ValueError, match=r"positions \(N, dof\)"):
        JointTrajectory([0.0, 1.0, 2.0], np.zeros((2, 7)))
    with pytest.raises(ValueError, match="two samples"):
        JointTrajectory([0.0], np.zeros((1, 7)))
