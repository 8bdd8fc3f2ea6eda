"""A generalist on the grid (the thesis's Algorithm 2): one agent, trained on one sampled cell at a time.

Start: the pre-trained agent and its score on every grid cell.  Each
iteration: a destination cell (``sampling``: uniform or weighted towards
cells with room to improve), ``ars_steps`` ARS steps of the agent there,
scoring it after each; the agent of the best step is kept if it beats the
cell's score (and the cell's score is raised); otherwise the agent goes
back to what it was before the iteration, as in MAP-Elites.
"""

from __future__ import annotations

import dataclasses

from poet.curricula.interface.lessons import exploration_lesson
from poet.curricula.interface.teacher import Report, ScoresAgents
from poet.curricula.parts.grid_sampling import (
    GridScores,
    SamplingSettings,
    best_of_exploration,
    grid_start,
    sample_start_and_destination,
)
from poet.curricula.parts.population import Agent
from poet.curricula.teachers.specialists import cell_progress

Settings = SamplingSettings


@dataclasses.dataclass
class State:
    generalist: Agent
    cells: list[int]  # env id by grid cell
    scores: GridScores
    destination: int = 0  # this iteration's cell


class Generalist(ScoresAgents):
    name = "generalist"
    description = "Alg. 2: one agent trained on sampled grid cells"
    Settings = Settings
    State = State
    keeps_own_archive = True
    uses_grid = True

    def start(self) -> None:
        cells, _, scores = grid_start(self.school, with_agents=False)
        self.state = State(self.school.init_agent("generalist"), cells, scores)

    def _env(self):
        return self.school.archive.env(self.state.cells[self.state.destination])

    def ask(self, rng):
        scores = self.state.scores
        _, self.state.destination = sample_start_and_destination(rng, scores.cells, mode=self.settings.sampling,
                                                                 ceiling=scores.ceiling)
        return exploration_lesson(self.school, [self.state.generalist.copy()], [self._env()])

    def tell(self, lesson, results) -> Report:
        state = self.state
        (score, agent), = best_of_exploration(self.school, [self._env()], results)
        improved = score > state.scores.cells[state.destination]
        if improved:
            state.scores.cells[state.destination] = score
            state.generalist = agent.copy(name="generalist", origin=f"trained on cell {state.destination} at "
                                                                    f"iteration {self.school.iteration}")
            self.school.archive.record_best(self._env().id, "generalist", score)
        return Report(agents_replaced=int(improved), progress=cell_progress(state.scores))

    def agents(self):
        return [self.state.generalist]
