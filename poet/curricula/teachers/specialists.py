"""Specialists on the grid (the thesis's Algorithm 1): one agent per cell, MAP-Elites style.

Start: every grid cell holds a copy of the pre-trained agent and its score
there.  Each iteration, ``samples_per_iteration`` times in one batch: take a
start cell's agent (uniformly) and a destination cell (``sampling``:
uniform, or weighted towards cells with room to improve), train a copy on
the destination for ``ars_steps`` ARS steps, scoring it there after each;
if its best score beats the destination's, it becomes the destination's
agent.
"""

from __future__ import annotations

import dataclasses

import numpy as np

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


@dataclasses.dataclass
class Settings(SamplingSettings):
    samples_per_iteration: int = 1

    def __post_init__(self):
        super().__post_init__()
        if self.samples_per_iteration < 1:
            raise ValueError("samples_per_iteration must be at least 1")


@dataclasses.dataclass
class State:
    cells: list[int]  # env id by grid cell
    cell_agents: list[Agent]  # by grid cell
    scores: GridScores
    samples: list[list[int]] = dataclasses.field(default_factory=list)  # this iteration's (start, destination)


class Specialists(ScoresAgents):
    name = "specialists"
    description = "Alg. 1: one agent per grid cell, MAP-Elites style"
    Settings = Settings
    State = State
    keeps_own_archive = True
    uses_grid = True

    def start(self) -> None:
        cells, agents, scores = grid_start(self.school, with_agents=True)
        self.state = State(cells, agents, scores)

    def _env(self, cell: int):
        return self.school.archive.env(self.state.cells[cell])

    def ask(self, rng):
        scores = self.state.scores
        self.state.samples = [list(sample_start_and_destination(rng, scores.cells, mode=self.settings.sampling,
                                                                ceiling=scores.ceiling))
                              for _ in range(self.settings.samples_per_iteration)]
        trainees = [self.state.cell_agents[start].copy() for start, _ in self.state.samples]
        return exploration_lesson(self.school, trainees, [self._env(d) for _, d in self.state.samples])

    def tell(self, lesson, results) -> Report:
        state, archive = self.state, self.school.archive
        best = best_of_exploration(self.school, [self._env(d) for _, d in state.samples], results)
        improved = 0
        for (start, destination), (score, agent) in zip(state.samples, best):
            if score > state.scores.cells[destination]:  # a later sample to the same cell must beat this one
                state.scores.cells[destination] = score
                old = state.cell_agents[destination]
                state.cell_agents[destination] = agent.copy(
                    name=old.name, origin=f"{state.cell_agents[start].name} trained on cell {destination} at "
                                          f"iteration {self.school.iteration}")
                archive.record_best(self._env(destination).id, old.name, score)
                improved += 1
        return Report(agents_replaced=improved, progress=cell_progress(state.scores))

    def agents(self):
        return list(self.state.cell_agents)


def cell_progress(scores: GridScores) -> dict:
    return {"cell_score_mean": float(np.mean(scores.cells)), "cell_score_max": float(np.max(scores.cells))}
