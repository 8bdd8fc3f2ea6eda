"""Lessons teachers share: each agent on its own env (``exploration_lesson``: the grid's specialists and
generalist), and one agent over an env list (``generalist_lesson``: the open generalist, terrain levels and the
ramp).

Over an env list, ``sequential`` (the thesis's way): each ARS step on one env of the list,
the envs taken in turn across iterations (``turn`` counts the steps taken
so far).  ``batched``: every step over the whole list, each direction on
one of its envs, rewards centred per env (``poet.learner.ars``).  Both spend the
same steps per iteration.
"""

from __future__ import annotations

from poet.curricula.interface.teacher import Lesson, Trainee

GENERALIST_STEPS = ("sequential", "batched")


def check_generalist_step(mode: str) -> None:
    if mode not in GENERALIST_STEPS:
        raise ValueError(f"generalist_step must be one of {GENERALIST_STEPS}, got {mode!r}")


def generalist_lesson(agent, envs: list, *, steps: int, mode: str, turn: int) -> tuple[Lesson, int]:
    """(the lesson, the turn after it) for ``steps`` ARS steps of ``agent`` over ``envs``."""
    check_generalist_step(mode)
    if mode == "batched":
        return Lesson.repeated([Trainee(agent, list(envs))], steps), turn
    plan = []
    for _ in range(steps):
        plan.append([Trainee(agent, [envs[turn % len(envs)]])])
        turn += 1
    return Lesson(plan), turn


def exploration_lesson(school, agents: list, envs: list) -> Lesson:
    """``ars_steps`` ARS steps of each agent on its destination env, all agents in one batch per step."""
    return Lesson.repeated([Trainee(agent, [env]) for agent, env in zip(agents, envs)], school.config.ars_steps)
