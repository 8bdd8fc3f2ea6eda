"""Unitree A1 constants, in one place.

Numbers from ``pybullet_data/a1/a1.urdf`` unless noted.  Leg order is FR, FL,
RR, RL; each leg's joints are (hip abduction, upper, lower).  PyBullet's base
frame is the trunk's centre of mass, so hip offsets are measured from there.
"""

from __future__ import annotations

import numpy as np

URDF_PATH = "a1/a1.urdf"  # relative to pybullet_data.getDataPath()
LEG_NAMES = ("FR", "FL", "RR", "RL")
JOINT_NAMES = tuple(f"{leg}_{part}_joint" for leg in LEG_NAMES for part in ("hip", "upper", "lower"))
TOE_LINK_NAMES = tuple(f"{leg}_toe" for leg in LEG_NAMES)
NUM_LEGS = 4
NUM_JOINTS = 12

# Geometry.
TRUNK_COM = np.array([0.012731, 0.002186, 0.000515])  # in the trunk link frame
HIP_POSITIONS_IN_TRUNK = np.array(
    [[0.183, -0.047, 0.0], [0.183, 0.047, 0.0], [-0.183, -0.047, 0.0], [-0.183, 0.047, 0.0]]
)
HIP_OFFSETS = HIP_POSITIONS_IN_TRUNK - TRUNK_COM  # (4, 3): hip joints from the base COM
ABDUCTION_OFFSET = 0.08505  # hip joint to upper joint, along y
UPPER_LENGTH = 0.2
LOWER_LENGTH = 0.2
LEG_SIDE = np.array([-1.0, 1.0, -1.0, 1.0])  # -1 right legs, +1 left legs

# Joint limits (rad), per joint kind.
JOINT_LOWER = np.tile([-0.802851455917, -1.0471975512, -2.69653369433], NUM_LEGS)
JOINT_UPPER = np.tile([0.802851455917, 4.18879020479, -0.916297857297], NUM_LEGS)

# PD control.
KP = np.tile([100.0, 200.0, 200.0], NUM_LEGS)
KD = np.full(NUM_JOINTS, 1.0)
MAX_TORQUE = 33.5  # Nm

# Contact.
FOOT_FRICTION = 0.7  # PyBullet multiplies the two bodies' coefficients
TERRAIN_FRICTION = 1.0

# Timing.
PHYSICS_HZ = 240
POLICY_HZ = 60
PHYSICS_STEPS_PER_ACTION = PHYSICS_HZ // POLICY_HZ
EPISODE_SECONDS = 7
EPISODE_STEPS = EPISODE_SECONDS * POLICY_HZ  # 420 actions

# Stance: the nominal foot position under each hip (hip frame), metres.
STANCE_HEIGHT = -0.25
# A foot touches the ground 0.02 m below its toe frame: the toe sphere (0.01 m)
# plus PyBullet's contact margin, as getClosestPoints measures it.
FOOT_CONTACT_RADIUS = 0.02
SPAWN_CLEARANCE = 0.02  # feet start this far above the highest terrain under the robot
SPAWN_FOOTPRINT = (0.35, 0.25)  # half-extents (x, y) of the area the robot stands on
