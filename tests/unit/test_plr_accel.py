"""Robust PLR's and ACCEL's lessons and admissions, on a school without workers and hand-made results."""

import numpy as np
import pytest

from poet.curricula.engine.run_config import budget_config
from poet.curricula.engine.school import School
from poet.curricula.interface.teacher import Rollout, StepResult
from poet.curricula.parts.archive import Archive
from poet.curricula.parts.population import Agent
from poet.curricula.teachers.accel import Accel
from poet.curricula.teachers.accel import Settings as AccelSettings
from poet.curricula.teachers.plr import PrioritisedLevelReplay, Settings
from poet.records.budget import Budget
from policies.normalizer import RunningStats


def school(ars_steps=2):
    config = budget_config("smoke", {"ars_steps": ars_steps})
    agent = Agent("init", np.zeros(3), RunningStats())
    return School(config=config, seed=4, pool=None, budget=Budget(10**9), archive=Archive(), init_agent=agent)


def results_for(lesson, success_by_env):
    """Per step, two rollouts on each env: as many successes as ``success_by_env[env id]`` (0, 1 or 2)."""
    out = []
    for step in lesson.steps:
        (trainee,) = step
        rollouts = []
        for env in trainee.envs:
            wins = success_by_env(env)
            rollouts += [Rollout(env.id, env.terrain_seeds[0], 10.0, 10.0, 2.0 if k < wins else 0.2, False, 0, s)
                         for k, s in enumerate((1, -1))]
        out.append([StepResult(trainee.agent.copy(), tuple(rollouts))])
    return out


def test_plr_scores_new_levels_without_learning_then_replays_the_buffer():
    teacher = PrioritisedLevelReplay(school(), Settings(level_score="learnability", population=2, buffer_size=4,
                                                        minimum_fill=0.5, replay_probability=1.0))
    teacher.start()
    lesson = teacher.ask(np.random.default_rng(0))
    # An empty buffer: both steps explore, on new levels with one terrain seed each, without learning.
    assert [step[0].learn for step in lesson.steps] == [False, False]
    assert all(len(env.terrain_seeds) == 1 for step in lesson.steps for env in step[0].envs)
    ids = [env.id for step in lesson.steps for env in step[0].envs]
    # Learnability: one success in two (0.25) for even ids, none (0) for odd ones.
    teacher.tell(lesson, results_for(lesson, lambda env: 1 if env.id % 2 == 0 else 0))
    assert sorted(lv.env_id for lv in teacher.state.levels) == sorted(ids)  # room for all four
    assert {lv.env_id: lv.score for lv in teacher.state.levels} == {i: (0.25 if i % 2 == 0 else 0.0) for i in ids}
    lesson = teacher.ask(np.random.default_rng(1))
    assert [step[0].learn for step in lesson.steps] == [True, True]  # half full: replay
    assert all(env.id in ids for step in lesson.steps for env in step[0].envs)
    # A replayed level's score is updated from its rollouts: all of them succeed now (learnability 0).
    replayed = {env.id for step in lesson.steps for env in step[0].envs}
    teacher.tell(lesson, results_for(lesson, lambda env: 2))
    assert all(lv.score == 0.0 for lv in teacher.state.levels if lv.env_id in replayed)


def test_accel_edits_replayed_levels_and_admits_children_above_the_lowest():
    teacher = Accel(school(ars_steps=1), AccelSettings(level_score="learnability", population=2, buffer_size=2,
                                                       minimum_fill=1.0, replay_probability=1.0))
    teacher.start()
    lesson = teacher.ask(np.random.default_rng(0))  # empty: explore; new levels at the easy end of the box
    assert [step[0].learn for step in lesson.steps] == [False]
    assert all(max(env.encoding[0::2]) <= 0.2 for env in lesson.steps[0][0].envs)
    teacher.tell(lesson, results_for(lesson, lambda env: 0))  # both score 0
    lesson = teacher.ask(np.random.default_rng(1))
    # Full: replay both, then score their children (3 edits each), which keep their parent's terrain seed.
    assert [step[0].learn for step in lesson.steps] == [True, False]
    parents, children = lesson.steps[0][0].envs, lesson.steps[1][0].envs
    assert [c.parent for c in children] == [p.id for p in parents]
    assert [c.terrain_seeds for c in children] == [p.terrain_seeds for p in parents]
    assert all(c.encoding != p.encoding for c, p in zip(children, parents))
    # The first child scores 0.25 (above the buffer's lowest, 0), the second 0: only the first enters.
    first = children[0].id
    report = teacher.tell(lesson, results_for(lesson, lambda env: 1 if env.id == first else 0))
    ids = [lv.env_id for lv in teacher.state.levels]
    assert first in ids and children[1].id not in ids and len(ids) == 2
    assert report.progress["levels_admitted"] == 1 and report.progress["levels_rejected"] == 1
    archive = teacher.school.archive
    assert archive.entries[children[1].id].status == "retired" and archive.entries[first].status == "active"
    assert sorted(archive.active_ids()) == sorted(ids)


def test_plr_new_levels_take_terrain_seeds_per_level_and_bad_values_are_refused():
    teacher = PrioritisedLevelReplay(school(ars_steps=1), Settings(population=2, terrain_seeds_per_level=3))
    teacher.start()
    (step,) = teacher.ask(np.random.default_rng(0)).steps
    seeds = [env.terrain_seeds for env in step[0].envs]
    assert [len(s) for s in seeds] == [3, 3] and all(len(set(s)) == 3 for s in seeds)
    with pytest.raises(ValueError, match="terrain_seeds_per_level must be at least 1"):
        Settings(terrain_seeds_per_level=0)
