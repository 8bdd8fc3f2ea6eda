"""A roughness ramp (the biped-curriculum report): from flat ground towards a target, step by step on success.

Lines from flat ground to targets: by default one per terrain type, to
the grid's hardest terrain of that type; with ``ramp_target`` (``poet run
ramp --target ENC``) one line to that encoding.  Start: the pre-trained
agent at position 0 of every line.  Each iteration: an env list of
``population`` slots cycling over the lines, each at its line's current
point; ``ars_steps`` ARS steps over the list (``generalist_step``, as the
open generalist); then the agent is
evaluated at every line's point and a line moves ``ramp_step`` towards
its target when the agent walked at least ``ramp_success_m`` there without
falling (``progression.ramp_advance``; it never goes back).  Each new point
enters the archive with the point before it as its parent.
"""

from __future__ import annotations

import dataclasses

from poet.curricula.interface.lessons import check_generalist_step, generalist_lesson
from poet.curricula.interface.teacher import Report, ScoresAgents
from poet.curricula.parts.population import Agent
from poet.curricula.parts.progression import ramp_advance, ramp_encoding
from poet.curricula.parts.sources import dominant_type
from terrains import FLAT, validate_encoding


@dataclasses.dataclass
class Settings:
    population: int = 8  # slots of the env list, cycling over the lines
    generalist_step: str = "sequential"
    ramp_target: str = ""  # "" = one line per terrain type to the grid's hardest cell; else 8 comma-separated values
    ramp_step: float = 0.1
    ramp_success_m: float = 1.3

    def __post_init__(self):
        if self.population < 1:
            raise ValueError("population must be at least 1")
        check_generalist_step(self.generalist_step)
        if self.ramp_target:
            parse_target(self.ramp_target)
        if not 0.0 < self.ramp_step <= 1.0:
            raise ValueError("ramp_step must be in (0, 1]")


@dataclasses.dataclass
class State:
    generalist: Agent
    points: list[int]  # env id of each line's current point
    positions: list[float]  # each line's position, 0 (flat ground) to 1 (its target)
    turn: int = 0


def parse_target(text: str) -> tuple:
    """A ramp target: 8 comma-separated values in [0, 1]; ValueError (one line) if not."""
    try:
        values = [float(v) for v in str(text).split(",")]
    except ValueError:
        raise ValueError(f"ramp target {text!r} must be 8 comma-separated numbers") from None
    return tuple(float(v) for v in validate_encoding(values))


def targets(settings: Settings, grid) -> list[tuple]:
    if settings.ramp_target:
        return [parse_target(settings.ramp_target)]
    hardest = {}
    for cell in grid:
        if cell["type"] not in hardest or cell["level"] > hardest[cell["type"]]["level"]:
            hardest[cell["type"]] = cell
    return [tuple(cell["encoding"]) for _, cell in sorted(hardest.items())]


def _line_name(target) -> str:
    return f"ramp_{dominant_type(target)}"


class Ramp(ScoresAgents):
    name = "ramp"
    description = "baseline: one agent, from flat ground towards target terrains, a step on each success"
    Settings = Settings
    State = State
    keeps_own_archive = True
    archive_columns = ("criterion_score",)
    budget_scaled = ("population",)
    uses_grid = True  # the default targets are the grid's hardest cells

    def start(self) -> None:
        lines = targets(self.settings, self.school.grid)
        flat = self.school.make_env(FLAT, name="flat")
        self.school.archive.add(flat)
        self.state = State(self.school.init_agent("generalist"), [flat.id] * len(lines), [0.0] * len(lines))

    def ask(self, rng):
        points = [self.school.archive.env(i) for i in self.state.points]
        envs = [points[slot % len(points)] for slot in range(self.settings.population)]
        lesson, self.state.turn = generalist_lesson(self.state.generalist, envs, steps=self.school.config.ars_steps,
                                                    mode=self.settings.generalist_step, turn=self.state.turn)
        return lesson

    def tell(self, lesson, results) -> Report:
        school, state = self.school, self.state
        points = [school.archive.env(i) for i in state.points]
        table = school.score([state.generalist], points, purpose="evaluation")
        lines = targets(self.settings, school.grid)
        for index, target in enumerate(lines):
            here = points[index]
            school.archive.record_best(here.id, "generalist", float(table.score[0, index]))
            position = ramp_advance(state.positions[index], distance=float(table.distance[0, index]),
                                    fell=float(table.fell[0, index]), step=self.settings.ramp_step,
                                    success_m=self.settings.ramp_success_m)
            if position != state.positions[index]:
                env = school.make_env(ramp_encoding(target, position), parent=here.id,
                                      name=f"{_line_name(target)}_{position:.2f}")
                school.archive.add(env, criterion_score=float(table.score[0, index]))
                state.points[index] = env.id
                state.positions[index] = position
                if here.id not in state.points:  # flat ground stays active while a line still starts there
                    school.archive.retire(here.id)
        return Report(progress={_line_name(t): p for t, p in zip(lines, state.positions)})

    def agents(self):
        return [self.state.generalist]

    def active_env_ids(self):
        return sorted(set(self.state.points))
