"""Scores of agents on envs: one batch of fixed evaluation episodes through the rollout pool.

Used by the minimal criterion, transfers, grid evaluation and the test set.
Agents that act identically (same parameters and statistics) are run once.
The score is the mean over episodes of the optimised objective (the env
reward plus the run's shaping), so ARS, the criterion and transfers judge
by the same number.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from poet.learner.ars import _settings_tuple
from poet.learner.rollout import Shaping
from poet.learner.workers import EpisodeSpec, PolicyBatch


@dataclasses.dataclass
class EpisodeJob:
    """One evaluation episode: agent index, encoding (8,), terrain seed, episode seed, and a label to report."""

    agent: int
    encoding: tuple
    terrain_seed: int
    seed: int
    label: tuple = ()


@dataclasses.dataclass
class ScoreTable:
    """Means over episodes, (n_agents, n_envs): ``score`` (objective), ``reward``, ``distance``, ``fell`` (share)."""

    score: np.ndarray
    reward: np.ndarray
    distance: np.ndarray
    fell: np.ndarray
    steps: int


def run_jobs(pool, agents, jobs: list[EpisodeJob], *, settings: dict, shaping: Shaping) -> tuple[list, int]:
    """Outcomes of ``jobs`` in order, running each distinct agent once per job; and the env steps they took."""
    distinct, index_of = [], {}
    for agent in agents:
        key = agent.fingerprint()
        if key not in index_of:
            index_of[key] = len(distinct)
            distinct.append(agent)
    which = [index_of[a.fingerprint()] for a in agents]
    batch = PolicyBatch(params=tuple(a.params for a in distinct), stats=tuple(a.stats for a in distinct))
    settings = _settings_tuple(settings)
    specs = [EpisodeSpec(policy=which[job.agent], seed=int(job.seed), encoding=tuple(job.encoding),
                         terrain_seed=int(job.terrain_seed), settings=settings, shaping=shaping) for job in jobs]
    position = {}
    for spec in specs:
        position.setdefault(spec, len(position))
    outcomes = pool.run(batch, list(position)) if position else []
    steps = int(sum(o.steps for o in outcomes))
    ordered = [outcomes[position[spec]] for spec in specs]
    return ordered, steps


def score_agents(pool, agents, envs, *, episodes: int, run_seed: int, purpose: int, settings: dict,
                 shaping: Shaping) -> ScoreTable:
    """Every agent on every env (``Environment``), ``episodes`` fixed episodes each, in one batch."""
    jobs = []
    for a in range(len(agents)):
        for e, env in enumerate(envs):
            for seed, terrain_seed in env.evaluation_episodes(run_seed, episodes, purpose=purpose):
                jobs.append(EpisodeJob(a, env.encoding, terrain_seed, seed, (a, e)))
    outcomes, steps = run_jobs(pool, agents, jobs, settings=settings, shaping=shaping)
    shape = (len(agents), len(envs), episodes)
    table = {name: np.array([getattr(o, name) for o in outcomes], dtype=np.float64).reshape(shape).mean(axis=2)
             for name in ("objective", "reward", "distance", "fell")}
    return ScoreTable(table["objective"], table["reward"], table["distance"], table["fell"], steps)
