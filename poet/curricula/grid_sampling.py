"""Sampling for the grid algorithms (1 and 2): a start agent and a destination cell.

``uniform``: every cell alike.  ``weighted`` (the thesis's particle-filter
idea): a cell is drawn with probability proportional to its room to
improve, ``max(ceiling - score, 0)``, plus a floor so no cell is never
drawn; ``ceiling`` is the score on flat ground (what walking well earns).
"""

from __future__ import annotations

import numpy as np

SAMPLING_MODES = ("uniform", "weighted")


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


def explore(run, pool, state, agents: list, destinations: list[int]) -> tuple[list, dict]:
    """``ars_steps`` ARS steps of each agent on its destination cell, all in one batch per step.

    After every step each agent is scored on its destination; returns per
    agent the best (score, copy of the agent at that step) seen, and the
    last step's optimisation numbers.
    """
    envs = [state.archive.env(state.population.members[d].env_id) for d in destinations]
    best = [(float("-inf"), None)] * len(agents)
    row = {}
    for _ in range(run.config.ars_steps):
        row = run.ars_steps(pool, state, agents, [[env] for env in envs], steps=1)
        scores = run.score_pairs(pool, state, agents, envs, purpose="evaluation")
        for index, (agent, score) in enumerate(zip(agents, scores)):
            if score > best[index][0]:
                best[index] = (float(score), agent.copy())
    return best, row


def grid_initialise(run, pool, *, with_agents: bool):
    """Envs from the grid, one member per cell (with a copy of the pre-trained agent each, or none), cell scores."""
    from poet.curricula.population import Member, Population

    generalist = None if with_agents else run.init_agent("generalist")
    state = run.new_state(Population(len(run.grid)), generalist=generalist)
    for cell in run.grid:
        env = run.make_env(state, cell["encoding"], name=cell["name"])
        state.archive.add(env)
        state.population.add(Member(env.id, run.init_agent(f"cell_{cell['name']}") if with_agents else None))
    envs = [state.archive.env(i) for i in state.population.env_ids()]
    # The cells and, for weighted sampling, flat ground (what walking well earns), in one batch.
    flat = run.make_env(state, (0.0,) * 8)
    table = run.score(pool, state, [run.init_agent("init")], envs + [flat], purpose="evaluation")
    state.extras["cell_scores"] = [float(s) for s in table.score[0, :-1]]
    state.extras["ceiling"] = float(table.score[0, -1])
    for index, env in enumerate(envs):
        state.archive.record_best(env.id, "init", state.extras["cell_scores"][index])
    return state
