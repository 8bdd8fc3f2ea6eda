"""ARS with several episodes per direction, on made-up outcomes: each direction's rewards are the means of its
episodes, each episode its own seed, the perturbation the direction's; one episode is ARS as published."""

from types import SimpleNamespace

import numpy as np
import pytest

from poet.learner.ars import ARSConfig, Pair, ars_iteration, ars_step, episode_seed
from poet.learner.workers import perturbation
from policies.network import NUM_PARAMETERS
from policies.normalizer import RunningStats


class Pool:
    """Made-up outcomes: objective = sign * (direction + seed parity), so two episodes of a direction differ."""

    def __init__(self):
        self.specs = []

    def run(self, batch, specs):
        self.specs.extend(specs)
        return [SimpleNamespace(objective=float(s.sign * (s.direction + s.seed % 2)), reward=0.0, kicked=False,
                                distance=1.0, fell=False, steps=10, stats=RunningStats()) for s in specs]


def test_each_direction_averages_its_episodes_and_keeps_its_perturbation():
    config = ARSConfig(directions=3, top_directions=2, step_size=0.1, noise=0.01, episodes_per_direction=2)
    pool = Pool()
    (update,) = ars_iteration(pool, [Pair(np.zeros(NUM_PARAMETERS), RunningStats())], config=config, run_seed=5,
                              iteration=0)
    assert len(pool.specs) == 3 * 2 * 2 and update.env_steps == 120 and len(update.directions) == 6
    assert [s.direction for s in pool.specs[0::2]] == [0, 0, 1, 1, 2, 2]  # probe p is direction p // 2
    assert [s.seed for s in pool.specs[0::2]] == [episode_seed(5, 0, 0, p) for p in range(6)]
    plus = np.array([d + (episode_seed(5, 0, 0, 2 * d) % 2 + episode_seed(5, 0, 0, 2 * d + 1) % 2) / 2
                     for d in range(3)])
    deltas = np.stack([perturbation(5, 0, 0, d, "all") for d in range(3)])
    expected, _ = ars_step(np.zeros(NUM_PARAMETERS), deltas, plus, -plus, top=2, step_size=0.1)
    assert np.array_equal(update.params, expected)


def test_one_episode_per_direction_is_published_ars_and_fewer_than_one_is_refused():
    config = ARSConfig(directions=3, top_directions=2, step_size=0.1, noise=0.01)
    pool = Pool()
    (update,) = ars_iteration(pool, [Pair(np.zeros(NUM_PARAMETERS), RunningStats())], config=config, run_seed=5,
                              iteration=0)
    plus = np.array([d + episode_seed(5, 0, 0, d) % 2 for d in range(3)], dtype=float)
    deltas = np.stack([perturbation(5, 0, 0, d, "all") for d in range(3)])
    expected, _ = ars_step(np.zeros(NUM_PARAMETERS), deltas, plus, -plus, top=2, step_size=0.1)
    assert len(pool.specs) == 6 and np.array_equal(update.params, expected)
    with pytest.raises(ValueError, match="episodes_per_direction"):
        ARSConfig(episodes_per_direction=0)
