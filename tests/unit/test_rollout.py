import numpy as np
import pytest

from envs.commands import HEADING_GAIN
from envs.observation import OBSERVATION_SLICES
from poet.learner.rollout import TRACKING_SKIP_STEPS, Shaping, ZeroPolicy, run_episode


class SwayPolicy(ZeroPolicy):
    """Sways the feet sideways, so the base rolls."""

    def __init__(self):
        self.t = 0

    def reset(self):
        self.t = 0

    def act(self, observation):
        self.t += 1
        action = np.zeros(16)
        action[1::3][:4] = 0.8 * np.sin(self.t / 5.0)
        return action


def test_shaping_terms_add_up(flat_env):
    plain = run_episode(flat_env, SwayPolicy(), seed=3, keep_observations=True)
    assert plain.objective == plain.reward  # no shaping: the env reward itself
    shaping = Shaping(fall_penalty=5.0, reward_shift=0.01, progress_weight=2.0, progress_cap=0.05, tilt_weight=3.0,
                      heading_weight=0.5, tracking_weight=0.2)
    headings = []
    shaped = run_episode(flat_env, SwayPolicy(), seed=3, shaping=shaping,
                         observer=lambda env, info: headings.append(info["unwrapped_heading_error"]))
    assert shaped.reward == plain.reward and shaped.distance == plain.distance
    observations = plain.observations[1:].astype(np.float64)  # the ones seen after each step
    tilt = float(np.sum(observations[:, OBSERVATION_SLICES["roll"]] ** 2 + observations[:, OBSERVATION_SLICES["pitch"]] ** 2))
    assert tilt > 1e-4
    headings = np.array(headings)
    heading_cost = float(np.sum(1.0 - np.cos(headings)))
    assert heading_cost > 1e-3 and shaped.heading_cost == pytest.approx(heading_cost, rel=1e-9)
    tracking = float(np.sum(np.maximum(0.0, 1.0 - np.abs(headings) / np.pi)))
    assert 0 < tracking < plain.steps
    expected = (plain.reward + 0.01 * plain.steps - (5.0 if plain.fell else 0.0)
                + 2.0 * min(plain.distance, 0.05) - 3.0 * tilt - 0.5 * shaped.heading_cost + 0.2 * tracking)
    assert shaped.objective == pytest.approx(expected, rel=1e-9, abs=1e-9)


def test_a_fall_costs_the_fall_penalty(flat_env):
    nan_policy = ZeroPolicy()
    nan_policy.act = lambda observation: np.full(16, np.nan)
    result = run_episode(flat_env, nan_policy, seed=0, shaping=Shaping(fall_penalty=7.0))
    assert result.fell and result.reward == 0.0 and result.objective == pytest.approx(-7.0)


@pytest.mark.parametrize("yaw", [0.5, -0.9])
def test_final_heading_is_the_yaw_the_test_set(flat_env, yaw):
    # One action: the base has had no time to turn, so the final heading is the yaw set at reset.
    flat_env.configure(max_steps=1)
    try:
        result = run_episode(flat_env, ZeroPolicy(), seed=0, options={"yaw": yaw})
    finally:
        flat_env.configure(max_steps=420)
    assert result.steps == 1
    assert result.final_heading_deg == pytest.approx(np.degrees(yaw), abs=0.5)
    client = flat_env.client
    actual = client.getEulerFromQuaternion(client.getBasePositionAndOrientation(flat_env.robot)[1])[2]
    assert result.final_heading_deg == pytest.approx(np.degrees(actual), abs=1e-9)
    assert result.max_abs_heading_deg >= abs(result.final_heading_deg) - 1e-9


def test_final_heading_follows_a_turning_episode(flat_env):
    # The zero action turns the base a little on its own: the final heading is wherever it ended, signed.
    result = run_episode(flat_env, ZeroPolicy(), seed=0, options={"yaw": 0.3})
    client = flat_env.client
    actual = client.getEulerFromQuaternion(client.getBasePositionAndOrientation(flat_env.robot)[1])[2]
    assert result.final_heading_deg == pytest.approx(np.degrees(actual), abs=1e-9)
    assert abs(result.final_heading_deg - np.degrees(0.3)) > 0.1  # it did turn, so this is not the start yaw again


def test_mean_yaw_rate_is_the_turn_after_the_first_second_over_its_time(flat_env):
    flat_env.configure(heading_gain=0.0, yaw_rate_command=0.4)
    yaws = []
    try:
        result = run_episode(flat_env, ZeroPolicy(), seed=0, observer=lambda env, info: yaws.append(info["yaw"]))
    finally:
        flat_env.configure(heading_gain=HEADING_GAIN, yaw_rate_command=0.0)
    skip = TRACKING_SKIP_STEPS  # yaws[k] is the yaw after k + 1 actions
    assert result.mean_yaw_rate == pytest.approx((yaws[-1] - yaws[skip - 1]) / ((len(yaws) - skip) * flat_env.dt))
    assert result.mean_yaw_rate_command == pytest.approx(0.4)
    assert abs(result.mean_yaw_rate) < 0.2  # the zero action does not follow the command


def test_a_fall_forfeits_the_tracking_bonus(flat_env):
    nan_policy = ZeroPolicy()
    nan_policy.act = lambda observation: np.full(16, np.nan)
    result = run_episode(flat_env, nan_policy, seed=0, shaping=Shaping(tracking_weight=1.0))
    assert result.fell and 0.99 < result.objective <= 1.0  # the one step it had (of 420), on course
