"""Domain randomisation, the baseline of the environment-design literature: no curriculum at all.

Start: the pre-trained agent.  Each iteration: ``population`` terrains
drawn afresh from the random box (``RandomBox``: each type present with
probability ``random_type_probability``, its parameters uniform), then
``ars_steps`` batched ARS steps over them (each direction on one of them,
rewards centred per terrain).  With ``region`` (a shipped region's name,
such as ``hard``, or a region file) the terrains are drawn uniformly from
that box of the encoding space instead: domain randomisation on a target.  The drawn terrains go into the archive (so
``poet archive`` shows what it trained on) and are retired the next
iteration.  Every curriculum's claim is its margin over this one at equal
env steps.
"""

from __future__ import annotations

import dataclasses

from poet.curricula.interface.teacher import Lesson, Report, Teacher, Trainee
from poet.curricula.parts.population import Agent
from poet.curricula.parts.sources import BoxSettings


@dataclasses.dataclass
class Settings(BoxSettings):
    population: int = 8  # terrains per iteration

    def __post_init__(self):
        if self.population < 1:
            raise ValueError("population must be at least 1")
        BoxSettings.__post_init__(self)


@dataclasses.dataclass
class State:
    generalist: Agent


class DomainRandomisation(Teacher):
    name = "random"
    description = "baseline: one agent on terrains drawn at random each iteration (domain randomisation)"
    Settings = Settings
    State = State
    budget_scaled = ("population",)

    def start(self) -> None:
        self.state = State(self.school.init_agent("generalist"))

    def ask(self, rng):
        archive, box = self.school.archive, self.settings.box()
        for env_id in archive.active_ids():
            archive.retire(env_id)
        envs = []
        for _ in range(self.settings.population):
            env = self.school.make_env(box.draw(rng))
            archive.add(env)
            envs.append(env)
        return Lesson.repeated([Trainee(self.state.generalist, envs)], self.school.config.ars_steps)

    def tell(self, lesson, results) -> Report:
        return Report()

    def agents(self):
        return [self.state.generalist]
