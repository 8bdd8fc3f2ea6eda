"""A generalist on the grid (the thesis's Algorithm 2): one agent, trained on one sampled cell at a time.

Start: the pre-trained agent and its score on every grid cell.  Each
iteration: a destination cell (``sampling``: uniform or weighted towards
cells with room to improve), ``ars_steps`` ARS steps of the agent there,
scoring it after each; the agent of the best step is kept if it beats the
cell's score (and the cell's score is raised); otherwise the agent goes
back to what it was before the iteration, as in MAP-Elites.
"""

from __future__ import annotations

import numpy as np

from poet.curricula.grid_sampling import explore, sample_start_and_destination

name = "generalist"
uses_grid = True


def initialise(run, pool):
    from poet.curricula.grid_sampling import grid_initialise

    return grid_initialise(run, pool, with_agents=False)


def iteration(run, pool, state, rng) -> dict:
    scores = state.extras["cell_scores"]
    _, destination = sample_start_and_destination(rng, scores, mode=run.config.sampling, ceiling=state.extras["ceiling"])
    trainee = state.generalist.copy()
    best, row = explore(run, pool, state, [trainee], [destination])
    (score, agent), = best
    improved = score > scores[destination]
    if improved:
        scores[destination] = score
        state.generalist = agent.copy(name="generalist", origin=f"trained on cell {destination} at iteration {state.iteration}")
        state.archive.record_best(state.population.members[destination].env_id, "generalist", score)
    return {**row, "mean_score": float(np.mean(scores)), "max_score": float(np.max(scores)), "transfers": int(improved)}
