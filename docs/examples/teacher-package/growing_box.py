"""An example teacher from outside poet: one agent on terrains drawn uniformly from the box [0, s]^8, where
the side s grows by ``growth`` each iteration from ``start`` up to 1 (a hand-made ramp of the whole box).

It uses only the public names of ``poet.curricula``; its package declares it in the entry-point group
``poet.teachers`` (pyproject.toml), so once installed, poet finds it by name.
"""

import dataclasses

import numpy as np

from poet.curricula import Agent, Lesson, Report, Teacher, Trainee


@dataclasses.dataclass
class Settings:
    population: int = 8  # terrains per iteration
    start: float = 0.1  # the box's side at iteration 0
    growth: float = 0.02  # added to the side each iteration

    def __post_init__(self):  # checked before a run directory is written
        if self.population < 1:
            raise ValueError("growing-box: population must be at least 1")
        if not (0.0 <= self.start <= 1.0) or self.growth < 0.0:
            raise ValueError("growing-box: start must be in [0, 1] and growth non-negative")


@dataclasses.dataclass
class State:
    agent: Agent
    side: float


class GrowingBox(Teacher):
    name = "growing-box"
    description = "example: one agent on terrains from a box [0, s]^8 whose side s grows each iteration"
    Settings = Settings
    State = State
    budget_scaled = ("population",)  # the budgets' population (2 at smoke, 16 at medium) sets it

    def start(self) -> None:
        self.state = State(self.school.init_agent("generalist"), self.settings.start)

    def ask(self, rng: np.random.Generator) -> Lesson:
        # One ARS step, which the engine repeats for the budget's ars_steps; it archives these terrains and
        # retires the last iteration's.
        envs = [self.school.make_env(rng.uniform(0.0, self.state.side, size=8)) for _ in range(self.settings.population)]
        return Lesson.step([Trainee(self.state.agent, envs)])

    def tell(self, lesson, results) -> Report:
        self.state.side = min(1.0, self.state.side + self.settings.growth)
        return Report(progress={"box_side": self.state.side})

    def agents(self) -> list[Agent]:
        return [self.state.agent]
