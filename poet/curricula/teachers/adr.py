"""Automatic domain randomisation (OpenAI et al. 2019, "Solving Rubik's Cube with a Robot Hand"), for ARS.

The box: per encoding entry i a range [low_i, high_i] in [0, 1], all
[0, 0] at the start (flat ground).  Each iteration: ``population``
terrains, each drawn uniformly from the box; with probability
``boundary_probability`` one entry of it is pinned to a boundary (an entry
and a side drawn uniformly among the boundaries not already at the edge of
[0, 1]), and the terrain is queued at that boundary.  Then ``ars_steps``
batched ARS steps over the terrains.  Every rollout on a pinned terrain
adds its success (no fall, at least ``SUCCESS_DISTANCE_M``) to its
boundary's queue; when a queue holds ``queue_length`` episodes
(``move_boundary``), a mean success of at least ``widen_above`` widens the
box there by ``step`` (the high side up, the low side down), at most
``narrow_below`` narrows it (the high side down, the low side up, never
past the other), and the queue is emptied.

Defaults: the boundary probability is the paper's (0.5); the queue, the
step and the thresholds are scaled to the episodes a run here has and
checked by measurement (``docs/curricula.md``).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from poet.curricula.interface.teacher import Lesson, Report, Teacher, Trainee
from poet.curricula.parts.level_scores import success_rate
from poet.curricula.parts.population import Agent
from terrains import ENCODING_NAMES, ENCODING_SIZE


@dataclasses.dataclass
class Settings:
    population: int = 8  # terrains per iteration
    boundary_probability: float = 0.5
    queue_length: int = 24  # episodes per boundary decision
    step: float = 0.05
    # Between the success rates of the pre-trained policy's ARS rollouts where it still walks and where it
    # mostly fails, so the box widens into what it can learn (the calibration: docs/curricula.md, ADR).
    widen_above: float = 0.35
    narrow_below: float = 0.15

    def __post_init__(self):
        if self.population < 1 or self.queue_length < 1:
            raise ValueError("population and queue_length must be at least 1")
        if not 0.0 <= self.boundary_probability <= 1.0:
            raise ValueError(f"boundary_probability must be in [0, 1], got {self.boundary_probability}")
        if not 0.0 < self.step <= 1.0:
            raise ValueError(f"step must be in (0, 1], got {self.step}")
        if not 0.0 <= self.narrow_below < self.widen_above <= 1.0:
            raise ValueError("need 0 <= narrow_below < widen_above <= 1")


@dataclasses.dataclass
class State:
    generalist: Agent
    low: list[float]
    high: list[float]
    queues: dict[str, list[float]]  # boundary name ("<entry>:low" / "<entry>:high") -> episode successes
    current: list[int] = dataclasses.field(default_factory=list)  # env ids of this iteration's terrains
    pinned: list[str] = dataclasses.field(default_factory=list)  # their boundary names, "" if none


def boundary_name(entry: int, side: str) -> str:
    return f"{entry}:{side}"


def open_boundaries(low, high) -> list[str]:
    """The boundaries that can still move outwards: low sides above 0, high sides below 1."""
    return [boundary_name(i, side) for i in range(len(low)) for side, edge in (("low", low[i] > 0.0),
                                                                                 ("high", high[i] < 1.0)) if edge]


def move_boundary(low: list, high: list, name: str, queue: list, *, queue_length: int, step: float,
                  widen_above: float, narrow_below: float) -> tuple[list, str]:
    """(the queue left, what happened: "widened", "narrowed", "kept" or "" while the queue is short); ``low``
    and ``high`` are changed in place."""
    if len(queue) < queue_length:
        return queue, ""
    entry, side = name.split(":")
    i, mean = int(entry), float(np.mean(queue))
    if mean >= widen_above:
        if side == "high":
            high[i] = min(1.0, high[i] + step)
        else:
            low[i] = max(0.0, low[i] - step)
        return [], "widened"
    if mean <= narrow_below:
        if side == "high":
            high[i] = max(low[i], high[i] - step)
        else:
            low[i] = min(high[i], low[i] + step)
        return [], "narrowed"
    return [], "kept"


def draw_terrain(low, high, rng: np.random.Generator, *, boundary_probability: float) -> tuple[tuple, str]:
    """(an encoding (8,) uniform in the box, the boundary it is pinned to or "")."""
    low, high = np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64)
    encoding = low + (high - low) * rng.random(len(low))
    pinned = ""
    boundaries = open_boundaries(low, high)
    if boundaries and rng.random() < boundary_probability:
        pinned = boundaries[int(rng.integers(len(boundaries)))]
        entry, side = pinned.split(":")
        encoding[int(entry)] = low[int(entry)] if side == "low" else high[int(entry)]
    return tuple(float(v) for v in encoding), pinned


class AutomaticDomainRandomisation(Teacher):
    name = "adr"
    description = "ADR: one agent on a box of terrains grown from flat ground where it succeeds at the boundary"
    Settings = Settings
    State = State
    keeps_own_archive = True
    budget_scaled = ("population",)

    def start(self) -> None:
        self.state = State(self.school.init_agent("generalist"), [0.0] * ENCODING_SIZE, [0.0] * ENCODING_SIZE, {})

    def ask(self, rng):
        state, archive = self.state, self.school.archive
        for env_id in state.current:
            archive.retire(env_id)
        envs, state.pinned = [], []
        for _ in range(self.settings.population):
            encoding, pinned = draw_terrain(state.low, state.high, rng,
                                            boundary_probability=self.settings.boundary_probability)
            env = self.school.make_env(encoding, name=f"adr {pinned}" if pinned else "")
            archive.add(env)
            envs.append(env)
            state.pinned.append(pinned)
        state.current = [env.id for env in envs]
        return Lesson.repeated([Trainee(state.generalist, envs)], self.school.config.ars_steps)

    def tell(self, lesson, results) -> Report:
        state, settings = self.state, self.settings
        moves = {"widened": 0, "narrowed": 0}
        for env_id, pinned in zip(state.current, state.pinned):
            if not pinned:
                continue
            mine = [r for step in results for r in step[0].rollouts if r.env_id == env_id and not r.kicked]
            queue = state.queues.get(pinned, [])
            queue.extend(success_rate([r.distance], [r.fell]) for r in mine)
            queue, moved = move_boundary(state.low, state.high, pinned, queue, queue_length=settings.queue_length,
                                         step=settings.step, widen_above=settings.widen_above,
                                         narrow_below=settings.narrow_below)
            state.queues[pinned] = queue
            if moved in moves:
                moves[moved] += 1
        progress = {"boundaries_widened": moves["widened"], "boundaries_narrowed": moves["narrowed"],
                    "box_width_mean": float(np.mean(np.subtract(state.high, state.low)))}
        progress.update({f"high_{name}": state.high[i] for i, name in enumerate(ENCODING_NAMES)})
        progress.update({f"low_{name}": state.low[i] for i, name in enumerate(ENCODING_NAMES) if state.low[i] > 0})
        return Report(progress=progress)

    def agents(self):
        return [self.state.generalist]

    def active_env_ids(self):
        return list(self.state.current)
