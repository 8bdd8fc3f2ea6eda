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
40     3     command: forward speed (1 = walk forward), lateral speed (0),
             yaw rate (rad/s, positive = turn left): the yaw-rate command is
             the one the policy tracks, set per episode or by the heading loop

The first ``PROPRIOCEPTIVE_SIZE`` = 29 values feed the policy's GRU.

With foot contacts (the env's ``foot_contacts`` setting; layout ``a1-pmtg-obs-v3-contacts``) four values
follow, ``FOOT_CONTACT_SLICE``:

43     4     foot contacts: 1 if the toe touches the ground after the action's
             last physics step, else 0, FR FL RR RL (a real A1 has a foot
             force sensor per leg)

They come last so that every index above stays where it is; they feed the policy's MLP, not its GRU, whose
inputs stay the thesis's (the joints already carry a landing's jolt into the GRU's history).

Versions: ``a1-pmtg-obs-v1`` had the command (1, 0, 0) in 40-42, always that
value.  ``a1-pmtg-obs-v2`` kept 40 and put the target direction (cos, sin of
target heading - yaw) in 41-42.  ``a1-pmtg-obs-v3`` (this one) is v1's layout
with the yaw-rate command live: the heading is held outside the policy, by a
proportional loop that sets the yaw-rate command (``envs.commands``).
``policies.migrate`` turns a v1 or v2 policy into a v3 one.
"""

from __future__ import annotations

import math

OBSERVATION_VERSION = "a1-pmtg-obs-v3"
FOOT_CONTACTS_VERSION = "a1-pmtg-obs-v3-contacts"
PREVIOUS_OBSERVATION_VERSIONS = ("a1-pmtg-obs-v1", "a1-pmtg-obs-v2")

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
FOOT_CONTACT_SLICE = slice(OBSERVATION_SIZE, OBSERVATION_SIZE + 4)
# Today's layouts by their size: a policy's observation statistics say which one it reads.
CURRENT_LAYOUTS = {OBSERVATION_SIZE: OBSERVATION_VERSION, FOOT_CONTACT_SLICE.stop: FOOT_CONTACTS_VERSION}
ACTION_SIZE = 16
FORWARD_SPEED_INDEX = OBSERVATION_SLICES["command"].start
YAW_RATE_COMMAND_INDEX = OBSERVATION_SLICES["command"].stop - 1
# Inputs given to the network as they are, not normalised: the commands are
# unit-scale already, and the forward command is constant, so normalising
# would zero it (it is the bias-free network's bias input).
PASS_THROUGH = OBSERVATION_SLICES["command"]


def observation_size(foot_contacts: bool) -> int:
    """The size of today's observation without or with foot contacts."""
    return FOOT_CONTACT_SLICE.stop if foot_contacts else OBSERVATION_SIZE


def observation_size_of(version: str) -> int:
    """The size of today's layout ``version``; ValueError for any other."""
    for size, name in CURRENT_LAYOUTS.items():
        if name == version:
            return size
    raise ValueError(f"no current observation layout {version!r}; this code has {', '.join(CURRENT_LAYOUTS.values())}")


def observation_version_of(size: int) -> str:
    """The name of today's layout of ``size`` values; ValueError for any other size."""
    if size not in CURRENT_LAYOUTS:
        raise ValueError(f"observations have {' or '.join(map(str, CURRENT_LAYOUTS))} values, not {size}")
    return CURRENT_LAYOUTS[size]


def wrap_angle(angle: float) -> float:
    """``angle`` (rad) wrapped to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi
