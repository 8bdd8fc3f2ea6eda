"""The level scores on hand-made numbers, and what ARS reports for them."""

import numpy as np
import pytest

from poet.curricula.interface.teacher import Rollout, StepResult
from poet.curricula.parts import level_scores
from poet.curricula.parts.level_scores import (
    learnability,
    level_numbers,
    regret,
    score_level,
    success_rate,
    update_size,
)


def test_learnability_is_p_times_one_minus_p_of_the_success_rate():
    # Four episodes: one falls, one walks too little, two succeed: p = 1/2.
    p = success_rate([1.5, 0.4, 1.0, 2.0], [True, False, False, False])
    assert p == 0.5 and learnability(p) == 0.25
    assert learnability(0.0) == learnability(1.0) == 0.0 and learnability(0.25) == pytest.approx(0.1875)
    with pytest.raises(ValueError):
        learnability(1.5)
    with pytest.raises(ValueError):
        success_rate([], [])


def test_the_success_distance_is_the_test_sets():
    from poet.records.scores import SUCCESS_DISTANCE_M

    assert level_scores.SUCCESS_DISTANCE_M == SUCCESS_DISTANCE_M


def test_regret_is_the_best_return_ever_minus_the_mean_now():
    assert regret(30.0, 22.5) == 7.5
    numbers = {"returns": [10.0, 20.0], "success": 0.5, "update_norm": 0.0}
    assert score_level("regret", numbers, best_return=40.0) == 25.0  # the best seen before
    assert score_level("regret", numbers, best_return=float("-inf")) == 5.0  # the best is one of these


def test_update_size_is_the_norm_of_the_weighted_sum_of_directions():
    deltas = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    # (3 - 1) * [1, 0, 0] + (0 - 1) * [0, 2, 0] = [2, -2, 0], norm 2 sqrt(2), times the step's scale 0.5.
    assert update_size(deltas, [3.0, 0.0], [1.0, 1.0], scale=0.5) == pytest.approx(np.sqrt(2.0))
    assert update_size(deltas, [1.0, 1.0], [1.0, 1.0], scale=0.5) == 0.0


def test_level_numbers_collect_each_levels_rollouts_and_update_share():
    rollouts = (Rollout(7, 1, 12.0, 10.0, 1.2, False, 0, 1), Rollout(7, 1, 4.0, 3.0, 0.3, True, 0, -1),
                Rollout(9, 2, 20.0, 18.0, 2.0, False, 1, 1), Rollout(9, 2, 18.0, 16.0, 1.9, False, 1, -1))
    first = StepResult(agent=None, rollouts=rollouts, env_update_norms={7: 0.2, 9: 0.4})
    second = StepResult(agent=None, rollouts=rollouts[:2], env_update_norms={7: 0.6})
    numbers = level_numbers([first, second])
    assert numbers[7]["returns"] == [12.0, 4.0, 12.0, 4.0] and numbers[7]["success"] == 0.5
    assert numbers[7]["update_norm"] == pytest.approx(0.4) and numbers[9]["update_norm"] == 0.4
    assert score_level("learnability", numbers[7], 0.0) == 0.25 and score_level("learnability", numbers[9], 0.0) == 0
    assert score_level("update_norm", numbers[9], 0.0) == 0.4
    with pytest.raises(ValueError, match="unknown level_score 'value_loss'"):
        score_level("value_loss", numbers[9], 0.0)


def test_ars_reports_each_envs_share_of_the_update():
    """A pair on two envs: each env's share is update_size over its own directions at the step's scale."""
    from poet.learner.ars import ARSConfig, Pair, ars_iteration
    from poet.learner.workers import perturbation

    class Pool:  # returns made-up outcomes: objective = direction index * sign
        def run(self, batch, specs):
            from types import SimpleNamespace

            from policies.normalizer import RunningStats

            return [SimpleNamespace(objective=float(s.direction * s.sign + (s.direction % 2)), reward=0.0, kicked=False,
                                    distance=1.0, fell=False, steps=10, stats=RunningStats()) for s in specs]

    from policies.network import NUM_PARAMETERS
    from policies.normalizer import RunningStats

    config = ARSConfig(directions=4, top_directions=2, step_size=0.1, noise=0.01)
    pair = Pair(np.zeros(NUM_PARAMETERS), RunningStats(), envs=(((0.0,) * 8, (1,)), ((0.1,) * 8, (2,))))
    (update,) = ars_iteration(Pool(), [pair], config=config, run_seed=5, iteration=0)
    chosen = np.array([d.env for d in update.directions])
    plus = np.array([d.objective[0] for d in update.directions])
    minus = np.array([d.objective[1] for d in update.directions])
    deltas = np.stack([perturbation(5, 0, 0, d, config.trainable) for d in range(4)])
    # sigma_R of the kept rewards after centring per env, as ARS computes it
    from poet.learner.ars import center_per_env

    cp, cm = center_per_env(plus, minus, chosen)
    top = np.argsort(-np.maximum(cp, cm), kind="stable")[:2]
    scale = 0.1 / (2 * np.concatenate([cp[top], cm[top]]).std())
    for env in (0, 1):
        mine = chosen == env
        assert update.env_update_norms[env] == pytest.approx(update_size(deltas[mine], plus[mine], minus[mine],
                                                                         scale=scale))
    assert all(n > 0 for n in update.env_update_norms)


def test_kicked_rollouts_are_left_out_of_a_levels_numbers():
    # Level 7: two unkicked rollouts (one success, one fall) and two kicked falls; level 9 only kicked ones.
    rollouts = (Rollout(7, 1, 12.0, 10.0, 1.2, False, 0, 1), Rollout(7, 1, 4.0, 3.0, 0.3, True, 0, -1),
                Rollout(7, 1, 1.0, 1.0, 0.2, True, 1, 1, kicked=True), Rollout(7, 1, 2.0, 2.0, 0.1, True, 1, -1, kicked=True),
                Rollout(9, 2, 20.0, 18.0, 0.5, True, 2, 1, kicked=True))
    numbers = level_numbers([StepResult(agent=None, rollouts=rollouts)])
    assert numbers[7]["returns"] == [12.0, 4.0] and numbers[7]["episodes"] == 2 and numbers[7]["success"] == 0.5
    assert 9 not in numbers  # nothing but kicks: nothing to read
    # With the kicks counted, level 7's success would have been 1/4.
    assert success_rate([1.2, 0.3, 0.2, 0.1], [False, True, True, True]) == 0.25


def test_an_episode_knows_whether_the_strong_push_came(flat_env):
    from poet.learner.rollout import ZeroPolicy, run_episode

    flat_env.configure(max_steps=60, push_force=None, push_time=None, strong_push_probability=0.0)
    assert not run_episode(flat_env, ZeroPolicy(), seed=0).kicked
    flat_env.configure(push_force=500.0, push_time=0.5)
    assert run_episode(flat_env, ZeroPolicy(), seed=0).kicked
    flat_env.configure(push_force=500.0, push_time=5.0)  # after the episode's 1 s end: never came
    assert not run_episode(flat_env, ZeroPolicy(), seed=0).kicked
    flat_env.configure(push_force=None, push_time=None, max_steps=420)
