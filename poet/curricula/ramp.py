"""A roughness ramp (the biped-curriculum report): from flat ground towards a target, step by step on success.

Lines from flat ground to targets: by default one per terrain type, to
the grid's hardest terrain of that type; with ``ramp_target`` (``poet run
ramp --target ENC``) one line to that encoding.  Start: the pre-trained
agent at position 0 of every line.  Each iteration: an env list of
``population`` slots cycling over the lines, each at its line's current
point; ``ars_steps`` ARS steps over the list (``generalist_step``, as the
open generalist); then the agent is
evaluated at every line's point and a line moves ``ramp_step`` towards
its target when the agent walked at least ``ramp_success_m`` there without
falling (``progression.ramp_advance``; it never goes back).  Each new point
enters the archive with the point before it as its parent.
"""

from __future__ import annotations

from terrains import FLAT

name = "ramp"
uses_grid = True  # the default targets are the grid's hardest cells


def targets(run) -> list[tuple]:
    if run.config.ramp_target:
        from poet.curricula.engine import parse_target

        return [parse_target(run.config.ramp_target)]
    hardest = {}
    for cell in run.grid:
        if cell["type"] not in hardest or cell["level"] > hardest[cell["type"]]["level"]:
            hardest[cell["type"]] = cell
    return [tuple(cell["encoding"]) for _, cell in sorted(hardest.items())]


def initialise(run, pool):
    from poet.curricula.population import Member, Population

    lines = targets(run)
    state = run.new_state(Population(len(lines)), generalist=run.init_agent("generalist"))
    flat = run.make_env(state, FLAT, name="flat")
    state.archive.add(flat)
    for _ in lines:  # member i: line i's current point
        state.population.add(Member(flat.id, None))
    state.extras["ramp_positions"] = [0.0] * len(lines)
    return state


def iteration(run, pool, state, rng) -> dict:
    from poet.curricula.population import Member
    from poet.curricula.progression import ramp_advance, ramp_encoding

    positions = state.extras["ramp_positions"]
    members = state.population.members
    points = [state.archive.env(member.env_id) for member in members]
    envs = [points[slot % len(points)] for slot in range(run.config.population)]
    row = run.generalist_steps(pool, state, envs)
    table = run.score(pool, state, [state.generalist], points, purpose="evaluation")
    moved = 0
    for index, target in enumerate(targets(run)):
        here = points[index]
        state.archive.record_best(here.id, "generalist", float(table.score[0, index]))
        position = ramp_advance(positions[index], distance=float(table.distance[0, index]),
                                fell=float(table.fell[0, index]), step=run.config.ramp_step,
                                success_m=run.config.ramp_success_m)
        if position != positions[index]:
            env = run.make_env(state, ramp_encoding(target, position), parent=here.id,
                               name=f"{_line_name(target)}_{position:.2f}")
            state.archive.add(env, criterion_score=float(table.score[0, index]))
            members[index] = Member(env.id, None)
            positions[index] = position
            moved += 1
            if here.id not in state.population.env_ids():  # flat ground stays active while a line still starts there
                state.archive.retire(here.id)
    progress = {_line_name(target): position for target, position in zip(targets(run), positions)}
    return {**row, "mean_score": float(table.score.mean()), "max_score": float(table.score.max()), "admitted": moved,
            "progress": progress}


def _line_name(target) -> str:
    from poet.curricula.sources import dominant_type

    return f"ramp_{dominant_type(target)}"
