"""Analytic leg kinematics of the A1, vectorised over legs.

Foot positions are in each leg's hip frame: origin at the hip (abduction)
joint, axes parallel to the base's.  Joint angles follow the URDF's signs:
abduction about +x, upper and lower about +y, knee angle negative.
"""

from __future__ import annotations

import math

import numpy as np

from envs import portable_math
from envs.a1 import ABDUCTION_OFFSET, LEG_SIDE, LOWER_LENGTH, UPPER_LENGTH

_MIN_REACH = 0.05  # keep the knee from folding completely
_MAX_REACH = UPPER_LENGTH + LOWER_LENGTH - 1e-4


def forward_kinematics(angles: np.ndarray, side: np.ndarray = LEG_SIDE) -> np.ndarray:
    """Foot positions, shape (legs, 3), from joint angles of shape (legs, 3)."""
    angles = np.asarray(angles, dtype=np.float64).reshape(-1, 3)
    q0, q1, q2 = angles[:, 0], angles[:, 1], angles[:, 2]
    # The leg in its own (x, z) plane, then the plane rotated about x by the abduction.
    x = -UPPER_LENGTH * portable_math.sin(q1) - LOWER_LENGTH * portable_math.sin(q1 + q2)
    z_plane = -UPPER_LENGTH * portable_math.cos(q1) - LOWER_LENGTH * portable_math.cos(q1 + q2)
    y_plane = side * ABDUCTION_OFFSET
    y = y_plane * portable_math.cos(q0) - z_plane * portable_math.sin(q0)
    z = y_plane * portable_math.sin(q0) + z_plane * portable_math.cos(q0)
    return np.stack([x, y, z], axis=1)


def inverse_kinematics(feet: np.ndarray, side: np.ndarray = LEG_SIDE) -> np.ndarray:
    """Joint angles, shape (legs, 3), that put the feet at ``feet`` (legs, 3).

    Unreachable targets are clamped to the nearest reachable leg length, so
    the result is always finite.  (A loop over legs with ``math``: for four
    legs this is several times faster than NumPy's per-call overhead.)
    """
    feet = np.asarray(feet, dtype=np.float64).reshape(-1, 3)
    angles = np.empty_like(feet)
    for leg, ((x, y, z), leg_side) in enumerate(zip(feet.tolist(), np.asarray(side, dtype=np.float64).ravel().tolist())):
        # Length of the leg in its plane: hip-to-foot distance without the abduction offset.
        reach = math.sqrt(max(x * x + y * y + z * z - ABDUCTION_OFFSET**2, 0.0))
        reach = min(max(reach, _MIN_REACH), _MAX_REACH)
        cos_knee = (reach * reach - UPPER_LENGTH**2 - LOWER_LENGTH**2) / (2 * UPPER_LENGTH * LOWER_LENGTH)
        knee = -math.acos(min(max(cos_knee, -1.0), 1.0))
        # With equal link lengths the foot lies along the bisector of the knee angle.
        upper = math.asin(min(max(-x / reach, -1.0), 1.0)) - knee / 2
        z_plane = -reach * math.cos(upper + knee / 2)
        abduction = math.atan2(z, y) - math.atan2(z_plane, leg_side * ABDUCTION_OFFSET)
        abduction = (abduction + math.pi) % (2 * math.pi) - math.pi
        angles[leg] = (abduction, upper, knee)
    return angles
