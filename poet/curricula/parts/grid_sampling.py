"""Sampling for the grid algorithms (1 and 2): a start agent and a destination cell.

``uniform``: every cell alike.  ``weighted`` (the thesis's particle-filter
idea): a cell is drawn with probability proportional to its room to
improve, ``max(ceiling - score, 0)``, plus a floor so no cell is never
drawn; ``ceiling`` is the score on flat ground (what walking well earns).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from poet.curricula.parts.population import Agent

SAMPLING_MODES = ("uniform", "weighted")


@dataclasses.dataclass
class SamplingSettings:
    sampling: str = "uniform"  # the destination cell: "uniform" or "weighted"

    def __post_init__(self):
        if self.sampling not in SAMPLING_MODES:
            raise ValueError(f"sampling must be one of {SAMPLING_MODES}")


@dataclasses.dataclass
class GridScores:
    """The best score reached on each grid cell (n,), and ``ceiling``, the init agent's score on flat ground."""

    cells: list[float]
    ceiling: float


def cell_probabilities(scores, *, mode: str, ceiling: float, floor: float = 0.05) -> np.ndarray:
    """Probabilities (n,) of drawing each cell given its score (n,)."""
    scores = np.asarray(scores, dtype=np.float64)
    if mode == "uniform":
        return np.full(len(scores), 1.0 / len(scores))
    if mode != "weighted":
        raise ValueError(f"unknown sampling mode {mode!r}; choose from {SAMPLING_MODES}")
    room = np.maximum(ceiling - scores, 0.0)
    weights = room / room.sum() if room.sum() > 0 else np.full(len(scores), 1.0 / len(scores))
    weights = weights + floor / len(scores)
    return weights / weights.sum()


def sample_start_and_destination(rng: np.random.Generator, scores, *, mode: str, ceiling: float) -> tuple[int, int]:
    """(start cell, destination cell): the start uniformly, the destination by ``mode``."""
    start = int(rng.integers(0, len(scores)))
    destination = int(rng.choice(len(scores), p=cell_probabilities(scores, mode=mode, ceiling=ceiling)))
    return start, destination


def best_of_exploration(school, envs: list, results) -> list[tuple[float, Agent]]:
    """Per explored agent, the best (score, agent) over the lesson's steps: after every step each agent is
    scored on its destination (``evaluation`` episodes), as MAP-Elites keeps the best it has seen."""
    best = [(float("-inf"), None)] * len(envs)
    for step in results:
        scores = school.score_pairs([r.agent for r in step], envs, purpose="evaluation")
        for index, (result, score) in enumerate(zip(step, scores)):
            if score > best[index][0]:
                best[index] = (float(score), result.agent.copy())
    return best


def grid_start(school, *, with_agents: bool) -> tuple[list[int], list, GridScores]:
    """Envs from the grid in the archive (one per cell, with a copy of the init agent each, or none), and the
    init agent's score on every cell and on flat ground; returns (env ids by cell, agents by cell or Nones,
    the scores)."""
    envs, agents = [], []
    for cell in school.grid:
        env = school.make_env(cell["encoding"], name=cell["name"])
        school.archive.add(env)
        envs.append(env)
        agents.append(school.init_agent(f"cell_{cell['name']}") if with_agents else None)
    # The cells and, for weighted sampling, flat ground (what walking well earns), in one batch.
    flat = school.make_env((0.0,) * 8)
    table = school.score([school.init_agent("init")], envs + [flat], purpose="evaluation")
    scores = GridScores([float(s) for s in table.score[0, :-1]], float(table.score[0, -1]))
    school.archive.release(flat.id)  # scored, not trained on
    for index, env in enumerate(envs):
        school.archive.record_best(env.id, "init", scores.cells[index])
    return [env.id for env in envs], agents, scores
