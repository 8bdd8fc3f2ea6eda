"""Open-ended generalist (the thesis's Algorithm 5): one agent, POET-style terrain generation.

Start: the pre-trained agent and an env list of ``population`` copies of
flat ground.  Each iteration: mutate the list's envs into children, admit
the most novel child the agent passes the minimal criterion on, drop the
oldest env when the list is over capacity, then train the agent on the
list (``generalist_step``, ``poet.curricula.interface.lessons``: sequential by
default, as the thesis trains on each env in turn).
"""

from __future__ import annotations

import dataclasses

from poet.curricula.interface.lessons import check_generalist_step, generalist_lesson
from poet.curricula.interface.teacher import Report, ScoresAgents
from poet.curricula.parts.open_ended import Admission, OpenEndedSettings, admit_child, retire_if_unused
from poet.curricula.parts.population import Agent, Member, Population
from terrains import FLAT


@dataclasses.dataclass
class Settings(OpenEndedSettings):
    # The thesis's way, and the faster of the two at equal env steps (docs/curricula.md, "generalist_step").
    generalist_step: str = "sequential"

    def __post_init__(self):
        super().__post_init__()
        check_generalist_step(self.generalist_step)


@dataclasses.dataclass
class State:
    generalist: Agent
    envs: Population  # the env list, no agents
    turn: int = 0  # sequential steps taken so far
    admission: Admission = dataclasses.field(default_factory=Admission)


class OpenGeneralist(ScoresAgents):
    name = "open-generalist"
    description = "Alg. 5: one agent, POET-style terrain generation"
    Settings = Settings
    State = State
    keeps_own_archive = True
    archive_columns = ("novelty", "criterion_score")
    budget_scaled = ("population", "children")

    def start(self) -> None:
        school = self.school
        flat = school.make_env(FLAT, name="flat")
        school.archive.add(flat)
        envs = Population(self.settings.population)
        for _ in range(self.settings.population):
            envs.add(Member(flat.id, None))
        self.state = State(school.init_agent("generalist"), envs)

    def ask(self, rng):
        state, school = self.state, self.school
        child, _, state.admission = admit_child(school, rng, [state.generalist], state.envs.env_ids(), self.settings)
        if child is not None:
            retire_if_unused(school.archive, state.envs, state.envs.add(Member(child.id, None)))
        envs = [school.archive.env(i) for i in state.envs.env_ids()]
        lesson, state.turn = generalist_lesson(state.generalist, envs, steps=school.config.ars_steps,
                                               mode=self.settings.generalist_step, turn=state.turn)
        return lesson

    def tell(self, lesson, results) -> Report:
        return Report(progress={"criterion_passed": self.state.admission.passed})

    def agents(self):
        return [self.state.generalist]

    def active_env_ids(self):
        return sorted(set(self.state.envs.env_ids()))
