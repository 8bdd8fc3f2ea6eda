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
40     1     command: forward speed (1 = walk forward)
41     2     target direction in the base's heading frame: (cos, sin) of
             (target heading - base yaw); (1, 0) = facing the way to go,
             (cos e, -sin e) for a heading error e = yaw - target heading

The first ``PROPRIOCEPTIVE_SIZE`` = 29 values feed the policy's GRU.

Versions: ``a1-pmtg-obs-v1`` had the command (1, 0, 0) (forward speed,
lateral speed, yaw rate) in 40-42, always that value, so the policy could not
see its heading.  ``a1-pmtg-obs-v2`` keeps 40 and puts the target direction
in 41-42; ``policies.migrate`` turns a v1 policy into a v2 one that acts as
before (zero weights on 41-42).
"""

from __future__ import annotations

import math

OBSERVATION_VERSION = "a1-pmtg-obs-v2"
PREVIOUS_OBSERVATION_VERSIONS = ("a1-pmtg-obs-v1",)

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
    ("command", 1),
    ("target_direction", 2),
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
FORWARD_COMMAND = (1.0,)
# Inputs given to the network as they are, not normalised: the command and
# the target direction are unit-scale already, and the command is constant,
# so normalising would zero it (it is the bias-free network's bias input).
PASS_THROUGH = slice(OBSERVATION_SLICES["command"].start, OBSERVATION_SLICES["target_direction"].stop)


def wrap_angle(angle: float) -> float:
    """``angle`` (rad) wrapped to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def target_direction(yaw: float, target_heading: float) -> tuple[float, float]:
    """The unit vector towards ``target_heading`` in the frame of a base with ``yaw`` (rad, world frame)."""
    relative = target_heading - yaw
    return math.cos(relative), math.sin(relative)
