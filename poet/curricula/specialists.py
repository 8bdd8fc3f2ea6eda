"""Specialists on the grid (the thesis's Algorithm 1): one agent per cell, MAP-Elites style.

Start: every grid cell holds a copy of the pre-trained agent and its score
there.  Each iteration, ``samples_per_iteration`` times in one batch: take a
start cell's agent (uniformly) and a destination cell (``sampling``:
uniform, or weighted towards cells with room to improve), train a copy on
the destination for ``ars_steps`` ARS steps, scoring it there after each;
if its best score beats the destination's, it becomes the destination's
agent.
"""

from __future__ import annotations

import numpy as np

from poet.curricula.grid_sampling import explore, grid_initialise, sample_start_and_destination

name = "specialists"
uses_grid = True


def initialise(run, pool):
    return grid_initialise(run, pool, with_agents=True)


def iteration(run, pool, state, rng) -> dict:
    scores = state.extras["cell_scores"]
    members = state.population.members
    samples = [sample_start_and_destination(rng, scores, mode=run.config.sampling, ceiling=state.extras["ceiling"])
               for _ in range(run.config.samples_per_iteration)]
    trainees = [members[start].agent.copy() for start, _ in samples]
    best, row = explore(run, pool, state, trainees, [destination for _, destination in samples])
    improved = 0
    for (start, destination), (score, agent) in zip(samples, best):
        if score > scores[destination]:  # a later sample to the same cell must beat this one
            scores[destination] = score
            members[destination].agent = agent.copy(
                name=members[destination].agent.name,
                origin=f"{members[start].agent.name} trained on cell {destination} at iteration {state.iteration}")
            state.archive.record_best(members[destination].env_id, members[destination].agent.name, score)
            improved += 1
    return {**row, "mean_score": float(np.mean(scores)), "max_score": float(np.max(scores)), "transfers": improved}
