"""The held-out test sets of a curriculum run: the periodic test and the budget test, into ``test.csv``.

Not charged to the budget, so a run's budget buys the same learning
whatever its test schedule.  Every ``test_every`` iterations: the
hand-made set on ``test_terrain_seeds`` terrain seeds and the broad set's
first ``broad_test_terrains`` terrains; at the budget (the agents of the
last iteration that ended within it) both sets whole.
"""

from __future__ import annotations

import csv

from poet.curricula.engine.scoring import EpisodeJob, run_jobs
from poet.curricula.parts.environment import derived_seed
from poet.records.scores import TEST_COLUMNS, answers, test_scalars, test_summary  # noqa: F401 (the engine's names)


class HeldOutTests:
    """The run's two test sets (lists of terrains with ``name``, ``encoding``, ``seed``) and how to run them."""

    def __init__(self, *, config, seed: int, handmade: list[dict], broad: list[dict], path):
        self.config, self.seed, self.handmade, self.broad, self.path = config, int(seed), handmade, broad, path
        self.taken: list[tuple[int, list]] = []  # (env steps, rows) of each test since ``take_results``

    def terrains(self, *, whole: bool = False) -> list[tuple[str, dict, int]]:
        """(test set name, terrain, terrain seeds) of a periodic test, or of the budget test (``whole``)."""
        broad = self.broad if whole else self.broad[: self.config.broad_test_terrains]
        return ([("handmade", terrain, self.config.test_terrain_seeds) for terrain in self.handmade]
                + [("broad", terrain, 1) for terrain in broad])

    def run(self, pool, agents, *, iteration: int, env_steps: int, at_budget: bool = False, terrains=None):
        """Every distinct agent on every test terrain and terrain seed; rows appended to ``test.csv``.

        Returns (env steps taken, the hand-made set's summary or None for the budget test).
        """
        config = self.config
        shared = config.test_episode_seeds == "shared"
        jobs = []
        for a, agent in enumerate(agents):
            for test_set, terrain, seeds in (self.terrains() if terrains is None else terrains):
                for k in range(seeds):
                    for episode in range(config.test_episodes):
                        index = episode if shared else k * config.test_episodes + episode
                        jobs.append(EpisodeJob(a, tuple(terrain["encoding"]), terrain["seed"] + k,
                                               derived_seed(self.seed, 0x7E57, index),
                                               (agent.name, terrain["name"], terrain["seed"] + k, episode, test_set)))
        outcomes, steps = run_jobs(pool, agents, jobs, settings=config.evaluation_settings(), shaping=config.shaping())
        rows = [[iteration, env_steps, *job.label[:4], round(outcome.reward, 4), round(outcome.distance, 4),
                 int(outcome.fell), round(outcome.final_heading_deg, 2), job.label[4], int(at_budget)]
                for job, outcome in zip(jobs, outcomes)]
        with open(self.path, "a", newline="") as stream:
            csv.writer(stream).writerows(rows)
        self.taken.append((env_steps, rows))
        if at_budget:
            return steps, None
        handmade = [row for row, job in zip(rows, jobs) if job.label[4] == "handmade"]
        return steps, test_summary(handmade, iteration=iteration,
                                   episodes_per_terrain=config.test_terrain_seeds * config.test_episodes)

    def take_results(self) -> list[tuple[int, list]]:
        """(env steps, ``test.csv`` rows) of each test run since the last call, for the run's event files."""
        taken, self.taken = self.taken, []
        return taken

    def rows_of(self, iteration: int) -> list:
        """Every ``test.csv`` row of the tests at ``iteration`` (as the file holds them: strings)."""
        with open(self.path, newline="") as stream:
            return [row for row in csv.reader(stream) if row and row[0] == str(iteration)]

    def missing_at_budget(self, iteration: int) -> list:
        """The terrains the budget test of ``iteration`` still lacks: all, less a periodic test taken there."""
        tested = iteration % self.config.test_every == 0
        already = {(name, terrain["name"]) for name, terrain, _ in self.terrains()} if tested else set()
        return [item for item in self.terrains(whole=True) if (item[0], item[1]["name"]) not in already]
