"""Close-ended POET (the thesis's Algorithm 4): POET's pairs and transfers on a fixed, hand-made curriculum.

Start: one pair per grid cell (``population`` cells spread evenly over the
grid when it is smaller than the grid), each with a copy of the pre-trained
agent.  Each iteration: ``ars_steps`` ARS steps for all pairs in one batch,
and every ``transfer_every`` iterations the transfers.  No envs are added.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from poet.curricula.interface.teacher import Report, ScoresAgents
from poet.curricula.parts.population import Member, Population
from poet.curricula.parts.transfers import TRANSFER_COLUMNS, TransferSettings, transfers_due
from poet.curricula.teachers.open_poet import pair_lesson


@dataclasses.dataclass
class Settings(TransferSettings):
    population: int = 8  # grid cells, spread evenly, when fewer than the grid's

    def __post_init__(self):
        super().__post_init__()
        if self.population < 1:
            raise ValueError("population must be at least 1")


@dataclasses.dataclass
class State:
    pairs: Population


class ClosePoet(ScoresAgents):
    name = "close-poet"
    description = "Alg. 4: POET's pairs and transfers on the fixed grid"
    Settings = Settings
    State = State
    keeps_own_archive = True
    budget_scaled = ("population", "transfer_every")
    uses_grid = True
    logs = {"transfers": TRANSFER_COLUMNS}

    def start(self) -> None:
        school = self.school
        cells = school.grid
        if self.settings.population < len(cells):
            cells = [cells[int(i)] for i in np.linspace(0, len(cells) - 1, self.settings.population).round()]
        self.state = State(Population(len(cells)))
        for cell in cells:
            env = school.make_env(cell["encoding"], name=cell["name"])
            school.archive.add(env)
            self.state.pairs.add(Member(env.id, school.init_agent(f"agent_{cell['name']}")))

    def ask(self, rng):
        return pair_lesson(self.school, self.state.pairs)

    def tell(self, lesson, results) -> Report:
        transfers = transfers_due(self.school, self.state.pairs, self.settings)
        return Report(agents_replaced=sum(t["taken"] for t in transfers), logs={"transfers": transfers})

    def agents(self):
        return self.state.pairs.agents()
