"""A gymnasium wrapper that lets any learner (PPO, SAC, ...) be taught by one of this toolkit's teachers.

``TeacherEnv(A1TerrainEnv(), DomainRandomisation)``: each ``reset`` plays
the next env of the teacher's current lesson (its trainees' env lists, step
by step), on that env's terrain seeds in turn; when the episode on the
lesson's last env ends, the teacher is told every episode of the lesson
(``Rollout`` records with the env, return, distance and fall; no ARS
direction) and the next ``reset`` asks it for a new lesson.  The lesson's
agents are the teacher's own placeholders: the learner outside decides the
actions.  Teachers that score agents themselves (``Teacher.scores_agents``:
POET's minimal criterion, level checks, transfers) need this toolkit's ARS
learner and are refused.

Observation and action spaces, rewards and episode ends are the wrapped
env's; ``info`` gains ``teacher_env_id``, ``teacher_iteration`` and
``teacher_learn``: False on a scoring episode (robust PLR's and ACCEL's
new or edited levels), whose data the learner should not train on.  A
level score that reads ARS's update (``update_norm``) is 0 here.
"""

from __future__ import annotations

import gymnasium
import numpy as np

from poet.curricula.engine.run_config import budget_config
from poet.curricula.engine.school import School, iteration_rng
from poet.curricula.interface.teacher import Rollout, ScoresAgents, StepResult
from poet.curricula.parts.archive import Archive
from poet.curricula.parts.population import Agent
from poet.curricula.parts.sources import DEFAULT_GRID, load_grid
from poet.records.budget import Budget
from policies.network import NUM_PARAMETERS
from policies.normalizer import RunningStats


class TeacherEnv(gymnasium.Wrapper):
    """``env`` (an ``A1TerrainEnv``) on the terrains ``teacher`` (a ``Teacher`` subclass) chooses.

    ``settings``: the teacher's ``Settings`` (default its defaults);
    ``config``: the engine's ``CurriculumConfig`` the teacher reads (default
    the ``quick`` budget's); ``seed``: the teacher's random choices and its
    envs' terrain seeds.
    """

    def __init__(self, env, teacher, *, settings=None, config=None, seed: int = 0):
        super().__init__(env)

        if issubclass(teacher, ScoresAgents):
            raise ValueError(f"teacher {teacher.name!r} scores agents itself, so it needs poet's ARS learner "
                             "(poet run); the gymnasium wrapper takes teachers that only read episodes")
        if config is None:
            config = budget_config("quick")
        grid = []
        if teacher.uses_grid:
            grid = load_grid(config.grid_file or DEFAULT_GRID)
        placeholder = Agent("learner", np.zeros(NUM_PARAMETERS), RunningStats(), origin="the learner outside")
        self.school = School(config=config, seed=seed, pool=None, budget=Budget(2**62), archive=Archive(),
                             init_agent=placeholder, grid=grid)
        self.teacher = teacher(self.school, settings)
        self.teacher.start()
        self.school.archive.release_unadded()
        self.iteration = 0
        self._lesson, self._queue, self._episodes = None, [], None
        self._current, self._return, self._visits = None, 0.0, {}

    def _next_lesson(self) -> None:
        self.school.iteration = self.iteration
        self._lesson = self.school.admit(self.teacher.ask(iteration_rng(self.school.seed, self.iteration)),
                                         retire_the_rest=not self.teacher.keeps_own_archive)
        self._queue = [(k, i, env, trainee.learn) for k, step in enumerate(self._lesson.steps)
                       for i, trainee in enumerate(step) for env in trainee.envs]
        if not self._queue:
            raise ValueError(f"teacher {self.teacher.name!r} asked for a lesson without envs")
        self._episodes = [[[] for _ in step] for step in self._lesson.steps]

    def reset(self, *, seed=None, options=None):
        if not self._queue:
            self._next_lesson()
        k, i, env, learn = self._queue.pop(0)
        visit = self._visits.get(env.id, 0)
        self._visits[env.id] = visit + 1
        terrain_seed = env.terrain_seeds[visit % len(env.terrain_seeds)]
        self._current, self._return = (k, i, env, terrain_seed, learn), 0.0
        observation, info = self.env.reset(seed=seed, options={**(options or {}), "encoding": env.encoding,
                                                               "terrain_seed": terrain_seed})
        return observation, {**info, "teacher_env_id": env.id, "teacher_iteration": self.iteration,
                             "teacher_learn": learn}

    def step(self, action):
        observation, reward, terminated, truncated, info = self.env.step(action)
        self._return += float(reward)
        k, i, env, terrain_seed, learn = self._current
        if terminated or truncated:
            self._episodes[k][i].append(Rollout(env.id, int(terrain_seed), self._return, self._return,
                                                float(info["distance"]), bool(terminated)))
            if not self._queue:  # the lesson's last episode: tell the teacher
                results = [[StepResult(trainee.agent.copy(), tuple(self._episodes[k][i]))
                            for i, trainee in enumerate(step)] for k, step in enumerate(self._lesson.steps)]
                self.teacher.tell(self._lesson, results)
                self.school.archive.release_unadded()
                self.iteration += 1
        return observation, reward, terminated, truncated, {**info, "teacher_env_id": env.id,
                                                             "teacher_iteration": self.iteration,
                                                             "teacher_learn": learn}
