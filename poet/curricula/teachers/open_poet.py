"""Open-ended POET (the thesis's Algorithm 3): a population of (env, agent) pairs that coevolve.

Start: ``population`` copies of (flat ground, the pre-trained agent).  Each
iteration: mutate the active envs into children, admit the most novel child
that passes the minimal criterion with its best agent (a copy of that
agent joins as its pair), retire the oldest pair when over capacity (its env
stays in the archive), ``ars_steps`` ARS steps for all pairs in one batch,
and every ``transfer_every`` iterations the transfers.
"""

from __future__ import annotations

import dataclasses

from poet.curricula.interface.teacher import Lesson, Report, ScoresAgents, Trainee
from poet.curricula.parts.open_ended import Admission, OpenEndedSettings, admit_child, retire_if_unused
from poet.curricula.parts.population import Member, Population
from poet.curricula.parts.transfers import TRANSFER_COLUMNS, TransferSettings, transfers_due
from terrains import FLAT


@dataclasses.dataclass
class Settings(OpenEndedSettings, TransferSettings):
    def __post_init__(self):
        OpenEndedSettings.__post_init__(self)
        TransferSettings.__post_init__(self)


@dataclasses.dataclass
class State:
    pairs: Population  # (env, agent) members
    next_agent: int = 0  # the number in the next agent's name
    admission: Admission = dataclasses.field(default_factory=Admission)


def pair_lesson(school, pairs: Population) -> Lesson:
    """``ars_steps`` ARS steps of every pair's agent on its env, all pairs in one batch per step."""
    trainees = [Trainee(m.agent, [school.archive.env(m.env_id)]) for m in pairs.members]
    return Lesson.repeated(trainees, school.config.ars_steps)


class OpenPoet(ScoresAgents):
    name = "open-poet"
    description = "Alg. 3: POET, envs and agents coevolve (mutation, minimal criterion, novelty, transfers)"
    Settings = Settings
    State = State
    keeps_own_archive = True
    archive_columns = ("novelty", "criterion_score")
    budget_scaled = ("population", "children", "transfer_every")
    logs = {"transfers": TRANSFER_COLUMNS}

    def _agent_name(self) -> str:
        number = self.state.next_agent
        self.state.next_agent += 1
        return f"agent_{number:03d}"

    def start(self) -> None:
        school = self.school
        flat = school.make_env(FLAT, name="flat")
        school.archive.add(flat)
        self.state = State(Population(self.settings.population))
        for _ in range(self.settings.population):
            self.state.pairs.add(Member(flat.id, school.init_agent(self._agent_name())))

    def ask(self, rng):
        state, school = self.state, self.school
        agents = state.pairs.agents()
        child, best, state.admission = admit_child(school, rng, agents, state.pairs.env_ids(), self.settings)
        if child is not None:
            agent = agents[best].copy(name=self._agent_name(), origin=f"{agents[best].name} at iteration {school.iteration}")
            retire_if_unused(school.archive, state.pairs, state.pairs.add(Member(child.id, agent)))
        return pair_lesson(school, state.pairs)

    def tell(self, lesson, results) -> Report:
        transfers = transfers_due(self.school, self.state.pairs, self.settings)
        return Report(agents_replaced=sum(t["taken"] for t in transfers), logs={"transfers": transfers},
                      progress={"criterion_passed": self.state.admission.passed})

    def agents(self):
        return self.state.pairs.agents()

    def active_env_ids(self):
        return sorted(set(self.state.pairs.env_ids()))
