import numpy as np
import pytest

from envs.observation import OBSERVATION_SLICES
from poet.rollout import Shaping, ZeroPolicy, run_episode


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
    shaping = Shaping(fall_penalty=5.0, reward_shift=0.01, progress_weight=2.0, progress_cap=0.05, tilt_weight=3.0)
    shaped = run_episode(flat_env, SwayPolicy(), seed=3, shaping=shaping)
    assert shaped.reward == plain.reward and shaped.distance == plain.distance
    observations = plain.observations[1:].astype(np.float64)  # the ones seen after each step
    tilt = float(np.sum(observations[:, OBSERVATION_SLICES["roll"]] ** 2 + observations[:, OBSERVATION_SLICES["pitch"]] ** 2))
    assert tilt > 1e-4
    expected = (plain.reward + 0.01 * plain.steps - (5.0 if plain.fell else 0.0)
                + 2.0 * min(plain.distance, 0.05) - 3.0 * tilt)
    assert shaped.objective == pytest.approx(expected, rel=1e-9, abs=1e-9)


def test_a_fall_costs_the_fall_penalty(flat_env):
    nan_policy = ZeroPolicy()
    nan_policy.act = lambda observation: np.full(16, np.nan)
    result = run_episode(flat_env, nan_policy, seed=0, shaping=Shaping(fall_penalty=7.0))
    assert result.fell and result.reward == 0.0 and result.objective == pytest.approx(-7.0)
