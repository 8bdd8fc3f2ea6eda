"""Open-ended POET (the thesis's Algorithm 3): a population of (env, agent) pairs that coevolve.

Start: ``population`` copies of (flat ground, the pre-trained agent).  Each
iteration: mutate the active envs into children, admit the most novel child
that passes the minimal criterion with its best agent (a copy of that
agent joins as its pair), retire the oldest pair when over capacity (its env
stays in the archive), ``ars_steps`` ARS steps for all pairs in one batch,
and every ``transfer_every`` iterations the transfers.
"""

from __future__ import annotations

from poet.curricula.open_ended import admit_child, retire_if_unused
from poet.curricula.population import Member, Population
from poet.curricula.transfers import attempt_transfers
from terrains import FLAT

name = "open-poet"
uses_grid = False


def new_agent_name(state) -> str:
    number = state.extras.get("next_agent", 0)
    state.extras["next_agent"] = number + 1
    return f"agent_{number:03d}"


def initialise(run, pool):
    state = run.new_state(Population(run.config.population))
    flat = run.make_env(state, FLAT, name="flat")
    state.archive.add(flat)
    for _ in range(run.config.population):
        state.population.add(Member(flat.id, run.init_agent(new_agent_name(state))))
    return state


def iteration(run, pool, state, rng) -> dict:
    agents = state.population.agents()
    child, best = admit_child(run, pool, state, rng, agents)
    if child is not None:
        agent = agents[best].copy(name=new_agent_name(state), origin=f"{agents[best].name} at iteration {state.iteration}")
        retire_if_unused(state, state.population.add(Member(child.id, agent)))
    members = state.population.members
    row = run.ars_steps(pool, state, [m.agent for m in members], [[state.archive.env(m.env_id)] for m in members])
    transfers = []
    if (state.iteration + 1) % run.config.transfer_every == 0:
        transfers = attempt_transfers(run, pool, state)
    return {**row, "admitted": int(child is not None), "transfers": sum(t["taken"] for t in transfers),
            "transfer_log": transfers}
