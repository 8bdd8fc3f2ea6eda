"""Reward functions.  Each returns its named parts, summed into the reward.

``thesis``: equation 4.1 of the thesis, as its code computes it, except that
the smoothness term uses the foot targets in metres and the yaw-rate term
tracks the commanded yaw rate: exp(-15 (yaw rate - command)^2), the thesis's
exp(-15 yaw rate^2) when the command is 0.
``energy``: forward-velocity tracking plus a survival bonus minus a
mechanical-power cost, after the energy-minimisation paper.
"""

from __future__ import annotations

import math

import numpy as np

from envs import portable_math

TARGET_SPEED = 0.25  # m/s

THESIS_WEIGHTS = {
    "linear_velocity": 0.05,
    "angular_velocity": 0.05,
    "smoothness": 0.025,
    "base_roll": 0.005,
    "base_pitch": 0.01,
    "torque": 0.00002,
}


def thesis_reward_parts(
    velocity: np.ndarray,
    angular_velocity: np.ndarray,
    foot_targets: np.ndarray,
    previous_targets: np.ndarray,
    before_previous_targets: np.ndarray,
    abs_torque_sum: float,
    power: float,
    yaw_rate_command: float = 0.0,
) -> dict[str, float]:
    """Weighted parts of the thesis reward for one action.

    ``velocity`` (3,) and ``angular_velocity`` (3,) are in the body frame;
    the foot targets are (4, 3) arrays in metres for this action and the two
    before it; ``abs_torque_sum`` is sum |tau| averaged over the physics steps;
    ``yaw_rate_command`` (rad/s) is the yaw rate the policy was told to turn at.
    """
    vx, vy = float(velocity[0]), float(velocity[1])
    if vx > TARGET_SPEED:
        linear = 1.0
    else:
        linear = 0.5 * math.exp(-15 * (vx - TARGET_SPEED) ** 2) + 0.5 * math.exp(-15 * vy**2)
    roll_rate, pitch_rate, yaw_rate = (float(w) for w in angular_velocity)
    second_difference = (foot_targets - 2 * previous_targets + before_previous_targets).ravel()
    w = THESIS_WEIGHTS
    return {
        "linear_velocity": w["linear_velocity"] * linear,
        "angular_velocity": w["angular_velocity"] * math.exp(-15 * (yaw_rate - yaw_rate_command) ** 2),
        "smoothness": -w["smoothness"] * portable_math.norm(second_difference),
        "base_roll": w["base_roll"] * math.exp(-2 * abs(roll_rate)),
        "base_pitch": w["base_pitch"] * math.exp(-2 * abs(pitch_rate)),
        "torque": -w["torque"] * abs_torque_sum,
    }


ENERGY_COST = 0.0005  # per watt


def energy_reward_parts(
    velocity: np.ndarray,
    angular_velocity: np.ndarray,
    foot_targets: np.ndarray,
    previous_targets: np.ndarray,
    before_previous_targets: np.ndarray,
    abs_torque_sum: float,
    power: float,
    yaw_rate_command: float = 0.0,
) -> dict[str, float]:
    """Energy-minimisation reward: track the target speed, stay alive, spend little power (no yaw term).

    ``power`` is sum |tau * joint velocity| (W) averaged over the physics steps.
    """
    vx = float(velocity[0])
    return {
        "velocity_tracking": 0.05 * math.exp(-((vx - TARGET_SPEED) ** 2) / 0.02),
        "survival": 0.02,
        "energy": -ENERGY_COST * power / 60.0,
    }


REWARDS = {"thesis": thesis_reward_parts, "energy": energy_reward_parts}
