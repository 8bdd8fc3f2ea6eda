"""What the robot is told to do: the yaw-rate command, the heading loop that sets it, and training's random draws.

The policy tracks a commanded yaw rate (observation value 42); the heading
is held outside the policy, as in legged_gym's velocity tasks, by a
proportional loop: command = clip(-``gain`` * heading error, +-``max_rate``).
"""

from __future__ import annotations

from envs.errors import EnvSettingsError
from envs.observation import wrap_angle

# The heading loop's gain (1/s) and its command's bound (rad/s); the gain was
# chosen by measurement on the shipped policy (docs/environment.md).
HEADING_GAIN = 2.0
MAX_YAW_RATE_COMMAND = 0.5

# How an episode is commanded: the heading loop on; a constant yaw-rate command
# (the commanded path's heading turns at that rate); or straight (rate 0, no loop).
COMMAND_MODES = ("loop", "turn", "straight")


def command_inputs(yaw_rate: float) -> tuple[float, float, float]:
    """The command inputs (observation 40-42): walk forward, no sideways speed, turn at ``yaw_rate`` (rad/s)."""
    return 1.0, 0.0, float(yaw_rate)


def heading_loop_command(heading_error: float, *, gain: float = HEADING_GAIN,
                         max_rate: float = MAX_YAW_RATE_COMMAND) -> float:
    """The heading loop's yaw-rate command (rad/s): clip(-gain * heading error, +-max_rate).

    ``heading_error`` is yaw minus target heading (rad; wrapped to [-pi, pi)
    here): a robot that has turned left of its course (positive error) is told
    to turn right (a negative yaw rate).
    """
    return min(max(-gain * wrap_angle(heading_error), -max_rate), max_rate)


def check_command_settings(*, heading_gain: float, turn_probability: float, loop_probability: float,
                           max_turn_rate: float, max_yaw_rate_command: float = MAX_YAW_RATE_COMMAND) -> None:
    """EnvSettingsError (one line) unless the command settings make sense together."""
    if heading_gain < 0 or max_yaw_rate_command < 0 or max_turn_rate < 0:
        raise EnvSettingsError("heading_gain, max_yaw_rate_command and max_turn_rate must be at least 0")
    if not (0 <= turn_probability and 0 <= loop_probability and turn_probability + loop_probability <= 1):
        raise EnvSettingsError("turn_probability and loop_probability must be at least 0 and sum to at most 1")
    if loop_probability > 0 and heading_gain == 0:
        raise EnvSettingsError("loop_probability > 0 needs heading_gain > 0")


def draw_command(rng, *, turn_probability: float, loop_probability: float, max_turn_rate: float) -> tuple[str, float]:
    """One training episode's (mode, constant yaw-rate command) from ``rng`` (a numpy Generator).

    With ``turn_probability`` a constant rate from U(-max_turn_rate,
    max_turn_rate); with ``loop_probability`` the heading loop (rate 0 here:
    the loop sets it every step); otherwise straight (rate 0).
    """
    u = rng.random()
    if u < turn_probability:
        return "turn", float(rng.uniform(-max_turn_rate, max_turn_rate))
    if u < turn_probability + loop_probability:
        return "loop", 0.0
    return "straight", 0.0
