"""Terrain levels (the agile-quadruped report's curriculum; legged_gym's terrain levels): promote and demote.

The grid's four types are four ladders of levels 1..8.  Start: the
pre-trained agent at level 1 of every ladder.  Each iteration: an env list
of ``population`` slots, slot i on ladder i mod 4, the first slot of each
ladder at its current level and the others at a level drawn uniformly from
the levels reached (so earlier levels are not forgotten); ``ars_steps``
ARS steps over the list (``generalist_step``, as the open generalist); then the agent is evaluated at each
ladder's current level and promoted or demoted (``progression.next_level``:
at least ``levels_promote_m`` with no fall goes up, below
``levels_demote_m`` or falling in most episodes goes down).
"""

from __future__ import annotations

import dataclasses

from poet.curricula.interface.lessons import check_generalist_step, generalist_lesson
from poet.curricula.interface.teacher import Report, ScoresAgents
from poet.curricula.parts.population import Agent
from poet.curricula.parts.progression import next_level


@dataclasses.dataclass
class Settings:
    population: int = 8  # slots of the env list
    generalist_step: str = "sequential"
    levels_promote_m: float = 1.3  # about 70% of what the pre-trained policy walks on flat ground (docs/curricula.md)
    levels_demote_m: float = 0.6  # a third of it

    def __post_init__(self):
        if self.population < 1:
            raise ValueError("population must be at least 1")
        check_generalist_step(self.generalist_step)
        if self.levels_demote_m > self.levels_promote_m:
            raise ValueError("levels_demote_m must not exceed levels_promote_m")


@dataclasses.dataclass
class State:
    generalist: Agent
    cells: list[int]  # env id by grid cell
    levels: dict[str, int]  # each ladder's current level
    turn: int = 0


def ladders(grid) -> dict[str, list[int]]:
    """Per terrain type, the grid cell indices by level (levels 1..n, in order)."""
    out: dict[str, list[int]] = {}
    for index, cell in sorted(enumerate(grid), key=lambda item: (item[1]["type"], item[1]["level"])):
        out.setdefault(cell["type"], []).append(index)
    return out


class TerrainLevels(ScoresAgents):
    name = "levels"
    description = "baseline: one agent, four ladders of terrain levels, promoted and demoted"
    Settings = Settings
    State = State
    keeps_own_archive = True
    budget_scaled = ("population",)
    uses_grid = True

    def start(self) -> None:
        cells = []
        for cell in self.school.grid:
            env = self.school.make_env(cell["encoding"], name=cell["name"])
            self.school.archive.add(env)
            cells.append(env.id)
        self.state = State(self.school.init_agent("generalist"), cells, {kind: 1 for kind in ladders(self.school.grid)})

    def _env(self, cell: int):
        return self.school.archive.env(self.state.cells[cell])

    def ask(self, rng):
        ladder, levels = ladders(self.school.grid), self.state.levels
        kinds = list(ladder)
        cells = []
        for slot in range(self.settings.population):
            kind = kinds[slot % len(kinds)]
            level = levels[kind] if slot < len(kinds) else int(rng.integers(1, levels[kind] + 1))
            cells.append(ladder[kind][level - 1])
        lesson, self.state.turn = generalist_lesson(self.state.generalist, [self._env(c) for c in cells],
                                                    steps=self.school.config.ars_steps,
                                                    mode=self.settings.generalist_step, turn=self.state.turn)
        return lesson

    def tell(self, lesson, results) -> Report:
        ladder, levels = ladders(self.school.grid), self.state.levels
        kinds = list(ladder)
        current = [self._env(ladder[kind][levels[kind] - 1]) for kind in kinds]
        table = self.school.score([self.state.generalist], current, purpose="evaluation")
        for index, kind in enumerate(kinds):
            self.school.archive.record_best(current[index].id, "generalist", float(table.score[0, index]))
            levels[kind] = next_level(levels[kind], distance=float(table.distance[0, index]),
                                      fell=float(table.fell[0, index]), top=len(ladder[kind]),
                                      promote_m=self.settings.levels_promote_m, demote_m=self.settings.levels_demote_m)
        return Report(progress={f"level_{kind}": levels[kind] for kind in kinds})

    def agents(self):
        return [self.state.generalist]

    def active_env_ids(self):
        return list(self.state.cells)
