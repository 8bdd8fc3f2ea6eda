import numpy as np
import pybullet
import pybullet_data
import pytest

from envs import a1
from envs.kinematics import forward_kinematics, inverse_kinematics
from envs.pmtg import NOMINAL_FEET


@pytest.fixture(scope="module")
def robot():
    client = pybullet.connect(pybullet.DIRECT)
    body = pybullet.loadURDF(
        pybullet_data.getDataPath() + "/" + a1.URDF_PATH, [0, 0, 1], useFixedBase=True, physicsClientId=client
    )
    names = {
        pybullet.getJointInfo(body, j, physicsClientId=client)[1].decode(): j
        for j in range(pybullet.getNumJoints(body, physicsClientId=client))
    }
    links = {
        pybullet.getJointInfo(body, j, physicsClientId=client)[12].decode(): j
        for j in range(pybullet.getNumJoints(body, physicsClientId=client))
    }
    yield client, body, [names[n] for n in a1.JOINT_NAMES], [links[n] for n in a1.TOE_LINK_NAMES]
    pybullet.disconnect(client)


def pybullet_feet_in_hip_frames(robot, angles):
    """Toe positions from PyBullet's own forward kinematics, in each hip frame: (4, 3)."""
    client, body, joints, toes = robot
    for joint, angle in zip(joints, angles.ravel()):
        pybullet.resetJointState(body, joint, angle, physicsClientId=client)
    base_position, base_orientation = pybullet.getBasePositionAndOrientation(body, physicsClientId=client)
    rotation = np.array(pybullet.getMatrixFromQuaternion(base_orientation)).reshape(3, 3)
    feet = []
    for leg, toe in enumerate(toes):
        world = np.array(pybullet.getLinkState(body, toe, computeForwardKinematics=True, physicsClientId=client)[4])
        feet.append(rotation.T @ (world - base_position) - a1.HIP_OFFSETS[leg])
    return np.array(feet)


def random_angles(rng, count):
    """Joint angles within limits with each foot below its hip (the IK's branch)."""
    lower, upper = a1.JOINT_LOWER[:3], a1.JOINT_UPPER[:3]
    # Upper-leg angles in the range a walking leg uses (the IK's branch).
    upper_bound = upper.copy()
    upper_bound[1] = 1.5
    lower_bound = lower.copy()
    lower_bound[1] = -0.8
    angles = rng.uniform(lower_bound, upper_bound, size=(4 * count, 4, 3))
    below = np.all(np.abs(angles[..., 1] + angles[..., 2] / 2) < np.pi / 2 - 0.05, axis=1)
    return angles[below][:count]


def test_hip_offsets_match_pybullet(robot):
    client, body, joints, _ = robot
    for leg in range(4):
        hip_joint = joints[3 * leg]
        parent_position = pybullet.getJointInfo(body, hip_joint, physicsClientId=client)[14]
        np.testing.assert_allclose(parent_position, a1.HIP_OFFSETS[leg], atol=1e-6)


def test_forward_kinematics_matches_pybullet(robot):
    rng = np.random.default_rng(0)
    for angles in random_angles(rng, 50):
        np.testing.assert_allclose(forward_kinematics(angles), pybullet_feet_in_hip_frames(robot, angles), atol=1e-6)


def test_inverse_kinematics_recovers_pybullet_angles(robot):
    rng = np.random.default_rng(1)
    for angles in random_angles(rng, 200):
        feet = pybullet_feet_in_hip_frames(robot, angles)
        # PyBullet's link frames carry ~1e-7 m of rounding; that is ~1e-6 rad here.
        np.testing.assert_allclose(inverse_kinematics(feet), angles, atol=1e-5)


def test_inverse_kinematics_of_workspace_round_trips():
    rng = np.random.default_rng(2)
    # Foot targets the controller produces (nominal stance plus residuals and
    # lift), kept to those inside the leg's reach: the knee's joint limit
    # (-2.70 rad) keeps the foot at least 0.088 m from the upper joint.
    feet = NOMINAL_FEET + rng.uniform([-0.12, -0.1, -0.1], [0.12, 0.1, 0.2], size=(2000, 4, 3))
    # and outside the circle the abduction offset sweeps about the x axis.
    reach = np.sqrt(np.maximum(np.sum(feet**2, axis=2) - 0.08505**2, 0.0))
    radial = np.hypot(feet[..., 1], feet[..., 2])
    feet = feet[np.all((reach > 0.1) & (reach < 0.39) & (radial > 0.1) & (reach > np.abs(feet[..., 0]) + 0.01), axis=1)]
    assert len(feet) > 500
    for target in feet:
        angles = inverse_kinematics(target)
        np.testing.assert_allclose(forward_kinematics(angles), target, atol=1e-9)


def test_unreachable_targets_give_finite_nearest_pose():
    far = np.array([[0.0, -0.08505, -1.0], [0.5, 0.5, 0.5], [0.0, 0.0, 0.0], [1e3, -1e3, 1e3]])
    angles = inverse_kinematics(far)
    assert np.all(np.isfinite(angles))
    # Straight down out of reach: the leg stretches fully towards the target.
    foot = forward_kinematics(angles[:1], a1.LEG_SIDE[:1])[0]
    assert foot[2] < -0.39
    assert abs(foot[0]) < 1e-6
