"""Close-ended POET (the thesis's Algorithm 4): POET's pairs and transfers on a fixed, hand-made curriculum.

Start: one pair per grid cell (``population`` cells spread evenly over the
grid when it is smaller than the grid), each with a copy of the pre-trained
agent.  Each iteration: ``ars_steps`` ARS steps for all pairs in one batch,
and every ``transfer_every`` iterations the transfers.  No envs are added.
"""

from __future__ import annotations

import numpy as np

from poet.curricula.population import Member, Population
from poet.curricula.transfers import attempt_transfers

name = "close-poet"
uses_grid = True


def initialise(run, pool):
    cells = run.grid
    if run.config.population < len(cells):
        cells = [cells[int(i)] for i in np.linspace(0, len(cells) - 1, run.config.population).round()]
    state = run.new_state(Population(len(cells)))
    for cell in cells:
        env = run.make_env(state, cell["encoding"], name=cell["name"])
        state.archive.add(env)
        state.population.add(Member(env.id, run.init_agent(f"agent_{cell['name']}")))
    return state


def iteration(run, pool, state, rng) -> dict:
    members = state.population.members
    row = run.ars_steps(pool, state, [m.agent for m in members], [[state.archive.env(m.env_id)] for m in members])
    transfers = []
    if (state.iteration + 1) % run.config.transfer_every == 0:
        transfers = attempt_transfers(run, pool, state)
    return {**row, "transfers": sum(t["taken"] for t in transfers), "transfer_log": transfers}
