"""Domain randomisation, no curriculum: each iteration one agent trains on ``population`` terrains drawn afresh
from the random box (or uniformly from a ``region``: domain randomisation on a target); the engine archives
them and retires the last iteration's.  Every curriculum's claim is its margin over this one."""

import dataclasses

from poet.curricula import Agent, Lesson, Report, Teacher, Trainee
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
    name, Settings, State, budget_scaled = "random", Settings, State, ("population",)
    description = "baseline: one agent on terrains drawn at random each iteration (domain randomisation)"

    def start(self):
        self.state = State(self.school.init_agent("generalist"))

    def ask(self, rng):
        box = self.settings.box()
        return Lesson.step([Trainee(self.state.generalist, [self.school.make_env(box.draw(rng))
                                                            for _ in range(self.settings.population)])])

    def tell(self, lesson, results):
        return Report()

    def agents(self):
        return [self.state.generalist]
