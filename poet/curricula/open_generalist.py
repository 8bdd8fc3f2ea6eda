"""Open-ended generalist (the thesis's Algorithm 5): one agent, POET-style terrain generation.

Start: the pre-trained agent and an env list of ``population`` copies of
flat ground.  Each iteration: mutate the list's envs into children, admit
the most novel child the agent passes the minimal criterion on, drop the
oldest env when the list is over capacity, then train the agent on the
list: with ``generalist_step = "sequential"`` (the default; the thesis
trains on each env in turn) ``ars_steps`` ARS steps each on one env of the
list, taking the envs in turn across iterations, or with ``"batched"``
``ars_steps`` batched steps (each direction on one env of the list, rewards
centred per env).  Both spend
the same steps per iteration, so they admit children at the same pace and
differ only in what one ARS step sees.
"""

from __future__ import annotations

from poet.curricula.open_ended import admit_child, retire_if_unused
from poet.curricula.population import Member, Population
from terrains import FLAT

name = "open-generalist"
uses_grid = False


def initialise(run, pool):
    state = run.new_state(Population(run.config.population), generalist=run.init_agent("generalist"))
    flat = run.make_env(state, FLAT, name="flat")
    state.archive.add(flat)
    for _ in range(run.config.population):
        state.population.add(Member(flat.id, None))
    return state


def iteration(run, pool, state, rng) -> dict:
    agent = state.generalist
    child, _ = admit_child(run, pool, state, rng, [agent])
    if child is not None:
        retire_if_unused(state, state.population.add(Member(child.id, None)))
    row = run.generalist_steps(pool, state, [state.archive.env(i) for i in state.population.env_ids()])
    return {**row, "admitted": int(child is not None)}
