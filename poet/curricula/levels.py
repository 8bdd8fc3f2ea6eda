"""Terrain levels (the agile-quadruped report's curriculum; legged_gym's terrain levels): promote and demote.

The grid's four types are four ladders of levels 1..8.  Start: the
pre-trained agent at level 1 of every ladder.  Each iteration: an env list
of ``population`` slots, slot i on ladder i mod 4, the first slot of each
ladder at its current level and the others at a level drawn uniformly from
the levels reached (so earlier levels are not forgotten); ``ars_steps``
ARS steps over the list (``generalist_step``, as the open generalist); then the agent is evaluated at each
ladder's current level and promoted or demoted (``progression.next_level``:
at least ``levels_promote_m`` with no fall goes up, below
``levels_demote_m`` or falling in most episodes goes down).
"""

from __future__ import annotations

name = "levels"
uses_grid = True


def ladders(run) -> dict[str, list[int]]:
    """Per terrain type, the grid cell indices by level (levels 1..n, in order)."""
    out: dict[str, list[int]] = {}
    for index, cell in sorted(enumerate(run.grid), key=lambda item: (item[1]["type"], item[1]["level"])):
        out.setdefault(cell["type"], []).append(index)
    return out


def initialise(run, pool):
    from poet.curricula.population import Member, Population

    state = run.new_state(Population(len(run.grid)), generalist=run.init_agent("generalist"))
    for cell in run.grid:
        env = run.make_env(state, cell["encoding"], name=cell["name"])
        state.archive.add(env)
        state.population.add(Member(env.id, None))
    state.extras["levels"] = {kind: 1 for kind in ladders(run)}
    return state


def iteration(run, pool, state, rng) -> dict:
    from poet.curricula.progression import next_level

    ladder = ladders(run)
    kinds = list(ladder)
    levels = state.extras["levels"]
    cells = []
    for slot in range(run.config.population):
        kind = kinds[slot % len(kinds)]
        level = levels[kind] if slot < len(kinds) else int(rng.integers(1, levels[kind] + 1))
        cells.append(ladder[kind][level - 1])

    def env_of(cell: int):
        return state.archive.env(state.population.members[cell].env_id)

    row = run.generalist_steps(pool, state, [env_of(cell) for cell in cells])
    current = [env_of(ladder[kind][levels[kind] - 1]) for kind in kinds]
    table = run.score(pool, state, [state.generalist], current, purpose="evaluation")
    moves = 0
    for index, kind in enumerate(kinds):
        state.archive.record_best(current[index].id, "generalist", float(table.score[0, index]))
        new = next_level(levels[kind], distance=float(table.distance[0, index]), fell=float(table.fell[0, index]),
                         top=len(ladder[kind]), promote_m=run.config.levels_promote_m,
                         demote_m=run.config.levels_demote_m)
        moves += new != levels[kind]
        levels[kind] = new
    return {**row, "mean_score": float(table.score.mean()), "max_score": float(table.score.max()),
            "admitted": moves, "progress": {f"level_{kind}": levels[kind] for kind in kinds}}
