"""The observation layout, in one place.  Saved with every policy as ``OBSERVATION_VERSION``.

Index  Size  Content
0      12    joint angles (rad), FR FL RR RL x (hip, upper, lower)
12     12    joint velocities (rad/s), same order
24     1     base roll (rad)
25     1     base pitch (rad)
26     1     roll rate (rad/s, body frame)
27     1     pitch rate (rad/s, body frame)
28     1     yaw rate (rad/s, body frame)
29     8     trajectory-generator phases: cos, sin for FR, FL, RR, RL
37     3     base linear velocity in the body frame (m/s), averaged over the last action
40     3     command: forward velocity, lateral velocity, yaw rate (1, 0, 0 = walk forward)

The first ``PROPRIOCEPTIVE_SIZE`` = 29 values feed the policy's GRU.
"""

from __future__ import annotations

OBSERVATION_VERSION = "a1-pmtg-obs-v1"

OBSERVATION_FIELDS = (
    ("joint_angles", 12),
    ("joint_velocities", 12),
    ("roll", 1),
    ("pitch", 1),
    ("roll_rate", 1),
    ("pitch_rate", 1),
    ("yaw_rate", 1),
    ("phase", 8),
    ("base_velocity", 3),
    ("command", 3),
)


def _slices() -> dict[str, slice]:
    start, slices = 0, {}
    for name, size in OBSERVATION_FIELDS:
        slices[name] = slice(start, start + size)
        start += size
    return slices


OBSERVATION_SLICES = _slices()
OBSERVATION_SIZE = sum(size for _, size in OBSERVATION_FIELDS)
PROPRIOCEPTIVE_SIZE = OBSERVATION_SLICES["yaw_rate"].stop
ACTION_SIZE = 16
FORWARD_COMMAND = (1.0, 0.0, 0.0)
