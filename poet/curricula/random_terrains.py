"""Domain randomisation, the baseline of the environment-design literature: no curriculum at all.

Start: the pre-trained agent.  Each iteration: ``population`` terrains
drawn afresh from the random box (``RandomBox``: each type present with
probability ``random_type_probability``, its parameters uniform), then
``ars_steps`` batched ARS steps over them (each direction on one of them,
rewards centred per terrain).  The drawn terrains go into the archive (so
``poet archive`` shows what it trained on) and are retired the next
iteration.  Every curriculum's claim is its margin over this one at equal
env steps.
"""

from __future__ import annotations

from poet.curricula.sources import RandomBox

name = "random"
uses_grid = False


def initialise(run, pool):
    from poet.curricula.population import Population

    return run.new_state(Population(run.config.population), generalist=run.init_agent("generalist"))


def iteration(run, pool, state, rng) -> dict:
    from poet.curricula.population import Member

    box = RandomBox(run.config.random_type_probability)
    for env_id in state.archive.active_ids():
        state.archive.retire(env_id)
    envs = []
    for _ in range(run.config.population):
        env = run.make_env(state, box.draw(rng))
        state.archive.add(env)
        envs.append(env)
    state.population.members = [Member(env.id, None) for env in envs]
    return run.ars_steps(pool, state, [state.generalist], [envs])
