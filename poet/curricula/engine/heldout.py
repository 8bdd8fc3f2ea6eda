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

TEST_COLUMNS = ("iteration", "env_steps", "agent", "terrain", "terrain_seed", "episode", "reward", "distance_m",
                "fell", "final_heading_deg", "test_set", "at_budget")


def test_summary(rows, *, iteration: int, episodes_per_terrain: int) -> dict:
    """The run's test score from one test's ``test.csv`` rows (``TEST_COLUMNS`` order).

    The same answer as ``poet plot compare`` (``poet.curricula.engine.heldout.answers``): one
    agent answers for itself; a population answers each test episode with the
    agent best on the episodes sharing neither its terrain seed nor its
    episode index, so that the number a run prints is not the best of many
    noisy means.  Returns the mean distance over terrains and the falls
    among the answering episodes (``episodes_per_terrain`` per terrain).
    """
    import pandas as pd

    answer = answers(pd.DataFrame(rows, columns=list(TEST_COLUMNS)))
    return {"iteration": iteration, "distance": float(answer["distance_m"].mean()),
            "falls": int(round(float(answer["fell"].sum()) * episodes_per_terrain))}


def answers(test):
    """Per (iteration, env_steps, terrain): the reward, distance and fall share of the run's answer there.

    A single agent answers for itself.  In a population, picking the agent
    with the best test score and reporting that same score would reward
    luck (the best of 32 noisy means is high even if all are equal), so each
    test episode (a terrain seed and an episode index) is answered by the
    agent that did best on the episodes that share neither its terrain seed
    nor its episode index, and the answers are averaged (cross-fitting).
    Both are excluded because the test reuses an episode seed on every
    terrain seed, and a terrain without randomness (plain stairs) gives the
    same height map on every seed: there the episode on the next seed is a
    copy, not a held-out one.  With too few episodes to exclude both, only
    the terrain seed (then only the episode index) is excluded; with one
    episode the best agent's own score is used (optimistic for
    populations).  A run's ``metrics.csv`` columns ``test_distance_m`` and
    ``test_falls`` are this answer too (``test_summary``).
    """
    import pandas as pd

    columns = [c for c in ("reward", "distance_m", "fell", "success") if c in test]
    out = []
    for (iteration, steps, terrain), group in test.groupby(["iteration", "env_steps", "terrain"], sort=False):
        if group["agent"].nunique() == 1:
            values = group[columns].mean()
        else:
            parts = []
            for (seed, episode), held in group.groupby(["terrain_seed", "episode"], sort=True):
                other_seed, other_episode = group["terrain_seed"] != seed, group["episode"] != episode
                for mask in (other_seed & other_episode, other_seed, other_episode, group["agent"].notna()):
                    if mask.any():
                        break
                chosen = group[mask].groupby("agent")["distance_m"].mean().idxmax()
                parts.append(held[held["agent"] == chosen][columns].mean())
            values = pd.concat(parts, axis=1).mean(axis=1)
        out.append({"iteration": iteration, "env_steps": steps, "terrain": terrain, **values.to_dict()})
    return pd.DataFrame(out)


def test_scalars(rows, *, prefix: str = "test") -> dict:
    """One test's numbers per test set, as the run's answers (``answers``) give them:
    ``{prefix}/{test set}/distance_m``, ``/success`` and ``/falls`` (the share of answering episodes that fell)."""
    import pandas as pd

    from poet.analysis.metrics import success

    test = pd.DataFrame(rows, columns=list(TEST_COLUMNS))
    for column in ("iteration", "env_steps", "terrain_seed", "episode", "distance_m", "fell", "reward"):
        test[column] = pd.to_numeric(test[column])  # rows read back from test.csv are strings
    test["success"] = success(test["distance_m"], test["fell"])
    out = {}
    for test_set, own in test.groupby("test_set", sort=False):
        answer = answers(own)
        out.update({f"{prefix}/{test_set}/distance_m": float(answer["distance_m"].mean()),
                    f"{prefix}/{test_set}/success": float(answer["success"].mean()),
                    f"{prefix}/{test_set}/falls": float(answer["fell"].mean())})
    return out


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
