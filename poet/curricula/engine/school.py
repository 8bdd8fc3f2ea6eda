"""What a teacher may use, and the ARS learner that runs its lessons.

``School`` is built by the engine for one run: the run's config and seed,
the rollout pool, the budget every episode is charged to, the archive of
every env the run trained on, the hand-made grid, and the init policy.  A
teacher makes envs, copies the init agent and scores agents through it;
the engine runs lessons through ``School.train`` (ARS, ``poet.learner.ars``).

Every random choice a teacher makes comes from the iteration's ``rng``
(``poet.curricula.engine.loop``); evaluation episodes have fixed seeds
(``Environment.evaluation_episodes``), so scores are a pure function of
the agents and envs.
"""

from __future__ import annotations

import numpy as np

from poet.curricula.engine.scoring import EpisodeJob, ScoreTable, run_jobs, score_agents
from poet.curricula.interface.teacher import Lesson, Rollout, StepResult
from poet.curricula.parts.archive import Archive
from poet.curricula.parts.environment import Environment
from poet.curricula.parts.population import Agent
from poet.learner.ars import Pair, ars_iteration
from poet.records.budget import PURPOSES, Budget


def iteration_rng(seed: int, iteration: int, purpose: int = 0) -> np.random.Generator:
    """The generator of a teacher's random choices in ``iteration`` (a pure function of seed, iteration and
    purpose), so a resumed run, or the gymnasium wrapper, draws what an uninterrupted run would."""
    return np.random.default_rng([int(seed), int(iteration), int(purpose), 0xC0DE])


class School:
    """One run's services to its teacher.  ``iteration`` is the engine's current iteration; ``ars_step`` the
    number of ARS steps taken (it seeds the next step's directions).  ``scoring``: whether the teacher scores
    agents itself (a ``ScoresAgents`` teacher); ``score`` refuses to otherwise."""

    def __init__(self, *, config, seed: int, pool, budget: Budget, archive: Archive, init_agent: Agent | None,
                 grid: list[dict] = (), scoring: bool = False):
        self.config, self.seed, self.pool, self.scoring = config, int(seed), pool, bool(scoring)
        self.budget, self.archive, self.grid = budget, archive, list(grid)
        self._init_agent = init_agent
        self.iteration = 0
        self.ars_step = 0
        self.shaping = config.shaping()
        self.training_settings = config.training_settings()
        self.evaluation_settings = config.evaluation_settings()

    # ------------------------------------------------------------ envs and agents
    def init_agent(self, name: str) -> Agent:
        """A copy of the init policy named ``name``."""
        return self._init_agent.copy(name=name)

    def make_env(self, encoding, *, parent: int | None = None, name: str = "", terrain_seeds: int = 0) -> Environment:
        """An env with a new id from the archive (``Archive.new_id``) and ``terrain_seeds`` terrain seeds (0 =
        the config's ``terrain_seeds_per_env``) drawn from (run seed, id); not added."""
        return Environment.make(self.archive.new_id(), encoding, run_seed=self.seed,
                                parent=parent, created=self.iteration, name=name,
                                seeds_per_env=terrain_seeds or self.config.terrain_seeds_per_env)

    def admit(self, lesson: Lesson, *, retire_the_rest: bool) -> Lesson:
        """The engine's books for a teacher's lesson, as it will run: the lesson's envs not archived yet are
        added (in the lesson's order), asked-for retired ones made active again and, with
        ``retire_the_rest``, the active envs it does not train on retired; a one-step lesson repeated for
        ``config.ars_steps`` steps (``Lesson.repeat``)."""
        steps = lesson.steps
        if len(steps) == 1 and lesson.repeat:
            steps = [list(steps[0]) for _ in range(self.config.ars_steps)]
        asked = {env.id: env for step in steps for trainee in step for env in trainee.envs}
        if retire_the_rest:
            for env_id in self.archive.active_ids():
                if env_id not in asked:
                    self.archive.retire(env_id)
        for env_id, env in asked.items():
            if env_id not in self.archive:
                self.archive.add(env)
            elif retire_the_rest:
                self.archive.activate(env_id)
        return Lesson(steps, repeat=False)

    # ------------------------------------------------------------ scores
    def score(self, agents: list[Agent], envs: list[Environment], *, purpose: str, episodes: int = 0) -> ScoreTable:
        """Every agent on every env, ``episodes`` fixed episodes each (0 = ``eval_episodes``), in one batch;
        the steps are charged to ``purpose`` (evaluation, criterion or transfer)."""
        self._check_scoring()
        code = PURPOSES.index(purpose)
        table = score_agents(self.pool, agents, envs, episodes=episodes or self.config.eval_episodes,
                             run_seed=self.seed, purpose=code, settings=self.evaluation_settings,
                             shaping=self.shaping)
        self.budget.add(purpose, table.steps)
        return table

    def score_pairs(self, agents: list[Agent], envs: list[Environment], *, purpose: str,
                    fresh: bool = False) -> np.ndarray:
        """Scores (n,) of agent i on env i only, in one batch; charged to ``purpose``.

        ``fresh``: on a second set of fixed episodes, not the ones ``score`` uses for ``purpose``.
        """
        self._check_scoring()
        code = PURPOSES.index(purpose) + (len(PURPOSES) if fresh else 0)
        jobs = [EpisodeJob(i, env.encoding, terrain_seed, seed)
                for i, env in enumerate(envs)
                for seed, terrain_seed in env.evaluation_episodes(self.seed, self.config.eval_episodes, purpose=code)]
        outcomes, steps = run_jobs(self.pool, agents, jobs, settings=self.evaluation_settings, shaping=self.shaping)
        self.budget.add(purpose, steps)
        return np.array([o.objective for o in outcomes]).reshape(len(envs), -1).mean(axis=1)

    def _check_scoring(self) -> None:
        if not self.scoring:
            raise TypeError("this teacher scores agents but is not a ScoresAgents teacher "
                            "(poet.curricula.interface.teacher.ScoresAgents)")

    # ------------------------------------------------------------ training
    def train(self, lesson: Lesson) -> list[list[StepResult]]:
        """Run the lesson's ARS steps in order (each step's trainees in one batch), updating the agents in
        place and charging the steps to optimisation (a scoring trainee, ``learn=False``: its agent unchanged,
        the steps charged to evaluation); ``results[k][i]`` is step k's trainee i."""
        results = []
        for step in lesson.steps:
            pairs = [Pair(t.agent.params, t.agent.stats, settings=self.training_settings, shaping=self.shaping,
                          envs=tuple((env.encoding, env.terrain_seeds) for env in t.envs)) for t in step]
            updates = ars_iteration(self.pool, pairs, config=self.config.ars, run_seed=self.seed,
                                    iteration=self.ars_step)
            self.ars_step += 1
            done = []
            for trainee, update in zip(step, updates):
                if trainee.learn:
                    trainee.agent.params, trainee.agent.stats = update.params, update.stats
                self.budget.add("optimisation" if trainee.learn else "evaluation", update.env_steps)
                per_direction = self.config.ars.episodes_per_direction  # probes (episodes) per direction
                rollouts = tuple(
                    Rollout(trainee.envs[d.env].id, d.terrain_seed, float(d.objective[k]), float(d.reward[k]),
                            float(d.distance[k]), bool(d.fell[k]), probe // per_direction, sign, bool(d.kicked[k]))
                    for probe, d in enumerate(update.directions) for k, sign in ((0, 1), (1, -1)))
                norms: dict[int, float] = {}
                for env, norm in zip(trainee.envs, update.env_update_norms):
                    norms[env.id] = max(norms.get(env.id, 0.0), norm)  # an env listed twice: its larger share
                done.append(StepResult(trainee.agent.copy(), rollouts, update.update_norm, update.env_steps, norms))
            results.append(done)
        return results


def lesson_numbers(results: list[list[StepResult]]) -> dict:
    """``metrics.csv``'s training columns from a lesson's results: the mean objective over all its rollouts,
    the best trainee's mean objective in any step, and the falls among all rollouts."""
    objectives = [r.objective for step in results for result in step for r in result.rollouts]
    means = [np.mean([r.objective for r in result.rollouts]) for step in results for result in step if result.rollouts]
    return {"rollout_objective_mean": float(np.mean(objectives)) if objectives else float("nan"),
            "rollout_objective_max": float(np.max(means)) if means else float("nan"),
            "rollout_falls": int(sum(r.fell for step in results for result in step for r in result.rollouts))}
