"""Each shared part of the curricula alone."""

import json

import numpy as np
import pytest

from poet.curricula.engine.run_config import BUDGETS, budget_config, resolve
from poet.curricula.engine.scoring import ScoreTable
from poet.curricula.parts.archive import Archive
from poet.curricula.parts.criterion import MinimalCriterion
from poet.curricula.parts.environment import Environment
from poet.curricula.parts.grid_sampling import cell_probabilities, sample_start_and_destination
from poet.curricula.parts.novelty import novelties, novelty
from poet.curricula.parts.open_ended import OpenEndedSettings, admit_child
from poet.curricula.parts.population import Agent, Member, Population
from poet.curricula.parts.sources import Mutation, dominant_type, load_grid
from poet.curricula.parts.transfers import choose_transfers
from poet.learner.ars import center_per_env
from poet.records.budget import Budget
from poet.records.config import ConfigError, to_dict
from policies.normalizer import RunningStats


def test_novelty_on_a_known_set():
    archive = np.zeros((6, 8))
    archive[:, 0] = [0.0, 0.1, 0.2, 0.3, 0.4, 0.9]
    candidate = np.zeros(8)
    # Its 5 nearest are at 0, 0.1, 0.2, 0.3, 0.4: mean 0.2; the one at 0.9 is not among them.
    assert novelty(candidate, archive, k=5) == pytest.approx(0.2)
    assert novelty(candidate, archive, k=1) == pytest.approx(0.0)
    assert novelty(candidate, archive[:2], k=5) == pytest.approx(0.05)  # fewer than k: all of them
    assert novelty(candidate, np.zeros((0, 8))) == float("inf")
    far = np.zeros(8)
    far[3], far[4] = 0.3, 0.4  # distance 0.5 from every archived point's (0-axis) projection at 0
    np.testing.assert_allclose(novelties([candidate, far], archive[:1], k=5), [0.0, 0.5])


def test_minimal_criterion_bounds():
    criterion = MinimalCriterion(10.0, 30.0)
    assert criterion.admits(10.0) and criterion.admits(30.0) and criterion.admits(20.0)
    assert not criterion.admits(9.99) and not criterion.admits(30.01)
    np.testing.assert_array_equal(criterion.filter([5, 15, 35, np.nan]), [False, True, False, False])
    for lower, upper in ((30.0, 10.0), (5.0, 5.0), (np.nan, 1.0)):
        with pytest.raises(ValueError):
            MinimalCriterion(lower, upper)


def test_mutation_is_seeded_and_stays_inside_the_unit_box():
    mutation = Mutation(probability=0.5, scale=0.3)
    parents = [tuple([0.0] * 8), tuple([1.0] * 8), tuple(np.linspace(0, 1, 8))]
    first = mutation.children(parents, 50, np.random.default_rng(3))
    again = mutation.children(parents, 50, np.random.default_rng(3))
    other = mutation.children(parents, 50, np.random.default_rng(4))
    assert first == again and first != other
    for parent, child in first:
        child = np.array(child)
        assert child.shape == (8,) and np.all((child >= 0) & (child <= 1))
        assert np.any(child != np.array(parents[parent]))  # never a copy of its parent
        assert np.all(np.abs(child - np.array(parents[parent])) <= 0.3 + 1e-12)
    with pytest.raises(ValueError):
        Mutation(probability=0.0)


def test_transfer_only_by_a_margin():
    scores = np.array([[10.0, 5.0, 7.0],
                       [11.0, 9.0, 7.5],
                       [9.0, 4.0, 20.0]])
    # env 0: agent 1 beats agent 0 by 1 < margin 2, no swap; env 1: agent 1 beats agent 1 (itself);
    # env 2: agent 2 is its own best.  With env 1's incumbent agent 0: agent 1 wins by 4 > 2.
    assert choose_transfers(scores, [0, 1, 2], margin=2.0) == [0, 1, 2]
    assert choose_transfers(scores, [0, 0, 0], margin=2.0) == [0, 1, 2]
    assert choose_transfers(scores, [0, 0, 0], margin=0.5) == [1, 1, 2]
    assert choose_transfers(scores, [2, 0, 1], margin=100.0) == [2, 0, 1]


def agent(name, value=0.0):
    return Agent(name, np.full(4, value), RunningStats(3))


def test_capacity_retires_the_oldest_and_the_archive_keeps_it():
    archive = Archive()
    population = Population(2)
    for env_id in range(3):
        archive.add(Environment.make(env_id, [0.1 * env_id] * 8, run_seed=0))
        left = population.add(Member(env_id, agent(f"a{env_id}")))
        if left is not None:
            archive.retire(left.env_id)
    assert population.env_ids() == [1, 2] and [a.name for a in population.agents()] == ["a1", "a2"]
    assert len(archive) == 3 and archive.active_ids() == [1, 2]
    assert archive.entries[0].status == "retired"
    assert len(archive.encodings()) == 3  # novelty still counts the retired env
    restored = Archive.from_json(json.loads(json.dumps(archive.to_json())))
    assert json.dumps(restored.to_json()) == json.dumps(archive.to_json())
    with pytest.raises(ValueError):
        archive.add(Environment.make(1, [0.0] * 8, run_seed=0))


def test_budget_adds_up_and_does_not_charge_the_test_set():
    budget = Budget(1000)
    for purpose, steps in (("optimisation", 600), ("evaluation", 100), ("criterion", 150), ("transfer", 50)):
        budget.add(purpose, steps)
    budget.add("test", 5000)
    assert budget.charged == 900 and not budget.exhausted
    budget.add("criterion", 100)
    assert budget.charged == 1000 and budget.exhausted
    assert Budget.from_json(budget.to_json()) == budget
    with pytest.raises(ValueError):
        budget.add("fun", 1)


def test_environment_seeds_are_fixed_and_evaluation_episodes_cycle_them():
    env = Environment.make(7, [0.5] * 8, run_seed=3)
    assert env == Environment.make(7, [0.5] * 8, run_seed=3)
    assert len(env.terrain_seeds) == 4 and len(set(env.terrain_seeds)) == 4
    assert env.terrain_seeds != Environment.make(8, [0.5] * 8, run_seed=3).terrain_seeds
    episodes = env.evaluation_episodes(3, 6)
    assert [t for _, t in episodes] == list(env.terrain_seeds) + list(env.terrain_seeds[:2])
    assert episodes == env.evaluation_episodes(3, 6) and episodes != env.evaluation_episodes(3, 6, purpose=1)
    assert Environment.from_json(json.loads(json.dumps(env.to_json()))) == env
    with pytest.raises(ValueError, match="outside"):
        Environment.make(0, [2.0] + [0.0] * 7, run_seed=0)


def test_shipped_grid_is_four_types_by_eight_levels():
    grid = load_grid()
    assert len(grid) == 32
    for kind in ("steps", "stairs", "hills", "mountains"):
        cells = [c for c in grid if c["type"] == kind]
        assert [c["level"] for c in cells] == list(range(1, 9))
        assert all(dominant_type(c["encoding"]) == kind for c in cells)
        heights = [max(c["encoding"]) if kind != "mountains" else c["encoding"][0] for c in cells]
        assert heights == sorted(heights)


def test_bad_grid_files_are_one_line_errors(tmp_path):
    path = tmp_path / "grid.json"
    for document, message in (({"cells": [{"encoding": [0.1] * 7}]}, "must have 8 values"),
                              ({"cells": [{"encoding": [0.1] * 7 + [float("nan")]}]}, "not a finite number"),
                              ({"cells": []}, "non-empty 'cells'"),
                              ({"cells": [{"encoding": [0.1] * 8, "colour": 1}]}, "unknown keys")):
        path.write_text(json.dumps(document))
        with pytest.raises(ValueError, match=message.replace("(", r"\(")) as error:
            load_grid(path)
        assert "\n" not in str(error.value)


def test_weighted_sampling_favours_room_to_improve():
    scores = [40.0, 30.0, 10.0, 45.0]
    uniform = cell_probabilities(scores, mode="uniform", ceiling=40.0)
    np.testing.assert_allclose(uniform, 0.25)
    weighted = cell_probabilities(scores, mode="weighted", ceiling=40.0)
    assert weighted.sum() == pytest.approx(1.0) and np.all(weighted > 0)
    assert weighted[2] > weighted[1] > weighted[0] == pytest.approx(weighted[3])
    draws = [sample_start_and_destination(np.random.default_rng(s), scores, mode="weighted", ceiling=40.0)[1]
             for s in range(400)]
    assert np.bincount(draws, minlength=4)[2] > 200
    with pytest.raises(ValueError):
        cell_probabilities(scores, mode="greedy", ceiling=1.0)


def test_centring_per_env_removes_what_the_env_adds():
    # Two envs, one 100 easier: centring makes the directions' rewards comparable across envs.
    plus = np.array([101.0, 103.0, 1.0, 4.0])
    minus = np.array([99.0, 100.0, 2.0, 1.0])
    centred_plus, centred_minus = center_per_env(plus, minus, [0, 0, 1, 1])
    np.testing.assert_allclose(centred_plus - centred_minus, plus - minus)  # the step direction is unchanged
    np.testing.assert_allclose(centred_plus, [0.25, 2.25, -1.0, 2.0])  # env 0 mean 100.75, env 1 mean 2
    assert abs(np.mean(np.r_[centred_plus[:2], centred_minus[:2]])) < 1e-12


def test_budget_configs_and_unknown_keys():
    for name in BUDGETS:
        assert budget_config(name).budget_env_steps == BUDGETS[name]["budget_env_steps"]
    assert budget_config("quick", {"population": 3, "ars": {"directions": 6, "top_directions": 3}}).ars.directions == 6
    for overrides, message in (({"populaton": 3}, "populaton"), ({"ars": {"direction": 3}}, "direction")):
        with pytest.raises(ConfigError, match=message):
            budget_config("quick", overrides)
    # A teacher's bad value is refused where that teacher is built: by its own run, not by every other's.
    from poet.curricula.engine.run_config import resolve

    for overrides, algorithm, message in (({"population": 0}, "random", "at least 1"),
                                          ({"mc_lower": 50.0, "mc_upper": 40.0}, "open-generalist", "lower < upper")):
        budget_config("quick", overrides)
        with pytest.raises(ConfigError, match=message):
            resolve("quick", overrides, algorithms=(algorithm,))
    with pytest.raises(ConfigError, match="unknown budget"):
        budget_config("huge")


def test_levels_promote_demote_and_stay_inside_the_ladder():
    from poet.curricula.parts.progression import next_level

    rules = dict(top=8, promote_m=1.3, demote_m=0.6)
    assert next_level(3, distance=1.5, fell=0.0, **rules) == 4  # far enough, no fall: up
    assert next_level(3, distance=1.5, fell=0.25, **rules) == 3  # far, but a fall: stays
    assert next_level(3, distance=1.0, fell=0.0, **rules) == 3  # between the bounds: stays
    assert next_level(3, distance=0.5, fell=0.0, **rules) == 2  # too little: down
    assert next_level(3, distance=1.5, fell=0.75, **rules) == 2  # fell in most episodes: down
    assert next_level(8, distance=2.0, fell=0.0, **rules) == 8 and next_level(1, distance=0.0, fell=1.0, **rules) == 1
    with pytest.raises(ValueError):
        next_level(9, distance=1.0, fell=0.0, **rules)


def test_ramp_moves_along_the_line_on_success_only():
    from poet.curricula.parts.progression import ramp_advance, ramp_encoding

    target = (0.0, 0.0, 1.0, 0.5, 0.0, 0.0, 0.0, 0.0)
    assert ramp_encoding(target, 0.0) == (0.0,) * 8 and ramp_encoding(target, 1.0) == target
    assert ramp_encoding(target, 0.3) == pytest.approx((0.0, 0.0, 0.3, 0.15, 0.0, 0.0, 0.0, 0.0))
    position, path = 0.0, []
    for distance, fell in [(1.5, 0.0), (1.0, 0.0), (1.5, 0.5), (1.4, 0.0), (2.0, 0.0)]:
        position = ramp_advance(position, distance=distance, fell=fell, step=0.4, success_m=1.3)
        path.append(position)
    assert path == pytest.approx([0.4, 0.4, 0.4, 0.8, 1.0])  # never back, never past the target


def test_random_box_is_seeded_and_draws_each_type_half_the_time():
    from poet.curricula.parts.sources import RandomBox

    box = RandomBox(0.5)
    draws = np.array([box.draw(np.random.default_rng([7, i])) for i in range(2000)])
    again = np.array([box.draw(np.random.default_rng([7, i])) for i in range(2000)])
    assert np.array_equal(draws, again) and draws.min() >= 0.0 and draws.max() <= 1.0
    present = draws[:, 0::2] > 0
    assert np.allclose(present.mean(axis=0), 0.5, atol=0.04)
    # A present type's parameters are uniform; an absent type's are both zero.
    assert np.allclose(draws[:, 2][present[:, 1]].mean(), 0.5, atol=0.03)
    assert np.all(draws[:, 3][~present[:, 1]] == 0.0)
    assert np.all(RandomBox(0.0).draw(np.random.default_rng(0)) == np.zeros(8))
    with pytest.raises(ValueError):
        RandomBox(1.5)


class _CriterionSchool:
    """A school stub for ``admit_child``: ``score`` returns ``table`` (n_agents, n_children); ``score_pairs``
    ``fresh``; an archive holding flat ground."""

    def __init__(self, table, fresh):
        self.seed, self.iteration, self.archive = 0, 0, Archive()
        self.archive.add(Environment.make(0, np.zeros(8), run_seed=0, name="flat"))
        self.table, self.fresh, self.pair_calls = np.asarray(table, dtype=np.float64), np.asarray(fresh), []

    def make_env(self, encoding, *, parent=None, name=""):
        return Environment.make(self.archive.new_id(), encoding, run_seed=self.seed, parent=parent, name=name)

    def score(self, agents, envs, *, purpose):
        assert purpose == "criterion" and self.table.shape == (len(agents), len(envs))
        return ScoreTable(self.table, self.table, self.table, np.zeros_like(self.table), steps=0)

    def score_pairs(self, agents, envs, *, purpose, fresh=False):
        self.pair_calls.append(([a.name for a in agents], purpose, fresh))
        return self.fresh


CRITERION = OpenEndedSettings(children=3, mc_lower=10.0, mc_upper=30.0)


def _agent(name, value):
    return Agent(name, np.full(4, value), RunningStats(3))


def test_criterion_scores_the_best_of_several_agents_on_fresh_episodes():
    # Agent b looks best on every child, child 1 passes on those episodes but not on fresh ones: no child.
    agents = [_agent("a", 0.0), _agent("b", 1.0)]
    school = _CriterionSchool([[40, 20, 50], [45, 28, 55]], fresh=[44, 33, 52])
    child, best, seen = admit_child(school, np.random.default_rng(0), agents, [0], CRITERION)
    assert (child, best, seen.passed, seen.scores) == (None, -1, 0, [44, 33, 52])
    assert school.pair_calls == [(["b", "b", "b"], "criterion", True)]
    assert len(school.archive) == 1
    # Passing on the fresh episodes too: admitted with the fresh score, paired with agent b.
    school = _CriterionSchool([[40, 20, 50], [45, 28, 55]], fresh=[44, 26, 52])
    child, best, seen = admit_child(school, np.random.default_rng(0), agents, [0], CRITERION)
    assert best == 1 and seen.passed == 1 and school.archive.entries[child.id].criterion_score == 26


def test_criterion_with_one_distinct_agent_needs_no_second_set():
    agents = [_agent("a", 0.0), _agent("a_copy", 0.0)]  # copies act identically: no one is chosen among them
    school = _CriterionSchool([[40, 20, 50], [40, 20, 50]], fresh=[0, 0, 0])
    child, best, _ = admit_child(school, np.random.default_rng(0), agents, [0], CRITERION)
    assert child is not None and best == 0 and school.pair_calls == []


def test_the_run_reports_a_population_by_an_agent_chosen_on_held_out_terrain_seeds():
    from poet.records.scores import test_summary

    # (iteration, env_steps, agent, terrain, terrain_seed, episode, reward, distance_m, fell, final_heading_deg,
    # test_set, at_budget); a: lucky on seed 1 and fell on seed 2 (mean 1.1); b: 1.0 on both (mean 1.0).
    rows = [[4, 100, "a", "t1", 1, 0, 0.0, 2.2, 0, 0.0, "handmade", 0],
            [4, 100, "a", "t1", 2, 0, 0.0, 0.0, 1, 0.0, "handmade", 0],
            [4, 100, "b", "t1", 1, 0, 0.0, 1.0, 0, 0.0, "handmade", 0],
            [4, 100, "b", "t1", 2, 0, 0.0, 1.0, 0, 0.0, "handmade", 0]]
    summary = test_summary(rows, iteration=4, episodes_per_terrain=2)
    # Not a's own 1.1 m: held out seed 1, b answers (1.0 m); held out seed 2, a answers (0.0 m and a fall).
    assert summary == {"iteration": 4, "distance": pytest.approx(0.5), "falls": 1}
    # One agent answers for itself, over all its episodes.
    assert test_summary(rows[:2], iteration=4, episodes_per_terrain=2) == {
        "iteration": 4, "distance": pytest.approx(1.1), "falls": 1}


def test_a_copy_of_an_episode_on_the_next_terrain_seed_is_not_held_out():
    from poet.records.scores import test_summary

    # Plain stairs: the map is the same on every terrain seed and the test reuses episode seeds, so each
    # episode comes twice. a: 3.0 m on episode 0, a fall at 0.0 m on episode 1 (mean 1.5); b: 1.0 m always.
    rows = [[2, 50, agent, "stairs", seed, episode, 0.0, distance, fell, 0.0, "handmade", 0]
            for seed in (7, 8) for agent, outcomes in (("a", [(3.0, 0), (0.0, 1)]), ("b", [(1.0, 0), (1.0, 0)]))
            for episode, (distance, fell) in enumerate(outcomes)]
    # Choosing on the other seed alone would pick a on its copies and score it 1.5 m. Chosen on the episode
    # that shares neither seed nor episode, b answers the episode-0 units and a the episode-1 units.
    assert test_summary(rows, iteration=2, episodes_per_terrain=4) == {
        "iteration": 2, "distance": pytest.approx(0.5), "falls": 2}


def test_curricula_train_and_test_with_the_heading_loop_on_by_default():
    from envs.commands import HEADING_GAIN

    config = budget_config("quick", {})
    assert config.heading_gain == HEADING_GAIN > 0
    assert config.training_settings()["heading_gain"] == HEADING_GAIN
    assert config.evaluation_settings()["heading_gain"] == HEADING_GAIN
    off = budget_config("quick", {"heading_gain": 0.0})
    assert off.training_settings()["heading_gain"] == off.evaluation_settings()["heading_gain"] == 0.0
    with pytest.raises(ValueError, match="heading_gain"):
        budget_config("quick", {"heading_gain": -1.0})


def test_the_medium_budget_is_the_long_settings_at_4_million_steps():
    (medium, medium_settings), (long, long_settings) = resolve("medium"), resolve("long")
    medium, long = to_dict(medium), to_dict(long)
    assert medium.pop("budget_env_steps") == 4_000_000 and long.pop("budget_env_steps") == 20_000_000
    assert medium == long and medium_settings == long_settings


def test_the_archive_gives_distinct_ids_to_envs_made_before_one_is_added():
    archive = Archive()
    archive.add(Environment.make(archive.new_id(), np.zeros(8), run_seed=0))
    first, second = archive.new_id(), archive.new_id()  # two candidates, neither added yet
    assert (first, second) == (1, 2)
    archive.release(first)  # a rejected candidate gives its id back to the ones after the highest
    archive.add(Environment.make(second, np.zeros(8), run_seed=0))
    assert archive.new_id() == 3
    archive.release_unadded()  # between iterations: the ids follow the archive alone, as after a resume
    assert archive.new_id() == 3 and Archive.from_json(archive.to_json()).new_id() == 3
