"""The smallest teacher: one agent, always on flat ground (for the interface's tests)."""

import dataclasses

from poet.curricula.interface.registry import register
from poet.curricula.interface.teacher import Lesson, Report, Teacher, Trainee
from poet.curricula.parts.population import Agent
from terrains import FLAT


@dataclasses.dataclass
class Settings:
    envs: int = 1  # copies of flat ground per step


@dataclasses.dataclass
class State:
    agent: Agent
    told: int = 0  # lessons told so far
    rollouts_seen: int = 0
    distance_seen: float = 0.0


@register
class AlwaysFlat(Teacher):
    name = "always-flat"
    description = "test: one agent on flat ground"
    Settings = Settings
    State = State

    def start(self):
        self.state = State(self.school.init_agent("agent"))

    def _flat(self):
        if not self.school.archive.active_ids():
            self.school.archive.add(self.school.make_env(FLAT, name="flat"))
        return self.school.archive.env(self.school.archive.active_ids()[0])

    def ask(self, rng):
        return Lesson.repeated([Trainee(self.state.agent, [self._flat()] * self.settings.envs)],
                               self.school.config.ars_steps)

    def tell(self, lesson, results):
        self.state.told += 1
        rollouts = [r for step in results for result in step for r in result.rollouts]
        self.state.rollouts_seen += len(rollouts)
        self.state.distance_seen += sum(r.distance for r in rollouts)
        return Report(progress={"rollouts_seen": self.state.rollouts_seen})

    def agents(self):
        return [self.state.agent]
